//! The trade-off between thrust and efficiency over the feasible gaits of
//! one skeleton at one flow (issue 17 section 3): the Pareto front of mean
//! thrust T against Froude efficiency eta, by the epsilon-constraint method.
//!
//! Over the gait space, with every strain limit a constraint,
//!
//!   T_max   = max T                      (the thrust end),
//!   eta_max = max eta, at thrust T_e     (the efficiency end),
//!   eta(t)  = max eta  s.t.  T >= t      for t in (T_e, T_max),
//!
//! each solved by [`maximize_goal`] (the one search: grid seeds, the 1-D
//! solve in theta_max, the trust-region SQP, the compass search), the
//! floor as one more constraint ([`Goal::with_thrust_floor`]). The floors
//! are evenly spaced between T_e and T_max. Every answer is a feasible gait;
//! the front is the answers no other answer dominates (more thrust and
//! more efficiency), sorted by thrust: thrust rises and efficiency falls
//! along it. The answers are local maxima of a non-convex problem; the
//! tests hold them against brute-force scans of the feasible set.

use super::{
    maximize_goal, GaitSpace, Goal, MaxAmpResult, MaxAmpSettings, Model, Objective, Status,
};
use crate::analysis::hydro::FlowConditions;
use crate::error::{Error, Result};
use crate::model::gait::GaitDeg;
use crate::solvers::progress::{Counter, OnProgress};
use serde::Serialize;

/// Most points of one front.
pub const MAX_PARETO_POINTS: usize = 200;

/// One point of the front: a feasible gait and its estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoPoint {
    /// Mean thrust (N).
    pub thrust_n: f64,
    /// Froude efficiency.
    pub efficiency: f64,
    /// Mean input power (W).
    pub power_w: f64,
    /// Strouhal number.
    pub strouhal: f64,
    /// The thrust floor of its solve (N); `null` at the two ends.
    pub thrust_floor_n: Option<f64>,
    /// The gait (degrees, cycles).
    pub gait: GaitDeg,
    /// The region whose limit binds, if one does.
    pub binding_region: Option<String>,
    /// How its solve ended: `solved`, `max_iterations`, or
    /// `numerical_error` where the SQP stopped short and the point is the
    /// best feasible gait the search found.
    pub status: Status,
}

/// The front, with what it cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoFront {
    /// The flow.
    pub flow: FlowConditions,
    /// The non-dominated points, by increasing thrust.
    pub points: Vec<ParetoPoint>,
    /// Solves run (the two ends and one per floor).
    pub solves: usize,
    /// Solves that gave no feasible gait meeting their floor.
    pub failed: usize,
    /// Model evaluations over all solves.
    pub evaluations: usize,
}

fn point(r: &MaxAmpResult, model: &Model, floor: Option<f64>) -> Option<ParetoPoint> {
    let h = r.hydro?;
    // A run whose SQP ended early (a QP failure, or linearized
    // constraints it could not meet) still answers with the best feasible
    // gait it found, a seed at worst; the status goes with the point.
    if r.worst.1 > 1.0 {
        return None;
    }
    Some(ParetoPoint {
        thrust_n: h.thrust_n,
        efficiency: h.efficiency?,
        power_w: h.power_w,
        strouhal: h.strouhal,
        thrust_floor_n: floor,
        gait: r.gait.into(),
        binding_region: r.binding_link.map(|l| model.region_name(l).to_string()),
        // The gait is feasible: an SQP that ended `infeasible` (it could
        // not meet its linearized constraints from its start) stopped
        // short, so the point's solve is reported as a numerical stop.
        status: match r.status {
            Status::Infeasible => Status::NumericalError,
            s => s,
        },
    })
}

/// The answers that no other answer dominates, by increasing thrust.
fn non_dominated(mut all: Vec<ParetoPoint>) -> Vec<ParetoPoint> {
    // Most thrust first (most efficient first among equal thrust): a point
    // is kept when it is more efficient than every point with more thrust.
    all.sort_by(|a, b| {
        b.thrust_n
            .total_cmp(&a.thrust_n)
            .then(b.efficiency.total_cmp(&a.efficiency))
    });
    let mut front: Vec<ParetoPoint> = Vec::new();
    for p in all {
        if front.last().is_none_or(|q| p.efficiency > q.efficiency) {
            front.push(p);
        }
    }
    front.reverse();
    front
}

/// The Pareto front of thrust against efficiency over `space` on `model`
/// at `flow`, from `points` solves (>= 2: the two ends and `points - 2`
/// floors). `s.steps` samples per cycle for the kinematics and the estimate.
///
/// Errors: bad settings, space or flow, `points` outside 2..=200, or no
/// feasible gait with a defined efficiency at either end.
///
/// Three solves on the shipped cownose fin: along the front, more thrust
/// costs efficiency.
///
/// ```
/// use raygait::analysis::hydro::FlowConditions;
/// use raygait::analysis::maxamp::pareto_front;
/// use raygait::analysis::maxamp::{Param, GaitSpace, MaxAmpSettings, Model, Target};
/// use raygait::model::regions::{Limits, RegionSet};
/// use raygait::model::units::Deg;
/// use raygait::io::skeleton::read_skeleton;
/// use raygait::model::skeleton::SkeletonOptions;
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
/// let regions = RegionSet::read(&root.join("data/regions/cownose.toml"))?;
/// let limits = Limits::new(&skel, &regions, 0.0)?;
/// let model = Model::new(&skel, &limits, Target::Tip)?;
/// let space = GaitSpace::builder()
///     .fix(Param::Nc, 0.2)
///     .fix(Param::Ns, 0.2)
///     .fix(Param::Delta, Deg(0.5))
///     .free(Param::ThetaMax, Deg(0.0)..=Deg(10.0))
///     .build()?;
/// let settings = MaxAmpSettings { steps: 40, ..MaxAmpSettings::default() };
/// let flow = FlowConditions::sea_water(0.5, 1.0);
/// let front = pareto_front(&model, &space, flow, &settings, 3, &|_, _| {})?;
/// assert!(!front.points.is_empty());
/// for w in front.points.windows(2) {
///     assert!(w[1].thrust_n > w[0].thrust_n && w[1].efficiency < w[0].efficiency);
/// }
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn pareto_front(
    model: &Model,
    space: &GaitSpace,
    flow: FlowConditions,
    s: &MaxAmpSettings,
    points: usize,
    progress: OnProgress<'_>,
) -> Result<ParetoFront> {
    if !(2..=MAX_PARETO_POINTS).contains(&points) {
        return Err(Error::setting(
            "points",
            format!("{points}: the front needs 2 to {MAX_PARETO_POINTS} solves"),
        ));
    }
    let goal = |o: Objective| Goal::new(model, o, Some(flow), s.steps);
    let solves = Counter::new(points, progress);
    let top = maximize_goal(&mut goal(Objective::Thrust)?, space, s)?;
    solves.tick();
    let best = maximize_goal(&mut goal(Objective::Efficiency)?, space, s)?;
    solves.tick();
    let mut evaluations = top.evaluations + best.evaluations;
    let ends = [point(&top, model, None), point(&best, model, None)];
    let [Some(t_end), Some(e_end)] = ends else {
        return Err(Error::setting(
            "pareto",
            "no feasible gait with a defined efficiency at one end of the front (the largest thrust or the best efficiency)",
        ));
    };
    let (lo, hi) = (e_end.thrust_n, t_end.thrust_n);
    let mut all = vec![t_end, e_end];
    let mut failed = 0;
    for i in 1..points - 1 {
        let floor = lo + (hi - lo) * i as f64 / (points - 1) as f64;
        if !(floor > 0.0 && floor > lo) {
            solves.tick();
            continue;
        }
        let mut g = goal(Objective::Efficiency)?.with_thrust_floor(floor)?;
        let r = maximize_goal(&mut g, space, s)?;
        solves.tick();
        evaluations += r.evaluations;
        match point(&r, model, Some(floor)) {
            Some(p) if p.thrust_n >= floor => all.push(p),
            _ => failed += 1,
        }
    }
    Ok(ParetoFront {
        flow,
        points: non_dominated(all),
        solves: points,
        failed,
        evaluations,
    })
}
