//! The largest feasible flap: maximum peak-to-peak amplitude at a target
//! point of the fin margin subject to every link staying within its limit.
//!
//! Problem. Over the free gait inputs x (a subset of theta_max, Nc, Ns,
//! delta; the rest fixed, delta optionally tied as delta = rho*theta_max)
//! within bounds,
//!
//!   maximize  A(x) = max_k z_T(tau_k; x) - min_k z_T(tau_k; x)
//!   s.t.      eps_l(x) = max_k eps_l(tau_k; x) <= limit_l   for every link l,
//!
//! where z_T is the vertical displacement of the target point (the margin
//! joint with the largest rest x, "tip", or a chord station interpolated
//! along the margin: the fin-edge displacement the paper measured at chord
//! stations, Russo et al. 2015 sections 3.1 and 4.1.2), tau_k the sample phases of one cycle, eps_l the cross-brace
//! strain (eq. 7) and limit_l = mean - k*SD of the link's region. Both A and
//! eps_l are maxima over samples; their gradients are taken at the active
//! samples (Danskin) from the model's exact derivatives.
//!
//! Only theta_max free ([`largest_theta`]): the strain ratio
//! r(t) = max_l eps_l/limit_l is scanned upward from the lower bound in
//! steps of `scan_step_deg` until the first scan point over 1, and the
//! crossing is refined by Brent's method on sqrt(r) - 1 (nearly linear: the
//! strain grows about quadratically with theta_max) to `theta_tol_deg`,
//! keeping the feasible side. The answer is the end of the feasible interval
//! that contains the lower bound, as seen on the scan: every scan point
//! below it is feasible; an excursion over the limit narrower than one scan
//! step could be missed (the tests check against dense scans). The strain
//! ratio is not monotone in theta_max in general, so no more is claimed.
//! The amplitude is maximized over that interval: it is largest at its end
//! except where the margin curls over; then a golden-section search around
//! the best scan point finds the peak.
//!
//! Tolerance. theta_max at the strain boundary is found to `theta_tol_deg`
//! (default 1e-4 deg) on its feasible side, so every answer is within every
//! limit. The amplitude is the sampled peak-to-peak (N samples per cycle,
//! as `simulate` reports it); as the phase of the extremes moves between
//! samples it ripples by up to about 1 - cos(pi/N) (0.05% at N = 100) per
//! extreme, which puts small kinks into the objective. With several inputs
//! free the answer is a local maximum of that sampled problem, seeded from a
//! grid and settled to 1e-4 of each input's range; the tests hold its
//! amplitude to within 0.1% of dense brute-force scans (0.02% where the
//! scan is fine enough to tell).
//!
//! Several inputs free ([`maximize`]): a coarse grid over the free inputs
//! other than theta_max, each point solved for theta_max as above, seeds
//! trust-region SQP runs ([`crate::solvers::sqp`], QP steps solved by clarabel) in
//! all free inputs, each variable scaled to its bounds; each SQP answer is
//! then polished by the one-dimensional solve in theta_max at its other
//! inputs, so the reported gait is feasible and on the strain boundary to
//! `theta_tol_deg`. The best of the seeds and polished answers is finished
//! by a compass search over the other inputs (steps down to 1e-4 of each
//! range): the sampled maxima make the problem piecewise smooth, and at a
//! kink a linearized step can stop short of the vertex where two links'
//! limits cross.
//!
//! Objectives. The same search maximizes, instead of the amplitude, a
//! measure of the first-order hydro estimate (mean thrust, Froude
//! efficiency or thrust per input power, at a given speed and frequency):
//! [`maximize_goal`] with a [`Goal`] (see `objective`). The strain limits
//! are the same constraints; only the value and gradient change.
//!
//! Confidence. [`largest_theta_at_confidence`] replaces the level-k limits
//! by a probability: the largest amplitude whose feasible probability
//! (uncertain tissue, optionally an uncertain gait) is at least P, by the
//! same one-dimensional search on common random numbers (see `confidence`).
mod confidence;
mod objective;
mod oracle;
mod pareto;
mod report;
mod search;
mod theta;

pub use crate::analysis::space::{GaitSpace, GaitSpaceBuilder, Param, SpaceSpec};
pub use confidence::{largest_theta_at_confidence, ConfidenceKeys, ConfidenceSolution};
pub use objective::{best_on_interval, Goal, HydroSummary, Objective};
pub use oracle::MaxampOracle;
pub use pareto::{pareto_front, ParetoFront, ParetoPoint, MAX_PARETO_POINTS};
pub use report::{MaxAmpReport, BINDING_TOL};
pub use search::{maximize, maximize_goal, COMPASS_TOL};
pub use theta::{largest_theta, ThetaLimit, ThetaSolution};

use crate::error::{Error, Result};
use crate::model::gait::{Gait, N_PARAMS};
use crate::model::kinematics::{Stations, Workspace};
use crate::model::regions::Limits;
use crate::model::skeleton::{tip_radial, Skeleton};
use crate::solvers::sqp::{SqpSettings, SqpStatus};
use serde::{Deserialize, Serialize};

/// The point whose vertical displacement is the amplitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Target {
    /// The margin joint with the largest rest x.
    Tip,
    /// Chord station c in [0, 1] along the margin (see [`Stations`]).
    Station(f64),
}

impl Target {
    /// Parses `tip` or `station:C` with C in [0, 1].
    pub fn parse(s: &str) -> Result<Target> {
        let s = s.trim();
        if s == "tip" {
            return Ok(Target::Tip);
        }
        let bad = || {
            Error::setting(
                "target",
                format!("`{s}`: use `tip` or `station:C` with C a chord fraction in [0, 1]"),
            )
        };
        let c: f64 = s
            .strip_prefix("station:")
            .ok_or_else(bad)?
            .trim()
            .parse()
            .map_err(|_| bad())?;
        if !(0.0..=1.0).contains(&c) {
            return Err(bad());
        }
        Ok(Target::Station(c))
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Target::Tip => write!(f, "tip"),
            Target::Station(c) => write!(f, "station:{c}"),
        }
    }
}

impl From<Target> for String {
    fn from(t: Target) -> String {
        t.to_string()
    }
}

impl TryFrom<String> for Target {
    type Error = String;
    fn try_from(s: String) -> std::result::Result<Target, String> {
        Target::parse(&s).map_err(|e| e.to_string())
    }
}

enum Resolved {
    Radial(usize),
    Station(Stations),
}

/// One skeleton, its limits at one level, and the target point.
pub struct Model<'a> {
    skel: &'a Skeleton,
    limits: &'a Limits,
    inv_limit: Vec<f64>,
    region_names: Vec<String>,
    target: Target,
    resolved: Resolved,
}

/// A cross-brace link, as reports name it: radial r to r+1 at joint s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LinkRef {
    /// Radial r (the link joins r and r+1).
    pub radial: usize,
    /// Joint s.
    pub joint: usize,
}

impl<'a> Model<'a> {
    /// A model of `skel` under `limits` (whose region set names the
    /// regions). Refuses limits of another skeleton and non-positive limits.
    pub fn new(skel: &'a Skeleton, limits: &'a Limits, target: Target) -> Result<Model<'a>> {
        let region_names: Vec<String> = limits
            .regions()
            .regions
            .iter()
            .map(|r| r.name.clone())
            .collect();
        if limits.link.len() != skel.links().len() {
            return Err(Error::setting("limits", "were built for another skeleton"));
        }
        if limits.region_of.iter().any(|&r| r >= region_names.len()) {
            return Err(Error::setting("limits", "a link's region has no name"));
        }
        if limits.link.iter().any(|&l| !(l.is_finite() && l > 0.0)) {
            return Err(Error::setting(
                "limits",
                "every link limit must be positive",
            ));
        }
        let resolved = match target {
            Target::Tip => Resolved::Radial(tip_radial(skel)),
            Target::Station(c) => Resolved::Station(Stations::new(skel, &[c])?),
        };
        Ok(Model {
            skel,
            limits,
            inv_limit: limits.link.iter().map(|l| 1.0 / l).collect(),
            region_names,
            target,
            resolved,
        })
    }

    /// The skeleton.
    pub fn skeleton(&self) -> &Skeleton {
        self.skel
    }

    /// The target in words, e.g. `tip (radial 17)`.
    pub(crate) fn target_label(&self) -> String {
        match &self.resolved {
            Resolved::Radial(r) => format!("tip (margin joint of radial {r})"),
            Resolved::Station(_) => format!("{} (chord station)", self.target),
        }
    }

    /// Name of the region of link `l`.
    pub(crate) fn region_name(&self, l: usize) -> &str {
        &self.region_names[self.limits.region_of[l]]
    }

    /// Link `l` as reports name it.
    pub(crate) fn link_ref(&self, l: usize) -> LinkRef {
        let k = self.skel.links()[l];
        LinkRef {
            radial: k.radial,
            joint: k.joint,
        }
    }

    fn z(&self, ws: &Workspace, k: usize) -> f64 {
        match &self.resolved {
            Resolved::Radial(r) => ws.margin_z(k, *r),
            Resolved::Station(st) => st.z(ws, k, 0),
        }
    }

    /// Peak-to-peak vertical displacement (mm) of the target over the
    /// samples of an evaluated `ws`, with the samples of its max and min.
    pub fn amplitude(&self, ws: &Workspace) -> (f64, usize, usize) {
        let (mut hi, mut lo) = (f64::NEG_INFINITY, f64::INFINITY);
        let (mut khi, mut klo) = (0, 0);
        for k in 0..ws.samples() {
            let z = self.z(ws, k);
            if z > hi {
                hi = z;
                khi = k;
            }
            if z < lo {
                lo = z;
                klo = k;
            }
        }
        (hi - lo, khi, klo)
    }

    /// Gradient of the amplitude at its max/min samples (Danskin); needs a
    /// workspace with derivatives.
    pub fn amplitude_gradient(&self, ws: &Workspace, khi: usize, klo: usize) -> [f64; N_PARAMS] {
        let g = |k| match &self.resolved {
            Resolved::Radial(r) => ws.margin_z_gradient(k, *r),
            Resolved::Station(st) => st.z_gradient(ws, k, 0),
        };
        let (a, b) = (g(khi), g(klo));
        std::array::from_fn(|p| a[p] - b[p])
    }

    /// The link with the largest peak strain / limit, and that ratio (the
    /// first NaN ratio, if any: a NaN is never read as within its limit).
    pub fn worst_link(&self, ws: &Workspace) -> (usize, f64) {
        let mut best = (0, f64::NEG_INFINITY);
        for (l, inv) in self.inv_limit.iter().enumerate() {
            let r = ws.peak_strain(l) * inv;
            // A NaN is the worst of all, never skipped by the comparison.
            if r.is_nan() {
                return (l, r);
            }
            if r > best.1 {
                best = (l, r);
            }
        }
        best
    }
}

/// Settings of [`largest_theta`] and [`maximize`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaxAmpSettings {
    /// Samples per cycle.
    pub steps: usize,
    /// Scan step in theta_max (deg).
    pub scan_step_deg: f64,
    /// Tolerance on theta_max at the strain boundary (deg).
    pub theta_tol_deg: f64,
    /// Coarse-grid points per free input other than theta_max (seeds).
    pub grid: usize,
    /// SQP runs from the best seeds.
    pub starts: usize,
    /// The SQP's settings.
    pub sqp: SqpSettings,
}

impl Default for MaxAmpSettings {
    fn default() -> Self {
        MaxAmpSettings {
            steps: 100,
            scan_step_deg: 0.25,
            theta_tol_deg: 1e-4,
            grid: 5,
            starts: 3,
            sqp: SqpSettings::default(),
        }
    }
}

impl MaxAmpSettings {
    /// Refuses zero samples, non-positive steps or tolerances, a grid of
    /// fewer than 2 points, no starts.
    pub fn validate(&self) -> Result<()> {
        if self.steps == 0 {
            return Err(Error::setting("steps", "at least one sample per cycle"));
        }
        if !(self.scan_step_deg.is_finite() && self.scan_step_deg > 0.0) {
            return Err(Error::setting("scan_step_deg", "must be a positive number"));
        }
        if !(self.theta_tol_deg.is_finite() && self.theta_tol_deg > 0.0) {
            return Err(Error::setting("theta_tol_deg", "must be a positive number"));
        }
        if self.theta_tol_deg > self.scan_step_deg {
            return Err(Error::setting(
                "theta_tol_deg",
                "must not exceed scan_step_deg",
            ));
        }
        if self.grid < 2 || self.starts == 0 {
            return Err(Error::setting("grid/starts", "grid >= 2 and starts >= 1"));
        }
        self.sqp.validate()
    }
}

/// How a maximization ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The maximum was found to the stated tolerance.
    Solved,
    /// An iteration limit came first, or (theta_max fixed) the SQP stalled
    /// just outside the limits; the answer is the best feasible gait found.
    MaxIterations,
    /// No gait within the bounds satisfies the limits (for theta_max alone:
    /// not even its lower bound).
    Infeasible,
    /// The model gave a non-finite value or a QP solve failed.
    NumericalError,
}

impl Status {
    /// The status as written in reports.
    pub fn name(self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::MaxIterations => "max_iterations",
            Status::Infeasible => "infeasible",
            Status::NumericalError => "numerical_error",
        }
    }
}

impl From<SqpStatus> for Status {
    fn from(s: SqpStatus) -> Status {
        match s {
            SqpStatus::Solved => Status::Solved,
            // The search ends no run early: a stopped run ran out of steps.
            SqpStatus::MaxIterations | SqpStatus::Stopped => Status::MaxIterations,
            SqpStatus::Infeasible => Status::Infeasible,
            SqpStatus::NumericalError => Status::NumericalError,
        }
    }
}

/// The answer of [`maximize`].
#[derive(Debug, Clone, PartialEq)]
pub struct MaxAmpResult {
    /// The gait (library units).
    pub gait: Gait,
    /// What was maximized, and its value at `gait` (`None` where it is
    /// undefined, e.g. an efficiency without input power).
    pub objective: (Objective, Option<f64>),
    /// The hydro estimate at `gait`, for a hydro objective.
    pub hydro: Option<HydroSummary>,
    /// Peak-to-peak amplitude at the target (mm).
    pub amplitude_mm: f64,
    /// The amplitude over the chord.
    pub amplitude_per_chord: f64,
    /// The link whose limit binds, when a strain limit ends the search.
    pub binding_link: Option<usize>,
    /// Peak strain (fraction) of the binding link.
    pub binding_strain: Option<f64>,
    /// Every region with a link within [`BINDING_TOL`] of its limit, most
    /// loaded first (two or more where limits cross at a vertex); empty
    /// when no strain limit binds.
    pub binding_regions: Vec<String>,
    /// The link with the largest strain/limit, and the ratio.
    pub worst: (usize, f64),
    /// Bounds the answer sits on (within 1e-4 of the input's range), e.g.
    /// `nc=lower`.
    pub binding_bounds: Vec<String>,
    /// How the search ended.
    pub status: Status,
    /// SQP iterations over all starts.
    pub iterations: usize,
    /// Model evaluations.
    pub evaluations: usize,
    /// The free inputs.
    pub free: Vec<Param>,
}
