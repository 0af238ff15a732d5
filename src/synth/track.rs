//! Synthetic fin-edge tracks from the model, for tests, demos and
//! identifiability checks.
//!
//! Noise is Gaussian with SD = `noise` times the clean track's peak-to-peak
//! displacement, drawn from the seeded stream of `crate::solvers::rng`
//! (SplitMix64 + Box-Muller), so a seed remakes a file byte for byte.

use crate::error::{Error, Result};
use crate::model::gait::Gait;
use crate::model::kinematics::{evaluate, EvalOptions, Stations, Workspace};
use crate::model::limits;
use crate::model::skeleton::Skeleton;
use crate::model::track::{DlcConfig, Sample, Track, Vertical};
use crate::solvers::rng::SplitMix64;
use std::path::Path;

/// Inputs of a synthetic track.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSynth {
    /// The gait (phase offset included).
    pub gait: Gait,
    /// Gait period (s), > 0.
    pub period_s: f64,
    /// Chord stations in [0, 1], distinct.
    pub stations: Vec<f64>,
    /// Frames in the whole track, >= 2.
    pub frames: usize,
    /// Cycles the track spans, > 0.
    pub cycles: f64,
    /// Noise SD as a fraction of the clean peak-to-peak displacement, >= 0.
    pub noise: f64,
    /// Seed of the noise stream.
    pub seed: u64,
}

/// The six default stations: the midpoints of six equal chord bins,
/// (2i - 1)/12, rounded to 4 decimals (the paper's "six vertical lines
/// spaced evenly apart along the fin chord").
pub const DEFAULT_STATIONS: [f64; 6] = [0.0833, 0.25, 0.4167, 0.5833, 0.75, 0.9167];

/// A synthetic track, frame-major.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthTrack {
    /// Chord stations.
    pub stations: Vec<f64>,
    /// Frame times t_k = k / fps (s).
    pub times: Vec<f64>,
    /// Frame rate (1/s): frames / (cycles * period).
    pub fps: f64,
    /// z (mm) of frame k, station i at `k * stations.len() + i`, noise added.
    pub z_mm: Vec<f64>,
    /// The same without noise.
    pub clean_mm: Vec<f64>,
    /// Noise SD (mm).
    pub noise_sd_mm: f64,
}

/// Makes a synthetic track of `p.gait` on `skel`.
pub fn synth_track(skel: &Skeleton, p: &TrackSynth) -> Result<SynthTrack> {
    limits::check_range("period", p.period_s, limits::TRACK_PERIOD_S, "s")?;
    if p.frames < 2 {
        return Err(Error::setting("frames", "need at least 2 frames"));
    }
    limits::check_count("frames", p.frames, limits::MAX_FRAMES)?;
    let per_frame = 2 + 3 * p.stations.len() as u128;
    limits::check_memory("frames", 8 * per_frame * p.frames as u128)?;
    limits::check_range("cycles", p.cycles, limits::TRACK_CYCLES, "")?;
    limits::check_range("noise", p.noise, limits::TRACK_NOISE, "")?;
    let mut sorted = p.stations.clone();
    sorted.sort_by(f64::total_cmp);
    if sorted.windows(2).any(|w| w[0] == w[1]) || sorted.is_empty() {
        return Err(Error::setting("stations", "need at least one, each once"));
    }
    let fps = p.frames as f64 / (p.cycles * p.period_s);
    let times: Vec<f64> = (0..p.frames).map(|k| k as f64 / fps).collect();
    let phases: Vec<f64> = times.iter().map(|t| t / p.period_s).collect();
    let stations = Stations::new(skel, &p.stations)?;
    let mut ws = Workspace::with_phases(skel, &phases, EvalOptions::default())?;
    evaluate(skel, &mut ws, &p.gait)?;
    let n = p.stations.len();
    let clean: Vec<f64> = (0..p.frames * n)
        .map(|j| stations.z(&ws, j / n, j % n))
        .collect();
    let (lo, hi) = clean
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &z| {
            (lo.min(z), hi.max(z))
        });
    let sd = p.noise * (hi - lo);
    let mut rng = SplitMix64(p.seed);
    let z_mm: Vec<f64> = clean.iter().map(|z| z + sd * rng.normal()).collect();
    if let Some(k) = z_mm.iter().position(|z| !z.is_finite()) {
        return Err(Error::setting(
            "noise",
            format!(
                "frame {} comes out non-finite: give a smaller noise",
                k / n + 1
            ),
        ));
    }
    Ok(SynthTrack {
        stations: p.stations.clone(),
        times,
        fps,
        z_mm,
        clean_mm: clean,
        noise_sd_mm: sd,
    })
}

/// How a synthetic track is laid out in DeepLabCut form.
#[derive(Debug, Clone, PartialEq)]
pub struct DlcSynth {
    /// Pixels per mm.
    pub px_per_mm: f64,
    /// Image y of the rest plane (px).
    pub zero_px: f64,
    /// Fraction of samples given a low likelihood and a wrong position.
    pub dropout: f64,
    /// Seed of the likelihood/dropout stream.
    pub seed: u64,
}

impl DlcSynth {
    /// Refuses a scale outside [`limits::TRACK_PX_PER_MM`], a rest-plane y
    /// beyond [`limits::TRACK_MAX_ZERO_PX`] and a dropout outside [0, 1],
    /// NaN included: values whose file the track reader would refuse.
    pub fn validate(&self) -> Result<()> {
        limits::check_range(
            "px_per_mm",
            self.px_per_mm,
            limits::TRACK_PX_PER_MM,
            "px/mm",
        )?;
        let z = limits::TRACK_MAX_ZERO_PX;
        limits::check_range("zero_px", self.zero_px, [-z, z], "px")?;
        limits::check_range("dropout", self.dropout, [0.0, 1.0], "")
    }
}

/// The scorer of a synthetic DeepLabCut track.
pub(crate) const DLC_SCORER: &str = "SYNTHETIC_raygait_track_synth";

/// A synthetic track in DeepLabCut's layout (image y down, z up = -y).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DlcTrack {
    /// Body parts, `edge1..edgeN` in station order.
    pub(crate) parts: Vec<String>,
    /// Per frame, per body part: image x, y (px) and likelihood.
    pub(crate) frames: Vec<Vec<[f64; 3]>>,
    /// The sidecar config that reads the track back.
    pub(crate) config: DlcConfig,
}

impl SynthTrack {
    /// The track in DeepLabCut's layout and the sidecar config that reads
    /// it back. Body parts are `edge1..edgeN` in station order; x is
    /// chord-wise (`chord_mm` long).
    pub(crate) fn to_dlc(&self, chord_mm: f64, d: &DlcSynth) -> DlcTrack {
        let n = self.stations.len();
        let parts: Vec<String> = (1..=n).map(|i| format!("edge{i}")).collect();
        let mut rng = SplitMix64(d.seed);
        let mut frames = Vec::with_capacity(self.times.len());
        for k in 0..self.times.len() {
            let mut frame = Vec::with_capacity(n);
            for (i, c) in self.stations.iter().enumerate() {
                let x = 50.0 + c * chord_mm * d.px_per_mm;
                let mut y = d.zero_px - self.z_mm[k * n + i] * d.px_per_mm;
                let mut p = 0.95 + 0.05 * rng.uniform();
                if rng.uniform() < d.dropout {
                    p = 0.01 + 0.29 * rng.uniform();
                    y += (rng.uniform() - 0.5) * 200.0;
                }
                frame.push([x, y, p]);
            }
            frames.push(frame);
        }
        let config = DlcConfig {
            fps: Some(self.fps),
            px_per_mm: Some(d.px_per_mm),
            vertical: Some(Vertical::NegY),
            likelihood_cutoff: Some(0.6),
            reference: None,
            zero_px: Some(d.zero_px),
            individual: None,
            stations: parts
                .iter()
                .cloned()
                .zip(self.stations.iter().copied())
                .collect(),
        };
        DlcTrack {
            parts,
            frames,
            config,
        }
    }

    /// The track in memory (no rounding), labelled `source`.
    pub fn to_track(&self, source: &Path) -> Track {
        let n = self.stations.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| self.stations[a].total_cmp(&self.stations[b]));
        let mut samples = Vec::with_capacity(self.z_mm.len());
        for k in 0..self.times.len() {
            for (si, &i) in order.iter().enumerate() {
                samples.push(Sample {
                    frame: k,
                    station: si,
                    z_mm: self.z_mm[k * n + i],
                    likelihood: 1.0,
                });
            }
        }
        Track {
            stations: order.iter().map(|&i| self.stations[i]).collect(),
            labels: order
                .iter()
                .map(|&i| self.stations[i].to_string())
                .collect(),
            times: self.times.clone(),
            samples,
            masked: vec![0; n],
            has_likelihood: false,
            source: source.to_path_buf(),
            warnings: Vec::new(),
        }
    }
}
