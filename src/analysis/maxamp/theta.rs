//! The one-dimensional solve in theta_max: scan upward to the first point
//! over a limit, Brent on sqrt(max strain/limit) - 1 for the boundary, and a
//! golden-section search for the largest amplitude before it (see the
//! `maxamp` module doc).

use super::{GaitSpace, MaxAmpSettings, Model, Status};
use crate::error::{Error, Result};
use crate::model::kinematics::{evaluate, Workspace};
use crate::solvers::bracket::{self, brent_boundary, golden_max};

/// What limits a one-dimensional answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThetaLimit {
    /// The strain limit of this link (index into `Skeleton::links`).
    Strain(usize),
    /// theta_max reached its upper bound with every link within its limit.
    UpperBound,
    /// The probability that the fin holds fell to the confidence asked
    /// ([`super::largest_theta_at_confidence`]).
    Confidence,
}

/// The answer of [`largest_theta`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThetaSolution {
    /// How it ended. `Infeasible`: the lower bound is already over a limit.
    pub status: Status,
    /// The largest feasible theta_max (rad): the end of the feasible
    /// interval containing the lower bound.
    pub theta_max: f64,
    /// Amplitude (mm) there.
    pub amplitude: f64,
    /// theta_max (rad) of the largest amplitude over the interval.
    pub best_theta: f64,
    /// That largest amplitude (mm).
    pub best_amplitude: f64,
    /// What ends the interval.
    pub limit: ThetaLimit,
    /// The link with the largest strain/limit at `theta_max`, and the ratio.
    pub worst: (usize, f64),
    /// Model evaluations used.
    pub evaluations: usize,
}

/// One evaluated point of the one-dimensional search.
#[derive(Debug, Clone, Copy)]
pub(super) struct Probe {
    /// theta_max (rad).
    pub(super) t: f64,
    /// The boundary function: <= 0 inside the interval.
    pub(super) q: f64,
    /// Amplitude (mm) at the target.
    pub(super) amp: f64,
    /// The worst link and its strain/limit.
    pub(super) worst: (usize, f64),
}

impl bracket::Probe for Probe {
    fn at(&self) -> f64 {
        self.t
    }
    fn value(&self) -> f64 {
        self.q
    }
}

/// The largest feasible theta_max at the other inputs of `x` (library
/// units; `x[0]` is ignored), theta_max within [lo, hi] (rad, 0 <= lo <=
/// hi <= 90 deg), and the largest amplitude on [lo, that theta_max].
///
/// `ws` must have been built from the model's skeleton (no derivatives
/// needed). See the module doc for the method and what it guarantees.
///
/// ```
/// use raygait::analysis::maxamp::largest_theta;
/// use raygait::prelude::*;
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
/// let regions = RegionSet::read(&root.join("data/regions/cownose.toml"))?;
/// let limits = Limits::new(&skel, &regions, 0.0)?;
/// let model = MaxAmpModel::new(&skel, &limits, Target::Tip)?;
/// let space = GaitSpace::builder()
///     .fix(Param::Nc, 0.2)
///     .fix(Param::Ns, 0.2)
///     .fix(Param::Delta, Deg(0.5))
///     .free(Param::ThetaMax, Deg(0.0)..=Deg(10.0))
///     .build()?;
/// let s = MaxAmpSettings::default();
/// let mut ws = Workspace::uniform(&skel, s.steps, EvalOptions::default())?;
/// let t = Param::ThetaMax.index();
/// let sol = largest_theta(&model, &mut ws, &space, &space.base(), space.lo[t], space.hi[t], &s)?;
/// // On the boundary: feasible at the answer, over a limit just past it.
/// let feasible_at = |theta: f64, ws: &mut Workspace| -> raygait::Result<bool> {
///     let mut x = space.base();
///     x[t] = theta;
///     evaluate(&skel, ws, &space.gait(&x))?;
///     Ok(Verdict::new(&skel, ws, &limits).feasible)
/// };
/// assert!(feasible_at(sol.theta_max, &mut ws)?);
/// assert!(!feasible_at(sol.theta_max + 1e-3_f64.to_radians(), &mut ws)?);
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn largest_theta(
    model: &Model,
    ws: &mut Workspace,
    space: &GaitSpace,
    x: &[f64; 4],
    lo: f64,
    hi: f64,
    s: &MaxAmpSettings,
) -> Result<ThetaSolution> {
    check_theta_bounds(lo, hi)?;
    let evals = std::cell::Cell::new(0);
    let mut probe = |t: f64| -> Result<Option<Probe>> {
        let mut xt = *x;
        xt[0] = t;
        let gait = space.gait(&xt);
        evals.set(evals.get() + 1);
        evaluate(model.skel, ws, &gait)?;
        let worst = model.worst_link(ws);
        let (amp, _, _) = model.amplitude(ws);
        if !(worst.1.is_finite() && amp.is_finite()) {
            return Ok(None);
        }
        Ok(Some(Probe {
            t,
            q: worst.1.max(0.0).sqrt() - 1.0,
            amp,
            worst,
        }))
    };
    let mut x0 = *x;
    x0[0] = lo;
    let rest = space.gait(&x0);
    // theta_max = delta = 0 is the flat rest pose: no strain, no motion.
    let first = if rest.theta_max == 0.0 && rest.delta == 0.0 {
        Some(Probe {
            t: lo,
            q: -1.0,
            amp: 0.0,
            worst: (0, 0.0),
        })
    } else {
        probe(lo)?
    };
    let bounds = (lo, hi);
    let mut sol = interval_end(&mut probe, first, bounds, s, |p| {
        ThetaLimit::Strain(p.worst.0)
    })?;
    sol.evaluations = evals.get();
    Ok(sol)
}

/// The one-dimensional search of the module doc on any boundary function:
/// from `first` (the probe at the lower bound `lo`; `None` when not
/// finite) scan up to `hi`, refine the first crossing of `q = 0` by Brent, and find the
/// largest amplitude on the interval. `limit` names what ends the interval
/// at the boundary point. The solution's `evaluations` is left 0 for the
/// caller, who counts the probes.
pub(super) fn interval_end(
    probe: &mut impl FnMut(f64) -> Result<Option<Probe>>,
    first: Option<Probe>,
    (lo, hi): (f64, f64),
    s: &MaxAmpSettings,
    limit: impl Fn(&Probe) -> ThetaLimit,
) -> Result<ThetaSolution> {
    let step = s.scan_step_deg.to_radians();
    let tol = s.theta_tol_deg.to_radians();
    let numerical_error = |t: f64| ThetaSolution {
        status: Status::NumericalError,
        theta_max: t,
        amplitude: f64::NAN,
        best_theta: t,
        best_amplitude: f64::NAN,
        limit: ThetaLimit::UpperBound,
        worst: (0, f64::NAN),
        evaluations: 0,
    };
    let Some(first) = first else {
        return Ok(numerical_error(lo));
    };
    if first.q > 0.0 {
        return Ok(ThetaSolution {
            status: Status::Infeasible,
            theta_max: first.t,
            amplitude: first.amp,
            best_theta: first.t,
            best_amplitude: first.amp,
            limit: limit(&first),
            worst: first.worst,
            evaluations: 0,
        });
    }
    let Some((mut feasible, over)) = scan_up(probe, first, step, hi)? else {
        return Ok(numerical_error(lo));
    };
    let last = feasible[feasible.len() - 1];
    let (end, limit) = match over {
        None => (last, ThetaLimit::UpperBound),
        Some(b) => match brent_boundary(probe, last, b, tol)? {
            Some((a, extra)) => {
                feasible.extend(extra);
                (a, limit(&a))
            }
            None => return Ok(numerical_error(lo)),
        },
    };
    feasible.retain(|p| p.t <= end.t);
    feasible.sort_by(|a, b| a.t.total_cmp(&b.t));
    let Some(best) = best_amplitude(probe, &feasible, tol)? else {
        return Ok(numerical_error(lo));
    };
    Ok(ThetaSolution {
        status: Status::Solved,
        theta_max: end.t,
        amplitude: end.amp,
        best_theta: best.0,
        best_amplitude: best.1,
        limit,
        worst: end.worst,
        evaluations: 0,
    })
}

/// Refuses theta_max bounds (rad) outside 0 <= lo <= hi <= 90 deg.
pub(super) fn check_theta_bounds(lo: f64, hi: f64) -> Result<()> {
    if !(0.0 <= lo && lo <= hi && hi <= std::f64::consts::FRAC_PI_2) {
        return Err(Error::setting(
            "theta_max bounds",
            "need 0 <= lower <= upper <= 90 degrees",
        ));
    }
    Ok(())
}

/// The scan from `first` upward in steps of `step` to `hi`: the feasible
/// points in order and the first point over a limit, if any; `None` when a
/// probe is not finite.
fn scan_up(
    probe: &mut impl FnMut(f64) -> Result<Option<Probe>>,
    first: Probe,
    step: f64,
    hi: f64,
) -> Result<Option<(Vec<Probe>, Option<Probe>)>> {
    let mut feasible = vec![first];
    let mut last = first;
    while last.t < hi {
        let t = (last.t + step).min(hi);
        let Some(p) = probe(t)? else {
            return Ok(None);
        };
        if p.q > 0.0 {
            return Ok(Some((feasible, Some(p))));
        }
        feasible.push(p);
        last = p;
    }
    Ok(Some((feasible, None)))
}

/// The largest amplitude (theta_max, mm) over `feasible` (sorted by t).
/// The amplitude usually grows up to the boundary; where the margin curls
/// over it peaks inside the interval, and the peak is refined around the
/// best evaluated point. `None` when a probe is not finite.
fn best_amplitude(
    probe: &mut impl FnMut(f64) -> Result<Option<Probe>>,
    feasible: &[Probe],
    tol: f64,
) -> Result<Option<(f64, f64)>> {
    let ib = (0..feasible.len())
        .max_by(|&i, &j| feasible[i].amp.total_cmp(&feasible[j].amp))
        .unwrap_or(0);
    let mut best = (feasible[ib].t, feasible[ib].amp);
    if ib + 1 < feasible.len() {
        let a = feasible[ib.saturating_sub(1)].t;
        let b = feasible[ib + 1].t;
        let score = |p: &Probe| if p.q <= 0.0 { p.amp } else { f64::NEG_INFINITY };
        match golden_max(probe, score, a, b, tol)? {
            Some(p) if p.q <= 0.0 && p.amp > best.1 => best = (p.t, p.amp),
            Some(_) => {}
            None => return Ok(None),
        }
    }
    Ok(Some(best))
}
