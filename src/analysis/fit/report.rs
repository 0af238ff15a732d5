//! What a fit reports: the `fit --json` objects, the human summary, and
//! the model-against-data curves of the fit figure.

use super::ci::CiMethod;
use super::model::TrackModel;
use super::{FitStatus, Loss, NX, SHORT_NAMES, UNKNOWN_NAMES};
use crate::analysis::feasibility::{
    gait_points, Feasibility, FeasibilitySettings, GaitUncertainty,
};
use crate::analysis::report::VerdictLine;
use crate::error::Result;
use crate::model::gait::Gait;
use crate::model::regions::Verdict;
use crate::model::skeleton::Skeleton;
use crate::model::track::Track;
use rayon::prelude::*;
use serde::Serialize;

/// A 95% interval per unknown (file units); `null` when fixed or not
/// identified.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ci95 {
    /// theta_max (deg).
    pub theta_max_deg: Option<[f64; 2]>,
    /// Nc.
    pub nc: Option<[f64; 2]>,
    /// Ns.
    pub ns: Option<[f64; 2]>,
    /// delta (deg).
    pub delta_deg: Option<[f64; 2]>,
    /// Phase (cycles), around the reported phase (not wrapped).
    pub phase: Option<[f64; 2]>,
    /// Period (s).
    pub period_s: Option<[f64; 2]>,
}

/// Correlation of the estimated unknowns: `matrix[a][b]` between
/// `names[a]` and `names[b]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlation {
    /// Unknowns with an interval, in [`UNKNOWN_NAMES`] order.
    pub names: Vec<String>,
    /// Symmetric, unit diagonal.
    pub matrix: Vec<Vec<f64>>,
}

/// One fitted gait and how well it fits (the `fit --json` contract keys).
#[derive(Debug, Clone, Serialize)]
pub struct FitSolution {
    /// theta_max (deg).
    pub theta_max_deg: f64,
    /// Nc.
    pub nc: f64,
    /// Ns.
    pub ns: f64,
    /// delta (deg).
    pub delta_deg: f64,
    /// Phase offset (cycles), in [0, 1) unless bounded by the user.
    pub phase: f64,
    /// Period (s).
    pub period_s: f64,
    /// RMS error over the usable samples divided by the data's
    /// peak-to-peak displacement.
    pub nrmse: f64,
    /// RMS error (mm).
    pub rmse_mm: f64,
    /// RMS error divided by the flapping amplitude (half the data's
    /// peak-to-peak): the paper's kind of figure.
    pub error_by_amplitude: f64,
    /// Loss cost at the solution (r in units of the chord).
    pub cost: f64,
    /// How the fit ended.
    pub status: FitStatus,
    /// Every link within its limit (fresh verdict); `null` without limits.
    pub feasible: Option<bool>,
    /// Regions whose worst link is within 0.1 percentage point of its
    /// limit, or over it.
    pub active_regions: Vec<String>,
    /// Largest peak strain over links (fraction), uniform samples of the
    /// cycle from its origin (phase 0).
    pub peak_strain: f64,
    /// 95% intervals.
    pub ci95: Ci95,
    /// How `ci95` was made: `wald`, `profile` or `bootstrap`.
    pub ci_method: CiMethod,
    /// Correlation matrix of the estimated unknowns.
    pub correlation: Correlation,
    /// Gauss-Newton/SQP steps of the run that found it.
    pub iterations: u64,
    /// The full verdict, with limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
}

/// The track as fitted.
#[derive(Debug, Clone, Serialize)]
pub struct TrackSummary {
    /// File.
    pub file: String,
    /// Chord stations.
    pub stations: Vec<f64>,
    /// Distinct sample times.
    pub frames: usize,
    /// Usable samples.
    pub samples: usize,
    /// Masked samples.
    pub masked: usize,
    /// Time spanned (s).
    pub duration_s: f64,
    /// Cycles the frames cover at the fitted period (duration plus one
    /// frame interval, over the period).
    pub cycles: f64,
    /// Peak-to-peak displacement of the data (mm).
    pub peak_to_peak_mm: f64,
}

impl TrackSummary {
    /// The summary of `track` fitted at period `period_s` (s).
    pub(super) fn new(track: &Track, period_s: f64) -> Self {
        TrackSummary {
            file: track.source.display().to_string(),
            stations: track.stations.clone(),
            frames: track.times.len(),
            samples: track.samples.len(),
            masked: track.masked_total(),
            duration_s: track.duration(),
            cycles: track.span() / period_s,
            peak_to_peak_mm: track.peak_to_peak(),
        }
    }
}

/// The whole `fit --json` object.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// The returned gait: within the limits when they are given.
    #[serde(flatten)]
    pub fit: FitSolution,
    /// The best fit ignoring the limits; `null` without limits.
    pub unconstrained: Option<FitSolution>,
    /// Level k of the limits; `null` without limits.
    pub level: Option<f64>,
    /// Loss.
    pub loss: Loss,
    /// Loss scale used (mm); `null` for least squares.
    pub loss_scale_mm: Option<f64>,
    /// Samples weighted by likelihood.
    pub likelihood_weights: bool,
    /// Names of the unknowns held fixed.
    pub fixed: Vec<String>,
    /// Warnings (identifiability, bounds, track).
    pub warnings: Vec<String>,
    /// The track.
    pub track: TrackSummary,
    /// Starts refined by Gauss-Newton.
    pub starts: usize,
    /// Distinct least-squares minima they reached.
    pub minima: usize,
    /// Covariance of the returned gait's inputs, from its interval method
    /// (the bootstrap refits' sample covariance with `--ci bootstrap`,
    /// else Wald's), in file units.
    pub gait_covariance: GaitCovariance,
    /// The probability that the returned gait is feasible under its
    /// uncertainty and the regions' failure strains; `null` without
    /// limits.
    pub feasibility: Option<Feasibility>,
    /// The returned gait's verdict line and its numbers; absent without
    /// limits.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub verdict_line: Option<VerdictLine>,
}

/// A gait covariance in file units (degrees for theta_max and delta,
/// cycles for the phase): `matrix[a][b]` between `names[a]` and
/// `names[b]`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct GaitCovariance {
    /// `theta_max_deg`, `nc`, `ns`, `delta_deg`, `phase`.
    pub names: Vec<String>,
    /// Symmetric, positive semi-definite; zero rows for fixed inputs.
    pub matrix: Vec<Vec<f64>>,
}

impl GaitCovariance {
    /// The file-unit covariance of `u`.
    pub fn new(u: &GaitUncertainty) -> Self {
        let unit = |a: usize| {
            if a == 0 || a == 3 {
                1f64.to_degrees()
            } else {
                1.0
            }
        };
        let cov = u.covariance();
        GaitCovariance {
            names: UNKNOWN_NAMES[..5].iter().map(|s| s.to_string()).collect(),
            matrix: (0..5)
                .map(|a| (0..5).map(|b| cov[a][b] * unit(a) * unit(b)).collect())
                .collect(),
        }
    }

    /// The covariance in internal units (radians), the input of
    /// [`GaitUncertainty::Normal`].
    pub fn internal(&self) -> Vec<Vec<f64>> {
        let unit = |a: usize| {
            if a == 0 || a == 3 {
                1f64.to_radians()
            } else {
                1.0
            }
        };
        (0..5)
            .map(|a| {
                (0..5)
                    .map(|b| self.matrix[a][b] * unit(a) * unit(b))
                    .collect()
            })
            .collect()
    }
}

/// A fit: its report and the gaits it found.
#[derive(Debug, Clone)]
pub struct FitOutcome {
    /// The report.
    pub report: FitReport,
    /// The returned gait (phase wrapped) and its period (s).
    pub gait: Gait,
    /// Period (s) of the returned gait.
    pub period_s: f64,
    /// The unconstrained gait and period, when limits were given.
    pub unconstrained: Option<(Gait, f64)>,
    /// The returned gait's uncertainty: its bootstrap refits with
    /// `--ci bootstrap`, else Normal(gait, Wald covariance); the input of
    /// [`crate::analysis::feasibility::feasible_probability`].
    pub uncertainty: GaitUncertainty,
}

/// Model against data over one gait cycle at each station (the paper's
/// figures 4b and 5b). The cycle fraction of a sample at time t is
/// frac(t / T + phase).
#[derive(Debug, Clone, PartialEq)]
pub struct FitCurves {
    /// Chord stations.
    pub stations: Vec<f64>,
    /// Cycle fraction of each model point, 0..1.
    pub cycle: Vec<f64>,
    /// z / C of the returned fit, per station.
    pub model: Vec<Vec<f64>>,
    /// z / C of the unconstrained fit, per station, when it differs.
    pub unconstrained: Option<Vec<Vec<f64>>>,
    /// Data per station: (cycle fraction, z / C).
    pub data: Vec<Vec<(f64, f64)>>,
    /// Whether the returned fit is the limited one (limits were given).
    pub limited: bool,
    /// The 95% range of z / C over the gait's uncertainty, per station and
    /// model point (2.5% and 97.5% quantiles over [`FitCurves::band_draws`]
    /// gaits); `None` when the gait is exact.
    pub band: Option<Vec<Vec<(f64, f64)>>>,
    /// Where the band's gaits come from, e.g. `256 draws of Normal(gait,
    /// Wald covariance)`.
    pub band_source: String,
}

impl FitCurves {
    /// Curves of `outcome` (from [`fit_track`](super::fit_track) on `skel` and `track`),
    /// `points` model points over the cycle.
    pub fn new(
        skel: &Skeleton,
        track: &Track,
        outcome: &FitOutcome,
        points: usize,
    ) -> Result<Self> {
        let model = TrackModel::new(skel, track, false)?;
        let cycle: Vec<f64> = (0..=points).map(|k| k as f64 / points as f64).collect();
        let (phase, period) = (outcome.gait.phase, outcome.period_s);
        // Cycle fraction u is t / T + phase of the returned fit; another
        // gait is drawn at the same times t = (u - phase) T.
        let curve = |g: &Gait, t: f64| {
            let at: Vec<f64> = cycle.iter().map(|u| (u - phase) * period / t).collect();
            model.curve(&[g.theta_max, g.nc, g.ns, g.delta, g.phase, t], &at)
        };
        let main = curve(&outcome.gait, period)?;
        let unconstrained = match outcome.unconstrained {
            Some((g, t)) if g != outcome.gait || t != period => Some(curve(&g, t)?),
            _ => None,
        };
        let mut data = vec![Vec::new(); track.stations.len()];
        for s in &track.samples {
            let u = (track.times[s.frame] / outcome.period_s + outcome.gait.phase).rem_euclid(1.0);
            data[s.station].push((u, s.z_mm / skel.chord()));
        }
        let draws = gait_points(&outcome.uncertainty, &FitCurves::band_draws())?;
        let band = if draws.len() > 1 {
            let curves = draws
                .par_iter()
                .map(|g| curve(g, period))
                .collect::<Result<Vec<_>>>()?;
            Some(quantile_band(&curves))
        } else {
            None
        };
        let band_source = match &outcome.uncertainty {
            GaitUncertainty::Samples(s) => format!("{} bootstrap refits", s.len()),
            GaitUncertainty::Normal { .. } => format!(
                "{} quasi-random draws of Normal(gait, Wald covariance)",
                draws.len()
            ),
        };
        Ok(FitCurves {
            stations: track.stations.clone(),
            cycle,
            model: main,
            unconstrained,
            data,
            limited: outcome.unconstrained.is_some(),
            band,
            band_source,
        })
    }

    /// The draws of a Normal gait for the band: 4 shifted replicates of 64
    /// Sobol points (enough for 2.5% quantiles to about 0.1 of the band's
    /// width); the period is held at the fit's.
    pub fn band_draws() -> FeasibilitySettings {
        FeasibilitySettings {
            points: 64,
            replicates: 4,
            ..FeasibilitySettings::default()
        }
    }
}

/// Per station and point, the 2.5% and 97.5% quantiles (linear between
/// order statistics) of `curves[draw][station][point]`.
fn quantile_band(curves: &[Vec<Vec<f64>>]) -> Vec<Vec<(f64, f64)>> {
    let n = curves.len();
    let q = |v: &[f64], p: f64| {
        let h = p * (n - 1) as f64;
        let (i, f) = (h.floor() as usize, h.fract());
        v[i] + f * (v[(i + 1).min(n - 1)] - v[i])
    };
    (0..curves[0].len())
        .map(|i| {
            (0..curves[0][i].len())
                .map(|k| {
                    let mut v: Vec<f64> = curves.iter().map(|c| c[i][k]).collect();
                    v.sort_by(f64::total_cmp);
                    (q(&v, 0.025), q(&v, 0.975))
                })
                .collect()
        })
        .collect()
}

impl FitSolution {
    fn lines(&self, fixed: &[String], out: &mut String) {
        use std::fmt::Write as _;
        let ci = [
            self.ci95.theta_max_deg,
            self.ci95.nc,
            self.ci95.ns,
            self.ci95.delta_deg,
            self.ci95.phase,
            self.ci95.period_s,
        ];
        let values = [
            self.theta_max_deg,
            self.nc,
            self.ns,
            self.delta_deg,
            self.phase,
            self.period_s,
        ];
        let units = [" deg", "", "", " deg", " cycles", " s"];
        let _ = writeln!(out, "  95% intervals: {}", self.ci_method.name());
        for j in 0..NX {
            let what = if fixed.iter().any(|f| f == UNKNOWN_NAMES[j]) {
                "(fixed)".to_string()
            } else {
                match ci[j] {
                    Some([lo, hi]) => format!("95% [{lo:.4}, {hi:.4}]"),
                    None => "not identified".into(),
                }
            };
            let _ = writeln!(
                out,
                "  {:<10} {:>10.4}{:<7}  {what}",
                SHORT_NAMES[j], values[j], units[j]
            );
        }
        let _ = write!(
            out,
            "  error: RMS {:.3} mm, nrmse {:.2}% of the data's peak-to-peak (error / amplitude {:.2}%); peak strain {:.2}%",
            self.rmse_mm,
            100.0 * self.nrmse,
            100.0 * self.error_by_amplitude,
            100.0 * self.peak_strain
        );
        match self.feasible {
            Some(true) => {
                let _ = write!(out, "\n  within every limit");
            }
            Some(false) => {
                let _ = write!(out, "\n  NOT within the limits");
            }
            None => {}
        }
        if !self.active_regions.is_empty() {
            let what = if self.feasible == Some(false) {
                "regions at or over their limit"
            } else {
                "binding regions"
            };
            let _ = write!(out, "; {what}: {}", self.active_regions.join(", "));
        }
    }
}

impl FitOutcome {
    /// A human-readable summary.
    pub fn human(&self) -> String {
        let r = &self.report;
        let t = &r.track;
        let mut out = format!(
            "track {}: {} stations, {} frames over {:.4} s ({:.2} cycles), {} usable samples, {} masked\n",
            t.file,
            t.stations.len(),
            t.frames,
            t.duration_s,
            t.cycles,
            t.samples,
            t.masked
        );
        let head = match r.level {
            Some(k) => format!("fit within the strain limits at level k = {k}"),
            None => "fit".to_string(),
        };
        out.push_str(&format!(
            "{head}: status {}, {} iterations, loss {}\n",
            r.fit.status.name(),
            r.fit.iterations,
            r.loss.name()
        ));
        if r.fit.status == FitStatus::Infeasible {
            out.push_str("  NO GAIT WITHIN THE LIMITS WAS FOUND: the gait below is the least violating one and would tear the fin\n");
        }
        r.fit.lines(&r.fixed, &mut out);
        if let Some(u) = &r.unconstrained {
            if u.theta_max_deg != r.fit.theta_max_deg
                || u.nc != r.fit.nc
                || u.ns != r.fit.ns
                || u.delta_deg != r.fit.delta_deg
            {
                out.push_str(&format!(
                    "\nbest fit ignoring the limits: status {}\n",
                    u.status.name()
                ));
                u.lines(&r.fixed, &mut out);
            } else {
                out.push_str("\n(the best fit is within the limits: the limits changed nothing)");
            }
        }
        if let Some(f) = &r.feasibility {
            if let Some(v) = &r.verdict_line {
                out.push('\n');
                out.push_str(&v.verdict_line);
            }
            out.push('\n');
            out.push_str(&f.human());
        }
        out
    }
}
