//! Several gait inputs free: grid seeds, the trust-region SQP in the scaled
//! free inputs, the polish in theta_max and the final compass search (see
//! the `maxamp` module doc). The objective is a [`Goal`]: the amplitude, or
//! a hydro measure (see `objective`).

use super::objective::{best_on_interval, Goal, HydroSummary, Objective};
use super::{
    largest_theta, GaitSpace, MaxAmpResult, MaxAmpSettings, Model, Param, Status, ThetaLimit,
    BINDING_TOL,
};
use crate::error::{Error, Result};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::solvers::sqp::{minimize, SqpPoint, SqpProblem, SqpStatus};

/// One scaled variable per free input: y = (x - lo)/(hi - lo) in [0, 1].
struct Scaled<'s> {
    space: &'s GaitSpace,
    free: Vec<Param>,
    base: [f64; 4],
}

impl Scaled<'_> {
    fn x(&self, y: &[f64]) -> [f64; 4] {
        let mut x = self.base;
        for (p, &v) in self.free.iter().zip(y) {
            let i = p.index();
            x[i] = self.space.lo[i] + v * (self.space.hi[i] - self.space.lo[i]);
        }
        x
    }

    fn y(&self, x: &[f64; 4]) -> Vec<f64> {
        self.free
            .iter()
            .map(|p| {
                let i = p.index();
                (x[i] - self.space.lo[i]) / (self.space.hi[i] - self.space.lo[i])
            })
            .collect()
    }
}

/// The maximization as an [`SqpProblem`]: f = -(objective)/scale (the
/// amplitude over the chord by default), c_l = eps_l/limit_l - 1, and with
/// a thrust floor one more row, 1 - T/floor.
struct AmpProblem<'m, 'g, 'w, 's> {
    model: &'m Model<'m>,
    goal: &'g mut Goal<'m>,
    ws: &'w mut Workspace,
    scaled: &'s Scaled<'s>,
    evaluations: usize,
}

impl SqpProblem for AmpProblem<'_, '_, '_, '_> {
    fn dim(&self) -> usize {
        self.scaled.free.len()
    }

    fn constraints(&self) -> usize {
        self.model.skel.links().len() + usize::from(self.goal.has_floor())
    }

    fn eval(&mut self, y: &[f64], pt: &mut SqpPoint) -> bool {
        let x = self.scaled.x(y);
        let gait = self.scaled.space.gait(&x);
        self.evaluations += 1;
        if evaluate(self.model.skel, self.ws, &gait).is_err() {
            return false;
        }
        let model = self.model;
        let space = self.scaled.space;
        let scale = self.goal.scale();
        let free = &self.scaled.free;
        let Ok(Some((value, gv))) = self.goal.free_gradient(self.ws, space, free, &x) else {
            return false;
        };
        let n = self.scaled.free.len();
        let width: Vec<f64> = self
            .scaled
            .free
            .iter()
            .map(|p| space.hi[p.index()] - space.lo[p.index()])
            .collect();
        pt.f = -value / scale;
        for j in 0..n {
            pt.g[j] = -gv[j] * width[j] / scale;
        }
        for (l, inv) in model.inv_limit.iter().enumerate() {
            pt.c[l] = self.ws.peak_strain(l) * inv - 1.0;
            let ge = self.ws.peak_strain_gradient(l);
            for (j, &p) in self.scaled.free.iter().enumerate() {
                pt.jac[l * n + j] = space.chain(p, &ge) * width[j] * inv;
            }
        }
        if let Some((c, gc)) = self.goal.floor_row(space, free) {
            let l = model.inv_limit.len();
            pt.c[l] = c;
            for j in 0..n {
                pt.jac[l * n + j] = gc[j] * width[j];
            }
        }
        pt.f.is_finite()
            && pt.g.iter().all(|v| v.is_finite())
            && pt.c.iter().all(|v| v.is_finite())
            && pt.jac.iter().all(|v| v.is_finite())
    }
}

/// A candidate answer: the point, its objective value, and how it was
/// reached.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    x: [f64; 4],
    value: f64,
    limit: Option<ThetaLimit>,
    feasible: bool,
    violation: f64,
}

/// Maximizes the amplitude at the model's target over `space`.
///
/// Errors only for bad settings or space; the outcome (including
/// infeasibility) is the result's status. See the module doc.
///
/// The shipped cownose fin at the Table 1 Nc, Ns and delta: the answer is
/// feasible, and a theta_max 2% larger breaks a limit.
///
/// ```
/// use raygait::analysis::maxamp::{maximize, Status};
/// use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
/// use raygait::model::regions::Verdict;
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
/// let best = maximize(&model, &space, &settings)?;
/// assert_eq!(best.status, Status::Solved);
/// let mut ws = Workspace::uniform(&skel, settings.steps, EvalOptions::default())?;
/// let mut over = best.gait;
/// over.theta_max *= 1.02;
/// evaluate(&skel, &mut ws, &over)?;
/// assert!(!Verdict::new(&skel, &ws, &limits).feasible);
/// let mut under = best.gait;
/// under.theta_max *= 0.98;
/// evaluate(&skel, &mut ws, &under)?;
/// assert!(Verdict::new(&skel, &ws, &limits).feasible);
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn maximize(model: &Model, space: &GaitSpace, s: &MaxAmpSettings) -> Result<MaxAmpResult> {
    maximize_goal(&mut Goal::amplitude(model), space, s)
}

/// Solves single points of the search: theta_max by the 1-D search when
/// it is free (then the hydro objectives' best on the feasible interval),
/// else a check of the point; counts the evaluations.
struct PointSolver<'s> {
    space: &'s GaitSpace,
    s: &'s MaxAmpSettings,
    /// A workspace without derivatives.
    plain: Workspace,
    theta_free: bool,
    evaluations: usize,
}

impl PointSolver<'_> {
    fn solve(&mut self, goal: &mut Goal, x: [f64; 4]) -> Result<Candidate> {
        let (model, space, s) = (goal.model(), self.space, self.s);
        if !self.theta_free {
            return self.check(goal, x);
        }
        let t = Param::ThetaMax.index();
        let (tlo, thi) = (space.lo[t], space.hi[t]);
        let ts = largest_theta(model, &mut self.plain, space, &x, tlo, thi, s)?;
        self.evaluations += ts.evaluations;
        let mut best = (ts.best_theta, ts.best_amplitude);
        let mut feasible = matches!(ts.status, Status::Solved);
        if feasible && goal.objective().is_hydro() {
            let within = (tlo, ts.theta_max);
            let (bt, v, n) = best_on_interval(goal, &mut self.plain, space, &x, within, s)?;
            self.evaluations += n;
            best = (bt, v);
            feasible = v.is_finite();
        }
        let mut xb = x;
        xb[t] = best.0;
        let at_end = best.0 == ts.theta_max;
        Ok(Candidate {
            x: xb,
            value: if feasible { best.1 } else { f64::NEG_INFINITY },
            limit: at_end.then_some(ts.limit),
            feasible,
            violation: (ts.worst.1 - 1.0).max(0.0),
        })
    }

    /// The point `x` as it is (theta_max fixed).
    fn check(&mut self, goal: &mut Goal, x: [f64; 4]) -> Result<Candidate> {
        let model = goal.model();
        self.evaluations += 1;
        let gait = self.space.gait(&x);
        evaluate(model.skel, &mut self.plain, &gait)?;
        let worst = model.worst_link(&self.plain);
        let value = goal.value(&self.plain, &gait)?;
        let feasible = worst.1 <= 1.0 && value.is_some();
        Ok(Candidate {
            x,
            value: match value {
                Some(v) if feasible => v,
                _ => f64::NEG_INFINITY,
            },
            limit: None,
            feasible,
            violation: if worst.1.is_finite() {
                (worst.1 - 1.0).max(0.0)
            } else {
                f64::INFINITY
            },
        })
    }
}

/// Maximizes `goal` over `space` with every strain limit a constraint:
/// [`maximize`] with another objective (see `objective`).
///
/// Errors only for bad settings or space, or a hydro estimate that cannot
/// start; the outcome is the result's status.
///
/// The most thrust of the shipped cownose fin at 0.5 m/s and 1 Hz: at least
/// as much as the Table 1 gait gives, which is feasible and in the space.
///
/// ```
/// use raygait::analysis::hydro::FlowConditions;
/// use raygait::analysis::maxamp::{maximize_goal, Goal, Objective, Status};
/// use raygait::model::gait::{Gait, GaitDeg};
/// use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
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
/// let mut goal = Goal::new(&model, Objective::Thrust, Some(flow), settings.steps)?;
/// let best = maximize_goal(&mut goal, &space, &settings)?;
/// assert_eq!(best.status, Status::Solved);
/// assert_eq!(best.objective.0, Objective::Thrust);
/// let table1 = Gait::from(GaitDeg { theta_max_deg: 1.45, nc: 0.2, ns: 0.2, delta_deg: 0.5, phase: 0.0 });
/// let mut ws = Workspace::uniform(&skel, settings.steps, EvalOptions::default())?;
/// evaluate(&skel, &mut ws, &table1)?;
/// let thrust_table1 = goal.value(&ws, &table1)?.expect("thrust is defined");
/// let thrust_best = best.objective.1.expect("thrust is defined");
/// assert!(thrust_best >= thrust_table1, "{thrust_best} < {thrust_table1}");
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn maximize_goal(
    goal: &mut Goal,
    space: &GaitSpace,
    s: &MaxAmpSettings,
) -> Result<MaxAmpResult> {
    space.validate()?;
    s.validate()?;
    let model = goal.model();
    let free = space.free_params();
    let mut points = PointSolver {
        space,
        s,
        plain: Workspace::uniform(model.skel, s.steps, EvalOptions::default())?,
        theta_free: free.contains(&Param::ThetaMax),
        evaluations: 0,
    };
    let others: Vec<Param> = free
        .iter()
        .copied()
        .filter(|&p| p != Param::ThetaMax)
        .collect();
    let mut iterations = 0;
    let (best, status) = if others.is_empty() {
        let c = points.solve(goal, space.base())?;
        let status = if c.feasible {
            Status::Solved
        } else if c.violation.is_finite() {
            Status::Infeasible
        } else {
            Status::NumericalError
        };
        (c, status)
    } else {
        let seeds = seeds(goal, &mut points, &others)?;
        let (found, status) = refine(goal, &mut points, &free, &seeds, &mut iterations)?;
        let dims = if points.theta_free { &others } else { &free };
        let found = if found.feasible {
            compass(space, dims, found, &mut |x| points.solve(goal, x))?
        } else {
            found
        };
        (found, status)
    };
    // The answer re-evaluated, for its amplitude, worst link and bounds.
    points.evaluations += 1;
    let gait = space.gait(&best.x);
    evaluate(model.skel, &mut points.plain, &gait)?;
    let objective_value = goal.value(&points.plain, &gait)?;
    let hydro = goal.summary(&gait)?;
    Ok(answer(
        model,
        space,
        &points.plain,
        (&best, (goal.objective(), objective_value), hydro),
        (free, status),
        (iterations, points.evaluations),
    ))
}

/// The seeds of the SQP runs, best first: a grid of `s.grid` points per
/// input in `others` (the free inputs but theta_max), each solved; the
/// goal's scale set from the best. With no feasible seed, only the least
/// violating one is kept.
fn seeds(goal: &mut Goal, points: &mut PointSolver, others: &[Param]) -> Result<Vec<Candidate>> {
    let (space, g) = (points.space, points.s.grid);
    let mut seeds = Vec::new();
    let total = g.pow(others.len() as u32);
    for idx in 0..total {
        let mut x = space.base();
        let mut rest = idx;
        for p in others {
            let i = p.index();
            let k = rest % g;
            rest /= g;
            x[i] = space.lo[i] + (space.hi[i] - space.lo[i]) * k as f64 / (g - 1) as f64;
        }
        seeds.push(points.solve(goal, x)?);
    }
    seeds.sort_by(|a, b| {
        b.value
            .total_cmp(&a.value)
            .then(a.violation.total_cmp(&b.violation))
    });
    goal.set_scale(seeds[0].value);
    if seeds.iter().any(|c| c.feasible) {
        seeds.truncate(points.s.starts);
    } else {
        seeds.sort_by(|a, b| a.violation.total_cmp(&b.violation));
        seeds.truncate(1);
    }
    Ok(seeds)
}

/// The best answer of SQP runs over the scaled `free` inputs from each of
/// `seeds`, polished by the point solver, with its status; adds the runs'
/// iterations to `iterations`.
fn refine(
    goal: &mut Goal,
    points: &mut PointSolver,
    free: &[Param],
    seeds: &[Candidate],
    iterations: &mut usize,
) -> Result<(Candidate, Status)> {
    let (model, space, s) = (goal.model(), points.space, points.s);
    let opts = EvalOptions {
        derivatives: true,
        record: false,
    };
    let mut deriv = Workspace::uniform(model.skel, s.steps, opts)?;
    let mut best: Option<(Candidate, Status)> = None;
    for seed in seeds {
        let scaled = Scaled {
            space,
            free: free.to_vec(),
            base: seed.x,
        };
        let mut prob = AmpProblem {
            model,
            goal: &mut *goal,
            ws: &mut deriv,
            scaled: &scaled,
            evaluations: 0,
        };
        let y0 = scaled.y(&seed.x);
        let (lo, hi) = (vec![0.0; free.len()], vec![1.0; free.len()]);
        let run = minimize(&mut prob, &y0, &lo, &hi, &s.sqp)?;
        points.evaluations += prob.evaluations;
        *iterations += run.iterations;
        // With theta_max free the polish re-solves it, so the last
        // iterate (on the boundary up to rounding) is as good a start as
        // the best strictly feasible one; both are tried.
        let mut polished = *seed;
        let finals = [Some(&run.x), run.best_feasible.as_ref().map(|b| &b.0)];
        for y in finals.into_iter().flatten() {
            if y.iter().all(|v| v.is_finite()) {
                let c = points.solve(goal, scaled.x(y))?;
                if c.feasible && (!polished.feasible || c.value > polished.value) {
                    polished = c;
                }
            }
        }
        let (pick, status) = pick(seed, polished, run.status, points.theta_free);
        if best.as_ref().is_none_or(|b| beats(&pick, &b.0)) {
            best = Some((pick, status));
        }
    }
    best.ok_or_else(|| Error::setting("maxamp", "no start point"))
}

/// The seed itself is feasible; the SQP answer (`polished`) replaces it
/// only when it does better. The status is the SQP's for a feasible pick,
/// but for a run that stalled just outside the limits (`Infeasible`, a
/// kink of the max-type constraint): with theta_max free the polish
/// re-solves theta_max onto the limits, so that stationary point is
/// `Solved`; otherwise the pick is the best feasible gait found
/// (`MaxIterations`). A feasible answer is never called infeasible.
fn pick(
    seed: &Candidate,
    polished: Candidate,
    run: SqpStatus,
    theta_free: bool,
) -> (Candidate, Status) {
    let pick = if polished.feasible && (polished.value >= seed.value || !seed.feasible) {
        polished
    } else {
        *seed
    };
    let status = match (pick.feasible, run) {
        (false, _) => Status::Infeasible,
        (true, SqpStatus::Infeasible) if theta_free => Status::Solved,
        (true, SqpStatus::Infeasible) => Status::MaxIterations,
        (true, run) => Status::from(run),
    };
    (pick, status)
}

/// Feasible beats infeasible; then the larger objective, or the smaller
/// violation.
fn beats(c: &Candidate, b: &Candidate) -> bool {
    match (c.feasible, b.feasible) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => c.value > b.value,
        (false, false) => c.violation < b.violation,
    }
}

/// The result at `best`, with `plain` evaluated there and the objective's
/// value there: its bounds and regions that bind, with the free inputs, the
/// status and the (iterations, evaluations) used.
fn answer(
    model: &Model,
    space: &GaitSpace,
    plain: &Workspace,
    (best, objective, hydro): (&Candidate, (Objective, Option<f64>), Option<HydroSummary>),
    (free, status): (Vec<Param>, Status),
    (iterations, evaluations): (usize, usize),
) -> MaxAmpResult {
    let skel = model.skel;
    let gait = space.gait(&best.x);
    let (amp, _, _) = model.amplitude(plain);
    let worst = model.worst_link(plain);
    let binding_bounds = bounds_at(space, &free, &best.x);
    let mut near: Vec<(f64, String)> = Vec::new();
    for (l, inv) in model.inv_limit.iter().enumerate() {
        let r = plain.peak_strain(l) * inv;
        let name = model.region_name(l);
        if r >= 1.0 - BINDING_TOL {
            match near.iter_mut().find(|(_, n)| n == name) {
                Some(e) => e.0 = e.0.max(r),
                None => near.push((r, name.to_string())),
            }
        }
    }
    near.sort_by(|a, b| b.0.total_cmp(&a.0));
    let binding_link = match best.limit {
        Some(ThetaLimit::Strain(l)) => Some(l),
        Some(ThetaLimit::UpperBound | ThetaLimit::Confidence) => None,
        None => (best.feasible && worst.1 >= 1.0 - BINDING_TOL).then_some(worst.0),
    };
    MaxAmpResult {
        gait,
        objective,
        hydro,
        amplitude_mm: amp,
        amplitude_per_chord: amp / skel.chord(),
        binding_link,
        binding_strain: binding_link.map(|l| plain.peak_strain(l)),
        binding_regions: if binding_link.is_some() {
            near.into_iter().map(|(_, n)| n).collect()
        } else {
            Vec::new()
        },
        worst,
        binding_bounds,
        status,
        iterations,
        evaluations,
        free,
    }
}

/// The bounds of `space` that `x` sits on (within 1e-4 of the input's
/// range) among the `free` inputs, e.g. `nc=lower`.
pub(super) fn bounds_at(space: &GaitSpace, free: &[Param], x: &[f64; 4]) -> Vec<String> {
    let mut out = Vec::new();
    for p in free {
        let i = p.index();
        let span = space.hi[i] - space.lo[i];
        if x[i] <= space.lo[i] + 1e-4 * span {
            out.push(format!("{}=lower", p.name()));
        } else if x[i] >= space.hi[i] - 1e-4 * span {
            out.push(format!("{}=upper", p.name()));
        }
    }
    out
}

/// Compass search on the feasible objective over `dims` (steps a fraction of
/// each input's range, from 1/64 down to [`COMPASS_TOL`]), from a feasible
/// `start`. It settles the kinks that the sampled maxima leave in the
/// problem, where a linearization-based step can stop a little short.
fn compass(
    space: &GaitSpace,
    dims: &[Param],
    start: Candidate,
    solve: &mut dyn FnMut([f64; 4]) -> Result<Candidate>,
) -> Result<Candidate> {
    let mut best = start;
    let mut step = 1.0 / 64.0;
    while step >= COMPASS_TOL {
        let mut moved = false;
        'dirs: for p in dims {
            let i = p.index();
            for sign in [1.0, -1.0] {
                let mut x = best.x;
                let width = space.hi[i] - space.lo[i];
                x[i] = (x[i] + sign * step * width).clamp(space.lo[i], space.hi[i]);
                if x[i] == best.x[i] {
                    continue;
                }
                let c = solve(x)?;
                if c.feasible && c.value > best.value {
                    best = c;
                    moved = true;
                    break 'dirs;
                }
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    Ok(best)
}

/// Smallest compass step, as a fraction of each input's range.
pub const COMPASS_TOL: f64 = 1e-4;
