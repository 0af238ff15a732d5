//! Designing the fin, not only the gait: the joint pattern (and size) of a
//! synthetic skeleton that lets it flap hardest, or push most, within its
//! strain limits.
//!
//! Problem. The planform is fixed (a preset's, or given span, chord and
//! root); the design variables d are generator parameters of
//! [`crate::synth::skeleton`] (the IRJP angle alpha, its spacing law
//! gamma, the pivot's chord fraction, the segment length, the number of
//! radials R), each within bounds. Over them,
//!
//!   maximize  F(d) = max { J(skel(d), g) : g in G, every link of skel(d)
//!                          within its limit under g },
//!
//! where skel(d) is the generated skeleton, G the gait space the user fixes
//! (e.g. Nc, Ns and the up:down ratio of the cownose Table 1 gait, Russo
//! et al. 2015 table 1) and J the maxamp objective (amplitude at the tip,
//! or thrust, efficiency or thrust per power of the first-order hydro
//! estimate). The inner maximum is [`crate::analysis::maxamp::maximize_goal`]
//! on the candidate skeleton, unchanged; the limits are a region file
//! (re-assigned to each candidate's links by their rest midpoints) or one
//! uniform limit, the artificial fin's material.
//!
//! F is bounded but not smooth: R is an integer, the number of segments of
//! a radial jumps as the joint lines move past its margin, and the link
//! that binds switches. The outer method (`search`) is therefore
//! derivative-free: a seed grid, then Nelder-Mead (argmin) from the best
//! seeds. `robust` measures the design under manufacturing tolerance and
//! tissue scatter.
mod robust;
mod search;

pub use robust::{robustness, Robustness, RobustnessSettings};
pub use search::{design, DesignResult, DesignSettings, DesignStatus, HistoryRow, Stage};

use crate::analysis::hydro::FlowConditions;
use crate::analysis::maxamp::{
    maximize_goal, GaitSpace, Goal, MaxAmpReport, MaxAmpResult, MaxAmpSettings, Model, Objective,
    Param, Status, Target,
};
use crate::error::{Error, Result};
use crate::model::regions::{Limits, RegionSet};
use crate::model::skeleton::Skeleton;
use crate::synth::skeleton::SynthParams;
use serde::{Deserialize, Serialize};

/// A design variable: a generator parameter of [`SynthParams`], named as
/// the `skeleton synth` flag in snake_case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variable {
    /// Joint-line angle alpha (deg).
    IrjpAlpha,
    /// Joint-line convergence gamma.
    IrjpGamma,
    /// Chord fraction of the joint-line pivot.
    IrjpPivotV,
    /// Joint-line spacing (mm).
    SegmentLength,
    /// Number of radials R (an integer).
    Radials,
}

impl Variable {
    /// Every variable, in the order reports list them.
    pub const ALL: [Variable; 5] = [
        Variable::IrjpAlpha,
        Variable::IrjpGamma,
        Variable::IrjpPivotV,
        Variable::SegmentLength,
        Variable::Radials,
    ];

    /// The name (`irjp_alpha`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Variable::IrjpAlpha => "irjp_alpha",
            Variable::IrjpGamma => "irjp_gamma",
            Variable::IrjpPivotV => "irjp_pivot_v",
            Variable::SegmentLength => "segment_length",
            Variable::Radials => "radials",
        }
    }

    /// The variable of `name`, refusing others with the names there are.
    pub fn parse(name: &str) -> Result<Variable> {
        let name = name.trim();
        Self::ALL
            .into_iter()
            .find(|v| v.name() == name)
            .ok_or_else(|| {
                Error::setting(
                    "vary",
                    format!(
                        "`{}` is not a design variable: use {}",
                        crate::error::clip(name),
                        Self::ALL.map(Variable::name).join(", ")
                    ),
                )
            })
    }

    /// Whether only whole values are built (R).
    pub fn integer(self) -> bool {
        self == Variable::Radials
    }

    /// Its value in `p` (degrees for alpha).
    pub fn get(self, p: &SynthParams) -> f64 {
        match self {
            Variable::IrjpAlpha => p.irjp_alpha_deg,
            Variable::IrjpGamma => p.irjp_gamma,
            Variable::IrjpPivotV => p.irjp_pivot_v,
            Variable::SegmentLength => p.segment_length,
            Variable::Radials => p.radials as f64,
        }
    }

    /// Sets it in `p` to `v` (R rounded to the nearest whole number).
    pub fn set(self, p: &mut SynthParams, v: f64) {
        match self {
            Variable::IrjpAlpha => p.irjp_alpha_deg = v,
            Variable::IrjpGamma => p.irjp_gamma = v,
            Variable::IrjpPivotV => p.irjp_pivot_v = v,
            Variable::SegmentLength => p.segment_length = v,
            Variable::Radials => p.radials = v.round().max(0.0) as usize,
        }
    }
}

/// The design space: the fixed generator parameters and the bounded
/// variables.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpace {
    base: SynthParams,
    vars: Vec<(Variable, [f64; 2])>,
}

impl DesignSpace {
    /// The space of `vars` (each `[lower, upper]`) around `base`. Refuses
    /// no variable, a variable given twice, bounds that are not finite or
    /// not increasing, an integer variable with no whole value between its
    /// bounds, and a box whose corners leave the generator's domain.
    pub fn new(base: SynthParams, vars: Vec<(Variable, [f64; 2])>) -> Result<DesignSpace> {
        if vars.is_empty() {
            return Err(Error::setting(
                "vary",
                "the design space is empty: name at least one variable, e.g. irjp_alpha=-30:30",
            ));
        }
        for (i, (v, [lo, hi])) in vars.iter().enumerate() {
            if vars[..i].iter().any(|(w, _)| w == v) {
                return Err(Error::setting(
                    "vary",
                    format!("`{}` is given twice", v.name()),
                ));
            }
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::setting(
                    "vary",
                    format!(
                        "`{}={lo}:{hi}`: the bounds must be finite numbers, the lower below the upper",
                        v.name()
                    ),
                ));
            }
            if v.integer() && lo.ceil() > hi.floor() {
                return Err(Error::setting(
                    "vary",
                    format!("`{}={lo}:{hi}` holds no whole number", v.name()),
                ));
            }
        }
        let space = DesignSpace { base, vars };
        for corner in 0..1usize << space.vars.len() {
            let x: Vec<f64> = (0..space.vars.len())
                .map(|i| space.vars[i].1[(corner >> i) & 1])
                .collect();
            space.params(&x).check().map_err(|e| {
                Error::setting(
                    "vary",
                    format!(
                        "the corner {} of the bounds leaves the generator's domain: {e}",
                        space.describe(&x)
                    ),
                )
            })?;
        }
        Ok(space)
    }

    /// The fixed parameters (the variables at their base values).
    pub fn base(&self) -> &SynthParams {
        &self.base
    }

    /// The variables and their bounds.
    pub fn variables(&self) -> &[(Variable, [f64; 2])] {
        &self.vars
    }

    /// The generator parameters at `x` (one value per variable, in order).
    pub fn params(&self, x: &[f64]) -> SynthParams {
        let mut p = self.base.clone();
        for ((v, _), &value) in self.vars.iter().zip(x) {
            v.set(&mut p, value);
        }
        p
    }

    /// The point at unit coordinates `u` (each clamped to [0, 1]), integer
    /// variables rounded: what a candidate at `u` builds.
    pub fn at_unit(&self, u: &[f64]) -> Vec<f64> {
        self.vars
            .iter()
            .zip(u)
            .map(|((v, [lo, hi]), &t)| {
                let x = lo + (hi - lo) * t.clamp(0.0, 1.0);
                if v.integer() {
                    x.round().clamp(lo.ceil(), hi.floor())
                } else {
                    x
                }
            })
            .collect()
    }

    /// `name=value, ...` of `x`.
    pub fn describe(&self, x: &[f64]) -> String {
        self.vars
            .iter()
            .zip(x)
            .map(|((v, _), value)| format!("{}={value}", v.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The strain limits each candidate is held to.
#[derive(Debug, Clone, PartialEq)]
pub enum LimitSource {
    /// A region file at level k, its regions assigned to each candidate's
    /// links by their rest midpoints.
    Regions {
        /// The regions.
        set: RegionSet,
        /// The level k.
        level: f64,
    },
    /// One limit (fraction) for every link: an artificial fin's material.
    Uniform(f64),
}

impl LimitSource {
    /// Refuses a uniform limit that is not a positive finite strain.
    pub fn validate(&self) -> Result<()> {
        match self {
            LimitSource::Uniform(l) if !(l.is_finite() && *l > 0.0) => Err(Error::setting(
                "uniform_limit",
                format!("{l}: a strain limit must be a positive number (a fraction, 0.05 = 5%)"),
            )),
            _ => Ok(()),
        }
    }

    /// The limits of `skel`'s links.
    pub fn limits(&self, skel: &Skeleton) -> Result<Limits> {
        match self {
            LimitSource::Regions { set, level } => Limits::new(skel, set, *level),
            LimitSource::Uniform(l) => Ok(Limits::uniform(skel, *l)),
        }
    }
}

/// The inner problem: the maxamp objective of one skeleton, at the best
/// feasible gait of the gait space.
#[derive(Debug, Clone)]
pub struct Inner {
    /// The limits.
    pub limits: LimitSource,
    /// The point whose amplitude counts.
    pub target: Target,
    /// What is maximized.
    pub objective: Objective,
    /// The flow of a hydro objective.
    pub flow: Option<FlowConditions>,
    /// The gait space searched on every candidate.
    pub space: GaitSpace,
    /// The maxamp settings.
    pub settings: MaxAmpSettings,
}

impl Inner {
    /// The gait space on `skel`: the user's, with theta_max bounded where
    /// the margin of its longest radial (S segments) curls 90 deg out of
    /// the plane, S (theta_max + |delta|) = 90 deg ([`Gait::margin_curl`]):
    /// past it the fin folds over itself and the model is not physical, so
    /// a design must not gain from it. With delta free only theta_max's
    /// share is bounded; [`Inner::solve`] refuses an answer past the edge.
    ///
    /// [`Gait::margin_curl`]: crate::model::gait::Gait::margin_curl
    pub fn space_on(&self, skel: &Skeleton) -> GaitSpace {
        let (t, d) = (Param::ThetaMax.index(), Param::Delta.index());
        let edge = std::f64::consts::FRAC_PI_2 / skel.max_segments() as f64;
        let cap = match (self.space.delta_ratio, self.space.free[d]) {
            (Some(rho), _) => edge / (1.0 + rho.abs()),
            (None, false) => edge - self.space.value[d].abs(),
            (None, true) => edge,
        };
        let mut space = self.space;
        space.hi[t] = space.hi[t].min(cap.max(space.lo[t]));
        space
    }

    /// The maxamp answer on `skel`, in the gait space [`Inner::space_on`].
    /// Refuses an answer that curls the margin past 90 deg.
    pub fn solve(&self, skel: &Skeleton) -> Result<MaxAmpResult> {
        let limits = self.limits.limits(skel)?;
        let model = Model::new(skel, &limits, self.target)?;
        let mut goal = Goal::new(&model, self.objective, self.flow, self.settings.steps)?;
        let result = maximize_goal(&mut goal, &self.space_on(skel), &self.settings)?;
        match result.gait.domain_warning(skel.max_segments()) {
            Some(w) => Err(Error::setting(
                "design",
                format!("outside the model's domain: {w}"),
            )),
            None => Ok(result),
        }
    }

    /// The maxamp report of `result` on `skel` (no new solve).
    pub fn report(&self, skel: &Skeleton, result: &MaxAmpResult) -> Result<MaxAmpReport> {
        let limits = self.limits.limits(skel)?;
        let model = Model::new(skel, &limits, self.target)?;
        Ok(result.report(&model, &self.space_on(skel), &self.settings))
    }

    /// The objective of an answer: `None` when no gait is feasible or the
    /// model failed (such a candidate is never the design).
    pub fn value(result: &MaxAmpResult) -> Option<f64> {
        match result.status {
            Status::Solved | Status::MaxIterations => result.objective.1,
            Status::Infeasible | Status::NumericalError => None,
        }
        .filter(|v| v.is_finite())
    }
}
