//! `skeleton synth`: a synthetic skeleton generated from a species preset
//! and written as a joint table ([`crate::synth::skeleton`]).

use super::pieces::out_file;
use super::{Answer, Outcome, Place, Request, Unknown};
use crate::error::{Error, Result};
use crate::io::write_atomic;
use crate::solvers::progress::OnProgress;
use crate::synth::skeleton::{self as synth, Planform, SynthParams};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The presets `--preset` takes.
pub(crate) const PRESETS: [&str; 4] = [
    "cownose",
    "atlantic",
    "reconstructed_cownose",
    "reconstructed_atlantic",
];

/// Generate a synthetic skeleton (see `data/skeletons/*.csv` headers).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct SkeletonSynthRequest {
    /// Start from a species preset, the first-wave skeleton (`cownose`,
    /// `atlantic`) or the shipped reconstructed one
    /// (`reconstructed_cownose`, `reconstructed_atlantic`); other flags
    /// override its values.
    #[arg(long, required = true, value_parser = PRESETS)]
    pub preset: Option<String>,
    /// Planform shape.
    #[arg(long)]
    pub planform: Option<Planform>,
    /// Span, midline to tip (mm).
    #[arg(long)]
    pub span: Option<f64>,
    /// Chord (mm).
    #[arg(long)]
    pub chord: Option<f64>,
    /// Fin root x (mm).
    #[arg(long)]
    pub root_x: Option<f64>,
    /// Chord fraction of the tip (rhomboid).
    #[arg(long)]
    pub tip_v: Option<f64>,
    /// Number of radials R.
    #[arg(long)]
    pub radials: Option<usize>,
    /// Joint-line spacing (mm).
    #[arg(long)]
    pub segment_length: Option<f64>,
    /// Joint-line angle alpha (degrees).
    #[arg(long, allow_hyphen_values = true)]
    pub irjp_alpha: Option<f64>,
    /// Joint-line convergence gamma.
    #[arg(long, allow_hyphen_values = true)]
    pub irjp_gamma: Option<f64>,
    /// Chord fraction of the joint-line pivot.
    #[arg(long)]
    pub irjp_pivot_v: Option<f64>,
    /// The joint table CSV to write.
    #[arg(long, alias = "out", value_name = "FILE", required = true)]
    pub out_file: Option<PathBuf>,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

/// What `skeleton synth --json` prints: the skeleton written, its size,
/// and every generator parameter it was made with.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SkeletonSynthAnswer {
    /// The joint table written.
    pub out_file: PathBuf,
    /// Radials R.
    pub radials: usize,
    /// Segments S of the longest radial.
    pub max_segments: usize,
    /// Cross-brace links.
    pub links: usize,
    /// Chord (mm).
    pub chord_mm: f64,
    /// Span, midline to tip (mm).
    pub span_mm: f64,
    /// The generator's parameters: the preset's, with the overrides.
    pub params: SynthParams,
}

/// The command prints nothing on stdout: its summary is the `wrote` line.
impl Answer for SkeletonSynthAnswer {
    fn human(&self) -> String {
        String::new()
    }
}

impl SkeletonSynthRequest {
    /// The preset's parameters with the overrides, and the command that
    /// remakes the skeleton (its `--out-file` appended by the caller).
    pub(crate) fn params(&self) -> Result<(SynthParams, String)> {
        let name = self.preset.as_deref().ok_or_else(|| {
            Error::setting("preset", format!("name a preset: {}", PRESETS.join(", ")))
        })?;
        let mut p = SynthParams::preset(name)
            .ok_or_else(|| Error::setting("preset", format!("`{name}` is not a preset")))?;
        let mut command = format!("raygait skeleton synth --preset {name}");
        macro_rules! set {
            ($field:ident, $flag:literal) => {
                if let Some(v) = self.$field {
                    p.$field = v;
                    command.push_str(&format!(concat!(" --", $flag, " {}"), v));
                }
            };
        }
        if let Some(v) = self.planform {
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
        if let Some(v) = self.irjp_alpha {
            p.irjp_alpha_deg = v;
            command.push_str(&format!(" --irjp-alpha {v}"));
        }
        set!(irjp_gamma, "irjp-gamma");
        set!(irjp_pivot_v, "irjp-pivot-v");
        Ok((p, command))
    }
}

impl Request for SkeletonSynthRequest {
    const KIND: &'static str = "skeleton_synth";
    type Answer = SkeletonSynthAnswer;

    fn validate(&self) -> Result<()> {
        self.params()?;
        out_file(&Place::cwd(), &self.out_file, "joint table CSV").map(|_| ())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<SkeletonSynthAnswer>> {
        let (p, mut command) = self.params()?;
        let target = out_file(at, &self.out_file, "joint table CSV")?;
        let name = target
            .file_stem()
            .map_or_else(|| "skeleton".into(), |s| s.to_string_lossy().into_owned());
        command.push_str(&format!(" --out-file {}", target.display()));
        let skel = synth::generate(&p)?;
        let text = crate::io::skeleton::skeleton_csv(&skel, &synth::header(&p, &name, &command));
        write_atomic(&target, text.as_bytes())?;
        let answer = SkeletonSynthAnswer {
            out_file: target,
            radials: skel.radials(),
            max_segments: skel.max_segments(),
            links: skel.links().len(),
            chord_mm: skel.chord(),
            span_mm: skel.span(),
            params: p,
        };
        let notes = vec![format!(
            "wrote {}: R = {}, S = {}, {} links, chord {:.1} mm, span {:.1} mm",
            answer.out_file.display(),
            answer.radials,
            answer.max_segments,
            answer.links,
            answer.chord_mm,
            answer.span_mm
        )];
        Ok(Outcome { answer, notes })
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
