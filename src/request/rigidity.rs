//! `rigidity`: the rigid-segment / hinge-joint model checked on a radial
//! scanned flat and deformed ([`crate::analysis::rigidity`]).

use super::{Answer, Outcome, Place, Request, Unknown};
use crate::analysis::rigidity::{Align, RigidityOptions, RigidityReport};
use crate::error::{Error, Result};
use crate::io::rigidity::check_files;
use crate::io::skeleton::read_joint_table;
use crate::plot::rigidity::RadialFigure;
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Check the rigid-segment / hinge-joint model on a radial scanned flat
/// and deformed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct RigidityRequest {
    /// The radial(s) digitized flat (skeleton CSV `radial,joint,x,y,z`, mm).
    #[arg(long, required = true, value_name = "FILE")]
    pub flat: Option<PathBuf>,
    /// The same radial(s) digitized deformed (same format, z free).
    #[arg(long, required = true, value_name = "FILE")]
    pub deformed: Option<PathBuf>,
    /// Check only this radial. Default: every radial in both files.
    #[arg(long, value_name = "R")]
    pub radial: Option<u32>,
    /// Registration of the scans: `root` (root joints coincide, axes
    /// shared) or `yaw` (also fit one rotation about the vertical axis).
    #[arg(long, value_enum, default_value_t)]
    pub align: Align,
    /// Largest model-CT difference (percent of the radial length) for the
    /// radial to pass; the paper found under 2%.
    #[arg(long, default_value_t = percent(RigidityOptions::default().tolerance))]
    pub tolerance: f64,
    /// A segment is named when its length changes, or it leaves its hinge
    /// plane, by more than this percentage of its rest length. Keep it well
    /// above the digitizing noise (2 sigma / segment length).
    #[arg(long, default_value_t = percent(RigidityOptions::default().segment_tolerance))]
    pub segment_tolerance: f64,
    /// Draw each radial's side view to BASE.svg/.png (`BASE_r<R>` with
    /// several radials).
    #[arg(long, value_name = "BASE")]
    pub plot: Option<PathBuf>,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

/// A fraction in percent.
fn percent(fraction: f64) -> f64 {
    100.0 * fraction
}

impl Default for RigidityRequest {
    fn default() -> Self {
        let o = RigidityOptions::default();
        RigidityRequest {
            flat: None,
            deformed: None,
            radial: None,
            align: o.align,
            tolerance: percent(o.tolerance),
            segment_tolerance: percent(o.segment_tolerance),
            plot: None,
            unknown: Unknown::default(),
        }
    }
}

impl Answer for RigidityReport {
    fn human(&self) -> String {
        RigidityReport::human(self)
    }
}

impl Request for RigidityRequest {
    const KIND: &'static str = "rigidity";
    type Answer = RigidityReport;

    fn validate(&self) -> Result<()> {
        if self.flat.is_none() || self.deformed.is_none() {
            return Err(Error::setting(
                "flat",
                "name both scans: the flat and the deformed joint table (CSV)",
            ));
        }
        Ok(())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<RigidityReport>> {
        let scan =
            |item: &str, p: &Option<PathBuf>| at.input(item, p.as_deref().unwrap_or(Path::new("")));
        let flat = scan("flat", &self.flat)?;
        let deformed = scan("deformed", &self.deformed)?;
        let opts = RigidityOptions {
            align: self.align,
            tolerance: self.tolerance / 100.0,
            segment_tolerance: self.segment_tolerance / 100.0,
            ..RigidityOptions::default()
        };
        let report = check_files(&flat, &deformed, self.radial, &opts)?;
        let mut notes = Vec::new();
        if let Some(base) = &self.plot {
            let base = at.resolve(base);
            let rows = read_joint_table(&flat)?;
            let several = report.radials.len() > 1;
            for r in &report.radials {
                let mut js: Vec<_> = rows.iter().filter(|j| j.radial == r.radial).collect();
                js.sort_by_key(|j| j.joint);
                let joints: Vec<_> = js.iter().map(|j| j.position).collect();
                let path = if several {
                    let name = base
                        .file_name()
                        .map_or_else(|| "rigidity".into(), |n| n.to_string_lossy().into_owned());
                    base.with_file_name(format!("{name}_r{}", r.radial))
                } else {
                    base.clone()
                };
                let written = crate::plot::save(&RadialFigure::new(r, &joints), &path, (900, 860))?;
                notes.extend(written.iter().map(|p| format!("wrote {}", p.display())));
            }
        }
        Ok(Outcome {
            answer: report,
            notes,
        })
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
