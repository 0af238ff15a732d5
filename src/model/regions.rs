//! Regional failure-strain limits of the cross-bracing and feasibility verdicts.
//!
//! Russo et al. (2015, section 2 and figure 9) measured the failure strain of
//! the connective tissue between radials by tensile tests at 10 sites in the
//! cownose ray and 4 in the Atlantic stingray. A region file states each
//! region as a polygon in normalized planform coordinates u = x/span,
//! v = (y - y_min)/chord with the failure strain's mean, SD and sample count.
//! A link belongs to the region containing its rest midpoint (the first one
//! listed, on a shared edge); a link no region contains goes to the nearest
//! (smallest distance to its boundary, in (u, v)) and is counted.
//!
//! Each region's failure strain T follows the law its `distribution` names
//! ([`crate::model::failure_law`]): `normal` (also when the key is absent,
//! the meaning of the files written before it existed), `lognormal` or
//! `weibull`, with the region's mean and SD. A gait is feasible at level k
//! when every link's peak strain is at most its region's Phi(-k) quantile
//! of T: mean - k*SD for the Normal. A link's failure probability is
//! P(T <= strain).
//!
//! File format (strains as fractions, not percent):
//!
//! ```toml
//! species = "cownose ray"          # optional
//! [[region]]
//! name = "P1"
//! polygon = [[0.0, 0.0], [0.45, 0.0], [0.45, 0.25], [0.0, 0.25]]
//! distribution = "lognormal"       # normal | lognormal | weibull; normal if absent
//! mean = 0.072
//! sd = 0.026
//! n = 4
//! ```
//!
//! Refused, each with its own [`InputError`] naming the line: unknown keys,
//! no regions, duplicate names, degenerate polygons ([`PolygonFault`]),
//! overlapping polygons, mean outside (0, 10], SD < 0, n = 0, a Weibull
//! whose SD / mean lies outside [`WEIBULL_CV`]; and, once a
//! skeleton is given, a file whose polygons contain none of its links.
//! Geometric tests use an absolute tolerance of 1e-12 in (u, v); overlaps
//! thinner than 1e-7 are not detected.

use crate::error::{Error, InputError, PolygonFault, Result};
pub use crate::model::failure_law::{Distribution, FailureLaw};
use crate::model::kinematics::Workspace;
use crate::model::limits::{self, MAX_MEAN_STRAIN, WEIBULL_CV};
use crate::model::skeleton::Skeleton;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Whether `name` may name a region: 1 to [`crate::error::CLIP`]
/// characters, none a control character (names reach the terminal).
pub(crate) fn is_region_name(name: &str) -> bool {
    !name.is_empty()
        && name.chars().count() <= crate::error::CLIP
        && !name.chars().any(char::is_control)
}

/// One region of a region file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Region name, unique in the file.
    pub name: String,
    /// Polygon vertices (u, v), at least 3, simple, non-zero area.
    pub polygon: Vec<[f64; 2]>,
    /// The family of the failure strain's law; `normal` when the file
    /// omits the key.
    #[serde(default)]
    pub distribution: Distribution,
    /// Mean failure strain (fraction), > 0.
    pub mean: f64,
    /// SD of the failure strain (fraction), >= 0.
    pub sd: f64,
    /// Number of tensile samples.
    pub n: u32,
}

impl Region {
    /// The law of the region's failure strain; `None` only for a region
    /// [`RegionSet::validate`] refuses (a Weibull of too small or too large
    /// a spread).
    pub fn law(&self) -> Option<FailureLaw> {
        FailureLaw::new(self.distribution, self.mean, self.sd)
    }

    /// The limit at level k: the law's Phi(-k) quantile, mean - k*SD for the
    /// Normal (and for SD = 0).
    pub fn limit(&self, k: f64) -> f64 {
        match self.law() {
            Some(FailureLaw::Normal { .. } | FailureLaw::Point(_)) => self.mean - k * self.sd,
            Some(law) => law.quantile(failure_probability(-k, 0.0, 1.0)),
            None => f64::NAN,
        }
    }
}

/// The laws of a validated set's regions, in its order (the point mass at
/// the mean for a region whose law is undefined, which validation refuses).
pub(crate) fn laws(set: &RegionSet) -> Vec<FailureLaw> {
    set.regions
        .iter()
        .map(|r| r.law().unwrap_or(FailureLaw::Point(r.mean)))
        .collect()
}

/// A region file's contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSet {
    /// Free description (species, source).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub species: String,
    /// The regions.
    #[serde(rename = "region")]
    pub regions: Vec<Region>,
    /// The file the set was read from (for error messages).
    #[serde(skip)]
    pub source: PathBuf,
}

/// 1-based lines of one region's values (`None` when not read from text).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RegionLines {
    pub(crate) name: Option<usize>,
    pub(crate) polygon: Option<usize>,
    pub(crate) distribution: Option<usize>,
    pub(crate) mean: Option<usize>,
    pub(crate) sd: Option<usize>,
    pub(crate) n: Option<usize>,
}

const TOL: f64 = 1e-12;

/// The file name of a tensile record folder's sidecar (the records the
/// regions' failure strain statistics are measured from).
pub const SIDECAR_NAME: &str = "samples.toml";

/// The column header of a tensile record, as raygait writes and suggests it.
pub const RECORD_HEADER: &str = "time_s,load_N,displacement_mm";

/// Twice the signed area of a polygon.
fn twice_area(p: &[[f64; 2]]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Whether segments ab and cd cross at a point interior to both.
fn proper_crossing(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (cross(a, b, c), cross(a, b, d));
    let (d3, d4) = (cross(c, d, a), cross(c, d, b));
    ((d1 > TOL && d2 < -TOL) || (d1 < -TOL && d2 > TOL))
        && ((d3 > TOL && d4 < -TOL) || (d3 < -TOL && d4 > TOL))
}

/// Whether segments ab and cd share any point (crossing, touching or
/// running along each other).
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    proper_crossing(a, b, c, d)
        || seg_dist(a, c, d) <= TOL
        || seg_dist(b, c, d) <= TOL
        || seg_dist(c, a, b) <= TOL
        || seg_dist(d, a, b) <= TOL
}

/// Parameter t of the point nearest p on segment ab, and its distance.
fn seg_project(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (t, (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy))
}

/// Distance from point p to segment ab.
fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    seg_project(p, a, b).1
}

/// Distance from p to the polygon's boundary.
fn boundary_dist(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    (0..poly.len())
        .map(|i| seg_dist(p, poly[i], poly[(i + 1) % poly.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Whether p lies inside the polygon or on its boundary (even-odd rule,
/// boundary within 1e-12).
pub fn contains(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    boundary_dist(poly, p) <= TOL || even_odd(poly, p)
}

fn even_odd(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + n - 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Whether p lies inside the polygon, at least 1e-9 from its boundary.
fn strictly_inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    even_odd(poly, p) && boundary_dist(poly, p) > 1e-9
}

/// Why `p` is not a simple polygon with area, if it is not.
fn polygon_fault(p: &[[f64; 2]]) -> Option<PolygonFault> {
    let n = p.len();
    if n < 3 {
        return Some(PolygonFault::TooFewVertices { vertices: n });
    }
    if let Some(i) = p
        .iter()
        .position(|v| !(v[0].is_finite() && v[1].is_finite()))
    {
        return Some(PolygonFault::NonFinite { vertex: i + 1 });
    }
    if let Some(i) = (0..n).find(|&i| {
        let (a, b) = (p[(i + n - 1) % n], p[i]);
        (a[0] - b[0]).hypot(a[1] - b[1]) <= TOL
    }) {
        let (a, b) = (p[(i + n - 1) % n], p[i]);
        let (vertex, same_as) = if i == 0 { (n, 1) } else { (i + 1, i) };
        return Some(if a == b {
            PolygonFault::RepeatedVertex { vertex, same_as }
        } else {
            PolygonFault::TooClose {
                vertex,
                to: same_as,
                distance: (a[0] - b[0]).hypot(a[1] - b[1]),
            }
        });
    }
    let edge = |i: usize| (p[i], p[(i + 1) % n]);
    for a in 0..n {
        for b in a + 2..n {
            if a == 0 && b == n - 1 {
                continue;
            }
            let ((p0, p1), (q0, q1)) = (edge(a), edge(b));
            if segments_meet(p0, p1, q0, q1) {
                return Some(PolygonFault::SelfIntersecting {
                    edge_a: a + 1,
                    edge_b: b + 1,
                });
            }
        }
    }
    if twice_area(p).abs() <= TOL {
        return Some(PolygonFault::ZeroArea);
    }
    // Adjacent edges meet at their shared vertex by construction; they
    // overlap only when the boundary turns straight back on itself.
    for i in 0..n {
        let (a, v, b) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
        let (e0, e1) = ([v[0] - a[0], v[1] - a[1]], [b[0] - v[0], b[1] - v[1]]);
        let straight = cross(a, v, b).abs() <= TOL * e0[0].hypot(e0[1]) * e1[0].hypot(e1[1]);
        if straight && e0[0] * e1[0] + e0[1] * e1[1] < 0.0 {
            return Some(PolygonFault::SelfIntersecting {
                edge_a: if i == 0 { n } else { i },
                edge_b: i + 1,
            });
        }
    }
    None
}

/// The box [u_min, v_min, u_max, v_max] of polygon `p`.
fn bounding_box(p: &[[f64; 2]]) -> [f64; 4] {
    p.iter().fold(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, v| {
            [
                b[0].min(v[0]),
                b[1].min(v[1]),
                b[2].max(v[0]),
                b[3].max(v[1]),
            ]
        },
    )
}

/// A point inside both simple polygons, if their interiors share area.
///
/// The boundary of a shared area consists of pieces of the two boundaries.
/// Each edge of either polygon is split where the other polygon's boundary
/// meets it; a point just beside the middle of every piece, on each side,
/// is tested against both interiors, so every shared area wider than the
/// offset is found.
fn overlap_point(a: &[[f64; 2]], b: &[[f64; 2]]) -> Option<[f64; 2]> {
    const OFFSET: f64 = 1e-7;
    let probe = |p: &[[f64; 2]], q: &[[f64; 2]]| -> Option<[f64; 2]> {
        for i in 0..p.len() {
            let (e0, e1) = (p[i], p[(i + 1) % p.len()]);
            let mut ts = vec![0.0, 1.0];
            for j in 0..q.len() {
                let (f0, f1) = (q[j], q[(j + 1) % q.len()]);
                for v in [f0, f1] {
                    let (t, d) = seg_project(v, e0, e1);
                    if d <= TOL {
                        ts.push(t);
                    }
                }
                if proper_crossing(e0, e1, f0, f1) {
                    let (d0, d1) = (cross(f0, f1, e0), cross(f0, f1, e1));
                    ts.push(d0 / (d0 - d1));
                }
            }
            ts.sort_by(f64::total_cmp);
            let (dx, dy) = (e1[0] - e0[0], e1[1] - e0[1]);
            let len = dx.hypot(dy);
            let normal = [-dy / len * OFFSET, dx / len * OFFSET];
            for w in ts.windows(2) {
                let t = 0.5 * (w[0] + w[1]);
                let m = [e0[0] + t * dx, e0[1] + t * dy];
                for sign in [1.0, -1.0] {
                    let c = [m[0] + sign * normal[0], m[1] + sign * normal[1]];
                    if strictly_inside(p, c) && strictly_inside(q, c) {
                        return Some(c);
                    }
                }
            }
        }
        None
    };
    probe(a, b).or_else(|| probe(b, a))
}

impl RegionSet {
    /// Refuses: no regions, duplicate names, mean outside (0, 10], SD < 0 or
    /// not finite, a Weibull whose SD / mean lies outside [`WEIBULL_CV`],
    /// n = 0, degenerate polygons (< 3 vertices, non-finite or
    /// repeated vertices, zero area, self-intersecting), overlapping
    /// polygons. Each fault is its own [`InputError`] variant.
    pub fn validate(&self) -> Result<()> {
        self.check(&[])
    }

    /// The one validation of a set (see [`RegionSet::validate`]); `lines`
    /// gives each region's source lines for the errors, or is empty.
    pub(crate) fn check(&self, lines: &[RegionLines]) -> Result<()> {
        let bad = |line: Option<usize>, what| Error::input(&self.source, line, what);
        if self.regions.is_empty() {
            return Err(bad(None, InputError::NoRegions));
        }
        for (i, r) in self.regions.iter().enumerate() {
            let at = lines.get(i).copied().unwrap_or_default();
            let region = r.name.clone();
            if !is_region_name(&r.name) {
                let name = crate::error::clip(&r.name);
                return Err(bad(at.name, InputError::RegionName { name }));
            }
            if self.regions[..i].iter().any(|q| q.name == r.name) {
                return Err(bad(at.name, InputError::DuplicateRegion { name: region }));
            }
            if !(r.mean.is_finite() && r.mean > 0.0 && r.mean <= MAX_MEAN_STRAIN) {
                return Err(bad(
                    at.mean,
                    InputError::RegionMean {
                        region,
                        mean: r.mean,
                    },
                ));
            }
            if !(r.sd.is_finite() && r.sd >= 0.0) {
                return Err(bad(at.sd, InputError::RegionSd { region, sd: r.sd }));
            }
            if r.law().is_none() {
                let (cv, lo, hi) = (r.sd / r.mean, WEIBULL_CV.0, WEIBULL_CV.1);
                let what = InputError::RegionSpread { region, cv, lo, hi };
                return Err(bad(at.distribution.or(at.sd), what));
            }
            if r.n == 0 {
                return Err(bad(at.n, InputError::RegionSamples { region }));
            }
            if r.polygon.len() > limits::MAX_POLYGON_VERTICES {
                let (item, max) = (
                    format!("vertices of region {region}"),
                    limits::MAX_POLYGON_VERTICES,
                );
                return Err(bad(at.polygon, InputError::TooMany { item, max }));
            }
            if let Some(fault) = polygon_fault(&r.polygon) {
                return Err(bad(
                    at.polygon,
                    InputError::DegeneratePolygon { region, fault },
                ));
            }
        }
        let vertices: usize = self.regions.iter().map(|r| r.polygon.len()).sum();
        if vertices > limits::MAX_REGION_VERTICES {
            let (item, max) = ("polygon vertices".into(), limits::MAX_REGION_VERTICES);
            return Err(bad(None, InputError::TooMany { item, max }));
        }
        let boxes: Vec<[f64; 4]> = self
            .regions
            .iter()
            .map(|r| bounding_box(&r.polygon))
            .collect();
        for (i, a) in self.regions.iter().enumerate() {
            for (j, b) in self.regions.iter().enumerate().skip(i + 1) {
                // Interiors share area only if the boxes' interiors do; the
                // box test spares the quadratic probe for most pairs.
                let (p, q) = (boxes[i], boxes[j]);
                if p[2] <= q[0] || q[2] <= p[0] || p[3] <= q[1] || q[3] <= p[1] {
                    continue;
                }
                if let Some([u, v]) = overlap_point(&a.polygon, &b.polygon) {
                    let line = lines.get(j).and_then(|l| l.polygon);
                    return Err(bad(
                        line,
                        InputError::OverlappingRegions {
                            a: a.name.clone(),
                            b: b.name.clone(),
                            u,
                            v,
                        },
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Rest midpoint of every link of `skel` in (u, v) = (x/span, (y - y_min)/chord).
pub(crate) fn link_uv(skel: &Skeleton) -> Vec<[f64; 2]> {
    skel.links()
        .iter()
        .map(|l| {
            [
                l.midpoint.x / skel.span(),
                (l.midpoint.y - skel.y_min()) / skel.chord(),
            ]
        })
        .collect()
}

/// Links of one skeleton assigned to the regions of one set.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// Region index of each link (into `RegionSet::regions`).
    pub region_of: Vec<usize>,
    /// Links that no region contains, assigned to the nearest.
    pub nearest_assigned: usize,
}

impl Assignment {
    /// Assigns every link of `skel` by its rest midpoint. Refuses a set that
    /// contains none of the links ([`InputError::RegionsMissFin`]).
    /// Precondition: `set` is validated (at least one region).
    pub fn new(skel: &Skeleton, set: &RegionSet) -> Result<Assignment> {
        let mut region_of = Vec::with_capacity(skel.links().len());
        let mut nearest_assigned = 0;
        for p in link_uv(skel) {
            let hit = set.regions.iter().position(|r| contains(&r.polygon, p));
            let idx = hit.unwrap_or_else(|| {
                nearest_assigned += 1;
                (0..set.regions.len())
                    .min_by(|&a, &b| {
                        boundary_dist(&set.regions[a].polygon, p)
                            .total_cmp(&boundary_dist(&set.regions[b].polygon, p))
                    })
                    .unwrap_or(0)
            });
            region_of.push(idx);
        }
        if nearest_assigned == region_of.len() {
            return Err(Error::input(
                &set.source,
                None,
                InputError::RegionsMissFin {
                    links: region_of.len(),
                },
            ));
        }
        Ok(Assignment {
            region_of,
            nearest_assigned,
        })
    }
}

/// Per-link strain limits at one level k.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// The level k.
    pub level: f64,
    /// Limit of each link (fraction): its region's [`Region::limit`].
    pub link: Vec<f64>,
    /// Limit of each region.
    pub region: Vec<f64>,
    /// Region of each link.
    pub region_of: Vec<usize>,
    /// Links assigned to their nearest region.
    pub nearest_assigned: usize,
    /// The region set the limits come from (names and failure-strain
    /// statistics), so that a verdict needs the limits alone.
    set: RegionSet,
}

impl Limits {
    /// The region set these limits were built from.
    pub fn regions(&self) -> &RegionSet {
        &self.set
    }

    /// Limits of `skel`'s links from `set` at level `k` (finite). Refuses a
    /// level that makes a region's limit non-positive (a Normal's mean - k*SD)
    /// or not a number (a quantile beyond double precision).
    pub fn new(skel: &Skeleton, set: &RegionSet, k: f64) -> Result<Limits> {
        if !k.is_finite() {
            return Err(Error::setting(
                "level",
                format!("{k} is not a finite number"),
            ));
        }
        let a = Assignment::new(skel, set)?;
        let region: Vec<f64> = set.regions.iter().map(|r| r.limit(k)).collect();
        if let Some((i, l)) = region
            .iter()
            .enumerate()
            .find(|(_, &l)| l.is_nan() || l <= 0.0)
        {
            return Err(Error::setting(
                "level",
                format!(
                    "k = {k} puts the limit of region `{}` at {l:.4}, not a positive strain: use a smaller k",
                    set.regions[i].name
                ),
            ));
        }
        Ok(Limits {
            level: k,
            link: a.region_of.iter().map(|&r| region[r]).collect(),
            region,
            region_of: a.region_of,
            nearest_assigned: a.nearest_assigned,
            set: set.clone(),
        })
    }

    /// Uniform limits: every link of `skel` at `limit` (one region `all`,
    /// a failure strain of exactly `limit`, no polygon).
    pub fn uniform(skel: &Skeleton, limit: f64) -> Limits {
        Limits {
            level: 0.0,
            link: vec![limit; skel.links().len()],
            region: vec![limit],
            region_of: vec![0; skel.links().len()],
            nearest_assigned: 0,
            set: RegionSet {
                species: String::new(),
                regions: vec![Region {
                    name: "all".into(),
                    polygon: Vec::new(),
                    distribution: Distribution::Normal,
                    mean: limit,
                    sd: 0.0,
                    n: 0,
                }],
                source: PathBuf::from("<uniform limit>"),
            },
        }
    }
}

/// Probability that a threshold ~ Normal(mean, sd) lies below `strain` (the
/// `normal` law; [`FailureLaw::failure_probability`] for any).
pub fn failure_probability(strain: f64, mean: f64, sd: f64) -> f64 {
    if sd > 0.0 {
        0.5 * statrs::function::erf::erfc(-(strain - mean) / (sd * std::f64::consts::SQRT_2))
    } else if strain >= mean {
        1.0
    } else {
        0.0
    }
}

/// Per-region part of a verdict (the `regions` list of the JSON contract).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionVerdict {
    /// Region name.
    pub name: String,
    /// Limit at the level (fraction).
    pub limit: f64,
    /// Largest peak strain of its links (fraction); `null` without links.
    pub peak_strain: Option<f64>,
    /// Radial r of the worst link (link r-(r+1)).
    pub worst_radial: Option<usize>,
    /// Joint s of the worst link.
    pub worst_joint: Option<usize>,
    /// limit - peak_strain (fraction); negative when exceeded.
    pub margin: Option<f64>,
    /// Links in the region.
    pub links: usize,
    /// Links over the limit.
    pub links_over: usize,
    /// Largest link failure probability in the region.
    pub max_failure_probability: Option<f64>,
}

/// A feasibility verdict of one evaluated gait.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// Every link's peak strain is at most its limit.
    pub feasible: bool,
    /// The level k.
    pub level: f64,
    /// Area-weighted fraction of the fin (link areas) above its limit.
    pub exceed_area_fraction: f64,
    /// Per region.
    pub regions: Vec<RegionVerdict>,
    /// Links assigned to their nearest region (no region contains them).
    pub nearest_assigned_links: usize,
    /// Failure probability of each link, P(T <= peak strain) under its
    /// region's law.
    #[serde(skip)]
    pub link_failure_probability: Vec<f64>,
    /// Peak strain / limit of each link.
    #[serde(skip)]
    pub link_share: Vec<f64>,
}

impl Verdict {
    /// The verdict of the gait evaluated in `ws` on `skel`. Precondition:
    /// `limits` were built by [`Limits::new`] (or [`Limits::uniform`]) for
    /// `skel` (one limit per link, one per region).
    pub fn new(skel: &Skeleton, ws: &Workspace, limits: &Limits) -> Verdict {
        let peaks: Vec<f64> = (0..skel.links().len()).map(|l| ws.peak_strain(l)).collect();
        Verdict::judge(skel, &peaks, limits)
    }

    /// The verdict of peak strains `peaks` (one per link of `skel`, in
    /// its order). A peak that is not a finite number counts as over its
    /// limit, so a verdict over a NaN is never feasible. Refused unless
    /// there is one peak, and one limit, per link of `skel`.
    pub fn from_peaks(skel: &Skeleton, peaks: &[f64], limits: &Limits) -> Result<Verdict> {
        let links = skel.links().len();
        for (what, n) in [("peaks", peaks.len()), ("limits", limits.link.len())] {
            if n != links {
                return Err(Error::setting(
                    what,
                    format!("{n} given for a skeleton of {links} links: one per link"),
                ));
            }
        }
        Ok(Verdict::judge(skel, peaks, limits))
    }

    /// [`Verdict::from_peaks`] on lengths already known to match.
    fn judge(skel: &Skeleton, peaks: &[f64], limits: &Limits) -> Verdict {
        let set = limits.regions();
        let links = skel.links();
        let mut regions: Vec<RegionVerdict> = set
            .regions
            .iter()
            .zip(&limits.region)
            .map(|(r, &limit)| RegionVerdict {
                name: r.name.clone(),
                limit,
                peak_strain: None,
                worst_radial: None,
                worst_joint: None,
                margin: None,
                links: 0,
                links_over: 0,
                max_failure_probability: None,
            })
            .collect();
        let (mut over_area, mut total_area) = (0.0, 0.0);
        let mut probs = Vec::with_capacity(links.len());
        let mut share = Vec::with_capacity(links.len());
        let laws = laws(set);
        for (l, link) in links.iter().enumerate() {
            let ri = limits.region_of[l];
            let e = peaks[l];
            let lim = limits.link[l];
            let p = laws[ri].failure_probability(e);
            probs.push(p);
            share.push(e / lim);
            total_area += link.area;
            let v = &mut regions[ri];
            v.links += 1;
            if e.is_nan() || e > lim {
                over_area += link.area;
                v.links_over += 1;
            }
            if v.peak_strain.is_none_or(|pk| e > pk || e.is_nan()) {
                v.peak_strain = Some(e);
                v.worst_radial = Some(link.radial);
                v.worst_joint = Some(link.joint);
                v.margin = Some(lim - e);
            }
            v.max_failure_probability = Some(v.max_failure_probability.map_or(p, |q| q.max(p)));
        }
        Verdict {
            feasible: regions.iter().all(|r| r.links_over == 0),
            level: limits.level,
            exceed_area_fraction: if total_area > 0.0 {
                over_area / total_area
            } else {
                0.0
            },
            regions,
            nearest_assigned_links: limits.nearest_assigned,
            link_failure_probability: probs,
            link_share: share,
        }
    }

    /// Names of regions whose worst link is within `tol` of its limit or over it.
    pub fn binding_regions(&self, tol: f64) -> Vec<String> {
        self.regions
            .iter()
            .filter(|r| r.margin.is_some_and(|m| m <= tol))
            .map(|r| r.name.clone())
            .collect()
    }
}
