//! The statistics Russo et al. (2015, section 2) ran on the failure strains:
//! a two-sample t-test between species and a one-way ANOVA across regions
//! within each species.
//!
//! - Welch's t-test (unequal variances): t = (m_a - m_b) / sqrt(v_a/n_a +
//!   v_b/n_b), df by the Welch-Satterthwaite formula
//!   (v_a/n_a + v_b/n_b)^2 / ((v_a/n_a)^2/(n_a - 1) + (v_b/n_b)^2/(n_b - 1)),
//!   p two-sided from Student's t with that (real) df.
//! - One-way ANOVA over k groups, N values: SS_between = sum n_i (m_i - m)^2,
//!   SS_within = sum (x - m_i)^2, F = (SS_between/(k - 1)) / (SS_within/(N - k)),
//!   p = P(F(k - 1, N - k) > F).
//!
//! The distributions come from statrs (regularized incomplete beta inside);
//! none is hand-rolled here. A test that cannot be computed (too few values,
//! zero variance, a statistic that is not finite) is reported as such, never
//! as NaN, and no non-finite number reaches statrs.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};

/// Mean, SD and count of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Count.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample SD (n - 1 denominator); 0 for a single value.
    pub sd: f64,
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// Sum of squared deviations from the mean (two passes, for accuracy).
fn sum_sq(xs: &[f64], m: f64) -> f64 {
    xs.iter().map(|x| (x - m) * (x - m)).sum()
}

/// Mean, SD and n of `xs`; `None` when empty.
pub fn summary(xs: &[f64]) -> Option<Summary> {
    if xs.is_empty() {
        return None;
    }
    let m = mean(xs);
    let sd = if xs.len() > 1 {
        (sum_sq(xs, m) / (xs.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    Some(Summary {
        n: xs.len(),
        mean: m,
        sd,
    })
}

/// Welch's two-sample t-test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Welch {
    /// t = (mean_a - mean_b) / standard error.
    pub t: f64,
    /// Welch-Satterthwaite degrees of freedom (real).
    pub df: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// Mean of the first sample.
    pub mean_a: f64,
    /// Mean of the second sample.
    pub mean_b: f64,
    /// Size of the first sample.
    pub n_a: usize,
    /// Size of the second sample.
    pub n_b: usize,
}

/// Welch's t-test of `a` against `b`. `Err` says why it cannot be computed:
/// fewer than two values in a sample, or no variance in either.
///
/// By hand for {1, 2, 3} against {4, 5, 6}: both variances 1, so the
/// standard error is sqrt(1/3 + 1/3), t = -3 / 0.8165 = -3.674, and the
/// Welch-Satterthwaite df is (2/3)^2 / (2 (1/3)^2 / 2) = 4:
///
/// ```
/// use raygait::analysis::tensile::stats::welch;
/// let w = welch(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).unwrap();
/// assert!((w.t + 3.0 / (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
/// assert!((w.df - 4.0).abs() < 1e-12);
/// assert!(w.p > 0.02 && w.p < 0.025); // t(4) table: 2P(T > 3.674) = 0.0213
/// assert!(welch(&[1.0], &[2.0, 3.0]).is_err());
/// ```
pub fn welch(a: &[f64], b: &[f64]) -> Result<Welch, String> {
    if a.len() < 2 || b.len() < 2 {
        return Err(format!(
            "not computed: each species needs at least 2 samples (have {} and {})",
            a.len(),
            b.len()
        ));
    }
    let (ma, mb) = (mean(a), mean(b));
    let qa = sum_sq(a, ma) / ((a.len() - 1) * a.len()) as f64;
    let qb = sum_sq(b, mb) / ((b.len() - 1) * b.len()) as f64;
    let se2 = qa + qb;
    if se2 <= 0.0 {
        return Err("not computed: both species' failure strains have zero variance".into());
    }
    let t = (ma - mb) / se2.sqrt();
    let df = se2 * se2 / (qa * qa / (a.len() - 1) as f64 + qb * qb / (b.len() - 1) as f64);
    // statrs panics on a NaN statistic inside its incomplete beta.
    if !(se2.is_finite() && t.is_finite() && df.is_finite() && df > 0.0) {
        return Err(format!(
            "not computed: t = {t} with df = {df} is not finite (failure strains too large?)"
        ));
    }
    let dist = StudentsT::new(0.0, 1.0, df)
        .map_err(|e| format!("not computed: Student's t with df = {df}: {e}"))?;
    Ok(Welch {
        t,
        df,
        p: (2.0 * dist.sf(t.abs())).min(1.0),
        mean_a: ma,
        mean_b: mb,
        n_a: a.len(),
        n_b: b.len(),
    })
}

/// A one-way ANOVA.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Anova {
    /// F statistic.
    pub f: f64,
    /// Between-groups degrees of freedom, k - 1.
    pub df_between: usize,
    /// Within-groups degrees of freedom, N - k.
    pub df_within: usize,
    /// p = P(F > f).
    pub p: f64,
    /// Between-groups sum of squares.
    pub ss_between: f64,
    /// Within-groups sum of squares.
    pub ss_within: f64,
}

/// One-way ANOVA across `groups` (each non-empty). `Err` says why it cannot
/// be computed: fewer than two groups, no within-group degrees of freedom,
/// or no within-group variance.
///
/// By hand for {1, 2, 3} and {4, 5, 6}: grand mean 3.5, SS between
/// 2 x 3 x 1.5^2 = 13.5, SS within 2 + 2 = 4, so F = 13.5 / (4 / 4) = 13.5,
/// the square of Welch's t for equal sizes and variances:
///
/// ```
/// use raygait::analysis::tensile::stats::anova;
/// let a = anova(&[&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]]).unwrap();
/// assert_eq!((a.df_between, a.df_within), (1, 4));
/// assert!((a.ss_between - 13.5).abs() < 1e-12 && (a.ss_within - 4.0).abs() < 1e-12);
/// assert!((a.f - 13.5).abs() < 1e-12);
/// assert!(anova(&[&[1.0, 2.0]]).is_err());
/// ```
pub fn anova(groups: &[&[f64]]) -> Result<Anova, String> {
    let groups: Vec<&[f64]> = groups.iter().copied().filter(|g| !g.is_empty()).collect();
    let k = groups.len();
    let n: usize = groups.iter().map(|g| g.len()).sum();
    if k < 2 {
        return Err(format!(
            "not computed: needs at least 2 regions with samples (have {k})"
        ));
    }
    if n <= k {
        return Err(format!(
            "not computed: {n} samples in {k} regions leave no within-region degrees of freedom"
        ));
    }
    let all: Vec<f64> = groups.iter().flat_map(|g| g.iter().copied()).collect();
    let grand = mean(&all);
    let (mut ssb, mut ssw) = (0.0, 0.0);
    for g in &groups {
        let m = mean(g);
        ssb += g.len() as f64 * (m - grand) * (m - grand);
        ssw += sum_sq(g, m);
    }
    if ssw <= 0.0 {
        return Err("not computed: no variation within any region (F is undefined)".into());
    }
    let (d1, d2) = (k - 1, n - k);
    let f = (ssb / d1 as f64) / (ssw / d2 as f64);
    if !(ssb.is_finite() && ssw.is_finite() && f.is_finite()) {
        return Err(format!(
            "not computed: F = {f} is not finite (failure strains too large?)"
        ));
    }
    let dist = FisherSnedecor::new(d1 as f64, d2 as f64)
        .map_err(|e| format!("not computed: F({d1}, {d2}): {e}"))?;
    Ok(Anova {
        f,
        df_between: d1,
        df_within: d2,
        p: dist.sf(f),
        ss_between: ssb,
        ss_within: ssw,
    })
}
