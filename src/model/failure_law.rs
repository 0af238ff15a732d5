//! The law of a region's failure strain T (issue 27, item 2).
//!
//! A region file states each region's failure strain by its mean, SD and
//! `distribution`; the law is the one of that family with that mean and SD
//! (method of moments), so the file's numbers mean the same thing whatever
//! the family:
//! - `normal`: Normal(mean, SD). Its tail goes below zero: a motionless fin
//!   has a chance Phi(-mean/SD) of tearing. The law of every region file
//!   written before the key existed, and of a region that omits it.
//! - `lognormal`: ln T ~ Normal(mu, sigma) with sigma^2 = ln(1 + (SD/mean)^2),
//!   mu = ln(mean) - sigma^2 / 2. Positive support.
//! - `weibull`: P(T <= x) = 1 - exp(-(x/lambda)^c), the shape c solving
//!   Gamma(1 + 2/c) / Gamma(1 + 1/c)^2 = 1 + (SD/mean)^2 (Brent's method on
//!   ln c), lambda = mean / Gamma(1 + 1/c). Positive support.
//!
//! SD = 0 makes every family the point mass at the mean (fails at a strain
//! at or above it). The verdict at level k compares a peak strain with the
//! law's Phi(-k) quantile: mean - k SD for the Normal (the paper's reading),
//! the median at k = 0 for the others (docs/uncertainty.md).

use crate::model::limits::WEIBULL_CV;
use crate::solvers::bracket::{brent_boundary, Probe};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, LogNormal, Normal, Weibull};
use statrs::function::gamma::ln_gamma;

/// The family of a region's failure-strain law (`distribution =` in a
/// region file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Normal(mean, SD): the reading of a region without the key, so that
    /// files written before it keep their meaning.
    #[default]
    Normal,
    /// Lognormal with that mean and SD: what `raygait limits` writes when
    /// the fits cannot choose (the default for new region files).
    Lognormal,
    /// Weibull (two-parameter, location 0) with that mean and SD.
    Weibull,
}

impl Distribution {
    /// Every family, in the order reports list them.
    pub const ALL: [Distribution; 3] = [
        Distribution::Normal,
        Distribution::Lognormal,
        Distribution::Weibull,
    ];

    /// The family of new region files.
    pub const FOR_NEW_FILES: Distribution = Distribution::Lognormal;

    /// The key's value (`normal`, `lognormal`, `weibull`).
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Normal => "normal",
            Distribution::Lognormal => "lognormal",
            Distribution::Weibull => "weibull",
        }
    }
}

/// A failure-strain law ready to evaluate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FailureLaw {
    /// Normal(mean, sd), sd > 0.
    Normal {
        /// Mean (fraction).
        mean: f64,
        /// SD (fraction), > 0.
        sd: f64,
    },
    /// Lognormal.
    Lognormal(LogNormal),
    /// Weibull.
    Weibull(Weibull),
    /// The point mass at the given strain (SD = 0).
    Point(f64),
}

#[derive(Clone, Copy)]
struct At(f64, f64);

impl Probe for At {
    fn at(&self) -> f64 {
        self.0
    }
    fn value(&self) -> f64 {
        self.1
    }
}

/// ln(Gamma(1 + 2/c) / Gamma(1 + 1/c)^2) = ln(1 + CV^2) of a Weibull of
/// shape c.
fn weibull_log_moment_ratio(c: f64) -> f64 {
    ln_gamma(1.0 + 2.0 / c) - 2.0 * ln_gamma(1.0 + 1.0 / c)
}

/// The Weibull shape whose coefficient of variation is `cv`, if `cv` lies
/// in [`WEIBULL_CV`] (shapes about 0.1 to 1300).
pub fn weibull_shape(cv: f64) -> Option<f64> {
    if !(WEIBULL_CV.0..=WEIBULL_CV.1).contains(&cv) {
        return None;
    }
    let target = cv.mul_add(cv, 1.0).ln();
    // Increasing in t = ln c: the moment ratio falls as the shape grows.
    let h = |t: f64| target - weibull_log_moment_ratio(t.exp());
    let (lo, hi) = ((0.05f64).ln(), (1e4f64).ln());
    let mut probe = |t: f64| -> Result<Option<At>, ()> {
        let v = h(t);
        Ok(v.is_finite().then_some(At(t, v)))
    };
    let (end, _) = brent_boundary(&mut probe, At(lo, h(lo)), At(hi, h(hi)), 1e-14)
        .ok()
        .flatten()?;
    Some(end.at().exp())
}

impl FailureLaw {
    /// The law of `family` with this mean (> 0) and SD (>= 0); `None` for a
    /// Weibull whose SD / mean lies outside [`WEIBULL_CV`] or parameters
    /// the families refuse.
    pub fn new(family: Distribution, mean: f64, sd: f64) -> Option<FailureLaw> {
        if sd == 0.0 {
            return Some(FailureLaw::Point(mean));
        }
        let cv = sd / mean;
        match family {
            Distribution::Normal => Some(FailureLaw::Normal { mean, sd }),
            Distribution::Lognormal => {
                let s2 = cv.mul_add(cv, 1.0).ln();
                LogNormal::new(mean.ln() - 0.5 * s2, s2.sqrt())
                    .ok()
                    .map(FailureLaw::Lognormal)
            }
            Distribution::Weibull => {
                let c = weibull_shape(cv)?;
                let scale = mean / ln_gamma(1.0 + 1.0 / c).exp();
                Weibull::new(c, scale).ok().map(FailureLaw::Weibull)
            }
        }
    }

    /// P(T <= strain): the probability that a link at peak `strain` fails.
    pub fn failure_probability(&self, strain: f64) -> f64 {
        match self {
            FailureLaw::Normal { mean, sd } => {
                0.5 * statrs::function::erf::erfc(
                    -(strain - mean) / (sd * std::f64::consts::SQRT_2),
                )
            }
            FailureLaw::Lognormal(d) => d.cdf(strain),
            FailureLaw::Weibull(d) => d.cdf(strain),
            FailureLaw::Point(m) => f64::from(u8::from(strain >= *m)),
        }
    }

    /// P(T >= peak): the probability that a region at `peak` holds (the
    /// point mass holds at its own value, the verdict's rule).
    pub fn hold_probability(&self, peak: f64) -> f64 {
        match self {
            FailureLaw::Normal { mean, sd } => {
                0.5 * statrs::function::erf::erfc(-(mean - peak) / (sd * std::f64::consts::SQRT_2))
            }
            FailureLaw::Lognormal(d) => d.sf(peak),
            FailureLaw::Weibull(d) => d.sf(peak),
            FailureLaw::Point(m) => f64::from(u8::from(peak <= *m)),
        }
    }

    /// The strain below which T lies with probability `p` in (0, 1); NaN
    /// for any other `p`.
    pub fn quantile(&self, p: f64) -> f64 {
        if !(p > 0.0 && p < 1.0) {
            return f64::NAN;
        }
        match self {
            FailureLaw::Normal { mean, sd } => mean + sd * Normal::standard().inverse_cdf(p),
            FailureLaw::Lognormal(d) => d.inverse_cdf(p),
            FailureLaw::Weibull(d) => d.inverse_cdf(p),
            FailureLaw::Point(m) => *m,
        }
    }
}
