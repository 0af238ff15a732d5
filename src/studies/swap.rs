//! The swap study of Russo et al. (2015, section 4.3, figure 10): every
//! skeleton driven by every species' kinematic inputs, each run judged
//! against the skeleton's own regional failure-strain limits.
//!
//! A problem file `kind = "swap"` lists `[[skeleton]]` entries (name,
//! joint table, region file), `[[inputs]]` entries (name, gait in degrees)
//! and, optionally, `[[paper]]` entries stating in words what the paper
//! reports for one (skeleton, inputs) pair. The run writes into its output
//! folder `swap.csv` and `swap.md` (one row per pair: peak strain, the
//! area-weighted fraction of the fin over its limit, the verdict, the
//! regions over their limit, and the paper's statement beside it), a
//! strain map `map_<skeleton>_<inputs>.svg/.png`, its companion map of
//! strain / regional limit `share_<skeleton>_<inputs>.svg/.png` (unless the
//! maps are coloured by share already) and a links table
//! `links_<skeleton>_<inputs>.csv` per pair. The maps of one kind share one
//! colour scale, so equal colours mean equal values across the study;
//! `scale = "per_map"` gives each map its own.

use crate::error::{Error, InputError, Result};
use crate::io::report::links_csv_with_regions;
use crate::io::skeleton::provenance;
use crate::io::table::Table;
use crate::io::OutputSet;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::{Limits, RegionSet, Verdict};
use crate::model::skeleton::Skeleton;
use crate::plot::strainmap::{ColorBy, StrainMap};
use crate::request::{LimitsSpec, Report, Unknown};
use crate::studies::file::ProblemFile;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

/// `kind = "swap"`: every skeleton under every set of inputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SwapProblem {
    /// The title and the output folder.
    #[serde(flatten)]
    pub report: Report,
    /// The level k of the limits (each skeleton names its region file) mean - k*SD.
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// Samples per cycle.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// What colours the strain maps.
    #[serde(default)]
    pub color_by: ColorBy,
    /// One colour scale for all maps of the study, or one per map.
    #[serde(default)]
    pub scale: MapScale,
    /// The skeletons, each with its region file.
    #[serde(rename = "skeleton")]
    pub skeletons: Vec<SwapSkeleton>,
    /// The kinematic inputs.
    pub inputs: Vec<SwapInputs>,
    /// What the paper reports, per (skeleton, inputs) pair.
    #[serde(default)]
    pub paper: Vec<PaperResult>,
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

/// How the strain maps of one swap study are scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum MapScale {
    /// One scale for all maps of a kind (strain, share), so equal colours
    /// mean equal values across the study.
    #[default]
    Shared,
    /// Each map spans its own values.
    PerMap,
}

fn default_steps() -> usize {
    100
}

/// One skeleton of a swap study.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwapSkeleton {
    /// Short name (used in file names and the table).
    pub name: String,
    /// Joint table CSV.
    pub skeleton: PathBuf,
    /// Region file of its failure-strain limits.
    pub regions: PathBuf,
    /// Flatness tolerance (mm); default 1% of the chord.
    #[serde(default)]
    pub max_rest_z: Option<f64>,
}

/// One set of kinematic inputs of a swap study.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwapInputs {
    /// Short name.
    pub name: String,
    /// The gait (degrees).
    pub gait: GaitDeg,
}

/// The paper's statement about one pair.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperResult {
    /// Skeleton name.
    pub skeleton: String,
    /// Inputs name.
    pub inputs: String,
    /// What the paper reports, in words.
    pub reports: String,
}

/// One row of the swap table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwapRow {
    /// Skeleton name.
    pub skeleton: String,
    /// Inputs name.
    pub inputs: String,
    /// Largest peak strain over the links (fraction).
    pub peak_strain: f64,
    /// Radial r of that link (link r-(r+1)).
    pub peak_radial: usize,
    /// Joint s of that link.
    pub peak_joint: usize,
    /// Rest midpoint of that link, u = x/span.
    pub peak_u: f64,
    /// Rest midpoint of that link, v = (y - y_min)/chord (0 leading edge).
    pub peak_v: f64,
    /// Area-weighted fraction of the fin whose peak strain is below 5%
    /// (the paper's yardstick for the cownose ray under its own inputs).
    pub area_below_5pct: f64,
    /// Largest peak strain / limit over the links.
    pub max_share_of_limit: f64,
    /// Area-weighted fraction of the fin over its limit.
    pub exceed_area_fraction: f64,
    /// Every link within its limit.
    pub feasible: bool,
    /// Regions with a link over its limit.
    pub regions_over: Vec<String>,
    /// Links outside every region, given to the nearest.
    pub nearest_assigned_links: usize,
    /// The paper's statement (empty when it states none).
    pub paper: String,
    /// Base name of the strain map in the output folder.
    pub map: String,
}

/// A name made safe for file names: lower case, runs of other characters as `-`.
fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    out.trim_matches('-').to_string()
}

impl SwapProblem {
    fn check(&self, lp: &ProblemFile) -> Result<()> {
        let bad = |what: String| Error::input(&lp.path, None, InputError::other(None, what));
        if self.limits.regions.is_some() {
            return Err(bad(
                "`regions` is a key of each [[skeleton]], which names its own region file".into(),
            ));
        }
        if self.skeletons.is_empty() || self.inputs.is_empty() {
            return Err(bad(
                "a swap study needs at least one [[skeleton]] and one [[inputs]]".into(),
            ));
        }
        let mut slugs: Vec<String> = Vec::new();
        for name in self
            .skeletons
            .iter()
            .map(|s| &s.name)
            .chain(self.inputs.iter().map(|i| &i.name))
        {
            let s = slug(name);
            if s.is_empty() {
                return Err(bad(format!(
                    "name `{name}` has no letter or digit: file names are made from it"
                )));
            }
            slugs.push(s);
        }
        let n_sk = self.skeletons.len();
        for (group, range) in [("[[skeleton]]", 0..n_sk), ("[[inputs]]", n_sk..slugs.len())] {
            for i in range.clone() {
                if slugs[range.start..i].contains(&slugs[i]) {
                    return Err(bad(format!(
                        "two {group} entries are both named like `{}`: give each its own name",
                        slugs[i]
                    )));
                }
            }
        }
        for p in &self.paper {
            let known_sk = self.skeletons.iter().any(|s| s.name == p.skeleton);
            let known_in = self.inputs.iter().any(|i| i.name == p.inputs);
            if !(known_sk && known_in) {
                return Err(bad(format!(
                    "[[paper]] names skeleton `{}` and inputs `{}`: both must be names given in [[skeleton]] and [[inputs]]",
                    p.skeleton, p.inputs
                )));
            }
        }
        for i in &self.inputs {
            Gait::from(i.gait).validate()?;
        }
        Ok(())
    }
}

/// Runs a swap study; returns the lines to show the user.
pub(crate) fn run_swap(lp: &ProblemFile, p: &SwapProblem) -> Result<Vec<String>> {
    p.check(lp)?;
    let dir = lp.output_dir(&p.report.out)?;
    let out = OutputSet::open(&dir)?;
    let mut lines = Vec::new();
    lines.extend(out.warning_lines());
    lines.extend(p.report.shown_title());
    let mut rows = Vec::new();
    let mut maps = Vec::new();
    let mut specimens = String::new();
    for sk in &p.skeletons {
        let (skel, warnings) = lp.skeleton("skeleton", &sk.skeleton, sk.max_rest_z)?;
        lines.extend(warnings);
        for line in provenance(&lp.resolve(&sk.skeleton))? {
            let _ = writeln!(specimens, "- {} skeleton: {line}", sk.name);
        }
        let set_path = lp.resolve(&sk.regions);
        if !set_path.is_file() {
            return Err(Error::input(
                &lp.path,
                None,
                InputError::missing_file("regions", &set_path),
            ));
        }
        let set = RegionSet::read(&set_path)?;
        let limits = Limits::new(&skel, &set, p.limits.level)?;
        let opts = EvalOptions {
            derivatives: false,
            record: false,
        };
        let mut ws = Workspace::uniform(&skel, p.steps, opts)?;
        for inp in &p.inputs {
            let gait = Gait::from(inp.gait);
            evaluate(&skel, &mut ws, &gait)?;
            let verdict = Verdict::new(&skel, &ws, &limits);
            let stem = format!("{}_{}", slug(&sk.name), slug(&inp.name));
            let title = format!("{} skeleton, {} inputs", sk.name, inp.name);
            let regions = Some((&set, &limits));
            maps.push((
                format!("map_{stem}"),
                StrainMap::new(&skel, &ws, regions, p.color_by, &title)?,
            ));
            if p.color_by != ColorBy::Share {
                maps.push((
                    format!("share_{stem}"),
                    StrainMap::new(&skel, &ws, regions, ColorBy::Share, &title)?,
                ));
            }
            out.write(
                format!("links_{stem}.csv"),
                links_csv_with_regions(&skel, &ws, &set, &limits, &verdict).as_bytes(),
            )?;
            let mut row = measure_row(&skel, &ws, &verdict, &sk.name, &inp.name);
            row.paper = p
                .paper
                .iter()
                .find(|q| q.skeleton == sk.name && q.inputs == inp.name)
                .map_or_else(String::new, |q| q.reports.clone());
            row.map = format!("map_{stem}");
            rows.push(row);
        }
    }
    for (stem, map) in scale_maps(maps, p.scale)? {
        map.save(&out.path(stem))?;
    }
    out.write("swap.csv", swap_csv(&rows).as_bytes())?;
    let mut md = swap_markdown(&rows, p.limits.level);
    if !specimens.is_empty() {
        let _ = write!(
            md,
            "\nThe specimens, from their files' headers:\n{specimens}"
        );
    }
    out.write("swap.md", md.as_bytes())?;
    out.commit()?;
    lines.push(md);
    lines.push(format!("wrote {}", dir.display()));
    Ok(lines)
}

/// One row of the swap table: `skel` (named `skeleton`) evaluated in `ws`
/// under the inputs named `inputs`, judged by `verdict`; `paper` and `map`
/// are left empty for the caller.
pub fn measure_row(
    skel: &Skeleton,
    ws: &Workspace,
    verdict: &Verdict,
    skeleton: &str,
    inputs: &str,
) -> SwapRow {
    let (mut peak, mut at) = (f64::NEG_INFINITY, 0);
    for l in 0..skel.links().len() {
        if ws.peak_strain(l) > peak {
            peak = ws.peak_strain(l);
            at = l;
        }
    }
    let link = skel.links()[at];
    let (total, below) = skel
        .links()
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(t, b), (l, k)| {
            let low = if ws.peak_strain(l) < 0.05 {
                k.area
            } else {
                0.0
            };
            (t + k.area, b + low)
        });
    SwapRow {
        skeleton: skeleton.into(),
        inputs: inputs.into(),
        peak_strain: peak,
        peak_radial: link.radial,
        peak_joint: link.joint,
        peak_u: link.midpoint.x / skel.span(),
        peak_v: (link.midpoint.y - skel.y_min()) / skel.chord(),
        area_below_5pct: below / total,
        max_share_of_limit: verdict
            .link_share
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max),
        exceed_area_fraction: verdict.exceed_area_fraction,
        feasible: verdict.feasible,
        regions_over: verdict
            .regions
            .iter()
            .filter(|r| r.links_over > 0)
            .map(|r| r.name.clone())
            .collect(),
        nearest_assigned_links: verdict.nearest_assigned_links,
        paper: String::new(),
        map: String::new(),
    }
}

/// The table as CSV (strains and fractions as fractions).
pub(crate) fn swap_csv(rows: &[SwapRow]) -> String {
    let mut table = Table::new(
        &[],
        "skeleton,inputs,peak_strain,peak_radial,peak_joint,peak_u,peak_v,area_below_5pct,max_share_of_limit,exceed_area_fraction,feasible,regions_over,paper".split(','),
    );
    for r in rows {
        let regions_over = r.regions_over.join(" ");
        table.row(&[
            (&r.skeleton).into(),
            (&r.inputs).into(),
            r.peak_strain.into(),
            r.peak_radial.into(),
            r.peak_joint.into(),
            r.peak_u.into(),
            r.peak_v.into(),
            r.area_below_5pct.into(),
            r.max_share_of_limit.into(),
            r.exceed_area_fraction.into(),
            r.feasible.into(),
            (&regions_over).into(),
            (&r.paper).into(),
        ]);
    }
    table.finish()
}

/// The table as markdown (percent).
pub(crate) fn swap_markdown(rows: &[SwapRow], level: f64) -> String {
    let mut out = format!(
        "| skeleton | inputs | peak strain | at link (u, v) | fin area with peak < 5% | largest strain / limit | fin area over its limit (k = {level}) | verdict | regions over | paper reports |\n|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let over = if r.regions_over.is_empty() {
            "none".to_string()
        } else {
            r.regions_over.join(", ")
        };
        let _ = writeln!(
            out,
            "| {} | {} | {:.2}% | {}-{}, joint {} ({:.2}, {:.2}) | {:.1}% | {:.2} | {:.1}% | {} | {} | {} |",
            r.skeleton,
            r.inputs,
            100.0 * r.peak_strain,
            r.peak_radial,
            r.peak_radial + 1,
            r.peak_joint,
            r.peak_u,
            r.peak_v,
            100.0 * r.area_below_5pct,
            r.max_share_of_limit,
            100.0 * r.exceed_area_fraction,
            if r.feasible {
                "feasible"
            } else {
                "not feasible"
            },
            over,
            if r.paper.is_empty() { "-" } else { &r.paper }
        );
    }
    out
}

/// The maps `maps` (file stem, map) under `scale`: with `Shared`, every map
/// takes the one scale of the maps coloured like it.
pub fn scale_maps(
    maps: Vec<(String, StrainMap)>,
    scale: MapScale,
) -> Result<Vec<(String, StrainMap)>> {
    if scale == MapScale::PerMap {
        return Ok(maps);
    }
    let shared = |by: ColorBy| {
        StrainMap::shared_scale(maps.iter().map(|(_, m)| m).filter(|m| m.color_by() == by))
    };
    let (strain, share) = (shared(ColorBy::Strain), shared(ColorBy::Share));
    maps.into_iter()
        .map(|(stem, m)| {
            let one = match m.color_by() {
                ColorBy::Strain => strain,
                ColorBy::Share => share,
                // Always 0 to 1: nothing to share.
                ColorBy::FailureProbability => None,
            };
            Ok((
                stem,
                match one {
                    Some(s) => m.with_scale(s)?,
                    None => m,
                },
            ))
        })
        .collect()
}
