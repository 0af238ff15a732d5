//! The statistics of a fitted gait: the Wald covariance
//! s^2 (J' W J)^-1 from a thin SVD of the column-scaled Jacobian (faer),
//! the identifiability checks, and the [`FitSolution`] that reports them.

use super::ci::{self, CiMethod};
use super::model::{gait_of, strain_gait, TrackModel};
use super::report::{Ci95, Correlation, FitSolution};
use super::setup::to_file;
use super::sqp::{self, RunSpec};
use super::{Constraint, FitStatus, Loss, BINDING_TOL, NX, SHORT_NAMES, UNKNOWN_NAMES};
use crate::analysis::feasibility::GaitUncertainty;
use crate::error::Result;
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::Verdict;
use crate::model::skeleton::Skeleton;
use crate::model::track::Track;

/// Statistics at one gait.
struct Stats {
    ci95: [Option<[f64; 2]>; NX],
    corr_names: Vec<usize>,
    corr: Vec<Vec<f64>>,
    unidentified: Vec<usize>,
    /// RMS change of the fit (relative to the data's RMS variation) when
    /// the unknown moves by its natural scale and the others re-adjust.
    sensitivity: [Option<f64>; NX],
    /// Half-width of the 95% interval in natural scales.
    width: [Option<f64>; NX],
    /// Weighted residual variance s^2 (n - p degrees of freedom).
    s2: f64,
    /// Student's 97.5% quantile with n - p degrees of freedom.
    tq: f64,
    /// Covariance s^2 (J' W J)^-1 (internal units); zero rows for fixed
    /// and unidentified unknowns.
    cov: [[f64; NX]; NX],
}

/// Statistics at `x` from its residuals `r` and Jacobian `jac`.
fn statistics(model: &TrackModel, spec: &RunSpec, x: &[f64; NX], r: &[f64], jac: &[f64]) -> Stats {
    let n = model.len();
    let c2 = spec.c * spec.c;
    let omega: Vec<f64> = (0..n)
        .map(|i| model.weight[i] * spec.loss.rho(r[i] * r[i] / c2).1)
        .collect();
    let wsum: f64 = omega.iter().sum();
    let spread = weighted_spread(model, &omega, wsum);
    let mut active: Vec<usize> = spec.free.clone();
    let mut unidentified = Vec::new();
    let p_all = active.len();
    let dof = n.saturating_sub(p_all).max(1);
    let s2 = (0..n).map(|i| omega[i] * r[i] * r[i]).sum::<f64>() / dof as f64;
    let mut stats = Stats {
        ci95: [None; NX],
        corr_names: Vec::new(),
        corr: Vec::new(),
        unidentified: Vec::new(),
        sensitivity: [None; NX],
        width: [None; NX],
        s2,
        tq: 1.959963984540054,
        cov: [[0.0; NX]; NX],
    };
    let scale = |j: usize| spec.scale[j];
    let inv = identified_inverse(&omega, jac, &spec.scale, &mut active, &mut unidentified);
    unidentified.sort_unstable();
    stats.unidentified = unidentified;
    let Some(inv) = inv else {
        return stats;
    };
    let tq = statrs::distribution::StudentsT::new(0.0, 1.0, dof as f64)
        .map(|t| statrs::distribution::ContinuousCDF::inverse_cdf(&t, 0.975))
        .unwrap_or(1.959963984540054);
    stats.tq = tq;
    let p = active.len();
    for a in 0..p {
        let j = active[a];
        for b in 0..p {
            stats.cov[j][active[b]] = s2 * inv[a][b] * scale(j) * scale(active[b]);
        }
        let sd_scaled = (s2 * inv[a][a]).sqrt();
        let half = tq * sd_scaled * scale(j);
        stats.ci95[j] = Some([x[j] - half, x[j] + half]);
        stats.width[j] = Some(tq * sd_scaled);
        let rms_change = 1.0 / inv[a][a].sqrt() / wsum.max(f64::MIN_POSITIVE).sqrt();
        stats.sensitivity[j] = Some(if spread > 0.0 {
            rms_change / spread
        } else {
            f64::INFINITY
        });
    }
    stats.corr_names = active.clone();
    stats.corr = (0..p)
        .map(|a| {
            (0..p)
                .map(|b| inv[a][b] / (inv[a][a] * inv[b][b]).sqrt())
                .collect()
        })
        .collect();
    stats
}

/// The data's weighted RMS variation about each station's weighted mean
/// (mm): what a parameter's effect is compared with in its sensitivity.
fn weighted_spread(model: &TrackModel, omega: &[f64], wsum: f64) -> f64 {
    let n = model.len();
    let m = model.stations.fractions().len();
    let (mut sw, mut swd) = (vec![0.0; m], vec![0.0; m]);
    for i in 0..n {
        sw[model.station[i]] += omega[i];
        swd[model.station[i]] += omega[i] * model.data[i];
    }
    let spread = (0..n)
        .map(|i| {
            let s = model.station[i];
            omega[i] * (model.data[i] - swd[s] / sw[s].max(f64::MIN_POSITIVE)).powi(2)
        })
        .sum::<f64>()
        / wsum.max(f64::MIN_POSITIVE);
    spread.sqrt()
}

/// The inverse of J^T W J in the column-scaled unknowns `active`, after
/// dropping into `unidentified` every unknown the data cannot tell apart
/// from the others (a singular value below 1e-8 of the largest). None when
/// no unknown is left or the SVD fails.
fn identified_inverse(
    omega: &[f64],
    jac: &[f64],
    scale: &[f64; NX],
    active: &mut Vec<usize>,
    unidentified: &mut Vec<usize>,
) -> Option<Vec<Vec<f64>>> {
    let n = omega.len();
    loop {
        if active.is_empty() {
            return None;
        }
        let p = active.len();
        let js = faer::Mat::<f64>::from_fn(n, p, |i, a| {
            omega[i].sqrt() * jac[i * NX + active[a]] * scale[active[a]]
        });
        let Ok(svd) = js.thin_svd() else {
            // The SVD did not converge: no interval can be trusted.
            unidentified.extend(active.iter().copied());
            return None;
        };
        let sv: Vec<f64> = (0..p).map(|k| svd.S().column_vector()[k]).collect();
        let v = svd.V();
        let smax = sv.iter().copied().fold(0.0, f64::max);
        // Singular values of the column-scaled Jacobian this far below the
        // largest mean variances beyond 1e16 times the best-determined one.
        let tol = smax * 1e-8;
        let small: Vec<usize> = (0..p).filter(|&k| sv[k] <= tol).collect();
        if small.is_empty() || smax == 0.0 {
            if smax == 0.0 {
                unidentified.extend(active.iter().copied());
                return None;
            }
            let mut inv = vec![vec![0.0; p]; p];
            for a in 0..p {
                for b in 0..p {
                    inv[a][b] = (0..p)
                        .map(|k| v[(a, k)] * v[(b, k)] / (sv[k] * sv[k]))
                        .sum();
                }
            }
            return Some(inv);
        }
        let mut drop = Vec::new();
        for &k in &small {
            let (big, _) = (0..p).fold((0, 0.0), |(bi, bv), a| {
                if v[(a, k)].abs() > bv {
                    (a, v[(a, k)].abs())
                } else {
                    (bi, bv)
                }
            });
            drop.extend((0..p).filter(|&a| v[(a, k)].abs() > 0.05 || a == big));
        }
        drop.sort_unstable();
        drop.dedup();
        for &a in drop.iter().rev() {
            unidentified.push(active.remove(a));
        }
    }
}

/// Everything a solution needs besides its unknowns.
pub(super) struct Context<'s, 'a> {
    pub(super) skel: &'s Skeleton,
    pub(super) track: &'s Track,
    pub(super) constraint: Option<Constraint<'a>>,
    pub(super) strain_samples: usize,
    /// Interval method, bootstrap replicates and seed, refit iterations.
    pub(super) ci: CiMethod,
    pub(super) boot: usize,
    pub(super) seed: u64,
    pub(super) max_iters: u64,
}

/// A solution and the uncertainty of its gait.
pub(super) struct Solved {
    pub(super) solution: FitSolution,
    pub(super) uncertainty: GaitUncertainty,
}

/// The report of the gait `x`. `at_minimum` says that `x` is a minimum of
/// the loss (not held off one by the limits): only there are profile and
/// bootstrap intervals made, and the residuals checked for outliers.
#[allow(clippy::too_many_arguments)]
pub(super) fn solution(
    ctx: &Context<'_, '_>,
    model: &mut TrackModel,
    spec: &RunSpec,
    x: &[f64; NX],
    status: FitStatus,
    iterations: u64,
    at_minimum: bool,
    warnings: &mut Vec<String>,
) -> Result<Solved> {
    let n = model.len();
    let mut r = vec![0.0; n];
    let mut jac = vec![0.0; n * NX];
    model.eval(x, &mut r, Some(&mut jac))?;
    let cost = sqp::loss_cost(&r, &model.weight, spec.loss, spec.c);
    let rmse_mm = (r.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt() * model.chord;
    // A track that does not move is refused before any fit (setup::check).
    let nrmse = rmse_mm / ctx.track.peak_to_peak();
    let mut ws = Workspace::uniform(ctx.skel, ctx.strain_samples, EvalOptions::default())?;
    evaluate(ctx.skel, &mut ws, &strain_gait(x))?;
    let peak_strain = ws.max_peak_strain();
    let verdict = ctx
        .constraint
        .map(|c| Verdict::new(ctx.skel, &ws, c.limits));
    let stats = statistics(model, spec, x, &r, &jac);
    identification_warnings(spec, x, &stats, warnings);
    if at_minimum && spec.loss == Loss::Linear {
        warnings.extend(outlier_warning(&r, model.chord));
    }
    let method = if at_minimum { ctx.ci } else { CiMethod::Wald };
    let (ci95, uncertainty) = intervals(ctx, model, spec, x, cost, &r, &stats, method, warnings)?;
    let ci = |j: usize| ci95[j].map(|[a, b]| [to_file(j, a), to_file(j, b)]);
    let solution = FitSolution {
        theta_max_deg: x[0].to_degrees(),
        nc: x[1],
        ns: x[2],
        delta_deg: x[3].to_degrees(),
        phase: x[4],
        period_s: x[5],
        nrmse,
        rmse_mm,
        error_by_amplitude: 2.0 * nrmse,
        cost,
        status,
        feasible: verdict.as_ref().map(|v| v.feasible),
        active_regions: verdict
            .as_ref()
            .map(|v| v.binding_regions(BINDING_TOL))
            .unwrap_or_default(),
        peak_strain,
        ci95: Ci95 {
            theta_max_deg: ci(0),
            nc: ci(1),
            ns: ci(2),
            delta_deg: ci(3),
            phase: ci(4),
            period_s: ci(5),
        },
        ci_method: method,
        correlation: Correlation {
            names: stats
                .corr_names
                .iter()
                .map(|&j| UNKNOWN_NAMES[j].to_string())
                .collect(),
            matrix: stats.corr,
        },
        iterations,
        verdict,
    };
    Ok(Solved {
        solution,
        uncertainty,
    })
}

/// Warnings of unknowns the track does not identify, identifies poorly,
/// or that sit at a bound.
fn identification_warnings(
    spec: &RunSpec,
    x: &[f64; NX],
    stats: &Stats,
    warnings: &mut Vec<String>,
) {
    for &j in &stats.unidentified {
        warnings.push(format!(
            "{} is not identified by this track (the Jacobian is rank-deficient: the data fix only a combination of it with other unknowns); its ci95 is null and the others' are conditional on it. Fix it (--fix {}=VALUE) if you know it",
            UNKNOWN_NAMES[j], SHORT_NAMES[j]
        ));
    }
    for &j in &spec.free {
        let name = UNKNOWN_NAMES[j];
        let unit = to_file(j, spec.scale[j]);
        if let Some(s) = stats.sensitivity[j].filter(|&s| s < 0.02) {
            warnings.push(format!(
                "{name} is poorly identified: moving it by {unit:.3} changes the best-fit displacement by only {:.2}% of the data's RMS variation (after the other unknowns adjust); the skeleton barely responds to it here",
                100.0 * s
            ));
        } else if let Some(w) = stats.width[j].filter(|&w| w > 1.0) {
            warnings.push(format!(
                "{name} is poorly identified: its 95% interval is +/-{:.3}, wider than {unit:.3}",
                w * unit
            ));
        }
        for (bound, side) in [(spec.lower[j], "lower"), (spec.upper[j], "upper")] {
            if bound.is_finite() && (x[j] - bound).abs() <= 1e-9 * spec.scale[j].max(bound.abs()) {
                warnings.push(format!(
                    "{name} = {:.6} sits at its {side} bound: widen the bound if that is not meant",
                    to_file(j, x[j])
                ));
            }
        }
    }
}

/// The 95% intervals by `method` (internal units) and the gait's
/// uncertainty: the bootstrap refits, else Normal(x, Wald covariance).
#[allow(clippy::too_many_arguments)]
fn intervals(
    ctx: &Context<'_, '_>,
    model: &TrackModel,
    spec: &RunSpec,
    x: &[f64; NX],
    cost: f64,
    r: &[f64],
    stats: &Stats,
    method: CiMethod,
    warnings: &mut Vec<String>,
) -> Result<([Option<[f64; 2]>; NX], GaitUncertainty)> {
    let normal = GaitUncertainty::Normal {
        mean: gait_of(x),
        cov: (0..5).map(|a| stats.cov[a][..5].to_vec()).collect(),
    };
    let half: [Option<f64>; NX] =
        std::array::from_fn(|j| stats.ci95[j].map(|[a, b]| 0.5 * (b - a)));
    let start = ci::Start {
        x: *x,
        cost,
        r,
        s2: stats.s2,
        tq: stats.tq,
        half,
        max_iters: ctx.max_iters,
    };
    match method {
        CiMethod::Wald => Ok((stats.ci95, normal)),
        CiMethod::Profile => Ok((ci::profile(model, spec, &start)?, normal)),
        CiMethod::Bootstrap => {
            let boot = ci::bootstrap(model, spec, &start, ctx.boot, ctx.seed)?;
            if boot.unconverged > 0 {
                warnings.push(format!(
                    "{} of {} bootstrap refits did not converge within {} iterations; they are kept at their last iterate",
                    boot.unconverged, ctx.boot, ctx.max_iters
                ));
            }
            let ci = std::array::from_fn(|j| half[j].map(|_| boot.percentile(j)));
            let samples = boot.x.iter().map(gait_of).collect();
            Ok((ci, GaitUncertainty::Samples(samples)))
        }
    }
}

/// Robust residual scale over RMS below which [`outlier_warning`] warns.
const OUTLIER_RATIO: f64 = 0.67;

/// With least squares: a warning when the robust scale of the residuals
/// `r` (1.4826 x their median absolute value, sigma for Normal noise) is
/// below [`OUTLIER_RATIO`] of their RMS, the mark of a few large outliers
/// that least squares lets pull the fit.
fn outlier_warning(r: &[f64], chord: f64) -> Option<String> {
    let rms = (r.iter().map(|v| v * v).sum::<f64>() / r.len().max(1) as f64).sqrt();
    let robust = robust_scale(r) / 1.345;
    // Residuals at solver precision (a noise-free track) say nothing.
    (rms > 1e-7 && robust < OUTLIER_RATIO * rms).then(|| {
        format!(
            "the residuals have outliers: their robust scale (1.4826 x MAD) is {:.3} mm against an RMS of {:.3} mm, so a few samples pull the least-squares fit and its intervals; refit with --loss huber",
            robust * chord,
            rms * chord
        )
    })
}

/// Robust scale c (units of r): 1.345 * sigma, sigma = 1.4826 * the
/// median absolute residual (the residuals of a fit centre on zero).
pub(super) fn robust_scale(r: &[f64]) -> f64 {
    let mut a: Vec<f64> = r.iter().map(|v| v.abs()).collect();
    a.sort_by(f64::total_cmp);
    let mad = if a.is_empty() { 0.0 } else { a[a.len() / 2] };
    (1.345 * 1.4826 * mad).max(1e-12)
}
