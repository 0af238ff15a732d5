//! The fin skeleton: rest joints, rigid segments and cross-brace links.
//!
//! Model (Russo et al. 2015, section 3.1; `MODEL.md`, "Skeleton"): radial
//! r = 1..R is a chain of joints j = 0..n_r; segment s joins joint s-1 to
//! joint s with rest length L_rs and transverse angle
//! beta_rs = atan2(dx, dy). The rest pose is the flat fin (z = 0): small
//! digitized rest z is flattened, larger z is refused. Cross-brace links tie
//! joint (r, s) to joint (r+1, s) for s = 1..min(n_r, n_r+1) (section 3.2,
//! eq. 7); each stands for the planform quadrilateral
//! (r,s-1),(r,s),(r+1,s),(r+1,s-1).
//!
//! A [`Skeleton`] is built once, validated, and never changed afterwards.

use crate::error::{Error, InputError, Result};
use crate::model::limits;
use nalgebra::{Point2, Point3};
use std::collections::BTreeMap;
use std::path::Path;

/// The header every joint table starts with.
pub(crate) const JOINT_HEADER: &str = "radial,joint,x,y,z";

/// One row of a joint table, as read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRow {
    /// Radial number, 1..R from the leading edge.
    pub radial: u32,
    /// Joint number, 0 at the fin root.
    pub joint: u32,
    /// Rest position (mm).
    pub position: Point3<f64>,
    /// 1-based line in the source file (0 when not read from a file).
    pub line: usize,
}

/// Options for building a skeleton.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SkeletonOptions {
    /// Largest |rest z| (mm) that is flattened with a warning; above it the
    /// table is refused. `None`: 1% of the chord. Finite and >= 0.
    pub max_rest_z: Option<f64>,
    /// Radials that cross each other in the rest pose are a warning instead
    /// of an error.
    pub allow_crossing: bool,
}

/// A cross-brace link between joint (r, s) and joint (r+1, s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Radial r (1-based): the link joins radial r to radial r+1.
    pub radial: usize,
    /// Joint s (1-based) on both radials.
    pub joint: usize,
    /// Rest length |U_rs(0) - U_r+1,s(0)| (mm), > 0.
    pub rest_length: f64,
    /// Planform area (mm^2) of the quadrilateral the link stands for.
    pub area: f64,
    /// Rest midpoint of the link in the plane (mm).
    pub midpoint: Point2<f64>,
}

/// The validated, immutable skeleton of one fin.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// Flattened rest joints, radial-major: radial r (0-based) holds
    /// `joints[offsets[r]..offsets[r + 1]]`, joint 0 first.
    joints: Vec<Point3<f64>>,
    offsets: Vec<usize>,
    /// Segment lengths (mm) and transverse angles (rad), radial-major:
    /// segment s (1-based) of radial r (0-based) at `offsets[r] - r + s - 1`.
    lengths: Vec<f64>,
    betas: Vec<f64>,
    links: Vec<Link>,
    max_segments: usize,
    y_min: f64,
    chord: f64,
    span: f64,
    max_rest_z: f64,
}

impl Skeleton {
    /// Builds and validates a skeleton from joint rows in any order.
    ///
    /// `file` labels errors. Returns the skeleton and warnings (rest z
    /// flattened). Refuses: duplicate (radial, joint), gaps in joint or radial
    /// numbering, radials with < 2 joints, < 2 radials, zero-length segments
    /// or links, and rest z above the tolerance.
    pub fn from_rows(
        rows: &[JointRow],
        file: &Path,
        opts: SkeletonOptions,
    ) -> Result<(Skeleton, Vec<String>)> {
        let err = |line: usize, what| Error::input(file, (line > 0).then_some(line), what);
        if let Some(tol) = opts.max_rest_z.filter(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(Error::setting(
                "max-rest-z",
                format!("{tol} mm: the flatness tolerance must be a finite number >= 0"),
            ));
        }
        let mut by_radial: BTreeMap<u32, BTreeMap<u32, JointRow>> = BTreeMap::new();
        for row in rows {
            let joints = by_radial.entry(row.radial).or_default();
            if let Some(first) = joints.get(&row.joint) {
                return Err(err(
                    row.line,
                    InputError::DuplicateJoint {
                        radial: row.radial,
                        joint: row.joint,
                        first_line: first.line,
                    },
                ));
            }
            joints.insert(row.joint, *row);
        }
        if by_radial.len() < 2 {
            let line = rows.first().map_or(0, |r| r.line);
            return Err(err(
                line,
                InputError::TooFewRadials {
                    radials: by_radial.len(),
                },
            ));
        }
        let mut radials = Vec::with_capacity(by_radial.len());
        for (expected, (&radial, joints)) in (1u32..).zip(&by_radial) {
            if radial != expected {
                let line = joints.values().next().map_or(0, |r| r.line);
                return Err(err(line, InputError::RadialGap { missing: expected }));
            }
            for (want, (&joint, row)) in (0u32..).zip(joints) {
                if joint != want {
                    return Err(err(
                        row.line,
                        InputError::JointGap {
                            radial,
                            missing: want,
                        },
                    ));
                }
            }
            if joints.len() < 2 {
                let line = joints.values().next().map_or(0, |r| r.line);
                return Err(err(
                    line,
                    InputError::TooFewJoints {
                        radial,
                        joints: joints.len(),
                    },
                ));
            }
            radials.push(joints.values().copied().collect::<Vec<_>>());
        }
        let (y_lo, y_hi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| {
                (a.0.min(r.position.y), a.1.max(r.position.y))
            });
        let tol = opts.max_rest_z.unwrap_or(0.01 * (y_hi - y_lo));
        let mut warnings = Vec::new();
        let mut worst: Option<&JointRow> = None;
        for row in radials.iter().flatten() {
            if row.position.z.abs() > worst.map_or(0.0, |w| w.position.z.abs()) {
                worst = Some(row);
            }
        }
        if let Some(w) = worst {
            if w.position.z.abs() > tol {
                return Err(err(
                    w.line,
                    InputError::NotFlat {
                        radial: w.radial,
                        joint: w.joint,
                        z: w.position.z,
                        tol,
                    },
                ));
            }
            warnings.push(format!(
                "{}: rest pose is not exactly flat (largest |z| = {:.3} mm at radial {}, joint {}); flattened to z = 0",
                file.display(),
                w.position.z.abs(),
                w.radial,
                w.joint
            ));
        }
        let chains: Vec<Vec<(Point3<f64>, usize)>> = radials
            .iter()
            .map(|r| r.iter().map(|j| (j.position, j.line)).collect())
            .collect();
        let skel = Self::build(&chains, file)?;
        let size = skel.span().max(skel.chord());
        if size < crate::model::limits::SMALL_FIN_MM {
            warnings.push(format!(
                "{}: the fin is {} mm across (span {:.4} mm, chord {:.4} mm): coordinates are read in mm; if the table is in metres or centimetres, scale it by 1000 or 10",
                file.display(),
                crate::model::limits::short(size),
                skel.span(),
                skel.chord()
            ));
        }
        if let Some(c) = skel.first_crossing() {
            let line = radials[c.radial - 1][c.segment].line;
            let what = InputError::CrossingRadials {
                radial: c.radial as u32,
                segment: c.segment as u32,
                other: c.other as u32,
                other_segment: c.other_segment as u32,
                x: c.at.x,
                y: c.at.y,
            };
            if !opts.allow_crossing {
                return Err(err(line, what));
            }
            warnings.push(format!("{}:{line}: {what}", file.display()));
        }
        Ok((skel, warnings))
    }

    /// The first pair of segments of different radials that cross in the
    /// rest pose (a proper crossing: touching ends do not count), found by
    /// a sweep over the segments sorted by their smallest x.
    fn first_crossing(&self) -> Option<Crossing> {
        let mut segs: Vec<(usize, usize, Point2<f64>, Point2<f64>)> = Vec::new();
        for r in 1..=self.radials() {
            let c = self.radial_joints(r);
            for s in 1..c.len() {
                segs.push((r, s, c[s - 1].xy(), c[s].xy()));
            }
        }
        segs.sort_by(|a, b| a.2.x.min(a.3.x).total_cmp(&b.2.x.min(b.3.x)));
        for (i, &(r, s, a, b)) in segs.iter().enumerate() {
            let x_hi = a.x.max(b.x);
            for &(q, t, c, d) in segs[i + 1..]
                .iter()
                .take_while(|g| g.2.x.min(g.3.x) <= x_hi)
            {
                if q == r {
                    continue;
                }
                if let Some(at) = proper_crossing(a, b, c, d) {
                    let ((radial, segment), (other, other_segment)) = if r < q {
                        ((r, s), (q, t))
                    } else {
                        ((q, t), (r, s))
                    };
                    return Some(Crossing {
                        radial,
                        segment,
                        other,
                        other_segment,
                        at,
                    });
                }
            }
        }
        None
    }

    /// Builds a skeleton from radials given as joint chains (mm), root first.
    /// Rest z is dropped (the rest pose is flat). `file` labels errors.
    pub fn from_chains(chains: &[Vec<Point3<f64>>], file: &Path) -> Result<Skeleton> {
        if chains.len() < 2 {
            return Err(Error::input(
                file,
                None,
                InputError::TooFewRadials {
                    radials: chains.len(),
                },
            ));
        }
        for (r, c) in chains.iter().enumerate() {
            if c.len() < 2 {
                return Err(Error::input(
                    file,
                    None,
                    InputError::TooFewJoints {
                        radial: r as u32 + 1,
                        joints: c.len(),
                    },
                ));
            }
            if let Some(p) = c.iter().find(|p| !(p.x.is_finite() && p.y.is_finite())) {
                return Err(Error::input(
                    file,
                    None,
                    InputError::other(
                        Some(format!("radial {}", r + 1)),
                        format!("joint at ({}, {}) is not finite", p.x, p.y),
                    ),
                ));
            }
        }
        let tagged: Vec<Vec<(Point3<f64>, usize)>> = chains
            .iter()
            .map(|c| c.iter().map(|p| (*p, 0)).collect())
            .collect();
        Self::build(&tagged, file)
    }

    fn build(chains: &[Vec<(Point3<f64>, usize)>], file: &Path) -> Result<Skeleton> {
        let line_of = |l: usize| (l > 0).then_some(l);
        if chains.iter().map(Vec::len).sum::<usize>() > limits::MAX_JOINTS {
            let (item, max) = ("joints".into(), limits::MAX_JOINTS);
            return Err(Error::input(file, None, InputError::TooMany { item, max }));
        }
        let mut joints = Vec::new();
        let mut offsets = vec![0];
        let mut lengths = Vec::new();
        let mut betas = Vec::new();
        for (r, chain) in chains.iter().enumerate() {
            check_coordinates(chain, r as u32 + 1, file)?;
        }
        check_planform(chains, file)?;
        for (r, chain) in chains.iter().enumerate() {
            check_root(chain, r as u32 + 1, file)?;
            for (j, &(p, line)) in chain.iter().enumerate() {
                let flat = Point3::new(p.x, p.y, 0.0);
                if j > 0 {
                    let prev: &Point3<f64> = joints.last().expect("joint 0 pushed first");
                    let (dx, dy) = (flat.x - prev.x, flat.y - prev.y);
                    let len = dx.hypot(dy);
                    if len <= 0.0 || !len.is_finite() {
                        return Err(Error::input(
                            file,
                            line_of(line),
                            InputError::ZeroSegment {
                                radial: r as u32 + 1,
                                segment: j as u32,
                                a: j as u32 - 1,
                                b: j as u32,
                            },
                        ));
                    }
                    lengths.push(len);
                    betas.push(dx.atan2(dy));
                }
                joints.push(flat);
            }
            offsets.push(joints.len());
        }
        let max_segments = chains.iter().map(|c| c.len() - 1).max().unwrap_or(0);
        let (mut y_min, mut y_max, mut x_max) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for p in &joints {
            y_min = y_min.min(p.y);
            y_max = y_max.max(p.y);
            x_max = x_max.max(p.x);
        }
        let max_rest_z = chains
            .iter()
            .flatten()
            .fold(0.0f64, |m, (p, _)| m.max(p.z.abs()));
        let mut skel = Skeleton {
            joints,
            offsets,
            lengths,
            betas,
            links: Vec::new(),
            max_segments,
            y_min,
            chord: y_max - y_min,
            span: x_max,
            max_rest_z,
        };
        for r in 1..skel.radials() {
            let n = skel.segments(r).min(skel.segments(r + 1));
            for s in 1..=n {
                let a = skel.rest_joint(r, s);
                let b = skel.rest_joint(r + 1, s);
                let rest_length = (b - a).norm();
                if rest_length <= 0.0 {
                    let line = chains.get(r).and_then(|c| c.get(s)).map_or(0, |j| j.1);
                    return Err(Error::input(
                        file,
                        line_of(line),
                        InputError::ZeroLink {
                            radial: r as u32,
                            next: r as u32 + 1,
                            joint: s as u32,
                        },
                    ));
                }
                let quad = [
                    skel.rest_joint(r, s - 1),
                    a,
                    b,
                    skel.rest_joint(r + 1, s - 1),
                ];
                let mut twice = 0.0;
                for i in 0..4 {
                    let (p, q) = (quad[i], quad[(i + 1) % 4]);
                    twice += p.x * q.y - q.x * p.y;
                }
                skel.links.push(Link {
                    radial: r,
                    joint: s,
                    rest_length,
                    area: 0.5 * twice.abs(),
                    midpoint: Point2::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y)),
                });
            }
        }
        Ok(skel)
    }

    /// Number of radials R.
    pub fn radials(&self) -> usize {
        self.offsets.len() - 1
    }

    /// S: segments of the longest radial.
    pub fn max_segments(&self) -> usize {
        self.max_segments
    }

    /// Segments n_r of radial `r` (1-based).
    pub fn segments(&self, r: usize) -> usize {
        self.offsets[r] - self.offsets[r - 1] - 1
    }

    /// Rest position (mm, z = 0) of joint `j` (0..=n_r) of radial `r` (1-based).
    pub fn rest_joint(&self, r: usize, j: usize) -> Point3<f64> {
        self.joints[self.offsets[r - 1] + j]
    }

    /// Rest joints of radial `r` (1-based), root first.
    pub fn radial_joints(&self, r: usize) -> &[Point3<f64>] {
        &self.joints[self.offsets[r - 1]..self.offsets[r]]
    }

    /// Length L_rs (mm) and transverse angle beta_rs (rad) of segment `s`
    /// (1-based) of radial `r` (1-based).
    pub fn segment(&self, r: usize, s: usize) -> (f64, f64) {
        let i = self.offsets[r - 1] - (r - 1) + s - 1;
        (self.lengths[i], self.betas[i])
    }

    /// Total rest length of radial `r` (mm).
    pub fn radial_length(&self, r: usize) -> f64 {
        (1..=self.segments(r)).map(|s| self.segment(r, s).0).sum()
    }

    /// The cross-brace links, ordered by radial then joint.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Smallest rest y of any joint (mm): chord station 0.
    pub fn y_min(&self) -> f64 {
        self.y_min
    }

    /// Chord C: extent of rest y (mm).
    pub fn chord(&self) -> f64 {
        self.chord
    }

    /// Span: largest rest x (mm), x measured from the body midline.
    pub fn span(&self) -> f64 {
        self.span
    }

    /// Largest |z| of the digitized rest pose before flattening (mm).
    pub fn max_rest_z(&self) -> f64 {
        self.max_rest_z
    }

    /// Total planform area covered by links (mm^2).
    pub fn link_area(&self) -> f64 {
        self.links.iter().map(|l| l.area).sum()
    }
}

/// The margin joint with the largest rest x (the fin tip); the first such
/// radial on ties.
pub fn tip_radial(skel: &Skeleton) -> usize {
    let mut best = 1;
    for r in 2..=skel.radials() {
        let x = |r: usize| skel.rest_joint(r, skel.segments(r)).x;
        if x(r) > x(best) {
            best = r;
        }
    }
    best
}

/// Two segments of different radials that cross (1-based numbers).
struct Crossing {
    radial: usize,
    segment: usize,
    other: usize,
    other_segment: usize,
    at: Point2<f64>,
}

/// The point where segments ab and cd cross, when each has the other's ends
/// strictly on opposite sides.
fn proper_crossing(
    a: Point2<f64>,
    b: Point2<f64>,
    c: Point2<f64>,
    d: Point2<f64>,
) -> Option<Point2<f64>> {
    let side = |p: Point2<f64>, q: Point2<f64>, o: Point2<f64>| {
        (q.x - p.x) * (o.y - p.y) - (q.y - p.y) * (o.x - p.x)
    };
    let (sa, sb) = (side(c, d, a), side(c, d, b));
    let (sc, sd) = (side(a, b, c), side(a, b, d));
    (sa * sb < 0.0 && sc * sd < 0.0).then(|| a + (b - a) * (sa / (sa - sb)))
}

fn at_line(file: &Path, line: usize, what: InputError) -> Error {
    Error::input(file, (line > 0).then_some(line), what)
}

/// Refuses a joint beyond [`limits::MAX_COORDINATE_MM`] (or NaN).
fn check_coordinates(chain: &[(Point3<f64>, usize)], radial: u32, file: &Path) -> Result<()> {
    let at = |line: usize, what| at_line(file, line, what);
    let max = limits::MAX_COORDINATE_MM;
    for (j, &(p, line)) in chain.iter().enumerate() {
        for (axis, value) in [("x", p.x), ("y", p.y), ("z", p.z)] {
            if value.is_nan() || value.abs() > max {
                let axis = axis.into();
                let joint = j as u32;
                let what = InputError::CoordinateTooLarge {
                    radial,
                    joint,
                    axis,
                    value,
                    max,
                };
                return Err(at(line, what));
            }
        }
    }
    Ok(())
}

/// Refuses a planform with no span (every joint at x <= 0: a left fin, whose
/// span would read as 0 mm) or no chord (every joint at one y).
fn check_planform(chains: &[Vec<(Point3<f64>, usize)>], file: &Path) -> Result<()> {
    let joints = || chains.iter().flatten();
    // The first joint with the largest x names the line.
    let outermost = joints().reduce(|a, b| if b.0.x > a.0.x { b } else { a });
    let Some(&(outer, line)) = outermost else {
        return Ok(());
    };
    if outer.x <= 0.0 {
        let what = InputError::NoSpan { x_max: outer.x };
        return Err(at_line(file, line, what));
    }
    let y = outer.y;
    if joints().all(|(p, _)| p.y == y) {
        return Err(at_line(file, 0, InputError::NoChord { y }));
    }
    Ok(())
}

/// Refuses a radial whose joint 0 is not its joint nearest the body
/// (smallest x): a radial numbered from the margin inward would be driven
/// from its tip.
fn check_root(chain: &[(Point3<f64>, usize)], radial: u32, file: &Path) -> Result<()> {
    let at = |line: usize, what| at_line(file, line, what);
    let (root, root_line) = chain[0];
    let inner = chain
        .iter()
        .enumerate()
        .skip(1)
        .find(|(_, j)| j.0.x < root.x);
    if let Some((joint, &(p, _))) = inner {
        let what = InputError::RootNotInnermost {
            radial,
            joint: joint as u32,
            x: p.x,
            root_x: root.x,
        };
        return Err(at(root_line, what));
    }
    Ok(())
}
