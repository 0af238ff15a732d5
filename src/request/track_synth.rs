//! `track synth`: a synthetic fin-edge track of one gait on one skeleton
//! ([`crate::synth::track`]), as tidy CSV or in DeepLabCut's layout.

use super::{Answer, Fin, GaitSpec, Outcome, Place, Request, Unknown};
use crate::error::{Error, Result};
use crate::io::write_atomic;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::skeleton::Skeleton;
use crate::solvers::progress::OnProgress;
use crate::synth::track::{synth_track, DlcSynth, SynthTrack, TrackSynth, DEFAULT_STATIONS};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Gait period (s) unless given.
pub(crate) const PERIOD_S: f64 = 1.0;
/// Frames in the track unless given.
pub(crate) const FRAMES: usize = 100;
/// Cycles the track spans unless given.
pub(crate) const CYCLES: f64 = 1.0;
/// Seed of the noise unless given.
pub(crate) const SEED: u64 = 1;
/// DeepLabCut layout: image scale (px per mm) unless given.
pub(crate) const PX_PER_MM: f64 = 2.0;
/// DeepLabCut layout: image y of the rest plane (px) unless given.
pub(crate) const ZERO_PX: f64 = 400.0;

/// Why a DeepLabCut track cannot be made without its sidecar.
const NEEDS_SIDECAR: &str = "--format dlc needs --dlc-config-out FILE";

/// The layout of the track file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// `t,station,z` rows.
    #[default]
    Tidy,
    /// DeepLabCut layout (3 header rows), with its sidecar TOML.
    Dlc,
}

/// Write a synthetic track of one gait (tidy CSV, or DeepLabCut layout).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct TrackSynthRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// The gait.
    #[command(flatten)]
    #[serde(flatten)]
    pub gait: GaitSpec,
    /// Gait period (s).
    #[arg(long, default_value_t = PERIOD_S)]
    pub period: f64,
    /// Chord stations (fractions in [0, 1]); default the midpoints of six
    /// equal chord bins, 0.0833,0.25,0.4167,0.5833,0.75,0.9167.
    #[arg(long, value_delimiter = ',')]
    pub stations: Option<Vec<f64>>,
    /// Frames in the whole track; frame k is at t = k / fps with
    /// fps = frames / (cycles * period).
    #[arg(long, default_value_t = FRAMES)]
    pub frames: usize,
    /// Cycles the track spans.
    #[arg(long, default_value_t = CYCLES)]
    pub cycles: f64,
    /// Gaussian noise SD as a fraction of the clean peak-to-peak displacement.
    #[arg(long, default_value_t)]
    pub noise: f64,
    /// Seed of the noise (SplitMix64 + Box-Muller): the same seed remakes
    /// the same file byte for byte.
    #[arg(long, default_value_t = SEED)]
    pub seed: u64,
    /// Output layout.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
    /// DeepLabCut layout: image scale (px per mm).
    #[arg(long, default_value_t = PX_PER_MM)]
    pub px_per_mm: f64,
    /// DeepLabCut layout: image y of the rest plane (px).
    #[arg(long, default_value_t = ZERO_PX)]
    pub zero_px: f64,
    /// DeepLabCut layout: fraction of samples given a low likelihood and a
    /// wrong position (what the likelihood cutoff must remove).
    #[arg(long, default_value_t)]
    pub dropout: f64,
    /// DeepLabCut layout: where to write the sidecar TOML that reads it back.
    #[arg(long, required_if_eq("format", "dlc"))]
    pub dlc_config_out: Option<PathBuf>,
    /// The track file to write; standard output when absent.
    #[arg(long, alias = "out", value_name = "FILE")]
    pub out_file: Option<PathBuf>,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for TrackSynthRequest {
    fn default() -> Self {
        TrackSynthRequest {
            fin: Fin::default(),
            gait: GaitSpec::default(),
            period: PERIOD_S,
            stations: None,
            frames: FRAMES,
            cycles: CYCLES,
            noise: 0.0,
            seed: SEED,
            format: Format::default(),
            px_per_mm: PX_PER_MM,
            zero_px: ZERO_PX,
            dropout: 0.0,
            dlc_config_out: None,
            out_file: None,
            unknown: Unknown::default(),
        }
    }
}

/// What `track synth --json` prints: where the track went, its stations
/// and frames, and the noise it carries.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackSynthAnswer {
    /// The track file written (none: the track is `track_csv`).
    pub out_file: Option<PathBuf>,
    /// The DeepLabCut sidecar written, for the DeepLabCut layout.
    pub dlc_config_out: Option<PathBuf>,
    /// The gait (degrees, cycles).
    pub gait: GaitDeg,
    /// Chord stations.
    pub stations: Vec<f64>,
    /// Frames.
    pub frames: usize,
    /// Frame rate (1/s).
    pub fps: f64,
    /// Noise SD (mm).
    pub noise_sd_mm: f64,
    /// The track file's text, when no file is named (the command prints
    /// it on stdout).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_csv: Option<String>,
}

/// The track itself when no file is named, else nothing (the summary is
/// the `wrote` line).
impl Answer for TrackSynthAnswer {
    fn human(&self) -> String {
        let text = self.track_csv.as_deref().unwrap_or_default();
        text.strip_suffix('\n').unwrap_or(text).to_string()
    }
}

/// The resolved inputs of one run, as its header and command name them.
struct Made<'a> {
    request: &'a TrackSynthRequest,
    skeleton: PathBuf,
    gait: GaitDeg,
    stations: Vec<f64>,
    out_file: Option<PathBuf>,
    dlc_config_out: Option<PathBuf>,
}

impl TrackSynthRequest {
    /// The DeepLabCut layout of the track (its likelihood stream seeded
    /// one past the noise's).
    fn dlc_synth(&self) -> DlcSynth {
        DlcSynth {
            px_per_mm: self.px_per_mm,
            zero_px: self.zero_px,
            dropout: self.dropout,
            seed: self.seed.wrapping_add(1),
        }
    }
}

impl Request for TrackSynthRequest {
    const KIND: &'static str = "track_synth";
    type Answer = TrackSynthAnswer;

    fn validate(&self) -> Result<()> {
        self.gait.validate()?;
        self.dlc_synth().validate()?;
        if self.format == Format::Dlc && self.dlc_config_out.is_none() {
            return Err(Error::setting("dlc_config_out", NEEDS_SIDECAR));
        }
        Ok(())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<TrackSynthAnswer>> {
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let gait = self.gait.load(at)?.gait;
        let made = Made {
            request: self,
            skeleton: at.resolve(self.fin.file()),
            gait,
            stations: self
                .stations
                .clone()
                .unwrap_or_else(|| DEFAULT_STATIONS.to_vec()),
            out_file: self.out_file.as_deref().map(|p| at.resolve(p)),
            dlc_config_out: self.dlc_config_out.as_deref().map(|p| at.resolve(p)),
        };
        let p = TrackSynth {
            gait: Gait::from(gait),
            period_s: self.period,
            stations: made.stations.clone(),
            frames: self.frames,
            cycles: self.cycles,
            noise: self.noise,
            seed: self.seed,
        };
        let track = synth_track(&skel, &p)?;
        let command = made.command();
        let mut header = made.header(&skel, &track);
        let text = match self.format {
            Format::Tidy => {
                header.push(format!("Remake byte for byte with: {command}"));
                crate::io::track::tidy_csv(&track, &header)
            }
            Format::Dlc => made.dlc(&skel, &track, header, &command)?,
        };
        let track_csv = match &made.out_file {
            Some(o) => {
                write_atomic(o, text.as_bytes())?;
                notes.push(format!(
                    "wrote {}: {} stations x {} frames, noise SD {:.4} mm",
                    o.display(),
                    made.stations.len(),
                    self.frames,
                    track.noise_sd_mm
                ));
                None
            }
            None => Some(text),
        };
        let answer = TrackSynthAnswer {
            out_file: made.out_file,
            dlc_config_out: made.dlc_config_out,
            gait,
            stations: made.stations,
            frames: self.frames,
            fps: track.fps,
            noise_sd_mm: track.noise_sd_mm,
            track_csv,
        };
        Ok(Outcome { answer, notes })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        use super::keys::piece;
        piece::<Fin>(text)?;
        piece::<GaitSpec>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}

fn list(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

impl Made<'_> {
    /// The command that remakes the synthetic track byte for byte.
    fn command(&self) -> String {
        let a = self.request;
        let g = &self.gait;
        let mut command = format!(
            "raygait track synth --skeleton {} --theta-max {} --nc {} --ns {} --delta {} --phase {} --period {} --stations {} --frames {} --cycles {} --noise {} --seed {}",
            self.skeleton.display(),
            g.theta_max_deg,
            g.nc,
            g.ns,
            g.delta_deg,
            g.phase,
            a.period,
            list(&self.stations),
            a.frames,
            a.cycles,
            a.noise,
            a.seed
        );
        if let Some(z) = a.fin.max_rest_z {
            command.push_str(&format!(" --max-rest-z {z}"));
        }
        if a.format == Format::Dlc {
            command.push_str(&format!(
                " --format dlc --px-per-mm {} --zero-px {} --dropout {}",
                a.px_per_mm, a.zero_px, a.dropout
            ));
            if let Some(c) = &self.dlc_config_out {
                command.push_str(&format!(" --dlc-config-out {}", c.display()));
            }
        }
        if let Some(o) = &self.out_file {
            command.push_str(&format!(" --out-file {}", o.display()));
        }
        command
    }

    /// The header lines every synthetic track starts with: what made it,
    /// from which skeleton and gait, and its noise.
    fn header(&self, skel: &Skeleton, track: &SynthTrack) -> Vec<String> {
        let a = self.request;
        let g = &self.gait;
        vec![
            "SYNTHETIC fin-edge track: made by raygait from the kinematic model of Russo et al. (2015), not from video.".to_string(),
            format!(
                "skeleton {} (R = {}, S = {}, chord {:.1} mm); gait theta_max {} deg, Nc {}, Ns {}, delta {} deg, phase {} cycles; period {} s",
                self.skeleton.display(),
                skel.radials(),
                skel.max_segments(),
                skel.chord(),
                g.theta_max_deg,
                g.nc,
                g.ns,
                g.delta_deg,
                g.phase,
                a.period
            ),
            format!(
                "{} frames over {} cycle(s) ({} fps); stations {}",
                a.frames,
                a.cycles,
                track.fps,
                list(&self.stations)
            ),
            format!(
                "noise: Gaussian, SD = {} x the clean peak-to-peak displacement = {:.4} mm; seed {} (SplitMix64 + Box-Muller, --seed)",
                a.noise, track.noise_sd_mm, a.seed
            ),
        ]
    }

    /// The track in DeepLabCut's layout; writes its sidecar of DeepLabCut
    /// options to `dlc_config_out`.
    fn dlc(
        &self,
        skel: &Skeleton,
        track: &SynthTrack,
        mut header: Vec<String>,
        command: &str,
    ) -> Result<String> {
        let a = self.request;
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
        let d = a.dlc_synth();
        let (csv, config) = crate::io::track::dlc_csv(track, &header, skel.chord(), &d);
        let side = self
            .dlc_config_out
            .as_deref()
            .ok_or_else(|| Error::setting("dlc_config_out", NEEDS_SIDECAR))?;
        let name = self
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
}
