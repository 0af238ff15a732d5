//! `limits`: tensile records to regional failure limits (section 2 of
//! Russo et al. 2015; [`crate::analysis::tensile`]). The records and sites
//! files are read and analysed, and one region file per species is
//! written with the figures and the optional tables.

use super::{Answer, Outcome, Place, Request, Unknown};
use crate::analysis::tensile::{analyze, Analysis, LimitsReport};
use crate::error::{Error, Result};
use crate::io::tensile::{load_tests, read_sites};
use crate::io::FileBytes;
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The region file written unless another is named.
pub(crate) const OUT_FILE: &str = "regions.toml";

/// Tensile tests of the cross-bracing to regional failure limits (a
/// region file), with the paper's t-test and ANOVA and the failure
/// strain's law (normal, lognormal or Weibull) chosen by AIC.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct LimitsRequest {
    /// Tensile records: folders (every .csv in them, with their
    /// samples.toml) and/or files (.csv records, .toml sidecars).
    #[arg(long, num_args = 1.., required = true, value_name = "DIR|FILE")]
    pub tests: Vec<PathBuf>,
    /// One SITES.toml per species: where each site lies on the fin.
    #[arg(long, num_args = 1.., required = true, value_name = "SITES.toml")]
    pub sites: Vec<PathBuf>,
    /// The region file to write (inside --output-dir when one is given).
    /// With several species, `_<species>` is added to its name, or
    /// `{species}` in it is replaced.
    #[arg(long, alias = "out", default_value = OUT_FILE, value_name = "FILE")]
    pub out_file: PathBuf,
    /// Folder for the figures (`curves_<species>`, `bars_<species>`; SVG and
    /// PNG). Default: the region file's folder.
    #[arg(long, alias = "plots", value_name = "DIR")]
    pub plot_dir: Option<PathBuf>,
    /// Draw no figures.
    #[arg(long, conflicts_with = "plot_dir")]
    pub no_plots: bool,
    /// Also write the per-sample results as CSV.
    #[arg(long, value_name = "FILE")]
    pub samples_csv: Option<PathBuf>,
    /// Write the whole set into this folder: the region file(s),
    /// limits.json (the --json object), samples.csv and the figures. In a
    /// problem file it defaults to `out/<problem name>`.
    #[arg(long, value_name = "DIR")]
    pub output_dir: Option<PathBuf>,
    /// Free text shown first in the report.
    #[arg(long)]
    pub title: Option<String>,
    /// `plots = false`, the older problem files' spelling of
    /// `no_plots = true`.
    #[arg(skip = true)]
    #[serde(skip_serializing)]
    pub plots: bool,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for LimitsRequest {
    fn default() -> Self {
        LimitsRequest {
            tests: Vec::new(),
            sites: Vec::new(),
            out_file: PathBuf::from(OUT_FILE),
            plot_dir: None,
            no_plots: false,
            samples_csv: None,
            output_dir: None,
            title: None,
            plots: true,
            unknown: Unknown::default(),
        }
    }
}

impl Answer for LimitsReport {
    fn human(&self) -> String {
        LimitsReport::human(self)
    }
}

impl Request for LimitsRequest {
    const KIND: &'static str = "limits";
    type Answer = LimitsReport;

    fn validate(&self) -> Result<()> {
        for (item, list) in [("tests", &self.tests), ("sites", &self.sites)] {
            if list.is_empty() {
                return Err(Error::setting(item, "name at least one path"));
            }
        }
        if self.plot_dir.is_some() && (self.no_plots || !self.plots) {
            return Err(Error::setting(
                "plot_dir",
                "a folder for the figures, and no figures: give one of plot_dir and no_plots",
            ));
        }
        Ok(())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<LimitsReport>> {
        let entries = |item: &str, list: &[PathBuf]| -> Result<Vec<PathBuf>> {
            list.iter().map(|p| at.entry(item, p)).collect()
        };
        let tests = entries("tests", &self.tests)?;
        let sites = entries("sites", &self.sites)?;
        let folder = at.output_dir(&self.output_dir)?;
        let regions = match &folder {
            Some(d) => d.join(&self.out_file),
            None => at.resolve(&self.out_file),
        };
        let plots = (self.plots && !self.no_plots).then(|| match &self.plot_dir {
            Some(d) => at.resolve(d),
            None => regions
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .map_or_else(|| PathBuf::from("."), PathBuf::from),
        });
        let out = LimitsOutput {
            regions,
            plots,
            samples_csv: match (&self.samples_csv, &folder) {
                (Some(p), _) => Some(at.resolve(p)),
                (None, Some(d)) => Some(d.join("samples.csv")),
                (None, None) => None,
            },
            json: folder.as_ref().map(|d| d.join("limits.json")),
        };
        let (analysis, files) = limits_files(&tests, &sites, &out)?;
        let notes = match &folder {
            Some(d) => {
                let n = files.len();
                let mut notes = write_with_folder(d, files)?;
                notes.push(format!("wrote {} ({n} files)", d.display()));
                notes
            }
            None => {
                crate::io::write_set(&files)?;
                files
                    .iter()
                    .map(|(p, _)| format!("wrote {}", p.display()))
                    .collect()
            }
        };
        Ok(Outcome {
            answer: analysis.report,
            notes,
        })
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}

/// A species key made safe for a file name.
pub fn slug(species: &str) -> String {
    species
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

/// The region file of `species`: `out` with `{species}` replaced; without the
/// placeholder, `out` itself when there is one species, else `out` with
/// `_<species>` added to its stem.
pub fn region_path(out: &Path, species: &str, several: bool) -> PathBuf {
    let text = out.to_string_lossy();
    if text.contains("{species}") {
        return PathBuf::from(text.replace("{species}", &slug(species)));
    }
    if !several {
        return out.to_path_buf();
    }
    let stem = out
        .file_stem()
        .map_or_else(|| "regions".into(), |s| s.to_string_lossy().into_owned());
    let name = match out.extension() {
        Some(e) => format!("{stem}_{}.{}", slug(species), e.to_string_lossy()),
        None => format!("{stem}_{}", slug(species)),
    };
    out.with_file_name(name)
}

/// What [`run_limits`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitsOutcome {
    /// The analysis.
    pub analysis: Analysis,
    /// Files written, region files first.
    pub written: Vec<PathBuf>,
}

/// Where [`run_limits`] writes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LimitsOutput {
    /// The region file (see [`region_path`] for several species).
    pub regions: PathBuf,
    /// Folder for the figures; `None`: no figures.
    pub plots: Option<PathBuf>,
    /// Per-sample CSV, if wanted.
    pub samples_csv: Option<PathBuf>,
    /// The JSON report, if wanted.
    pub json: Option<PathBuf>,
}

/// Writes `files`: those under folder `dir` as one [`OutputSet`] (the old
/// set or the new one), the others (a `plot_dir` or `samples_csv` named
/// elsewhere) as a [`crate::io::write_set`] just before the folder's commit.
/// Returns the set's warning lines.
fn write_with_folder(dir: &Path, files: Vec<FileBytes>) -> Result<Vec<String>> {
    let out = crate::io::OutputSet::open(dir)?;
    let (inside, outside): (Vec<_>, Vec<_>) =
        files.into_iter().partition(|(p, _)| p.starts_with(dir));
    for (p, bytes) in &inside {
        out.write(p.strip_prefix(dir).unwrap_or(p), bytes)?;
    }
    crate::io::write_set(&outside)?;
    let warnings = out.warning_lines();
    out.commit()?;
    Ok(warnings)
}

/// Reads the records and sites files, analyses them, and writes one region
/// file per species, the figures and the optional tables. Nothing is written
/// unless every input was accepted and every file (figures included) was
/// made, and then all are written by [`crate::io::write_set`].
pub fn run_limits(
    tests: &[PathBuf],
    sites_files: &[PathBuf],
    out: &LimitsOutput,
) -> Result<LimitsOutcome> {
    let (analysis, files) = limits_files(tests, sites_files, out)?;
    crate::io::write_set(&files)?;
    let written = files.into_iter().map(|(p, _)| p).collect();
    Ok(LimitsOutcome { analysis, written })
}

/// The analysis and every file of [`run_limits`] (path and bytes, region
/// files first), made in memory.
fn limits_files(
    tests: &[PathBuf],
    sites_files: &[PathBuf],
    out: &LimitsOutput,
) -> Result<(Analysis, Vec<FileBytes>)> {
    let sites = sites_files
        .iter()
        .map(|p| read_sites(p))
        .collect::<Result<Vec<_>>>()?;
    let samples = load_tests(tests)?;
    let analysis = analyze(&samples, &sites)?;
    let report = &analysis.report;
    let several = report.species.len() > 1;
    let mut files = Vec::new();
    for s in &report.species {
        let Some(sf) = sites.iter().find(|f| f.species == s.species) else {
            continue;
        };
        let set = s.region_set(sf)?;
        let text = set.to_toml(&s.region_comments(tests))?;
        files.push((
            region_path(&out.regions, &s.species, several),
            text.into_bytes(),
        ));
    }
    if let Some(p) = &out.samples_csv {
        files.push((p.clone(), report.samples_csv().into_bytes()));
    }
    if let Some(p) = &out.json {
        files.push((p.clone(), super::to_json(report)?.into_bytes()));
    }
    if let Some(dir) = &out.plots {
        for s in &report.species {
            let key = slug(&s.species);
            let curves = crate::plot::tensile::Curves::new(s, &samples, &analysis.failures);
            files.extend(crate::plot::render(
                &curves,
                &dir.join(format!("curves_{key}")),
                curves.size(),
            )?);
            let bars = crate::plot::tensile::Bars::new(s);
            files.extend(crate::plot::render(
                &bars,
                &dir.join(format!("bars_{key}")),
                (900, 600),
            )?);
        }
    }
    Ok((analysis, files))
}
