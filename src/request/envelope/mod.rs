//! `envelope`: the largest feasible flap over a grid of two gait inputs
//! (see [`crate::analysis::envelope`]), swept with a checkpoint, whole or as
//! one shard of an array job ([`sweep`]); and `envelope query`, answers
//! from a saved envelope without simulating ([`query`]).

pub mod query;
pub mod report;
pub mod sweep;

use super::lists::{Assign, SpaceArgs};
use super::{
    space_spec, Answer, Fin, FlowSpec, GaitRef, GridAxis, LimitsSpec, Outcome, Place, Report,
    Request, Unknown,
};
use crate::analysis::envelope::{Envelope, EnvelopeSetup, Shard, Study, DEFAULT_X, DEFAULT_Y};
use crate::analysis::hydro::FlowConditions;
use crate::analysis::maxamp::{MaxAmpSettings, Objective, Param, Target};
use crate::error::{Error, Result};
use crate::io::fnv1a64;
use crate::io::gait::GaitFile;
use crate::model::gait::GaitDeg;
use crate::solvers::progress::{Counter, OnProgress};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The largest feasible theta_max, and the amplitude or hydro objective it
/// allows, in every cell of a grid over two gait inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct EnvelopeRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// The strain limits (the region file is required).
    #[command(flatten)]
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// X axis `NAME:FROM:TO:N` (nc, ns or delta; delta in degrees).
    #[arg(long, default_value_t = GridAxis::Given(DEFAULT_X), allow_hyphen_values = true, value_parser = GridAxis::lenient)]
    pub x: GridAxis,
    /// Y axis `NAME:FROM:TO:N`.
    #[arg(long, default_value_t = GridAxis::Given(DEFAULT_Y), allow_hyphen_values = true, value_parser = GridAxis::lenient)]
    pub y: GridAxis,
    /// `tip` or `station:C`.
    #[arg(long, default_value = "tip")]
    pub target: String,
    /// What each cell maximizes within the limits: `amplitude` (at the
    /// target), or, from the first-order hydro estimate (needs --speed and
    /// --frequency), `thrust`, `efficiency` or `thrust-per-power`.
    #[arg(long, default_value = "amplitude")]
    pub objective: String,
    /// The flow of a hydro objective.
    #[command(flatten)]
    #[serde(flatten)]
    pub flow: FlowSpec,
    /// A gait (a `raygait fit --json` output, or JSON/TOML with the gait
    /// keys) whose inputs that are not axes are kept in every cell: its Nc
    /// or Ns, its phase, and, unless delta is an axis, its up:down flap
    /// ratio. Its theta_max is the default contour.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["fix", "delta_ratio"])]
    pub gait: Option<GaitRef>,
    /// The inputs that are not axes, and theta_max's bounds: the gait
    /// space of maxamp, of which an envelope takes the fixed inputs, the
    /// bounds of theta_max and the delta ratio (its axes are its free
    /// inputs).
    #[command(flatten)]
    #[serde(flatten)]
    pub space: SpaceArgs,
    /// Whose Table 1 gait to mark: cownose, atlantic or both. Default: from
    /// the region file's `species`.
    #[arg(long)]
    pub species: Option<String>,
    /// theta_max (deg) of the feasible-boundary contour. Default: the
    /// marked species' Table 1 theta_max.
    #[arg(long)]
    #[serde(alias = "contour_theta_max_deg")]
    pub contour_theta_max: Option<f64>,
    /// Samples per cycle.
    #[arg(long, default_value_t = MaxAmpSettings::default().steps)]
    pub steps: usize,
    /// Scan step in theta_max (deg).
    #[arg(long, default_value_t = MaxAmpSettings::default().scan_step_deg)]
    #[serde(alias = "scan_step_deg")]
    pub scan_step: f64,
    /// Tolerance on theta_max (deg).
    #[arg(long, default_value_t = MaxAmpSettings::default().theta_tol_deg)]
    #[serde(alias = "theta_tol_deg")]
    pub theta_tol: f64,
    /// Compute one slice `I/N` of the cells (1 <= I <= N), for job arrays;
    /// join the slices with `raygait envelope merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// The flow as one `[flow]` table (`speed`, `frequency`, `density`;
    /// problem files written before those keys were the command's flags).
    #[arg(skip)]
    #[serde(rename = "flow")]
    pub flow_table: Option<FlowConditions>,
    /// The report folder and title. Without a folder (the library, Python)
    /// the envelope is computed in memory and no file is written.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for EnvelopeRequest {
    fn default() -> Self {
        let settings = MaxAmpSettings::default();
        EnvelopeRequest {
            fin: Fin::default(),
            limits: LimitsSpec::default(),
            x: GridAxis::Given(DEFAULT_X),
            y: GridAxis::Given(DEFAULT_Y),
            target: "tip".into(),
            objective: Objective::default().name().into(),
            flow: FlowSpec::default(),
            gait: None,
            space: SpaceArgs::default(),
            species: None,
            contour_theta_max: None,
            steps: settings.steps,
            scan_step: settings.scan_step_deg,
            theta_tol: settings.theta_tol_deg,
            shard: None,
            threads: 0,
            flow_table: None,
            report: Report::default(),
            unknown: Unknown::default(),
        }
    }
}

/// What `envelope --json` prints and `envelope.json` holds: the envelope
/// (whole, or the shard's cells).
#[derive(Debug, Clone, Serialize)]
#[serde(transparent)]
pub struct EnvelopeAnswer {
    /// The envelope.
    pub envelope: Envelope,
    #[serde(skip)]
    human: String,
}

impl Answer for EnvelopeAnswer {
    fn human(&self) -> String {
        self.human.clone()
    }
}

impl EnvelopeAnswer {
    /// The answer of `envelope`, with its summary: the grid, the cells
    /// computed and resumed, and the best cell.
    pub fn new(envelope: Envelope, computed: usize, resumed: usize) -> EnvelopeAnswer {
        let c = &envelope.config;
        let shard = envelope.shard.map_or(String::new(), |s| {
            format!(" (shard {}/{})", s.index, s.count)
        });
        let human = format!(
            "envelope: {} x {} cells over {} x {}{shard}; {computed} computed, {resumed} resumed from the checkpoint\n{}",
            c.x.n,
            c.y.n,
            c.x.param.name(),
            c.y.param.name(),
            best_line(&envelope)
        );
        EnvelopeAnswer { envelope, human }
    }
}

/// The cell with the best value of the objective (the largest amplitude
/// by default), in words.
pub fn best_line(env: &Envelope) -> String {
    let c = &env.config;
    let hydro = c.objective.is_hydro();
    let best = env
        .cells
        .iter()
        .filter_map(|cell| {
            let (v, t) = if hydro {
                (cell.best_value?, cell.theta_at_best_deg?)
            } else {
                (cell.max_amplitude_mm?, cell.theta_at_max_amplitude_deg?)
            };
            Some((v, t, cell))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let what = if hydro {
        format!("best {}", c.objective.name())
    } else {
        "largest amplitude".to_string()
    };
    let (digits, unit) = if hydro {
        (4, c.objective.unit())
    } else {
        (2, "mm")
    };
    match best {
        Some((v, t, cell)) => format!(
            "{what} {} at {} = {}, {} = {} (theta_max {t:.4} deg, binding {})",
            format!("{v:.digits$} {unit}").trim_end(),
            c.x.param.name(),
            cell.x,
            c.y.param.name(),
            cell.y,
            cell.binding_region.as_deref().unwrap_or("none")
        ),
        None => "no cell has a feasible gait".into(),
    }
}

/// The warning, with a count, when cells' best gaits curl the margin of
/// the skeleton's `s` segments past 90 deg (the domain warning of
/// `simulate`, `hydro`, `fit` and `maxamp`).
fn curled_warning(env: &Envelope, s: usize) -> Option<String> {
    let n = env.curled_cells(s);
    (n > 0).then(|| format!(
        "warning: in {n} of {} cells the best gait curls the margin past 90 deg (S = {s} segments x (theta_max + |delta|)); there the fin folds over itself and the model's shapes and strains are not physical",
        env.cells.len()
    ))
}

impl EnvelopeRequest {
    fn shard(&self) -> Result<Option<Shard>> {
        self.shard.as_deref().map(Shard::parse).transpose()
    }

    fn flow_conditions(&self) -> Option<FlowConditions> {
        self.flow_table.or_else(|| self.flow.flow())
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

    /// The fixed inputs and delta ratio of every cell: the request's, or a
    /// given gait's inputs that are not axes, its phase, and its
    /// delta/theta_max unless delta is an axis.
    fn fixed(&self, given: Option<&GaitDeg>) -> Result<(Vec<Assign>, Option<f64>)> {
        let Some(g) = given else {
            return Ok((self.space.fix.clone(), self.space.delta_ratio));
        };
        let axes = [self.x.axis("x")?.param, self.y.axis("y")?.param];
        let mut fix = vec![Assign::new("phase", g.phase)];
        for (p, v) in [(Param::Nc, g.nc), (Param::Ns, g.ns)] {
            if !axes.contains(&p) {
                fix.push(Assign::new(p.name(), v));
            }
        }
        let ratio = if axes.contains(&Param::Delta) {
            None
        } else {
            Some(super::maxamp::delta_ratio(g)?)
        };
        Ok((fix, ratio))
    }

    /// The analysis' setup of the request, a gait given in it applied.
    fn setup(&self, given: Option<&GaitDeg>) -> Result<EnvelopeSetup> {
        let (fix, delta_ratio) = self.fixed(given)?;
        let spec = space_spec(&fix, &self.space.bounds, &[], delta_ratio)?;
        let regions = self.limits.regions.clone().unwrap_or_default();
        let mut setup = EnvelopeSetup::new(self.fin.file().to_path_buf(), regions);
        setup.max_rest_z = self.fin.max_rest_z;
        setup.level = self.limits.level;
        setup.target = Target::parse(&self.target)?;
        setup.objective = Objective::parse(&self.objective)?;
        setup.flow = self.flow_conditions();
        setup.x = self.x.axis("x")?;
        setup.y = self.y.axis("y")?;
        setup.fix = spec.fix;
        setup.bounds = spec.bounds;
        setup.delta_ratio = delta_ratio;
        setup.species = self.species.clone();
        setup.contour_theta_max_deg = self.contour_theta_max.or(given.map(|g| g.theta_max_deg));
        setup.steps = self.steps;
        setup.scan_step_deg = self.scan_step;
        setup.theta_tol_deg = self.theta_tol;
        Ok(setup)
    }

    /// The study of the request at `at` (its skeleton and regions read, or
    /// the ones in memory), with the report lines of reading them. Every
    /// setting is checked.
    pub fn study(&self, at: &Place) -> Result<(Study, Vec<String>)> {
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let set = at.required_regions(&self.limits)?;
        let checksums = match at.checksums() {
            Some(sums) => sums,
            None => {
                let sum = |item: &str, p: &Path| -> Result<u64> {
                    Ok(fnv1a64(&crate::io::read(&at.input(item, p)?)?))
                };
                let regions = self.limits.regions.as_deref().unwrap_or(Path::new(""));
                [sum("skeleton", self.fin.file())?, sum("regions", regions)?]
            }
        };
        let given = self.given(at)?;
        let setup = self.setup(given.as_ref().map(|g| &g.gait))?;
        notes.extend(given.into_iter().flat_map(|g| g.warnings));
        let study = Study::from_loaded(&setup, skel, Vec::new(), set, checksums)?;
        Ok((study, notes))
    }
}

impl Request for EnvelopeRequest {
    const KIND: &'static str = "envelope";
    type Answer = EnvelopeAnswer;

    fn validate(&self) -> Result<()> {
        self.limits.validate()?;
        let (x, y) = (self.x.axis("x")?, self.y.axis("y")?);
        if x.param == y.param {
            return Err(Error::setting(
                "y",
                format!(
                    "both axes are {}: sweep two different inputs",
                    x.param.name()
                ),
            ));
        }
        Target::parse(&self.target)?;
        Objective::parse(&self.objective)?;
        self.space.check_entries()?;
        if !self.space.free.is_empty() {
            return Err(Error::setting(
                "free",
                "an envelope's free inputs are its axes: sweep them as x and y",
            ));
        }
        if self.gait.is_some() && self.space.shapes_the_gait() {
            return Err(Error::setting(
                "gait",
                "a gait fixes the inputs that are not axes: give it without fix or delta_ratio",
            ));
        }
        if self.flow_table.is_some() && self.flow.flow().is_some() {
            return Err(Error::setting(
                "flow",
                "give the flow once: as speed and frequency, or as a [flow] table",
            ));
        }
        self.shard()?;
        crate::model::limits::check_count(
            "threads",
            self.threads,
            crate::model::limits::MAX_THREADS,
        )
    }

    fn run(&self, at: &Place, progress: OnProgress<'_>) -> Result<Outcome<EnvelopeAnswer>> {
        self.run_until(at, progress, &|| Ok(()))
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

impl EnvelopeRequest {
    /// [`Request::run`], stopped by the first error `go_on()` returns
    /// after a finished cell (a caller's cancel, e.g. Python's progress
    /// callback raising): that error is returned, and with an output
    /// folder its checkpoint keeps the cells done, so a rerun resumes.
    pub fn run_until(
        &self,
        at: &Place,
        progress: OnProgress<'_>,
        go_on: sweep::GoOn<'_>,
    ) -> Result<Outcome<EnvelopeAnswer>> {
        let (study, mut notes) = self.study(at)?;
        let shard = self.shard()?;
        let answer = match at.output_dir(&self.report.out)? {
            Some(dir) => {
                let outcome = sweep::run(&study, &dir, shard, self.threads, progress, go_on)?;
                notes.extend(outcome.notes.iter().map(|n| format!("note: {n}")));
                notes.extend(curled_warning(&outcome.envelope, study.skel.max_segments()));
                notes.extend(
                    outcome
                        .written
                        .iter()
                        .map(|p| format!("wrote {}", p.display())),
                );
                EnvelopeAnswer::new(outcome.envelope, outcome.computed, outcome.resumed)
            }
            None => {
                if shard.is_some() {
                    return Err(Error::setting(
                        "shard",
                        "a shard is written to its file: name the output folder (out)",
                    ));
                }
                let todo: Vec<usize> = (0..study.config.cells()).collect();
                let counter = Counter::resume(0, todo.len(), progress);
                let cells = study.compute(&todo, self.threads, &|_| {
                    counter.tick();
                    go_on()
                })?;
                let envelope = Envelope::new(study.config.clone(), None, cells);
                notes.extend(curled_warning(&envelope, study.skel.max_segments()));
                EnvelopeAnswer::new(envelope, todo.len(), 0)
            }
        };
        Ok(Outcome { answer, notes })
    }
}
