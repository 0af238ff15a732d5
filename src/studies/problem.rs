//! Problem files: a study described in TOML and run by `raygait run`.
//!
//! Every problem has a `kind`; paths inside are relative to the problem
//! file's folder. Unknown keys are refused. Outputs go to `output_dir`
//! (default `out/<problem name>` beside the problem's folder's parent), each
//! written atomically.

use crate::analysis::envelope::{EnvelopeSetup, Study};
use crate::analysis::fit::{fit_track, Constraint, FitCurves, FitSettings};
use crate::analysis::hydro::FlowConditions;
use crate::analysis::maxamp::{
    maximize_goal, Goal, MaxAmpSettings, Model, Objective, SpaceSpec, Target,
};
use crate::error::{toml_error, Error, InputError, Result};
use crate::io::track::read_track;
use crate::io::OutputSet;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::{Limits, RegionSet};
use crate::model::track::DlcConfig;
use crate::request::global::{MorrisRequest, SobolRequest};
use crate::request::sensitivity::LocalRequest;
use crate::request::{
    self, hydro::HydroRequest, simulate::SimulateRequest, Answer, Place, Request,
};
use crate::solvers::progress::{quiet, OnProgress};
use crate::studies::file::ProblemFile;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A problem file.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Problem {
    /// One skeleton under one gait (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    Simulate(SimulateRequest),
    /// The thrust and power of one gait (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    Hydro(HydroRequest),
    /// Local IRJP sensitivity (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    Sensitivity(LocalRequest),
    /// Sobol indices over gait and IRJP factors (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    Sobol(SobolRequest),
    /// Morris effects over gait and IRJP factors (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    Morris(MorrisRequest),
    /// Every skeleton under every species' inputs (see [`crate::studies::swap`]).
    Swap(crate::studies::swap::SwapProblem),
    /// Tensile records to regional failure limits.
    Limits(LimitsProblem),
    /// The largest feasible amplitude (see [`crate::analysis::maxamp`]).
    Maxamp(MaxampProblem),
    /// An envelope over a grid of two gait inputs (see [`crate::analysis::envelope`]).
    Envelope(EnvelopeSetup),
    /// The paper's planform perturbation (`studies::TransplantProblem`).
    Transplant(crate::studies::transplant::TransplantProblem),
    /// Gait inputs fitted to a tracked fin edge.
    Fit(Box<FitProblem>),
    /// The paper's findings, each under its criterion (`studies::findings`).
    Findings(crate::studies::findings::FindingsProblem),
    /// Generator parameters sampled against the findings (`studies::calibrate`).
    Calibrate(crate::studies::calibrate::CalibrateProblem),
    /// The Monte Carlo coverage of the fit's intervals (`studies::coverage`).
    Coverage(Box<crate::studies::coverage::CoverageProblem>),
}

/// `kind = "fit"`: gait inputs fitted to a track, within strain limits when
/// `regions` is given. Writes `fit.json` (the `fit --json` object) and,
/// unless `plot = false`, `fit.svg` and `fit.png`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitProblem {
    /// Free text shown in reports.
    #[serde(default)]
    pub title: String,
    /// Skeleton joint table.
    pub skeleton: PathBuf,
    /// Flatness tolerance (mm); default 1% of the chord.
    #[serde(default)]
    pub max_rest_z: Option<f64>,
    /// Track: tidy CSV or DeepLabCut CSV.
    pub track: PathBuf,
    /// DeepLabCut sidecar TOML (needed for a DeepLabCut track).
    #[serde(default)]
    pub dlc: Option<PathBuf>,
    /// Region file of failure-strain limits.
    #[serde(default)]
    pub regions: Option<PathBuf>,
    /// Level k of the limits.
    #[serde(default)]
    pub level: f64,
    /// Fit settings (`[fit]`, `[fit.fix]`, `[fit.bounds]`).
    #[serde(default)]
    pub fit: FitSettings,
    /// Output folder.
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
    /// Write the model-against-data figure.
    #[serde(default = "default_plot")]
    pub plot: bool,
}

fn default_plot() -> bool {
    true
}

/// `kind = "maxamp"`: the largest feasible amplitude of one skeleton.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaxampProblem {
    /// Free text shown in reports.
    #[serde(default)]
    pub title: String,
    /// Skeleton joint table.
    pub skeleton: PathBuf,
    /// Flatness tolerance (mm); default 1% of the chord.
    #[serde(default)]
    pub max_rest_z: Option<f64>,
    /// Region file.
    pub regions: PathBuf,
    /// Level k.
    #[serde(default)]
    pub level: f64,
    /// `tip` or `station:C`.
    #[serde(default = "default_target")]
    pub target: Target,
    /// Fixed inputs (degrees for angles), e.g. `nc = 0.2`.
    #[serde(default)]
    pub fix: BTreeMap<String, f64>,
    /// Bounds, e.g. `theta_max = [0, 5]`.
    #[serde(default)]
    pub bounds: BTreeMap<String, [f64; 2]>,
    /// Inputs to free beyond theta_max, nc, ns (e.g. `["delta"]`).
    #[serde(default)]
    pub free: Vec<String>,
    /// delta = ratio * theta_max.
    #[serde(default)]
    pub delta_ratio: Option<f64>,
    /// What to maximize (default the amplitude; see
    /// [`crate::analysis::maxamp::Objective`]).
    #[serde(default)]
    pub objective: Objective,
    /// The flow of a hydro objective (`[flow]`: `speed` m/s, `frequency`
    /// Hz, `density` kg/m^3).
    #[serde(default)]
    pub flow: Option<FlowConditions>,
    /// A gait to compare with the optimum (`[reference]`, degrees): its
    /// objective value and its ratio to the optimum's are reported and
    /// written to `reference.json`.
    #[serde(default)]
    pub reference: Option<GaitDeg>,
    /// Samples per cycle.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// Output folder.
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
}

fn default_target() -> Target {
    Target::Tip
}

/// `kind = "limits"`: tensile records to regional failure limits (see
/// [`crate::analysis::tensile`]). Writes `regions.toml` (one `regions_<species>.toml`
/// per species when there are several), `limits.json`, `samples.csv` and
/// the figures to `output_dir`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsProblem {
    /// Free text shown in reports.
    #[serde(default)]
    pub title: String,
    /// Folders and files of tensile records (as `raygait limits --tests`).
    pub tests: Vec<PathBuf>,
    /// One sites file per species.
    pub sites: Vec<PathBuf>,
    /// Output folder.
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
    /// Draw the figures (default true).
    #[serde(default = "default_true")]
    pub plots: bool,
}

fn default_true() -> bool {
    true
}

fn default_steps() -> usize {
    100
}

/// A problem file read from disk, with its folder for relative paths.
#[derive(Debug, Clone)]
pub struct LoadedProblem {
    /// The problem.
    pub problem: Problem,
    /// The file it came from.
    pub file: ProblemFile,
}

/// Parses problem TOML text; `file` labels errors.
pub fn parse_problem(text: &str, file: &Path) -> Result<LoadedProblem> {
    #[derive(Deserialize)]
    struct Kind {
        kind: Option<String>,
    }
    let kind = toml::from_str::<Kind>(text)
        .map_err(|e| toml_error(text, file, &e))?
        .kind;
    let problem = match kind.as_deref() {
        Some(SimulateRequest::KIND) => Problem::Simulate(request::from_toml(text, file)?),
        Some(HydroRequest::KIND) => Problem::Hydro(request::from_toml(text, file)?),
        Some(LocalRequest::KIND) => Problem::Sensitivity(request::from_toml(text, file)?),
        Some(SobolRequest::KIND) => Problem::Sobol(request::from_toml(text, file)?),
        Some(MorrisRequest::KIND) => Problem::Morris(request::from_toml(text, file)?),
        _ => toml::from_str(text).map_err(|e| toml_error(text, file, &e))?,
    };
    Ok(LoadedProblem {
        problem,
        file: ProblemFile {
            path: file.to_path_buf(),
        },
    })
}

/// Reads a problem file.
pub fn load_problem(path: &Path) -> Result<LoadedProblem> {
    let bytes = crate::io::read(path)?;
    let text =
        std::str::from_utf8(&bytes).map_err(|_| Error::input(path, None, InputError::NotText))?;
    parse_problem(text, path)
}

/// Runs a loaded problem; returns the lines to show the user.
pub fn run_problem(lp: &LoadedProblem) -> Result<Vec<String>> {
    run_problem_with(lp, &quiet)
}

/// [`run_problem`], reporting to `progress` the model evaluations of a
/// Sobol or Morris study, the samples of a calibration, the replicates of
/// a coverage study and the cells of an envelope.
pub fn run_problem_with(lp: &LoadedProblem, progress: OnProgress<'_>) -> Result<Vec<String>> {
    match &lp.problem {
        Problem::Simulate(r) => run_request(lp, r, progress),
        Problem::Hydro(r) => run_request(lp, r, progress),
        Problem::Sensitivity(r) => run_request(lp, r, progress),
        Problem::Sobol(r) => run_request(lp, r, progress),
        Problem::Morris(r) => run_request(lp, r, progress),
        Problem::Swap(p) => crate::studies::swap::run_swap(&lp.file, p),
        Problem::Limits(p) => run_limits(lp, p),
        Problem::Maxamp(p) => run_maxamp(lp, p),
        Problem::Envelope(p) => run_envelope(lp, p, progress),
        Problem::Transplant(p) => run_transplant(lp, p),
        Problem::Fit(p) => run_fit(lp, p),
        Problem::Findings(p) => crate::studies::findings::run_findings(&lp.file, p).map(|(_, l)| l),
        Problem::Calibrate(p) => crate::studies::calibrate::run_calibrate(&lp.file, p, progress),
        Problem::Coverage(p) => crate::studies::coverage::run_coverage(&lp.file, p, progress),
    }
}

/// Runs a loaded problem whose kind has a JSON report and returns that
/// report with the run's notes (`warning: ...`, `wrote PATH`), for
/// `raygait run --json`: the same object as the command's `--json` for
/// the request kinds, `{"findings": [...]}` for `findings`. Refuses the
/// other kinds, which write their JSON to their output folder.
pub fn run_problem_json(lp: &LoadedProblem) -> Result<(String, Vec<String>)> {
    match &lp.problem {
        Problem::Simulate(r) => request_json(lp, r),
        Problem::Hydro(r) => request_json(lp, r),
        Problem::Sensitivity(r) => request_json(lp, r),
        Problem::Sobol(r) => request_json(lp, r),
        Problem::Morris(r) => request_json(lp, r),
        Problem::Findings(p) => {
            let (report, _) = crate::studies::findings::run_findings(&lp.file, p)?;
            Ok((crate::studies::experiments::json(&report)?, Vec::new()))
        }
        _ => Err(Error::input(
            &lp.file.path,
            None,
            InputError::other(
                None,
                "`run --json` prints the report of the request kinds (simulate, hydro, sensitivity, sobol, morris) and of `kind = \"findings\"`; this kind writes its JSON to its output folder",
            ),
        )),
    }
}

fn run_fit(lp: &LoadedProblem, p: &FitProblem) -> Result<Vec<String>> {
    let (skel, mut lines) = lp.file.skeleton("skeleton", &p.skeleton, p.max_rest_z)?;
    let track_path = lp.file.existing("track", &p.track)?;
    let dlc = match &p.dlc {
        Some(d) => Some(DlcConfig::read(&lp.file.existing("dlc", d)?)?.resolve()?),
        None => None,
    };
    let track = read_track(&track_path, dlc.as_ref())?;
    lines.extend(track.warnings.iter().map(|w| format!("warning: {w}")));
    let limits = match &p.regions {
        Some(r) => {
            let set = RegionSet::read(&lp.file.existing("regions", r)?)?;
            Some(Limits::new(&skel, &set, p.level)?)
        }
        None => None,
    };
    let constraint = limits.as_ref().map(|limits| Constraint { limits });
    let dir = lp.file.output_dir(&p.output_dir);
    let out = OutputSet::open(&dir)?;
    lines.extend(out.warning_lines());
    let outcome = fit_track(&skel, &track, constraint, &p.fit)?;
    let json = serde_json::to_string_pretty(&outcome.report)
        .map_err(|e| Error::setting("report", e.to_string()))?;
    out.write("fit.json", json.as_bytes())?;
    if p.plot {
        let curves = FitCurves::new(&skel, &track, &outcome, 200)?;
        let r = &outcome.report.fit;
        let title = format!(
            "{}: theta_max {:.3} deg, Nc {:.3}, Ns {:.3}, delta {:.3} deg, nrmse {:.2}%",
            if p.title.is_empty() {
                track_path.display().to_string()
            } else {
                p.title.clone()
            },
            r.theta_max_deg,
            r.nc,
            r.ns,
            r.delta_deg,
            100.0 * r.nrmse
        );
        crate::plot::save(
            &crate::plot::fit::FitFigure {
                curves: &curves,
                title,
            },
            &out.path("fit"),
            (1350, 820),
        )?;
    }
    if !p.title.is_empty() {
        lines.push(p.title.clone());
    }
    lines.push(outcome.human());
    lines.extend(
        outcome
            .report
            .warnings
            .iter()
            .map(|w| format!("warning: {w}")),
    );
    out.commit()?;
    lines.push(format!("wrote {}", dir.display()));
    Ok(lines)
}

fn run_transplant(
    lp: &LoadedProblem,
    p: &crate::studies::transplant::TransplantProblem,
) -> Result<Vec<String>> {
    let source = lp.file.existing("source", &p.source)?;
    let target = lp.file.existing("target", &p.target)?;
    let regions = lp.file.existing("regions", &p.regions)?;
    let dir = lp.file.output_dir(&p.output_dir);
    let oracle = crate::request::sensitivity::default_oracle(&p.part1.into(), p.steps);
    let (_, lines) = crate::studies::transplant::run_transplant(
        p,
        &lp.file.path,
        [&source, &target, &regions],
        oracle.as_ref(),
        &dir,
    )?;
    Ok(lines)
}

fn run_limits(lp: &LoadedProblem, p: &LimitsProblem) -> Result<Vec<String>> {
    let resolve_all = |item: &str, list: &[PathBuf]| -> Result<Vec<PathBuf>> {
        if list.is_empty() {
            return Err(Error::input(
                &lp.file.path,
                None,
                InputError::OutOfRange {
                    item: item.into(),
                    value: "[]".into(),
                    reason: "name at least one path".into(),
                },
            ));
        }
        list.iter()
            .map(|q| {
                let full = lp.file.resolve(q);
                if full.exists() {
                    Ok(full)
                } else {
                    Err(Error::input(
                        &lp.file.path,
                        None,
                        InputError::MissingFile {
                            item: item.into(),
                            target: full.display().to_string(),
                            reason: "no such file or folder".into(),
                        },
                    ))
                }
            })
            .collect()
    };
    let tests = resolve_all("tests", &p.tests)?;
    let sites = resolve_all("sites", &p.sites)?;
    let dir = lp.file.output_dir(&p.output_dir);
    let out = crate::studies::tensile::LimitsOutput {
        regions: dir.join("regions.toml"),
        plots: p.plots.then(|| dir.clone()),
        samples_csv: Some(dir.join("samples.csv")),
        json: Some(dir.join("limits.json")),
    };
    let outcome = crate::studies::tensile::run_limits(&tests, &sites, &out)?;
    let mut lines = Vec::new();
    if !p.title.is_empty() {
        lines.push(p.title.clone());
    }
    lines.push(outcome.analysis.report.human());
    lines.push(format!(
        "wrote {} ({} files)",
        dir.display(),
        outcome.written.len()
    ));
    Ok(lines)
}

fn run_maxamp(lp: &LoadedProblem, p: &MaxampProblem) -> Result<Vec<String>> {
    let (skel, mut lines) = lp.file.skeleton("skeleton", &p.skeleton, p.max_rest_z)?;
    let set = RegionSet::read(&lp.file.existing("regions", &p.regions)?)?;
    let limits = Limits::new(&skel, &set, p.level)?;
    let model = Model::new(&skel, &limits, p.target)?;
    let space = SpaceSpec {
        fix: p.fix.clone(),
        bounds: p.bounds.clone(),
        free: p.free.clone(),
        delta_ratio: p.delta_ratio,
    }
    .space()?;
    let settings = MaxAmpSettings {
        steps: p.steps,
        ..MaxAmpSettings::default()
    };
    let dir = lp.file.output_dir(&p.output_dir);
    let out = OutputSet::open(&dir)?;
    lines.extend(out.warning_lines());
    let mut goal = Goal::new(&model, p.objective, p.flow, p.steps)?;
    let result = maximize_goal(&mut goal, &space, &settings)?;
    let report = result.report(&model, &space, &settings);
    let json = serde_json::to_string_pretty(&report)
        .map_err(|e| Error::setting("maxamp", e.to_string()))?;
    out.write("maxamp.json", json.as_bytes())?;
    let reference = match &p.reference {
        Some(r) => {
            let cmp = compare_reference(&mut goal, *r, result.objective.1, p.steps)?;
            let json = serde_json::to_string_pretty(&cmp)
                .map_err(|e| Error::setting("reference", e.to_string()))?;
            out.write("reference.json", json.as_bytes())?;
            Some(cmp)
        }
        None => None,
    };
    out.commit()?;
    if !p.title.is_empty() {
        lines.push(p.title.clone());
    }
    lines.push(report.human(&model));
    if let Some(cmp) = reference {
        let text = |v: Option<f64>, digits: usize| {
            v.map_or("undefined".into(), |v| format!("{v:.digits$}"))
        };
        lines.push(format!(
            "reference gait: {} {} ({} of the optimum), {}",
            p.objective,
            text(cmp.objective_value, 4),
            text(cmp.ratio_to_optimum, 3),
            if cmp.feasible {
                "feasible"
            } else {
                "over a limit"
            }
        ));
    }
    lines.push(format!("wrote {}", dir.display()));
    Ok(lines)
}

/// `reference.json` of a maxamp problem: a given gait against the optimum.
#[derive(Debug, Clone, serde::Serialize)]
struct ReferenceComparison {
    gait: GaitDeg,
    objective: Objective,
    objective_value: Option<f64>,
    optimum: Option<f64>,
    ratio_to_optimum: Option<f64>,
    feasible: bool,
    peak_strain_ratio: f64,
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

fn run_envelope(
    lp: &LoadedProblem,
    p: &EnvelopeSetup,
    progress: OnProgress<'_>,
) -> Result<Vec<String>> {
    lp.file.existing("skeleton", &p.skeleton)?;
    lp.file.existing("regions", &p.regions)?;
    let base = lp.file.path.parent().unwrap_or(Path::new("."));
    let study = Study::new(p, base)?;
    let dir = lp.file.output_dir(&p.output_dir);
    let outcome = crate::studies::envelope::run(&study, &dir, None, 0, progress)?;
    let mut lines = study.warnings.clone();
    if !p.title.is_empty() {
        lines.push(p.title.clone());
    }
    lines.extend(outcome.notes);
    let c = &outcome.envelope.config;
    lines.push(format!(
        "envelope: {} x {} cells over {} x {}; {} computed, {} resumed from the checkpoint",
        c.x.n,
        c.y.n,
        c.x.param.name(),
        c.y.param.name(),
        outcome.computed,
        outcome.resumed
    ));
    for w in &outcome.written {
        lines.push(format!("wrote {}", w.display()));
    }
    Ok(lines)
}

/// A request kind of problem: its notes, the problem's title, the
/// answer's summary and the `wrote` lines, in the order the command line
/// prints them.
fn run_request<R: Request>(
    lp: &LoadedProblem,
    r: &R,
    progress: OnProgress<'_>,
) -> Result<Vec<String>> {
    let outcome = request::answer(r, &Place::problem(&lp.file.path), progress)?;
    let (wrote, mut lines): (Vec<String>, Vec<String>) = outcome
        .notes
        .into_iter()
        .partition(|l| l.starts_with("wrote "));
    if let Some(title) = title_of(r) {
        lines.push(title);
    }
    lines.push(outcome.answer.human());
    lines.extend(wrote);
    Ok(lines)
}

/// The title of a request, when it has a non-empty one.
fn title_of<R: Request>(r: &R) -> Option<String> {
    serde_json::to_value(r)
        .ok()?
        .get("title")?
        .as_str()
        .filter(|t| !t.is_empty())
        .map(str::to_string)
}

fn request_json<R: Request>(lp: &LoadedProblem, r: &R) -> Result<(String, Vec<String>)> {
    let outcome = request::answer(r, &Place::problem(&lp.file.path), &quiet)?;
    Ok((request::to_json(&outcome.answer)?, outcome.notes))
}
