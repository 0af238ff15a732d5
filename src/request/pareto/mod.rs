//! `pareto` (`raygait hydro pareto`): the Pareto front of mean thrust
//! against Froude efficiency over the gaits within every strain limit, at
//! one speed and frequency (see
//! [`crate::analysis::maxamp::pareto_front`]), with its table and figure
//! ([`report`]).

pub mod report;

use super::{
    Answer, Fin, FlowSpec, LimitsSpec, Outcome, Place, Report, Request, SpaceArgs, Unknown,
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
    /// The gait space searched.
    #[command(flatten)]
    #[serde(flatten)]
    pub space: SpaceArgs,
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
            space: SpaceArgs::default(),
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
        self.space.validate()?;
        crate::model::limits::check_count("steps", self.steps, crate::model::limits::MAX_STEPS)
    }

    fn run(&self, at: &Place, progress: OnProgress<'_>) -> Result<Outcome<ParetoAnswer>> {
        let flow = self.flow.required()?;
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let set = at.required_regions(&self.limits)?;
        let limits = self.limits.limits(&skel, &set)?;
        let model = Model::new(&skel, &limits, Target::Tip)?;
        let space = self.space.spec()?.space()?;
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
        if let Some(dir) = at.output_dir(&self.report.out)? {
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
