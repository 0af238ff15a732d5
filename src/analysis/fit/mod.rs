//! Fitting gait inputs to a tracked fin-edge displacement, under strain limits.
//!
//! Russo et al. (2015, section 4.1.2, table 1, figures 4-5) chose their
//! inputs by matching the model's fin-edge displacement, normalized by
//! chord, to video at six chord stations; their errors normalized by
//! flapping amplitude were 4.3% (cownose) and 8.4% (Atlantic). This module
//! does that fit automatically.
//!
//! Unknowns: theta_max, Nc, Ns, delta, the phase offset (cycles) and the
//! period T (s); any subset can be fixed (a given period fixes T) and any
//! bounded. Sample i at time t_i has model phase t_i / T + phase, and
//! residual r_i = (z_model - z_i) / C (`model`). The objective is
//! F = 1/2 sum_i w_i c^2 rho(r_i^2 / c^2): w_i the likelihood when asked
//! (else 1), rho(z) = z (least squares), Huber (z for z <= 1, else
//! 2 sqrt(z) - 1) or soft-L1 (2 (sqrt(1 + z) - 1)), c the loss scale.
//! Robust losses enter Gauss-Newton as IRLS weights w_i rho'(r_i^2 / c^2);
//! for these concave rho the weighted quadratic majorizes the loss, so the
//! trust-region test on F stays valid. Without a given scale, c = 1.345
//! sigma with sigma = 1.4826 times the median absolute residual of the
//! least-squares fit; the robust runs start from the least-squares ends.
//!
//! Method: starting points from a screen (`screen`), then a trust-region
//! Gauss-Newton SQP with one clarabel QP a step (`sqp`), run in argmin's
//! `Executor` from each of the best few starts (a run that comes within
//! 0.01 natural units of an earlier start's minimum stops there). With strain limits, every link's linearized peak strain
//! (over 100 uniform samples a cycle, by default) enters each QP. When the
//! unconstrained best fit breaks a limit, the constrained SQP runs from
//! each unconstrained solution and the best gait within every limit is
//! returned, with the regions that bind and the unconstrained fit beside
//! it. The returned gait is checked by a fresh evaluation and
//! [`Verdict`](crate::model::regions::Verdict); it is called feasible only when the verdict says so.
//!
//! Uncertainty: Cov = s^2 (J' W J)^-1 at the returned gait, s^2 the
//! weighted residual variance with n - p degrees of freedom, from a thin
//! SVD of the column-scaled Jacobian (faer). The 95% intervals use
//! Student's t. Unknowns in the null space of a rank-deficient Jacobian are
//! reported as not identified (interval `null`), and the others' intervals
//! are then conditional on them. The intervals ignore the strain limits.

mod ci;
mod model;
mod quality;
mod report;
mod runs;
mod screen;
mod setup;
mod sqp;
mod stats;

pub use ci::CiMethod;
pub use model::{gait_of, margin_skeleton, TrackModel};
pub use report::{
    Ci95, Correlation, FitCurves, FitOutcome, FitReport, FitSolution, GaitCovariance, TrackSummary,
};
pub use sqp::{FitProgress, FitState, FitStep, BACKOFF};

use crate::analysis::feasibility::{
    feasible_probability, Feasibility, FeasibilitySettings, GaitUncertainty,
};
use crate::analysis::report::VerdictLine;
use crate::error::{Error, Result};
use crate::model::kinematics::{EvalOptions, Workspace};
use crate::model::regions::Limits;
use crate::model::skeleton::Skeleton;
use crate::model::track::Track;
use model::StrainModel;
use runs::{best_of, constrained, distinct, runs, RunEnd, Runner};
use serde::{Deserialize, Serialize};
use setup::Setup;
use sqp::RunSpec;
use stats::{robust_scale, solution, Context, Solved};

/// Number of unknowns: theta_max, Nc, Ns, delta, phase, period.
pub const NX: usize = 6;

/// Names of the unknowns in files, on the command line and in reports
/// (angles in degrees), in order.
pub const UNKNOWN_NAMES: [&str; NX] = [
    "theta_max_deg",
    "nc",
    "ns",
    "delta_deg",
    "phase",
    "period_s",
];

/// Short names accepted by `--fix` and `--bound`.
pub(crate) const SHORT_NAMES: [&str; NX] = ["theta_max", "nc", "ns", "delta", "phase", "period"];

/// Natural scale of each unknown (internal units): the trust-region unit,
/// and the step used to judge identifiability. Period: a fraction of T.
const SCALE: [f64; NX] = [
    0.017453292519943295,
    0.5,
    0.5,
    0.017453292519943295,
    0.1,
    0.05,
];

/// Robust-loss function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Loss {
    /// Least squares.
    #[default]
    Linear,
    /// Huber: quadratic within the scale, linear beyond.
    Huber,
    /// Soft L1: 2 (sqrt(1 + z) - 1), a smooth Huber; also read as
    /// `soft_l1`.
    #[serde(alias = "soft_l1")]
    #[value(alias = "soft_l1")]
    SoftL1,
}

impl Loss {
    /// The name files and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            Loss::Linear => "linear",
            Loss::Huber => "huber",
            Loss::SoftL1 => "soft-l1",
        }
    }

    /// (rho(z), rho'(z)) at z = (r / c)^2 >= 0.
    pub fn rho(self, z: f64) -> (f64, f64) {
        match self {
            Loss::Linear => (z, 1.0),
            Loss::Huber if z <= 1.0 => (z, 1.0),
            Loss::Huber => {
                let s = z.sqrt();
                (2.0 * s - 1.0, 1.0 / s)
            }
            Loss::SoftL1 => {
                let s = (1.0 + z).sqrt();
                (2.0 * (s - 1.0), 1.0 / s)
            }
        }
    }
}

/// How a fit ended. Not converging is a status, not an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitStatus {
    /// A stationary point (within the limits, when given) that explains
    /// the data.
    Converged,
    /// The solver converged, but the fit does not explain the data: its
    /// residual is far above the data's own noise level, or the period sits
    /// on a bound (a warning says which).
    PoorFit,
    /// The iteration limit came first.
    MaxIterations,
    /// The run ended without converging for another reason; with limits,
    /// the returned gait is then an earlier iterate that was within them.
    Stalled,
    /// The step QP failed repeatedly.
    NumericalError,
    /// No gait within the strain limits was found.
    Infeasible,
}

impl FitStatus {
    /// Snake-case name, as in the JSON.
    pub fn name(self) -> &'static str {
        match self {
            FitStatus::Converged => "converged",
            FitStatus::PoorFit => "poor_fit",
            FitStatus::MaxIterations => "max_iterations",
            FitStatus::Stalled => "stalled",
            FitStatus::NumericalError => "numerical_error",
            FitStatus::Infeasible => "infeasible",
        }
    }
}

/// One value per unknown, in file units (degrees for angles, cycles for
/// the phase, seconds for the period); keys as [`UNKNOWN_NAMES`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unknowns<T> {
    /// theta_max (deg); also read as `theta_max`.
    #[serde(alias = "theta_max")]
    pub theta_max_deg: Option<T>,
    /// Nc.
    pub nc: Option<T>,
    /// Ns.
    pub ns: Option<T>,
    /// delta (deg); also read as `delta`.
    #[serde(alias = "delta")]
    pub delta_deg: Option<T>,
    /// Phase offset (cycles).
    pub phase: Option<T>,
    /// Period (s); also read as `period`.
    #[serde(alias = "period")]
    pub period_s: Option<T>,
}

impl<T: Copy> Unknowns<T> {
    /// The value of unknown `j` (order of [`UNKNOWN_NAMES`]).
    pub fn get(&self, j: usize) -> Option<T> {
        [
            self.theta_max_deg,
            self.nc,
            self.ns,
            self.delta_deg,
            self.phase,
            self.period_s,
        ][j]
    }

    /// Sets the unknown named `name` (a long or short name).
    pub fn set(&mut self, name: &str, v: T) -> Result<()> {
        let j = unknown_index(name)?;
        *[
            &mut self.theta_max_deg,
            &mut self.nc,
            &mut self.ns,
            &mut self.delta_deg,
            &mut self.phase,
            &mut self.period_s,
        ][j] = Some(v);
        Ok(())
    }
}

/// Index of an unknown by long or short name.
pub(crate) fn unknown_index(name: &str) -> Result<usize> {
    UNKNOWN_NAMES
        .iter()
        .position(|n| *n == name)
        .or_else(|| SHORT_NAMES.iter().position(|n| *n == name))
        .ok_or_else(|| {
            Error::setting(
                name,
                format!(
                    "not an unknown of the fit: use one of {}",
                    SHORT_NAMES.join(", ")
                ),
            )
        })
}

/// Fit settings (the `[fit]` table of a problem file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FitSettings {
    /// Unknowns held fixed (file units). A fixed `period_s` is the given
    /// period; otherwise the period is fitted.
    pub fix: Unknowns<f64>,
    /// Bounds [lo, hi] (file units). Defaults: the gait inputs'
    /// [`crate::analysis::space::DEFAULT_BOUNDS`] (theta_max 0..10 deg,
    /// Nc 0..2.5, Ns -1..1, delta -10..10 deg), phase free, period 0.5..2
    /// times the periodogram's estimate.
    pub bounds: Unknowns<[f64; 2]>,
    /// Loss function.
    pub loss: Loss,
    /// Loss scale c (mm); default from the least-squares residuals.
    pub loss_scale_mm: Option<f64>,
    /// Weight samples by their tracking likelihood.
    pub likelihood_weights: bool,
    /// Screened starts refined by Gauss-Newton.
    pub starts: usize,
    /// Iteration limit of each run.
    pub max_iters: u64,
    /// Samples per cycle of the strain check.
    pub strain_samples: usize,
    /// How the 95% intervals are made.
    pub ci: CiMethod,
    /// Bootstrap replicates (`ci = "bootstrap"`), at least 20.
    pub boot: usize,
    /// Seed of the bootstrap's resampling.
    pub seed: u64,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            fix: Unknowns::default(),
            bounds: Unknowns::default(),
            loss: Loss::Linear,
            loss_scale_mm: None,
            likelihood_weights: false,
            starts: 3,
            max_iters: 100,
            strain_samples: 100,
            ci: CiMethod::Wald,
            boot: 200,
            seed: 1,
        }
    }
}

/// Strain limits the fit must respect.
#[derive(Debug, Clone, Copy)]
pub struct Constraint<'a> {
    /// Per-link limits at the chosen level, with the regions they came
    /// from.
    pub limits: &'a Limits,
}

/// Fewest cycles a track must span for the period to be fitted.
pub(crate) const MIN_CYCLES: f64 = 1.5;

/// A region binds when its worst link is within this of its limit (strain
/// fraction: 0.1 percentage point).
pub const BINDING_TOL: f64 = 1e-3;

/// Fits gait inputs to `track` on `skel`, within `constraint` when given.
///
/// Errors: bad settings, a track too small for the free unknowns, or a
/// period that cannot be estimated (give it). How the solve ended is in
/// the report's `status`.
///
/// ```
/// use raygait::analysis::fit::{fit_track, FitSettings};
/// use raygait::io::skeleton::read_skeleton;
/// use raygait::model::skeleton::SkeletonOptions;
/// use raygait::io::track::read_track;
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
/// // Synthetic, made with theta_max 1.45 deg, Nc 0.2 (see its header).
/// let track = read_track(&root.join("data/tracks/cownose.csv"), None)?;
/// let mut settings = FitSettings::default();
/// settings.fix.period_s = Some(1.0);
/// let outcome = fit_track(&skel, &track, None, &settings)?;
/// assert!((outcome.gait.theta_max.to_degrees() - 1.45).abs() < 0.05);
/// assert!((outcome.gait.nc - 0.2).abs() < 0.05);
/// # Ok::<(), raygait::error::Error>(())
/// ```
pub fn fit_track(
    skel: &Skeleton,
    track: &Track,
    constraint: Option<Constraint<'_>>,
    settings: &FitSettings,
) -> Result<FitOutcome> {
    fit_track_with(skel, track, constraint, settings, None)
}

/// [`fit_track`], handing every solver step to `progress` when given.
///
/// ```
/// use raygait::analysis::fit::{fit_track_with, FitProgress, FitSettings};
/// use raygait::io::skeleton::read_skeleton;
/// use raygait::model::skeleton::SkeletonOptions;
/// use raygait::io::track::read_track;
/// use std::sync::{atomic::{AtomicUsize, Ordering}, Arc};
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
/// let track = read_track(&root.join("data/tracks/cownose.csv"), None)?;
/// let steps = Arc::new(AtomicUsize::new(0));
/// let seen = steps.clone();
/// let progress: FitProgress = Arc::new(move |_| {
///     seen.fetch_add(1, Ordering::Relaxed);
/// });
/// let mut settings = FitSettings::default();
/// settings.starts = 1;
/// settings.fix.period_s = Some(1.0);
/// let outcome = fit_track_with(&skel, &track, None, &settings, Some(progress))?;
/// assert!(steps.load(Ordering::Relaxed) as u64 >= outcome.report.fit.iterations);
/// # Ok::<(), raygait::error::Error>(())
/// ```
pub fn fit_track_with(
    skel: &Skeleton,
    track: &Track,
    constraint: Option<Constraint<'_>>,
    settings: &FitSettings,
    progress: Option<FitProgress>,
) -> Result<FitOutcome> {
    setup::check(skel, track, constraint, settings)?;
    let setup = Setup::new(track, settings)?;
    let mut model = TrackModel::new(skel, track, settings.likelihood_weights)?;
    setup.check_samples(model.len())?;
    let runner = Runner {
        max_iters: settings.max_iters,
        progress: progress.as_ref(),
    };
    let free = unconstrained(&mut model, &setup, settings, &runner)?;
    let spec = &free.spec;
    let unc = best_of(&free.ends)?;
    let ctx = Context {
        skel,
        track,
        constraint,
        strain_samples: settings.strain_samples,
        ci: settings.ci,
        boot: settings.boot,
        seed: settings.seed,
        max_iters: settings.max_iters,
    };
    let unc_x = setup.wrap(unc.x);
    let mut warnings: Vec<String> = track.warnings.clone();
    let mut unc_warnings = Vec::new();
    let mut unc_sol = solution(
        &ctx,
        &mut model,
        spec,
        &unc_x,
        unc.status,
        unc.iterations,
        true,
        &mut unc_warnings,
    )?;
    // Whether the model explains the data is a question for the fit that
    // ignores the limits: the limits may keep the other one far from it.
    judge_quality(track, spec, &mut unc_sol.solution, &mut unc_warnings);
    let (chosen_x, status, iterations) = match constraint {
        Some(c) if unc_sol.solution.feasible == Some(false) => {
            let mut strain = StrainModel::new(skel, c.limits, settings.strain_samples)?;
            let (x, status, iterations) =
                constrained(&mut model, &mut strain, spec, &free.ends, &runner)?;
            warnings.extend(
                unc_warnings
                    .iter()
                    .map(|w| format!("unconstrained fit: {w}")),
            );
            (setup.wrap(x), status, iterations)
        }
        _ => {
            warnings.append(&mut unc_warnings);
            (unc_x, unc.status, unc.iterations)
        }
    };
    let chosen = if chosen_x == unc_x {
        None
    } else {
        let held_off = solution(
            &ctx,
            &mut model,
            spec,
            &chosen_x,
            status,
            iterations,
            false,
            &mut warnings,
        )?;
        Some(held_off)
    };
    let Solved {
        solution: mut fit,
        uncertainty,
    } = chosen.unwrap_or_else(|| Solved {
        solution: unc_sol.solution.clone(),
        uncertainty: unc_sol.uncertainty.clone(),
    });
    if fit.feasible == Some(false) {
        fit.status = FitStatus::Infeasible;
    }
    let feasibility = match constraint {
        Some(c) => Some(feasibility(skel, c, settings, &uncertainty)?),
        None => None,
    };
    let verdict_line = match (&feasibility, constraint, fit.feasible) {
        (Some(f), Some(c), Some(ok)) => Some(VerdictLine::new(ok, c.limits.level, f)),
        _ => None,
    };
    let report = FitReport {
        fit,
        unconstrained: constraint.map(|_| unc_sol.solution),
        level: constraint.map(|c| c.limits.level),
        loss: settings.loss,
        loss_scale_mm: free.loss_scale_mm,
        likelihood_weights: settings.likelihood_weights,
        fixed: setup.fixed_names(),
        warnings,
        track: TrackSummary::new(track, chosen_x[5]),
        starts: free.starts,
        minima: free.minima,
        gait_covariance: GaitCovariance::new(&uncertainty),
        feasibility,
        verdict_line,
    };
    Ok(FitOutcome {
        gait: gait_of(&chosen_x),
        period_s: chosen_x[5],
        unconstrained: constraint.map(|_| (gait_of(&unc_x), unc_x[5])),
        uncertainty,
        report,
    })
}

/// Marks a converged fit whose model does not explain the track as a poor
/// fit, saying why in `warnings`.
fn judge_quality(track: &Track, spec: &RunSpec, fit: &mut FitSolution, warnings: &mut Vec<String>) {
    let period_bounds = spec
        .free
        .contains(&5)
        .then(|| [spec.lower[5], spec.upper[5]]);
    if fit.status == FitStatus::Converged {
        if let Some(why) = quality::unexplained(track, fit, period_bounds) {
            warnings.push(why);
            fit.status = FitStatus::PoorFit;
        }
    }
}

/// The probability that the gait of `uncertainty` holds under the regions
/// of `c`, its strain sampled as the limits' check samples it.
fn feasibility(
    skel: &Skeleton,
    c: Constraint<'_>,
    settings: &FitSettings,
    uncertainty: &GaitUncertainty,
) -> Result<Feasibility> {
    let ws = Workspace::uniform(skel, settings.strain_samples, EvalOptions::default())?;
    let fs = FeasibilitySettings {
        seed: settings.seed,
        ..FeasibilitySettings::default()
    };
    feasible_probability(skel, &ws, c.limits.regions(), uncertainty, &fs)
}

/// The stages of a fit that ignore the strain limits.
struct Unconstrained {
    /// The run specification of the last stage (its loss and scale).
    spec: RunSpec,
    /// The last stage's ends, best first.
    ends: Vec<RunEnd>,
    /// Screened starts refined.
    starts: usize,
    /// Distinct least-squares minima.
    minima: usize,
    /// Loss scale used (mm); `None` for least squares.
    loss_scale_mm: Option<f64>,
}

/// Least squares from the screened starts, then, for a robust loss, the
/// robust runs from the distinct least-squares ends.
fn unconstrained(
    model: &mut TrackModel,
    setup: &Setup,
    settings: &FitSettings,
    runner: &Runner<'_>,
) -> Result<Unconstrained> {
    let mut scale = SCALE;
    scale[5] *= setup.x[5];
    let mut spec = RunSpec {
        free: setup.free(),
        lower: setup.lower,
        upper: setup.upper,
        scale,
        loss: Loss::Linear,
        c: 1.0,
        radius: 1.0,
    };
    let screen_spec = screen::ScreenSpec {
        x: setup.x,
        free: setup.free,
        lower: setup.lower,
        upper: setup.upper,
    };
    let starts = screen::starts(model, &screen_spec, settings.starts)?;
    let mut ends = runs(model, None, &spec, &starts, runner, "least-squares")?;
    let minima = distinct(&ends, &spec).len();
    let mut loss_scale_mm = None;
    if settings.loss != Loss::Linear {
        let best = best_of(&ends)?;
        spec.c = match settings.loss_scale_mm {
            Some(mm) => mm / model.chord,
            None => {
                let mut r = vec![0.0; model.len()];
                model.eval(&best.x, &mut r, None)?;
                robust_scale(&r)
            }
        };
        spec.loss = settings.loss;
        loss_scale_mm = Some(spec.c * model.chord);
        let from = distinct(&ends, &spec);
        ends = runs(model, None, &spec, &from, runner, "robust")?;
    }
    ends.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    Ok(Unconstrained {
        spec,
        ends,
        starts: starts.len(),
        minima,
        loss_scale_mm,
    })
}
