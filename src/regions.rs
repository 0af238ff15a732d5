//! Regional failure-strain limits of the cross-bracing and feasibility verdicts.
//!
//! Russo et al. (2015, section 2 and figure 9) measured the failure strain of
//! the connective tissue between radials by tensile tests at 10 sites in the
//! cownose ray and 4 in the Atlantic stingray. A region file states each
//! region as a polygon in normalized planform coordinates u = x/span,
//! v = (y - y_min)/chord with the failure strain's mean, SD and sample count.
//! A link belongs to the region containing its rest midpoint (the first one
//! listed, on a shared edge); a link no region contains goes to the nearest.
//!
//! A gait is feasible at level k when every link's peak strain is at most
//! mean - k*SD of its region. A link's failure probability takes its
//! threshold as Normal(mean, SD): P = Phi((strain - mean)/SD).
//!
//! File format (strains as fractions, not percent):
//!
//! ```toml
//! species = "cownose ray"          # optional
//! [[region]]
//! name = "P1"
//! polygon = [[0.0, 0.0], [0.45, 0.0], [0.45, 0.25], [0.0, 0.25]]
//! mean = 0.072
//! sd = 0.026
//! n = 4
//! ```

use crate::error::{toml_error, Error, InputError, Result};
use crate::kinematics::Workspace;
use crate::skeleton::Skeleton;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One region of a region file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Region name, unique in the file.
    pub name: String,
    /// Polygon vertices (u, v), at least 3, simple, non-zero area.
    pub polygon: Vec<[f64; 2]>,
    /// Mean failure strain (fraction), > 0.
    pub mean: f64,
    /// SD of the failure strain (fraction), >= 0.
    pub sd: f64,
    /// Number of tensile samples.
    pub n: u32,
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
    let tol = 1e-12;
    ((d1 > tol && d2 < -tol) || (d1 < -tol && d2 > tol))
        && ((d3 > tol && d4 < -tol) || (d3 < -tol && d4 > tol))
}

/// Distance from point p to segment ab.
fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Distance from p to the polygon's boundary.
fn boundary_dist(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    (0..poly.len())
        .map(|i| seg_dist(p, poly[i], poly[(i + 1) % poly.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Whether p lies inside the polygon or on its boundary (even-odd rule).
pub fn contains(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    if boundary_dist(poly, p) < 1e-12 {
        return true;
    }
    strictly_inside(poly, p)
}

fn strictly_inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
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
    inside && boundary_dist(poly, p) > 1e-9
}

/// A point strictly inside a simple polygon: the centroid of the first fan
/// triangle (from vertex 0) whose centroid is inside.
fn interior_point(poly: &[[f64; 2]]) -> Option<[f64; 2]> {
    (1..poly.len() - 1)
        .map(|i| {
            let (a, b, c) = (poly[0], poly[i], poly[i + 1]);
            [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0]
        })
        .find(|&p| strictly_inside(poly, p))
}

impl RegionSet {
    /// Parses and validates region TOML text; `file` labels errors.
    pub fn parse(text: &str, file: &Path) -> Result<RegionSet> {
        let mut set: RegionSet = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        set.source = file.to_path_buf();
        set.validate()?;
        Ok(set)
    }

    /// Reads a region file.
    pub fn read(path: &Path) -> Result<RegionSet> {
        let bytes = crate::io::read(path)?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|_| Error::input(path, None, InputError::NotText))?;
        RegionSet::parse(text, path)
    }

    /// The set as TOML text, with `comments` as leading `#` lines.
    pub fn to_toml(&self, comments: &[String]) -> Result<String> {
        let body = toml::to_string(self).map_err(|e| Error::setting("regions", e.to_string()))?;
        let mut out: String = comments.iter().map(|c| format!("# {c}\n")).collect();
        out.push_str(&body);
        Ok(out)
    }

    fn bad(&self, what: String) -> Error {
        Error::input(&self.source, None, InputError::Region(what))
    }

    /// Refuses: no regions, duplicate names, polygons with < 3 vertices,
    /// non-finite or zero-area or self-intersecting polygons, overlapping
    /// polygons, mean <= 0, SD < 0, n = 0.
    pub fn validate(&self) -> Result<()> {
        if self.regions.is_empty() {
            return Err(self.bad("the file defines no [[region]]".into()));
        }
        for (i, r) in self.regions.iter().enumerate() {
            let who = format!("region `{}`", r.name);
            if self.regions[..i].iter().any(|q| q.name == r.name) {
                return Err(self.bad(format!(
                    "{who} is defined twice: give each region its own name"
                )));
            }
            if !(r.mean.is_finite() && r.mean > 0.0) {
                return Err(self.bad(format!(
                    "{who}: mean failure strain {} must be a positive fraction (e.g. 0.099 for 9.9%)",
                    r.mean
                )));
            }
            if !(r.sd.is_finite() && r.sd >= 0.0) {
                return Err(self.bad(format!("{who}: SD {} must be >= 0", r.sd)));
            }
            if r.n == 0 {
                return Err(self.bad(format!(
                    "{who}: n = 0: a limit needs at least one tensile sample"
                )));
            }
            if r.mean > 10.0 {
                return Err(self.bad(format!(
                    "{who}: mean {} is over 1000%: strains are fractions, not percent",
                    r.mean
                )));
            }
            let p = &r.polygon;
            if p.len() < 3 {
                return Err(self.bad(format!(
                    "{who}: degenerate polygon: {} vertices, need at least 3",
                    p.len()
                )));
            }
            if p.iter().flatten().any(|v| !v.is_finite()) {
                return Err(self.bad(format!("{who}: polygon has a non-finite vertex")));
            }
            if twice_area(p).abs() < 1e-12 {
                return Err(self.bad(format!("{who}: degenerate polygon: zero area")));
            }
            let n = p.len();
            for a in 0..n {
                for b in a + 1..n {
                    if proper_crossing(p[a], p[(a + 1) % n], p[b], p[(b + 1) % n]) {
                        return Err(self.bad(format!(
                            "{who}: degenerate polygon: edges {} and {} cross (the polygon must be simple)",
                            a + 1,
                            b + 1
                        )));
                    }
                }
            }
        }
        for (i, a) in self.regions.iter().enumerate() {
            for b in &self.regions[i + 1..] {
                if overlap(&a.polygon, &b.polygon) {
                    return Err(self.bad(format!(
                        "regions `{}` and `{}` overlap: regions may share edges but not area",
                        a.name, b.name
                    )));
                }
            }
        }
        Ok(())
    }
}

/// Whether two simple polygons share interior area.
fn overlap(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    for i in 0..a.len() {
        for j in 0..b.len() {
            let (a0, a1) = (a[i], a[(i + 1) % a.len()]);
            if proper_crossing(a0, a1, b[j], b[(j + 1) % b.len()]) {
                return true;
            }
        }
    }
    let probe = |p: &[[f64; 2]], q: &[[f64; 2]]| {
        interior_point(p).is_some_and(|c| strictly_inside(q, c))
            || p.iter().any(|&v| strictly_inside(q, v))
    };
    probe(a, b) || probe(b, a)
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
    /// contains none of the links.
    pub fn new(skel: &Skeleton, set: &RegionSet) -> Result<Assignment> {
        let mut region_of = Vec::with_capacity(skel.links().len());
        let mut nearest_assigned = 0;
        for l in skel.links() {
            let p = [
                l.midpoint.x / skel.span(),
                (l.midpoint.y - skel.y_min()) / skel.chord(),
            ];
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
            return Err(set.bad(
                "the regions cover none of the fin: polygons are in u = x/span, v = (y - y_min)/chord, both 0..1"
                    .into(),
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
    /// Limit of each link (fraction): mean - k*SD of its region.
    pub link: Vec<f64>,
    /// Limit of each region.
    pub region: Vec<f64>,
    /// Region of each link.
    pub region_of: Vec<usize>,
    /// Links assigned to their nearest region.
    pub nearest_assigned: usize,
}

impl Limits {
    /// Limits of `skel`'s links from `set` at level `k` (finite). Refuses a
    /// level that makes a region's limit non-positive.
    pub fn new(skel: &Skeleton, set: &RegionSet, k: f64) -> Result<Limits> {
        if !k.is_finite() {
            return Err(Error::setting(
                "level",
                format!("{k} is not a finite number"),
            ));
        }
        let a = Assignment::new(skel, set)?;
        let region: Vec<f64> = set.regions.iter().map(|r| r.mean - k * r.sd).collect();
        if let Some((i, l)) = region.iter().enumerate().find(|(_, &l)| l <= 0.0) {
            return Err(Error::setting(
                "level",
                format!(
                    "k = {k} puts the limit of region `{}` at {l:.4} <= 0: use a smaller k",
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
        })
    }

    /// Uniform limits: every link of `skel` at `limit` (one region `all`).
    pub fn uniform(skel: &Skeleton, limit: f64) -> Limits {
        Limits {
            level: 0.0,
            link: vec![limit; skel.links().len()],
            region: vec![limit],
            region_of: vec![0; skel.links().len()],
            nearest_assigned: 0,
        }
    }
}

/// Probability that a threshold ~ Normal(mean, sd) lies below `strain`.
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
    /// Failure probability of each link (Normal threshold).
    #[serde(skip)]
    pub link_failure_probability: Vec<f64>,
    /// Peak strain / limit of each link.
    #[serde(skip)]
    pub link_share: Vec<f64>,
}

impl Verdict {
    /// The verdict of the gait evaluated in `ws` on `skel`.
    pub fn new(skel: &Skeleton, ws: &Workspace, set: &RegionSet, limits: &Limits) -> Verdict {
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
        for (l, link) in links.iter().enumerate() {
            let ri = limits.region_of[l];
            let e = ws.peak_strain(l);
            let lim = limits.link[l];
            let reg = &set.regions[ri];
            let p = failure_probability(e, reg.mean, reg.sd);
            probs.push(p);
            share.push(e / lim);
            total_area += link.area;
            let v = &mut regions[ri];
            v.links += 1;
            if e > lim {
                over_area += link.area;
                v.links_over += 1;
            }
            if v.peak_strain.is_none_or(|pk| e > pk) {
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
