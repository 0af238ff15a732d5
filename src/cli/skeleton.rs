//! `raygait skeleton`: generate synthetic skeletons, describe a skeleton.

use super::simulate::load;
use anyhow::Context;
use clap::{Args, Subcommand};
use raygait::io::skeleton::skeleton_csv;
use raygait::io::write_atomic;
use raygait::request::Fin;
use raygait::synth::skeleton::{self as synth, Planform, SynthParams};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum SkeletonCmd {
    /// Generate a synthetic skeleton (see `data/skeletons/*.csv` headers).
    Synth(SynthArgs),
    /// Read, validate and describe a skeleton.
    Info(Fin),
}

#[derive(Args)]
pub struct SynthArgs {
    /// Start from a species preset, the first-wave skeleton (`cownose`,
    /// `atlantic`) or the shipped reconstructed one
    /// (`reconstructed_cownose`, `reconstructed_atlantic`); other flags
    /// override its values.
    #[arg(long, value_parser = ["cownose", "atlantic", "reconstructed_cownose", "reconstructed_atlantic"])]
    preset: String,
    /// Planform shape.
    #[arg(long)]
    planform: Option<Planform>,
    /// Span, midline to tip (mm).
    #[arg(long)]
    span: Option<f64>,
    /// Chord (mm).
    #[arg(long)]
    chord: Option<f64>,
    /// Fin root x (mm).
    #[arg(long)]
    root_x: Option<f64>,
    /// Chord fraction of the tip (rhomboid).
    #[arg(long)]
    tip_v: Option<f64>,
    /// Number of radials R.
    #[arg(long)]
    radials: Option<usize>,
    /// Joint-line spacing (mm).
    #[arg(long)]
    segment_length: Option<f64>,
    /// Joint-line angle alpha (degrees).
    #[arg(long, allow_hyphen_values = true)]
    irjp_alpha: Option<f64>,
    /// Joint-line convergence gamma.
    #[arg(long, allow_hyphen_values = true)]
    irjp_gamma: Option<f64>,
    /// Chord fraction of the joint-line pivot.
    #[arg(long)]
    irjp_pivot_v: Option<f64>,
    /// The joint table CSV to write.
    #[arg(long, alias = "out", value_name = "FILE")]
    out_file: PathBuf,
}

/// Runs a `skeleton` subcommand.
pub fn run(c: SkeletonCmd) -> anyhow::Result<ExitCode> {
    match c {
        SkeletonCmd::Synth(a) => synth_cmd(a),
        SkeletonCmd::Info(a) => info(a),
    }
}

fn info(a: Fin) -> anyhow::Result<ExitCode> {
    let (skel, _) = load(&a)?;
    println!(
        "{}: R = {}, S = {}, {} joints, {} links, chord {:.2} mm, span {:.2} mm, link area {:.0} mm^2",
        a.file().display(),
        skel.radials(),
        skel.max_segments(),
        (1..=skel.radials()).map(|r| skel.segments(r) + 1).sum::<usize>(),
        skel.links().len(),
        skel.chord(),
        skel.span(),
        skel.link_area()
    );
    Ok(ExitCode::SUCCESS)
}

fn synth_cmd(a: SynthArgs) -> anyhow::Result<ExitCode> {
    let mut p = SynthParams::preset(&a.preset)
        .ok_or_else(|| anyhow::anyhow!("`{}` is not a preset", a.preset))?;
    let mut command = format!("raygait skeleton synth --preset {}", a.preset);
    macro_rules! set {
        ($field:ident, $flag:literal) => {
            if let Some(v) = a.$field {
                p.$field = v;
                command.push_str(&format!(concat!(" --", $flag, " {}"), v));
            }
        };
    }
    if let Some(v) = a.planform {
        p.planform = v;
        command.push_str(&format!(
            " --planform {}",
            if v == Planform::Rhomboid {
                "rhomboid"
            } else {
                "ellipse"
            }
        ));
    }
    set!(span, "span");
    set!(chord, "chord");
    set!(root_x, "root-x");
    set!(tip_v, "tip-v");
    set!(radials, "radials");
    set!(segment_length, "segment-length");
    if let Some(v) = a.irjp_alpha {
        p.irjp_alpha_deg = v;
        command.push_str(&format!(" --irjp-alpha {v}"));
    }
    set!(irjp_gamma, "irjp-gamma");
    set!(irjp_pivot_v, "irjp-pivot-v");
    let name = a
        .out_file
        .file_stem()
        .map_or_else(|| "skeleton".into(), |s| s.to_string_lossy().into_owned());
    command.push_str(&format!(" --out-file {}", a.out_file.display()));
    let skel = synth::generate(&p)?;
    let text = skeleton_csv(&skel, &synth::header(&p, &name, &command));
    write_atomic(&a.out_file, text.as_bytes()).with_context(|| "writing the skeleton")?;
    eprintln!(
        "wrote {}: R = {}, S = {}, {} links, chord {:.1} mm, span {:.1} mm",
        super::normalized(&a.out_file).display(),
        skel.radials(),
        skel.max_segments(),
        skel.links().len(),
        skel.chord(),
        skel.span()
    );
    Ok(ExitCode::SUCCESS)
}
