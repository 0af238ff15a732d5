//! `report`: one gait on one fin as a self-contained HTML page (issue 26):
//! the fin moving in 3-D, the fit with its 95% band when the gait comes
//! from a track, the verdict with its two numbers, the headroom at the
//! limits' level and at a confidence, the flow when it is given, the strain
//! map with a per-region table, and the provenance. Every number comes
//! from the requests that answer it alone (`fit`, `maxamp`, `hydro`) and
//! the verdict of `simulate`; [`crate::plot::html::report`] lays them out.

use super::fit::FitRequest;
use super::hydro::HydroRequest;
use super::maxamp::MaxampRequest;
use super::{
    Answer, DlcSpec, Fin, FlowSpec, GaitRef, GaitSpec, LimitsSpec, Outcome, PathOrFlag, Place,
    Report, Request, Unknown,
};
use crate::analysis::fit::FitCurves;
use crate::analysis::report::{SimulateSummary, VerdictLine};
use crate::error::{Error, Result};
use crate::io::gait::{parse_gait, GaitFile};
use crate::io::track::read_track;
use crate::io::{fnv1a64, OutputSet};
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::Verdict;
use crate::model::track::Track;
use crate::plot::html::fin3d::{FinScene, SceneGait};
use crate::plot::html::report::{
    report_page, FitPart, HeadroomPart, Input, Largest, ReportContent,
};
use crate::plot::kit::render_svg;
use crate::plot::strainmap::{ColorBy, StrainMap};
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The confidence of the report's second headroom unless given.
pub const CONFIDENCE: f64 = 0.9;

/// One gait on one fin as a self-contained HTML report (`DIR/report.html`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct ReportRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// A track (tidy or DeepLabCut CSV) whose fitted gait the report shows,
    /// with the fit; instead of the gait.
    #[arg(long, conflicts_with_all = ["gait", "theta_max", "nc", "ns", "delta", "phase"])]
    pub track: Option<PathBuf>,
    /// How to read a DeepLabCut track.
    #[command(flatten)]
    #[serde(flatten)]
    pub dlc: DlcSpec,
    /// The gait (without a track).
    #[command(flatten)]
    #[serde(flatten)]
    pub gait: GaitSpec,
    /// The strain limits (the region file is required).
    #[command(flatten)]
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// The flow: adds thrust, power, efficiency and the Strouhal number.
    #[command(flatten)]
    #[serde(flatten)]
    pub flow: FlowSpec,
    /// Confidence P (0 < P < 1) of the second headroom: the largest flap
    /// whose probability that every region holds is at least P.
    #[arg(long, value_name = "P", default_value_t = CONFIDENCE)]
    pub confidence: f64,
    /// Samples per cycle of the verdict and the headroom.
    #[arg(long, default_value_t = super::simulate::STEPS)]
    pub steps: usize,
    /// What colours the strain map: peak strain, its share of the regional
    /// limit, or the probability that it exceeds its region's failure
    /// strain (the 3-D view offers all three).
    #[arg(long, value_enum, default_value_t)]
    pub color_by: ColorBy,
    /// The report folder and title.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for ReportRequest {
    fn default() -> Self {
        ReportRequest {
            fin: Fin::default(),
            track: None,
            dlc: DlcSpec::default(),
            gait: GaitSpec::default(),
            limits: LimitsSpec::default(),
            flow: FlowSpec::default(),
            confidence: CONFIDENCE,
            steps: super::simulate::STEPS,
            color_by: ColorBy::default(),
            report: Report::default(),
            unknown: Unknown::default(),
        }
    }
}

/// What `report --json` prints: where the page is, the gait it shows and
/// the numbers its verdict and headroom state.
#[derive(Debug, Clone, Serialize)]
pub struct ReportAnswer {
    /// The page written (`DIR/report.html`).
    pub report: PathBuf,
    /// The gait shown (degrees, cycles): the fitted one with a track.
    pub gait: GaitDeg,
    /// The verdict at level k.
    pub feasible: bool,
    /// The verdict line and its numbers.
    #[serde(flatten)]
    pub verdict_line: VerdictLine,
    /// The headroom numbers.
    pub headroom: HeadroomPart,
}

impl Answer for ReportAnswer {
    fn human(&self) -> String {
        format!(
            "{}\nlargest feasible amplitude {:.2} mm (this gait {:.2} mm)\nreport: {}",
            self.verdict_line.verdict_line,
            self.headroom.at_level.amplitude_mm,
            self.headroom.given_amplitude_mm,
            self.report.display()
        )
    }
}

/// The gait of the report and what it came from.
struct Shown {
    file: GaitFile,
    fit: Option<FitPart>,
    track: Option<Track>,
    source: String,
}

impl ReportRequest {
    fn wants_fit(&self, at: &Place) -> bool {
        self.track.is_some() || at.track().is_some()
    }

    /// The gait: fitted to the track, or as given.
    fn shown(&self, at: &Place, skel: &crate::Skeleton, notes: &mut Vec<String>) -> Result<Shown> {
        if !self.wants_fit(at) {
            return Ok(Shown {
                file: self.gait.load(at)?,
                fit: None,
                track: None,
                source: "the gait as given".into(),
            });
        }
        let track = match (at.track(), &self.track) {
            (Some(t), _) => t.clone(),
            (None, Some(p)) => read_track(&at.input("track", p)?, self.dlc.resolve(at)?.as_ref())?,
            (None, None) => return Err(Error::setting("track", "name the track file")),
        };
        let fit = FitRequest {
            fin: self.fin.clone(),
            plot: Some(PathOrFlag::Flag(false)),
            ..FitRequest::default()
        };
        let held = at
            .in_memory()
            .with_skeleton(skel.clone())
            .with_track(track.clone());
        let done = super::answer(&fit, &held, &crate::solvers::progress::quiet)?;
        notes.extend(done.notes);
        let curves = FitCurves::new(skel, &track, &done.answer.outcome, 200)?;
        let figure = crate::plot::fit::FitFigure {
            curves: &curves,
            title: "the track against the fitted gait".into(),
        };
        let svg = render_svg(&figure, Path::new("fit.svg"), (1350, 820))?;
        let file = parse_gait(&super::to_json(&done.answer)?, Path::new("<fit>"))?;
        Ok(Shown {
            file,
            fit: Some(FitPart {
                svg,
                report: done.answer.outcome.report,
            }),
            track: Some(track),
            source: "the gait fitted to the track".into(),
        })
    }

    /// The largest flap at the limits' level, and at the confidence.
    fn headroom(&self, at: &Place, file: &GaitFile) -> Result<(HeadroomPart, Vec<String>)> {
        let held = at.clone().with_gait(file.clone());
        let ask = |confidence: Option<f64>| {
            let request = MaxampRequest {
                fin: self.fin.clone(),
                limits: LimitsSpec {
                    level: if confidence.is_some() {
                        0.0
                    } else {
                        self.limits.level
                    },
                    ..self.limits.clone()
                },
                gait: Some(GaitRef::Inline(file.gait)),
                confidence,
                steps: self.steps,
                ..MaxampRequest::default()
            };
            super::answer(&request, &held, &crate::solvers::progress::quiet)
        };
        let level = ask(None)?;
        let sure = ask(Some(self.confidence))?;
        let r = &level.answer.report;
        let at_level = Largest {
            theta_max_deg: r.theta_max_deg,
            amplitude_mm: r.amplitude_mm,
            binding_region: r.binding_region.clone(),
            feasible_probability: None,
        };
        let keys = sure.answer.confidence.as_ref();
        let first = keys
            .and_then(|k| k.feasibility.as_ref())
            .and_then(|f| VerdictLine::new(true, 0.0, f).fails_first_region);
        let at_confidence = Largest {
            theta_max_deg: sure.answer.report.theta_max_deg,
            amplitude_mm: sure.answer.report.amplitude_mm,
            binding_region: first,
            feasible_probability: keys.and_then(|k| k.feasible_probability),
        };
        let given = level
            .answer
            .headroom
            .as_ref()
            .map_or(0.0, |h| h.given_amplitude_mm);
        let mut notes = level.notes;
        notes.extend(sure.notes);
        Ok((
            HeadroomPart {
                given_amplitude_mm: given,
                at_level,
                at_confidence: Some((self.confidence, at_confidence)),
            },
            notes,
        ))
    }

    fn inputs(&self, at: &Place, shown: &Shown) -> Vec<Input> {
        let sum = |p: &Path| {
            std::fs::read(at.resolve(p))
                .ok()
                .map(|b| format!("{:016x}", fnv1a64(&b)))
        };
        let held = at
            .checksums()
            .map(|[s, r]| [format!("{s:016x}"), format!("{r:016x}")]);
        let mut out = Vec::new();
        let mut add = |role: &str, path: Option<&Path>, in_memory: bool, known: Option<String>| {
            let path_text =
                path.map_or_else(|| "(held in memory)".into(), |p| p.display().to_string());
            let checksum = if in_memory { known } else { path.and_then(sum) };
            out.push(Input {
                role: role.into(),
                path: path_text,
                checksum,
            });
        };
        let skel_held = at.holds_skeleton();
        add(
            "skeleton",
            self.fin.skeleton.as_deref(),
            skel_held,
            held.as_ref().map(|h| h[0].clone()),
        );
        add(
            "regions",
            self.limits.regions.as_deref(),
            self.limits.regions.is_none(),
            held.as_ref().map(|h| h[1].clone()),
        );
        if shown.track.is_some() {
            add("track", self.track.as_deref(), at.track().is_some(), None);
        } else if let Some(GaitRef::File(p)) = &self.gait.gait {
            add("gait", Some(p), at.gait().is_some(), None);
        }
        out
    }

    /// The command line that remakes the report.
    fn command(&self, shown: &Shown, dir: &Path) -> String {
        let q = |p: &Path| quote(&p.display().to_string());
        let mut cmd = String::from("raygait report");
        let mut arg = |flag: &str, value: String| {
            cmd.push_str(&format!(" --{flag} {value}"));
        };
        if let Some(p) = &self.fin.skeleton {
            arg("skeleton", q(p));
        }
        if let Some(p) = &self.limits.regions {
            arg("regions", q(p));
        }
        if self.limits.level != 0.0 {
            arg("level", self.limits.level.to_string());
        }
        match (&self.track, &self.gait.gait) {
            (Some(t), _) => arg("track", q(t)),
            (None, Some(GaitRef::File(p))) => arg("gait", q(p)),
            _ => {
                let g = shown.file.gait;
                arg("theta-max", g.theta_max_deg.to_string());
                arg("nc", g.nc.to_string());
                arg("ns", g.ns.to_string());
                arg("delta", g.delta_deg.to_string());
                arg("phase", g.phase.to_string());
            }
        }
        if let Some(f) = self.flow.flow() {
            arg("speed", f.speed.to_string());
            arg("frequency", f.frequency.to_string());
            if self.flow.density.is_some() {
                arg("density", f.density.to_string());
            }
        }
        if self.confidence != CONFIDENCE {
            arg("confidence", self.confidence.to_string());
        }
        if self.steps != super::simulate::STEPS {
            arg("steps", self.steps.to_string());
        }
        arg("out", q(dir));
        cmd
    }
}

/// `text` quoted for a POSIX shell when it needs it.
pub(crate) fn quote(text: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_./=:,+".contains(c);
    if !text.is_empty() && text.chars().all(plain) {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

impl Request for ReportRequest {
    const KIND: &'static str = "report";
    type Answer = ReportAnswer;

    fn validate(&self) -> Result<()> {
        self.limits.validate()?;
        if self.track.is_none() {
            self.gait.validate()?;
        } else if self.gait != GaitSpec::default() {
            return Err(Error::setting(
                "track",
                "give the gait once: a track to fit, or a gait (file or inputs)",
            ));
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(Error::setting(
                "confidence",
                format!("{} is not in (0, 1)", self.confidence),
            ));
        }
        if let Some(f) = self.flow.flow() {
            f.validate()?;
        }
        crate::model::limits::check_count("steps", self.steps, crate::model::limits::MAX_STEPS)
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<ReportAnswer>> {
        let dir = at.output_dir(&self.report.out)?.ok_or_else(|| {
            Error::setting(
                "out",
                "name the folder to write report.html into (--out DIR)",
            )
        })?;
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let set = at.required_regions(&self.limits)?;
        let limits = self.limits.limits(&skel, &set)?;
        let held = at
            .in_memory()
            .with_skeleton(skel.clone())
            .with_regions(set.clone());
        let shown = self.shown(at, &skel, &mut notes)?;
        notes.extend(shown.file.warnings.iter().cloned());
        let gait = Gait::from(shown.file.gait);
        if let Some(w) = gait.domain_warning(skel.max_segments()) {
            notes.push(format!("warning: {w}"));
        }
        let mut ws = Workspace::uniform(&skel, self.steps, EvalOptions::default())?;
        evaluate(&skel, &mut ws, &gait)?;
        let verdict = Verdict::new(&skel, &ws, &limits);
        let cov = shown.file.covariance.clone();
        let feasibility = super::simulate::holds(&skel, self.steps, gait, cov, &set)?;
        let verdict_line = VerdictLine::new(verdict.feasible, verdict.level, &feasibility);
        let (headroom, more) = self.headroom(&held, &shown.file)?;
        notes.extend(more);
        let hydro = match self.flow.flow() {
            Some(flow) => {
                let request = HydroRequest {
                    fin: self.fin.clone(),
                    gait: GaitSpec::inline(shown.file.gait),
                    flow: self.flow.clone(),
                    ..HydroRequest::default()
                };
                let done = super::answer(&request, &held, &crate::solvers::progress::quiet)?;
                Some((flow, done.answer.estimate))
            }
            None => None,
        };
        let title = self.report.shown_title().unwrap_or_else(|| {
            format!("{}: one gait against its regional limits", self.fin.name())
        });
        let map = StrainMap::new(&skel, &ws, Some((&set, &limits)), self.color_by, &title)?;
        let strain_map_svg = render_svg(&map, Path::new("strain_map.svg"), map.size())?;
        let content = ReportContent {
            source: format!(
                "{} on {} ({} radials, chord {:.1} mm), judged against {}.",
                shown.source,
                self.fin.name(),
                skel.radials(),
                skel.chord(),
                if set.species.is_empty() {
                    "its regional limits".to_string()
                } else {
                    format!("the {} regional limits", set.species)
                }
            ),
            title,
            scene: FinScene::new(&skel, Some(&limits)),
            gait: SceneGait::new(shown.file.gait, "this gait"),
            summary: SimulateSummary::new(&skel, &ws, &gait),
            verdict: verdict.clone(),
            feasibility,
            verdict_line: verdict_line.clone(),
            fit: shown.fit.clone(),
            headroom: headroom.clone(),
            hydro,
            strain_map_svg,
            inputs: self.inputs(at, &shown),
            command: self.command(&shown, &dir),
        };
        let html = report_page(&content)?;
        let out = OutputSet::open(&dir)?;
        notes.extend(out.warning_lines());
        out.write("report.html", html.as_bytes())?;
        out.commit()?;
        let path = dir.join("report.html");
        notes.push(format!("wrote {}", path.display()));
        let answer = ReportAnswer {
            report: path,
            gait: shown.file.gait,
            feasible: verdict.feasible,
            verdict_line,
            headroom,
        };
        Ok(Outcome { answer, notes })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        use super::keys::piece;
        piece::<Fin>(text)?;
        piece::<DlcSpec>(text)?;
        piece::<GaitSpec>(text)?;
        piece::<LimitsSpec>(text)?;
        piece::<FlowSpec>(text)?;
        piece::<Report>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
