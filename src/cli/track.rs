//! `raygait track`: synthetic tracks (`raygait::request::track_synth`),
//! and reading a track (tidy or DeepLabCut) as the fit would.

use anyhow::Context;
use clap::{Args, Subcommand};
use raygait::io::track::read_track;
use raygait::model::track::{DlcConfig, Track, Vertical};
use raygait::request::track_synth::TrackSynthRequest;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum TrackCmd {
    /// Write a synthetic track of one gait (tidy CSV, or DeepLabCut layout).
    Synth(SynthArgs),
    /// Read a track and describe it (stations, samples, masked samples).
    Info(InfoArgs),
}

/// How to read a DeepLabCut track: a sidecar TOML, flags, or both (flags win).
#[derive(Args, Default)]
pub struct DlcArgs {
    /// Sidecar TOML with the DeepLabCut options (keys: fps, px_per_mm,
    /// vertical, likelihood_cutoff, reference, zero_px, individual,
    /// [stations] bodypart = station).
    #[arg(long)]
    pub dlc_config: Option<PathBuf>,
    /// Body parts to chord stations: bodypart=station,...
    #[arg(long, value_delimiter = ',')]
    pub dlc_map: Vec<String>,
    /// Image scale (pixels per mm).
    #[arg(long)]
    pub px_per_mm: Option<f64>,
    /// Image axis that carries z up, with its sign: -y (default: image y
    /// points down), y, -x or x.
    #[arg(long, allow_hyphen_values = true)]
    pub vertical: Option<Vertical>,
    /// Frame rate (frames per second); t = frame / fps.
    #[arg(long)]
    pub fps: Option<f64>,
    /// Samples with a likelihood below this are masked (default 0.6).
    #[arg(long)]
    pub likelihood_cutoff: Option<f64>,
    /// Body part whose vertical coordinate is the rest plane in each frame.
    #[arg(long)]
    pub dlc_reference: Option<String>,
    /// Fixed image coordinate of the rest plane (px).
    #[arg(long, alias = "dlc-zero-px", allow_hyphen_values = true)]
    pub zero_px: Option<f64>,
    /// Individual to read from a multi-animal (4 header rows) file.
    #[arg(long)]
    pub dlc_individual: Option<String>,
}

impl DlcArgs {
    fn given(&self) -> bool {
        self.dlc_config.is_some()
            || !self.dlc_map.is_empty()
            || self.px_per_mm.is_some()
            || self.vertical.is_some()
            || self.fps.is_some()
            || self.likelihood_cutoff.is_some()
            || self.dlc_reference.is_some()
            || self.zero_px.is_some()
            || self.dlc_individual.is_some()
    }

    /// The merged DeepLabCut config, when any option was given.
    pub fn config(&self) -> anyhow::Result<Option<DlcConfig>> {
        if !self.given() {
            return Ok(None);
        }
        let base = match &self.dlc_config {
            Some(p) => DlcConfig::read(p)?,
            None => DlcConfig::default(),
        };
        let mut stations = BTreeMap::new();
        for item in &self.dlc_map {
            let (part, c) = item
                .split_once('=')
                .with_context(|| format!("--dlc-map `{item}`: write bodypart=station"))?;
            let c: f64 = c
                .trim()
                .parse()
                .with_context(|| format!("--dlc-map `{item}`: `{c}` is not a number"))?;
            stations.insert(part.trim().to_string(), c);
        }
        Ok(Some(base.overridden_by(DlcConfig {
            fps: self.fps,
            px_per_mm: self.px_per_mm,
            vertical: self.vertical,
            likelihood_cutoff: self.likelihood_cutoff,
            reference: self.dlc_reference.clone(),
            zero_px: self.zero_px,
            individual: self.dlc_individual.clone(),
            stations,
        })))
    }
}

/// Reads `path` as a track, DeepLabCut options from `dlc`; prints warnings.
pub fn load_track(path: &std::path::Path, dlc: &DlcArgs) -> anyhow::Result<Track> {
    let opts = match dlc.config()? {
        Some(c) => Some(c.resolve()?),
        None => None,
    };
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
    dlc: DlcArgs,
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
