//! `maxamp`: the largest feasible flap of a skeleton within its strain
//! limits (see [`crate::analysis::maxamp`]); with a gait, how much larger
//! that gait's flap can be; with a confidence, the largest flap that holds
//! with at least that probability.

use super::lists::{Assign, SpaceArgs};
use super::{
    space_spec, Answer, Fin, FlowSpec, GaitRef, LimitsSpec, Outcome, Place, Report, Request,
    Unknown,
};
use crate::analysis::feasibility::FeasibilitySettings;
use crate::analysis::hydro::FlowConditions;
use crate::analysis::maxamp::{
    largest_theta_at_confidence, maximize_goal, ConfidenceKeys, Goal, MaxAmpReport, MaxAmpSettings,
    Model, Objective, SpaceSpec, Status, Target,
};
use crate::analysis::report::VerdictLine;
use crate::error::{Error, Result};
use crate::io::gait::GaitFile;
use crate::io::OutputSet;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::{Limits, Verdict};
use crate::solvers::progress::OnProgress;
use crate::Skeleton;
use serde::{Deserialize, Serialize};

/// The largest feasible flap amplitude (or hydro objective) of a skeleton
/// within its regional strain limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct MaxampRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// The strain limits (the region file is required).
    #[command(flatten)]
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// The point whose peak-to-peak vertical displacement is maximized:
    /// `tip` (the margin joint with the largest rest x) or `station:C`
    /// (chord fraction C along the margin).
    #[arg(long, default_value = "tip")]
    pub target: String,
    /// What to maximize within the limits: `amplitude` (at the target),
    /// or, from the first-order hydro estimate (needs --speed and
    /// --frequency), `thrust`, `efficiency` or `thrust-per-power`.
    #[arg(long, default_value = "amplitude")]
    pub objective: String,
    /// The flow of a hydro objective.
    #[command(flatten)]
    #[serde(flatten)]
    pub flow: FlowSpec,
    /// A gait to measure the headroom of (a `raygait fit --json` output, or
    /// JSON/TOML with the gait keys): its Nc, Ns, phase and up:down flap
    /// ratio are fixed, theta_max is searched, and the report adds how much
    /// larger its flap can be.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["fix", "free", "delta_ratio"])]
    pub gait: Option<GaitRef>,
    /// The gait space searched.
    #[command(flatten)]
    #[serde(flatten)]
    pub space: SpaceArgs,
    /// Confidence P (0 < P < 1): the largest amplitude whose probability
    /// that every link holds is at least P, each region's failure strain
    /// under its law (normal, lognormal, weibull) and, when --gait is a `fit --json` file with
    /// `gait_covariance`, the gait uncertain too. theta_max must be the only
    /// free input (--gait, or --fix the others). Instead of --level.
    #[arg(long, value_name = "P", conflicts_with_all = ["level", "objective", "free"])]
    pub confidence: Option<f64>,
    /// Samples per cycle.
    #[arg(long, default_value_t = MaxAmpSettings::default().steps)]
    pub steps: usize,
    /// A gait to compare with the optimum (problem files, `[reference]`,
    /// degrees): its objective value and its ratio to the optimum's are
    /// reported and written to `reference.json`.
    #[arg(skip)]
    pub reference: Option<GaitDeg>,
    /// The flow as one `[flow]` table (`speed`, `frequency`, `density`;
    /// problem files written before those keys were the command's flags).
    #[arg(skip)]
    #[serde(rename = "flow")]
    pub flow_table: Option<FlowConditions>,
    /// The report folder and title.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for MaxampRequest {
    fn default() -> Self {
        MaxampRequest {
            fin: Fin::default(),
            limits: LimitsSpec::default(),
            target: "tip".into(),
            objective: Objective::default().name().into(),
            flow: FlowSpec::default(),
            gait: None,
            space: SpaceArgs::default(),
            confidence: None,
            steps: MaxAmpSettings::default().steps,
            reference: None,
            flow_table: None,
            report: Report::default(),
            unknown: Unknown::default(),
        }
    }
}

/// How much larger a given gait's flap can be (`maxamp --gait`): the
/// keys `maxamp --json` adds beside the report's own, whose
/// `binding_region` names the region that stops the flap growing.
#[derive(Debug, Clone, Serialize)]
pub struct Headroom {
    /// The given gait (degrees, cycles).
    pub given_gait: GaitDeg,
    /// Its peak-to-peak amplitude at the target (mm).
    pub given_amplitude_mm: f64,
    /// (largest feasible / given - 1) x 100: negative when the given gait
    /// is over its limits.
    pub headroom_percent: f64,
    /// Largest feasible minus given amplitude (mm).
    pub headroom_mm: f64,
    /// The given gait's verdict line at the limits' level and the
    /// probability that it holds (under its covariance when its file has
    /// one).
    pub given_verdict: VerdictLine,
}

/// A given gait against the optimum (`[reference]` of a problem file,
/// written to `reference.json`).
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceComparison {
    /// The given gait (degrees, cycles).
    pub gait: GaitDeg,
    /// The objective compared.
    pub objective: Objective,
    /// Its value at the given gait (none where it is undefined).
    pub objective_value: Option<f64>,
    /// Its value at the optimum.
    pub optimum: Option<f64>,
    /// Given over optimum.
    pub ratio_to_optimum: Option<f64>,
    /// Whether the given gait is within the limits.
    pub feasible: bool,
    /// The given gait's worst peak strain over its limit.
    pub peak_strain_ratio: f64,
}

/// What `maxamp --json` prints: the report's keys, with `--confidence` the
/// confidence keys, and with `--gait` the headroom keys.
#[derive(Debug, Clone, Serialize)]
pub struct MaxampAnswer {
    /// The optimum and what binds it.
    #[serde(flatten)]
    pub report: MaxAmpReport,
    /// The probability keys of a `--confidence` search.
    #[serde(flatten)]
    pub confidence: Option<ConfidenceKeys>,
    /// The headroom of the given gait.
    #[serde(flatten)]
    pub headroom: Option<Headroom>,
    /// The `[reference]` gait against the optimum (written to
    /// `reference.json`, not printed with the report).
    #[serde(skip)]
    pub reference: Option<ReferenceComparison>,
    #[serde(skip)]
    solved: bool,
    #[serde(skip)]
    human: String,
}

impl Answer for MaxampAnswer {
    fn human(&self) -> String {
        self.human.clone()
    }

    fn succeeded(&self) -> bool {
        self.solved
    }
}

impl MaxampRequest {
    fn flow_conditions(&self) -> Option<FlowConditions> {
        self.flow_table.or_else(|| self.flow.flow())
    }

    /// The gait space searched: the given gait's, or the fixed inputs,
    /// bounds, freed inputs and delta ratio.
    fn space_spec(&self, given: Option<&GaitDeg>) -> Result<SpaceSpec> {
        match given {
            Some(g) => {
                let fix = [("nc", g.nc), ("ns", g.ns), ("phase", g.phase)]
                    .map(|(name, value)| Assign::new(name, value));
                space_spec(&fix, &self.space.bounds, &[], Some(delta_ratio(g)?))
            }
            None => self.space.spec(),
        }
    }

    fn check_combinations(&self) -> Result<()> {
        if self.gait.is_some() && self.space.shapes_the_gait() {
            return Err(Error::setting(
                "gait",
                "a gait fixes Nc, Ns, the phase and the up:down ratio: give it without fix, free or delta_ratio",
            ));
        }
        if self.flow_table.is_some() && self.flow.flow().is_some() {
            return Err(Error::setting(
                "flow",
                "give the flow once: as speed and frequency, or as a [flow] table",
            ));
        }
        if let Some(p) = self.confidence {
            if self.limits.level != 0.0 || !self.space.free.is_empty() {
                return Err(Error::setting(
                    "confidence",
                    "a confidence replaces the level and searches theta_max alone: give it without level or free",
                ));
            }
            if Objective::parse(&self.objective)? != Objective::Amplitude {
                return Err(Error::setting(
                    "confidence",
                    "a confidence bounds the amplitude: use it with objective amplitude",
                ));
            }
            if !(p > 0.0 && p < 1.0) {
                return Err(Error::setting(
                    "confidence",
                    format!("{p} is not in (0, 1)"),
                ));
            }
        }
        if self.gait.is_some() && Objective::parse(&self.objective)? != Objective::Amplitude {
            return Err(Error::setting(
                "gait",
                "--gait measures the amplitude headroom of a gait: use it with --objective amplitude",
            ));
        }
        Ok(())
    }

    fn given(&self, at: &Place) -> Result<Option<GaitFile>> {
        if let Some(g) = at.gait() {
            return Ok(Some(g.clone()));
        }
        match &self.gait {
            Some(GaitRef::File(p)) => crate::io::gait::read_gait(&at.input("gait", p)?).map(Some),
            Some(GaitRef::Inline(g)) => GaitFile::exact(*g).map(Some),
            None => Ok(None),
        }
    }
}

/// delta / theta_max of a gait: its up:down flap ratio, as `delta_ratio`
/// takes it.
pub fn delta_ratio(g: &GaitDeg) -> Result<f64> {
    if g.theta_max_deg > 0.0 {
        Ok(g.delta_deg / g.theta_max_deg)
    } else if g.delta_deg == 0.0 {
        Ok(0.0)
    } else {
        Err(Error::setting(
            "gait",
            format!(
                "the gait has theta_max 0 and delta {} deg: its up:down ratio is undefined",
                g.delta_deg
            ),
        ))
    }
}

/// The headroom of gait `g` against the largest feasible amplitude
/// `largest_mm` at the model's target.
fn headroom(
    (skel, model, limits): (&Skeleton, &Model, &Limits),
    steps: usize,
    given: GaitFile,
    largest_mm: f64,
) -> Result<Headroom> {
    let g = given.gait;
    let mut ws = Workspace::uniform(skel, steps, EvalOptions::default())?;
    evaluate(skel, &mut ws, &Gait::from(g))?;
    let verdict = Verdict::new(skel, &ws, limits);
    let f = super::simulate::holds(
        skel,
        steps,
        Gait::from(g),
        given.covariance,
        limits.regions(),
    )?;
    let (given, _, _) = model.amplitude(&ws);
    if given <= 0.0 {
        return Err(Error::setting(
            "gait",
            format!("the gait does not flap (amplitude {given} mm at the target): its headroom in percent is undefined"),
        ));
    }
    Ok(Headroom {
        given_gait: g,
        given_amplitude_mm: given,
        headroom_percent: 100.0 * (largest_mm / given - 1.0),
        headroom_mm: largest_mm - given,
        given_verdict: VerdictLine::new(verdict.feasible, verdict.level, &f),
    })
}

fn compare_reference(
    goal: &mut Goal,
    gait: GaitDeg,
    optimum: Option<f64>,
    steps: usize,
) -> Result<ReferenceComparison> {
    let model = goal.model();
    let mut ws = Workspace::uniform(model.skeleton(), steps, EvalOptions::default())?;
    let g = Gait::from(gait);
    evaluate(model.skeleton(), &mut ws, &g)?;
    let worst = model.worst_link(&ws).1;
    let value = goal.value(&ws, &g)?;
    let ratio = value
        .zip(optimum)
        .and_then(|(v, o)| (o != 0.0).then_some(v / o));
    Ok(ReferenceComparison {
        gait,
        objective: goal.objective(),
        objective_value: value,
        optimum,
        ratio_to_optimum: ratio,
        feasible: worst <= 1.0,
        peak_strain_ratio: worst,
    })
}

fn reference_line(objective: Objective, cmp: &ReferenceComparison) -> String {
    let text =
        |v: Option<f64>, digits: usize| v.map_or("undefined".into(), |v| format!("{v:.digits$}"));
    format!(
        "reference gait: {objective} {} ({} of the optimum), {}",
        text(cmp.objective_value, 4),
        text(cmp.ratio_to_optimum, 3),
        if cmp.feasible {
            "feasible"
        } else {
            "over a limit"
        }
    )
}

fn headroom_line(report: &MaxAmpReport, h: &Headroom, confidence: Option<f64>) -> String {
    let tail = match confidence {
        Some(p) => format!("at probability {p}"),
        None => match (&report.binding_region, report.binding_bounds.as_slice()) {
            (Some(r), _) => format!("region {r} binds"),
            (None, []) => "no limit binds".to_string(),
            (None, b) => format!("bound {} binds", b.join(", ")),
        },
    };
    let sep = if confidence.is_some() { " " } else { "; " };
    format!(
        "headroom over the given gait ({:.2} mm): {:+.1}% ({:+.2} mm){sep}{tail}",
        h.given_amplitude_mm, h.headroom_percent, h.headroom_mm
    )
}

impl Request for MaxampRequest {
    const KIND: &'static str = "maxamp";
    type Answer = MaxampAnswer;

    fn validate(&self) -> Result<()> {
        self.limits.validate()?;
        Target::parse(&self.target)?;
        Objective::parse(&self.objective)?;
        self.space.check_entries()?;
        self.check_combinations()?;
        if let Some(GaitRef::Inline(g)) = &self.gait {
            delta_ratio(g)?;
        }
        if self.gait.is_none() {
            self.space_spec(None)?.space()?;
        }
        crate::model::limits::check_count("steps", self.steps, crate::model::limits::MAX_STEPS)
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<MaxampAnswer>> {
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let set = at.required_regions(&self.limits)?;
        let limits = self.limits.limits(&skel, &set)?;
        let model = Model::new(&skel, &limits, Target::parse(&self.target)?)?;
        let given = self.given(at)?;
        notes.extend(given.iter().flat_map(|g| g.warnings.iter().cloned()));
        let space = self.space_spec(given.as_ref().map(|g| &g.gait))?.space()?;
        let settings = MaxAmpSettings {
            steps: self.steps,
            ..MaxAmpSettings::default()
        };
        let folder = at.output_dir(&self.report.out)?;
        let out = folder.as_deref().map(OutputSet::open).transpose()?;
        if let Some(o) = &out {
            notes.extend(o.warning_lines());
        }
        let objective = Objective::parse(&self.objective)?;
        let (result, confidence, mut human, reference) = match self.confidence {
            Some(p) => {
                let cov = given.as_ref().and_then(|g| g.covariance.clone());
                let cov = cov.unwrap_or_else(|| vec![vec![0.0; 5]; 5]);
                let fs = FeasibilitySettings::default();
                let sol = largest_theta_at_confidence(&model, &space, &cov, p, &settings, &fs)?;
                let (keys, human) = (sol.keys(), sol.human(&model));
                (sol.result, Some(keys), human, None)
            }
            None => {
                let mut goal = Goal::new(&model, objective, self.flow_conditions(), self.steps)?;
                let result = maximize_goal(&mut goal, &space, &settings)?;
                let human = result.report(&model, &space, &settings).human(&model);
                let reference = self
                    .reference
                    .map(|r| compare_reference(&mut goal, r, result.objective.1, self.steps))
                    .transpose()?;
                (result, None, human, reference)
            }
        };
        if let Some(w) = result.gait.domain_warning(skel.max_segments()) {
            notes.push(format!("warning: {w}"));
        }
        let report = result.report(&model, &space, &settings);
        let headroom = given
            .map(|g| headroom((&skel, &model, &limits), self.steps, g, report.amplitude_mm))
            .transpose()?;
        if let Some(h) = &headroom {
            human = format!(
                "{human}\n{}\ngiven gait: {}",
                headroom_line(&report, h, self.confidence),
                h.given_verdict.verdict_line
            );
        }
        if let Some(cmp) = &reference {
            human = format!("{human}\n{}", reference_line(objective, cmp));
        }
        let answer = MaxampAnswer {
            report,
            confidence,
            headroom,
            reference,
            solved: result.status == Status::Solved,
            human,
        };
        if let (Some(o), Some(dir)) = (out, &folder) {
            o.write("maxamp.json", super::to_json(&answer)?.as_bytes())?;
            if let Some(cmp) = &answer.reference {
                o.write("reference.json", super::to_json(cmp)?.as_bytes())?;
            }
            o.commit()?;
            notes.push(format!("wrote {}", dir.display()));
        }
        Ok(Outcome { answer, notes })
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
