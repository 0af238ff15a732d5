//! The probability that a gait is feasible, under an uncertain gait and
//! uncertain tissue limits (issue 16, part 2).
//!
//! **Model.** The gait g = (theta_max, Nc, Ns, delta, phase) is either
//! Normal(mu, Sigma) (a fit's estimate and covariance; radians and cycles,
//! Sigma positive semi-definite, zero variance for a fixed input) or the
//! empirical distribution of given samples (a bootstrap). Each region r's
//! failure strain T_r follows the law of the region file (Russo et al.
//! 2015, figure 9; `normal`, `lognormal` or `weibull` with the region's
//! mean_r and sd_r, [`crate::model::failure_law`]), one draw per region
//! shared by its links,
//! independent of the gait and of the other regions. The gait is feasible
//! when every link's peak strain (eq. 7, the largest over the cycle) is at
//! most its region's T_r, i.e. when peak_r(g) <= T_r for every region, with
//! peak_r the largest peak strain of r's links.
//!
//! **Estimator (conditional Monte Carlo, Rao-Blackwellised).** Given g the
//! tissue part is exact:
//!
//!   P(feasible | g) = prod_r P(T_r >= peak_r(g))
//!
//! (Phi((mean_r - peak_r) / sd_r) for a Normal; sd_r = 0: the indicator
//! peak_r <= mean_r), so only the gait is sampled:
//! p = E_g[P(feasible | g)]. Its variance is never above that of counting
//! joint draws, and p is exact when the gait is (Sigma = 0 or one sample).
//! A Normal gait is drawn by randomised quasi-Monte Carlo: the first
//! `points` of a Sobol sequence (Joe-Kuo D6) in as many dimensions as
//! Sigma has rank, shifted modulo 1 by a seeded uniform vector (one per
//! replicate), mapped through the inverse normal CDF and g = mu + L z with
//! L L' = Sigma from the symmetric eigen-decomposition (L = V sqrt(Lambda),
//! negative rounding eigenvalues set to 0). The estimate is the mean of the
//! `replicates` shifted estimates and its standard error their sample SD
//! over sqrt(replicates) (Owen 2013, "Monte Carlo theory, methods and
//! examples", ch. 17). For given samples it is their mean and SD/sqrt(n).
//!
//! **Which region fails first.** In a joint draw (g, T), region r has
//! failed when peak_r(g) > T_r. Among the failed regions the one that fails
//! first is the one with the largest ratio peak_r / T_r, the region that
//! would break first if the strains were raised in proportion from zero; a
//! draw T_r <= 0 (a Normal region with no strength, probability
//! Phi(-mean_r/sd_r); never under the positive laws) counts as failing
//! before any with T_r > 0, the lowest T_r first. The
//! probabilities of failing first therefore sum to the probability that some
//! region fails, 1 - p up to Monte Carlo error. They are estimated by
//! `tissue_draws` seeded draws of T (inverse CDF of one uniform per region)
//! at every gait point, with the
//! same replicate SE; an exact gait is evaluated once and given
//! `tissue_draws * points` draws in each of `replicates` keyed groups.
//! Each region also reports the probability that it holds,
//! E_g[P(T_r >= peak_r(g))].
//!
//! **The level-k verdict as a special case.** Under an exact gait the
//! verdict at level k ([`Verdict`] with [`Limits::new`]`(skel, set, k)`)
//! calls region r feasible iff peak_r is at most the Phi(-k) quantile of
//! T_r (mean_r - k sd_r for a Normal), i.e. iff the region's own
//! probability of holding, P(T_r >= peak_r), is at least Phi(k). It speaks of one region at a time; `feasible_probability`
//! is the probability that all hold at once.
//!
//! [`Verdict`]: crate::model::regions::Verdict
//! [`Limits::new`]: crate::model::regions::Limits::new

use crate::error::{Error, Result};
use crate::model::gait::{Gait, MAX_PHASE_CYCLES, MAX_WAVE_NUMBER, N_PARAMS, PARAM_NAMES};
use crate::model::kinematics::{evaluate, Workspace};
use crate::model::regions::{
    failure_probability, laws, Assignment, Distribution, FailureLaw, RegionSet,
};
use crate::model::skeleton::Skeleton;
use crate::solvers::rng::SplitMix64;
use nalgebra::{SMatrix, SymmetricEigen};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sobol::params::JoeKuoD6;
use sobol::Sobol;
use statrs::distribution::{ContinuousCDF, Normal};

/// How uncertain the gait is.
#[derive(Debug, Clone, PartialEq)]
pub enum GaitUncertainty {
    /// Normal(mean, cov). `cov` is 5 x 5 in the order of
    /// [`PARAM_NAMES`], in radians (theta_max, delta) and cycles (phase):
    /// symmetric, positive semi-definite; a zero row and column fixes that
    /// input.
    Normal {
        /// The mean gait.
        mean: Gait,
        /// The covariance, row by row.
        cov: Vec<Vec<f64>>,
    },
    /// Equally weighted gait samples (at least one), e.g. bootstrap refits.
    Samples(Vec<Gait>),
}

impl GaitUncertainty {
    /// The covariance of the gait (5 x 5, order and units of
    /// [`PARAM_NAMES`], radians inside): `cov` itself, or the sample
    /// covariance (n - 1 divisor; zero for one sample).
    pub fn covariance(&self) -> Vec<Vec<f64>> {
        match self {
            GaitUncertainty::Normal { cov, .. } => cov.clone(),
            GaitUncertainty::Samples(s) => {
                let x: Vec<[f64; N_PARAMS]> = s.iter().map(Gait::to_array).collect();
                let n = x.len().max(1) as f64;
                let mean: [f64; N_PARAMS] =
                    std::array::from_fn(|a| x.iter().map(|v| v[a]).sum::<f64>() / n);
                let div = (x.len().max(2) - 1) as f64;
                (0..N_PARAMS)
                    .map(|a| {
                        (0..N_PARAMS)
                            .map(|b| {
                                x.iter()
                                    .map(|v| (v[a] - mean[a]) * (v[b] - mean[b]))
                                    .sum::<f64>()
                                    / div
                            })
                            .collect()
                    })
                    .collect()
            }
        }
    }
}

/// Settings of [`feasible_probability`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeasibilitySettings {
    /// Sobol points per replicate (>= 1; a power of two keeps the net
    /// balanced). Unused for given samples.
    pub points: usize,
    /// Randomly shifted replicates (>= 2: their spread is the SE). Unused
    /// for given samples.
    pub replicates: usize,
    /// Tissue draws per gait point for the fails-first probabilities (>= 1).
    pub tissue_draws: usize,
    /// Seed of the shifts and of the tissue draws.
    pub seed: u64,
}

impl Default for FeasibilitySettings {
    fn default() -> Self {
        FeasibilitySettings {
            points: 256,
            replicates: 8,
            tissue_draws: 16,
            seed: 1,
        }
    }
}

impl FeasibilitySettings {
    fn validate(&self) -> Result<()> {
        if self.points == 0 {
            return Err(Error::setting("points", "at least one Sobol point"));
        }
        if self.replicates < 2 {
            return Err(Error::setting(
                "replicates",
                "at least 2 shifted replicates: their spread is the Monte Carlo error",
            ));
        }
        if self.tissue_draws == 0 {
            return Err(Error::setting("tissue_draws", "at least one tissue draw"));
        }
        Ok(())
    }
}

/// One region's part of a [`Feasibility`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionFeasibility {
    /// Region name.
    pub name: String,
    /// Links in the region.
    pub links: usize,
    /// The law of its failure strain.
    pub distribution: Distribution,
    /// Probability that the region holds, E_g[P(T >= peak)].
    pub holds_probability: f64,
    /// Monte Carlo standard error of `holds_probability`.
    pub holds_probability_se: f64,
    /// Probability that this region fails first (module doc), joint draws.
    pub fails_first_probability: f64,
    /// Monte Carlo standard error of `fails_first_probability`.
    pub fails_first_probability_se: f64,
}

/// The probability that a gait is feasible, with its Monte Carlo error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Feasibility {
    /// P(every link's peak strain <= its region's failure strain).
    pub feasible_probability: f64,
    /// Its Monte Carlo standard error (0 when the gait is exact).
    pub feasible_probability_se: f64,
    /// `sobol-rqmc`, `samples` or `exact` (zero covariance).
    pub method: String,
    /// Gait evaluations spent.
    pub gait_evaluations: usize,
    /// Dimensions sampled: the rank of the covariance (0 for samples).
    pub sampled_dimensions: usize,
    /// Per region, in the order of the region file.
    pub regions: Vec<RegionFeasibility>,
}

impl Feasibility {
    /// A short human-readable account: the probability with its error,
    /// and the regions most likely to fail first.
    pub fn human(&self) -> String {
        let mut out = format!(
            "feasible_probability {:.4} +- {:.4} (Monte Carlo SE; {}, {} gait evaluations)",
            self.feasible_probability,
            self.feasible_probability_se,
            self.method,
            self.gait_evaluations
        );
        let mut first: Vec<&RegionFeasibility> = self.regions.iter().collect();
        first.sort_by(|a, b| {
            b.fails_first_probability
                .total_cmp(&a.fails_first_probability)
        });
        for r in first
            .iter()
            .take(3)
            .filter(|r| r.fails_first_probability > 0.0)
        {
            out.push_str(&format!(
                "\n  region {} fails first with probability {:.4} +- {:.4}",
                r.name, r.fails_first_probability, r.fails_first_probability_se
            ));
        }
        out
    }
}

/// Probability that a threshold ~ Normal(mean, sd) is at least `peak`:
/// the same law as [`failure_probability`], mirrored, so that sd = 0 gives
/// the indicator peak <= mean, the verdict's own rule.
///
/// ```
/// use raygait::analysis::feasibility::hold_probability;
/// // sd = 0 is the verdict's own rule.
/// assert_eq!(hold_probability(0.09, 0.10, 0.0), 1.0);
/// assert_eq!(hold_probability(0.11, 0.10, 0.0), 0.0);
/// // One SD under the mean holds with probability Phi(1) = 0.841345.
/// assert!((hold_probability(0.08, 0.10, 0.02) - 0.841_344_746).abs() < 1e-8);
/// ```
pub fn hold_probability(peak: f64, mean: f64, sd: f64) -> f64 {
    failure_probability(-peak, -mean, sd)
}

/// The probability that the gait is feasible on `skel` under the limits of
/// `set` (see the module doc for the model and the estimator).
///
/// `ws` fixes the sampling of the cycle (e.g. [`Workspace::uniform`] at 100
/// steps); it is cloned once per worker thread and left unchanged. Errors:
/// a covariance that is not 5 x 5, not finite, not symmetric (relative
/// 1e-9), with a negative variance or not positive semi-definite; no
/// samples; bad settings; a region set that misses the fin; a drawn gait
/// outside the model (|theta_max| or |delta| beyond 90 degrees). Never a
/// non-finite probability.
///
/// ```
/// use raygait::analysis::feasibility::{feasible_probability, FeasibilitySettings, GaitUncertainty};
/// use raygait::model::gait::{Gait, COWNOSE_TABLE1};
/// use raygait::model::kinematics::{EvalOptions, Workspace};
/// use raygait::model::regions::RegionSet;
/// use raygait::io::skeleton::read_skeleton;
/// use raygait::model::skeleton::SkeletonOptions;
/// use std::path::Path;
/// let root = Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
/// let set = RegionSet::read(&root.join("data/regions/cownose.toml"))?;
/// let ws = Workspace::uniform(&skel, 100, EvalOptions::default())?;
/// // Table 1's gait, theta_max known to +-0.1 deg (1 SD), Nc to +-0.02.
/// let mut cov = vec![vec![0.0; 5]; 5];
/// cov[0][0] = 0.1_f64.to_radians().powi(2);
/// cov[1][1] = 0.02 * 0.02;
/// let gait = GaitUncertainty::Normal { mean: Gait::from(COWNOSE_TABLE1), cov };
/// let f = feasible_probability(&skel, &ws, &set, &gait, &FeasibilitySettings::default())?;
/// assert!(f.feasible_probability > 0.0 && f.feasible_probability < 1.0);
/// assert!(f.feasible_probability_se < 0.01);
/// let first: f64 = f.regions.iter().map(|r| r.fails_first_probability).sum();
/// assert!((first - (1.0 - f.feasible_probability)).abs() < 0.05);
/// # Ok::<(), raygait::error::Error>(())
/// ```
pub fn feasible_probability(
    skel: &Skeleton,
    ws: &Workspace,
    set: &RegionSet,
    gait: &GaitUncertainty,
    settings: &FeasibilitySettings,
) -> Result<Feasibility> {
    settings.validate()?;
    set.validate()?;
    let assignment = Assignment::new(skel, set)?;
    let laws = laws(set);
    let ctx = Context {
        skel,
        set,
        laws: &laws,
        region_of: &assignment.region_of,
        tissue_draws: settings.tissue_draws,
        seed: settings.seed,
    };
    let (method, dims, groups, draws) = match gait {
        GaitUncertainty::Normal { mean, cov } => {
            mean.validate()?;
            let offsets = GaitOffsets::normal(cov, settings)?;
            let draws = offsets.around(mean);
            if offsets.dims == 0 {
                ("exact", 0, 1, draws)
            } else {
                ("sobol-rqmc", offsets.dims, offsets.groups, draws)
            }
        }
        GaitUncertainty::Samples(s) if s.is_empty() => {
            return Err(Error::setting("gait samples", "no gait samples given"));
        }
        GaitUncertainty::Samples(s) => ("samples", 0, s.len(), s.clone()),
    };
    let (outs, groups) = if method == "exact" {
        // One gait: evaluate it once, and give the fails-first counts as
        // many tissue draws (in `replicates` keyed groups, for their SE)
        // as a sampled gait would get.
        let peak = ctx.peaks(&mut ws.clone(), &draws[0])?;
        let many = Context {
            tissue_draws: settings.tissue_draws * settings.points,
            ..ctx
        };
        let outs: Vec<Vec<f64>> = (0..settings.replicates as u64)
            .into_par_iter()
            .map(|i| many.outputs(&peak, i))
            .collect();
        (outs, settings.replicates)
    } else {
        let outs = draws
            .par_iter()
            .enumerate()
            .map_init(|| ws.clone(), |w, (i, g)| ctx.point(w, g, i as u64))
            .collect::<Result<Vec<Vec<f64>>>>()?;
        (outs, groups)
    };
    let mut summary = summarise(&outs, groups);
    if method == "exact" {
        // The probabilities of holding are exact: only the fails-first
        // counts were sampled.
        for (k, s) in summary.iter_mut().enumerate().take(1 + set.regions.len()) {
            *s = (outs[0][k], 0.0);
        }
    }
    let nr = set.regions.len();
    let mut links = vec![0; nr];
    for &r in &assignment.region_of {
        links[r] += 1;
    }
    let finite = |(v, se): (f64, f64), what: &str| -> Result<(f64, f64)> {
        if v.is_finite() && se.is_finite() {
            Ok((v.clamp(0.0, 1.0), se))
        } else {
            Err(Error::setting(
                what,
                "the estimate is not a finite number (non-finite strains)",
            ))
        }
    };
    let (p, se) = finite(summary[0], "feasible_probability")?;
    let regions = set
        .regions
        .iter()
        .enumerate()
        .map(|(r, reg)| {
            let hold = finite(summary[1 + r], "holds_probability")?;
            let first = finite(summary[1 + nr + r], "fails_first_probability")?;
            Ok(RegionFeasibility {
                name: reg.name.clone(),
                links: links[r],
                distribution: reg.distribution,
                holds_probability: hold.0,
                holds_probability_se: hold.1,
                fails_first_probability: first.0,
                fails_first_probability_se: first.1,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Feasibility {
        feasible_probability: p,
        feasible_probability_se: se,
        method: method.to_string(),
        gait_evaluations: draws.len(),
        sampled_dimensions: dims,
        regions,
    })
}

/// The gait points [`feasible_probability`] evaluates for `gait` under
/// `settings`: the given samples, or the shifted Sobol draws of the Normal
/// gait (the mean alone when the covariance is zero), for other estimates
/// over the same uncertainty (e.g. the fit figure's band). Errors as
/// [`feasible_probability`] for the gait and the settings.
pub fn gait_points(gait: &GaitUncertainty, settings: &FeasibilitySettings) -> Result<Vec<Gait>> {
    settings.validate()?;
    match gait {
        GaitUncertainty::Normal { mean, cov } => {
            mean.validate()?;
            Ok(GaitOffsets::normal(cov, settings)?.around(mean))
        }
        GaitUncertainty::Samples(s) if s.is_empty() => {
            Err(Error::setting("gait samples", "no gait samples given"))
        }
        GaitUncertainty::Samples(s) => Ok(s.clone()),
    }
}

/// What every gait point needs besides its workspace.
struct Context<'a> {
    skel: &'a Skeleton,
    set: &'a RegionSet,
    laws: &'a [FailureLaw],
    region_of: &'a [usize],
    tissue_draws: usize,
    seed: u64,
}

impl Context<'_> {
    /// One gait point's outputs: [P(feasible | g), P(r holds | g) per
    /// region, fraction of tissue draws in which r fails first per region].
    fn point(&self, ws: &mut Workspace, g: &Gait, index: u64) -> Result<Vec<f64>> {
        let peak = self.peaks(ws, g)?;
        Ok(self.outputs(&peak, index))
    }

    /// The largest peak strain of each region's links at gait `g`.
    fn peaks(&self, ws: &mut Workspace, g: &Gait) -> Result<Vec<f64>> {
        evaluate(self.skel, ws, g)?;
        let mut peak = vec![f64::NEG_INFINITY; self.set.regions.len()];
        for (l, &r) in self.region_of.iter().enumerate() {
            peak[r] = peak[r].max(ws.peak_strain(l));
        }
        Ok(peak)
    }

    /// P(feasible | g) = prod_r P(T_r >= peak_r).
    fn all_hold(&self, peak: &[f64]) -> f64 {
        self.laws
            .iter()
            .zip(peak)
            .map(|(law, &p)| law.hold_probability(p))
            .product()
    }

    /// The outputs of [`Context::point`] from the region peaks, tissue
    /// draws keyed by `index`.
    fn outputs(&self, peak: &[f64], index: u64) -> Vec<f64> {
        let nr = self.laws.len();
        let mut out = vec![0.0; 1 + 2 * nr];
        out[0] = self.all_hold(peak);
        for (r, law) in self.laws.iter().enumerate() {
            out[1 + r] = law.hold_probability(peak[r]);
        }
        // Streams keyed by the point, not the thread: results do not
        // depend on how rayon splits the work.
        let mut rng = SplitMix64::keyed(self.seed, index);
        let weight = 1.0 / self.tissue_draws as f64;
        for _ in 0..self.tissue_draws {
            let mut first: Option<(usize, f64)> = None;
            for (r, law) in self.laws.iter().enumerate() {
                let t = law.quantile(open_unit(&mut rng));
                if peak[r] > t && first.is_none_or(|(q, tq)| earlier(peak[r], t, peak[q], tq)) {
                    first = Some((r, t));
                }
            }
            if let Some((r, _)) = first {
                out[1 + nr + r] += weight;
            }
        }
        out
    }
}

/// Whether a failed region with peak `pa` and threshold `ta` fails before
/// one with `pb`, `tb`: any non-positive threshold before a positive one
/// (the lower first), else the larger peak / threshold.
fn earlier(pa: f64, ta: f64, pb: f64, tb: f64) -> bool {
    match (ta > 0.0, tb > 0.0) {
        (false, false) => ta < tb,
        (false, true) => true,
        (true, false) => false,
        (true, true) => pa / ta > pb / tb,
    }
}

/// A uniform in the open interval (0, 1).
fn open_unit(rng: &mut SplitMix64) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// Means and standard errors of each output over `groups` equal groups of
/// consecutive points (replicates; or single samples).
fn summarise(outs: &[Vec<f64>], groups: usize) -> Vec<(f64, f64)> {
    let width = outs.first().map_or(0, Vec::len);
    let size = outs.len() / groups;
    (0..width)
        .map(|k| {
            let means: Vec<f64> = outs
                .chunks(size)
                .map(|c| c.iter().map(|o| o[k]).sum::<f64>() / size as f64)
                .collect();
            let m = means.iter().sum::<f64>() / groups as f64;
            let se = if groups > 1 {
                let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (groups - 1) as f64;
                (var / groups as f64).sqrt()
            } else {
                0.0
            };
            (m, se)
        })
        .collect()
}

/// Columns of L with L L' = cov, one per positive eigenvalue (empty when
/// cov = 0). Refuses what the doc of [`feasible_probability`] lists.
fn psd_factor(cov: &[Vec<f64>]) -> Result<Vec<[f64; N_PARAMS]>> {
    let bad = |why: String| Error::setting("covariance", why);
    let cols = cov.iter().map(Vec::len).max().unwrap_or(0);
    if cov.len() != N_PARAMS || cov.iter().any(|row| row.len() != N_PARAMS) {
        return Err(bad(format!(
            "must be {N_PARAMS} x {N_PARAMS} ({}), got {} rows of up to {cols} values",
            PARAM_NAMES.join(", "),
            cov.len()
        )));
    }
    let m = SMatrix::<f64, N_PARAMS, N_PARAMS>::from_fn(|i, j| cov[i][j]);
    if let Some((i, j)) = (0..N_PARAMS)
        .flat_map(|i| (0..N_PARAMS).map(move |j| (i, j)))
        .find(|&(i, j)| !m[(i, j)].is_finite())
    {
        return Err(bad(format!(
            "entry ({}, {}) is {}, not a finite number",
            PARAM_NAMES[i],
            PARAM_NAMES[j],
            m[(i, j)]
        )));
    }
    if let Some(i) = (0..N_PARAMS).find(|&i| m[(i, i)] < 0.0) {
        return Err(bad(format!(
            "the variance of {} is negative ({})",
            PARAM_NAMES[i],
            m[(i, i)]
        )));
    }
    let scale = m.amax();
    for i in 0..N_PARAMS {
        for j in 0..i {
            if (m[(i, j)] - m[(j, i)]).abs() > 1e-9 * scale {
                return Err(bad(format!(
                    "not symmetric: ({a}, {b}) = {} but ({b}, {a}) = {}",
                    m[(i, j)],
                    m[(j, i)],
                    a = PARAM_NAMES[i],
                    b = PARAM_NAMES[j]
                )));
            }
        }
    }
    let right = std::f64::consts::FRAC_PI_2;
    let widest = [
        right,
        MAX_WAVE_NUMBER,
        MAX_WAVE_NUMBER,
        right,
        MAX_PHASE_CYCLES,
    ];
    if let Some(i) = (0..N_PARAMS).find(|&i| m[(i, i)].sqrt() > widest[i]) {
        let (deg, unit) = if i == 0 || i == 3 {
            (1f64.to_degrees(), " deg")
        } else {
            (1.0, "")
        };
        return Err(bad(format!(
            "the standard deviation of {name} is {:e}{unit}, wider than the model's whole domain (|{name}| <= {}{unit}): its draws would leave the model",
            m[(i, i)].sqrt() * deg,
            widest[i] * deg,
            name = PARAM_NAMES[i],
        )));
    }
    if scale == 0.0 {
        return Ok(Vec::new());
    }
    let eig = SymmetricEigen::new(m);
    let top = eig.eigenvalues.max();
    let low = eig.eigenvalues.min();
    if low < -1e-9 * top {
        return Err(bad(format!(
            "not positive semi-definite: eigenvalue {low:e} (largest {top:e})"
        )));
    }
    Ok((0..N_PARAMS)
        .filter(|&k| eig.eigenvalues[k] > 1e-12 * top)
        .map(|k| {
            let s = eig.eigenvalues[k].sqrt();
            std::array::from_fn(|i| eig.eigenvectors[(i, k)] * s)
        })
        .collect())
}

/// The offsets g - mean of the gait points [`feasible_probability`] draws
/// for a Normal(mean, cov) gait: `replicates` shifted copies of the first
/// `points` Sobol points mapped to Normal(0, L L'); one zero offset when L
/// is empty. They do not depend on the mean, so the same draws serve every
/// mean (common random numbers, [`CommonDraws`]).
struct GaitOffsets {
    offsets: Vec<[f64; N_PARAMS]>,
    /// Replicates (1 when exact).
    groups: usize,
    /// The rank of the covariance.
    dims: usize,
}

impl GaitOffsets {
    fn normal(cov: &[Vec<f64>], s: &FeasibilitySettings) -> Result<GaitOffsets> {
        let factor = psd_factor(cov)?;
        let dims = factor.len();
        if dims == 0 {
            return Ok(GaitOffsets {
                offsets: vec![[0.0; N_PARAMS]],
                groups: 1,
                dims,
            });
        }
        let params = JoeKuoD6::minimal();
        let net: Vec<Vec<f64>> = Sobol::<f64>::new(dims, &params).take(s.points).collect();
        let normal = Normal::standard();
        let mut rng = SplitMix64(s.seed);
        let mut offsets = Vec::with_capacity(s.replicates * net.len());
        for _ in 0..s.replicates {
            let shift: Vec<f64> = (0..dims).map(|_| open_unit(&mut rng)).collect();
            for u in &net {
                let mut x = [0.0; N_PARAMS];
                for (d, col) in factor.iter().enumerate() {
                    let v = (u[d] + shift[d])
                        .fract()
                        .clamp(1e-300, 1.0 - f64::EPSILON / 2.0);
                    let z = normal.inverse_cdf(v);
                    for (xi, ci) in x.iter_mut().zip(col) {
                        *xi += ci * z;
                    }
                }
                offsets.push(x);
            }
        }
        Ok(GaitOffsets {
            offsets,
            groups: s.replicates,
            dims,
        })
    }

    /// The gait points about `mean`.
    fn around(&self, mean: &Gait) -> Vec<Gait> {
        let mu = mean.to_array();
        self.offsets
            .iter()
            .map(|o| Gait::from_array(std::array::from_fn(|i| mu[i] + o[i])))
            .collect()
    }
}

/// The Normal-gait estimate of [`feasible_probability`] prepared once for
/// many means: the covariance's draws are fixed (common random numbers), so
/// the probability at mean m is the same deterministic function of m at
/// every call, and equal to what [`feasible_probability`] returns for
/// `GaitUncertainty::Normal { mean: m, cov }` with the same settings.
/// Searches over the mean (e.g. `maxamp --confidence`) then see a smooth
/// function, not Monte Carlo noise.
pub struct CommonDraws<'a> {
    skel: &'a Skeleton,
    set: &'a RegionSet,
    laws: Vec<FailureLaw>,
    region_of: Vec<usize>,
    offsets: GaitOffsets,
}

impl<'a> CommonDraws<'a> {
    /// The draws of Normal(., `cov`) under `settings` on `skel` with the
    /// limits of `set`. Errors as [`feasible_probability`] for the
    /// covariance, the settings and the region set.
    pub fn new(
        skel: &'a Skeleton,
        set: &'a RegionSet,
        cov: &[Vec<f64>],
        settings: &FeasibilitySettings,
    ) -> Result<CommonDraws<'a>> {
        settings.validate()?;
        set.validate()?;
        Ok(CommonDraws {
            skel,
            set,
            laws: laws(set),
            region_of: Assignment::new(skel, set)?.region_of,
            offsets: GaitOffsets::normal(cov, settings)?,
        })
    }

    /// Gait points per estimate (1 when exact).
    pub fn points(&self) -> usize {
        self.offsets.offsets.len()
    }

    /// `feasible_probability` and its Monte Carlo standard error (0 when
    /// exact) for the gait Normal(`mean`, cov), without the per-region
    /// parts; `ws` as for [`feasible_probability`]. Errors: an invalid
    /// mean, a drawn gait outside the model, a non-finite estimate.
    pub fn probability(&self, ws: &Workspace, mean: &Gait) -> Result<(f64, f64)> {
        mean.validate()?;
        let ctx = Context {
            skel: self.skel,
            set: self.set,
            laws: &self.laws,
            region_of: &self.region_of,
            tissue_draws: 1,
            seed: 0,
        };
        let holds = self
            .offsets
            .around(mean)
            .par_iter()
            .map_init(
                || ws.clone(),
                |w, g| Ok(vec![ctx.all_hold(&ctx.peaks(w, g)?)]),
            )
            .collect::<Result<Vec<Vec<f64>>>>()?;
        let (p, se) = summarise(&holds, self.offsets.groups)[0];
        if p.is_finite() && se.is_finite() {
            Ok((p.clamp(0.0, 1.0), se))
        } else {
            Err(Error::setting(
                "feasible_probability",
                "the estimate is not a finite number (non-finite strains)",
            ))
        }
    }
}
