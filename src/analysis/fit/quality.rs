//! Whether a converged fit explains its track.
//!
//! A least-squares fit can converge to a stationary point that explains
//! little: the wrong period, or a near-flat gait whose residual is the
//! signal itself. The data's own noise level is estimated without the
//! model, from second differences of consecutive frames at each station:
//! for white noise of SD sigma, z[i-1] - 2 z[i] + z[i+1] has variance
//! 6 sigma^2, and a signal sampled many times per cycle adds little to it
//! (at fewer frames per cycle it adds more, so the estimate errs high and
//! the test lenient). A fit whose RMS residual is more than
//! [`NOISE_FACTOR`] times that SD, and more than [`MIN_NRMSE`] of the data's
//! peak-to-peak, or whose period sits on a bound, does not explain the data.

use super::report::FitSolution;
use crate::model::track::Track;

/// RMS residual over the noise SD above which a fit does not explain the
/// data.
pub const NOISE_FACTOR: f64 = 3.0;
/// Normalized RMS residual (of the data's peak-to-peak) below which a fit
/// is never judged poor: model error the paper itself reports is 4.3% and
/// 8.4% of the amplitude (2.2% and 4.2% of peak-to-peak).
pub const MIN_NRMSE: f64 = 0.1;

/// The data's noise SD (mm) from second differences of consecutive frames,
/// or `None` when no station has three consecutive usable frames.
pub fn noise_sd_mm(track: &Track) -> Option<f64> {
    let m = track.stations.len();
    let mut last: Vec<Option<(usize, f64)>> = vec![None; m];
    let mut before: Vec<Option<(usize, f64)>> = vec![None; m];
    let (mut sum, mut count) = (0.0, 0usize);
    for s in &track.samples {
        let st = s.station;
        if let (Some((f1, z1)), Some((f0, z0))) = (last[st], before[st]) {
            if f1 + 1 == s.frame && f0 + 1 == f1 {
                let d2 = z0 - 2.0 * z1 + s.z_mm;
                sum += d2 * d2;
                count += 1;
            }
        }
        before[st] = last[st];
        last[st] = Some((s.frame, s.z_mm));
    }
    (count > 0).then(|| (sum / (6.0 * count as f64)).sqrt())
}

/// Why a converged `fit` of `track` does not explain the data, or `None`
/// when it does. `period_bounds` are the period's bounds (s) when it was
/// fitted.
pub(crate) fn unexplained(
    track: &Track,
    fit: &FitSolution,
    period_bounds: Option<[f64; 2]>,
) -> Option<String> {
    if let Some([lo, hi]) = period_bounds {
        let tol = 1e-6 * fit.period_s;
        if (fit.period_s - lo).abs() <= tol || (fit.period_s - hi).abs() <= tol {
            return Some(format!(
                "the fitted period {:.6} s sits on its bound [{lo:.6}, {hi:.6}] s: the best period may lie outside them; give the period (--period S) or widen its bounds (--bounds period=LO:HI)",
                fit.period_s
            ));
        }
    }
    let noise = noise_sd_mm(track)?;
    if fit.nrmse > MIN_NRMSE && fit.rmse_mm > NOISE_FACTOR * noise {
        return Some(format!(
            "the fit does not explain the track: its RMS residual {:.3} mm is {:.1} times the data's own noise SD {noise:.3} mm (from second differences of consecutive frames) and {:.1}% of the peak-to-peak; check the period (--period S), the skeleton and the stations",
            fit.rmse_mm,
            fit.rmse_mm / noise.max(f64::MIN_POSITIVE),
            100.0 * fit.nrmse
        ));
    }
    None
}
