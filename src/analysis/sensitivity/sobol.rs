//! Global sensitivity: Sobol indices (Saltelli sampling, Jansen estimators,
//! bootstrap intervals) and Morris elementary effects.
//!
//! Factors are independent and uniform on user ranges [lo, hi]; a point of
//! the unit cube u maps to x = lo + (hi - lo) u.
//!
//! **Sobol** (Saltelli et al. 2010, Comput. Phys. Commun. 181, 259-270).
//! Points 1..=N of a 2k-dimensional Sobol sequence (the `sobol` crate,
//! Joe-Kuo D6 direction numbers; point 0, the cube's corner, is skipped)
//! give matrices A (first k coordinates) and B (last k). A_B^i is A with
//! column i from B. With V the variance of f over A and B together,
//!
//!   S_i  = (V - 1/(2N) sum_j (f(B)_j - f(A_B^i)_j)^2) / V     (Jansen 1999)
//!   ST_i = 1/(2N) sum_j (f(A)_j - f(A_B^i)_j)^2 / V             (Jansen 1999)
//!
//! N (k + 2) evaluations. Intervals: `bootstrap` resamples of the N rows
//! with replacement (the same rows for every index), percentile interval
//! at `confidence`. Estimates are reported as computed, negative ones
//! included; an index whose interval contains 0 is flagged, with a note
//! that N is too small to tell it from zero.
//!
//! **Morris** (Morris 1991; mu* of Campolongo et al. 2007). `trajectories`
//! one-at-a-time paths on a p-level grid, step Delta = p / (2 (p - 1)):
//! each starts at a random grid point, moves every factor once in random
//! order and direction. The elementary effect of factor i is
//! EE_i = (f(after) - f(before)) / (u_i after - u_i before), in output units
//! per unit of the factor's range (so y = sum c_i x_i gives
//! EE_i = c_i (hi_i - lo_i)); mu = mean EE, mu* = mean |EE|, sigma = sample SD.

use crate::error::{Error, Result};
use crate::model::limits;
use crate::solvers::progress::{Counter, OnProgress};
use crate::solvers::rng::SplitMix64;
use rayon::prelude::*;
use serde::Serialize;
use sobol::params::JoeKuoD6;
use sobol::Sobol;

/// One factor and its range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Factor {
    /// Name.
    pub name: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end (> lo).
    pub hi: f64,
}

/// Parses `name=lo:hi,name=lo:hi,...` (e.g. `theta_max=1:2,alpha=-10:10`).
pub fn parse_ranges(text: &str) -> Result<Vec<Factor>> {
    let bad = |part: &str, why: &str| {
        Error::setting(
            "range",
            format!("`{part}`: {why}; write name=lo:hi, e.g. theta_max=1:2,alpha=-10:10"),
        )
    };
    let mut out: Vec<Factor> = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, range) = part.split_once('=').ok_or_else(|| bad(part, "no `=`"))?;
        let (lo, hi) = range.split_once(':').ok_or_else(|| bad(part, "no `:`"))?;
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(part, "the ends must be finite numbers"))
        };
        let (lo, hi) = (num(lo)?, num(hi)?);
        if hi <= lo {
            return Err(bad(part, "the upper end must exceed the lower"));
        }
        let name = name.trim().to_string();
        if out.iter().any(|f| f.name == name) {
            return Err(bad(part, "this factor is given twice"));
        }
        out.push(Factor { name, lo, hi });
    }
    if out.is_empty() {
        return Err(bad(text, "no factor given"));
    }
    Ok(out)
}

/// Settings of [`sobol_indices`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolSettings {
    /// Base samples N (>= 2; a power of two balances the Sobol sequence).
    pub samples: usize,
    /// Bootstrap resamples (>= 10).
    pub bootstrap: usize,
    /// Interval confidence in (0, 1).
    pub confidence: f64,
    /// Bootstrap seed.
    pub seed: u64,
}

impl Default for SobolSettings {
    fn default() -> Self {
        SobolSettings {
            samples: 1024,
            bootstrap: 1000,
            confidence: 0.95,
            seed: 1,
        }
    }
}

impl SobolSettings {
    /// Refuses too few (or too many) samples or resamples and a
    /// confidence outside (0, 1).
    pub fn validate(&self) -> Result<()> {
        if self.bootstrap < 10 {
            return Err(Error::setting("bootstrap", "at least 10 resamples"));
        }
        limits::check_count("bootstrap", self.bootstrap, limits::MAX_SAMPLES)?;
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(Error::setting("confidence", "must lie in (0, 1)"));
        }
        check_samples(self.samples)
    }
}

/// Refuses fewer than 2 base samples, more than the limit, or a count
/// that is not a power of two (the Sobol' sequence is balanced only over
/// the first 2^m points).
fn check_samples(n: usize) -> Result<()> {
    if n < 2 {
        return Err(Error::setting("samples", "at least 2 base samples"));
    }
    limits::check_count("samples", n, limits::MAX_SAMPLES)?;
    if !n.is_power_of_two() {
        let (lo, hi) = (n.next_power_of_two() / 2, n.next_power_of_two());
        return Err(Error::setting(
            "samples",
            format!("{n} is not a power of two: the Sobol' sequence is balanced over 2^m points; give {lo} or {hi}"),
        ));
    }
    Ok(())
}

/// First-order and total index of one factor, with intervals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolIndex {
    /// Factor name.
    pub name: String,
    /// First-order index S_i (may be negative when truly near zero).
    pub s1: f64,
    /// Lower end of its interval.
    pub s1_lo: f64,
    /// Upper end.
    pub s1_hi: f64,
    /// Whether the interval excludes 0.
    pub s1_excludes_zero: bool,
    /// Total index ST_i.
    pub st: f64,
    /// Lower end of its interval.
    pub st_lo: f64,
    /// Upper end.
    pub st_hi: f64,
    /// Whether the interval excludes 0.
    pub st_excludes_zero: bool,
}

/// Result of a Sobol analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolResult {
    /// The factors.
    pub factors: Vec<Factor>,
    /// Base samples N.
    pub samples: usize,
    /// Model evaluations N (k + 2).
    pub evaluations: usize,
    /// Bootstrap resamples.
    pub bootstrap: usize,
    /// Interval confidence.
    pub confidence: f64,
    /// Mean of the output over A and B.
    pub mean: f64,
    /// Variance of the output over A and B.
    pub variance: f64,
    /// One entry per factor.
    pub indices: Vec<SobolIndex>,
    /// Plain-language notes (intervals that include zero, ...).
    pub notes: Vec<String>,
}

/// The matrices (A, B) of a Saltelli design: N points of k coordinates each.
pub(crate) type Design = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// The Saltelli design in the unit cube: (A, B), each N points of k
/// coordinates, from points 1..=N of the 2k-dimensional Sobol sequence.
pub fn saltelli_design(k: usize, n: usize) -> Result<Design> {
    let params = JoeKuoD6::minimal();
    let max_k = params.max_dims / 2;
    if k == 0 || k > max_k {
        return Err(Error::setting(
            "factors",
            format!("{k} factors: between 1 and {max_k} are supported"),
        ));
    }
    check_samples(n)?;
    let (mut a, mut b) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for p in Sobol::<f64>::new(2 * k, &params).skip(1).take(n) {
        a.push(p[..k].to_vec());
        b.push(p[k..].to_vec());
    }
    if a.len() < n {
        return Err(Error::setting(
            "samples",
            "more points than the sequence holds",
        ));
    }
    Ok((a, b))
}

fn scale(factors: &[Factor], u: &[f64]) -> Vec<f64> {
    factors
        .iter()
        .zip(u)
        .map(|(f, &u)| f.lo + (f.hi - f.lo) * u)
        .collect()
}

fn describe(factors: &[Factor], x: &[f64]) -> String {
    factors
        .iter()
        .zip(x)
        .map(|(f, v)| format!("{} = {v}", f.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Evaluates `f` at every point in parallel, reporting each finished
/// evaluation to `progress`; refuses the first point whose evaluation
/// fails or is not finite, naming it.
fn eval_all<F>(
    factors: &[Factor],
    points: &[Vec<f64>],
    f: &F,
    progress: OnProgress<'_>,
) -> Result<Vec<f64>>
where
    F: Fn(&[f64]) -> Result<f64> + Sync,
{
    let counter = Counter::new(points.len(), progress);
    let ys: Vec<Result<f64>> = points
        .par_iter()
        .map(|x| {
            let y = f(x);
            counter.tick();
            y
        })
        .collect();
    ys.into_iter()
        .zip(points)
        .map(|(y, x)| match y {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(v) => Err(Error::setting(
                "model",
                format!("output {v} at {}", describe(factors, x)),
            )),
            Err(e) => Err(Error::setting(
                "model",
                format!(
                    "at {}: {e} (narrow the ranges so every point is valid; on a skeleton file the IRJP factors allow only small changes, a generator preset allows wide ones)",
                    describe(factors, x)
                ),
            )),
        })
        .collect()
}

struct Estimates {
    variance: f64,
    s1: Vec<f64>,
    st: Vec<f64>,
}

fn jansen(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], rows: &[usize]) -> Estimates {
    let n = rows.len() as f64;
    let mean = rows.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * n);
    let variance = rows
        .iter()
        .map(|&j| (fa[j] - mean).powi(2) + (fb[j] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n - 1.0);
    let (mut s1, mut st) = (Vec::new(), Vec::new());
    for col in fab {
        let (mut first, mut total) = (0.0, 0.0);
        for &j in rows {
            first += (fb[j] - col[j]).powi(2);
            total += (fa[j] - col[j]).powi(2);
        }
        s1.push((variance - first / (2.0 * n)) / variance);
        st.push(total / (2.0 * n) / variance);
    }
    Estimates { variance, s1, st }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let t = pos - i as f64;
    if i + 1 < sorted.len() {
        sorted[i] * (1.0 - t) + sorted[i + 1] * t
    } else {
        sorted[i]
    }
}

/// Sobol first-order and total indices of `f` over `factors` (see the
/// module doc). `f` takes factor values in their own units; `progress`
/// hears of each of the N (k + 2) evaluations as it finishes. Refuses an
/// output that does not vary.
///
/// ```
/// use raygait::analysis::sensitivity::sobol::{sobol_indices, Factor, SobolSettings};
/// // f = a + 2b on the unit square: Var f = 1/12 + 4/12, no interaction,
/// // so S1 = ST = (0.2, 0.8) exactly.
/// let unit = |name: &str| Factor { name: name.into(), lo: 0.0, hi: 1.0 };
/// let factors = [unit("a"), unit("b")];
/// let r = sobol_indices(&factors, &SobolSettings::default(), |x| Ok(x[0] + 2.0 * x[1]), &raygait::solvers::progress::quiet)?;
/// assert!((r.indices[0].s1 - 0.2).abs() < 0.02, "{}", r.indices[0].s1);
/// assert!((r.indices[1].s1 - 0.8).abs() < 0.02, "{}", r.indices[1].s1);
/// assert!((r.indices[1].st - 0.8).abs() < 0.02, "{}", r.indices[1].st);
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn sobol_indices<F>(
    factors: &[Factor],
    settings: &SobolSettings,
    f: F,
    progress: OnProgress<'_>,
) -> Result<SobolResult>
where
    F: Fn(&[f64]) -> Result<f64> + Sync,
{
    settings.validate()?;
    let k = factors.len();
    let n = settings.samples;
    let (a, b) = saltelli_design(k, n)?;
    let mut points: Vec<Vec<f64>> = Vec::with_capacity(n * (k + 2));
    points.extend(a.iter().map(|u| scale(factors, u)));
    points.extend(b.iter().map(|u| scale(factors, u)));
    for i in 0..k {
        for j in 0..n {
            let mut u = a[j].clone();
            u[i] = b[j][i];
            points.push(scale(factors, &u));
        }
    }
    let y = eval_all(factors, &points, &f, progress)?;
    let (fa, rest) = y.split_at(n);
    let (fb, rest) = rest.split_at(n);
    let fab: Vec<Vec<f64>> = rest.chunks(n).map(<[f64]>::to_vec).collect();
    let all: Vec<usize> = (0..n).collect();
    let est = jansen(fa, fb, &fab, &all);
    if est.variance.is_nan() || est.variance <= 0.0 {
        return Err(Error::setting(
            "output",
            "the output does not vary over the ranges: Sobol indices are undefined",
        ));
    }
    let mean = (fa.iter().sum::<f64>() + fb.iter().sum::<f64>()) / (2 * n) as f64;
    let mut rng = SplitMix64(settings.seed);
    let (mut boot_s1, mut boot_st) = (vec![Vec::new(); k], vec![Vec::new(); k]);
    let mut rows = vec![0; n];
    for _ in 0..settings.bootstrap {
        for r in rows.iter_mut() {
            *r = rng.below(n);
        }
        let e = jansen(fa, fb, &fab, &rows);
        if e.variance > 0.0 {
            for i in 0..k {
                boot_s1[i].push(e.s1[i]);
                boot_st[i].push(e.st[i]);
            }
        }
    }
    let q = 0.5 * (1.0 - settings.confidence);
    let mut indices = Vec::with_capacity(k);
    let mut notes = Vec::new();
    for i in 0..k {
        let mut s = std::mem::take(&mut boot_s1[i]);
        let mut t = std::mem::take(&mut boot_st[i]);
        s.sort_by(f64::total_cmp);
        t.sort_by(f64::total_cmp);
        let (s1_lo, s1_hi) = (percentile(&s, q), percentile(&s, 1.0 - q));
        let (st_lo, st_hi) = (percentile(&t, q), percentile(&t, 1.0 - q));
        let idx = SobolIndex {
            name: factors[i].name.clone(),
            s1: est.s1[i],
            s1_lo,
            s1_hi,
            s1_excludes_zero: s1_lo > 0.0 || s1_hi < 0.0,
            st: est.st[i],
            st_lo,
            st_hi,
            st_excludes_zero: st_lo > 0.0 || st_hi < 0.0,
        };
        for (what, v, lo, hi, ex) in [
            ("S1", idx.s1, s1_lo, s1_hi, idx.s1_excludes_zero),
            ("ST", idx.st, st_lo, st_hi, idx.st_excludes_zero),
        ] {
            if !ex {
                notes.push(format!(
                    "{what} of `{}` = {v:.4}, interval [{lo:.4}, {hi:.4}] includes zero: at N = {n} this index cannot be told from zero (raise the sample count if it matters)",
                    idx.name
                ));
            } else if v < 0.0 {
                notes.push(format!(
                    "{what} of `{}` = {v:.4} is negative with interval [{lo:.4}, {hi:.4}]: an estimation artefact of a near-zero index; raise the sample count",
                    idx.name
                ));
            }
        }
        indices.push(idx);
    }
    Ok(SobolResult {
        factors: factors.to_vec(),
        samples: n,
        evaluations: y.len(),
        bootstrap: settings.bootstrap,
        confidence: settings.confidence,
        mean,
        variance: est.variance,
        indices,
        notes,
    })
}

/// Settings of [`morris`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MorrisSettings {
    /// Trajectories r (>= 2).
    pub trajectories: usize,
    /// Grid levels p (even, >= 2).
    pub levels: usize,
    /// Seed of the trajectories.
    pub seed: u64,
}

impl Default for MorrisSettings {
    fn default() -> Self {
        MorrisSettings {
            trajectories: 20,
            levels: 4,
            seed: 1,
        }
    }
}

impl MorrisSettings {
    /// Refuses fewer than 2 (or too many) trajectories and an odd or too
    /// small number of levels.
    pub fn validate(&self) -> Result<()> {
        if self.trajectories < 2 {
            return Err(Error::setting("trajectories", "at least 2"));
        }
        limits::check_count("trajectories", self.trajectories, limits::MAX_SAMPLES)?;
        if self.levels < 2 || self.levels % 2 == 1 {
            return Err(Error::setting("levels", "an even number >= 2"));
        }
        Ok(())
    }
}

/// Morris measures of one factor (output units per unit of its range).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MorrisEffect {
    /// Factor name.
    pub name: String,
    /// Mean elementary effect.
    pub mu: f64,
    /// Mean absolute elementary effect.
    pub mu_star: f64,
    /// Sample SD of the elementary effects.
    pub sigma: f64,
}

/// Result of a Morris screening.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MorrisResult {
    /// The factors.
    pub factors: Vec<Factor>,
    /// Trajectories.
    pub trajectories: usize,
    /// Grid levels.
    pub levels: usize,
    /// Step Delta in the unit cube.
    pub delta: f64,
    /// Model evaluations r (k + 1).
    pub evaluations: usize,
    /// One entry per factor.
    pub effects: Vec<MorrisEffect>,
}

/// Morris elementary effects of `f` over `factors` (see the module doc);
/// `progress` hears of each of the r (k + 1) evaluations as it finishes.
///
/// ```
/// use raygait::analysis::sensitivity::sobol::{morris, Factor, MorrisSettings};
/// // f = 2a + b is linear: every elementary effect of a is 2 and of b is 1
/// // (unit ranges), so mu* = (2, 1) and sigma = 0.
/// let unit = |name: &str| Factor { name: name.into(), lo: 0.0, hi: 1.0 };
/// let r = morris(&[unit("a"), unit("b")], &MorrisSettings::default(), |x| Ok(2.0 * x[0] + x[1]), &raygait::solvers::progress::quiet)?;
/// assert!((r.effects[0].mu_star - 2.0).abs() < 1e-9 && r.effects[0].sigma.abs() < 1e-9);
/// assert!((r.effects[1].mu_star - 1.0).abs() < 1e-9);
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn morris<F>(
    factors: &[Factor],
    settings: &MorrisSettings,
    f: F,
    progress: OnProgress<'_>,
) -> Result<MorrisResult>
where
    F: Fn(&[f64]) -> Result<f64> + Sync,
{
    settings.validate()?;
    let (r, p, k) = (settings.trajectories, settings.levels, factors.len());
    if k == 0 {
        return Err(Error::setting("factors", "at least one factor"));
    }
    let delta = p as f64 / (2.0 * (p - 1) as f64);
    let mut rng = SplitMix64(settings.seed);
    let mut paths: Vec<(Vec<usize>, Vec<Vec<f64>>)> = Vec::with_capacity(r);
    for _ in 0..r {
        let mut u: Vec<f64> = (0..k)
            .map(|_| rng.below(p / 2) as f64 / (p - 1) as f64)
            .collect();
        let up: Vec<bool> = (0..k).map(|_| rng.below(2) == 0).collect();
        for i in 0..k {
            if !up[i] {
                u[i] += delta;
            }
        }
        let mut order: Vec<usize> = (0..k).collect();
        for i in (1..k).rev() {
            order.swap(i, rng.below(i + 1));
        }
        let mut pts = vec![u.clone()];
        for &i in &order {
            u[i] += if up[i] { delta } else { -delta };
            pts.push(u.clone());
        }
        paths.push((order, pts));
    }
    let flat: Vec<Vec<f64>> = paths
        .iter()
        .flat_map(|(_, pts)| pts.iter().map(|u| scale(factors, u)))
        .collect();
    let y = eval_all(factors, &flat, &f, progress)?;
    let mut ee = vec![Vec::with_capacity(r); k];
    for (t, (order, pts)) in paths.iter().enumerate() {
        let ys = &y[t * (k + 1)..(t + 1) * (k + 1)];
        for (m, &i) in order.iter().enumerate() {
            let du = pts[m + 1][i] - pts[m][i];
            ee[i].push((ys[m + 1] - ys[m]) / du);
        }
    }
    let effects = factors
        .iter()
        .zip(&ee)
        .map(|(fac, e)| {
            let n = e.len() as f64;
            let mu = e.iter().sum::<f64>() / n;
            let mu_star = e.iter().map(|v| v.abs()).sum::<f64>() / n;
            let sigma = (e.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            MorrisEffect {
                name: fac.name.clone(),
                mu,
                mu_star,
                sigma,
            }
        })
        .collect();
    Ok(MorrisResult {
        factors: factors.to_vec(),
        trajectories: r,
        levels: p,
        delta,
        evaluations: y.len(),
        effects,
    })
}
