//! Problem files: a study described in TOML and run by `raygait run`.
//!
//! Every problem has a `kind`; paths inside are relative to the problem
//! file's folder. Unknown keys are refused. Outputs go to `output_dir`
//! (default `out/<problem name>` beside the problem's folder's parent), each
//! written atomically.

use crate::error::{toml_error, Error, InputError, Result};
use crate::request::global::{MorrisRequest, SobolRequest};
use crate::request::sensitivity::LocalRequest;
use crate::request::{
    self, design::DesignRequest, fit::FitRequest, hydro::HydroRequest, maxamp::MaxampRequest,
    simulate::SimulateRequest, Answer, Place, Request,
};
use crate::request::{
    envelope::query::EnvelopeQueryRequest, envelope::EnvelopeRequest, irjp::IrjpRequest,
    limits::LimitsRequest, pareto::ParetoRequest, report::ReportRequest, rigidity::RigidityRequest,
    skeleton_synth::SkeletonSynthRequest, track_synth::TrackSynthRequest,
};
use crate::solvers::progress::{quiet, OnProgress};
use crate::studies::file::ProblemFile;
use serde::Deserialize;
use std::path::Path;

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
    /// One gait on one fin as an HTML report (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Report(Box<ReportRequest>),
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
    /// An envelope over a grid of two gait inputs (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Envelope(Box<EnvelopeRequest>),
    /// The paper's planform perturbation (`studies::TransplantProblem`).
    Transplant(crate::studies::transplant::TransplantProblem),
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
    /// Answers from a saved envelope (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    EnvelopeQuery(EnvelopeQueryRequest),
    /// The Pareto front of thrust against efficiency (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Pareto(Box<ParetoRequest>),
    /// The joint pattern that maximizes a maxamp objective (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Design(Box<DesignRequest>),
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
        Some(LocalRequest::KIND) => Problem::Sensitivity(request::from_toml(text, file)?),
        Some(SobolRequest::KIND) => Problem::Sobol(request::from_toml(text, file)?),
        Some(MorrisRequest::KIND) => Problem::Morris(request::from_toml(text, file)?),
        Some(EnvelopeRequest::KIND) => Problem::Envelope(Box::new(request::from_toml(text, file)?)),
        Some(EnvelopeQueryRequest::KIND) => Problem::EnvelopeQuery(request::from_toml(text, file)?),
        Some(ParetoRequest::KIND) => Problem::Pareto(Box::new(request::from_toml(text, file)?)),
        Some(ReportRequest::KIND) => Problem::Report(Box::new(request::from_toml(text, file)?)),
        Some(DesignRequest::KIND) => Problem::Design(Box::new(request::from_toml(text, file)?)),
        _ => {
            let study = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
            refuse_unknown_study_keys(&study, text, file)?;
            study
        }
    };
    Ok(LoadedProblem {
        problem,
        file: ProblemFile {
            path: file.to_path_buf(),
        },
    })
}

/// Refuses a key of a study problem (swap, transplant, findings,
/// calibrate, coverage) that no field took, as the request readers do.
fn refuse_unknown_study_keys(study: &Problem, text: &str, file: &Path) -> Result<()> {
    fn refuse<P: serde::Serialize>(
        p: &P,
        unknown: &request::Unknown,
        text: &str,
        file: &Path,
    ) -> Result<()> {
        request::refuse_unknown(text, file, unknown, || request::keys_of(p))
    }
    match study {
        Problem::Swap(p) => refuse(p, &p.unknown, text, file),
        Problem::Transplant(p) => refuse(p, &p.unknown, text, file),
        Problem::Findings(p) => refuse(p, &p.unknown, text, file),
        Problem::Calibrate(p) => refuse(p, &p.unknown, text, file),
        Problem::Coverage(p) => refuse(p.as_ref(), &p.unknown, text, file),
        _ => Ok(()),
    }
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
        Problem::Limits(r) => run_request(lp, r, progress),
        Problem::Rigidity(r) => run_request(lp, r, progress),
        Problem::Irjp(r) => run_request(lp, r, progress),
        Problem::SkeletonSynth(r) => run_request(lp, r, progress),
        Problem::TrackSynth(r) => run_request(lp, r, progress),
        Problem::Maxamp(r) => run_request(lp, r.as_ref(), progress),
        Problem::Envelope(r) => run_request(lp, r.as_ref(), progress),
        Problem::Transplant(p) => run_transplant(lp, p),
        Problem::Fit(r) => run_request(lp, r.as_ref(), progress),
        Problem::Findings(p) => crate::studies::findings::run_findings(&lp.file, p).map(|(_, l)| l),
        Problem::Calibrate(p) => crate::studies::calibrate::run_calibrate(&lp.file, p, progress),
        Problem::Coverage(p) => crate::studies::coverage::run_coverage(&lp.file, p, progress),
        Problem::EnvelopeQuery(r) => run_request(lp, r, progress),
        Problem::Pareto(r) => run_request(lp, r.as_ref(), progress),
        Problem::Report(r) => run_request(lp, r.as_ref(), progress),
        Problem::Design(r) => run_request(lp, r.as_ref(), progress),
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
        Problem::Sensitivity(r) => request_json(lp, r),
        Problem::Sobol(r) => request_json(lp, r),
        Problem::Morris(r) => request_json(lp, r),
        Problem::Envelope(r) => request_json(lp, r.as_ref()),
        Problem::EnvelopeQuery(r) => request_json(lp, r),
        Problem::Pareto(r) => request_json(lp, r.as_ref()),
        Problem::Report(r) => request_json(lp, r.as_ref()),
        Problem::Design(r) => request_json(lp, r.as_ref()),
        Problem::Findings(p) => {
            let (report, _) = crate::studies::findings::run_findings(&lp.file, p)?;
            Ok((crate::studies::experiments::json(&report)?, Vec::new()))
        }
        _ => Err(Error::input(
            &lp.file.path,
            None,
            InputError::other(
                None,
                "`run --json` prints the report of the request kinds (simulate, hydro, fit, maxamp, limits, rigidity, irjp, skeleton_synth, track_synth, sensitivity, sobol, morris, envelope, envelope_query, pareto, report, design) and of `kind = \"findings\"`; this kind writes its JSON to its output folder",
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
    let regions = p.limits.regions.as_deref().ok_or_else(|| {
        Error::input(
            &lp.file.path,
            None,
            InputError::other(
                None,
                "name the region file of failure-strain limits: `regions`",
            ),
        )
    })?;
    let regions = lp.file.existing("regions", regions)?;
    let dir = lp.file.output_dir(&p.report.out)?;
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
        .map(crate::error::printable)
}

fn request_json<R: Request>(lp: &LoadedProblem, r: &R) -> Result<(String, Vec<String>)> {
    let outcome = request::answer(r, &Place::problem(&lp.file.path), &quiet)?;
    Ok((request::to_json(&outcome.answer)?, outcome.notes))
}
