//! The IRJP studies as runnable jobs: Sobol and Morris over a fin model
//! and local sensitivity (the planform perturbation of section 3.3 is
//! [`crate::studies::transplant`]). Each writes its
//! results (JSON, CSV, figures) to a folder, every file atomically, and
//! returns the lines to show the user. `problem` reads them from TOML;
//! the CLI builds them from flags.
//!
//! The largest feasible amplitude is asked of an [`AmplitudeOracle`] that
//! every job takes as an argument. Callers (the CLI, `problem`) build it
//! with [`default_oracle`], the one place to plug in another oracle; it is
//! `maxamp`'s one-dimensional search ([`crate::analysis::maxamp::MaxampOracle`]).

use crate::analysis::amplitude::AmplitudeOracle;
use crate::analysis::sensitivity::sobol::{
    morris, sobol_indices, Factor, MorrisResult, MorrisSettings, SobolResult, SobolSettings,
};
use crate::analysis::sensitivity::{
    local_sensitivity, FinModel, FinSpec, LocalReport, LocalSettings, Output,
};
use crate::error::{Error, Result};
use crate::io::report::{joint_map_csv, morris_csv, sobol_csv};
use crate::io::OutputSet;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::regions::RegionSet;
use crate::model::skeleton::Skeleton;
use crate::plot::kit::HEADING_H;
use crate::plot::save;
use crate::plot::studies::{JointMapFigure, MorrisFigure, SobolFigure};
use crate::solvers::progress::OnProgress;
use crate::synth::skeleton::SynthParams;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The amplitude oracle the CLI and problem files use around `gait`:
/// `maxamp`'s one-dimensional search (Nc, Ns, phase and delta/theta_max of
/// `gait` held fixed, theta_max searched in [0, 10] deg to 1e-4 deg),
/// evaluating `samples` phases per cycle.
pub fn default_oracle(gait: &Gait, samples: usize) -> Box<dyn AmplitudeOracle> {
    Box::new(crate::analysis::maxamp::MaxampOracle::for_gait(
        gait, samples,
    ))
}

pub(crate) fn json<T: Serialize>(v: &T) -> Result<String> {
    serde_json::to_string_pretty(v).map_err(|e| Error::setting("json", e.to_string()))
}

fn unit_of(output: Output) -> &'static str {
    match output {
        Output::PeakStrain => "strain",
        Output::ExceedArea => "area fraction",
        Output::EdgeDisplacement | Output::Amplitude => "mm",
    }
}

fn output_name(output: Output) -> &'static str {
    match output {
        Output::PeakStrain => "peak_strain",
        Output::ExceedArea => "exceed_area",
        Output::EdgeDisplacement => "edge_displacement",
        Output::Amplitude => "amplitude",
    }
}

#[derive(Serialize)]
struct GlobalJson<'a, T> {
    output: &'static str,
    output_unit: &'static str,
    base_gait: GaitDeg,
    #[serde(flatten)]
    result: &'a T,
}

/// Sobol indices of `spec`'s output over `factors`, each model evaluation
/// reported to `progress`; writes `sobol.json`, `sobol.csv` and
/// `sobol.svg/png` to `dir`.
pub fn run_sobol(
    spec: FinSpec,
    factors: &[Factor],
    settings: &SobolSettings,
    oracle: &dyn AmplitudeOracle,
    dir: &Path,
    progress: OnProgress<'_>,
) -> Result<(SobolResult, Vec<String>)> {
    let (output, gait) = (spec.output, spec.gait);
    let out = OutputSet::open(dir)?;
    let model = FinModel::new(spec, factors, Some(oracle))?;
    let result = sobol_indices(factors, settings, |x| model.eval(x), progress)?;
    let body = GlobalJson {
        output: output_name(output),
        output_unit: unit_of(output),
        base_gait: gait.into(),
        result: &result,
    };
    out.write("sobol.json", json(&body)?.as_bytes())?;
    out.write("sobol.csv", sobol_csv(&result).as_bytes())?;
    let fig = SobolFigure {
        result: &result,
        title: format!("Sobol indices of {}", output_name(output)),
    };
    let width = (260 + 130 * factors.len() as u32).max(640);
    save(&fig, &out.path("sobol"), (width, 480))?;
    let mut lines = out.warning_lines();
    out.commit()?;
    lines.extend([format!(
        "Sobol indices of {} ({} evaluations, N = {}, {:.0}% bootstrap intervals):",
        output_name(output),
        result.evaluations,
        result.samples,
        100.0 * result.confidence
    )]);
    for i in &result.indices {
        lines.push(format!(
            "  {:>14}: S1 {:+.4} [{:+.4}, {:+.4}]   ST {:+.4} [{:+.4}, {:+.4}]",
            i.name, i.s1, i.s1_lo, i.s1_hi, i.st, i.st_lo, i.st_hi
        ));
    }
    lines.extend(result.notes.iter().map(|n| format!("  note: {n}")));
    lines.push(format!("wrote {}", dir.display()));
    Ok((result, lines))
}

/// Morris effects of `spec`'s output over `factors`, each model
/// evaluation reported to `progress`; writes `morris.json`, `morris.csv`
/// and `morris.svg/png` to `dir`.
pub fn run_morris(
    spec: FinSpec,
    factors: &[Factor],
    settings: &MorrisSettings,
    oracle: &dyn AmplitudeOracle,
    dir: &Path,
    progress: OnProgress<'_>,
) -> Result<(MorrisResult, Vec<String>)> {
    let (output, gait) = (spec.output, spec.gait);
    let out = OutputSet::open(dir)?;
    let model = FinModel::new(spec, factors, Some(oracle))?;
    let result = morris(factors, settings, |x| model.eval(x), progress)?;
    let body = GlobalJson {
        output: output_name(output),
        output_unit: unit_of(output),
        base_gait: gait.into(),
        result: &result,
    };
    out.write("morris.json", json(&body)?.as_bytes())?;
    out.write("morris.csv", morris_csv(&result).as_bytes())?;
    let fig = MorrisFigure {
        result: &result,
        title: format!("Morris screening of {}", output_name(output)),
        unit: unit_of(output).into(),
    };
    save(&fig, &out.path("morris"), (720, 520))?;
    let mut lines = out.warning_lines();
    out.commit()?;
    lines.extend([format!(
        "Morris effects of {} ({} evaluations, {} trajectories, {} levels), per factor range:",
        output_name(output),
        result.evaluations,
        result.trajectories,
        result.levels
    )]);
    for e in &result.effects {
        lines.push(format!(
            "  {:>14}: mu* {:.4e}  mu {:+.4e}  sigma {:.4e}",
            e.name, e.mu_star, e.mu, e.sigma
        ));
    }
    lines.push(format!("wrote {}", dir.display()));
    Ok((result, lines))
}

/// Local IRJP sensitivity of `skel` (see `sensitivity`); with `dir`,
/// writes `local.json`, `joint_map.csv` and `joint_map.svg/png`.
pub fn run_local(
    skel: &Skeleton,
    source: &Path,
    settings: &LocalSettings,
    regions: Option<(&RegionSet, f64)>,
    oracle: &dyn AmplitudeOracle,
    dir: Option<&Path>,
) -> Result<(LocalReport, Vec<String>)> {
    let rep = local_sensitivity(skel, source, settings, regions, Some(oracle))?;
    let d = |v: &crate::analysis::sensitivity::Derivatives, unit: &str, scale: f64| {
        format!(
            "{:.5}{unit}  d/dalpha {:+.5e}{unit}/deg  d/dspacing {:+.5e}{unit}",
            scale * v.value,
            scale * v.d_alpha_per_deg,
            scale * v.d_spacing
        )
    };
    let mut lines = vec![format!(
        "local IRJP sensitivity at the identity pattern, pivot (u, v) = ({:.3}, {:.3}):",
        rep.pivot_uv[0], rep.pivot_uv[1]
    )];
    lines.push(format!(
        "  max peak strain: {} (link radial {}-{}, joint {})",
        d(&rep.max_peak_strain.peak_strain, "%", 100.0),
        rep.max_peak_strain.worst_radial,
        rep.max_peak_strain.worst_radial + 1,
        rep.max_peak_strain.worst_joint
    ));
    for r in &rep.regions {
        lines.push(format!(
            "  region {:>4} peak: {}",
            r.name,
            d(&r.peak_strain, "%", 100.0)
        ));
    }
    if let Some(e) = &rep.exceed_area_fraction {
        lines.push(format!(
            "  exceed-area fraction: {} ({} links over)",
            d(&e.fraction, "", 1.0),
            e.links_over
        ));
    }
    let te = &rep.trailing_edge_midspan;
    lines.push(format!(
        "  mid-span trailing edge (x = {:.1} mm): max z {}",
        te.point.x_mm,
        d(&te.max_z_mm, " mm", 1.0)
    ));
    lines.push(format!(
        "  mid-span trailing edge peak-to-peak: {}",
        d(&te.peak_to_peak_mm, " mm", 1.0)
    ));
    if let Some(a) = &rep.max_amplitude {
        lines.push(format!(
            "  largest feasible amplitude: {}",
            d(&a.amplitude_mm, " mm", 1.0)
        ));
    }
    if let Some(dir) = dir {
        let out = OutputSet::open(dir)?;
        lines.extend(out.warning_lines());
        out.write("local.json", json(&rep)?.as_bytes())?;
        out.write("joint_map.csv", joint_map_csv(&rep.joint_map).as_bytes())?;
        let fig = JointMapFigure {
            skeleton: skel,
            map: &rep.joint_map,
            title: format!(
                "d({} peak strain)/d(outward joint slide)",
                match rep.map_objective {
                    crate::analysis::sensitivity::MapObjective::Max => "largest",
                    crate::analysis::sensitivity::MapObjective::Mean => "area-mean",
                }
            ),
            label: "strain per mm of slide".into(),
        };
        save(&fig, &out.path("joint_map"), planform_size(skel, 1, 120))?;
        out.commit()?;
        lines.push(format!("wrote {}", dir.display()));
    }
    Ok((rep, lines))
}

/// A figure size (px) for `panels` planforms of `skel` side by side plus
/// `extra` px (a colour bar): 600 px of planform height, tall enough that
/// the text beside the fin is legible at 100% zoom, under a heading.
pub(crate) fn planform_size(skel: &Skeleton, panels: u32, extra: u32) -> (u32, u32) {
    let plot_h = 600.0;
    let w = plot_h * (skel.span() * 1.04) / (skel.chord() * 1.06) + 75.0;
    (
        (w.max(360.0) as u32) * panels + extra,
        plot_h as u32 + 85 + HEADING_H,
    )
}

/// The generator preset `name`: `atlantic` or `cownose` (the first-wave
/// skeletons), `reconstructed_atlantic` or `reconstructed_cownose`.
pub(crate) fn preset(name: &str) -> Result<SynthParams> {
    SynthParams::preset(name).ok_or_else(|| {
        Error::setting(
            "preset",
            format!("`{name}` is not a preset: use `atlantic` or `cownose` (the first-wave skeletons), or `reconstructed_atlantic` or `reconstructed_cownose` (the shipped ones)"),
        )
    })
}

/// The skeleton a global study starts from: `skeleton` (a file; IRJP
/// factors move its joints) or `preset` (the generator, regenerated at
/// every point), exactly one (see `sensitivity::Base`).
pub fn global_base(
    skeleton: Option<&Path>,
    preset_name: Option<&str>,
) -> Result<crate::analysis::sensitivity::Base> {
    use crate::analysis::sensitivity::Base;
    match (skeleton, preset_name) {
        (Some(path), None) => {
            let (s, _) = crate::io::skeleton::read_skeleton(
                path,
                crate::model::skeleton::SkeletonOptions::default(),
            )?;
            Ok(Base::Skeleton(Box::new(s), path.to_path_buf()))
        }
        (None, Some(name)) => Ok(Base::Synth(Box::new(preset(name)?))),
        _ => Err(Error::setting(
            "skeleton/preset",
            "give exactly one of a skeleton file and a generator preset",
        )),
    }
}

/// `kind = "sobol"`: Sobol indices of one output over gait and IRJP factors.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SobolProblem {
    /// Free text shown in reports.
    #[serde(default)]
    pub title: String,
    /// Skeleton file (or `preset`).
    #[serde(default)]
    pub skeleton: Option<PathBuf>,
    /// Generator preset (or `skeleton`).
    #[serde(default)]
    pub preset: Option<String>,
    /// Region file (for `exceed_area` and `amplitude`).
    #[serde(default)]
    pub regions: Option<PathBuf>,
    /// Level k.
    #[serde(default)]
    pub level: f64,
    /// The output.
    pub output: Output,
    /// Base gait (factors override their entries).
    pub gait: GaitDeg,
    /// Factor ranges, `name=lo:hi,...` (see `sensitivity::FACTOR_NAMES`).
    pub ranges: String,
    /// Samples per cycle.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// Pattern pivot (u, v).
    #[serde(default)]
    pub pivot: Option<[f64; 2]>,
    /// Output folder.
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
    /// Base samples N.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Bootstrap resamples.
    #[serde(default = "default_bootstrap")]
    pub bootstrap: usize,
    /// Interval confidence.
    #[serde(default = "default_confidence")]
    pub confidence: f64,
    /// Bootstrap seed.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

/// `kind = "morris"`: Morris elementary effects of one output.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MorrisProblem {
    /// Free text shown in reports.
    #[serde(default)]
    pub title: String,
    /// Skeleton file (or `preset`).
    #[serde(default)]
    pub skeleton: Option<PathBuf>,
    /// Generator preset (or `skeleton`).
    #[serde(default)]
    pub preset: Option<String>,
    /// Region file (for `exceed_area` and `amplitude`).
    #[serde(default)]
    pub regions: Option<PathBuf>,
    /// Level k.
    #[serde(default)]
    pub level: f64,
    /// The output.
    pub output: Output,
    /// Base gait (factors override their entries).
    pub gait: GaitDeg,
    /// Factor ranges, `name=lo:hi,...`.
    pub ranges: String,
    /// Samples per cycle.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// Pattern pivot (u, v).
    #[serde(default)]
    pub pivot: Option<[f64; 2]>,
    /// Output folder.
    #[serde(default)]
    pub output_dir: Option<PathBuf>,
    /// Trajectories.
    #[serde(default = "default_trajectories")]
    pub trajectories: usize,
    /// Grid levels (even).
    #[serde(default = "default_levels")]
    pub levels: usize,
    /// Seed.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

/// Samples per cycle when a problem gives none.
pub(crate) fn default_steps() -> usize {
    100
}
fn default_samples() -> usize {
    SobolSettings::default().samples
}
fn default_bootstrap() -> usize {
    SobolSettings::default().bootstrap
}
fn default_confidence() -> f64 {
    SobolSettings::default().confidence
}
fn default_seed() -> u64 {
    1
}
fn default_trajectories() -> usize {
    MorrisSettings::default().trajectories
}
fn default_levels() -> usize {
    MorrisSettings::default().levels
}
