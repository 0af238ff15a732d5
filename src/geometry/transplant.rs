//! The paper's planform perturbation: one fin's internal joint arrangement
//! forced into another fin's planform.
//!
//! Russo et al. (2015, section 3.3 and figure 7) took the Atlantic
//! stingray's skeleton, added radial segments and joints at its edge until
//! its planform matched the cownose ray's, removed radials so that both had
//! the same number, and scaled it chord-wise and span-wise to the cownose
//! span and aspect ratio. [`transplant`] does the same on any two
//! skeletons:
//!
//! 1. Fill. The target planform is the polygon root_1, margin joints
//!    1..R, root_R of the target skeleton, scaled uniformly about
//!    (x = 0, y_min) so its chord equals the source's (the fill keeps the
//!    source's segment lengths relative to its chord). Each source radial
//!    whose margin joint lies strictly inside that polygon is extended along
//!    its last segment's direction with segments of its median length until
//!    the ray meets the polygon; the last joint sits exactly there. A last
//!    piece shorter than `min_segment_fraction` of the median length is
//!    merged into the segment before it; a gap that short with no segment
//!    added is left unfilled. Radials already on or past the target margin
//!    are kept as they are (the paper only adds segments) and counted.
//!    With `trim`, they are cut instead where their path first leaves the
//!    target (that crossing becomes the margin joint); a radial that leaves
//!    within the shortest piece of its root is dropped. On the shipped
//!    Atlantic/cownose pair trimming drops two root-corner radials, so R
//!    could not be matched: `trim` is off by default.
//! 2. Remove radials. With R_s source radials and R_t < R_s target radials,
//!    radials round(i (R_s - 1)/(R_t - 1)), i = 0..R_t, are kept (evenly
//!    spread, the first and last always kept). R_s < R_t is refused:
//!    radials are only removed.
//! 3. Scale. x by span_t/span and y about y_min by chord_t/chord, so span
//!    (largest x) and chord equal the target's, hence its aspect ratio
//!    span/chord too; y_min is moved to the target's.

use crate::error::{Error, Result};
use crate::model::regions::contains;
use crate::model::skeleton::Skeleton;
use nalgebra::{Point2, Point3, Vector2};
use serde::Serialize;
use std::path::Path;

/// Settings of [`transplant`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransplantSettings {
    /// Shortest last added piece, as a fraction of the radial's median
    /// segment length, in [0, 1).
    pub min_segment_fraction: f64,
    /// Also cut radials that reach past the target margin where their path
    /// leaves the target planform (see the module doc).
    pub trim: bool,
}

impl Default for TransplantSettings {
    fn default() -> Self {
        TransplantSettings {
            min_segment_fraction: 0.35,
            trim: false,
        }
    }
}

/// What [`transplant`] built and how.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transplant {
    /// The transplanted skeleton.
    #[serde(skip)]
    pub skeleton: Skeleton,
    /// Source radials that were extended.
    pub extended_radials: usize,
    /// Joints added in all.
    pub added_joints: usize,
    /// Source radials (1-based) already on or past the target margin.
    pub beyond_target: Vec<usize>,
    /// Of those, radials cut back to the target margin (with `trim`).
    pub trimmed_radials: usize,
    /// Joints removed by trimming.
    pub trimmed_joints: usize,
    /// Source radials (1-based) dropped because less than the shortest
    /// piece of them lies inside the target (with `trim`).
    pub dropped_radials: Vec<usize>,
    /// Source radials (1-based) removed to match R.
    pub removed_radials: Vec<usize>,
    /// Uniform scale that mapped the target planform onto the source.
    pub fill_scale: f64,
    /// Final x scale.
    pub scale_x: f64,
    /// Final y scale.
    pub scale_y: f64,
    /// Share of the transplant's link area whose link midpoints lie
    /// outside the target planform (0 when the planforms match).
    pub outside_area_fraction: f64,
}

/// The planform polygon of `skel`: root_1, margin joints 1..R, root_R (mm).
pub fn planform(skel: &Skeleton) -> Vec<Point2<f64>> {
    let r_n = skel.radials();
    let at = |r: usize, j: usize| {
        let p = skel.rest_joint(r, j);
        Point2::new(p.x, p.y)
    };
    let mut poly = vec![at(1, 0)];
    poly.extend((1..=r_n).map(|r| at(r, skel.segments(r))));
    poly.push(at(r_n, 0));
    poly
}

/// Smallest t > 0 where the ray p + t d meets the polygon's boundary.
fn ray_hit(poly: &[Point2<f64>], p: Point2<f64>, d: Vector2<f64>) -> Option<f64> {
    let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
    let mut best: Option<f64> = None;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let e = b - a;
        let den = cross(d, e);
        if den == 0.0 {
            continue;
        }
        let t = cross(a - p, e) / den;
        let u = cross(a - p, d) / den;
        if t > 1e-9 && (0.0..=1.0).contains(&u) && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    }
    best
}

/// `chain` cut where it first leaves the polygon: the joints inside, then
/// the crossing. A last piece shorter than `min` replaces the joint before
/// it; `None` when the radial leaves the polygon within `min` of its root.
fn trim_chain(
    poly: &[Point2<f64>],
    poly_uv: &[[f64; 2]],
    chain: &[Point2<f64>],
    min: f64,
) -> Option<Vec<Point2<f64>>> {
    let inside = |p: Point2<f64>| contains(poly_uv, [p.x, p.y]);
    let exit = (1..chain.len()).find(|&i| !inside(chain[i]))?;
    let (a, b) = (chain[exit - 1], chain[exit]);
    let d = (b - a).normalize();
    let t = if exit == 1 {
        if !inside(a + d * min) {
            return None;
        }
        ray_hit(poly, a + d * min, d).map(|t| t + min)
    } else {
        ray_hit(poly, a, d)
    }
    .filter(|&t| t <= (b - a).norm())?;
    let mut cut: Vec<Point2<f64>> = chain[..exit].to_vec();
    if t < min {
        if exit == 1 {
            return None;
        }
        cut.pop();
    }
    cut.push(a + d * t);
    Some(cut)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// What the fill did, counted over the source radials.
#[derive(Default)]
struct Fill {
    extended_radials: usize,
    added_joints: usize,
    beyond_target: Vec<usize>,
    trimmed_radials: usize,
    trimmed_joints: usize,
    dropped_radials: Vec<usize>,
}

/// Step 1 for radial `r` of `source`: its joints (xy) extended to `poly`,
/// or trimmed to it with `trim`; `None` when trimming drops it.
fn fill_radial(
    source: &Skeleton,
    r: usize,
    poly: &[Point2<f64>],
    poly_uv: &[[f64; 2]],
    settings: &TransplantSettings,
    fill: &mut Fill,
) -> Option<Vec<Point2<f64>>> {
    let f = settings.min_segment_fraction;
    let mut chain: Vec<Point2<f64>> = source
        .radial_joints(r)
        .iter()
        .map(|p| Point2::new(p.x, p.y))
        .collect();
    let n = chain.len() - 1;
    let tip = chain[n];
    let d = (tip - chain[n - 1]).normalize();
    let typical = median((1..=n).map(|s| source.segment(r, s).0).collect());
    let inside = contains(poly_uv, [tip.x, tip.y]);
    match (inside, ray_hit(poly, tip, d)) {
        (true, Some(t_hit)) => {
            let full = (t_hit / typical).floor();
            let rest = t_hit - full * typical;
            let mut m = full as usize;
            if rest < f * typical {
                if m == 0 {
                    return Some(chain);
                }
                m -= 1;
            }
            chain.extend((1..=m).map(|i| tip + d * (typical * i as f64)));
            chain.push(tip + d * t_hit);
            fill.extended_radials += 1;
            fill.added_joints += m + 1;
        }
        _ => {
            fill.beyond_target.push(r);
            if settings.trim {
                let cut = match trim_chain(poly, poly_uv, &chain, f * typical) {
                    Some(cut) => cut,
                    None => {
                        fill.dropped_radials.push(r);
                        return None;
                    }
                };
                fill.trimmed_joints += chain.len() - cut.len() + 1;
                fill.trimmed_radials += 1;
                chain = cut;
            }
        }
    }
    Some(chain)
}

/// Step 2: the indices of the `r_t` radials kept of `r_s >= r_t`, evenly
/// spread, the first and last always kept.
fn kept_indices(r_s: usize, r_t: usize) -> Vec<usize> {
    if r_s == r_t {
        (0..r_s).collect()
    } else {
        (0..r_t)
            .map(|i| ((i * (r_s - 1)) as f64 / (r_t - 1) as f64).round() as usize)
            .collect()
    }
}

/// Chains of rest joints, one a radial.
type Chains = Vec<Vec<Point3<f64>>>;

/// Step 3: `kept` scaled to `target`'s span and chord, y_min moved to the
/// target's; also the x and y scales.
fn scale_to_target(kept: &[&Vec<Point2<f64>>], target: &Skeleton) -> Result<(Chains, f64, f64)> {
    let (mut x_max, mut y_lo, mut y_hi) = (f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in kept.iter().flat_map(|c| c.iter()) {
        x_max = x_max.max(p.x);
        y_lo = y_lo.min(p.y);
        y_hi = y_hi.max(p.y);
    }
    let (sx, sy) = (target.span() / x_max, target.chord() / (y_hi - y_lo));
    if !(sx.is_finite() && sy.is_finite() && sx > 0.0 && sy > 0.0) {
        return Err(Error::setting(
            "transplant",
            "the filled planform has no positive span or chord",
        ));
    }
    let scaled = kept
        .iter()
        .map(|c| {
            c.iter()
                .map(|p| Point3::new(p.x * sx, target.y_min() + (p.y - y_lo) * sy, 0.0))
                .collect()
        })
        .collect();
    Ok((scaled, sx, sy))
}

/// Forces `source`'s internal joint arrangement into `target`'s planform
/// (see the module doc). `label` names the result in errors.
pub fn transplant(
    source: &Skeleton,
    target: &Skeleton,
    settings: &TransplantSettings,
    label: &Path,
) -> Result<Transplant> {
    let f = settings.min_segment_fraction;
    if !(0.0..1.0).contains(&f) {
        return Err(Error::setting(
            "min_segment_fraction",
            format!("{f}: must lie in [0, 1)"),
        ));
    }
    let (r_s, r_t) = (source.radials(), target.radials());
    if r_s < r_t {
        return Err(Error::setting(
            "transplant",
            format!("the source has {r_s} radials and the target {r_t}: radials are only removed, never added, so the source needs at least as many"),
        ));
    }
    let c = source.chord() / target.chord();
    let poly: Vec<Point2<f64>> = planform(target)
        .iter()
        .map(|p| Point2::new(c * p.x, source.y_min() + c * (p.y - target.y_min())))
        .collect();
    let poly_uv: Vec<[f64; 2]> = poly.iter().map(|p| [p.x, p.y]).collect();
    let mut fill = Fill::default();
    let (mut source_index, mut chains) = (Vec::with_capacity(r_s), Vec::with_capacity(r_s));
    for r in 1..=r_s {
        if let Some(chain) = fill_radial(source, r, &poly, &poly_uv, settings, &mut fill) {
            source_index.push(r);
            chains.push(chain);
        }
    }
    let r_s = chains.len();
    if r_s < r_t {
        return Err(Error::setting(
            "transplant",
            format!("only {r_s} source radials lie inside the target planform and the target has {r_t}: radials are only removed, never added"),
        ));
    }
    let keep = kept_indices(r_s, r_t);
    let removed_radials: Vec<usize> = (0..r_s)
        .filter(|i| !keep.contains(i))
        .map(|i| source_index[i])
        .collect();
    let kept: Vec<&Vec<Point2<f64>>> = keep.iter().map(|&i| &chains[i]).collect();
    let (scaled, sx, sy) = scale_to_target(&kept, target)?;
    let skeleton = Skeleton::from_chains(&scaled, label)?;
    let target_uv: Vec<[f64; 2]> = planform(target).iter().map(|p| [p.x, p.y]).collect();
    let outside: f64 = skeleton
        .links()
        .iter()
        .filter(|l| !contains(&target_uv, [l.midpoint.x, l.midpoint.y]))
        .map(|l| l.area)
        .sum();
    let outside_area_fraction = outside / skeleton.link_area();
    Ok(Transplant {
        skeleton,
        extended_radials: fill.extended_radials,
        added_joints: fill.added_joints,
        beyond_target: fill.beyond_target,
        trimmed_radials: fill.trimmed_radials,
        trimmed_joints: fill.trimmed_joints,
        dropped_radials: fill.dropped_radials,
        removed_radials,
        fill_scale: c,
        scale_x: sx,
        scale_y: sy,
        outside_area_fraction,
    })
}
