//! The solver runs of one fit: each start through argmin's `Executor` and
//! the trust-region SQP, the distinct minima they reach, and the best gait
//! within the strain limits.

use super::model::{StrainModel, TrackModel};
use super::sqp::{self, FitProblem, Progress, RunSpec};
use super::{FitProgress, FitStatus, NX};
use crate::error::{Error, Result};
use crate::solvers::sqp::{SqpStatus, TrustRegionSqp};
use argmin::core::observers::ObserverMode;
use argmin::core::Executor;

/// One run's end.
#[derive(Debug, Clone, Copy)]
pub(super) struct RunEnd {
    pub(super) x: [f64; NX],
    pub(super) cost: f64,
    pub(super) status: FitStatus,
    pub(super) iterations: u64,
    pub(super) best_feasible: Option<([f64; NX], f64)>,
}

pub(super) fn run(
    model: &mut TrackModel,
    strain: Option<&mut StrainModel<'_>>,
    spec: &RunSpec,
    x0: [f64; NX],
    max_iters: u64,
    progress: Option<Progress>,
    known: Vec<[f64; NX]>,
) -> Result<Option<RunEnd>> {
    let constrained = strain.is_some();
    let problem = FitProblem::new(model, strain, spec, x0, known);
    let lo = spec.free_of(&spec.lower);
    let hi = spec.free_of(&spec.upper);
    let scale = spec.free_of(&spec.scale);
    let settings = spec.sqp_settings(max_iters);
    let solver = TrustRegionSqp::new(&problem, &lo, &hi, Some(&scale), &settings)?;
    let mut exec = Executor::new(problem, solver)
        .configure(|s| s.param(spec.free_of(&x0)).max_iters(max_iters));
    if let Some(observer) = progress {
        exec = exec.add_observer(observer, ObserverMode::Always);
    }
    let res = exec
        .run()
        .map_err(|e| Error::setting("fit", format!("the solver could not start: {e}")))?;
    let end = res.solver.result(&res.state);
    if res.problem.problem.is_some_and(|p| p.joined) {
        return Ok(None);
    }
    let status = match end.status {
        SqpStatus::Solved => FitStatus::Converged,
        SqpStatus::MaxIterations => FitStatus::MaxIterations,
        SqpStatus::Infeasible => FitStatus::Infeasible,
        SqpStatus::NumericalError if end.f.is_nan() => {
            return Err(Error::setting(
                "fit",
                "the solver could not start: the model refused the start point",
            ))
        }
        SqpStatus::NumericalError => FitStatus::NumericalError,
        SqpStatus::Stopped => FitStatus::Stalled,
    };
    Ok(Some(RunEnd {
        x: spec.full(&x0, &end.x),
        cost: end.f,
        status,
        iterations: end.iterations as u64,
        best_feasible: end
            .best_feasible
            .filter(|_| constrained)
            .map(|(y, f)| (spec.full(&x0, &y), f)),
    }))
}

/// What every solver run of one fit shares.
pub(super) struct Runner<'p> {
    pub(super) max_iters: u64,
    pub(super) progress: Option<&'p FitProgress>,
}

/// Runs the solver from each of `starts` (the start itself when nothing is
/// free). A run that joins an earlier one's minimum adds no end.
pub(super) fn runs(
    model: &mut TrackModel,
    mut strain: Option<&mut StrainModel<'_>>,
    spec: &RunSpec,
    starts: &[[f64; NX]],
    runner: &Runner<'_>,
    stage: &str,
) -> Result<Vec<RunEnd>> {
    let mut ends = Vec::with_capacity(starts.len());
    for (i, x0) in starts.iter().enumerate() {
        if spec.free.is_empty() {
            ends.push(fixed_end(model, spec, x0)?);
            continue;
        }
        let progress = runner.progress.map(|report| Progress {
            label: format!("{stage} start {}", i + 1),
            report: report.clone(),
        });
        let known = ends.iter().map(|e: &RunEnd| e.x).collect();
        let end = run(
            model,
            strain.as_deref_mut(),
            spec,
            *x0,
            runner.max_iters,
            progress,
            known,
        )?;
        ends.extend(end);
    }
    Ok(ends)
}

/// The best gait within the limits from constrained runs started at each
/// unconstrained end: (unknowns, status, iterations). Without any, the
/// least violating end, with status `Infeasible`.
pub(super) fn constrained(
    model: &mut TrackModel,
    strain: &mut StrainModel<'_>,
    spec: &RunSpec,
    ends: &[RunEnd],
    runner: &Runner<'_>,
) -> Result<([f64; NX], FitStatus, u64)> {
    let runs = runs(
        model,
        Some(strain),
        spec,
        &distinct(ends, spec),
        runner,
        "constrained",
    )?;
    let mut best: Option<RunEnd> = None;
    let mut least_bad: Option<(f64, RunEnd)> = None;
    let mut eps = vec![0.0; strain.links()];
    let mut grad = vec![0.0; strain.links() * NX];
    for end in runs {
        match end.best_feasible {
            // The run's own point may sit just outside the backed-off
            // limits (its status then says infeasible) while an iterate
            // within the exact limits has a lower cost: that iterate is the
            // answer of a run that converged.
            Some((x, cost)) => {
                if best.is_none_or(|b| cost < b.cost) {
                    let status = if end.status == FitStatus::Infeasible {
                        FitStatus::Converged
                    } else {
                        end.status
                    };
                    best = Some(RunEnd {
                        x,
                        cost,
                        status,
                        iterations: end.iterations,
                        best_feasible: end.best_feasible,
                    });
                }
            }
            None => {
                strain.eval(&end.x, &mut eps, &mut grad)?;
                let worst = eps
                    .iter()
                    .zip(&strain.limits.link)
                    .map(|(e, l)| e / l)
                    .fold(f64::NEG_INFINITY, f64::max);
                if least_bad.is_none_or(|(w, _)| worst < w) {
                    least_bad = Some((worst, end));
                }
            }
        }
    }
    match (best, least_bad) {
        (Some(b), _) => Ok((b.x, b.status, b.iterations)),
        (None, Some((_, e))) => Ok((e.x, FitStatus::Infeasible, e.iterations)),
        (None, None) => Err(Error::setting("fit", "no constrained run")),
    }
}

/// A "run" with every unknown fixed: the start itself.
pub(super) fn fixed_end(model: &mut TrackModel, spec: &RunSpec, x: &[f64; NX]) -> Result<RunEnd> {
    let mut r = vec![0.0; model.len()];
    model.eval(x, &mut r, None)?;
    Ok(RunEnd {
        x: *x,
        cost: sqp::loss_cost(&r, &model.weight, spec.loss, spec.c),
        status: FitStatus::Converged,
        iterations: 0,
        best_feasible: None,
    })
}

/// The ends' unknowns, best first, without repeats: starts that reached
/// the same minimum (within 1e-4 natural units, phase modulo 1) would only
/// repeat the next stage's work.
pub(super) fn distinct(ends: &[RunEnd], spec: &RunSpec) -> Vec<[f64; NX]> {
    let mut sorted: Vec<RunEnd> = ends.to_vec();
    sorted.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let mut out: Vec<[f64; NX]> = Vec::new();
    for e in sorted {
        let same = |x: &[f64; NX]| {
            (0..NX).all(|j| {
                let mut d = (x[j] - e.x[j]).abs();
                if j == 4 {
                    d = d.rem_euclid(1.0).min(1.0 - d.rem_euclid(1.0));
                }
                d <= 1e-4 * spec.scale[j]
            })
        };
        if !out.iter().any(same) {
            out.push(e.x);
        }
    }
    out
}

pub(super) fn best_of(ends: &[RunEnd]) -> Result<RunEnd> {
    ends.iter()
        .copied()
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
        .ok_or_else(|| Error::setting("fit", "the screen found no starting point"))
}
