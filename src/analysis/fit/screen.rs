//! Starting points of the fit.
//!
//! Period: the peak of the periodogram P(f) = sum over stations of
//! |sum_i (z_i - mean) exp(-2 pi i f t_i)|^2 (irregular sampling and masked
//! samples need no resampling), in cycles per track duration: found over
//! the whole band up to the Nyquist limit on the FFT of the binned samples,
//! then refined on the exact sum.
//!
//! Starts: the phase wraps and the fit has local minima in (Nc, Ns, phase),
//! so a grid over Nc and Ns is screened. For each grid point the model is
//! evaluated once over one cycle on a coarse uniform grid of phases, with
//! derivatives; shifting that grid gives the model at any phase offset on a
//! grid, and theta_max and delta follow by linear least squares from the
//! linearization z(theta, delta) = z0 + (theta - theta0) dz/dtheta +
//! (delta - delta0) dz/ddelta. The best (phase, theta, delta) of each grid
//! point is its screen cost; the best few grid points start Gauss-Newton.

use super::model::{gait_of, TrackModel};
use super::NX;
use crate::error::Result;
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::track::Track;
use crate::solvers::fft::fft_in_place;
use std::f64::consts::TAU;

/// Model samples per cycle in the screen.
const GRID: usize = 16;
/// Phase offsets tried per grid point (a divisor of GRID).
const SHIFTS: usize = 8;
/// Grid points over Nc and over Ns.
const NC_POINTS: usize = 5;
const NS_POINTS: usize = 3;

/// Periodogram power at `count` frequencies f0 + k*df, by rotating phasors.
fn periodogram(track: &Track, centred: &[f64], f0: f64, df: f64, count: usize) -> Vec<f64> {
    let m = track.stations.len();
    let mut re = vec![0.0; m * count];
    let mut im = vec![0.0; m * count];
    for (s, &e) in track.samples.iter().zip(centred) {
        let t = track.times[s.frame];
        let (mut pi, mut pr) = (-TAU * f0 * t).sin_cos();
        let (qi, qr) = (-TAU * df * t).sin_cos();
        let base = s.station * count;
        for k in 0..count {
            re[base + k] += e * pr;
            im[base + k] += e * pi;
            let nr = pr * qr - pi * qi;
            pi = pr * qi + pi * qr;
            pr = nr;
        }
    }
    (0..count)
        .map(|k| {
            (0..m)
                .map(|s| re[s * count + k].powi(2) + im[s * count + k].powi(2))
                .sum()
        })
        .collect()
}

/// The period (s) at the periodogram's peak and the cycles the track spans
/// at that period; `None` when the track is too short to tell.
///
/// The whole band from 0.75 cycles per track to the frame rate's Nyquist
/// limit is searched, so any number of cycles the frames resolve is found:
/// first on the FFT of the samples binned to the median frame interval
/// (bins at most 0.5 cycles per track apart), then by the exact periodogram
/// of the samples around the best bin, to 1e-4 cycles per track.
pub(crate) fn estimate_period(track: &Track) -> Option<(f64, f64)> {
    let duration = track.duration();
    if duration <= 0.0 || track.times.len() < 4 {
        return None;
    }
    let mut sum = vec![0.0; track.stations.len()];
    for s in &track.samples {
        sum[s.station] += s.z_mm;
    }
    let usable = track.usable();
    let centred: Vec<f64> = track
        .samples
        .iter()
        .map(|s| s.z_mm - sum[s.station] / usable[s.station] as f64)
        .collect();
    let (mut c, width) = coarse_peak(track, &centred, duration)?;
    for steps in [width / 100.0, width / 10_000.0] {
        let (c0, count) = (c - 100.0 * steps, 201);
        let power = periodogram(track, &centred, c0 / duration, steps / duration, count);
        let j = (0..count).max_by(|&a, &b| power[a].total_cmp(&power[b]))?;
        c = c0 + j as f64 * steps;
    }
    if c <= 0.0 {
        return None;
    }
    let period = duration / c;
    Some((period, track.span() / period))
}

/// The cycles per track duration of the strongest FFT bin at or above 0.75
/// cycles, and the bins' spacing in the same unit. The samples are binned
/// to the median frame interval (at most 4 bins per frame), zero-padded to
/// a power of two at least twice the bins, and the stations' powers added.
fn coarse_peak(track: &Track, centred: &[f64], duration: f64) -> Option<(f64, f64)> {
    let frames = track.times.len();
    let median = track.span() - duration;
    let dt = median.max(duration / (4 * frames) as f64);
    let bins = (duration / dt).round() as usize + 1;
    let n = (2 * bins).next_power_of_two();
    let t0 = track.times[0];
    let mut power = vec![0.0; n / 2];
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    for station in 0..track.stations.len() {
        re.fill(0.0);
        im.fill(0.0);
        for (s, &e) in track.samples.iter().zip(centred) {
            if s.station == station {
                let k = ((track.times[s.frame] - t0) / dt).round() as usize;
                re[k.min(n - 1)] += e;
            }
        }
        fft_in_place(&mut re, &mut im);
        for (p, (a, b)) in power.iter_mut().zip(re.iter().zip(&im)) {
            *p += a * a + b * b;
        }
    }
    let width = duration / (n as f64 * dt);
    let k_min = (0.75 / width).ceil() as usize;
    let k = (k_min.max(1)..n / 2).max_by(|&a, &b| power[a].total_cmp(&power[b]))?;
    Some((k as f64 * width, width))
}

/// Centres of `n` equal cells over [lo, hi].
fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (i as f64 + 0.5) * (hi - lo) / n as f64)
        .collect()
}

/// What the screen may vary.
pub(crate) struct ScreenSpec {
    /// Template unknowns: fixed values, and the period.
    pub(crate) x: [f64; NX],
    pub(crate) free: [bool; NX],
    pub(crate) lower: [f64; NX],
    pub(crate) upper: [f64; NX],
}

/// Up to `k` starting points, best screen cost first.
pub(crate) fn starts(model: &TrackModel, spec: &ScreenSpec, k: usize) -> Result<Vec<[f64; NX]>> {
    let opts = EvalOptions {
        derivatives: true,
        record: false,
    };
    let mut ws = Workspace::uniform(&model.margin, GRID, opts)?;
    let m = model.stations.fractions().len();
    let period = spec.x[5];
    // A phase bounded to less than a cycle is screened at the middle of its
    // window, like a fixed one; otherwise every shift of the grid is tried.
    let scan_phase = spec.free[4] && spec.upper[4] - spec.lower[4] >= 1.0;
    let fixed_phase = match (scan_phase, spec.free[4]) {
        (true, _) => 0.0,
        (false, true) => 0.5 * (spec.lower[4] + spec.upper[4]),
        (false, false) => spec.x[4],
    };
    // Each sample's position on the model grid, phase offset included.
    let pos: Vec<(usize, f64)> = (0..model.len())
        .map(|i| {
            let u =
                (model.times[model.frame[i]] / period + fixed_phase).rem_euclid(1.0) * GRID as f64;
            let k0 = (u.floor() as usize).min(GRID - 1);
            (k0, u - k0 as f64)
        })
        .collect();
    let mid = |j: usize| {
        if spec.free[j] {
            clamp(spec, j, 0.0)
        } else {
            spec.x[j]
        }
    };
    let inv_c = 1.0 / model.chord;
    let z_of = |ws: &Workspace, s: usize, k: usize| model.stations.z(ws, k, s) * inv_c;
    let theta0 = if spec.free[0] {
        amplitude_start(model, spec, &mut ws, mid(1), mid(2))?
    } else {
        spec.x[0]
    };
    let delta0 = mid(3);
    let ncs = if spec.free[1] {
        grid(spec.lower[1], spec.upper[1], NC_POINTS)
    } else {
        vec![spec.x[1]]
    };
    let nss = if spec.free[2] {
        grid(spec.lower[2], spec.upper[2], NS_POINTS)
    } else {
        vec![spec.x[2]]
    };
    let shifts = if scan_phase { SHIFTS } else { 1 };
    let mut found: Vec<(f64, [f64; NX])> = Vec::new();
    let mut z0 = vec![0.0; m * GRID];
    let mut zt = vec![0.0; m * GRID];
    let mut zd = vec![0.0; m * GRID];
    for &nc in &ncs {
        for &ns in &nss {
            let mut x = spec.x;
            x[0] = theta0;
            x[1] = nc;
            x[2] = ns;
            x[3] = delta0;
            x[4] = 0.0;
            evaluate(&model.margin, &mut ws, &gait_of(&x))?;
            for s in 0..m {
                for k in 0..GRID {
                    let g = model.stations.z_gradient(&ws, k, s);
                    z0[s * GRID + k] = z_of(&ws, s, k);
                    zt[s * GRID + k] = g[0] * inv_c;
                    zd[s * GRID + k] = g[3] * inv_c;
                }
            }
            let mut best: Option<(f64, [f64; NX])> = None;
            for j in 0..shifts {
                let js = j * (GRID / SHIFTS);
                let sums = Sums::at_shift(model, &pos, js, [&z0, &zt, &zd]);
                let (cost, dt, dd) = linear_step(&sums, spec, theta0, delta0);
                if best.is_none_or(|(c, _)| cost < c) {
                    let mut xs = x;
                    xs[0] = theta0 + dt;
                    xs[3] = delta0 + dd;
                    xs[4] = if scan_phase {
                        // Any whole number of cycles is the same gait: take
                        // the representative inside the bounds.
                        let p = js as f64 / GRID as f64;
                        if spec.lower[4].is_finite() {
                            p + (spec.lower[4] - p).ceil()
                        } else {
                            p
                        }
                    } else {
                        fixed_phase
                    };
                    best = Some((cost, xs));
                }
            }
            if let Some(b) = best {
                found.push(b);
            }
        }
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(found.into_iter().take(k).map(|(_, x)| x).collect())
}

fn clamp(spec: &ScreenSpec, j: usize, v: f64) -> f64 {
    v.clamp(spec.lower[j], spec.upper[j])
}

/// theta_max's start: 1 degree scaled by the data's peak-to-peak over the
/// model's there (Nc `nc`, Ns `ns`, no delta), within its bounds.
fn amplitude_start(
    model: &TrackModel,
    spec: &ScreenSpec,
    ws: &mut Workspace,
    nc: f64,
    ns: f64,
) -> Result<f64> {
    let m = model.stations.fractions().len();
    let inv_c = 1.0 / model.chord;
    let mut x = spec.x;
    x[0] = 1f64.to_radians();
    x[1] = nc;
    x[2] = ns;
    x[3] = 0.0;
    x[4] = 0.0;
    evaluate(&model.margin, ws, &gait_of(&x))?;
    let mut model_pp = 0.0;
    for s in 0..m {
        let (lo, hi) = (0..GRID).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), k| {
            let z = model.stations.z(ws, k, s) * inv_c;
            (lo.min(z), hi.max(z))
        });
        model_pp += hi - lo;
    }
    let mut lo = vec![f64::INFINITY; m];
    let mut hi = vec![f64::NEG_INFINITY; m];
    for (i, &d) in model.data.iter().enumerate() {
        let s = model.station[i];
        lo[s] = lo[s].min(d);
        hi[s] = hi[s].max(d);
    }
    let data_pp: f64 = (0..m).map(|s| hi[s] - lo[s]).sum();
    let ratio = if model_pp > 0.0 {
        data_pp / model_pp
    } else {
        1.0
    };
    Ok(clamp(spec, 0, 1f64.to_radians() * ratio))
}

/// Weighted sums of the linearized residual e - a dt - b dd over the
/// samples: a = dz/dtheta_max, b = dz/ddelta, e the residual at the grid
/// point.
#[derive(Clone, Copy, Default)]
struct Sums {
    saa: f64,
    sab: f64,
    sbb: f64,
    sae: f64,
    sbe: f64,
    see: f64,
}

impl Sums {
    /// The sums with the model grid shifted by `js` points: `pos` is each
    /// sample's (grid point, fraction to the next), `z` the grid's
    /// (z, dz/dtheta_max, dz/ddelta) per station, all over the chord.
    fn at_shift(model: &TrackModel, pos: &[(usize, f64)], js: usize, z: [&[f64]; 3]) -> Sums {
        let [z0, zt, zd] = z;
        let mut s = Sums::default();
        for (i, &(k0, f)) in pos.iter().enumerate() {
            let base = model.station[i] * GRID;
            let ka = base + (k0 + js) % GRID;
            let kb = base + (k0 + js + 1) % GRID;
            let w = model.weight[i];
            let a = zt[ka] + f * (zt[kb] - zt[ka]);
            let b = zd[ka] + f * (zd[kb] - zd[ka]);
            let e = model.data[i] - (z0[ka] + f * (z0[kb] - z0[ka]));
            s.saa += w * a * a;
            s.sab += w * a * b;
            s.sbb += w * b * b;
            s.sae += w * a * e;
            s.sbe += w * b * e;
            s.see += w * e * e;
        }
        s
    }
}

/// The least-squares step (dt, dd) in theta_max and delta (those free) of
/// the linearized residual, theta_max and delta kept within their bounds,
/// and its cost 0.5 |e - a dt - b dd|^2: (cost, dt, dd).
fn linear_step(s: &Sums, spec: &ScreenSpec, theta0: f64, delta0: f64) -> (f64, f64, f64) {
    let (ft, fd) = (spec.free[0], spec.free[3]);
    let solve_t = |dd: f64| {
        if s.saa > 0.0 {
            (s.sae - s.sab * dd) / s.saa
        } else {
            0.0
        }
    };
    let solve_d = |dt: f64| {
        if s.sbb > 0.0 {
            (s.sbe - s.sab * dt) / s.sbb
        } else {
            0.0
        }
    };
    let (mut dt, mut dd) = match (ft, fd) {
        (true, true) => {
            let det = s.saa * s.sbb - s.sab * s.sab;
            if det > 1e-12 * s.saa * s.sbb {
                (
                    (s.sae * s.sbb - s.sbe * s.sab) / det,
                    (s.sbe * s.saa - s.sae * s.sab) / det,
                )
            } else {
                (solve_t(0.0), 0.0)
            }
        }
        (true, false) => (solve_t(0.0), 0.0),
        (false, true) => (0.0, solve_d(0.0)),
        (false, false) => (0.0, 0.0),
    };
    let t_new = clamp(spec, 0, theta0 + dt);
    if t_new != theta0 + dt {
        dt = t_new - theta0;
        if fd {
            dd = solve_d(dt);
        }
    }
    dd = clamp(spec, 3, delta0 + dd) - delta0;
    let cost = 0.5
        * (s.see - 2.0 * (dt * s.sae + dd * s.sbe)
            + dt * dt * s.saa
            + 2.0 * dt * dd * s.sab
            + dd * dd * s.sbb);
    (cost, dt, dd)
}
