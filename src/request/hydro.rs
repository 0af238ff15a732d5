//! `hydro`: the first-order thrust and power of one gait (strip theory
//! with Theodorsen's and Garrick's unsteady thin-aerofoil results; see
//! [`crate::analysis::hydro`] and docs/hydro.md).

use super::{Answer, Fin, FlowSpec, GaitSpec, Outcome, Place, Request, Unknown};
use crate::analysis::hydro::{estimate, HydroEstimate, HydroSettings, HydroWorkspace};
use crate::error::Result;
use crate::model::gait::{Gait, GaitDeg};
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};

/// First-order hydrodynamics of one gait: strip-theory thrust, power,
/// Froude efficiency and Strouhal number at a speed and frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct HydroRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// The gait.
    #[command(flatten)]
    #[serde(flatten)]
    pub gait: GaitSpec,
    /// The flow.
    #[command(flatten)]
    #[serde(flatten)]
    pub flow: FlowSpec,
    /// Span-wise strips.
    #[arg(long, default_value_t = HydroSettings::default().strips)]
    pub strips: usize,
    /// Samples per cycle.
    #[arg(long, default_value_t = HydroSettings::default().steps)]
    pub steps: usize,
    /// Harmonics of the motion kept.
    #[arg(long, default_value_t = HydroSettings::default().harmonics)]
    pub harmonics: usize,
    /// Add the exact gradients with respect to the gait inputs.
    #[arg(long)]
    pub gradient: bool,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for HydroRequest {
    fn default() -> Self {
        let s = HydroSettings::default();
        HydroRequest {
            fin: Fin::default(),
            gait: GaitSpec::default(),
            flow: FlowSpec::default(),
            strips: s.strips,
            steps: s.steps,
            harmonics: s.harmonics,
            gradient: s.gradient,
            unknown: Unknown::default(),
        }
    }
}

impl HydroRequest {
    fn settings(&self) -> HydroSettings {
        HydroSettings {
            strips: self.strips,
            steps: self.steps,
            harmonics: self.harmonics,
            gradient: self.gradient,
        }
    }
}

/// What `hydro --json` prints: the inputs, then the estimate's keys.
#[derive(Debug, Clone, Serialize)]
pub struct HydroAnswer {
    /// The gait (degrees, cycles).
    pub gait: GaitDeg,
    /// Swimming speed U (m/s).
    pub speed_m_s: f64,
    /// Fin-beat frequency f (Hz).
    pub frequency_hz: f64,
    /// Fluid density (kg/m^3).
    pub density_kg_m3: f64,
    /// The estimate.
    #[serde(flatten)]
    pub estimate: HydroEstimate,
}

impl Answer for HydroAnswer {
    fn human(&self) -> String {
        self.estimate.human()
    }
}

impl Request for HydroRequest {
    const KIND: &'static str = "hydro";
    type Answer = HydroAnswer;

    fn validate(&self) -> Result<()> {
        self.gait.validate()?;
        self.flow.required().map(|_| ())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<HydroAnswer>> {
        let file = self.gait.load(at)?;
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let flow = self.flow.required()?;
        let mut ws = HydroWorkspace::new(&skel, self.settings())?;
        let gait = Gait::from(file.gait);
        if let Some(w) = gait.domain_warning(skel.max_segments()) {
            notes.push(format!("warning: {w}"));
        }
        let estimate = estimate(&skel, &mut ws, &gait, &flow)?;
        let answer = HydroAnswer {
            gait: file.gait,
            speed_m_s: flow.speed,
            frequency_hz: flow.frequency,
            density_kg_m3: flow.density,
            estimate,
        };
        Ok(Outcome { answer, notes })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        use super::keys::piece;
        piece::<Fin>(text)?;
        piece::<GaitSpec>(text)?;
        piece::<FlowSpec>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
