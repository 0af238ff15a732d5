//! Problem files: a study described in TOML and run by `raygait run`.
//!
//! Every problem has a `kind`; paths inside are relative to the problem
//! file's folder. Unknown keys are refused. Outputs go to `output_dir`
//! (default `out/<problem name>` beside the problem's folder's parent), each
//! written atomically.

use crate::envelope::{EnvelopeSetup, Study};
use crate::error::{Error, InputError, Result};
use crate::gait::{Gait, GaitDeg};
use crate::io::write_atomic;
use crate::kinematics::{evaluate, EvalOptions, Workspace};
use crate::maxamp::{maximize, MaxAmpSettings, Model, SpaceSpec, Target};
use crate::regions::{Limits, RegionSet};
use crate::report::{links_csv, positions_csv, SimulateSummary};
use crate::skeleton::{read_skeleton, Skeleton, SkeletonOptions};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A problem file.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Problem {
    /// One skeleton under one gait.
    Simulate(SimulateProblem),
    /// The largest feasible amplitude (see [`crate::maxamp`]).
    Maxamp(MaxampProblem),
    /// An envelope over a grid of two gait inputs (see [`crate::envelope`]).
    Envelope(EnvelopeSetup),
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

/// `kind = "simulate"`: one skeleton under one gait.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulateProblem {
    /// Free text shown in reports.
    #[serde(default)]
    pub title: String,
    /// Skeleton joint table.
    pub skeleton: PathBuf,
    /// Flatness tolerance (mm); default 1% of the chord.
    #[serde(default)]
    pub max_rest_z: Option<f64>,
    /// The gait.
    pub gait: GaitDeg,
    /// Samples per cycle.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// Output folder.
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
    /// Also write every joint position at every sample.
    #[serde(default)]
    pub positions_csv: bool,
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
    pub path: PathBuf,
}

impl LoadedProblem {
    /// A path named in the problem, relative to the problem's folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(p)
        }
    }

    /// The output folder: `output_dir` if given, else `out/<stem>`.
    pub fn output_dir(&self, given: &Option<PathBuf>) -> PathBuf {
        match given {
            Some(d) => self.resolve(d),
            None => PathBuf::from("out").join(
                self.path
                    .file_stem()
                    .map_or_else(|| "problem".into(), |s| s.to_string_lossy().into_owned()),
            ),
        }
    }

    /// Reads a skeleton named in the problem (`item` names the key in errors).
    pub fn skeleton(
        &self,
        item: &str,
        p: &Path,
        max_rest_z: Option<f64>,
    ) -> Result<(Skeleton, Vec<String>)> {
        let full = self.resolve(p);
        if !full.is_file() {
            return Err(Error::input(
                &self.path,
                None,
                InputError::MissingFile {
                    item: item.into(),
                    target: full.display().to_string(),
                    reason: "no such file".into(),
                },
            ));
        }
        read_skeleton(&full, SkeletonOptions { max_rest_z })
    }
}

/// Parses problem TOML text; `file` labels errors.
pub fn parse_problem(text: &str, file: &Path) -> Result<LoadedProblem> {
    let problem: Problem = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        Error::input(file, line, InputError::Toml(e.message().to_string()))
    })?;
    Ok(LoadedProblem {
        problem,
        path: file.to_path_buf(),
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
    match &lp.problem {
        Problem::Simulate(p) => run_simulate(lp, p),
        Problem::Maxamp(p) => run_maxamp(lp, p),
        Problem::Envelope(p) => run_envelope(lp, p),
    }
}

fn missing(lp: &LoadedProblem, item: &str, p: &Path) -> Result<PathBuf> {
    let full = lp.resolve(p);
    if full.is_file() {
        Ok(full)
    } else {
        Err(Error::input(
            &lp.path,
            None,
            InputError::MissingFile {
                item: item.into(),
                target: full.display().to_string(),
                reason: "no such file".into(),
            },
        ))
    }
}

fn run_maxamp(lp: &LoadedProblem, p: &MaxampProblem) -> Result<Vec<String>> {
    let (skel, mut lines) = lp.skeleton("skeleton", &p.skeleton, p.max_rest_z)?;
    let set = RegionSet::read(&missing(lp, "regions", &p.regions)?)?;
    let limits = Limits::new(&skel, &set, p.level)?;
    let model = Model::with_regions(&skel, &set, &limits, p.target)?;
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
    let result = maximize(&model, &space, &settings)?;
    let report = result.report(&model, &space, &settings);
    let dir = lp.output_dir(&p.output_dir);
    let json = serde_json::to_string_pretty(&report)
        .map_err(|e| Error::setting("maxamp", e.to_string()))?;
    write_atomic(&dir.join("maxamp.json"), json.as_bytes())?;
    if !p.title.is_empty() {
        lines.push(p.title.clone());
    }
    lines.push(report.human(&model));
    lines.push(format!("wrote {}", dir.display()));
    Ok(lines)
}

fn run_envelope(lp: &LoadedProblem, p: &EnvelopeSetup) -> Result<Vec<String>> {
    missing(lp, "skeleton", &p.skeleton)?;
    missing(lp, "regions", &p.regions)?;
    let base = lp.path.parent().unwrap_or(Path::new("."));
    let study = Study::new(p, base)?;
    let dir = lp.output_dir(&p.output_dir);
    let outcome = crate::envelope::run(&study, &dir, None, 0, &|_, _| {})?;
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

fn run_simulate(lp: &LoadedProblem, p: &SimulateProblem) -> Result<Vec<String>> {
    let (skel, mut lines) = lp.skeleton("skeleton", &p.skeleton, p.max_rest_z)?;
    let gait: Gait = p.gait.into();
    let opts = EvalOptions {
        derivatives: false,
        record: p.positions_csv,
    };
    let mut ws = Workspace::uniform(&skel, p.steps, opts)?;
    evaluate(&skel, &mut ws, &gait)?;
    let summary = SimulateSummary::new(&skel, &ws, &gait);
    let dir = lp.output_dir(&p.output_dir);
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::setting("summary", e.to_string()))?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    write_atomic(&dir.join("links.csv"), links_csv(&skel, &ws).as_bytes())?;
    if p.positions_csv {
        write_atomic(
            &dir.join("positions.csv"),
            positions_csv(&skel, &ws).as_bytes(),
        )?;
    }
    if !p.title.is_empty() {
        lines.push(p.title.clone());
    }
    lines.push(summary.human());
    lines.push(format!("wrote {}", dir.display()));
    Ok(lines)
}
