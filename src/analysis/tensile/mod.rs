//! Tensile tests of the cross-bracing, turned into regional failure limits.
//!
//! Russo et al. (2015, section 2) pulled samples of the connective tissue
//! between radials perpendicular to the radials until it failed, measuring
//! load with a load cell and extension between two tags with a laser
//! extensometer. Failure "was determined as the point at which the load
//! dropped to 40% of the peak load". They compared the species' mean failure
//! strains with a two-sample t-test and the regions within each species with
//! a one-way ANOVA (section 4.2, figure 9).
//!
//! # Method
//! - strain = (d - d_0) / g: d the extensometer displacement (mm), d_0 its
//!   first reading (the extensometer is zeroed at the first row, whatever it
//!   reads there), g the gauge length (mm).
//! - peak: the global maximum of the load (its first row, on a tie). Dips
//!   before or after the peak that stay above 40% of it (noise, fibres
//!   failing one by one) do not count.
//! - failure: the first row after the peak whose load is <= 0.4 * peak. The
//!   failure strain is interpolated linearly between that row and the one
//!   before it (which is still above 40%) to where the load is exactly
//!   0.4 * peak; a row exactly at 40% is its own failure point.
//! - per region (site) of each species: mean, SD (n - 1 denominator) and n of
//!   the failure strains; statistics in [`stats`].
//! - the law of the failure strain: normal, lognormal and Weibull fitted by
//!   maximum likelihood to each region, the family with the lowest summed
//!   AIC written ([`fit`]).
//!
//! The record, sidecar and sites file formats and their readers are
//! `crate::io::tensile`; the run that writes region files and figures is
//! the `limits` request, `crate::request::limits`.

pub mod fit;
pub mod stats;

use crate::error::{Error, InputError, Result};
use crate::model::regions::{Distribution, Region, RegionSet};
use fit::{choose, fit_lines, fits, FamilyFit, LawFit};
use serde::{Deserialize, Serialize};
use stats::{anova, summary, welch, Anova, Summary, Welch};
use std::path::PathBuf;

/// Failure is where the load has dropped to this fraction of its peak.
pub(crate) const FAILURE_FRACTION: f64 = 0.4;

/// Fewest data rows a record may have.
pub(crate) const MIN_ROWS: usize = 3;
/// Largest strain (fraction) a record may reach: 1000%, far past any
/// connective tissue; above it the gauge length is in the wrong unit.
pub const MAX_STRAIN: f64 = 10.0;

/// One tensile sample: its descriptors and its load-displacement record.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// The record's file.
    pub file: PathBuf,
    /// Gauge length (mm), > 0.
    pub gauge_length_mm: f64,
    /// Species key (matches a sites file's `species`).
    pub species: String,
    /// Fin (specimen) label.
    pub fin: String,
    /// Site (region) name.
    pub site: String,
    /// Time of each row (s), strictly increasing.
    pub time_s: Vec<f64>,
    /// Load of each row (N).
    pub load_n: Vec<f64>,
    /// Extensometer displacement of each row (mm).
    pub displacement_mm: Vec<f64>,
    /// 1-based file line of each row.
    pub lines: Vec<usize>,
}

impl Sample {
    /// Engineering strain of each row (fraction): (d - d_0) / gauge length.
    pub fn strain(&self) -> Vec<f64> {
        let d0 = self.displacement_mm.first().copied().unwrap_or(0.0);
        self.displacement_mm
            .iter()
            .map(|d| (d - d0) / self.gauge_length_mm)
            .collect()
    }

    /// The sample's failure point. Refuses a record whose load never rises
    /// above zero or never drops to 40% of its peak, or whose failure strain
    /// is not above zero, naming the row.
    pub fn failure(&self) -> Result<Failure> {
        let line = |i: usize| self.lines.get(i).copied();
        let f = detect_failure(&self.strain(), &self.load_n, FAILURE_FRACTION).map_err(
            |e| match e {
                NoFailure::NoPeakLoad { largest } => {
                    Error::input(&self.file, line(0), InputError::NoPeakLoad { largest })
                }
                NoFailure::NeverDrops {
                    peak_index,
                    lowest_index,
                } => {
                    let peak = self.load_n[peak_index];
                    let lowest = self.load_n[lowest_index];
                    Error::input(
                        &self.file,
                        line(self.lines.len().saturating_sub(1)),
                        InputError::NoFailure {
                            percent: 100.0 * FAILURE_FRACTION,
                            peak,
                            peak_line: line(peak_index).unwrap_or(0),
                            lowest,
                            lowest_percent: 100.0 * lowest / peak,
                        },
                    )
                }
            },
        )?;
        if f.failure_strain.is_nan() || f.failure_strain <= 0.0 {
            let strain = f.failure_strain;
            let what = InputError::FailureStrainNotPositive { strain };
            return Err(Error::input(&self.file, line(f.failure_index), what));
        }
        Ok(f)
    }
}

/// A detected failure. Indices are into the record's rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Failure {
    /// Row of the peak load.
    pub peak_index: usize,
    /// Peak load (N).
    pub peak_load_n: f64,
    /// Strain at the peak load (fraction).
    pub peak_strain: f64,
    /// The failure load, fraction * peak (N).
    pub threshold_n: f64,
    /// First row after the peak at or below the threshold.
    pub failure_index: usize,
    /// Where between rows `failure_index - 1` (0) and `failure_index` (1)
    /// the load crosses the threshold, interpolating linearly.
    pub at: f64,
    /// Failure strain (fraction), interpolated to the threshold.
    pub failure_strain: f64,
}

impl Failure {
    /// `series` (one value per row) interpolated to the failure point.
    pub fn interpolate(&self, series: &[f64]) -> f64 {
        let i = self.failure_index;
        match (i.checked_sub(1).and_then(|h| series.get(h)), series.get(i)) {
            (Some(a), Some(b)) => a + self.at * (b - a),
            _ => f64::NAN,
        }
    }
}

/// Why no failure point exists.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoFailure {
    /// The load is never positive (or the record is empty).
    NoPeakLoad {
        /// The largest load (N).
        largest: f64,
    },
    /// After the peak the load never reaches the threshold.
    NeverDrops {
        /// Row of the peak.
        peak_index: usize,
        /// Row of the lowest load after the peak.
        lowest_index: usize,
    },
}

/// Finds the failure point of a load-strain curve: the first row after the
/// global peak of `load` at which the load is <= `fraction` * peak, the
/// strain interpolated linearly to exactly that load. `strain` and `load`
/// have one value per row, in recording order (extra values of the longer
/// one are ignored); `fraction` is in (0, 1).
///
/// ```
/// use raygait::analysis::tensile::detect_failure;
/// // Load rises to 10 N at strain 0.2, then falls to 4 N at 0.3: with
/// // fraction 0.5 the failure load is 5 N, reached at strain 0.2 + 0.1*5/6.
/// let strain = [0.0, 0.1, 0.2, 0.3];
/// let load = [0.0, 6.0, 10.0, 4.0];
/// let f = detect_failure(&strain, &load, 0.5).expect("the load falls past half its peak");
/// assert_eq!((f.peak_index, f.failure_index), (2, 3));
/// assert_eq!(f.threshold_n, 5.0);
/// assert!((f.failure_strain - (0.2 + 0.1 * 5.0 / 6.0)).abs() < 1e-12);
/// ```
pub fn detect_failure(
    strain: &[f64],
    load: &[f64],
    fraction: f64,
) -> std::result::Result<Failure, NoFailure> {
    let n = strain.len().min(load.len());
    let load = &load[..n];
    let mut peak_index = 0;
    for (i, &p) in load.iter().enumerate() {
        if p > load[peak_index] {
            peak_index = i;
        }
    }
    let peak = load.get(peak_index).copied().unwrap_or(f64::NEG_INFINITY);
    if peak.is_nan() || peak <= 0.0 {
        return Err(NoFailure::NoPeakLoad { largest: peak });
    }
    let threshold = fraction * peak;
    let Some(failure_index) = (peak_index + 1..n).find(|&i| load[i] <= threshold) else {
        let lowest_index = (peak_index..n)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]))
            .unwrap_or(peak_index);
        return Err(NoFailure::NeverDrops {
            peak_index,
            lowest_index,
        });
    };
    // Row failure_index - 1 is at or after the peak and above the threshold,
    // so the denominator is positive and `at` lies in (0, 1].
    let (above, below) = (load[failure_index - 1], load[failure_index]);
    let at = (above - threshold) / (above - below);
    let (e0, e1) = (strain[failure_index - 1], strain[failure_index]);
    Ok(Failure {
        peak_index,
        peak_load_n: peak,
        peak_strain: strain[peak_index],
        threshold_n: threshold,
        failure_index,
        at,
        failure_strain: e0 + at * (e1 - e0),
    })
}

/// Where one species' sites lie on the fin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sites {
    /// Species key, as the samples name it.
    pub species: String,
    /// Free text written into the region file (`species` key there).
    #[serde(default)]
    pub description: String,
    /// The sites, in the order region files list them.
    #[serde(rename = "site")]
    pub sites: Vec<Site>,
    /// The file read (for messages).
    #[serde(skip)]
    pub source: PathBuf,
}

/// One site: a region of the fin in u = x/span, v = (y - y_min)/chord.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Site {
    /// Site name, unique in the file; samples name it.
    pub name: String,
    /// Polygon vertices (u, v); the region file's rules apply.
    pub polygon: Vec<[f64; 2]>,
}

/// One sample's result (the `samples` list of the JSON report).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampleResult {
    /// The record's file.
    pub file: String,
    /// Species key.
    pub species: String,
    /// Fin label.
    pub fin: String,
    /// Site name.
    pub site: String,
    /// Gauge length (mm).
    pub gauge_length_mm: f64,
    /// Data rows.
    pub rows: usize,
    /// Peak load (N).
    pub peak_load_n: f64,
    /// Strain at the peak (fraction).
    pub peak_strain: f64,
    /// Failure strain (fraction).
    pub failure_strain: f64,
    /// File line of the first row at or below 40% of the peak.
    pub failure_line: usize,
    /// Time of the failure point (s), interpolated.
    pub failure_time_s: f64,
}

/// One region's failure-strain statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionStats {
    /// Site name.
    pub name: String,
    /// Samples.
    pub n: usize,
    /// Mean failure strain (fraction).
    pub mean: f64,
    /// SD (fraction, n - 1 denominator; 0 for one sample).
    pub sd: f64,
    /// Each family's maximum-likelihood fit (empty with fewer than two
    /// distinct samples).
    pub fits: Vec<LawFit>,
}

/// One species: its samples pooled, its regions, and the ANOVA across them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeciesReport {
    /// Species key.
    pub species: String,
    /// The sites file's description.
    pub description: String,
    /// The sites file.
    pub sites_file: String,
    /// Samples.
    pub n: usize,
    /// Distinct fins.
    pub fins: usize,
    /// Mean failure strain of all samples (fraction).
    pub mean: f64,
    /// Their SD (fraction).
    pub sd: f64,
    /// Regions with samples, in the sites file's order.
    pub regions: Vec<RegionStats>,
    /// The family written to the region file: the lowest summed AIC.
    pub distribution: Distribution,
    /// Each family's fits summed over the regions.
    pub distribution_fits: Vec<FamilyFit>,
    /// Sites without samples (left out of the region file).
    pub untested_sites: Vec<String>,
    /// One-way ANOVA of failure strain across regions.
    pub anova: Option<Anova>,
    /// Why the ANOVA was not computed, when it was not.
    pub anova_note: Option<String>,
}

/// Welch's t-test between two species.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// First species.
    pub a: String,
    /// Second species.
    pub b: String,
    /// The test (t = (mean_a - mean_b) / SE).
    pub welch: Option<Welch>,
    /// Why the test was not computed, when it was not.
    pub note: Option<String>,
}

/// The whole analysis (`raygait limits --json`). Strains are fractions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitsReport {
    /// Failure fraction of the peak load (0.4).
    pub failure_fraction: f64,
    /// Per sample, sorted by file.
    pub samples: Vec<SampleResult>,
    /// Per species, in the order the sites files were given.
    pub species: Vec<SpeciesReport>,
    /// Every pair of species.
    pub comparisons: Vec<Comparison>,
    /// Things the user should know (untested sites, single samples).
    pub warnings: Vec<String>,
}

/// A report and the failure point of each sample (aligned with the samples).
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The report.
    pub report: LimitsReport,
    /// Failure of each sample.
    pub failures: Vec<Failure>,
}

/// Analyses `samples` with one sites file per species. Refuses samples of a
/// species without a sites file, sites the file does not define, two sites
/// files for one species, and malformed records (naming file and row).
///
/// A hand-computed case: loads 0, 10, 20, 3 N over displacements 0..3 mm
/// peak at row 2; 40% of the peak (8 N) is crossed between rows 2 and 3,
/// at 12/17 of the way, so the failure strain is (2 + 12/17) mm over the
/// gauge length.
///
/// ```
/// use raygait::analysis::tensile::{analyze, Sample, Site, Sites};
/// use std::path::PathBuf;
/// let sample = |name: &str, gauge: f64| Sample {
///     file: PathBuf::from(name),
///     gauge_length_mm: gauge,
///     species: "demo".into(),
///     fin: name.into(),
///     site: "P".into(),
///     time_s: vec![0.0, 1.0, 2.0, 3.0],
///     load_n: vec![0.0, 10.0, 20.0, 3.0],
///     displacement_mm: vec![0.0, 1.0, 2.0, 3.0],
///     lines: vec![2, 3, 4, 5],
/// };
/// let sites = Sites {
///     species: "demo".into(),
///     description: String::new(),
///     sites: vec![Site { name: "P".into(), polygon: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] }],
///     source: PathBuf::from("sites.toml"),
/// };
/// let a = analyze(&[sample("a.csv", 10.0), sample("b.csv", 20.0)], &[sites])?;
/// let strain = (2.0 + 12.0 / 17.0) / 10.0;
/// assert!((a.failures[0].failure_strain - strain).abs() < 1e-12);
/// assert!((a.failures[1].failure_strain - strain / 2.0).abs() < 1e-12);
/// assert!((a.report.species[0].mean - 0.75 * strain).abs() < 1e-12);
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn analyze(samples: &[Sample], sites: &[Sites]) -> Result<Analysis> {
    for (i, s) in sites.iter().enumerate() {
        if let Some(o) = sites[..i].iter().find(|o| o.species == s.species) {
            return Err(Error::input(
                &s.source,
                None,
                InputError::other(
                    None,
                    format!(
                        "species `{}` also has the sites file {}: give one sites file per species",
                        s.species,
                        o.source.display()
                    ),
                ),
            ));
        }
    }
    let (results, failures) = sample_results(samples, sites)?;
    let mut warnings = repeated_samples(&results);
    let mut species = Vec::new();
    for sf in sites {
        let mine: Vec<&SampleResult> = results.iter().filter(|r| r.species == sf.species).collect();
        if mine.is_empty() {
            warnings.push(format!(
                "species `{}` ({}) has no samples: no region file for it",
                sf.species,
                sf.source.display()
            ));
            continue;
        }
        species.push(species_report(sf, &mine, &mut warnings));
    }
    let comparisons = comparisons(&species, &results);
    Ok(Analysis {
        report: LimitsReport {
            failure_fraction: FAILURE_FRACTION,
            samples: results,
            species,
            comparisons,
            warnings,
        },
        failures,
    })
}

/// Each sample's result and failure point, refusing samples of a species
/// without a sites file or of a site the file does not define.
fn sample_results(
    samples: &[Sample],
    sites: &[Sites],
) -> Result<(Vec<SampleResult>, Vec<Failure>)> {
    let known = sites
        .iter()
        .map(|s| format!("`{}`", s.species))
        .collect::<Vec<_>>()
        .join(", ");
    let mut failures = Vec::with_capacity(samples.len());
    let mut results = Vec::with_capacity(samples.len());
    for s in samples {
        let Some(sf) = sites.iter().find(|f| f.species == s.species) else {
            return Err(Error::input(
                &s.file,
                None,
                InputError::UnknownSpecies {
                    species: s.species.clone(),
                    known: known.clone(),
                },
            ));
        };
        if !sf.sites.iter().any(|x| x.name == s.site) {
            return Err(Error::input(
                &s.file,
                None,
                InputError::UnknownSite {
                    site: s.site.clone(),
                    sites_file: sf.source.display().to_string(),
                    known: sf
                        .sites
                        .iter()
                        .map(|x| x.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                },
            ));
        }
        let f = s.failure()?;
        results.push(SampleResult {
            file: s.file.display().to_string(),
            species: s.species.clone(),
            fin: s.fin.clone(),
            site: s.site.clone(),
            gauge_length_mm: s.gauge_length_mm,
            rows: s.time_s.len(),
            peak_load_n: f.peak_load_n,
            peak_strain: f.peak_strain,
            failure_strain: f.failure_strain,
            failure_line: s.lines[f.failure_index],
            failure_time_s: f.interpolate(&s.time_s),
        });
        failures.push(f);
    }
    Ok((results, failures))
}

/// A warning for each sample of the same species, fin and site as an
/// earlier one.
fn repeated_samples(results: &[SampleResult]) -> Vec<String> {
    let mut warnings = Vec::new();
    for (i, a) in results.iter().enumerate() {
        if let Some(b) = results[..i]
            .iter()
            .find(|b| b.species == a.species && b.fin == a.fin && b.site == a.site)
        {
            warnings.push(format!(
                "{} and {} are both species `{}`, fin `{}`, site `{}`: both are counted",
                b.file, a.file, a.species, a.fin, a.site
            ));
        }
    }
    warnings
}

/// One species' regions, pooled statistics and ANOVA from its samples
/// `mine` (at least one); warns of single-sample and untested sites.
fn species_report(sf: &Sites, mine: &[&SampleResult], warnings: &mut Vec<String>) -> SpeciesReport {
    let mut regions = Vec::new();
    let mut untested = Vec::new();
    let mut groups: Vec<Vec<f64>> = Vec::new();
    for site in &sf.sites {
        let xs: Vec<f64> = mine
            .iter()
            .filter(|r| r.site == site.name)
            .map(|r| r.failure_strain)
            .collect();
        let Some(Summary { n, mean, sd }) = summary(&xs) else {
            untested.push(site.name.clone());
            continue;
        };
        if n == 1 {
            warnings.push(format!(
                "species `{}`, site `{}` has one sample: its SD is written as 0",
                sf.species, site.name
            ));
        }
        regions.push(RegionStats {
            name: site.name.clone(),
            n,
            mean,
            sd,
            fits: fits(&xs),
        });
        groups.push(xs);
    }
    if !untested.is_empty() {
        warnings.push(format!(
            "species `{}`: sites without samples, left out of the region file: {}",
            sf.species,
            untested.join(", ")
        ));
    }
    let all: Vec<f64> = mine.iter().map(|r| r.failure_strain).collect();
    let pooled = summary(&all).unwrap_or(Summary {
        n: 0,
        mean: 0.0,
        sd: 0.0,
    });
    let mut fins: Vec<&str> = mine.iter().map(|r| r.fin.as_str()).collect();
    fins.sort_unstable();
    fins.dedup();
    let refs: Vec<&[f64]> = groups.iter().map(Vec::as_slice).collect();
    let (anova, anova_note) = match anova(&refs) {
        Ok(a) => (Some(a), None),
        Err(why) => (None, Some(why)),
    };
    let per_region: Vec<&[LawFit]> = regions.iter().map(|r| r.fits.as_slice()).collect();
    let (distribution_fits, distribution) = choose(&per_region);
    SpeciesReport {
        species: sf.species.clone(),
        description: sf.description.clone(),
        sites_file: sf.source.display().to_string(),
        n: pooled.n,
        fins: fins.len(),
        mean: pooled.mean,
        sd: pooled.sd,
        regions,
        distribution,
        distribution_fits,
        untested_sites: untested,
        anova,
        anova_note,
    }
}

/// Welch's t-test between every pair of species.
fn comparisons(species: &[SpeciesReport], results: &[SampleResult]) -> Vec<Comparison> {
    let mut comparisons = Vec::new();
    for i in 0..species.len() {
        for j in i + 1..species.len() {
            let (a, b) = (&species[i].species, &species[j].species);
            let xs = |k: &str| -> Vec<f64> {
                results
                    .iter()
                    .filter(|r| r.species == k)
                    .map(|r| r.failure_strain)
                    .collect()
            };
            let (welch, note) = match welch(&xs(a), &xs(b)) {
                Ok(w) => (Some(w), None),
                Err(why) => (None, Some(why)),
            };
            comparisons.push(Comparison {
                a: a.clone(),
                b: b.clone(),
                welch,
                note,
            });
        }
    }
    comparisons
}

impl SpeciesReport {
    /// The region file of this species: each tested site's polygon (from
    /// `sites`) with the chosen law and its mean and SD ([`fit`]; the
    /// sample's for the Normal and for a region not fitted) and n. Validated as
    /// [`RegionSet::read`] would.
    pub(crate) fn region_set(&self, sites: &Sites) -> Result<RegionSet> {
        let regions = self
            .regions
            .iter()
            .map(|r| {
                let polygon = sites
                    .sites
                    .iter()
                    .find(|s| s.name == r.name)
                    .map(|s| s.polygon.clone())
                    .unwrap_or_default();
                let law = r
                    .fits
                    .iter()
                    .find(|f| f.distribution == self.distribution)
                    .filter(|f| f.distribution != Distribution::Normal);
                Region {
                    name: r.name.clone(),
                    polygon,
                    distribution: self.distribution,
                    mean: law.map_or(r.mean, |f| f.mean),
                    sd: law.map_or(r.sd, |f| f.sd),
                    n: u32::try_from(r.n).unwrap_or(u32::MAX),
                }
            })
            .collect();
        let set = RegionSet {
            species: if self.description.is_empty() {
                self.species.clone()
            } else {
                self.description.clone()
            },
            regions,
            source: sites.source.clone(),
        };
        set.validate()?;
        Ok(set)
    }

    /// The comment lines a region file made from this species starts with.
    pub(crate) fn region_comments(&self, tests: &[PathBuf]) -> Vec<String> {
        let mut c = vec![
            format!(
                "Regional failure-strain limits of `{}` from tensile tests, made by `raygait limits`.",
                self.species
            ),
            format!(
                "Tests: {}; sites: {}.",
                tests
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                self.sites_file
            ),
            format!(
                "{} samples from {} fins; all samples: mean {:.2}%, SD {:.2}%.",
                self.n,
                self.fins,
                100.0 * self.mean,
                100.0 * self.sd
            ),
            "Failure: the first row after the peak load at which the load is <= 40% of the peak;"
                .into(),
            "failure strain interpolated linearly to exactly 40%; strain = (d - d_first) / gauge length."
                .into(),
            "Per region: mean, SD and n of the failure strain (fractions).".into(),
        ];
        c.extend(fit_lines(&self.distribution_fits, self.distribution));
        match (&self.anova, &self.anova_note) {
            (Some(a), _) => c.push(format!(
                "One-way ANOVA across regions: F({}, {}) = {:.4}, p = {:.4e}.",
                a.df_between, a.df_within, a.f, a.p
            )),
            (None, Some(why)) => c.push(format!("One-way ANOVA across regions: {why}.")),
            (None, None) => {}
        }
        if !self.untested_sites.is_empty() {
            c.push(format!(
                "Sites without samples, left out: {}.",
                self.untested_sites.join(", ")
            ));
        }
        c
    }
}

impl LimitsReport {
    /// A human summary (strains in percent).
    pub fn human(&self) -> String {
        let mut out = Vec::new();
        for s in &self.species {
            out.push(format!(
                "{}: {} samples from {} fins, failure strain {:.2}% (SD {:.2}%)",
                s.species,
                s.n,
                s.fins,
                100.0 * s.mean,
                100.0 * s.sd
            ));
            out.push(format!(
                "  {:<8} {:>3} {:>8} {:>8}",
                "region", "n", "mean", "SD"
            ));
            for r in &s.regions {
                out.push(format!(
                    "  {:<8} {:>3} {:>7.2}% {:>7.2}%",
                    r.name,
                    r.n,
                    100.0 * r.mean,
                    100.0 * r.sd
                ));
            }
            out.extend(
                fit_lines(&s.distribution_fits, s.distribution)
                    .iter()
                    .map(|l| format!("  {l}")),
            );
            match (&s.anova, &s.anova_note) {
                (Some(a), _) => out.push(format!(
                    "  one-way ANOVA across regions: F({}, {}) = {:.3}, p = {}",
                    a.df_between,
                    a.df_within,
                    a.f,
                    format_p(a.p)
                )),
                (None, Some(why)) => out.push(format!("  one-way ANOVA across regions: {why}")),
                (None, None) => {}
            }
        }
        for c in &self.comparisons {
            match (&c.welch, &c.note) {
                (Some(w), _) => out.push(format!(
                    "Welch t-test {} vs {}: t = {:.3}, df = {:.2}, p = {}",
                    c.a,
                    c.b,
                    w.t,
                    w.df,
                    format_p(w.p)
                )),
                (None, Some(why)) => out.push(format!("Welch t-test {} vs {}: {why}", c.a, c.b)),
                (None, None) => {}
            }
        }
        for w in &self.warnings {
            out.push(format!("warning: {w}"));
        }
        out.join("\n")
    }
}

/// A p-value for people: 4 decimals, or scientific below 1e-4.
pub(crate) fn format_p(p: f64) -> String {
    if p < 1e-4 {
        format!("{p:.2e}")
    } else {
        format!("{p:.4}")
    }
}
