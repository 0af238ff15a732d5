//! Theodorsen's function C(k) = F(k) + i G(k) (Theodorsen 1935, NACA
//! Report 496, eq. for the circulatory lift deficiency):
//!
//!   C(k) = H1(k) / (H1(k) + i H0(k)),   Hn = Jn - i Yn  (Hankel, 2nd kind),
//!
//! for the reduced frequency k = omega*b/U > 0. The Bessel functions of real
//! argument use the polynomial approximations of Abramowitz & Stegun (1964),
//! eqs. 9.4.1-9.4.6, whose stated absolute errors are below 1.1e-7 (at most
//! 1.6e-8 relative to the amplitude x^-1/2 for x >= 3): far below what a
//! strip-theory estimate can resolve. The tables' -0.6366198 (-2/pi) and
//! -0.78539816 (-pi/4) are written as the exact constants. C(0) = 1 (quasi-steady) and
//! C(k) -> 1/2 as k -> infinity.

use nalgebra::Complex;
use std::f64::consts::{FRAC_2_PI, FRAC_PI_4};

/// Polynomial in t = (x/3)^2 (A&S 9.4.1, 9.4.2, 9.4.4, 9.4.5) or in 3/x
/// (9.4.3, 9.4.6), lowest power first.
fn poly(c: &[f64], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &v| acc * t + v)
}

/// (J0, J1, Y0, Y1) of x > 0.
pub fn bessel_j0_j1_y0_y1(x: f64) -> (f64, f64, f64, f64) {
    if x <= 3.0 {
        let t = (x / 3.0) * (x / 3.0);
        let j0 = poly(
            &[
                1.0,
                -2.249_999_7,
                1.265_620_8,
                -0.316_386_6,
                0.044_447_9,
                -0.003_944_4,
                0.000_210_0,
            ],
            t,
        );
        let j1 = x * poly(
            &[
                0.5,
                -0.562_499_85,
                0.210_935_73,
                -0.039_542_89,
                0.004_433_19,
                -0.000_317_61,
                0.000_011_09,
            ],
            t,
        );
        let log = FRAC_2_PI * (x / 2.0).ln();
        let y0 = log * j0
            + poly(
                &[
                    0.367_466_91,
                    0.605_593_66,
                    -0.743_503_84,
                    0.253_001_17,
                    -0.042_612_14,
                    0.004_279_16,
                    -0.000_248_46,
                ],
                t,
            );
        let y1 = log * j1
            + poly(
                &[
                    -FRAC_2_PI,
                    0.221_209_1,
                    2.168_270_9,
                    -1.316_482_7,
                    0.312_395_1,
                    -0.040_097_6,
                    0.002_787_3,
                ],
                t,
            ) / x;
        (j0, j1, y0, y1)
    } else {
        let u = 3.0 / x;
        let f0 = poly(
            &[
                0.797_884_56,
                -0.000_000_77,
                -0.005_527_40,
                -0.000_095_12,
                0.001_372_37,
                -0.000_728_05,
                0.000_144_76,
            ],
            u,
        );
        let t0 = x + poly(
            &[
                -FRAC_PI_4,
                -0.041_663_97,
                -0.000_039_54,
                0.002_625_73,
                -0.000_541_25,
                -0.000_293_33,
                0.000_135_58,
            ],
            u,
        );
        let f1 = poly(
            &[
                0.797_884_56,
                0.000_001_56,
                0.016_596_67,
                0.000_171_05,
                -0.002_495_11,
                0.001_136_53,
                -0.000_200_33,
            ],
            u,
        );
        let t1 = x + poly(
            &[
                -2.356_194_49,
                0.124_996_12,
                0.000_056_50,
                -0.006_378_79,
                0.000_743_48,
                0.000_798_24,
                -0.000_291_66,
            ],
            u,
        );
        let s = x.sqrt().recip();
        (
            s * f0 * t0.cos(),
            s * f1 * t1.cos(),
            s * f0 * t0.sin(),
            s * f1 * t1.sin(),
        )
    }
}

/// Theodorsen's C(k) = F + iG for reduced frequency k >= 0 (C(0) = 1).
///
/// Against the tabulated values (Theodorsen 1935; Bisplinghoff, Ashley &
/// Halfman, table 5-1): C(0.1) = 0.8319 - 0.1723i, C(1) = 0.5394 - 0.1003i,
/// and C tends to 1/2 as k grows:
///
/// ```
/// use raygait::analysis::hydro::theodorsen::theodorsen;
/// let near = |k: f64, f: f64, g: f64| {
///     let c = theodorsen(k);
///     (c.re - f).abs() < 1e-3 && (c.im - g).abs() < 1e-3
/// };
/// assert!(near(0.1, 0.8319, -0.1723));
/// assert!(near(1.0, 0.5394, -0.1003));
/// assert!(near(1e4, 0.5, 0.0));
/// assert_eq!(theodorsen(0.0).re, 1.0);
/// ```
pub fn theodorsen(k: f64) -> Complex<f64> {
    if k <= 0.0 {
        return Complex::new(1.0, 0.0);
    }
    let (j0, j1, y0, y1) = bessel_j0_j1_y0_y1(k);
    let h0 = Complex::new(j0, -y0);
    let h1 = Complex::new(j1, -y1);
    h1 / (h1 + Complex::<f64>::i() * h0)
}
