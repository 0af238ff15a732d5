//! A synthetic tensile test set, built to the paper's test design.
//!
//! No tensile records are published (Russo et al. 2015 give only the
//! species' means and SDs and figure 9), so raygait ships synthetic ones,
//! drawn to the synthetic regional limits `data/regions/{cownose,atlantic}.toml`:
//! 10 sites x 4 fins for the cownose ray, 4 sites x 5 fins for the Atlantic
//! stingray, as in the paper.
//!
//! For each region the n target failure strains are mean + SD * z with z
//! drawn from a seeded normal stream and standardized within the region, so
//! each region's targets have exactly the region file's mean and SD. Each
//! sample's load-strain curve (normalized load f, peak strain e_p, target
//! failure strain e_f) has
//! - a toe and a linear region: the slope of f rises linearly over the first
//!   25% of e_p, stays constant to 70% and falls to zero at the peak;
//! - a small dip just after the peak (fibres failing one by one), 6% deep;
//! - softening after the peak, f = 1 - 0.6 y^1.6 with y = (e - e_p)/(e_f - e_p),
//!   which reaches 40% of the peak exactly at e_f;
//! - then a fast drop to a 1.5% residual load;
//! - Gaussian noise: load 0.4% of the peak, displacement 0.8 um, and an
//!   extensometer offset at the first row.
//!
//! Rows are sampled in time at the paper's 0.001 mm/s crosshead rate, taken
//! as the extension rate, about 140 rows per record. The paper prints gauge
//! lengths of 42 +- 2 cm (cownose) and 20 +- 2 cm (Atlantic); with a 0-5 mm
//! extensometer and failure strains near 10%, millimetres must be meant, and
//! are used here.

use crate::error::{Error, Result};
use crate::model::regions::RegionSet;
use crate::solvers::rng::SplitMix64;
use std::path::PathBuf;

/// The command that remakes the shipped set (recorded in every file).
pub(crate) const REMAKE: &str = "raygait limits synth --out data/tensile";

struct Design {
    key: &'static str,
    description: &'static str,
    regions_file: &'static str,
    gauge_mm: (f64, f64),
    peak_n: (f64, f64),
    seed: u64,
    in_header: bool,
}

const DESIGNS: [Design; 2] = [
    Design {
        key: "cownose",
        description: "cownose ray (Rhinoptera bonasus), synthetic",
        regions_file: "data/regions/cownose.toml",
        gauge_mm: (40.0, 44.0),
        peak_n: (6.0, 14.0),
        seed: 0x5EED_C0FE,
        in_header: true,
    },
    Design {
        key: "atlantic",
        description: "Atlantic stingray (Dasyatis sabina), synthetic",
        regions_file: "data/regions/atlantic.toml",
        gauge_mm: (18.0, 22.0),
        peak_n: (3.0, 8.0),
        seed: 0xA71A_4715,
        in_header: false,
    },
];

/// Normalized load of the synthetic curve at strain `e`.
fn curve(e: f64, ep: f64, ef: f64) -> f64 {
    let (a, b) = (0.25, 0.70);
    let total = a / 2.0 + (b - a) + (1.0 - b) / 2.0;
    let f = if e <= 0.0 {
        0.0
    } else if e <= ep {
        let x = e / ep;
        let area = if x <= a {
            x * x / (2.0 * a)
        } else if x <= b {
            a / 2.0 + (x - a)
        } else {
            a / 2.0 + (b - a) + (x - b) - (x - b) * (x - b) / (2.0 * (1.0 - b))
        };
        area / total
    } else if e <= ef {
        let y = (e - ep) / (ef - ep);
        1.0 - 0.6 * y.powf(1.6)
    } else {
        0.015 + (0.4 - 0.015) * (-(e - ef) / (0.02 * ef)).exp()
    };
    let dip_at = ep + 0.15 * (ef - ep);
    let w = (e - dip_at) / (0.02 * ef);
    f * (1.0 - 0.06 * (-w * w).exp())
}

/// One generated file: its path relative to the output folder and its
/// contents.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthFile {
    /// Path relative to the output folder.
    pub path: PathBuf,
    /// Contents.
    pub contents: SynthContents,
}

/// What a generated file holds.
#[derive(Debug, Clone, PartialEq)]
pub enum SynthContents {
    /// A tensile record: its header lines (without the `# `) and its rows of
    /// time (s), load (N) and extensometer displacement (mm).
    Record {
        /// Header lines.
        comments: Vec<String>,
        /// Rows: time, load, displacement.
        rows: Vec<[f64; 3]>,
    },
    /// The text of a TOML file (the sites, the sidecar).
    Toml(String),
}

/// The provenance lines of a generated file (without the `# `).
fn header(d: &Design, what: &str) -> Vec<String> {
    vec![
        format!("SYNTHETIC {what}, not from a real tensile test. Made by raygait's generator"),
        "(src/tensile/synth.rs) to the test design of Russo et al. (2015): failure where the load"
            .into(),
        "drops to 40% of its peak, 0.001 mm/s, laser extensometer; regional failure strains drawn"
            .into(),
        format!(
            "to the synthetic limits of {} ({}).",
            d.regions_file, d.description
        ),
        format!("Remake byte for byte with: {REMAKE}"),
    ]
}

/// `lines` as TOML comments.
fn toml_comments(lines: &[String]) -> String {
    lines.iter().map(|l| format!("# {l}\n")).collect()
}

fn generate_species(d: &Design, set: &RegionSet) -> Result<Vec<SynthFile>> {
    let mut rng = SplitMix64(d.seed);
    let dir = PathBuf::from(d.key);
    let mut files = Vec::new();
    let mut sidecar = toml_comments(&header(d, "sidecar of the tensile records in this folder"));
    let mut sites = toml_comments(&header(d, "sites of the tensile tests"));
    sites.push_str(&format!(
        "# Site polygons in u = x/span, v = (y - y_min)/chord, copied from {}.\n",
        d.regions_file
    ));
    sites.push_str(&format!(
        "species = \"{}\"\ndescription = \"{}\"\n",
        d.key, d.description
    ));
    for region in &set.regions {
        sites.push_str(&format!(
            "\n[[site]]\nname = \"{}\"\npolygon = [{}]\n",
            region.name,
            region
                .polygon
                .iter()
                .map(|p| format!("[{}, {}]", p[0], p[1]))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        let n = region.n as usize;
        let z: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let zm = z.iter().sum::<f64>() / n as f64;
        let zs =
            (z.iter().map(|v| (v - zm) * (v - zm)).sum::<f64>() / (n.max(2) - 1) as f64).sqrt();
        for (fin, zi) in z.iter().enumerate() {
            let standard = if zs > 0.0 { (zi - zm) / zs } else { 0.0 };
            let ef = region.mean + region.sd * standard;
            if !ef.is_finite() || ef <= 0.01 {
                return Err(Error::setting(
                    "tensile synth",
                    format!(
                        "region `{}` of {} gives a target failure strain {ef}: its mean is too small for its SD",
                        region.name, d.regions_file
                    ),
                ));
            }
            let fin_name = format!("F{}", fin + 1);
            let site = region.name.clone();
            let site_tag = if site.chars().all(|c| c.is_ascii_digit()) {
                format!("R{site}")
            } else {
                site.clone()
            };
            let name = format!("{}_{fin_name}_{site_tag}.csv", d.key);
            let gauge = (10.0 * rng.range(d.gauge_mm.0, d.gauge_mm.1)).round() / 10.0;
            let peak = (100.0 * rng.range(d.peak_n.0, d.peak_n.1)).round() / 100.0;
            let ep = ef * rng.range(0.72, 0.82);
            let e_end = ef * rng.range(1.10, 1.14);
            let offset = rng.range(0.005, 0.05);
            let rate = 0.001;
            let rows = 140.0;
            let dt = (2.0 * e_end * gauge / rate / (rows - 1.0)).round() / 2.0;
            let mut comments = header(d, "tensile record");
            comments.push(format!(
                "Designed failure strain {ef:.5} (the analysis measures it from the curve)."
            ));
            if d.in_header {
                comments.extend([
                    format!("gauge_length_mm: {gauge:.1}"),
                    format!("species: {}", d.key),
                    format!("fin: {fin_name}"),
                    format!("site: {site}"),
                ]);
            } else {
                sidecar.push_str(&format!(
                    "\n[[sample]]\nfile = \"{name}\"\ngauge_length_mm = {gauge:.1}\nspecies = \"{}\"\nfin = \"{fin_name}\"\nsite = \"{site}\"\n",
                    d.key
                ));
            }
            let mut rows = Vec::new();
            let mut i = 0usize;
            loop {
                let t = i as f64 * dt;
                let e = rate * t / gauge;
                if e > e_end {
                    break;
                }
                let load = peak * curve(e, ep, ef) + 0.004 * peak * rng.normal();
                let disp = offset + e * gauge + 0.0008 * rng.normal();
                rows.push([t, load, disp]);
                i += 1;
            }
            files.push(SynthFile {
                path: dir.join(name),
                contents: SynthContents::Record { comments, rows },
            });
        }
    }
    files.push(SynthFile {
        path: dir.join("sites.toml"),
        contents: SynthContents::Toml(sites),
    });
    if !d.in_header {
        files.push(SynthFile {
            path: dir.join(crate::model::regions::SIDECAR_NAME),
            contents: SynthContents::Toml(sidecar),
        });
    }
    Ok(files)
}

/// The region files the set is drawn to, as (shipped path, text), in the
/// order [`generate`] takes their parsed sets: cownose, then Atlantic.
pub const REGION_FILES: [(&str, &str); 2] = [
    (
        "data/regions/cownose.toml",
        include_str!("../../data/regions/cownose.toml"),
    ),
    (
        "data/regions/atlantic.toml",
        include_str!("../../data/regions/atlantic.toml"),
    ),
];

/// Every file of the synthetic set, both species, drawn to `regions` (the
/// parsed [`REGION_FILES`], in their order).
pub fn generate(regions: [&RegionSet; 2]) -> Result<Vec<SynthFile>> {
    let mut all = Vec::new();
    for (d, set) in DESIGNS.iter().zip(regions) {
        all.extend(generate_species(d, set)?);
    }
    Ok(all)
}
