//! `raygait track`: synthetic tracks (`raygait::request::track_synth`),
//! and reading a track (tidy or DeepLabCut) as the fit would.

use clap::{Args, Subcommand};
use raygait::io::track::read_track_with;
use raygait::model::track::Track;
use raygait::request::track_synth::TrackSynthRequest;
use raygait::request::DlcSpec;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum TrackCmd {
    /// Write a synthetic track of one gait (tidy CSV, or DeepLabCut layout).
    Synth(SynthArgs),
    /// Read a track and describe it (stations, samples, masked samples).
    Info(InfoArgs),
}

/// Reads `path` as a track, DeepLabCut options from `dlc`; prints warnings.
fn load_track(path: &std::path::Path, dlc: &DlcSpec) -> anyhow::Result<Track> {
    let opts = dlc.merged(&raygait::request::Place::cwd())?;
    let track = read_track_with(path, opts.as_ref())?;
    for w in &track.warnings {
        eprintln!("warning: {w}");
    }
    Ok(track)
}

#[derive(Args)]
pub struct InfoArgs {
    /// Track file: tidy CSV (`t,station,z`) or DeepLabCut CSV.
    #[arg(long)]
    track: PathBuf,
    #[command(flatten)]
    dlc: DlcSpec,
}

#[derive(Args)]
pub struct SynthArgs {
    #[command(flatten)]
    request: TrackSynthRequest,
    /// Print one JSON object (where the track went, its stations, frames
    /// and noise; the track itself when no --out-file is named) on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs a `track` subcommand.
pub fn run(c: TrackCmd) -> anyhow::Result<ExitCode> {
    match c {
        TrackCmd::Synth(a) => synth(a),
        TrackCmd::Info(a) => info(a),
    }
}

fn info(a: InfoArgs) -> anyhow::Result<ExitCode> {
    let t = load_track(&a.track, &a.dlc)?;
    println!(
        "{}: {} stations, {} frames over {:.4} s, {} usable samples, {} masked, peak-to-peak {:.2} mm",
        a.track.display(),
        t.stations.len(),
        t.times.len(),
        t.duration(),
        t.samples.len(),
        t.masked_total(),
        t.peak_to_peak()
    );
    for (i, (label, usable)) in t.labels.iter().zip(t.usable()).enumerate() {
        println!("  station {label}: {usable} usable, {} masked", t.masked[i]);
    }
    Ok(ExitCode::SUCCESS)
}

fn synth(a: SynthArgs) -> anyhow::Result<ExitCode> {
    super::answer(&a.request, a.json)
}
