//! `irjp`: a skeleton's inter-radial joint pattern changed (the joint
//! lines rotated or spaced, joints slid along their radials;
//! [`crate::geometry::irjp`]) and the new skeleton written.

use super::pieces::out_file;
use super::{parse_pair, Answer, Fin, Outcome, Place, Request, Unknown};
use crate::error::Result;
use crate::geometry::irjp::{
    apply_pattern, default_pivot, length_change, slide_many, IrjpOptions, Pattern,
};
use crate::io::write_atomic;
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Change a skeleton's inter-radial joint pattern (rotate or space the
/// joint lines, slide joints) and write the new skeleton.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct IrjpRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// Rotate the joint lines by this angle (degrees; positive turns lines
    /// parallel to the body outward toward the tail).
    #[arg(long, default_value_t, allow_hyphen_values = true)]
    pub alpha: f64,
    /// Scale the spacing of the joint lines about the pivot by this factor.
    #[arg(long, default_value_t = Pattern::identity().spacing)]
    pub spacing: f64,
    /// Pivot as u,v (u = x/span, v = (y - y_min)/chord). Default: mean root
    /// x, mid-chord.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub pivot: Option<[f64; 2]>,
    /// Slide one joint along its radial: RADIAL:JOINT:MM (positive toward
    /// the margin). Repeatable; applied after --alpha/--spacing.
    #[arg(long, value_parser = parse_slide, allow_hyphen_values = true)]
    pub slide: Vec<(usize, usize, f64)>,
    /// Shortest segment allowed, as a fraction of the radial's median segment.
    #[arg(long, default_value_t = IrjpOptions::default().min_segment_fraction)]
    pub min_segment_fraction: f64,
    /// The joint table CSV to write.
    #[arg(long, alias = "out", value_name = "FILE", required = true)]
    pub out_file: Option<PathBuf>,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for IrjpRequest {
    fn default() -> Self {
        IrjpRequest {
            fin: Fin::default(),
            alpha: 0.0,
            spacing: Pattern::identity().spacing,
            pivot: None,
            slide: Vec::new(),
            min_segment_fraction: IrjpOptions::default().min_segment_fraction,
            out_file: None,
            unknown: Unknown::default(),
        }
    }
}

fn parse_slide(s: &str) -> std::result::Result<(usize, usize, f64), String> {
    let bad = || format!("`{s}`: expected RADIAL:JOINT:MM, e.g. 12:5:0.5");
    let mut it = s.split(':');
    let (r, j, d) = (it.next(), it.next(), it.next());
    if it.next().is_some() {
        return Err(bad());
    }
    let r: usize = r.ok_or_else(bad)?.trim().parse().map_err(|_| bad())?;
    let j: usize = j.ok_or_else(bad)?.trim().parse().map_err(|_| bad())?;
    let d: f64 = d.ok_or_else(bad)?.trim().parse().map_err(|_| bad())?;
    if !d.is_finite() {
        return Err(bad());
    }
    Ok((r, j, d))
}

/// What `irjp --json` prints: the skeleton written and how far the change
/// moved its joints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IrjpAnswer {
    /// The joint table written.
    pub out_file: PathBuf,
    /// Radials R.
    pub radials: usize,
    /// Segments S of the longest radial.
    pub max_segments: usize,
    /// Cross-brace links.
    pub links: usize,
    /// The pivot used, as u,v.
    pub pivot: [f64; 2],
    /// The largest joint move (mm).
    pub largest_move_mm: f64,
    /// Its radial.
    pub largest_move_radial: usize,
    /// Its joint.
    pub largest_move_joint: usize,
    /// The largest change of a radial's length (mm), which the change
    /// keeps at rounding size.
    pub largest_length_change_mm: f64,
    /// Its radial.
    pub largest_length_change_radial: usize,
}

impl IrjpAnswer {
    /// The summary that follows `wrote PATH: `.
    fn summary(&self) -> String {
        format!(
            "R = {}, S = {}, {} links; largest joint move {:.4} mm (radial {}, joint {}); largest radial length change {:.2e} mm (radial {})",
            self.radials,
            self.max_segments,
            self.links,
            self.largest_move_mm,
            self.largest_move_radial,
            self.largest_move_joint,
            self.largest_length_change_mm,
            self.largest_length_change_radial
        )
    }
}

/// The command prints nothing on stdout: its summary is the `wrote` line.
impl Answer for IrjpAnswer {
    fn human(&self) -> String {
        String::new()
    }
}

impl Request for IrjpRequest {
    const KIND: &'static str = "irjp";
    type Answer = IrjpAnswer;

    fn validate(&self) -> Result<()> {
        out_file(&Place::cwd(), &self.out_file, "joint table CSV").map(|_| ())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<IrjpAnswer>> {
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let src = at.resolve(self.fin.file());
        let target = out_file(at, &self.out_file, "joint table CSV")?;
        let opts = IrjpOptions {
            min_segment_fraction: self.min_segment_fraction,
        };
        let pivot = self.pivot.unwrap_or_else(|| default_pivot(&skel));
        let pattern = Pattern {
            alpha: self.alpha.to_radians(),
            spacing: self.spacing,
            pivot: Some(pivot),
        };
        let mut out = apply_pattern(&skel, &pattern, &opts, &src)?;
        if !self.slide.is_empty() {
            out = slide_many(&out, &self.slide, &opts, &src)?;
        }
        let mut moved = (0.0f64, 1, 0);
        for r in 1..=skel.radials() {
            for j in 0..=skel.segments(r) {
                let d = (out.rest_joint(r, j) - skel.rest_joint(r, j)).norm();
                if d > moved.0 {
                    moved = (d, r, j);
                }
            }
        }
        let (dl, dl_r) = length_change(&skel, &out);
        let mut header: Vec<String> = crate::io::read_text(&src)
            .map(|t| {
                t.lines()
                    .take_while(|l| l.starts_with('#'))
                    .map(|l| format!("source: {}", l.trim_start_matches('#').trim()))
                    .collect()
            })
            .unwrap_or_default();
        let mut command = format!(
            "raygait irjp --skeleton {} --alpha {} --spacing {} --pivot {},{}",
            src.display(),
            self.alpha,
            self.spacing,
            pivot[0],
            pivot[1]
        );
        for (r, j, d) in &self.slide {
            command.push_str(&format!(" --slide {r}:{j}:{d}"));
        }
        command.push_str(&format!(
            " --min-segment-fraction {} --out-file {}",
            self.min_segment_fraction,
            target.display()
        ));
        header.insert(
            0,
            format!(
                "IRJP changed from {}: joints moved along their radials (raygait irjp module)",
                src.display()
            ),
        );
        header.insert(1, format!("Remake with: {command}"));
        write_atomic(
            &target,
            crate::io::skeleton::skeleton_csv(&out, &header).as_bytes(),
        )?;
        let answer = IrjpAnswer {
            out_file: target,
            radials: out.radials(),
            max_segments: out.max_segments(),
            links: out.links().len(),
            pivot,
            largest_move_mm: moved.0,
            largest_move_radial: moved.1,
            largest_move_joint: moved.2,
            largest_length_change_mm: dl,
            largest_length_change_radial: dl_r,
        };
        notes.push(format!(
            "wrote {}: {}",
            answer.out_file.display(),
            answer.summary()
        ));
        Ok(Outcome { answer, notes })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        super::keys::piece::<Fin>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
