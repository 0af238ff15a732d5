//! Maximum-likelihood fits of the failure-strain law (issue 27, item 2).
//!
//! Each region's failure strains x_1..x_n (n >= 2, not all equal, all > 0)
//! are fitted by each family of [`Distribution`]:
//! - normal: mu = mean(x), sigma^2 = sum (x - mu)^2 / n;
//!   log L = -n/2 ln(2 pi sigma^2) - n/2.
//! - lognormal: with y = ln x, mu = mean(y), sigma^2 = sum (y - mu)^2 / n;
//!   log L = -sum y - n/2 ln(2 pi sigma^2) - n/2.
//! - weibull (location 0, as SciPy's `weibull_min.fit(x, floc=0)`): the
//!   shape c solves sum x^c ln x / sum x^c - 1/c - mean(ln x) = 0 (one
//!   root, found by Brent's method on ln c), the scale is
//!   lambda = (sum x^c / n)^(1/c); log L = n ln c - n c ln lambda
//!   + (c - 1) sum ln x - n.
//!
//! AIC = 2 * 2 - 2 log L per region (two parameters each). A species'
//! family is the one with the lowest AIC summed over its fitted regions
//! (one law for the whole fin: four or five samples per region cannot
//! tell the families apart one region at a time); with no region fitted
//! it is [`Distribution::FOR_NEW_FILES`]. The region file then states each
//! region by the mean and SD of its fitted law, which the reader turns back
//! into the same law ([`crate::model::failure_law`]); the Normal keeps the
//! sample mean and SD (n - 1), as the paper reports them.

use crate::model::failure_law::Distribution;
use crate::solvers::bracket::{brent_boundary, Probe};
use serde::Serialize;
use statrs::function::gamma::ln_gamma;

/// One family's fit to one region.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LawFit {
    /// The family.
    pub distribution: Distribution,
    /// The maximum of the log-likelihood.
    pub log_likelihood: f64,
    /// Akaike's criterion, 4 - 2 log L.
    pub aic: f64,
    /// The first parameter: mu (normal, lognormal: of ln x) or the shape c
    /// (weibull).
    pub param_1: f64,
    /// The second: sigma (normal: MLE, n denominator; lognormal: of ln x)
    /// or the scale lambda (weibull, fraction).
    pub param_2: f64,
    /// The mean the region file gets (fraction).
    pub mean: f64,
    /// The SD the region file gets (fraction).
    pub sd: f64,
}

/// One family summed over a species' fitted regions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FamilyFit {
    /// The family.
    pub distribution: Distribution,
    /// Sum of the regions' maximised log-likelihoods.
    pub log_likelihood: f64,
    /// Sum of the regions' AIC.
    pub aic: f64,
    /// Regions fitted (n >= 2, not all equal).
    pub regions: usize,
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

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// Mean and MLE SD (n denominator).
fn mean_sd_mle(xs: &[f64]) -> (f64, f64) {
    let m = mean(xs);
    let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / xs.len() as f64;
    (m, v.sqrt())
}

/// The log-likelihood of a Weibull(shape `c`, scale `scale`) at `xs`.
pub fn weibull_log_likelihood(xs: &[f64], c: f64, scale: f64) -> f64 {
    xs.iter()
        .map(|&x| c.ln() - scale.ln() + (c - 1.0) * (x / scale).ln() - (x / scale).powf(c))
        .sum()
}

/// The Weibull MLE (shape, scale) of `xs` (> 0, not all equal).
fn weibull_mle(xs: &[f64]) -> Option<(f64, f64)> {
    // u = ln x - mean(ln x) keeps x^c within range for any shape tried.
    let logs: Vec<f64> = xs.iter().map(|x| x.ln()).collect();
    let lbar = mean(&logs);
    let u: Vec<f64> = logs.iter().map(|l| l - lbar).collect();
    let top = u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let g = |t: f64| {
        let c = t.exp();
        let w: Vec<f64> = u.iter().map(|ui| (c * (ui - top)).exp()).collect();
        let sw: f64 = w.iter().sum();
        w.iter().zip(&u).map(|(wi, ui)| wi * ui).sum::<f64>() / sw - 1.0 / c
    };
    let (lo, hi) = ((1e-3f64).ln(), (1e5f64).ln());
    let mut probe = |t: f64| -> Result<Option<At>, ()> {
        let v = g(t);
        Ok(v.is_finite().then_some(At(t, v)))
    };
    let (a, b) = (At(lo, g(lo)), At(hi, g(hi)));
    if !(a.1 <= 0.0 && b.1 > 0.0) {
        return None;
    }
    let (end, _) = brent_boundary(&mut probe, a, b, 1e-13).ok().flatten()?;
    let c = end.at().exp();
    let s = u.iter().map(|ui| (c * (ui - top)).exp()).sum::<f64>() / xs.len() as f64;
    let scale = (lbar + top + s.ln() / c).exp();
    Some((c, scale))
}

/// The maximum-likelihood fit of `family` to `xs`; `None` unless there are
/// at least two values, not all equal, all finite and > 0.
pub fn fit(family: Distribution, xs: &[f64]) -> Option<LawFit> {
    let n = xs.len() as f64;
    if xs.len() < 2 || xs.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return None;
    }
    if xs.iter().all(|x| *x == xs[0]) {
        return None;
    }
    let half_log_2pi = 0.5 * (2.0 * std::f64::consts::PI).ln();
    let (log_likelihood, p1, p2, m, sd) = match family {
        Distribution::Normal => {
            let (mu, s) = mean_sd_mle(xs);
            let ll = -n * (half_log_2pi + s.ln()) - 0.5 * n;
            (ll, mu, s, mu, s * (n / (n - 1.0)).sqrt())
        }
        Distribution::Lognormal => {
            let ys: Vec<f64> = xs.iter().map(|x| x.ln()).collect();
            let (mu, s) = mean_sd_mle(&ys);
            let ll = -ys.iter().sum::<f64>() - n * (half_log_2pi + s.ln()) - 0.5 * n;
            let m = (mu + 0.5 * s * s).exp();
            (ll, mu, s, m, m * (s * s).exp_m1().sqrt())
        }
        Distribution::Weibull => {
            let (c, scale) = weibull_mle(xs)?;
            let g1 = ln_gamma(1.0 + 1.0 / c);
            let g2 = ln_gamma(1.0 + 2.0 / c);
            let m = scale * g1.exp();
            let sd = m * (g2 - 2.0 * g1).exp_m1().sqrt();
            (weibull_log_likelihood(xs, c, scale), c, scale, m, sd)
        }
    };
    [log_likelihood, p1, p2, m, sd]
        .iter()
        .all(|v| v.is_finite())
        .then_some(LawFit {
            distribution: family,
            log_likelihood,
            aic: 4.0 - 2.0 * log_likelihood,
            param_1: p1,
            param_2: p2,
            mean: m,
            sd,
        })
}

/// Every family's fit to `xs` (empty when it cannot be fitted, see [`fit`];
/// all three or none).
pub fn fits(xs: &[f64]) -> Vec<LawFit> {
    let all: Vec<LawFit> = Distribution::ALL
        .iter()
        .filter_map(|&d| fit(d, xs))
        .collect();
    if all.len() == Distribution::ALL.len() {
        all
    } else {
        Vec::new()
    }
}

/// Each family summed over the regions' fits (`per_region`, one list per
/// region, each empty or holding all three), and the family with the
/// lowest summed AIC ([`Distribution::FOR_NEW_FILES`] when no region was
/// fitted).
pub fn choose(per_region: &[&[LawFit]]) -> (Vec<FamilyFit>, Distribution) {
    let families: Vec<FamilyFit> = Distribution::ALL
        .iter()
        .map(|&d| {
            let mine: Vec<&LawFit> = per_region
                .iter()
                .flat_map(|f| f.iter().filter(|x| x.distribution == d))
                .collect();
            FamilyFit {
                distribution: d,
                log_likelihood: mine.iter().map(|f| f.log_likelihood).sum(),
                aic: mine.iter().map(|f| f.aic).sum(),
                regions: mine.len(),
            }
        })
        .collect();
    let chosen = families
        .iter()
        .filter(|f| f.regions > 0)
        .min_by(|a, b| a.aic.total_cmp(&b.aic))
        .map_or(Distribution::FOR_NEW_FILES, |f| f.distribution);
    (families, chosen)
}

/// The lines that report the families' fits and the choice (region file
/// header and terminal).
pub fn fit_lines(families: &[FamilyFit], chosen: Distribution) -> Vec<String> {
    let regions = families.first().map_or(0, |f| f.regions);
    if regions == 0 {
        return vec![format!(
            "No region has two distinct samples to fit a law to: {} (the default for new files).",
            chosen.name()
        )];
    }
    let mut out = vec![format!(
        "Maximum-likelihood fits of the failure strain, per region, summed over {regions} regions:"
    )];
    for f in families {
        out.push(format!(
            "  {:<9} log L = {:.3}, AIC = {:.3}",
            f.distribution.name(),
            f.log_likelihood,
            f.aic
        ));
    }
    out.push(format!(
        "Law written: {} (lowest AIC); each region's mean and SD are those of its fitted law.",
        chosen.name()
    ));
    out
}
