//! Profile-likelihood and bootstrap 95% intervals of the fitted unknowns.
//!
//! Both start from the Wald statistics of `stats` (the weighted residual
//! variance s^2 with n - p degrees of freedom, Student's quantile t and the
//! Wald half-width h_j) at a least-squares or robust minimum x^.
//!
//! **Profile.** With D(x) = 2 F(x) (F the loss cost) and
//! D_j(v) = min over the other free unknowns of D with x_j = v, the
//! interval is {v : D_j(v) - D(x^) <= t^2 s^2} (Venzon & Moolgavkar 1988;
//! Bates & Watts 1988, section 6.1). For a model linear in its unknowns,
//! D_j(v) - D(x^) = (v - x^_j)^2 / [(J' W J)^-1]_jj exactly and the
//! interval is the Wald one; otherwise it follows the curvature of the
//! model. Each end is the root of the signed root
//! z(v) = sign(v - x^_j) sqrt((D_j(v) - D(x^)) / s^2) = +-t, found by
//! secant steps from the Wald end, each profile point a refit of the other
//! unknowns warm-started from the previous one. An end that would pass a
//! bound stops at the bound.
//!
//! **Bootstrap.** The residual bootstrap (Efron & Tibshirani 1993,
//! section 9.5): replicate b refits the data z*_i = zhat_i + e*_i, e*_i
//! drawn with replacement from the centred residuals of x^ inflated by
//! sqrt(n / (n - p)), one solver run from x^ with the same loss and scale.
//! The interval is the 2.5% and 97.5% percentiles of the refitted unknowns.
//! Replicate b draws from its own SplitMix64 stream keyed by (seed, b), so
//! the result depends on the seed alone, not on how rayon splits the
//! replicates.

use super::model::TrackModel;
use super::runs::{run, RunEnd};
use super::sqp::RunSpec;
use super::{FitStatus, NX};
use crate::error::Result;
use crate::solvers::rng::SplitMix64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How the 95% intervals (`ci95`) are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum CiMethod {
    /// s^2 (J' W J)^-1 at the fit, Student's t.
    #[default]
    Wald,
    /// Profile likelihood: refits with each unknown held along its range.
    Profile,
    /// Residual bootstrap: percentiles of refits to resampled residuals.
    Bootstrap,
}

impl CiMethod {
    /// The name files, the command line and the JSON `ci_method` use.
    pub fn name(self) -> &'static str {
        match self {
            CiMethod::Wald => "wald",
            CiMethod::Profile => "profile",
            CiMethod::Bootstrap => "bootstrap",
        }
    }
}

/// What both methods start from.
pub(super) struct Start<'a> {
    /// The minimum (internal units).
    pub(super) x: [f64; NX],
    /// Its loss cost F.
    pub(super) cost: f64,
    /// Residuals at `x`.
    pub(super) r: &'a [f64],
    /// Weighted residual variance s^2 (n - p degrees of freedom).
    pub(super) s2: f64,
    /// Student's 97.5% quantile with n - p degrees of freedom.
    pub(super) tq: f64,
    /// Wald half-width per unknown (internal units); `None` when fixed or
    /// not identified (no interval is made for it).
    pub(super) half: [Option<f64>; NX],
    /// Iteration limit of each refit.
    pub(super) max_iters: u64,
}

/// Secant steps per interval end.
const PROFILE_STEPS: usize = 12;

/// An end is found when |z - t| is below this fraction of t.
const PROFILE_TOL: f64 = 1e-3;

/// The profile-likelihood interval of every unknown with a Wald interval
/// (module doc); the others stay `None`. Refits run in parallel, one model
/// copy per task.
pub(super) fn profile(
    model: &TrackModel,
    spec: &RunSpec,
    start: &Start<'_>,
) -> Result<[Option<[f64; 2]>; NX]> {
    if start.s2 <= 0.0 {
        // Residuals all zero: the loss cannot rise by t^2 s^2 = 0 more
        // than it does at the minimum, and the interval is the point.
        return Ok(std::array::from_fn(|j| {
            start.half[j].map(|h| [start.x[j] - h, start.x[j] + h])
        }));
    }
    let tasks: Vec<(usize, f64)> = (0..NX)
        .filter(|&j| start.half[j].is_some())
        .flat_map(|j| [(j, -1.0), (j, 1.0)])
        .collect();
    let ends = tasks
        .par_iter()
        .map(|&(j, side)| {
            let mut m = model.clone();
            profile_end(&mut m, spec, start, j, side)
        })
        .collect::<Result<Vec<f64>>>()?;
    let mut out = [None; NX];
    for (k, &(j, _)) in tasks.iter().enumerate().step_by(2) {
        out[j] = Some([ends[k], ends[k + 1]]);
    }
    Ok(out)
}

/// The end of unknown `j`'s profile interval on `side` (-1 lower, +1 upper).
fn profile_end(
    model: &mut TrackModel,
    spec: &RunSpec,
    start: &Start<'_>,
    j: usize,
    side: f64,
) -> Result<f64> {
    let bound = if side < 0.0 {
        spec.lower[j]
    } else {
        spec.upper[j]
    };
    let half = start.half[j].unwrap_or(spec.scale[j]);
    let mut fixed = spec.clone();
    fixed.free.retain(|&k| k != j);
    let mut warm = start.x;
    let rise = |v: f64| -> Result<f64> {
        let end = profile_point(model, &mut fixed, &warm, j, v, start.max_iters)?;
        warm = end.x;
        Ok(2.0 * (end.cost - start.cost))
    };
    let search = Search {
        x0: start.x[j],
        half,
        bound,
        side,
        s2: start.s2,
        tq: start.tq,
    };
    search.end(rise)
}

/// One end's root search of the signed root z(v) = t.
struct Search {
    /// The minimum.
    x0: f64,
    /// The first step (the Wald half-width).
    half: f64,
    /// The bound on this side (may be infinite).
    bound: f64,
    /// -1 lower end, +1 upper end.
    side: f64,
    /// Residual variance s^2 (> 0).
    s2: f64,
    /// Student's quantile t.
    tq: f64,
}

impl Search {
    /// The end, given the rise D_j(v) - D(x^) of the profile deviance at v
    /// (a negative rise, a refit below the minimum, counts as 0). Secant
    /// steps on z in the distance d = |v - x0|, from (0, 0) and the Wald
    /// end, never more than doubling d nor shrinking it below a tenth.
    fn end(&self, mut rise: impl FnMut(f64) -> Result<f64>) -> Result<f64> {
        let (mut d_prev, mut z_prev) = (0.0, 0.0);
        let mut d = self.half;
        for _ in 0..PROFILE_STEPS {
            let at_bound = (self.x0 + self.side * d - self.bound) * self.side >= 0.0;
            if at_bound {
                d = (self.bound - self.x0) * self.side;
            }
            let v = self.x0 + self.side * d;
            let z = (rise(v)?.max(0.0) / self.s2).sqrt();
            if (at_bound && z <= self.tq) || (z - self.tq).abs() <= PROFILE_TOL * self.tq {
                return Ok(v);
            }
            let next = if z > z_prev {
                d_prev + (d - d_prev) * (self.tq - z_prev) / (z - z_prev)
            } else {
                2.0 * d
            };
            (d_prev, z_prev) = (d, z);
            d = next.clamp(0.1 * d, 2.0 * d);
        }
        Ok(self.x0 + self.side * d_prev)
    }
}

/// The best fit with unknown `j` held at `v`, from `warm`.
fn profile_point(
    model: &mut TrackModel,
    spec: &mut RunSpec,
    warm: &[f64; NX],
    j: usize,
    v: f64,
    max_iters: u64,
) -> Result<RunEnd> {
    spec.lower[j] = v;
    spec.upper[j] = v;
    let mut x = *warm;
    x[j] = v;
    if spec.free.is_empty() {
        return super::runs::fixed_end(model, spec, &x);
    }
    let end = run(model, None, spec, x, max_iters, None, Vec::new())?;
    Ok(end.unwrap_or(RunEnd {
        x,
        cost: f64::INFINITY,
        status: FitStatus::Stalled,
        iterations: 0,
        best_feasible: None,
    }))
}

/// The bootstrap refits: their unknowns (internal units), one per
/// replicate in replicate order, and how many did not converge.
pub(super) struct Bootstrap {
    /// Refitted unknowns of each replicate.
    pub(super) x: Vec<[f64; NX]>,
    /// Replicates whose refit did not converge (kept: dropping them
    /// would bias the spread toward easy replicates).
    pub(super) unconverged: usize,
}

/// `replicates` residual-bootstrap refits from `start` (module doc).
pub(super) fn bootstrap(
    model: &TrackModel,
    spec: &RunSpec,
    start: &Start<'_>,
    replicates: usize,
    seed: u64,
) -> Result<Bootstrap> {
    let n = start.r.len();
    let p = spec.free.len();
    let mean = start.r.iter().sum::<f64>() / n as f64;
    let inflate = (n as f64 / n.saturating_sub(p).max(1) as f64).sqrt();
    // r = model - data, so the noise is -r.
    let noise: Vec<f64> = start.r.iter().map(|r| -(r - mean) * inflate).collect();
    let fitted: Vec<f64> = model.data.iter().zip(start.r).map(|(d, r)| d + r).collect();
    let ends = (0..replicates)
        .into_par_iter()
        .map_init(
            || model.clone(),
            |m, b| {
                let mut rng = SplitMix64::keyed(seed, b as u64);
                for (zi, fi) in m.data.iter_mut().zip(&fitted) {
                    *zi = fi + noise[rng.below(n)];
                }
                if spec.free.is_empty() {
                    return super::runs::fixed_end(m, spec, &start.x);
                }
                let end = run(m, None, spec, start.x, start.max_iters, None, Vec::new())?;
                Ok(end.unwrap_or(RunEnd {
                    x: start.x,
                    cost: f64::NAN,
                    status: FitStatus::Stalled,
                    iterations: 0,
                    best_feasible: None,
                }))
            },
        )
        .collect::<Result<Vec<RunEnd>>>()?;
    Ok(Bootstrap {
        unconverged: ends
            .iter()
            .filter(|e| e.status != FitStatus::Converged)
            .count(),
        x: ends.into_iter().map(|e| e.x).collect(),
    })
}

impl Bootstrap {
    /// The percentile interval [q(0.025), q(0.975)] of unknown `j`
    /// (linear interpolation between order statistics).
    pub(super) fn percentile(&self, j: usize) -> [f64; 2] {
        let mut v: Vec<f64> = self.x.iter().map(|x| x[j]).collect();
        v.sort_by(f64::total_cmp);
        [quantile(&v, 0.025), quantile(&v, 0.975)]
    }
}

/// The q-quantile of sorted `v` (not empty), interpolating between order
/// statistics at (n - 1) q.
fn quantile(v: &[f64], q: f64) -> f64 {
    let at = (v.len() - 1) as f64 * q;
    let (lo, frac) = (at.floor() as usize, at.fract());
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + frac * (v[hi] - v[lo])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight line y = a + b t with noise: the profile deviance of b
    /// in closed form (a refitted), and the Wald interval by hand.
    #[test]
    fn profile_of_a_linear_model_is_the_wald_interval() {
        let mut rng = SplitMix64(7);
        let t: Vec<f64> = (0..40).map(|i| i as f64 / 4.0).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 + 0.3 * t + 0.2 * rng.normal())
            .collect();
        let n = t.len() as f64;
        let (tm, ym) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let stt: f64 = t.iter().map(|t| (t - tm).powi(2)).sum();
        let sty: f64 = t.iter().zip(&y).map(|(t, y)| (t - tm) * (y - ym)).sum();
        let b_hat = sty / stt;
        // D(b) = sum (y - a(b) - b t)^2 with a(b) = ym - b tm refitted.
        let dev = |b: f64| -> f64 {
            t.iter()
                .zip(&y)
                .map(|(t, y)| (y - (ym - b * tm) - b * t).powi(2))
                .sum()
        };
        let s2 = dev(b_hat) / (n - 2.0);
        let tq = 2.024_394_164; // Student's t, 38 degrees of freedom, 0.975.
        let wald = tq * (s2 / stt).sqrt();
        for (side, first) in [(-1.0, 0.5 * wald), (1.0, 3.0 * wald)] {
            let search = Search {
                x0: b_hat,
                half: first,
                bound: side * f64::INFINITY,
                side,
                s2,
                tq,
            };
            let end = search.end(|b| Ok(dev(b) - dev(b_hat))).unwrap();
            let want = b_hat + side * wald;
            assert!(
                (end - want).abs() <= 2e-3 * wald,
                "side {side}: profile end {end}, Wald end {want}"
            );
        }
        // A bound inside the interval is the end.
        let search = Search {
            x0: b_hat,
            half: wald,
            bound: b_hat + 0.5 * wald,
            side: 1.0,
            s2,
            tq,
        };
        let end = search.end(|b| Ok(dev(b) - dev(b_hat))).unwrap();
        assert_eq!(end, b_hat + 0.5 * wald);
    }

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let v: Vec<f64> = (0..=40).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.025), 1.0);
        assert_eq!(quantile(&v, 0.975), 39.0);
        assert_eq!(quantile(&[2.0, 4.0], 0.5), 3.0);
    }
}
