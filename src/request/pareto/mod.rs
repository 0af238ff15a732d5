//! `pareto` (`raygait hydro pareto`): the Pareto front of mean thrust
//! against Froude efficiency over the gaits within every strain limit, at
//! one speed and frequency (see
//! [`crate::analysis::maxamp::pareto_front`]), with its table and figure
//! ([`report`]).

pub mod report;

use super::lists::{assign_map, bound_map, Assign, Bound};
use super::{
    space_spec, Answer, Fin, FlowSpec, LimitsSpec, Outcome, Place, Report, Request, Unknown,
};
use crate::analysis::maxamp::{pareto_front, MaxAmpSettings, Model, Target};
use crate::error::Result;
use crate::model::gait::Gait;
use crate::solvers::progress::OnProgress;
use report::ParetoReport;
use serde::{Deserialize, Serialize};

/// The front of thrust against efficiency over the feasible gaits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct ParetoRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// The strain limits (the region file is required).
    #[command(flatten)]
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// The flow (required).
    #[command(flatten)]
    #[serde(flatten)]
    pub flow: FlowSpec,
    /// Fixed inputs, e.g. `theta_max=1.45` (names and units as maxamp
    /// --fix). Unless fixed or freed, delta is 0.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = Assign::lenient)]
    #[serde(with = "assign_map")]
    pub fix: Vec<Assign>,
    /// Bounds of free inputs, e.g. `nc=0:1` (as maxamp --bounds).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = Bound::lenient)]
    #[serde(with = "bound_map")]
    pub bounds: Vec<Bound>,
    /// Inputs to free beyond theta_max, nc, ns (e.g. `delta`).
    #[arg(long, value_delimiter = ',')]
    pub free: Vec<String>,
    /// Tie delta to theta_max: delta = RATIO * theta_max.
    #[arg(long, allow_hyphen_values = true)]
    pub delta_ratio: Option<f64>,
    /// Solves along the front (>= 2): the largest thrust, the best
    /// efficiency, and efficiency at thrust floors evenly between them.
    #[arg(long, default_value_t = 9)]
    pub points: usize,
    /// Samples per cycle.
    #[arg(long, default_value_t = MaxAmpSettings::default().steps)]
    pub steps: usize,
    /// The report folder and title. Without a folder (the library, Python)
    /// no file is written.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for ParetoRequest {
    fn default() -> Self {
        ParetoRequest {
            fin: Fin::default(),
            limits: LimitsSpec::default(),
            flow: FlowSpec::default(),
            fix: Vec::new(),
            bounds: Vec::new(),
            free: Vec::new(),
            delta_ratio: None,
            points: 9,
            steps: MaxAmpSettings::default().steps,
            report: Report::default(),
            unknown: Unknown::default(),
        }
    }
}

/// What `hydro pareto --json` prints and `pareto.json` holds.
#[derive(Debug, Clone, Serialize)]
#[serde(transparent)]
pub struct ParetoAnswer {
    /// The front and the Table 1 gait.
    pub report: ParetoReport,
}

impl Answer for ParetoAnswer {
    fn human(&self) -> String {
        self.report.human()
    }
}

impl Request for ParetoRequest {
    const KIND: &'static str = "pareto";
    type Answer = ParetoAnswer;

    fn validate(&self) -> Result<()> {
        self.limits.validate()?;
        self.flow.required()?;
        for a in &self.fix {
            a.check()?;
        }
        for b in &self.bounds {
            b.check()?;
        }
        space_spec(&self.fix, &self.bounds, &self.free, self.delta_ratio)?.space()?;
        crate::model::limits::check_count("steps", self.steps, crate::model::limits::MAX_STEPS)
    }

    fn run(&self, at: &Place, progress: OnProgress<'_>) -> Result<Outcome<ParetoAnswer>> {
        let flow = self.flow.required()?;
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let set = at.required_regions(&self.limits)?;
        let limits = self.limits.limits(&skel, &set)?;
        let model = Model::new(&skel, &limits, Target::Tip)?;
        let space = space_spec(&self.fix, &self.bounds, &self.free, self.delta_ratio)?.space()?;
        let settings = MaxAmpSettings {
            steps: self.steps,
            ..MaxAmpSettings::default()
        };
        let front = pareto_front(&model, &space, flow, &settings, self.points, progress)?;
        let curled = front
            .points
            .iter()
            .filter(|p| {
                Gait::from(p.gait)
                    .domain_warning(skel.max_segments())
                    .is_some()
            })
            .count();
        if curled > 0 {
            notes.push(format!(
                "warning: {curled} of the front's {} gaits curl the margin past 90 deg, where the model's shapes and strains are not physical",
                front.points.len()
            ));
        }
        let report = report::report(&model, &limits, front, self.steps)?;
        if let Some(dir) = at.output_dir(&self.report.out) {
            let subject = self
                .fin
                .skeleton
                .as_deref()
                .and_then(std::path::Path::file_name)
                .map_or("the skeleton".into(), |n| n.to_string_lossy().into_owned());
            let written = report::write_outputs(&report, &subject, &dir)?;
            notes.extend(written.iter().map(|p| format!("wrote {}", p.display())));
        }
        Ok(Outcome {
            answer: ParetoAnswer { report },
            notes,
        })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        use super::keys::piece;
        piece::<Fin>(text)?;
        piece::<LimitsSpec>(text)?;
        piece::<Report>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
