//! `fit`: the gait inputs behind a tracked fin edge, within the strain
//! limits when they are given (least squares on the model's margin z; see
//! [`crate::analysis::fit`]).

use super::lists::{assign_map, bound_map, repeated, Assign, Bound};
use super::{
    Answer, DlcSpec, Fin, LimitsSpec, Outcome, PathOrFlag, Place, Report, Request, Unknown,
};
use crate::analysis::fit::{
    fit_track_with, CiMethod, Constraint, FitCurves, FitOutcome, FitProgress, FitSettings,
    FitStatus, Loss,
};
use crate::error::{Error, Result};
use crate::io::OutputSet;
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Fit gait inputs to a tracked fin edge (tidy or DeepLabCut CSV), within
/// strain limits when `regions` is given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct FitRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// Track: tidy CSV (`t,station,z`, z in mm) or DeepLabCut CSV.
    #[arg(long, required_unless_present = "track_dir")]
    pub track: Option<PathBuf>,
    /// How to read a DeepLabCut track.
    #[command(flatten)]
    #[serde(flatten)]
    pub dlc: DlcSpec,
    /// The strain limits the fit stays within.
    #[command(flatten)]
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// Draw the model-against-data figure to BASE.svg and BASE.png (in a
    /// problem file, `false` draws none; by default `fit.svg`/`fit.png`
    /// go into the report folder).
    #[arg(long, value_name = "BASE")]
    pub plot: Option<PathOrFlag>,
    /// The gait period (s); fitted when absent (the track must then span
    /// at least 1.5 cycles).
    #[arg(long)]
    pub period: Option<f64>,
    /// Hold unknowns fixed: name=value,... (theta_max and delta in
    /// degrees, phase in cycles, period in s; names theta_max, nc, ns,
    /// delta, phase, period, or the JSON names theta_max_deg, delta_deg,
    /// period_s).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = Assign::lenient)]
    #[serde(with = "assign_map")]
    pub fix: Vec<Assign>,
    /// Bound unknowns: name=lo:hi,... (units and names as --fix; also the
    /// JSON names theta_max_deg, delta_deg, period_s). Defaults: theta_max
    /// 0:10, nc 0:2.5, ns -1:1, delta -10:10, phase free, period 0.5..2x
    /// the track's periodogram estimate.
    #[arg(long, alias = "bound", value_delimiter = ',', allow_hyphen_values = true, value_parser = Bound::lenient)]
    #[serde(with = "bound_map")]
    pub bounds: Vec<Bound>,
    /// Loss: linear (least squares), huber or soft-l1 (robust to tracking
    /// outliers).
    #[arg(long, value_enum, default_value_t)]
    pub loss: Loss,
    /// Robust loss scale (mm); default 1.345 x 1.4826 x MAD of the
    /// least-squares residuals.
    #[arg(long)]
    #[serde(alias = "loss_scale_mm")]
    pub loss_scale: Option<f64>,
    /// Weight samples by their tracking likelihood.
    #[arg(long)]
    pub likelihood_weights: bool,
    /// How the 95% intervals are made: wald (s^2 (J'WJ)^-1), profile
    /// (profile likelihood) or bootstrap (residual bootstrap, --boot N).
    #[arg(long, value_enum, default_value_t)]
    pub ci: CiMethod,
    /// Bootstrap replicates with --ci bootstrap (at least 20).
    #[arg(long, default_value_t = FitSettings::default().boot)]
    pub boot: usize,
    /// Seed of the bootstrap's resampling.
    #[arg(long, default_value_t = FitSettings::default().seed)]
    pub seed: u64,
    /// Screened starts refined by Gauss-Newton.
    #[arg(long, default_value_t = FitSettings::default().starts)]
    pub starts: usize,
    /// Iteration limit of each solver run.
    #[arg(long, default_value_t = FitSettings::default().max_iters)]
    pub max_iters: u64,
    /// The report folder and title.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    /// The settings as one `[fit]` table (problem files written before the
    /// keys above were the command's flags); instead of those keys.
    #[arg(skip)]
    pub fit: Option<FitSettings>,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for FitRequest {
    fn default() -> Self {
        let s = FitSettings::default();
        FitRequest {
            fin: Fin::default(),
            track: None,
            dlc: DlcSpec::default(),
            limits: LimitsSpec::default(),
            plot: None,
            period: None,
            fix: Vec::new(),
            bounds: Vec::new(),
            loss: s.loss,
            loss_scale: s.loss_scale_mm,
            likelihood_weights: s.likelihood_weights,
            ci: s.ci,
            boot: s.boot,
            seed: s.seed,
            starts: s.starts,
            max_iters: s.max_iters,
            report: Report::default(),
            fit: None,
            unknown: Unknown::default(),
        }
    }
}

impl FitRequest {
    /// The fit settings of the request's keys (or of its `[fit]` table).
    pub fn settings(&self) -> Result<FitSettings> {
        let d = FitRequest::default();
        let flat = FitSettings {
            loss: self.loss,
            loss_scale_mm: self.loss_scale,
            likelihood_weights: self.likelihood_weights,
            starts: self.starts,
            max_iters: self.max_iters,
            ci: self.ci,
            boot: self.boot,
            seed: self.seed,
            ..FitSettings::default()
        };
        let mut s = match &self.fit {
            Some(table) => {
                let keys_given =
                    flat != FitSettings::default() || self.fix != d.fix || self.bounds != d.bounds;
                if keys_given {
                    return Err(Error::setting(
                        "fit",
                        "give the fit settings once: as the keys (loss, starts, ci, fix, ...) or as a [fit] table",
                    ));
                }
                table.clone()
            }
            None => flat,
        };
        if let Some(name) = repeated(self.fix.iter().map(|a| a.name.as_str())) {
            return Err(Error::setting("fix", format!("`{name}` is given twice")));
        }
        for a in &self.fix {
            s.fix.set(&a.name, a.value)?;
        }
        if let Some(p) = self.period {
            s.fix.set("period_s", p)?;
        }
        for b in &self.bounds {
            s.bounds.set(&b.name, b.range)?;
        }
        Ok(s)
    }

    /// [`Request::run`], with each solver step handed to `progress`.
    pub fn run_with(
        &self,
        at: &Place,
        progress: Option<FitProgress>,
    ) -> Result<Outcome<FitAnswer>> {
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let (track, track_name) = match (at.track(), &self.track) {
            (Some(t), _) => (t.clone(), "the track".to_string()),
            (None, Some(p)) => {
                let path = at.input("track", p)?;
                (self.dlc.read(at, &path)?, path.display().to_string())
            }
            (None, None) => return Err(Error::setting("track", "name the track file")),
        };
        notes.extend(track.warnings.iter().map(|w| format!("warning: {w}")));
        let settings = self.settings()?;
        let limits = match at.regions(&self.limits)? {
            Some(set) => Some(self.limits.limits(&skel, &set)?),
            None => None,
        };
        let folder = at.output_dir(&self.report.out)?;
        let out = folder.as_deref().map(OutputSet::open).transpose()?;
        if let Some(o) = &out {
            notes.extend(o.warning_lines());
        }
        let constraint = limits.as_ref().map(|limits| Constraint { limits });
        let outcome = fit_track_with(&skel, &track, constraint, &settings, progress)?;
        if let Some(w) = outcome.gait.domain_warning(skel.max_segments()) {
            notes.push(format!("warning: {w}"));
        }
        let r = &outcome.report;
        let base = match (&self.plot, &out) {
            (Some(PathOrFlag::Path(p)), _) => Some(at.resolve(p)),
            (None | Some(PathOrFlag::Flag(true)), Some(o)) => Some(o.path("fit")),
            _ => None,
        };
        if let Some(base) = base {
            let curves = FitCurves::new(&skel, &track, &outcome, 200)?;
            let title = format!(
                "{}: theta_max {:.3} deg, Nc {:.3}, Ns {:.3}, delta {:.3} deg, nrmse {:.2}%",
                self.report
                    .title
                    .clone()
                    .filter(|t| !t.is_empty())
                    .unwrap_or(track_name),
                r.fit.theta_max_deg,
                r.fit.nc,
                r.fit.ns,
                r.fit.delta_deg,
                100.0 * r.fit.nrmse
            );
            let fig = crate::plot::fit::FitFigure {
                curves: &curves,
                title,
            };
            let written = crate::plot::save(&fig, &base, (1350, 820))?;
            if out.is_none() {
                notes.extend(written.iter().map(|p| format!("wrote {}", p.display())));
            }
        }
        notes.extend(r.warnings.iter().map(|w| format!("warning: {w}")));
        let answer = FitAnswer {
            human: outcome.human(),
            outcome,
        };
        if let (Some(o), Some(dir)) = (out, &folder) {
            o.write("fit.json", super::to_json(&answer)?.as_bytes())?;
            o.commit()?;
            notes.push(format!("wrote {}", dir.display()));
        }
        Ok(Outcome { answer, notes })
    }
}

/// A fit's answer: the outcome, whose report is what `fit --json` prints.
#[derive(Debug, Clone)]
pub struct FitAnswer {
    /// The fit: its report, and the gaits it found.
    pub outcome: FitOutcome,
    /// The human summary, made with the outcome.
    human: String,
}

impl Serialize for FitAnswer {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.outcome.report.serialize(s)
    }
}

impl Answer for FitAnswer {
    fn human(&self) -> String {
        self.human.clone()
    }

    fn succeeded(&self) -> bool {
        let fit = &self.outcome.report.fit;
        fit.status == FitStatus::Converged && fit.feasible != Some(false)
    }
}

impl Request for FitRequest {
    const KIND: &'static str = "fit";
    type Answer = FitAnswer;

    fn validate(&self) -> Result<()> {
        self.limits.validate()?;
        self.fix.iter().try_for_each(Assign::check)?;
        self.bounds.iter().try_for_each(Bound::check)?;
        self.settings().map(|_| ())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<FitAnswer>> {
        self.run_with(at, None)
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        use super::keys::piece;
        piece::<Fin>(text)?;
        piece::<DlcSpec>(text)?;
        piece::<LimitsSpec>(text)?;
        piece::<Report>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
