//! Problem files: a study described in TOML and run by `raygait run`.
//!
//! Every problem has a `kind`; paths inside are relative to the problem
//! file's folder. Unknown keys are refused. Outputs go to `output_dir`
//! (default `out/<problem name>` beside the problem's folder's parent), each
//! written atomically.

use crate::error::{Error, InputError, Result};
use crate::fit::{fit_track, Constraint, FitCurves, FitSettings};
use crate::gait::{Gait, GaitDeg};
use crate::io::write_atomic;
use crate::kinematics::{evaluate, EvalOptions, Workspace};
use crate::regions::{Limits, RegionSet};
use crate::report::{links_csv, positions_csv, SimulateSummary};
use crate::skeleton::{read_skeleton, Skeleton, SkeletonOptions};
use crate::track::{read_track, DlcConfig};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A problem file.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Problem {
    /// One skeleton under one gait.
    Simulate(SimulateProblem),
    /// Gait inputs fitted to a tracked fin edge.
    Fit(Box<FitProblem>),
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

    /// A file named in the problem under key `item`, which must exist.
    pub fn existing(&self, item: &str, p: &Path) -> Result<PathBuf> {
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
        Ok(full)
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
        Problem::Fit(p) => run_fit(lp, p),
    }
}

fn run_fit(lp: &LoadedProblem, p: &FitProblem) -> Result<Vec<String>> {
    let (skel, mut lines) = lp.skeleton("skeleton", &p.skeleton, p.max_rest_z)?;
    let track_path = lp.existing("track", &p.track)?;
    let dlc = match &p.dlc {
        Some(d) => Some(DlcConfig::read(&lp.existing("dlc", d)?)?.resolve()?),
        None => None,
    };
    let track = read_track(&track_path, dlc.as_ref())?;
    lines.extend(track.warnings.iter().map(|w| format!("warning: {w}")));
    let regions = match &p.regions {
        Some(r) => {
            let set = RegionSet::read(&lp.existing("regions", r)?)?;
            let limits = Limits::new(&skel, &set, p.level)?;
            Some((set, limits))
        }
        None => None,
    };
    let constraint = regions
        .as_ref()
        .map(|(set, limits)| Constraint { set, limits });
    let outcome = fit_track(&skel, &track, constraint, &p.fit)?;
    let dir = lp.output_dir(&p.output_dir);
    let json = serde_json::to_string_pretty(&outcome.report)
        .map_err(|e| Error::setting("report", e.to_string()))?;
    write_atomic(&dir.join("fit.json"), json.as_bytes())?;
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
            &dir.join("fit"),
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
    lines.push(format!("wrote {}", dir.display()));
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
