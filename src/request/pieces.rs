//! The pieces several requests share, each one type: the fin, the limits,
//! the gait, the flow and the report folder. A piece is flattened into
//! every request that takes it, in clap and in serde alike, so its flags,
//! keys, defaults and help are written here once.

use super::Place;
use crate::analysis::hydro::{FlowConditions, SEA_WATER_DENSITY};
use crate::error::{Error, Result};
use crate::io::gait::{read_gait, GaitFile};
use crate::io::skeleton::read_skeleton;
use crate::model::gait::GaitDeg;
use crate::model::regions::{Limits, RegionSet};
use crate::model::skeleton::{Skeleton, SkeletonOptions};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The fin: a skeleton joint table and how to read it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct Fin {
    /// Joint table CSV (`radial,joint,x,y,z`, mm).
    #[arg(long, required = true)]
    pub skeleton: Option<PathBuf>,
    /// Largest |rest z| (mm) flattened with a warning; larger is refused.
    /// Default: 1% of the chord.
    #[arg(long, allow_hyphen_values = true)]
    pub max_rest_z: Option<f64>,
    /// Radials that cross each other in the rest pose are a warning, not an
    /// error.
    #[arg(long)]
    pub allow_crossing_radials: bool,
}

impl Fin {
    /// The reading options.
    pub fn options(&self) -> SkeletonOptions {
        SkeletonOptions {
            max_rest_z: self.max_rest_z,
            allow_crossing: self.allow_crossing_radials,
        }
    }

    /// Reads the skeleton; its warnings come back as `warning: ...` lines.
    pub fn load(&self, at: &Place) -> Result<(Skeleton, Vec<String>)> {
        let path = self.skeleton.as_deref().ok_or_else(|| {
            Error::setting("skeleton", "name the skeleton's joint table (a CSV file)")
        })?;
        let (skel, warnings) = read_skeleton(&at.input("skeleton", path)?, self.options())?;
        Ok((
            skel,
            warnings.iter().map(|w| format!("warning: {w}")).collect(),
        ))
    }

    /// The skeleton file named (empty when none is: clap requires one on
    /// the command line).
    pub fn file(&self) -> &Path {
        self.skeleton.as_deref().unwrap_or(Path::new(""))
    }

    /// The skeleton file's stem, for titles (`fin` when none is named).
    pub fn name(&self) -> String {
        self.skeleton
            .as_deref()
            .and_then(Path::file_stem)
            .map_or_else(|| "fin".into(), |s| s.to_string_lossy().into_owned())
    }
}

/// The strain limits: a region file and the level k.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct LimitsSpec {
    /// Region file of failure-strain limits (adds the feasibility verdict;
    /// a fit or a search stays within them).
    #[arg(long)]
    pub regions: Option<PathBuf>,
    /// Level k: a link is within its limit when its peak strain is at most
    /// mean - k*SD of its region.
    #[arg(
        long,
        default_value_t,
        allow_hyphen_values = true,
        requires = "regions"
    )]
    pub level: f64,
}

impl LimitsSpec {
    /// Refuses a non-finite level.
    pub fn validate(&self) -> Result<()> {
        finite("level", self.level)
    }

    /// The region set, when a region file is named.
    pub fn regions(&self, at: &Place) -> Result<Option<RegionSet>> {
        self.regions
            .as_deref()
            .map(|p| RegionSet::read(&at.input("regions", p)?))
            .transpose()
    }

    /// The limits of `set` on `skel` at this level.
    pub fn limits(&self, skel: &Skeleton, set: &RegionSet) -> Result<Limits> {
        Limits::new(skel, set, self.level)
    }
}

/// The gait of a request: a gait file, an inline gait table (problem
/// files), or the four inputs and the phase.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct GaitSpec {
    /// Gait file: a `raygait fit --json` output, or JSON/TOML with
    /// `theta_max_deg`, `nc`, `ns`, `delta_deg` and optionally `phase`
    /// (`theta_max` and `delta` are equal aliases), at the top level or
    /// under `fit` or `gait`. Instead of the gait flags.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["theta_max", "nc", "ns", "delta", "phase"])]
    pub gait: Option<GaitRef>,
    /// Amplitude of oscillation theta_max (degrees).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "gait", requires_all = ["nc", "ns", "delta"])]
    #[serde(alias = "theta_max_deg")]
    pub theta_max: Option<f64>,
    /// Chord-wise travelling wave number Nc.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "gait", requires_all = ["theta_max", "ns", "delta"])]
    pub nc: Option<f64>,
    /// Span-wise travelling wave number Ns.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "gait", requires_all = ["theta_max", "nc", "delta"])]
    pub ns: Option<f64>,
    /// Asymmetric shift delta (degrees).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "gait", requires_all = ["theta_max", "nc", "ns"])]
    #[serde(alias = "delta_deg")]
    pub delta: Option<f64>,
    /// Phase offset (cycles; for a track, at t = 0) [default: 0].
    #[arg(long, allow_hyphen_values = true)]
    pub phase: Option<f64>,
}

/// A gait given by reference: a file, or (in a problem file) a table.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum GaitRef {
    /// A gait file (see [`crate::io::gait`]).
    File(PathBuf),
    /// The gait itself (degrees, cycles).
    Inline(GaitDeg),
}

/// A path is a file; a table is the gait itself, read with
/// [`GaitDeg`]'s own rules (so a missing key is named).
impl<'de> Deserialize<'de> for GaitRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = GaitRef;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a gait file's path, or a gait table (theta_max_deg, nc, ns, delta_deg, phase)",
                )
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<GaitRef, E> {
                Ok(GaitRef::File(PathBuf::from(v)))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> std::result::Result<GaitRef, A::Error> {
                GaitDeg::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(GaitRef::Inline)
            }
        }
        d.deserialize_any(V)
    }
}

impl std::str::FromStr for GaitRef {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Ok(GaitRef::File(PathBuf::from(s)))
    }
}

impl GaitSpec {
    /// The gait given as its inputs (degrees, cycles).
    pub fn inline(g: GaitDeg) -> GaitSpec {
        GaitSpec {
            gait: Some(GaitRef::Inline(g)),
            ..GaitSpec::default()
        }
    }

    fn flags(&self) -> [Option<f64>; 4] {
        [self.theta_max, self.nc, self.ns, self.delta]
    }

    /// Refuses a gait given twice, half given, not given, or not finite.
    pub fn validate(&self) -> Result<()> {
        let given = self.flags().iter().filter(|v| v.is_some()).count();
        match (&self.gait, given) {
            (Some(_), 0) if self.phase.is_none() => {}
            (Some(_), _) => {
                return Err(Error::setting(
                    "gait",
                    "give the gait once: a gait file (or table), or theta_max, nc, ns and delta",
                ))
            }
            (None, 4) => {}
            (None, _) => {
                return Err(Error::setting(
                    "gait",
                    "give the gait: --gait FILE, or --theta-max, --nc, --ns and --delta (degrees)",
                ))
            }
        }
        match &self.gait {
            Some(GaitRef::Inline(g)) => g.validate(),
            Some(GaitRef::File(_)) => Ok(()),
            None => self.flags_gait().validate(),
        }
    }

    /// The gait of the four flags and `phase` (absent ones 0).
    fn flags_gait(&self) -> GaitDeg {
        let [theta_max_deg, nc, ns, delta_deg] = self.flags().map(|v| v.unwrap_or(0.0));
        GaitDeg {
            theta_max_deg,
            nc,
            ns,
            delta_deg,
            phase: self.phase.unwrap_or(0.0),
        }
    }

    /// The gait, and its covariance when a gait file carries one (the
    /// gait in memory at `at`, a fit's, when there is one).
    pub fn load(&self, at: &Place) -> Result<GaitFile> {
        if let Some(held) = at.gait() {
            return Ok(held.clone());
        }
        match &self.gait {
            Some(GaitRef::File(p)) => read_gait(&at.input("gait", p)?),
            Some(GaitRef::Inline(g)) => GaitFile::exact(*g),
            None => {
                self.validate()?;
                GaitFile::exact(self.flags_gait())
            }
        }
    }
}

/// The flow a gait swims in. Speed and frequency come together or not at
/// all; the density defaults to sea water's.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct FlowSpec {
    /// Swimming speed U (m/s).
    #[arg(long, requires = "frequency")]
    pub speed: Option<f64>,
    /// Fin-beat frequency f (Hz).
    #[arg(long, requires = "speed")]
    pub frequency: Option<f64>,
    /// Fluid density (kg/m^3) [default: sea water, 1025].
    #[arg(long, requires = "speed")]
    pub density: Option<f64>,
}

impl FlowSpec {
    /// The flow conditions when given (checked where they are used).
    pub fn flow(&self) -> Option<FlowConditions> {
        Some(FlowConditions {
            speed: self.speed?,
            frequency: self.frequency?,
            density: self.density.unwrap_or(SEA_WATER_DENSITY),
        })
    }

    /// The flow, which the question needs.
    pub fn required(&self) -> Result<FlowConditions> {
        let flow = self.flow().ok_or_else(|| {
            Error::setting(
                "speed",
                "give the flow: --speed U (m/s) and --frequency F (Hz)",
            )
        })?;
        flow.validate()?;
        Ok(flow)
    }
}

/// The report folder of a request and the title shown in its reports.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct Report {
    /// Free text shown first in the report.
    #[arg(long)]
    pub title: Option<String>,
    /// Write the answer's files into this folder (the JSON, tables and
    /// figures, as one set). In a problem file it defaults to
    /// `out/<problem name>`.
    #[arg(long = "out", value_name = "DIR")]
    #[serde(rename = "out", alias = "output_dir")]
    pub out: Option<PathBuf>,
}

impl Report {
    /// The title to show (control characters escaped): none when it is
    /// absent or empty.
    pub fn shown_title(&self) -> Option<String> {
        self.title
            .as_deref()
            .filter(|t| !t.is_empty())
            .map(crate::error::printable)
    }
}

/// An output that names its own file, or (`true` in a problem file) goes
/// into the report folder under its usual name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PathOrFlag {
    /// Into the report folder.
    Flag(bool),
    /// This file.
    Path(PathBuf),
}

impl std::str::FromStr for PathOrFlag {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Ok(PathOrFlag::Path(PathBuf::from(s)))
    }
}

impl PathOrFlag {
    /// The file it names in `folder` under `name`, or its own path.
    pub fn target(
        opt: &Option<PathOrFlag>,
        at: &Place,
        folder: Option<&Path>,
        name: &str,
    ) -> Option<PathBuf> {
        match opt {
            Some(PathOrFlag::Path(p)) => Some(at.resolve(p)),
            Some(PathOrFlag::Flag(true)) => folder.map(|d| d.join(name)),
            _ => None,
        }
    }
}

/// The file of an `out_file` key, which the question needs: the `what`
/// it writes.
pub(crate) fn out_file(at: &Place, p: &Option<PathBuf>, what: &str) -> Result<PathBuf> {
    p.as_deref()
        .map(|p| at.resolve(p))
        .ok_or_else(|| Error::setting("out_file", format!("name the {what} to write")))
}

impl GaitSpec {
    /// This gait with each input it leaves out taken from `fallback` (a
    /// gait file or table is kept as it is, so a gait given twice is still
    /// refused).
    pub fn or(&self, fallback: GaitDeg) -> GaitSpec {
        if self.gait.is_some() {
            return self.clone();
        }
        GaitSpec {
            gait: None,
            theta_max: self.theta_max.or(Some(fallback.theta_max_deg)),
            nc: self.nc.or(Some(fallback.nc)),
            ns: self.ns.or(Some(fallback.ns)),
            delta: self.delta.or(Some(fallback.delta_deg)),
            phase: self.phase.or(Some(fallback.phase)),
        }
    }
}

/// Parses `u,v`: two finite numbers (a pivot).
pub fn parse_pair(s: &str) -> std::result::Result<[f64; 2], String> {
    let bad = || format!("`{s}`: expected two numbers u,v, e.g. 0.14,0.5");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    if a.is_finite() && b.is_finite() {
        Ok([a, b])
    } else {
        Err(bad())
    }
}

/// Refuses a non-finite `value` of setting `item`.
pub(crate) fn finite(item: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::setting(
            item,
            format!("{value} is not a finite number"),
        ))
    }
}

/// How to read a DeepLabCut track: a sidecar TOML, flags, or both (the
/// flags win).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct DlcSpec {
    /// Sidecar TOML with the DeepLabCut options (keys: fps, px_per_mm,
    /// vertical, likelihood_cutoff, reference, zero_px, individual,
    /// `[stations]` bodypart = station).
    #[arg(long)]
    #[serde(alias = "dlc")]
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
    pub vertical: Option<crate::model::track::Vertical>,
    /// Frame rate (frames per second); t = frame / fps.
    #[arg(long)]
    pub fps: Option<f64>,
    /// Samples with a likelihood below this are masked (DeepLabCut: default
    /// 0.6; a tidy track with a likelihood column: none masked unless given).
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

impl DlcSpec {
    /// Reads the track at `path` (resolved at `at`) with these options: a
    /// DeepLabCut file with its options (every missing one named at once,
    /// [`crate::io::track::read_track_with`]), or a tidy one, whose
    /// likelihood column a lone `likelihood_cutoff` applies to.
    pub fn read(&self, at: &Place, path: &Path) -> Result<crate::model::track::Track> {
        match self.tidy_cutoff() {
            Some(cutoff) => crate::io::track::read_track(path, None)?.with_cutoff(cutoff),
            None => crate::io::track::read_track_with(path, self.merged(at)?.as_ref()),
        }
    }

    /// The cutoff alone, when it is the only option given (a tidy track's).
    fn tidy_cutoff(&self) -> Option<f64> {
        let alone = DlcSpec {
            likelihood_cutoff: self.likelihood_cutoff,
            ..DlcSpec::default()
        };
        self.likelihood_cutoff.filter(|_| *self == alone)
    }

    /// The merged, resolved DeepLabCut options, when any was given (a
    /// lone likelihood cutoff is a tidy track's, see [`DlcSpec::read`]).
    pub fn resolve(&self, at: &Place) -> Result<Option<crate::model::track::DlcOptions>> {
        self.merged(at)?.map(|c| c.resolve()).transpose()
    }

    /// The sidecar's options overridden by the flags, unchecked (see
    /// [`crate::io::track::read_track_with`]), when any was given.
    pub fn merged(&self, at: &Place) -> Result<Option<crate::model::track::DlcConfig>> {
        use crate::model::track::DlcConfig;
        if *self == DlcSpec::default() || self.tidy_cutoff().is_some() {
            return Ok(None);
        }
        let base = match &self.dlc_config {
            Some(p) => DlcConfig::read(&at.input("dlc_config", p)?)?,
            None => DlcConfig::default(),
        };
        let mut stations = std::collections::BTreeMap::new();
        for item in &self.dlc_map {
            let (part, c) = item.split_once('=').ok_or_else(|| {
                Error::setting("dlc_map", format!("`{item}`: write bodypart=station"))
            })?;
            let c: f64 = c.trim().parse().map_err(|_| {
                Error::setting("dlc_map", format!("`{item}`: `{c}` is not a number"))
            })?;
            stations.insert(part.trim().to_string(), c);
        }
        let merged = base.overridden_by(DlcConfig {
            fps: self.fps,
            px_per_mm: self.px_per_mm,
            vertical: self.vertical,
            likelihood_cutoff: self.likelihood_cutoff,
            reference: self.dlc_reference.clone(),
            zero_px: self.zero_px,
            individual: self.dlc_individual.clone(),
            stations,
        });
        Ok(Some(merged))
    }
}
