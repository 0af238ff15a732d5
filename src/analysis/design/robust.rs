//! The robustness of a design: how it performs as built, and under the
//! scatter of the tissue limits.
//!
//! Built fin. A fin is built to a manufacturing tolerance: each joint but
//! the root's (joint 0, fixed to the body) lands at its designed rest
//! position plus independent N(0, t^2) offsets in x and y (t in mm; the
//! rest pose stays flat). For each of `draws` built fins (draw i from the
//! keyed stream (seed, i) of [`crate::solvers::rng`]) the inner problem is
//! solved again: the objective the built fin reaches at its own best
//! feasible gait. The design gait itself is also run on the built fin and
//! counted feasible when every link is within its limit: it sits on the
//! strain boundary of the designed fin, so about half the built fins take
//! it over a limit; fly it at a level k > 0, or below its theta_max, for a
//! margin.
//!
//! Tissue. With a region file, the probability that every region holds
//! under the design gait on the designed fin, each region's failure strain
//! under its law ([`crate::analysis::feasibility`]).
//!
//! Knife edge. The design is flagged when the 5th percentile of the built
//! fins' objective falls more than `knife_edge` (a fraction) below the
//! designed value: a pattern whose advantage a tolerance of t mm destroys.

use super::{Inner, LimitSource};
use crate::analysis::feasibility::{feasible_probability, FeasibilitySettings, GaitUncertainty};
use crate::analysis::maxamp::Model;
use crate::error::{Error, Result};
use crate::model::gait::Gait;
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::limits::{check_count, MAX_SAMPLES};
use crate::model::skeleton::Skeleton;
use crate::solvers::rng::SplitMix64;
use nalgebra::Point3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Settings of [`robustness`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobustnessSettings {
    /// Built fins drawn (0: no Monte Carlo).
    pub draws: usize,
    /// Manufacturing tolerance t: SD of each joint's x and y offset (mm).
    pub tolerance_mm: f64,
    /// Seed of the draws.
    pub seed: u64,
    /// Largest drop of the 5th-percentile objective, as a fraction of the
    /// design's, before the design is flagged as a knife edge.
    pub knife_edge: f64,
}

impl Default for RobustnessSettings {
    fn default() -> Self {
        RobustnessSettings {
            draws: 32,
            tolerance_mm: 0.5,
            seed: 1,
            knife_edge: 0.1,
        }
    }
}

impl RobustnessSettings {
    /// Refuses a negative or non-finite tolerance, a knife-edge fraction
    /// outside (0, 1), and more draws than the sample limit.
    pub fn validate(&self) -> Result<()> {
        if !(self.tolerance_mm.is_finite() && self.tolerance_mm >= 0.0) {
            return Err(Error::setting(
                "tolerance_mm",
                format!("{}: must be a number >= 0 (mm)", self.tolerance_mm),
            ));
        }
        if !(self.knife_edge > 0.0 && self.knife_edge < 1.0) {
            return Err(Error::setting(
                "knife_edge",
                format!("{}: must lie in (0, 1)", self.knife_edge),
            ));
        }
        check_count("draws", self.draws, MAX_SAMPLES)
    }
}

/// The robustness of a design (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Robustness {
    /// Built fins drawn.
    pub draws: usize,
    /// The tolerance (mm, SD per axis).
    pub tolerance_mm: f64,
    /// The seed.
    pub seed: u64,
    /// The design's objective.
    pub objective_design: f64,
    /// Mean objective of the built fins, each at its best feasible gait.
    pub objective_mean: Option<f64>,
    /// Its 5th percentile (linear between order statistics).
    pub objective_p05: Option<f64>,
    /// Its smallest value.
    pub objective_min: Option<f64>,
    /// Fraction of built fins on which the design gait is within every
    /// limit.
    pub design_gait_feasible_fraction: Option<f64>,
    /// Probability that every region holds under the design gait on the
    /// designed fin (region files only).
    pub tissue_feasible_probability: Option<f64>,
    /// Whether the 5th percentile drops more than `knife_edge` below the
    /// design's objective.
    pub knife_edge: bool,
    /// The fraction that flags it.
    pub knife_edge_fraction: f64,
    /// Inner (maxamp) solves made.
    pub inner_solves: usize,
}

/// `skel` with every joint but the root's moved by N(0, t^2) in x and y,
/// from `rng`.
fn built(skel: &Skeleton, t: f64, rng: &mut SplitMix64) -> Result<Skeleton> {
    let chains: Vec<Vec<Point3<f64>>> = (1..=skel.radials())
        .map(|r| {
            let joints = skel.radial_joints(r);
            joints
                .iter()
                .enumerate()
                .map(|(j, p)| {
                    if j == 0 {
                        Point3::new(p.x, p.y, 0.0)
                    } else {
                        let (dx, dy) = (t * rng.normal(), t * rng.normal());
                        Point3::new(p.x + dx, p.y + dy, 0.0)
                    }
                })
                .collect()
        })
        .collect();
    Skeleton::from_chains(&chains, Path::new("<built skeleton>"))
}

/// One built fin: its objective, and whether the design gait holds on it.
fn one_draw(
    skel: &Skeleton,
    gait: &Gait,
    inner: &Inner,
    s: &RobustnessSettings,
    i: usize,
) -> Result<(Option<f64>, bool)> {
    let mut rng = SplitMix64::keyed(s.seed, i as u64);
    let fin = built(skel, s.tolerance_mm, &mut rng)?;
    let value = Inner::value(&inner.solve(&fin)?);
    let limits = inner.limits.limits(&fin)?;
    let model = Model::new(&fin, &limits, inner.target)?;
    let mut ws = Workspace::uniform(&fin, inner.settings.steps, EvalOptions::default())?;
    evaluate(&fin, &mut ws, gait)?;
    Ok((value, model.worst_link(&ws).1 <= 1.0))
}

/// The `q` quantile of sorted `v` (linear between order statistics).
fn quantile(v: &[f64], q: f64) -> f64 {
    let x = q * (v.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    v[i] + f * (v[(i + 1).min(v.len() - 1)] - v[i])
}

/// The robustness of the design `skel` with objective `design_value` at
/// its best gait `gait` (see the module docs).
pub fn robustness(
    skel: &Skeleton,
    gait: &Gait,
    design_value: f64,
    inner: &Inner,
    s: &RobustnessSettings,
) -> Result<Robustness> {
    s.validate()?;
    let draws: Vec<(Option<f64>, bool)> = (0..s.draws)
        .into_par_iter()
        .map(|i| one_draw(skel, gait, inner, s, i))
        .collect::<Result<_>>()?;
    // A built fin with no feasible gait reaches nothing: its objective
    // counts as absent from the mean and as the lowest in the quantiles.
    let mut values: Vec<f64> = draws
        .iter()
        .map(|d| d.0.unwrap_or(f64::NEG_INFINITY))
        .collect();
    values.sort_by(f64::total_cmp);
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let any = !values.is_empty();
    let p05 = any.then(|| quantile(&values, 0.05));
    let tissue = match &inner.limits {
        LimitSource::Regions { set, .. } => {
            let ws = Workspace::uniform(skel, inner.settings.steps, EvalOptions::default())?;
            let exact = GaitUncertainty::Normal {
                mean: *gait,
                cov: vec![vec![0.0; 5]; 5],
            };
            let f = feasible_probability(skel, &ws, set, &exact, &FeasibilitySettings::default())?;
            Some(f.feasible_probability)
        }
        LimitSource::Uniform(_) => None,
    };
    Ok(Robustness {
        draws: s.draws,
        tolerance_mm: s.tolerance_mm,
        seed: s.seed,
        objective_design: design_value,
        objective_mean: (!finite.is_empty())
            .then(|| finite.iter().sum::<f64>() / finite.len() as f64),
        objective_p05: p05.filter(|v| v.is_finite()),
        objective_min: values.first().copied().filter(|v| v.is_finite()),
        design_gait_feasible_fraction: any
            .then(|| draws.iter().filter(|d| d.1).count() as f64 / s.draws as f64),
        tissue_feasible_probability: tissue,
        knife_edge: p05.is_some_and(|p| p < (1.0 - s.knife_edge) * design_value),
        knife_edge_fraction: s.knife_edge,
        inner_solves: s.draws,
    })
}
