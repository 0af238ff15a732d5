//! `raygait skeleton`: generate synthetic skeletons
//! (`raygait::request::skeleton_synth`), describe a skeleton.

use super::simulate::load;
use clap::{Args, Subcommand};
use raygait::request::skeleton_synth::SkeletonSynthRequest;
use raygait::request::Fin;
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
    #[command(flatten)]
    request: SkeletonSynthRequest,
    /// Print one JSON object (the skeleton written, its size and every
    /// generator parameter) on stdout.
    #[arg(long)]
    json: bool,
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
    super::answer(&a.request, a.json)
}
