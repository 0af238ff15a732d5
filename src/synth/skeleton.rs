//! Synthetic skeletons, built to the paper's published figures.
//!
//! No CT joint coordinates are published (`MODEL.md`), so the project
//! generates skeletons from the planform and joint pattern the paper
//! describes (Russo et al. 2015, section 2 and figures 1-2, 7):
//!
//! - Planform: the fin margin. `rhomboid` (cownose ray): straight leading
//!   and trailing edges meeting at the fin tip; `ellipse` (Atlantic
//!   stingray): a half ellipse, the fin half of a near-circular disc.
//!   The fin root runs along x = root_x from y = 0 to y = chord.
//! - Radials: R straight radials fan from evenly spaced root points to
//!   evenly spaced margin points (by arc length); one radial ends exactly
//!   at the tip, so the span is exact.
//! - Inter-radial joint pattern (IRJP): joints sit where a radial crosses
//!   the joint lines g(x, y) = k * segment_length, k integer, with
//!   g = ((x - root_x) - tan(alpha) (y - y_p)) / (1 + gamma (y - y_p)/chord).
//!   alpha = 0, gamma = 0: lines parallel to the body (Atlantic stingray);
//!   alpha > 0, gamma < 0: lines angled and converging toward the tail
//!   (cownose ray). Each level set is a straight line, so neighbouring
//!   radials' joints line up. Longer radials cross more lines: they get
//!   more segments, not longer ones. A crossing closer than
//!   `min_segment_fraction * segment_length` to the previous joint or to
//!   the margin is dropped, so no segment is degenerate.

use crate::error::{Error, Result};
use crate::model::limits;
use crate::model::skeleton::Skeleton;
use nalgebra::{Point2, Point3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Planform shape of the fin margin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Planform {
    /// Straight leading and trailing edges meeting at the tip.
    Rhomboid,
    /// Half ellipse.
    Ellipse,
}

/// Every input of the generator. Lengths in mm, angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SynthParams {
    /// Planform shape.
    pub planform: Planform,
    /// Span, body midline to fin tip (mm).
    pub span: f64,
    /// Chord (mm).
    pub chord: f64,
    /// x of the fin root (mm from the midline).
    pub root_x: f64,
    /// Chord fraction of the tip (rhomboid only; the ellipse's is 0.5).
    pub tip_v: f64,
    /// Number of radials R.
    pub radials: usize,
    /// Joint-line spacing at the pivot (mm).
    pub segment_length: f64,
    /// Joint-line angle alpha (deg), positive: lines slant outward toward the tail.
    pub irjp_alpha_deg: f64,
    /// Joint-line convergence gamma: spacing scales by 1 + gamma*(y - y_p)/chord.
    pub irjp_gamma: f64,
    /// Chord fraction of the pivot y_p.
    pub irjp_pivot_v: f64,
    /// Shortest segment kept, as a fraction of `segment_length`.
    pub min_segment_fraction: f64,
    /// Margin arc fraction left free at each end of the root.
    pub margin_inset: f64,
}

impl SynthParams {
    /// The cownose ray (Rhinoptera bonasus): rhomboidal, span 279 mm,
    /// chord 344 mm, angled joint lines converging toward the tail.
    pub fn cownose() -> Self {
        SynthParams {
            planform: Planform::Rhomboid,
            span: 279.0,
            chord: 344.0,
            root_x: 40.0,
            tip_v: 0.55,
            radials: 32,
            segment_length: 11.0,
            irjp_alpha_deg: 20.0,
            irjp_gamma: -0.3,
            irjp_pivot_v: 0.0,
            min_segment_fraction: 0.35,
            margin_inset: 0.02,
        }
    }

    /// The Atlantic stingray (Dasyatis sabina): near-circular, span 162 mm,
    /// chord 343 mm, joint lines parallel to the body.
    pub fn atlantic() -> Self {
        SynthParams {
            planform: Planform::Ellipse,
            span: 162.0,
            chord: 343.0,
            root_x: 40.0,
            tip_v: 0.5,
            radials: 32,
            segment_length: 6.0,
            irjp_alpha_deg: 0.0,
            irjp_gamma: 0.0,
            irjp_pivot_v: 0.5,
            min_segment_fraction: 0.35,
            margin_inset: 0.02,
        }
    }

    /// The reconstructed cownose specimen shipped as
    /// `data/skeletons/cownose.csv`: the preset with the generator
    /// parameters of sample 933 of `problems/paper/reconstruct.toml` (the
    /// test `the_shipped_skeletons_are_what_the_reconstruction_writes`
    /// remakes the file from that run, and another test these joints).
    pub fn reconstructed_cownose() -> Self {
        SynthParams {
            root_x: 34.187421311772546,
            tip_v: 0.5565055373957667,
            segment_length: 11.63994626372062,
            irjp_alpha_deg: 20.890292482354024,
            irjp_gamma: -0.33522858896289304,
            ..Self::cownose()
        }
    }

    /// The reconstructed Atlantic specimen shipped as
    /// `data/skeletons/atlantic.csv` (see [`SynthParams::reconstructed_cownose`]).
    pub fn reconstructed_atlantic() -> Self {
        SynthParams {
            root_x: 32.652555101712665,
            segment_length: 14.26348605837492,
            irjp_alpha_deg: 0.19502491330898764,
            irjp_gamma: 0.12448447855318351,
            ..Self::atlantic()
        }
    }

    /// The preset by name: `cownose` or `atlantic` (the first-wave
    /// skeletons, `data/skeletons/legacy_*.csv`), `reconstructed_cownose` or
    /// `reconstructed_atlantic` (the shipped `data/skeletons/*.csv`).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "cownose" => Some(Self::cownose()),
            "atlantic" => Some(Self::atlantic()),
            "reconstructed_cownose" => Some(Self::reconstructed_cownose()),
            "reconstructed_atlantic" => Some(Self::reconstructed_atlantic()),
            _ => None,
        }
    }

    /// [`SynthParams::preset`], refusing an unknown name with the names
    /// there are.
    pub fn named(name: &str) -> Result<Self> {
        Self::preset(name).ok_or_else(|| {
            Error::setting(
                "preset",
                format!("`{name}` is not a preset: use `atlantic` or `cownose` (the first-wave skeletons), or `reconstructed_atlantic` or `reconstructed_cownose` (the shipped ones)"),
            )
        })
    }

    /// Refuses a parameter outside the generator's domain (the checks
    /// [`generate`] makes first).
    pub(crate) fn check(&self) -> Result<()> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::setting(
                    name,
                    format!("{v}: must be a positive number"),
                ))
            }
        };
        pos("span", self.span)?;
        pos("chord", self.chord)?;
        pos("segment_length", self.segment_length)?;
        if !(self.root_x >= 0.0 && self.root_x < self.span) {
            return Err(Error::setting("root_x", "must lie in [0, span)"));
        }
        if self.radials < 2 {
            return Err(Error::setting("radials", "at least 2"));
        }
        // Each radial holds about (its length / segment_length) joints, and
        // no radial is longer than the planform's diagonal.
        let per_radial = self.span.hypot(self.chord) / self.segment_length + 2.0;
        let joints = (self.radials as f64 * per_radial).min(usize::MAX as f64) as usize;
        limits::check_count("radials x joints per radial", joints, limits::MAX_JOINTS)?;
        for (n, v, lo, hi) in [
            ("tip_v", self.tip_v, 0.0, 1.0),
            ("irjp_pivot_v", self.irjp_pivot_v, 0.0, 1.0),
            ("min_segment_fraction", self.min_segment_fraction, 0.0, 1.0),
            ("margin_inset", self.margin_inset, 0.0, 0.25),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(Error::setting(n, format!("{v}: must lie in [{lo}, {hi}]")));
            }
        }
        if self.irjp_alpha_deg.is_nan()
            || self.irjp_alpha_deg.abs() >= 80.0
            || !self.irjp_gamma.is_finite()
        {
            return Err(Error::setting(
                "irjp_alpha_deg/irjp_gamma",
                "alpha must lie within +-80 degrees and gamma be finite",
            ));
        }
        // The spacing 1 + gamma (v - v_pivot) over the chord (v in [0, 1]):
        // at zero the joint lines crowd into one and never end.
        let (g, vp) = (self.irjp_gamma, self.irjp_pivot_v);
        if 1.0 - g * vp <= 0.0 || 1.0 + g * (1.0 - vp) <= 0.0 {
            let lo = if vp < 1.0 {
                -1.0 / (1.0 - vp)
            } else {
                f64::NEG_INFINITY
            };
            let hi = if vp > 0.0 { 1.0 / vp } else { f64::INFINITY };
            return Err(Error::setting(
                "irjp_gamma",
                format!("{g}: the joint-line spacing 1 + gamma (v - v_pivot) must stay positive over the chord; with the pivot at v = {vp}, gamma must lie in ({lo}, {hi})"),
            ));
        }
        Ok(())
    }

    /// The margin as a polyline from the leading root to the trailing root,
    /// and the index of the tip vertex.
    fn margin(&self) -> (Vec<Point2<f64>>, usize) {
        match self.planform {
            Planform::Rhomboid => (
                vec![
                    Point2::new(self.root_x, 0.0),
                    Point2::new(self.span, self.tip_v * self.chord),
                    Point2::new(self.root_x, self.chord),
                ],
                1,
            ),
            Planform::Ellipse => {
                let n = 400;
                let (a, b) = (self.span - self.root_x, 0.5 * self.chord);
                let pts = (0..=n)
                    .map(|i| {
                        let t = -std::f64::consts::FRAC_PI_2
                            + std::f64::consts::PI * i as f64 / n as f64;
                        Point2::new(self.root_x + a * t.cos(), b + b * t.sin())
                    })
                    .collect();
                (pts, n / 2)
            }
        }
    }

    /// The joint-line function g at a point (mm).
    fn g_parts(&self, p: Point2<f64>) -> (f64, f64) {
        let yp = self.irjp_pivot_v * self.chord;
        let num = (p.x - self.root_x) - self.irjp_alpha_deg.to_radians().tan() * (p.y - yp);
        let den = 1.0 + self.irjp_gamma * (p.y - yp) / self.chord;
        (num, den)
    }
}

fn arc_point(poly: &[Point2<f64>], cum: &[f64], s: f64) -> Point2<f64> {
    let i = cum.partition_point(|&c| c < s).clamp(1, poly.len() - 1);
    let t = (s - cum[i - 1]) / (cum[i] - cum[i - 1]);
    poly[i - 1] + (poly[i] - poly[i - 1]) * t
}

/// Generates a skeleton's joint chains (mm, z = 0), radial 1 at the leading edge.
pub(crate) fn generate_chains(p: &SynthParams) -> Result<Vec<Vec<Point3<f64>>>> {
    p.check()?;
    let (poly, tip) = p.margin();
    let mut cum = vec![0.0];
    for w in poly.windows(2) {
        cum.push(cum[cum.len() - 1] + (w[1] - w[0]).norm());
    }
    let total = cum[cum.len() - 1];
    let tip_arc = cum[tip];
    let (lo, hi) = (p.margin_inset * total, (1.0 - p.margin_inset) * total);
    let r_n = p.radials;
    // The radial nearest the tip's share of the arc ends exactly at the tip;
    // one before the last, so the last ends at the trailing margin, except
    // with 2 radials, where the second ends at the tip (r_tip >= 1 keeps
    // the leading share's division defined; with r_tip = R - 1 the trailing
    // share is empty).
    let r_tip = (((tip_arc - lo) / (hi - lo)) * (r_n - 1) as f64).round() as usize;
    let r_tip = r_tip.min(r_n - 2).max(1);
    let mut chains = Vec::with_capacity(r_n);
    for r in 0..r_n {
        let root = Point2::new(p.root_x, p.chord * r as f64 / (r_n - 1) as f64);
        let s = if r <= r_tip {
            lo + (tip_arc - lo) * r as f64 / r_tip as f64
        } else {
            tip_arc + (hi - tip_arc) * (r - r_tip) as f64 / (r_n - 1 - r_tip) as f64
        };
        let end = arc_point(&poly, &cum, s);
        let length = (end - root).norm();
        if length <= 0.0 || !length.is_finite() {
            return Err(Error::setting(
                "planform",
                format!("radial {} has zero length", r + 1),
            ));
        }
        // g(root + t (end - root)) = c  <=>  n0 + t n1 = c (d0 + t d1).
        let (n0, d0) = p.g_parts(root);
        let (n_end, d_end) = p.g_parts(end);
        let (n1, d1) = (n_end - n0, d_end - d0);
        let (g0, g1) = (n0 / d0, n_end / d_end);
        let (g_lo, g_hi) = (g0.min(g1), g0.max(g1));
        let min_t = p.min_segment_fraction * p.segment_length / length;
        let mut ts = Vec::new();
        let k_lo = (g_lo / p.segment_length).floor() as i64;
        let k_hi = (g_hi / p.segment_length).ceil() as i64;
        let lines = usize::try_from(k_hi.saturating_sub(k_lo)).unwrap_or(usize::MAX);
        limits::check_count("joint lines crossing one radial", lines, limits::MAX_JOINTS)?;
        for k in k_lo..=k_hi {
            let c = k as f64 * p.segment_length;
            let denom = n1 - c * d1;
            if denom.abs() < 1e-12 {
                continue;
            }
            let t = (c * d0 - n0) / denom;
            if t > 0.0 && t < 1.0 {
                ts.push(t);
            }
        }
        ts.sort_by(f64::total_cmp);
        let mut kept = vec![0.0];
        for t in ts {
            if t - kept[kept.len() - 1] >= min_t && 1.0 - t >= min_t {
                kept.push(t);
            }
        }
        kept.push(1.0);
        chains.push(
            kept.iter()
                .map(|&t| {
                    let q = root + (end - root) * t;
                    Point3::new(q.x, q.y, 0.0)
                })
                .collect(),
        );
    }
    Ok(chains)
}

/// Generates and validates a synthetic skeleton.
pub fn generate(p: &SynthParams) -> Result<Skeleton> {
    Skeleton::from_chains(&generate_chains(p)?, Path::new("<synthetic skeleton>"))
}

/// The header comment lines recorded in a synthetic skeleton file: that it is
/// synthetic, how it was made, every parameter, and the command that remakes it.
pub fn header(p: &SynthParams, name: &str, command: &str) -> Vec<String> {
    let mut lines = vec![
        format!("SYNTHETIC skeleton `{name}`: not CT data. No CT joint coordinates are published"),
        "(Russo et al. 2015); this file was generated by raygait's skeleton generator".into(),
        "to the paper's planform, span, chord and inter-radial joint pattern.".into(),
        format!("Remake byte for byte with: {command}"),
        "Generator parameters (mm, degrees):".into(),
    ];
    let table = toml::to_string(p).unwrap_or_default();
    lines.extend(table.lines().map(|l| format!("  {l}")));
    lines
}
