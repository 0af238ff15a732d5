//! `envelope report`: a saved envelope as a self-contained HTML page, its
//! cells a heat map to hover and click, the fin moving in 3-D with the
//! clicked cell's gait (see [`crate::plot::html::envelope`]).

use crate::analysis::envelope::Envelope;
use crate::error::{Error, Result};
use crate::io::{fnv1a64, OutputSet};
use crate::model::regions::{Limits, RegionSet};
use crate::plot::html::envelope::envelope_page;
use crate::plot::html::fin3d::FinScene;
use crate::request::{Answer, Fin, Outcome, Place, Report, Request, Unknown};
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A saved envelope as an HTML page (`DIR/report.html`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct EnvelopeReportRequest {
    /// An `envelope.json` (a whole envelope: merge shard files first).
    #[arg(required = true)]
    pub envelope: Option<PathBuf>,
    /// The skeleton (default: the one the envelope names; its checksum
    /// must match the envelope's).
    #[arg(long)]
    pub skeleton: Option<PathBuf>,
    /// The region file (default: the one the envelope names; its checksum
    /// must match the envelope's).
    #[arg(long)]
    pub regions: Option<PathBuf>,
    /// The report folder and title.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

/// What `envelope report --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct EnvelopeReportAnswer {
    /// The page written.
    pub report: PathBuf,
    /// Cells on the page.
    pub cells: usize,
    /// Cells with a feasible flap.
    pub feasible_cells: usize,
}

impl Answer for EnvelopeReportAnswer {
    fn human(&self) -> String {
        format!(
            "{} cells, {} with a feasible flap\nreport: {}",
            self.cells,
            self.feasible_cells,
            self.report.display()
        )
    }
}

/// The file `given` (or else `named` in the envelope), read and checked
/// against the envelope's checksum `want` (hex); returns its path and
/// checksum.
fn checked(
    at: &Place,
    item: &str,
    given: &Option<PathBuf>,
    named: &str,
    want: &str,
) -> Result<(PathBuf, String)> {
    let path = given.clone().unwrap_or_else(|| PathBuf::from(named));
    let full = at.input(item, &path)?;
    let bytes = crate::io::read(&full)?;
    let sum = format!("{:016x}", fnv1a64(&bytes));
    if sum != want {
        return Err(Error::setting(
            item,
            format!(
                "{} has checksum {sum}, the envelope was made from {want}: name the file it was made from with --{item}",
                full.display()
            ),
        ));
    }
    Ok((path, sum))
}

impl Request for EnvelopeReportRequest {
    const KIND: &'static str = "envelope_report";
    type Answer = EnvelopeReportAnswer;

    fn validate(&self) -> Result<()> {
        if self.envelope.is_none() {
            return Err(Error::setting(
                "envelope",
                "name the envelope file (envelope.json)",
            ));
        }
        Ok(())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<EnvelopeReportAnswer>> {
        let file = self
            .envelope
            .as_deref()
            .ok_or_else(|| Error::setting("envelope", "name the envelope file (envelope.json)"))?;
        let file = at.input("envelope", file)?;
        let env = Envelope::read(&file)?;
        env.check_whole(&file)?;
        let c = &env.config;
        let (skel_path, skel_sum) = checked(
            at,
            "skeleton",
            &self.skeleton,
            &c.skeleton,
            &c.skeleton_checksum,
        )?;
        let (reg_path, reg_sum) = checked(
            at,
            "regions",
            &self.regions,
            &c.regions,
            &c.regions_checksum,
        )?;
        let fin = Fin {
            skeleton: Some(skel_path.clone()),
            ..Fin::default()
        };
        let (skel, mut notes) = fin.load(at)?;
        let set = RegionSet::read(&at.input("regions", &reg_path)?)?;
        let limits = Limits::new(&skel, &set, c.level)?;
        let scene = FinScene::new(&skel, Some(&limits));
        let dir = at.output_dir(&self.report.out)?.ok_or_else(|| {
            Error::setting(
                "out",
                "name the folder to write report.html into (--out DIR)",
            )
        })?;
        let inputs = [
            [
                "envelope".into(),
                file.display().to_string(),
                format!("{:016x}", fnv1a64(&crate::io::read(&file)?)),
            ],
            ["skeleton".into(), skel_path.display().to_string(), skel_sum],
            ["regions".into(), reg_path.display().to_string(), reg_sum],
        ];
        let mut command = format!("raygait envelope report {}", quote_path(&file));
        for (flag, given) in [("skeleton", &self.skeleton), ("regions", &self.regions)] {
            if let Some(p) = given {
                command.push_str(&format!(" --{flag} {}", quote_path(p)));
            }
        }
        command.push_str(&format!(" --out {}", quote_path(&dir)));
        let title = self
            .report
            .shown_title()
            .unwrap_or_else(|| format!("{}: envelope of the largest feasible flap", fin.name()));
        let html = envelope_page(&env, &scene, &inputs, &command, &title)?;
        let out = OutputSet::open(&dir)?;
        notes.extend(out.warning_lines());
        out.write("report.html", html.as_bytes())?;
        out.commit()?;
        let path = dir.join("report.html");
        notes.push(format!("wrote {}", path.display()));
        Ok(Outcome {
            answer: EnvelopeReportAnswer {
                report: path,
                cells: env.cells.len(),
                feasible_cells: env
                    .cells
                    .iter()
                    .filter(|c| c.theta_max_deg.is_some())
                    .count(),
            },
            notes,
        })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        crate::request::keys::piece::<Report>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}

fn quote_path(p: &Path) -> String {
    crate::request::report::quote(&p.display().to_string())
}
