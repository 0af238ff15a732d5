//! The `maxamp` report: the JSON object and the human summary.

use super::{
    GaitSpace, HydroSummary, LinkRef, MaxAmpResult, MaxAmpSettings, Model, Objective, Param,
    Status, Target,
};
use serde::Serialize;
use std::fmt::Write as _;

/// A strain limit binds a gait with theta_max fixed when the worst link is
/// within this fraction of its limit.
pub const BINDING_TOL: f64 = 1e-3;

/// The `maxamp --json` object. `theta_max_deg`, `nc`, `ns`, `delta_deg`,
/// `amplitude_mm`, `amplitude_per_chord`, `binding_region`, `status`,
/// `objective` and `objective_value` are a contract.
#[derive(Debug, Clone, Serialize)]
pub struct MaxAmpReport {
    /// theta_max (deg).
    pub theta_max_deg: f64,
    /// Nc.
    pub nc: f64,
    /// Ns.
    pub ns: f64,
    /// delta (deg).
    pub delta_deg: f64,
    /// Phase offset (cycles).
    pub phase: f64,
    /// Peak-to-peak amplitude at the target (mm).
    pub amplitude_mm: f64,
    /// Amplitude over chord.
    pub amplitude_per_chord: f64,
    /// What was maximized: `amplitude`, `thrust`, `efficiency` or
    /// `thrust-per-power`.
    pub objective: Objective,
    /// Its value at the answer, in [`Objective::unit`]; `null` where
    /// undefined.
    pub objective_value: Option<f64>,
    /// The flow and the hydro estimate at the answer, for a hydro objective.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hydro: Option<HydroSummary>,
    /// Region whose limit binds; `null` when no strain limit binds.
    pub binding_region: Option<String>,
    /// Every region at its limit, most loaded first.
    pub binding_regions: Vec<String>,
    /// The binding link; `null` when none binds.
    pub binding_link: Option<LinkRef>,
    /// Peak strain of the binding link (fraction).
    pub binding_strain: Option<f64>,
    /// Its limit (fraction).
    pub binding_limit: Option<f64>,
    /// Largest peak strain / limit over all links.
    pub peak_strain_ratio: f64,
    /// Region of the link with that ratio.
    pub worst_region: String,
    /// Bounds the answer sits on, e.g. `nc=lower`.
    pub binding_bounds: Vec<String>,
    /// `solved`, `max_iterations`, `infeasible` or `numerical_error`.
    pub status: Status,
    /// Present when the answer curls the margin past 90 deg (see
    /// [`crate::model::gait::Gait::domain_warning`]): the search's best
    /// within the limits is then outside the model's domain, where the fin
    /// folds over itself, and is not a physical best gait. Bound theta_max
    /// (and delta) below 90/S deg to keep the search inside.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outside_domain: Option<String>,
    /// The level k.
    pub level: f64,
    /// `tip` or `station:C`.
    pub target: Target,
    /// The free inputs.
    pub free: Vec<Param>,
    /// delta/theta_max when tied.
    pub delta_ratio: Option<f64>,
    /// Tolerance on theta_max at the strain boundary (deg).
    pub theta_tol_deg: f64,
    /// Samples per cycle.
    pub steps: usize,
    /// SQP iterations.
    pub iterations: usize,
    /// Model evaluations.
    pub evaluations: usize,
}

impl MaxAmpResult {
    /// The report of this result.
    pub fn report(&self, model: &Model, space: &GaitSpace, s: &MaxAmpSettings) -> MaxAmpReport {
        let g = &self.gait;
        MaxAmpReport {
            theta_max_deg: g.theta_max.to_degrees(),
            nc: g.nc,
            ns: g.ns,
            delta_deg: g.delta.to_degrees(),
            phase: g.phase,
            amplitude_mm: self.amplitude_mm,
            amplitude_per_chord: self.amplitude_per_chord,
            objective: self.objective.0,
            objective_value: self.objective.1,
            hydro: self.hydro,
            binding_region: self.binding_link.map(|l| model.region_name(l).to_string()),
            binding_regions: self.binding_regions.clone(),
            binding_link: self.binding_link.map(|l| model.link_ref(l)),
            binding_strain: self.binding_strain,
            binding_limit: self.binding_link.map(|l| model.limits.link[l]),
            peak_strain_ratio: self.worst.1,
            worst_region: model.region_name(self.worst.0).to_string(),
            binding_bounds: self.binding_bounds.clone(),
            status: self.status,
            outside_domain: g.domain_warning(model.skel.max_segments()),
            level: model.limits.level,
            target: model.target,
            free: self.free.clone(),
            delta_ratio: space.delta_ratio,
            theta_tol_deg: s.theta_tol_deg,
            steps: s.steps,
            iterations: self.iterations,
            evaluations: self.evaluations,
        }
    }
}

impl MaxAmpReport {
    /// A short human-readable summary; `model` names the target.
    pub fn human(&self, model: &Model) -> String {
        let headline = match self.objective {
            Objective::Amplitude => format!("largest amplitude at {}", model.target_label()),
            o => format!("largest {} within the limits", o.label()),
        };
        let mut out = format!(
            "{headline} (level k = {}):\n\
             gait: theta_max {:.4} deg, Nc {:.4}, Ns {:.4}, delta {:.4} deg\n\
             amplitude: {:.2} mm peak-to-peak ({:.4} of the chord)",
            self.level,
            self.theta_max_deg,
            self.nc,
            self.ns,
            self.delta_deg,
            self.amplitude_mm,
            self.amplitude_per_chord
        );
        if let Some(h) = &self.hydro {
            let eff = h
                .efficiency
                .map_or_else(|| "undefined".into(), |e| format!("{e:.4}"));
            let tpp = if h.power_w > 0.0 {
                format!("{:.4} N/W", h.thrust_n / h.power_w)
            } else {
                "undefined".into()
            };
            let _ = write!(
                out,
                "\nhydro at U {} m/s, f {} Hz: thrust {:.4e} N, power {:.4e} W, \
                 efficiency {eff}, St {:.3}, thrust/power {tpp}",
                h.speed_m_s, h.frequency_hz, h.thrust_n, h.power_w, h.strouhal
            );
        }
        match (&self.binding_region, self.binding_link) {
            (Some(r), Some(l)) => {
                let _ = write!(
                    out,
                    "\nbinding: region {r}, link radial {}-{}, joint {} (strain {:.3}% at limit {:.3}%)",
                    l.radial,
                    l.radial + 1,
                    l.joint,
                    100.0 * self.binding_strain.unwrap_or(f64::NAN),
                    100.0 * self.binding_limit.unwrap_or(f64::NAN)
                );
            }
            _ => {
                let _ = write!(
                    out,
                    "\nbinding: no strain limit (largest strain/limit {:.3}, region {})",
                    self.peak_strain_ratio, self.worst_region
                );
            }
        }
        if self.binding_regions.len() > 1 {
            let _ = write!(
                out,
                "\nalso at their limits: regions {}",
                self.binding_regions[1..].join(", ")
            );
        }
        if !self.binding_bounds.is_empty() {
            let _ = write!(out, "\nat bounds: {}", self.binding_bounds.join(", "));
        }
        let how = if self.free.len() > 1 {
            format!("{} SQP iterations", self.iterations)
        } else {
            "one-dimensional search".into()
        };
        let _ = write!(
            out,
            "\nstatus: {} ({how}, {} model evaluations; theta_max to {} deg)",
            self.status.name(),
            self.evaluations,
            self.theta_tol_deg
        );
        if let Some(w) = &self.outside_domain {
            let _ = write!(
                out,
                "\nOUTSIDE THE MODEL'S DOMAIN: this is not a physical best gait: {w}"
            );
        }
        out
    }
}
