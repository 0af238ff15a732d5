//! The outer search of a design: a seed grid, then Nelder-Mead.
//!
//! Method. Each variable is scaled to [0, 1] by its bounds. The seed stage
//! solves the inner problem at every point of a grid of `grid` points per
//! variable (all corners and edges included), in parallel. From the
//! `starts` best seeds, Nelder-Mead (argmin's `NelderMead`; Nelder & Mead
//! 1965, standard coefficients) maximizes F in the scaled box: its
//! starting simplex is the seed and one point half a grid step along each
//! variable (stepped inward at an upper bound). A point outside the box is
//! valued at its clamped image, less the distance outside times the best
//! seed's |F|, so the simplex comes back; integer variables are rounded
//! where a candidate is built. A run stops when the costs of its simplex
//! agree to `tol` of the best seed's |F| (argmin's standard-deviation
//! test) or after `max_iters` iterations.
//!
//! Why this method. F jumps where a radial gains or loses a segment and
//! has kinks where the binding link changes, so gradients (and the local
//! IRJP sensitivities, which are derivatives of the strain at a fixed
//! gait, not of F) do not describe it between grid cells; Nelder-Mead uses
//! values only and is deterministic, so a design is remade exactly and
//! needs no second random stream. The grid makes it global over the box at
//! a resolution the user sets: a local maximum narrower than one grid step
//! that no seed's simplex reaches can be missed (the tests compare with a
//! 15 x 15 brute-force grid). Particle swarm (argmin's `ParticleSwarm`)
//! was not chosen: it draws from its own random generator and needs many
//! more inner solves for the same answer on two to five variables.
//!
//! Every distinct candidate is solved once (a cache keyed by the built
//! values), and each solve is one row of the history.

use super::{DesignSpace, Inner};
use crate::analysis::maxamp::MaxAmpResult;
use crate::error::{Error, Result};
use crate::model::limits::{check_count, MAX_GRID_CELLS};
use crate::synth::skeleton::generate;
use argmin::core::{CostFunction, Executor, State, TerminationReason, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::collections::HashMap;

/// Settings of [`design`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesignSettings {
    /// Seed-grid points per variable (at least 2).
    pub grid: usize,
    /// Nelder-Mead runs, from the best seeds (at least 1).
    pub starts: usize,
    /// Iterations per run.
    pub max_iters: u64,
    /// Stop when the simplex's values agree to this fraction of |F|.
    pub tol: f64,
}

impl Default for DesignSettings {
    fn default() -> Self {
        DesignSettings {
            grid: 7,
            starts: 3,
            max_iters: 150,
            tol: 1e-5,
        }
    }
}

impl DesignSettings {
    /// Refuses a grid under 2 points or over the grid-cell limit for
    /// `variables`, no start, no iteration, or a tolerance that is not
    /// positive.
    pub fn validate(&self, variables: usize) -> Result<()> {
        if self.grid < 2 {
            return Err(Error::setting(
                "grid",
                "at least 2 seed points per variable",
            ));
        }
        let cells = (0..variables).try_fold(1usize, |n, _| n.checked_mul(self.grid));
        check_count(
            "grid^variables",
            cells.unwrap_or(usize::MAX),
            MAX_GRID_CELLS,
        )?;
        if self.starts == 0 || self.max_iters == 0 {
            return Err(Error::setting(
                "starts/max_iters",
                "at least one start and one iteration",
            ));
        }
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(Error::setting("tol", "must be a positive number"));
        }
        Ok(())
    }
}

/// The stage of the search a solve belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// A point of the seed grid.
    Seed,
    /// A Nelder-Mead point of run `n` (from 1).
    Polish(usize),
}

/// One inner solve of the search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HistoryRow {
    /// 1-based count of the solve.
    pub solve: usize,
    /// Its stage.
    pub stage: Stage,
    /// The variables built (in the space's order).
    pub x: Vec<f64>,
    /// F there; `None` when no gait is feasible or the candidate is
    /// rejected.
    pub value: Option<f64>,
    /// The best F so far.
    pub best: Option<f64>,
    /// `solved`, `max_iterations`, `infeasible`, `numerical_error`, or
    /// `rejected: WHY` (a skeleton the generator cannot build, or a best
    /// gait outside the model's domain).
    pub status: String,
}

/// How the search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DesignStatus {
    /// Every Nelder-Mead run met its tolerance.
    Solved,
    /// A run stopped at its iteration limit; the design is the best found.
    MaxIterations,
}

/// The answer of [`design`].
#[derive(Debug, Clone)]
pub struct DesignResult {
    /// The design's variables (in the space's order).
    pub x: Vec<f64>,
    /// F at the design.
    pub value: f64,
    /// The inner answer at the design.
    pub inner: MaxAmpResult,
    /// Every solve, in order.
    pub history: Vec<HistoryRow>,
    /// How the search ended.
    pub status: DesignStatus,
}

impl DesignResult {
    /// Distinct inner (maxamp) solves made.
    pub fn inner_solves(&self) -> usize {
        self.history.len()
    }

    /// The influence of each variable on F over the seed grid: the range
    /// (largest minus smallest) of the mean feasible F at each of its grid
    /// values, the other variables averaged out (a main effect).
    pub fn influence(&self) -> Vec<f64> {
        let seeds: Vec<&HistoryRow> = self
            .history
            .iter()
            .filter(|h| h.stage == Stage::Seed)
            .collect();
        (0..self.x.len())
            .map(|i| {
                let mut groups: Vec<(f64, f64, usize)> = Vec::new();
                for h in &seeds {
                    let Some(v) = h.value else { continue };
                    match groups.iter_mut().find(|g| g.0 == h.x[i]) {
                        Some(g) => (g.1, g.2) = (g.1 + v, g.2 + 1),
                        None => groups.push((h.x[i], v, 1)),
                    }
                }
                let means = groups.iter().map(|g| g.1 / g.2 as f64);
                let (lo, hi) = means.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
                    (a.min(m), b.max(m))
                });
                if hi >= lo {
                    hi - lo
                } else {
                    0.0
                }
            })
            .collect()
    }
}

/// One candidate's answer, or why it has none.
type Solved = std::result::Result<MaxAmpResult, String>;

/// The inner solves of one search, each candidate solved once.
struct Evaluator<'a> {
    space: &'a DesignSpace,
    inner: &'a Inner,
    cache: HashMap<Vec<u64>, Solved>,
    history: Vec<HistoryRow>,
    best: Option<(Vec<f64>, f64)>,
}

fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

fn solve_at(space: &DesignSpace, inner: &Inner, x: &[f64]) -> Solved {
    let skel = generate(&space.params(x)).map_err(|e| e.to_string())?;
    inner.solve(&skel).map_err(|e| e.to_string())
}

impl Evaluator<'_> {
    /// Records the answer at `x`, new to the cache.
    fn record(&mut self, stage: Stage, x: Vec<f64>, solved: Solved) {
        let value = solved.as_ref().ok().and_then(Inner::value);
        if let Some(v) = value {
            if self.best.as_ref().is_none_or(|(_, b)| v > *b) {
                self.best = Some((x.clone(), v));
            }
        }
        self.history.push(HistoryRow {
            solve: self.history.len() + 1,
            stage,
            x: x.clone(),
            value,
            best: self.best.as_ref().map(|b| b.1),
            status: match &solved {
                Ok(r) => r.status.name().to_string(),
                Err(why) => format!("rejected: {why}"),
            },
        });
        self.cache.insert(key(&x), solved);
    }

    /// F at `x`, solving it when new.
    fn value(&mut self, stage: Stage, x: Vec<f64>) -> Option<f64> {
        if !self.cache.contains_key(&key(&x)) {
            let solved = solve_at(self.space, self.inner, &x);
            self.record(stage, x.clone(), solved);
        }
        self.cache[&key(&x)].as_ref().ok().and_then(Inner::value)
    }
}

/// Nelder-Mead's cost: -F in the scaled box (see the module docs).
struct Cost<'e, 'a> {
    eval: &'e RefCell<Evaluator<'a>>,
    run: usize,
    scale: f64,
}

/// The cost of a point with no feasible gait: worse than any feasible
/// one, finite so that the simplex's arithmetic stays finite.
const NO_VALUE: f64 = 1e30;

impl CostFunction for Cost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        let mut eval = self.eval.borrow_mut();
        let x = eval.space.at_unit(u);
        let outside: f64 = u.iter().map(|t| (t - t.clamp(0.0, 1.0)).abs()).sum();
        Ok(match eval.value(Stage::Polish(self.run), x) {
            Some(v) => -v / self.scale + outside,
            None => NO_VALUE,
        })
    }
}

/// The unit coordinates of grid point `i` of `grid` points per variable.
fn grid_point(i: usize, grid: usize, dims: usize) -> Vec<f64> {
    let mut rest = i;
    (0..dims)
        .map(|_| {
            let k = rest % grid;
            rest /= grid;
            k as f64 / (grid - 1) as f64
        })
        .collect()
}

/// The design that maximizes the inner objective over `space` (see the
/// module docs). Refuses bad settings, and a space in which no seed has a
/// feasible gait.
pub fn design(space: &DesignSpace, inner: &Inner, s: &DesignSettings) -> Result<DesignResult> {
    let dims = space.variables().len();
    s.validate(dims)?;
    let seeds: Vec<Vec<f64>> = (0..s.grid.pow(dims as u32))
        .map(|i| grid_point(i, s.grid, dims))
        .collect();
    let solved: Vec<(Vec<f64>, Vec<f64>, Solved)> = seeds
        .into_par_iter()
        .map(|u| {
            let x = space.at_unit(&u);
            let r = solve_at(space, inner, &x);
            (u, x, r)
        })
        .collect();
    let mut eval = Evaluator {
        space,
        inner,
        cache: HashMap::new(),
        history: Vec::new(),
        best: None,
    };
    let mut ranked = Vec::new();
    for (u, x, r) in solved {
        if eval.cache.contains_key(&key(&x)) {
            continue;
        }
        if let Some(v) = r.as_ref().ok().and_then(Inner::value) {
            ranked.push((u, v));
        }
        eval.record(Stage::Seed, x, r);
    }
    if ranked.is_empty() {
        let why = eval
            .history
            .first()
            .map_or(String::new(), |h| h.status.clone());
        return Err(Error::setting(
            "vary",
            format!(
                "no skeleton of the seed grid has a feasible gait (the first: {why}): widen the bounds, loosen the limits or the gait bounds"
            ),
        ));
    }
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
    let scale = ranked[0].1.abs().max(f64::MIN_POSITIVE);
    let eval = RefCell::new(eval);
    let mut status = DesignStatus::Solved;
    let h = 0.5 / (s.grid - 1) as f64;
    for (run, (u0, _)) in ranked.into_iter().take(s.starts).enumerate() {
        let mut simplex = vec![u0.clone()];
        for i in 0..dims {
            let mut u = u0.clone();
            u[i] += if u[i] + h <= 1.0 { h } else { -h };
            simplex.push(u);
        }
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(s.tol)
            .map_err(|e| Error::setting("tol", e.to_string()))?;
        let cost = Cost {
            eval: &eval,
            run: run + 1,
            scale,
        };
        let res = Executor::new(cost, solver)
            .configure(|st| st.max_iters(s.max_iters))
            .run()
            .map_err(|e| Error::setting("design", format!("Nelder-Mead failed: {e}")))?;
        if res.state().get_termination_status()
            == &TerminationStatus::Terminated(TerminationReason::MaxItersReached)
        {
            status = DesignStatus::MaxIterations;
        }
    }
    let eval = eval.into_inner();
    let (x, value) = eval
        .best
        .clone()
        .expect("a feasible seed makes a best point");
    let inner = eval.cache[&key(&x)]
        .clone()
        .expect("the best point was solved");
    Ok(DesignResult {
        x,
        value,
        inner,
        history: eval.history,
        status,
    })
}
