//! Changing the inter-radial joint pattern (IRJP) of any skeleton.
//!
//! Russo et al. (2015, sections 2 and 3.3, figures 1, 7 and 11) call the
//! arrangement of joints across neighbouring radials the IRJP and show that
//! it shapes how the fin flexes. This module moves joints along their own
//! radial so that the pattern changes while every radial keeps its path.
//!
//! - The *path* of radial r is the planar polyline through its rest joints.
//!   A joint's place on it is its arc length sigma from the root joint. A
//!   joint move sets a new sigma; the joint lands on the path there. The
//!   root joint (sigma = 0) and the margin joint (sigma = path length) never
//!   move. On a straight radial (every synthetic skeleton) the new chain has
//!   the path's total length exactly; where a digitized path bends at a
//!   joint that moves, the new straight segment cuts the corner and the
//!   chain gets shorter ([`length_change`] says by how much).
//! - A change that puts a joint onto or past its neighbour, or leaves a
//!   segment shorter than `min_segment_fraction` of the radial's median rest
//!   segment, is refused naming the radial and joint
//!   ([`InputError::JointCrossing`], [`InputError::SegmentTooShort`]).
//!   The topology (joints per radial, links) never changes; a link whose
//!   rest length would vanish is refused by [`Skeleton::from_chains`].
//! - *Joint lines* are the rows the model's cross-bracing ties together:
//!   joints (r, s) for r = 1..R (section 3.2, eq. 7). At joint (r, s) the
//!   line's direction d is taken from its neighbours (r-1, s) and (r+1, s)
//!   (central difference, one-sided at the edges; perpendicular to the
//!   radial where neither neighbour has joint s).
//! - A *pattern* change maps every joint line by the similarity
//!   T(X) = c + f R(alpha) (X - c) about a pivot c: rotation by alpha and
//!   spacing factor f. R(alpha) turns +y toward +x, so a positive alpha
//!   slants lines parallel to the body outward toward the tail, as the
//!   generator's `irjp_alpha_deg` does (`synth`). Joint (r, s) moves to
//!   where its radial's path crosses the image of its local joint line
//!   (the line through T(P) with direction R(alpha) d), the crossing
//!   nearest its old place. alpha = 0, f = 1 is the identity, exactly.
//! - On synthetic skeletons the generator's own IRJP inputs
//!   (`irjp_alpha_deg`, `irjp_gamma`, `segment_length`) change the pattern
//!   with new joints and segments; see [`crate::synth::skeleton`].

use crate::error::{Error, InputError, Result};
use crate::model::skeleton::Skeleton;
use nalgebra::{Point2, Point3, Vector2};
use std::path::Path;

/// Which side of a joint a one-sided derivative looks at. On a straight
/// path both sides agree; where the path bends at the joint they differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Along the path segment outward of the joint (toward the margin).
    Outward,
    /// Along the path segment inward of the joint (toward the root).
    Inward,
}

/// The rest path of one radial: the planar polyline through its rest joints.
#[derive(Debug, Clone, PartialEq)]
pub struct RadialPath {
    points: Vec<Point2<f64>>,
    arcs: Vec<f64>,
}

impl RadialPath {
    /// The path of radial `r` (1-based) of `skel`.
    pub fn of(skel: &Skeleton, r: usize) -> RadialPath {
        let points: Vec<Point2<f64>> = skel
            .radial_joints(r)
            .iter()
            .map(|p| Point2::new(p.x, p.y))
            .collect();
        let mut arcs = vec![0.0];
        for s in 1..points.len() {
            arcs.push(arcs[s - 1] + skel.segment(r, s).0);
        }
        RadialPath { points, arcs }
    }

    /// Total path length (mm).
    pub fn length(&self) -> f64 {
        self.arcs[self.arcs.len() - 1]
    }

    /// Arc length (mm) of each rest joint, root (0) first.
    pub fn joint_arcs(&self) -> &[f64] {
        &self.arcs
    }

    /// The point at arc length `s` (mm), clamped to the path. At a rest
    /// joint's arc length it is that joint, bit for bit.
    pub fn point(&self, s: f64) -> Point2<f64> {
        let i = self.arcs.partition_point(|&a| a < s);
        if i < self.arcs.len() && self.arcs[i] == s {
            return self.points[i];
        }
        let i = i.clamp(1, self.points.len() - 1);
        let t = ((s - self.arcs[i - 1]) / (self.arcs[i] - self.arcs[i - 1])).clamp(0.0, 1.0);
        self.points[i - 1] + (self.points[i] - self.points[i - 1]) * t
    }

    /// Unit tangent (pointing outward) of path segment `i` (1-based).
    pub(crate) fn segment_tangent(&self, i: usize) -> Vector2<f64> {
        (self.points[i] - self.points[i - 1]) / (self.arcs[i] - self.arcs[i - 1])
    }

    /// Unit tangent (pointing outward) at arc length `s`, on the given side.
    pub fn tangent(&self, s: f64, side: Side) -> Vector2<f64> {
        let n = self.points.len() - 1;
        let i = match side {
            Side::Outward => self.arcs.partition_point(|&a| a <= s),
            Side::Inward => self.arcs.partition_point(|&a| a < s),
        };
        self.segment_tangent(i.clamp(1, n))
    }
}

/// Options of every IRJP change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IrjpOptions {
    /// Shortest segment allowed after a change, as a fraction of the
    /// radial's median rest segment length (in (0, 1)).
    pub min_segment_fraction: f64,
}

impl Default for IrjpOptions {
    fn default() -> Self {
        IrjpOptions {
            min_segment_fraction: 0.1,
        }
    }
}

impl IrjpOptions {
    fn check(&self) -> Result<()> {
        if !(self.min_segment_fraction > 0.0 && self.min_segment_fraction < 1.0) {
            return Err(Error::setting(
                "min_segment_fraction",
                format!("{}: must lie in (0, 1)", self.min_segment_fraction),
            ));
        }
        Ok(())
    }
}

/// The interior (movable) joints (r, j), 1 <= j < n_r, radial-major.
pub fn interior_joints(skel: &Skeleton) -> Vec<(usize, usize)> {
    (1..=skel.radials())
        .flat_map(|r| (1..skel.segments(r)).map(move |j| (r, j)))
        .collect()
}

/// Every joint's rest arc length (mm): `arcs[r - 1][j]` for radial r, joint j.
pub fn rest_arcs(skel: &Skeleton) -> Vec<Vec<f64>> {
    (1..=skel.radials())
        .map(|r| RadialPath::of(skel, r).arcs)
        .collect()
}

fn median_segment(skel: &Skeleton, r: usize) -> f64 {
    let mut l: Vec<f64> = (1..=skel.segments(r))
        .map(|s| skel.segment(r, s).0)
        .collect();
    l.sort_by(f64::total_cmp);
    let m = l.len() / 2;
    if l.len() % 2 == 1 {
        l[m]
    } else {
        0.5 * (l[m - 1] + l[m])
    }
}

/// Rebuilds `skel` with its joints at arc lengths `arcs` (mm, as from
/// [`rest_arcs`]) along each radial's rest path; L, beta and the links are
/// recomputed. `source` labels errors (the skeleton's file).
///
/// Preconditions: one list per radial with n_r + 1 entries, the root at 0
/// and the margin at the path length exactly (they stay fixed). Refuses a
/// joint onto or past its neighbour and a segment below the tolerance.
pub fn rebuild(
    skel: &Skeleton,
    arcs: &[Vec<f64>],
    opts: &IrjpOptions,
    source: &Path,
) -> Result<Skeleton> {
    opts.check()?;
    if arcs.len() != skel.radials() {
        return Err(Error::setting(
            "arcs",
            format!(
                "{} radials given, the skeleton has {}",
                arcs.len(),
                skel.radials()
            ),
        ));
    }
    let mut chains = Vec::with_capacity(arcs.len());
    for (i, a) in arcs.iter().enumerate() {
        let r = i + 1;
        let n = skel.segments(r);
        let path = RadialPath::of(skel, r);
        if a.len() != n + 1 {
            return Err(Error::setting(
                "arcs",
                format!("radial {r}: {} joints given, it has {}", a.len(), n + 1),
            ));
        }
        if a[0] != 0.0 || a[n] != path.length() {
            return Err(Error::setting(
                "arcs",
                format!("radial {r}: the root and margin joints stay fixed"),
            ));
        }
        if let Some(j) = a.iter().position(|s| !s.is_finite()) {
            return Err(Error::setting(
                "arcs",
                format!("radial {r}, joint {j}: arc length is not finite"),
            ));
        }
        let rest = path.joint_arcs();
        for j in 1..=n {
            if a[j] <= a[j - 1] {
                let (joint, past) = if j == n {
                    (n - 1, n)
                } else if j == 1 || a[j] != rest[j] {
                    (j, j - 1)
                } else {
                    (j - 1, j)
                };
                return Err(Error::input(
                    source,
                    None,
                    InputError::JointCrossing {
                        radial: r as u32,
                        joint: joint as u32,
                        past: past as u32,
                        is_margin: past == n,
                    },
                ));
            }
        }
        let min = opts.min_segment_fraction * median_segment(skel, r);
        let points: Vec<Point2<f64>> = a.iter().map(|&s| path.point(s)).collect();
        for j in 1..=n {
            let length = (points[j] - points[j - 1]).norm();
            if length < min {
                return Err(Error::input(
                    source,
                    None,
                    InputError::SegmentTooShort {
                        radial: r as u32,
                        segment: j as u32,
                        length,
                        min,
                    },
                ));
            }
        }
        chains.push(
            points
                .iter()
                .map(|p| Point3::new(p.x, p.y, 0.0))
                .collect::<Vec<_>>(),
        );
    }
    Skeleton::from_chains(&chains, source)
}

/// Slides joint `j` of radial `r` (1-based; 1 <= j < n_r) by `ds` mm along
/// its path (positive: toward the margin) and rebuilds the skeleton.
pub fn slide(
    skel: &Skeleton,
    r: usize,
    j: usize,
    ds: f64,
    opts: &IrjpOptions,
    source: &Path,
) -> Result<Skeleton> {
    slide_many(skel, &[(r, j, ds)], opts, source)
}

/// Slides several joints at once: each `(r, j, ds)` as in [`slide`].
pub fn slide_many(
    skel: &Skeleton,
    moves: &[(usize, usize, f64)],
    opts: &IrjpOptions,
    source: &Path,
) -> Result<Skeleton> {
    let mut arcs = rest_arcs(skel);
    for &(r, j, ds) in moves {
        if r == 0 || r > skel.radials() {
            return Err(Error::setting(
                "slide",
                format!("radial {r} does not exist (1..{})", skel.radials()),
            ));
        }
        let n = skel.segments(r);
        if n < 2 {
            return Err(Error::setting(
                "slide",
                format!(
                    "radial {r} has {n} segment{}: no joint of it can move (joint 0 is the root, joint {n} the margin)",
                    if n == 1 { "" } else { "s" }
                ),
            ));
        }
        if j == 0 || j >= n {
            return Err(Error::setting(
                "slide",
                format!(
                    "radial {r}, joint {j}: only joints 1..{} move (joint 0 is the root, joint {n} the margin)",
                    n.saturating_sub(1)
                ),
            ));
        }
        if !ds.is_finite() {
            return Err(Error::setting(
                "slide",
                format!("{ds} is not a finite length"),
            ));
        }
        arcs[r - 1][j] += ds;
    }
    rebuild(skel, &arcs, opts, source)
}

/// A parametric change of the joint lines: T(X) = c + f R(alpha) (X - c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pattern {
    /// Rotation alpha (rad); positive turns +y toward +x.
    pub alpha: f64,
    /// Spacing factor f about the pivot (1: unchanged), > 0.
    pub spacing: f64,
    /// Pivot in normalized planform coordinates (u = x/span,
    /// v = (y - y_min)/chord); `None`: [`default_pivot`].
    pub pivot: Option<[f64; 2]>,
}

impl Pattern {
    /// The identity pattern (alpha = 0, f = 1) about the default pivot.
    pub fn identity() -> Pattern {
        Pattern {
            alpha: 0.0,
            spacing: 1.0,
            pivot: None,
        }
    }
}

/// The default pivot (u, v): the mean x of the root joints, mid-chord.
pub fn default_pivot(skel: &Skeleton) -> [f64; 2] {
    let r_n = skel.radials();
    let x = (1..=r_n).map(|r| skel.rest_joint(r, 0).x).sum::<f64>() / r_n as f64;
    [x / skel.span(), 0.5]
}

/// The pivot point (mm) of normalized coordinates `uv` on `skel`.
pub(crate) fn pivot_point(skel: &Skeleton, uv: [f64; 2]) -> Point2<f64> {
    Point2::new(uv[0] * skel.span(), skel.y_min() + uv[1] * skel.chord())
}

/// Unit normal of the joint line through rest joint (r, j).
fn line_normal(skel: &Skeleton, r: usize, j: usize) -> Vector2<f64> {
    let at = |q: usize| {
        (q >= 1 && q <= skel.radials() && j <= skel.segments(q)).then(|| {
            let p = skel.rest_joint(q, j);
            Point2::new(p.x, p.y)
        })
    };
    let here = at(r).unwrap_or_else(Point2::origin);
    let d = match (at(r.wrapping_sub(1)), at(r + 1)) {
        (Some(a), Some(b)) => b - a,
        (Some(a), None) => here - a,
        (None, Some(b)) => b - here,
        (None, None) => {
            let path = RadialPath::of(skel, r);
            let t = path.tangent(path.joint_arcs()[j], Side::Outward);
            return t;
        }
    };
    let d = d / d.norm();
    Vector2::new(-d.y, d.x)
}

fn rotate(alpha: f64, v: Vector2<f64>) -> Vector2<f64> {
    let (s, c) = alpha.sin_cos();
    Vector2::new(c * v.x + s * v.y, -s * v.x + c * v.y)
}

fn check_pattern(p: &Pattern) -> Result<()> {
    if !p.alpha.is_finite() || p.alpha.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(Error::setting(
            "alpha",
            format!(
                "{} deg: must be finite and within +-90 degrees",
                p.alpha.to_degrees()
            ),
        ));
    }
    if !(p.spacing.is_finite() && p.spacing > 0.0) {
        return Err(Error::setting(
            "spacing",
            format!("{}: must be a positive factor", p.spacing),
        ));
    }
    if let Some(uv) = p.pivot {
        if !(uv[0].is_finite() && uv[1].is_finite()) {
            return Err(Error::setting("pivot", "both coordinates must be finite"));
        }
    }
    Ok(())
}

/// The arc lengths (mm) every joint takes under `pattern` (see the module
/// doc), in the layout of [`rest_arcs`]. `source` labels errors. Refuses a
/// joint whose nearest crossing lies past the root or the margin.
pub fn pattern_arcs(skel: &Skeleton, pattern: &Pattern, source: &Path) -> Result<Vec<Vec<f64>>> {
    check_pattern(pattern)?;
    let c = pivot_point(skel, pattern.pivot.unwrap_or_else(|| default_pivot(skel)));
    let mut arcs = rest_arcs(skel);
    for r in 1..=skel.radials() {
        let path = RadialPath::of(skel, r);
        let n = skel.segments(r);
        for (j, slot) in arcs[r - 1].iter_mut().enumerate().take(n).skip(1) {
            let p = path.points[j];
            // Written as p + (T(p) - p) so that the identity maps p to
            // itself exactly (c + (p - c) need not round back to p).
            let image = p + (rotate(pattern.alpha, p - c) * pattern.spacing - (p - c));
            let normal = rotate(pattern.alpha, line_normal(skel, r, j));
            let h: Vec<f64> = path
                .points
                .iter()
                .map(|q| normal.dot(&(q - image)))
                .collect();
            let sigma0 = path.arcs[j];
            let mut best: Option<f64> = None;
            let mut take = |s: f64| {
                if best.is_none_or(|b| (s - sigma0).abs() < (b - sigma0).abs()) {
                    best = Some(s);
                }
            };
            for (i, &hi) in h.iter().enumerate() {
                if hi == 0.0 {
                    take(path.arcs[i]);
                }
            }
            for i in 1..=n {
                let (ha, hb) = (h[i - 1], h[i]);
                let (sa, sb) = (path.arcs[i - 1], path.arcs[i]);
                let crosses = (ha < 0.0 && hb > 0.0) || (ha > 0.0 && hb < 0.0);
                let end = i == 1 || i == n;
                if crosses || (end && ha != hb) {
                    let s = sa + (sb - sa) * ha / (ha - hb);
                    let inside = s >= sa && s <= sb;
                    let before = i == 1 && s <= sa;
                    let after = i == n && s >= sb;
                    if inside || before || after {
                        take(s);
                    }
                }
            }
            let Some(s) = best else {
                return Err(Error::input(
                    source,
                    None,
                    InputError::other(
                        Some(format!("radial {r}, joint {j}")),
                        "the changed joint line does not cross the radial; use a smaller change",
                    ),
                ));
            };
            if s <= 0.0 || s >= path.length() {
                return Err(Error::input(
                    source,
                    None,
                    InputError::JointCrossing {
                        radial: r as u32,
                        joint: j as u32,
                        past: if s <= 0.0 { 0 } else { n as u32 },
                        is_margin: s > 0.0,
                    },
                ));
            }
            *slot = s;
        }
    }
    Ok(arcs)
}

/// Applies `pattern` to `skel` (see the module doc) and rebuilds it.
pub fn apply_pattern(
    skel: &Skeleton,
    pattern: &Pattern,
    opts: &IrjpOptions,
    source: &Path,
) -> Result<Skeleton> {
    let arcs = pattern_arcs(skel, pattern, source)?;
    rebuild(skel, &arcs, opts, source)
}

/// How fast one joint slides along its path as a pattern parameter moves
/// away from the identity, and on which side of its rest place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRate {
    /// d sigma / d parameter (mm per rad for alpha, mm per unit factor for f).
    pub rate: f64,
    /// The path segment the joint moves onto for a positive parameter step.
    pub side: Side,
}

/// Joint rates of the pattern parameters at the identity, for every
/// interior joint in the order of [`interior_joints`].
#[derive(Debug, Clone, PartialEq)]
pub struct PatternRates {
    /// The joints (r, j).
    pub joints: Vec<(usize, usize)>,
    /// d sigma / d alpha at alpha = 0, f = 1.
    pub alpha: Vec<JointRate>,
    /// d sigma / d f at alpha = 0, f = 1.
    pub spacing: Vec<JointRate>,
}

/// The exact joint rates of [`pattern_arcs`] at the identity, about the
/// pivot `pivot` (normalized; `None`: [`default_pivot`]). With the
/// joint-line normal n, the path tangent u and K = dR/dalpha at 0,
///
///   d sigma/d alpha = n . K (P - c) / (n . u),   d sigma/d f = n . (P - c) / (n . u).
///
/// Refuses a joint whose joint line runs along its radial (n . u = 0).
pub fn pattern_rates(skel: &Skeleton, pivot: Option<[f64; 2]>) -> Result<PatternRates> {
    let c = pivot_point(skel, pivot.unwrap_or_else(|| default_pivot(skel)));
    let joints = interior_joints(skel);
    let (mut alpha, mut spacing) = (Vec::new(), Vec::new());
    for &(r, j) in &joints {
        let path = RadialPath::of(skel, r);
        let p = path.points[j];
        let n = line_normal(skel, r, j);
        let k_pc = Vector2::new((p - c).y, -(p - c).x);
        let rate = |num: f64| -> Result<JointRate> {
            let sigma = path.arcs[j];
            let (out, inw) = (
                path.tangent(sigma, Side::Outward),
                path.tangent(sigma, Side::Inward),
            );
            let v_out = num / n.dot(&out);
            if !v_out.is_finite() {
                return Err(Error::setting(
                    "pattern",
                    format!("radial {r}, joint {j}: the joint line runs along the radial, so the pattern cannot move this joint"),
                ));
            }
            if v_out >= 0.0 {
                return Ok(JointRate {
                    rate: v_out,
                    side: Side::Outward,
                });
            }
            let v_in = num / n.dot(&inw);
            Ok(if v_in.is_finite() && v_in < 0.0 {
                JointRate {
                    rate: v_in,
                    side: Side::Inward,
                }
            } else {
                JointRate {
                    rate: v_out,
                    side: Side::Outward,
                }
            })
        };
        alpha.push(rate(n.dot(&k_pc))?);
        spacing.push(rate(n.dot(&(p - c)))?);
    }
    Ok(PatternRates {
        joints,
        alpha,
        spacing,
    })
}

/// Largest |total length change| (mm) of any radial of `changed` against
/// `original`, and the radial: zero up to rounding on straight radials,
/// the corner cut where a bent path's joint moved.
pub fn length_change(original: &Skeleton, changed: &Skeleton) -> (f64, usize) {
    (1..=original.radials().min(changed.radials()))
        .map(|r| {
            (
                (changed.radial_length(r) - original.radial_length(r)).abs(),
                r,
            )
        })
        .fold((0.0, 1), |a, b| if b.0 > a.0 { b } else { a })
}
