//! Problem files: a study described in TOML and run by `raygait run`.
//!
//! Every problem has a `kind`; paths inside are relative to the problem
//! file's folder. Unknown keys are refused. Outputs go to `output_dir`
//! (default `out/<problem name>` beside the problem's folder's parent), each
//! written atomically.

use crate::analysis::envelope::{EnvelopeSetup, Study};
use crate::error::{toml_error, Error, InputError, Result};
use crate::model::gait::GaitDeg;
use crate::request::{
    self, fit::FitRequest, hydro::HydroRequest, maxamp::MaxampRequest, simulate::SimulateRequest,
    Answer, Place, Request,
};
use crate::request::{
    irjp::IrjpRequest, limits::LimitsRequest, rigidity::RigidityRequest,
    skeleton_synth::SkeletonSynthRequest, track_synth::TrackSynthRequest,
};
use crate::solvers::progress::{quiet, OnProgress};
use crate::studies::file::ProblemFile;
use serde::Deserialize;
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
    /// Every skeleton under every species' inputs (see [`crate::studies::swap`]).
    Swap(crate::studies::swap::SwapProblem),
    /// Tensile records to regional failure limits (read by
    /// [`crate::request::from_toml`]; `output_dir` defaults to
    /// `out/<problem name>`).
    #[serde(skip)]
    Limits(LimitsRequest),
    /// The rigid-segment check of scanned radials (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Rigidity(RigidityRequest),
    /// A skeleton's joint pattern changed (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Irjp(IrjpRequest),
    /// A synthetic skeleton (`kind = "skeleton_synth"`, read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    SkeletonSynth(SkeletonSynthRequest),
    /// A synthetic track (`kind = "track_synth"`, read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    TrackSynth(TrackSynthRequest),
    /// The largest feasible amplitude (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    Maxamp(Box<MaxampRequest>),
    /// An envelope over a grid of two gait inputs (see [`crate::analysis::envelope`]).
    Envelope(EnvelopeSetup),
    /// The paper's planform perturbation (`studies::TransplantProblem`).
    Transplant(crate::studies::transplant::TransplantProblem),
    /// Sobol indices over gait and IRJP factors (`studies::SobolProblem`).
    Sobol(crate::studies::experiments::SobolProblem),
    /// Morris effects over gait and IRJP factors (`studies::MorrisProblem`).
    Morris(crate::studies::experiments::MorrisProblem),
    /// Gait inputs fitted to a tracked fin edge (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Fit(Box<FitRequest>),
    /// The paper's findings, each under its criterion (`studies::findings`).
    Findings(crate::studies::findings::FindingsProblem),
    /// Generator parameters sampled against the findings (`studies::calibrate`).
    Calibrate(crate::studies::calibrate::CalibrateProblem),
    /// The Monte Carlo coverage of the fit's intervals (`studies::coverage`).
    Coverage(Box<crate::studies::coverage::CoverageProblem>),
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
        Some(FitRequest::KIND) => Problem::Fit(Box::new(request::from_toml(text, file)?)),
        Some(MaxampRequest::KIND) => Problem::Maxamp(Box::new(request::from_toml(text, file)?)),
        Some(LimitsRequest::KIND) => Problem::Limits(request::from_toml(text, file)?),
        Some(RigidityRequest::KIND) => Problem::Rigidity(request::from_toml(text, file)?),
        Some(IrjpRequest::KIND) => Problem::Irjp(request::from_toml(text, file)?),
        Some(SkeletonSynthRequest::KIND) => Problem::SkeletonSynth(request::from_toml(text, file)?),
        Some(TrackSynthRequest::KIND) => Problem::TrackSynth(request::from_toml(text, file)?),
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
        Problem::Simulate(r) => run_request(lp, r),
        Problem::Hydro(r) => run_request(lp, r),
        Problem::Swap(p) => crate::studies::swap::run_swap(&lp.file, p),
        Problem::Limits(r) => run_request(lp, r),
        Problem::Rigidity(r) => run_request(lp, r),
        Problem::Irjp(r) => run_request(lp, r),
        Problem::SkeletonSynth(r) => run_request(lp, r),
        Problem::TrackSynth(r) => run_request(lp, r),
        Problem::Maxamp(r) => run_request(lp, r.as_ref()),
        Problem::Envelope(p) => run_envelope(lp, p, progress),
        Problem::Transplant(p) => run_transplant(lp, p),
        Problem::Sobol(p) => run_sobol(lp, p, progress),
        Problem::Morris(p) => run_morris(lp, p, progress),
        Problem::Fit(r) => run_request(lp, r.as_ref()),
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
        Problem::Fit(r) => request_json(lp, r.as_ref()),
        Problem::Maxamp(r) => request_json(lp, r.as_ref()),
        Problem::Limits(r) => request_json(lp, r),
        Problem::Rigidity(r) => request_json(lp, r),
        Problem::Irjp(r) => request_json(lp, r),
        Problem::SkeletonSynth(r) => request_json(lp, r),
        Problem::TrackSynth(r) => request_json(lp, r),
        Problem::Findings(p) => {
            let (report, _) = crate::studies::findings::run_findings(&lp.file, p)?;
            Ok((crate::studies::experiments::json(&report)?, Vec::new()))
        }
        _ => Err(Error::input(
            &lp.file.path,
            None,
            InputError::other(
                None,
                "`run --json` prints the report of the request kinds (simulate, hydro, fit, maxamp, limits, rigidity, irjp, skeleton_synth, track_synth) and of `kind = \"findings\"`; this kind writes its JSON to its output folder",
            ),
        )),
    }
}

fn run_transplant(
    lp: &LoadedProblem,
    p: &crate::studies::transplant::TransplantProblem,
) -> Result<Vec<String>> {
    let source = lp.file.existing("source", &p.source)?;
    let target = lp.file.existing("target", &p.target)?;
    let regions = lp.file.existing("regions", &p.regions)?;
    let dir = lp.file.output_dir(&p.output_dir);
    let oracle = crate::studies::experiments::default_oracle(&p.part1.into(), p.steps);
    let (_, lines) = crate::studies::transplant::run_transplant(
        p,
        &lp.file.path,
        [&source, &target, &regions],
        oracle.as_ref(),
        &dir,
    )?;
    Ok(lines)
}

fn global_spec(
    lp: &LoadedProblem,
    k: &GlobalKeys<'_>,
) -> Result<crate::analysis::sensitivity::FinSpec> {
    let skel = match k.skeleton {
        Some(s) => Some(lp.file.existing("skeleton", s)?),
        None => None,
    };
    let base = crate::studies::experiments::global_base(skel.as_deref(), k.preset.as_deref())?;
    let regions = match k.regions {
        Some(r) => Some((
            crate::model::regions::RegionSet::read(&lp.file.existing("regions", r)?)?,
            k.level,
        )),
        None => None,
    };
    Ok(crate::analysis::sensitivity::FinSpec {
        base,
        gait: k.gait.into(),
        output: k.output,
        regions,
        samples: k.steps,
        pivot: k.pivot,
    })
}

/// The keys a Sobol or Morris problem shares.
struct GlobalKeys<'a> {
    title: &'a str,
    skeleton: &'a Option<PathBuf>,
    preset: &'a Option<String>,
    regions: &'a Option<PathBuf>,
    level: f64,
    output: crate::analysis::sensitivity::Output,
    gait: GaitDeg,
    ranges: &'a str,
    steps: usize,
    pivot: Option<[f64; 2]>,
    output_dir: &'a Option<PathBuf>,
}

/// The [`GlobalKeys`] of a Sobol or Morris problem, which name them alike.
macro_rules! global_keys {
    ($p:expr) => {
        GlobalKeys {
            title: &$p.title,
            skeleton: &$p.skeleton,
            preset: &$p.preset,
            regions: &$p.regions,
            level: $p.level,
            output: $p.output,
            gait: $p.gait,
            ranges: &$p.ranges,
            steps: $p.steps,
            pivot: $p.pivot,
            output_dir: &$p.output_dir,
        }
    };
}
fn run_sobol(
    lp: &LoadedProblem,
    p: &crate::studies::experiments::SobolProblem,
    progress: OnProgress<'_>,
) -> Result<Vec<String>> {
    let settings = crate::analysis::sensitivity::sobol::SobolSettings {
        samples: p.samples,
        bootstrap: p.bootstrap,
        confidence: p.confidence,
        seed: p.seed,
    };
    run_global(lp, global_keys!(p), |spec, factors, oracle, dir| {
        crate::studies::experiments::run_sobol(spec, factors, &settings, oracle, dir, progress)
            .map(|(_, lines)| lines)
    })
}

fn run_morris(
    lp: &LoadedProblem,
    p: &crate::studies::experiments::MorrisProblem,
    progress: OnProgress<'_>,
) -> Result<Vec<String>> {
    let settings = crate::analysis::sensitivity::sobol::MorrisSettings {
        trajectories: p.trajectories,
        levels: p.levels,
        seed: p.seed,
    };
    run_global(lp, global_keys!(p), |spec, factors, oracle, dir| {
        crate::studies::experiments::run_morris(spec, factors, &settings, oracle, dir, progress)
            .map(|(_, lines)| lines)
    })
}

/// A global study (Sobol or Morris) of the problem keys `k`: the fin spec,
/// factors, oracle and output folder built once, then `run`, with the
/// problem's title first in the report.
fn run_global(
    lp: &LoadedProblem,
    k: GlobalKeys<'_>,
    run: impl FnOnce(
        crate::analysis::sensitivity::FinSpec,
        &[crate::analysis::sensitivity::sobol::Factor],
        &dyn crate::analysis::amplitude::AmplitudeOracle,
        &Path,
    ) -> Result<Vec<String>>,
) -> Result<Vec<String>> {
    let spec = global_spec(lp, &k)?;
    let factors = crate::analysis::sensitivity::sobol::parse_ranges(k.ranges)?;
    let dir = lp.file.output_dir(k.output_dir);
    let oracle = crate::studies::experiments::default_oracle(&spec.gait, spec.samples);
    let mut lines = run(spec, &factors, oracle.as_ref(), &dir)?;
    if !k.title.is_empty() {
        lines.insert(0, k.title.to_string());
    }
    Ok(lines)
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
fn run_request<R: Request>(lp: &LoadedProblem, r: &R) -> Result<Vec<String>> {
    let outcome = request::answer(r, &Place::problem(&lp.file.path), &quiet)?;
    let (wrote, mut lines): (Vec<String>, Vec<String>) = outcome
        .notes
        .into_iter()
        .partition(|l| l.starts_with("wrote "));
    if let Some(title) = title_of(r) {
        lines.push(title);
    }
    let human = outcome.answer.human();
    if !human.is_empty() {
        lines.push(human);
    }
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
