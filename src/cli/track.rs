//! `raygait track`: synthetic tracks, and reading a track (tidy or
//! DeepLabCut) as the fit would.

use super::gait::GaitArgs;
use super::simulate::load;
use anyhow::Context;
use clap::{Args, Subcommand, ValueEnum};
use raygait::io::track::{dlc_csv, read_track, tidy_csv};
use raygait::io::write_atomic;
use raygait::model::skeleton::Skeleton;
use raygait::model::track::Track;
use raygait::request::{DlcSpec, Fin};
use raygait::synth::track::{synth_track, DlcSynth, SynthTrack, TrackSynth, DEFAULT_STATIONS};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum TrackCmd {
    /// Write a synthetic track of one gait (tidy CSV, or DeepLabCut layout).
    Synth(SynthArgs),
    /// Read a track and describe it (stations, samples, masked samples).
    Info(InfoArgs),
}

pub fn load_track(path: &std::path::Path, dlc: &DlcSpec) -> anyhow::Result<Track> {
    let opts = dlc.resolve(&raygait::request::Place::cwd())?;
    let track = read_track(path, opts.as_ref())?;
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

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// `t,station,z` rows.
    Tidy,
    /// DeepLabCut layout (3 header rows), with its sidecar TOML.
    Dlc,
}

#[derive(Args)]
pub struct SynthArgs {
    #[command(flatten)]
    input: Fin,
    #[command(flatten)]
    gait: GaitArgs,
    /// Gait period (s).
    #[arg(long, default_value_t = 1.0)]
    period: f64,
    /// Chord stations (fractions in [0, 1]); default the midpoints of six
    /// equal chord bins, 0.0833,0.25,0.4167,0.5833,0.75,0.9167.
    #[arg(long, value_delimiter = ',')]
    stations: Vec<f64>,
    /// Frames in the whole track; frame k is at t = k / fps with
    /// fps = frames / (cycles * period).
    #[arg(long, default_value_t = 100)]
    frames: usize,
    /// Cycles the track spans.
    #[arg(long, default_value_t = 1.0)]
    cycles: f64,
    /// Gaussian noise SD as a fraction of the clean peak-to-peak displacement.
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Seed of the noise (SplitMix64 + Box-Muller): the same seed remakes
    /// the same file byte for byte.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output layout.
    #[arg(long, value_enum, default_value_t = Format::Tidy)]
    format: Format,
    /// DeepLabCut layout: image scale (px per mm).
    #[arg(long, default_value_t = 2.0)]
    px_per_mm: f64,
    /// DeepLabCut layout: image y of the rest plane (px).
    #[arg(long, default_value_t = 400.0)]
    zero_px: f64,
    /// DeepLabCut layout: fraction of samples given a low likelihood and a
    /// wrong position (what the likelihood cutoff must remove).
    #[arg(long, default_value_t = 0.0)]
    dropout: f64,
    /// DeepLabCut layout: where to write the sidecar TOML that reads it back.
    #[arg(long, required_if_eq("format", "dlc"))]
    dlc_config_out: Option<PathBuf>,
    /// The track file to write; standard output when absent.
    #[arg(long, alias = "out", value_name = "FILE")]
    out_file: Option<PathBuf>,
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

fn list(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

fn synth(a: SynthArgs) -> anyhow::Result<ExitCode> {
    let (skel, _) = load(&a.input)?;
    let stations = if a.stations.is_empty() {
        DEFAULT_STATIONS.to_vec()
    } else {
        a.stations.clone()
    };
    let p = TrackSynth {
        gait: a.gait.gait(),
        period_s: a.period,
        stations: stations.clone(),
        frames: a.frames,
        cycles: a.cycles,
        noise: a.noise,
        seed: a.seed,
    };
    let track = synth_track(&skel, &p)?;
    let command = synth_command(&a, &stations);
    let mut header = synth_header(&a, &skel, &track, &stations);
    let text = match a.format {
        Format::Tidy => {
            header.push(format!("Remake byte for byte with: {command}"));
            tidy_csv(&track, &header)
        }
        Format::Dlc => synth_dlc(&a, &skel, &track, header, &command)?,
    };
    match &a.out_file {
        Some(o) => {
            write_atomic(o, text.as_bytes())?;
            eprintln!(
                "wrote {}: {} stations x {} frames, noise SD {:.4} mm",
                super::normalized(o).display(),
                stations.len(),
                a.frames,
                track.noise_sd_mm
            );
        }
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}

/// The command that remakes the synthetic track byte for byte.
fn synth_command(a: &SynthArgs, stations: &[f64]) -> String {
    let mut command = format!(
        "raygait track synth --skeleton {} --theta-max {} --nc {} --ns {} --delta {} --phase {} --period {} --stations {} --frames {} --cycles {} --noise {} --seed {}",
        a.input.file().display(),
        a.gait.theta_max,
        a.gait.nc,
        a.gait.ns,
        a.gait.delta,
        a.gait.phase,
        a.period,
        list(stations),
        a.frames,
        a.cycles,
        a.noise,
        a.seed
    );
    if let Some(z) = a.input.max_rest_z {
        command.push_str(&format!(" --max-rest-z {z}"));
    }
    if a.format == Format::Dlc {
        command.push_str(&format!(
            " --format dlc --px-per-mm {} --zero-px {} --dropout {}",
            a.px_per_mm, a.zero_px, a.dropout
        ));
        if let Some(c) = &a.dlc_config_out {
            command.push_str(&format!(" --dlc-config-out {}", c.display()));
        }
    }
    if let Some(o) = &a.out_file {
        command.push_str(&format!(" --out-file {}", o.display()));
    }
    command
}

/// The header lines every synthetic track starts with: what made it, from
/// which skeleton and gait, and its noise.
fn synth_header(
    a: &SynthArgs,
    skel: &Skeleton,
    track: &SynthTrack,
    stations: &[f64],
) -> Vec<String> {
    vec![
        "SYNTHETIC fin-edge track: made by raygait from the kinematic model of Russo et al. (2015), not from video.".to_string(),
        format!(
            "skeleton {} (R = {}, S = {}, chord {:.1} mm); gait theta_max {} deg, Nc {}, Ns {}, delta {} deg, phase {} cycles; period {} s",
            a.input.file().display(),
            skel.radials(),
            skel.max_segments(),
            skel.chord(),
            a.gait.theta_max,
            a.gait.nc,
            a.gait.ns,
            a.gait.delta,
            a.gait.phase,
            a.period
        ),
        format!(
            "{} frames over {} cycle(s) ({} fps); stations {}",
            a.frames,
            a.cycles,
            track.fps,
            list(stations)
        ),
        format!(
            "noise: Gaussian, SD = {} x the clean peak-to-peak displacement = {:.4} mm; seed {} (SplitMix64 + Box-Muller, --seed)",
            a.noise, track.noise_sd_mm, a.seed
        ),
    ]
}

/// The track in DeepLabCut's layout; writes its sidecar of DeepLabCut
/// options to `--dlc-config-out`.
fn synth_dlc(
    a: &SynthArgs,
    skel: &Skeleton,
    track: &SynthTrack,
    mut header: Vec<String>,
    command: &str,
) -> anyhow::Result<String> {
    header.push(format!(
        "DeepLabCut layout: body parts edge1..edge{} at the stations in order; x chord-wise, y = {} - z * {} px (image y down: z up = -y); likelihood 0.95..1, and for a fraction {} of samples 0.01..0.3 with the position off by up to 100 px",
        track.stations.len(),
        a.zero_px,
        a.px_per_mm,
        a.dropout
    ));
    header.push(
        "Lines starting with # are a raygait extension: DeepLabCut itself writes none (pandas: comment=\"#\")".into(),
    );
    header.push(format!("Remake byte for byte with: {command}"));
    let d = DlcSynth {
        px_per_mm: a.px_per_mm,
        zero_px: a.zero_px,
        dropout: a.dropout,
        seed: a.seed.wrapping_add(1),
    };
    let (csv, config) = dlc_csv(track, &header, skel.chord(), &d);
    let side = a
        .dlc_config_out
        .as_ref()
        .context("--format dlc needs --dlc-config-out FILE")?;
    let name = a
        .out_file
        .as_ref()
        .map_or_else(|| "the track".to_string(), |o| o.display().to_string());
    let toml = config.to_toml(&[
        format!("SYNTHETIC: DeepLabCut options that read {name} (raygait track synth)."),
        format!("Remake byte for byte with: {command}"),
    ])?;
    write_atomic(side, toml.as_bytes())?;
    Ok(csv)
}
