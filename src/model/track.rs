//! Fin-edge tracks: vertical displacement of the fin margin at chord
//! stations over time, as video gives it.
//!
//! Russo et al. (2015, section 3.1) measured "the edge displacement" of
//! swimming rays on "six vertical lines spaced evenly apart along the fin
//! chord", normalized by chord. A [`Track`] holds such data: for chord
//! stations c in [0, 1] (station c sits at rest y = y_min + c*C, as in
//! [`crate::model::kinematics::Stations`]) and sample times t (s), the margin's
//! vertical displacement z (mm, dorsal up, from the rest plane).
//!
//! This module holds the track, its one validation (`assemble`: rows of a
//! station in time order, masking; a station left with no usable sample is
//! an error that names it) and the DeepLabCut settings ([`DlcConfig`],
//! [`DlcOptions`]). The file layouts, tidy and DeepLabCut CSV, are read by
//! `crate::io::track`; synthetic tracks come from `crate::synth::track`.

use crate::error::{Error, InputError, Result};
use crate::model::limits::{check_range, TRACK_FPS, TRACK_PX_PER_MM};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The header a tidy track starts with.
pub(crate) const TIDY_HEADER: &str = "t,station,z";

/// One usable sample of a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Index into [`Track::times`].
    pub frame: usize,
    /// Index into [`Track::stations`].
    pub station: usize,
    /// Vertical displacement of the margin (mm, dorsal up).
    pub z_mm: f64,
    /// Tracking likelihood in [0, 1]; 1 when the file has none.
    pub likelihood: f64,
}

/// A validated track: every station has at least one usable sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Chord stations (fractions in [0, 1]), ascending.
    pub stations: Vec<f64>,
    /// Labels of the stations for messages (the station, or the body part).
    pub labels: Vec<String>,
    /// Distinct sample times (s), ascending.
    pub times: Vec<f64>,
    /// Usable samples, ordered by frame then station.
    pub samples: Vec<Sample>,
    /// Masked samples per station.
    pub masked: Vec<usize>,
    /// Whether the likelihoods came from the file.
    pub has_likelihood: bool,
    /// The file it was read from.
    pub source: PathBuf,
    /// Notes for the user (unused body parts, ...).
    pub warnings: Vec<String>,
}

impl Track {
    /// Time spanned (s): last minus first sample time.
    pub fn duration(&self) -> f64 {
        match (self.times.first(), self.times.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Time the frames cover (s): the duration plus one median frame
    /// interval, so N frames at a uniform rate cover N intervals.
    pub fn span(&self) -> f64 {
        let mut dt: Vec<f64> = self.times.windows(2).map(|w| w[1] - w[0]).collect();
        if dt.is_empty() {
            return 0.0;
        }
        dt.sort_by(f64::total_cmp);
        self.duration() + dt[dt.len() / 2]
    }

    /// Total masked samples.
    pub fn masked_total(&self) -> usize {
        self.masked.iter().sum()
    }

    /// Peak-to-peak displacement (mm) over all usable samples.
    pub fn peak_to_peak(&self) -> f64 {
        let (lo, hi) = self
            .samples
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s.z_mm), hi.max(s.z_mm))
            });
        hi - lo
    }

    /// The track with its samples of likelihood below `cutoff` masked: a
    /// tidy track's likelihood column, cut as a DeepLabCut file's is.
    /// Refused when the track has no likelihoods, or leaves a station
    /// without samples.
    pub fn with_cutoff(mut self, cutoff: f64) -> Result<Track> {
        check_range("likelihood_cutoff", cutoff, [0.0, 1.0], "")?;
        if !self.has_likelihood {
            return Err(Error::setting(
                "likelihood_cutoff",
                format!(
                    "{} has no likelihood column (`t,station,z,likelihood`): there is nothing to cut",
                    crate::error::shown_path(&self.source)
                ),
            ));
        }
        for s in self.samples.iter().filter(|s| s.likelihood < cutoff) {
            self.masked[s.station] += 1;
        }
        self.samples.retain(|s| s.likelihood >= cutoff);
        let usable = self.usable();
        if let Some(i) = usable.iter().position(|&n| n == 0) {
            return Err(Error::input(
                &self.source,
                None,
                InputError::NoUsableSamples {
                    station: self.labels[i].clone(),
                },
            ));
        }
        Ok(self)
    }

    /// Usable samples per station.
    pub fn usable(&self) -> Vec<usize> {
        let mut n = vec![0; self.stations.len()];
        for s in &self.samples {
            n[s.station] += 1;
        }
        n
    }
}

/// The largest |z| (mm) a track may hold: 100 m, far beyond any fin, and
/// small enough that the fit's sums of squares stay finite.
pub(crate) const MAX_Z_MM: f64 = 1e5;

/// A row as read, before validation.
pub(crate) struct Raw {
    pub(crate) t: f64,
    pub(crate) station: f64,
    pub(crate) z: Option<f64>,
    pub(crate) likelihood: f64,
    pub(crate) line: usize,
    pub(crate) label: String,
}

/// Validates rows and builds the track (see the module doc for the rules).
pub(crate) fn assemble(
    raw: Vec<Raw>,
    file: &Path,
    has_likelihood: bool,
    warnings: Vec<String>,
) -> Result<Track> {
    let mut stations: Vec<f64> = raw.iter().map(|r| r.station).collect();
    stations.sort_by(f64::total_cmp);
    stations.dedup();
    let index = |c: f64| stations.partition_point(|&s| s < c);
    let mut labels = vec![String::new(); stations.len()];
    let mut last: Vec<Option<(f64, usize)>> = vec![None; stations.len()];
    for r in &raw {
        let i = index(r.station);
        if labels[i].is_empty() {
            labels[i] = r.label.clone();
        }
        if let Some((prev, line)) = last[i] {
            if r.t == prev {
                return Err(Error::input(
                    file,
                    Some(r.line),
                    InputError::DuplicateSample {
                        station: r.station,
                        t: r.t,
                        first_line: line,
                    },
                ));
            }
            if r.t < prev {
                return Err(Error::input(
                    file,
                    Some(r.line),
                    InputError::TimeOrder {
                        station: r.station,
                        t: r.t,
                        previous: prev,
                        previous_line: line,
                    },
                ));
            }
        }
        last[i] = Some((r.t, r.line));
    }
    let mut times: Vec<f64> = raw.iter().map(|r| r.t).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut masked = vec![0; stations.len()];
    let mut samples = Vec::with_capacity(raw.len());
    for r in &raw {
        let station = index(r.station);
        if let Some(z) = r.z.filter(|z| !z.is_finite() || z.abs() > MAX_Z_MM) {
            return Err(Error::input(
                file,
                Some(r.line),
                InputError::OutOfRange {
                    item: "z".into(),
                    value: format!("{z} mm"),
                    reason: format!("a fin edge moves less than {MAX_Z_MM:e} mm from rest: check the units and the scale"),
                },
            ));
        }
        match r.z {
            Some(z_mm) => samples.push(Sample {
                frame: times.partition_point(|&t| t < r.t),
                station,
                z_mm,
                likelihood: r.likelihood,
            }),
            None => masked[station] += 1,
        }
    }
    let mut usable = vec![0; stations.len()];
    for s in &samples {
        usable[s.station] += 1;
    }
    if let Some(i) = usable.iter().position(|&n| n == 0) {
        return Err(Error::input(
            file,
            None,
            InputError::NoUsableSamples {
                station: labels[i].clone(),
            },
        ));
    }
    samples.sort_by_key(|s| (s.frame, s.station));
    Ok(Track {
        stations,
        labels,
        times,
        samples,
        masked,
        has_likelihood,
        source: file.to_path_buf(),
        warnings,
    })
}

/// The image axis that carries vertical displacement, and its sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Vertical {
    /// z up = +image y.
    Y,
    /// z up = -image y (image y points down; the default).
    #[default]
    NegY,
    /// z up = +image x.
    X,
    /// z up = -image x.
    NegX,
}

impl Vertical {
    /// (uses image y, sign of z).
    pub(crate) fn axis(self) -> (bool, f64) {
        match self {
            Vertical::Y => (true, 1.0),
            Vertical::NegY => (true, -1.0),
            Vertical::X => (false, 1.0),
            Vertical::NegX => (false, -1.0),
        }
    }
}

impl std::str::FromStr for Vertical {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "y" => Ok(Vertical::Y),
            "-y" => Ok(Vertical::NegY),
            "x" => Ok(Vertical::X),
            "-x" => Ok(Vertical::NegX),
            _ => Err(format!(
                "vertical axis `{s}`: use y, -y, x or -x (z up = the signed image axis)"
            )),
        }
    }
}

impl TryFrom<String> for Vertical {
    type Error = String;
    fn try_from(s: String) -> std::result::Result<Self, String> {
        s.parse()
    }
}

impl From<Vertical> for String {
    fn from(v: Vertical) -> String {
        v.to_string()
    }
}

impl std::fmt::Display for Vertical {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Vertical::Y => "y",
            Vertical::NegY => "-y",
            Vertical::X => "x",
            Vertical::NegX => "-x",
        })
    }
}

/// DeepLabCut reading options as given (sidecar TOML or command line);
/// [`DlcConfig::resolve`] checks them. Sidecar keys are these field names.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DlcConfig {
    /// Frame rate (frames per second).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fps: Option<f64>,
    /// Image scale (pixels per mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub px_per_mm: Option<f64>,
    /// Vertical axis and sign; default `-y`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical: Option<Vertical>,
    /// Samples with a likelihood below this are masked; default 0.6
    /// (DeepLabCut's own default p-cutoff).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub likelihood_cutoff: Option<f64>,
    /// Body part whose vertical coordinate is the rest plane in each frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    /// Fixed image coordinate of the rest plane (px), when no reference.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zero_px: Option<f64>,
    /// Individual to read in a 4-row (multi-animal) file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub individual: Option<String>,
    /// Body part -> chord station.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub stations: BTreeMap<String, f64>,
}

/// Checked DeepLabCut reading options.
#[derive(Debug, Clone, PartialEq)]
pub struct DlcOptions {
    /// Frame rate (1/s), > 0.
    pub fps: f64,
    /// Pixels per mm, > 0.
    pub px_per_mm: f64,
    /// Vertical axis and sign.
    pub vertical: Vertical,
    /// Likelihood cutoff in [0, 1].
    pub likelihood_cutoff: f64,
    /// Rest plane: a reference body part or a fixed coordinate (px).
    pub rest: RestPlane,
    /// Individual to read (4-row files).
    pub individual: Option<String>,
    /// Body part -> station, stations distinct, in [0, 1].
    pub stations: BTreeMap<String, f64>,
}

/// Where the rest plane lies in the image.
#[derive(Debug, Clone, PartialEq)]
pub enum RestPlane {
    /// The vertical coordinate of this body part, frame by frame.
    Reference(String),
    /// This image coordinate (px).
    Fixed(f64),
}

impl DlcConfig {
    /// `self` with every value `over` sets replacing its own; station maps
    /// are replaced whole.
    pub fn overridden_by(mut self, over: DlcConfig) -> DlcConfig {
        macro_rules! take {
            ($($f:ident),*) => {$(if over.$f.is_some() { self.$f = over.$f; })*};
        }
        take!(
            fps,
            px_per_mm,
            vertical,
            likelihood_cutoff,
            reference,
            zero_px,
            individual
        );
        if !over.stations.is_empty() {
            self.stations = over.stations;
        }
        self
    }

    /// The settings a DeepLabCut track needs that `self` lacks, by their
    /// sidecar keys (`reference` stands for the rest plane: `reference` or
    /// `zero_px`).
    pub fn missing(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        if self.fps.is_none() {
            out.push("fps");
        }
        if self.px_per_mm.is_none() {
            out.push("px_per_mm");
        }
        if self.reference.is_none() && self.zero_px.is_none() {
            out.push("reference");
        }
        if self.stations.is_empty() {
            out.push("stations");
        }
        out
    }

    /// One message naming every setting [`DlcConfig::missing`] lists, with
    /// a sidecar TOML to fill in and paste: the values given kept, the
    /// missing ones marked `FILL IN`, the stations one per body part of
    /// `parts` (the file's; placeholders when empty).
    pub fn missing_message(&self, parts: &[String]) -> String {
        let missing = self.missing();
        format!(
            "a DeepLabCut track needs {}: give them as flags (--fps, --px-per-mm, \
             --dlc-reference or --zero-px, --dlc-map), as the Python keywords of the \
             same names as the sidecar's keys, or in a sidecar TOML (--dlc-config FILE; \
             Python config=FILE); docs/guide-deeplabcut.md says how to measure each. \
             A sidecar to fill in:\n{}",
            missing.join(", "),
            self.template(parts).trim_end()
        )
    }

    /// The sidecar TOML of `self`, missing settings as marked placeholders.
    fn template(&self, parts: &[String]) -> String {
        const FILL: &str = "  # FILL IN";
        let mut t = String::new();
        let mut line = |key: &str, given: Option<String>, placeholder: &str, why: &str| match given
        {
            Some(v) => t.push_str(&format!("{key} = {v}\n")),
            None => t.push_str(&format!("{key} = {placeholder}{FILL}: {why}\n")),
        };
        line(
            "fps",
            self.fps.map(|v| format!("{v:?}")),
            "30.0",
            "the video's frame rate (frames per second)",
        );
        line(
            "px_per_mm",
            self.px_per_mm.map(|v| format!("{v:?}")),
            "1.0",
            "image scale, from two points a known distance apart",
        );
        match (&self.reference, self.zero_px) {
            (_, Some(z)) => line("zero_px", Some(format!("{z:?}")), "", ""),
            (r, None) => line(
                "reference",
                r.as_ref().map(|r| format!("{r:?}")),
                "\"BODYPART\"",
                "a tracked body part on the rest plane (the fin base), or write zero_px = PX",
            ),
        }
        if let Some(v) = self.vertical {
            line("vertical", Some(format!("\"{v}\"")), "", "");
        }
        line(
            "likelihood_cutoff",
            Some(format!("{:?}", self.likelihood_cutoff.unwrap_or(0.6))),
            "",
            "",
        );
        if let Some(i) = &self.individual {
            line("individual", Some(format!("{i:?}")), "", "");
        }
        if self.stations.is_empty() {
            t.push_str("\n[stations]  # FILL IN: body part = chord station, 0 at the leading edge, 1 at the trailing edge\n");
            let names: Vec<String> = if parts.is_empty() {
                (1..=3).map(|i| format!("BODYPART{i}")).collect()
            } else {
                parts.to_vec()
            };
            let n = names.len() as f64;
            for (i, part) in names.iter().enumerate() {
                t.push_str(&format!("{part:?} = {:.2}\n", (i as f64 + 0.5) / n));
            }
        } else {
            t.push_str("\n[stations]\n");
            for (part, c) in &self.stations {
                t.push_str(&format!("{part:?} = {c:?}\n"));
            }
        }
        t
    }

    /// Checks the options: everything needed is present and in range. All
    /// missing settings are named in one error ([`DlcConfig::missing_message`]).
    pub fn resolve(&self) -> Result<DlcOptions> {
        let missing = || Error::setting("dlc", self.missing_message(&[]));
        let (Some(fps), Some(px_per_mm)) = (self.fps, self.px_per_mm) else {
            return Err(missing());
        };
        if !self.missing().is_empty() {
            return Err(missing());
        }
        check_range("fps", fps, TRACK_FPS, "")?;
        check_range("px_per_mm", px_per_mm, TRACK_PX_PER_MM, "")?;
        let likelihood_cutoff = self.likelihood_cutoff.unwrap_or(0.6);
        if !(0.0..=1.0).contains(&likelihood_cutoff) {
            return Err(Error::setting(
                "likelihood_cutoff",
                format!("{likelihood_cutoff} is not in [0, 1]"),
            ));
        }
        let rest = match (&self.reference, self.zero_px) {
            (Some(r), None) => RestPlane::Reference(r.clone()),
            (None, Some(z)) if z.is_finite() => RestPlane::Fixed(z),
            (None, Some(z)) => return Err(Error::setting("zero_px", format!("{z} is not finite"))),
            (Some(_), Some(_)) => {
                return Err(Error::setting(
                    "reference/zero_px",
                    "give one rest plane: a reference body part or a fixed coordinate, not both",
                ))
            }
            (None, None) => return Err(missing()),
        };
        let mut seen: Vec<(f64, &str)> = Vec::new();
        for (part, &c) in &self.stations {
            if !(c.is_finite() && (0.0..=1.0).contains(&c)) {
                return Err(Error::setting(
                    "stations",
                    format!("body part `{part}`: station {c} is not a chord fraction in [0, 1]"),
                ));
            }
            if let Some((_, other)) = seen.iter().find(|(s, _)| *s == c) {
                return Err(Error::setting(
                    "stations",
                    format!("body parts `{other}` and `{part}` both map to station {c}"),
                ));
            }
            seen.push((c, part));
        }
        Ok(DlcOptions {
            fps,
            px_per_mm,
            vertical: self.vertical.unwrap_or_default(),
            likelihood_cutoff,
            rest,
            individual: self.individual.clone(),
            stations: self.stations.clone(),
        })
    }

    /// The config as sidecar TOML text, with `comments` as leading `#` lines.
    pub(crate) fn to_toml(&self, comments: &[String]) -> Result<String> {
        let body = toml::to_string(self).map_err(|e| Error::setting("dlc", e.to_string()))?;
        let mut out: String = comments.iter().map(|c| format!("# {c}\n")).collect();
        out.push_str(&body);
        Ok(out)
    }
}

/// The coordinate columns of each DeepLabCut body part, in file order.
pub(crate) const DLC_COORDS: [&str; 3] = ["x", "y", "likelihood"];
