//! `maxamp --confidence P`: the largest amplitude whose probability of
//! holding is at least P (issue 16).
//!
//! Problem. With theta_max the only free input (the others fixed, delta
//! optionally tied as delta = rho*theta_max), find the largest amplitude
//! at the target over the theta_max in [lo, t*], where t* is the end of
//! the interval from lo on which
//!
//!   p(theta_max) = feasible_probability(Normal(g(theta_max), Sigma)) >= P,
//!
//! g the space's gait, Sigma the gait covariance (zero for an exact gait)
//! and each region's failure strain Normal(mean, sd) of the region file
//! ([`crate::analysis::feasibility`]).
//!
//! Common random numbers. The gait draws are g(theta_max) + L z with the
//! same z at every theta_max ([`CommonDraws`]), so p is one deterministic,
//! continuous function of theta_max, and p at the answer is exactly what
//! `feasible_probability` reports there with the same settings. The search
//! is `maxamp`'s own ([`super::largest_theta`]): a scan upward in
//! `scan_step_deg` to the first point with p < P, Brent on P - p for the
//! boundary to `theta_tol_deg` (feasible side), a golden-section search for
//! the largest amplitude on the interval. The set {p >= P} shrinks as P
//! grows, so the answer never grows with P. Every region's hold
//! probability Phi((mean - peak)/sd) falls as its peak strain rises; where
//! the peak strains rise with theta_max (not guaranteed, see the `maxamp`
//! doc) p falls with it and the interval is all of {p >= P} in the bounds.
//!
//! The level-k special case. For an exact gait
//! p = prod_r Phi((mean_r - peak_r)/sd_r). With one region (or one region
//! binding over the whole interval, the others holding with probability
//! 1), p >= Phi(k) iff peak <= mean - k sd, the level-k limit: the answer
//! at P = Phi(k) is the level-k answer, to both searches' tolerance. With
//! several regions each factor is at most 1, so p >= P requires every
//! region's factor >= P, i.e. every region within its level-k limit at
//! k = Phi^-1(P): the probability answer is at most the level-k one, and
//! smaller wherever another region's factor is below 1.

use super::search::bounds_at;
use super::theta::{check_theta_bounds, interval_end, Probe};
use super::{GaitSpace, MaxAmpResult, MaxAmpSettings, Model, Objective, Param, Status, ThetaLimit};
use crate::analysis::feasibility::{
    feasible_probability, CommonDraws, Feasibility, FeasibilitySettings, GaitUncertainty,
};
use crate::error::{Error, Result};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};

/// The answer of [`largest_theta_at_confidence`].
#[derive(Debug, Clone, PartialEq)]
pub struct ConfidenceSolution {
    /// The confidence P asked for.
    pub confidence: f64,
    /// The gait, its amplitude and how the search ended (`Infeasible`:
    /// already below P at the lower bound). No strain limit binds: the
    /// binding fields are empty, and `worst` is against the model's limits.
    pub result: MaxAmpResult,
    /// `feasible_probability` at the result's gait (at the lower bound when
    /// infeasible), with its Monte Carlo error and per-region parts; `None`
    /// after a numerical error.
    pub feasibility: Option<Feasibility>,
}

/// The keys `maxamp --confidence --json` adds beside the report's.
#[derive(Debug, Clone, Serialize)]
pub struct ConfidenceKeys {
    /// P.
    pub confidence: f64,
    /// Phi^-1(P): the level k that P is under a Normal limit, one region
    /// and an exact gait.
    pub confidence_level_k: f64,
    /// `feasible_probability` at the answer.
    pub feasible_probability: Option<f64>,
    /// Its Monte Carlo standard error.
    pub feasible_probability_se: Option<f64>,
    /// The whole estimate at the answer.
    pub feasibility: Option<Feasibility>,
}

impl ConfidenceSolution {
    /// The JSON keys of the answer beside the report's.
    pub fn keys(&self) -> ConfidenceKeys {
        let f = self.feasibility.as_ref();
        ConfidenceKeys {
            confidence: self.confidence,
            confidence_level_k: Normal::standard().inverse_cdf(self.confidence),
            feasible_probability: f.map(|f| f.feasible_probability),
            feasible_probability_se: f.map(|f| f.feasible_probability_se),
            feasibility: f.cloned(),
        }
    }
}

impl ConfidenceSolution {
    /// A short human-readable summary; `model` names the target.
    pub fn human(&self, model: &Model) -> String {
        let r = &self.result;
        let g = &r.gait;
        let mut out = format!(
            "largest amplitude at {} with probability >= {} that every link holds \
             (each region's failure strain under its law; level k = {:.3} under one region and an exact gait):\n\
             gait: theta_max {:.4} deg, Nc {:.4}, Ns {:.4}, delta {:.4} deg\n\
             amplitude: {:.2} mm peak-to-peak ({:.4} of the chord)",
            model.target_label(),
            self.confidence,
            self.keys().confidence_level_k,
            g.theta_max.to_degrees(),
            g.nc,
            g.ns,
            g.delta.to_degrees(),
            r.amplitude_mm,
            r.amplitude_per_chord
        );
        if let Some(f) = &self.feasibility {
            out.push('\n');
            out.push_str(&f.human());
        }
        if !r.binding_bounds.is_empty() {
            out.push_str(&format!("\nat bounds: {}", r.binding_bounds.join(", ")));
        }
        let why = match r.status {
            Status::Infeasible => " (below the confidence already at the lower bound of theta_max)",
            _ => "",
        };
        out.push_str(&format!(
            "\nstatus: {}{why} ({} gait evaluations)",
            r.status.name(),
            r.evaluations
        ));
        out
    }
}

/// The largest amplitude at the model's target whose feasible probability
/// is at least `confidence` (0 < P < 1), theta_max the only free input of
/// `space`, under the gait covariance `cov` (5 x 5, radians and cycles as
/// [`GaitUncertainty::Normal`]; all zeros for an exact gait) and the
/// regions of the model's limits, their failure strains Normal(mean, sd).
/// `fs` sets the draws; `s.steps` the samples per cycle. See the module
/// doc for the method and the tie to the level-k answer.
///
/// Errors: P not a finite number in (0, 1); other inputs free; bad
/// settings, space, covariance or region set; a drawn gait outside the
/// model.
///
/// ```
/// use raygait::analysis::feasibility::FeasibilitySettings;
/// use raygait::analysis::maxamp::largest_theta_at_confidence;
/// use raygait::prelude::*;
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
/// let regions = RegionSet::read(&root.join("data/regions/cownose.toml"))?;
/// let limits = Limits::new(&skel, &regions, 0.0)?;
/// let model = MaxAmpModel::new(&skel, &limits, Target::Tip)?;
/// let space = GaitSpace::builder()
///     .fix(Param::Nc, 0.2)
///     .fix(Param::Ns, 0.2)
///     .delta_ratio(0.5 / 1.45)
///     .free(Param::ThetaMax, Deg(0.0)..=Deg(10.0))
///     .build()?;
/// let exact = vec![vec![0.0; 5]; 5];
/// let (s, fs) = (MaxAmpSettings::default(), FeasibilitySettings::default());
/// let at = |p| largest_theta_at_confidence(&model, &space, &exact, p, &s, &fs);
/// let (half, sure) = (at(0.5)?, at(0.9)?);
/// let p = sure.feasibility.as_ref().unwrap().feasible_probability;
/// assert!(p >= 0.9 && p < 0.9 + 1e-3);
/// assert!(sure.result.amplitude_mm < half.result.amplitude_mm);
/// assert!(at(1.0).is_err());
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn largest_theta_at_confidence(
    model: &Model,
    space: &GaitSpace,
    cov: &[Vec<f64>],
    confidence: f64,
    s: &MaxAmpSettings,
    fs: &FeasibilitySettings,
) -> Result<ConfidenceSolution> {
    if !(confidence.is_finite() && confidence > 0.0 && confidence < 1.0) {
        return Err(Error::setting(
            "confidence",
            format!("{confidence}: must be a probability strictly between 0 and 1"),
        ));
    }
    space.validate()?;
    s.validate()?;
    let free = space.free_params();
    if free != [Param::ThetaMax] {
        return Err(Error::setting(
            "confidence",
            "searches theta_max alone: fix the other inputs (--fix, or --gait FILE)",
        ));
    }
    let t = Param::ThetaMax.index();
    let (lo, hi) = (space.lo[t], space.hi[t]);
    check_theta_bounds(lo, hi)?;
    let skel = model.skel;
    let set = model.limits.regions();
    let draws = CommonDraws::new(skel, set, cov, fs)?;
    let mut ws = Workspace::uniform(skel, s.steps, EvalOptions::default())?;
    let base = space.base();
    let mut evaluations = 0;
    let mut probe = |theta: f64| -> Result<Option<Probe>> {
        let mut x = base;
        x[t] = theta;
        let gait = space.gait(&x);
        evaluate(skel, &mut ws, &gait)?;
        let worst = model.worst_link(&ws);
        let (amp, _, _) = model.amplitude(&ws);
        let (p, _) = draws.probability(&ws, &gait)?;
        evaluations += 1;
        Ok((worst.1.is_finite() && amp.is_finite()).then_some(Probe {
            t: theta,
            q: confidence - p,
            amp,
            worst,
        }))
    };
    let first = probe(lo)?;
    let sol = interval_end(&mut probe, first, (lo, hi), s, |_| ThetaLimit::Confidence)?;
    let mut x = base;
    x[t] = sol.best_theta;
    let gait = space.gait(&x);
    evaluate(skel, &mut ws, &gait)?;
    let feasibility = if sol.best_amplitude.is_finite() {
        let uncertain = GaitUncertainty::Normal {
            mean: gait,
            cov: cov.to_vec(),
        };
        Some(feasible_probability(skel, &ws, set, &uncertain, fs)?)
    } else {
        None
    };
    let result = MaxAmpResult {
        gait,
        objective: (Objective::Amplitude, Some(sol.best_amplitude)),
        hydro: None,
        amplitude_mm: sol.best_amplitude,
        amplitude_per_chord: sol.best_amplitude / skel.chord(),
        binding_link: None,
        binding_strain: None,
        binding_regions: Vec::new(),
        worst: model.worst_link(&ws),
        binding_bounds: bounds_at(space, &free, &x),
        status: sol.status,
        iterations: 0,
        evaluations: (evaluations + 1) * (1 + draws.points()),
        free,
    };
    Ok(ConfidenceSolution {
        confidence,
        result,
        feasibility,
    })
}
