//! Problem files: a study described in TOML and run by `raygait run`.
//!
//! Every problem has a `kind`; paths inside are relative to the problem
//! file's folder. Unknown keys are refused. Outputs go to `output_dir`
//! (default `out/<problem name>` beside the problem's folder's parent), each
//! written atomically.

use crate::error::{toml_error, Error, InputError, Result};
use crate::model::gait::GaitDeg;
use crate::request::{
    self, fit::FitRequest, hydro::HydroRequest, maxamp::MaxampRequest, simulate::SimulateRequest,
    Answer, Place, Request,
};
use crate::request::{
    envelope::query::EnvelopeQueryRequest, envelope::EnvelopeRequest, pareto::ParetoRequest,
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
    /// Tensile records to regional failure limits.
    Limits(LimitsProblem),
    /// The largest feasible amplitude (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    Maxamp(Box<MaxampRequest>),
    /// An envelope over a grid of two gait inputs (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Envelope(Box<EnvelopeRequest>),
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
    /// Answers from a saved envelope (read by [`crate::request::from_toml`]).
    #[serde(skip)]
    EnvelopeQuery(EnvelopeQueryRequest),
    /// The Pareto front of thrust against efficiency (read by
    /// [`crate::request::from_toml`]).
    #[serde(skip)]
    Pareto(Box<ParetoRequest>),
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
        Some(EnvelopeRequest::KIND) => Problem::Envelope(Box::new(request::from_toml(text, file)?)),
        Some(EnvelopeQueryRequest::KIND) => Problem::EnvelopeQuery(request::from_toml(text, file)?),
        Some(ParetoRequest::KIND) => Problem::Pareto(Box::new(request::from_toml(text, file)?)),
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
        Problem::Limits(p) => run_limits(lp, p),
        Problem::Maxamp(r) => run_request(lp, r.as_ref()),
        Problem::Envelope(r) => run_request_with(lp, r.as_ref(), progress),
        Problem::Transplant(p) => run_transplant(lp, p),
        Problem::Sobol(p) => run_sobol(lp, p, progress),
        Problem::Morris(p) => run_morris(lp, p, progress),
        Problem::Fit(r) => run_request(lp, r.as_ref()),
        Problem::Findings(p) => crate::studies::findings::run_findings(&lp.file, p).map(|(_, l)| l),
        Problem::Calibrate(p) => crate::studies::calibrate::run_calibrate(&lp.file, p, progress),
        Problem::Coverage(p) => crate::studies::coverage::run_coverage(&lp.file, p, progress),
        Problem::EnvelopeQuery(r) => run_request(lp, r),
        Problem::Pareto(r) => run_request_with(lp, r.as_ref(), progress),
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
        Problem::Envelope(r) => request_json(lp, r.as_ref()),
        Problem::EnvelopeQuery(r) => request_json(lp, r),
        Problem::Pareto(r) => request_json(lp, r.as_ref()),
        Problem::Findings(p) => {
            let (report, _) = crate::studies::findings::run_findings(&lp.file, p)?;
            Ok((crate::studies::experiments::json(&report)?, Vec::new()))
        }
        _ => Err(Error::input(
            &lp.file.path,
            None,
            InputError::other(
                None,
                "`run --json` prints the report of the request kinds (simulate, hydro, fit, maxamp, envelope, envelope_query, pareto) and of `kind = \"findings\"`; this kind writes its JSON to its output folder",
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

/// A request kind of problem: its notes, the problem's title, the
/// answer's summary and the `wrote` lines, in the order the command line
/// prints them.
fn run_request<R: Request>(lp: &LoadedProblem, r: &R) -> Result<Vec<String>> {
    run_request_with(lp, r, &quiet)
}

/// [`run_request`], reporting to `progress` (the cells of an envelope,
/// the solves of a Pareto front).
fn run_request_with<R: Request>(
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
