//! The discrete Fourier transform by the iterative radix-2 Cooley-Tukey
//! algorithm (Cooley & Tukey 1965): X_k = sum_j x_j exp(-2 pi i j k / n)
//! in O(n log n), for n a power of two.

use std::f64::consts::TAU;

/// Replaces (`re`, `im`) by its DFT, in place. Both slices have the same
/// length n, a power of two (n = 0 and n = 1 are left as they are).
///
/// # Panics
/// When the lengths differ or n is not a power of two (a caller's bug).
pub(crate) fn fft_in_place(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(
        im.len() == n && (n <= 1 || n.is_power_of_two()),
        "fft of {n} values"
    );
    if n <= 1 {
        return;
    }
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let (wi, wr) = (-TAU / len as f64).sin_cos();
        for start in (0..n).step_by(len) {
            let (mut cr, mut ci) = (1.0, 0.0);
            for k in 0..len / 2 {
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * cr - im[b] * ci;
                let ti = re[b] * ci + im[b] * cr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
                let next = cr * wr - ci * wi;
                ci = cr * wi + ci * wr;
                cr = next;
            }
        }
        len *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::rng::SplitMix64;

    #[test]
    fn matches_the_direct_sum_on_seeded_random_input() {
        let mut rng = SplitMix64(11);
        for n in [1usize, 2, 4, 8, 64, 256] {
            let x: Vec<(f64, f64)> = (0..n)
                .map(|_| (rng.uniform() - 0.5, rng.uniform() - 0.5))
                .collect();
            let (mut re, mut im): (Vec<f64>, Vec<f64>) = x.iter().copied().unzip();
            fft_in_place(&mut re, &mut im);
            for k in 0..n {
                let (mut sr, mut si) = (0.0, 0.0);
                for (j, &(a, b)) in x.iter().enumerate() {
                    let (s, c) = (-TAU * (j * k) as f64 / n as f64).sin_cos();
                    sr += a * c - b * s;
                    si += a * s + b * c;
                }
                assert!(
                    (re[k] - sr).abs() < 1e-9 && (im[k] - si).abs() < 1e-9,
                    "n {n}, k {k}"
                );
            }
        }
    }
}
