//! The local, exact part (see the parent module doc): joint-slide
//! Jacobians, the trailing edge at mid-span, [`local_sensitivity`] and the
//! per-joint map.

use crate::analysis::amplitude::AmplitudeOracle;
use crate::error::{Error, Result};
use crate::geometry::irjp::{
    apply_pattern, default_pivot, interior_joints, pattern_rates, IrjpOptions, JointRate, Pattern,
    PatternRates, RadialPath, Side,
};
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::{Limits, RegionSet};
use crate::model::skeleton::tip_radial;
use crate::model::skeleton::Skeleton;
use nalgebra::{Vector2, Vector3};
use serde::Serialize;
use std::path::Path;

/// The margin point of the trailing edge at mid-span (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MidspanTrailingEdge {
    /// x = span/2 (mm).
    pub x_mm: f64,
    /// Radial of the margin joint on the tip side.
    pub radial_a: usize,
    /// Radial of the margin joint on the root side (radial_a + 1).
    pub radial_b: usize,
    /// Weight of radial_b in the interpolation.
    pub weight: f64,
}

/// Extremes of the mid-span trailing-edge z over one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EdgeMotion {
    /// Largest z: the largest upward displacement from the rest plane (mm).
    pub max_z_mm: f64,
    /// Smallest z (mm).
    pub min_z_mm: f64,
    /// max - min (mm).
    pub peak_to_peak_mm: f64,
    /// Sample of the largest z.
    #[serde(skip)]
    pub k_max: usize,
    /// Sample of the smallest z.
    #[serde(skip)]
    pub k_min: usize,
}

impl MidspanTrailingEdge {
    /// Locates the point on `skel`. Refuses a skeleton whose trailing-edge
    /// margin joints never straddle x = span/2.
    pub fn new(skel: &Skeleton) -> Result<MidspanTrailingEdge> {
        let x = 0.5 * skel.span();
        let mx = |r: usize| skel.rest_joint(r, skel.segments(r)).x;
        for a in tip_radial(skel)..skel.radials() {
            let (xa, xb) = (mx(a), mx(a + 1));
            if (xa - x) * (xb - x) <= 0.0 && xa != xb {
                return Ok(MidspanTrailingEdge {
                    x_mm: x,
                    radial_a: a,
                    radial_b: a + 1,
                    weight: (xa - x) / (xa - xb),
                });
            }
        }
        Err(Error::setting(
            "trailing edge",
            "no two neighbouring trailing-edge margin joints straddle x = span/2",
        ))
    }

    /// z (mm) of the point at sample `k` of an evaluated workspace.
    pub fn z(&self, ws: &Workspace, k: usize) -> f64 {
        (1.0 - self.weight) * ws.margin_z(k, self.radial_a)
            + self.weight * ws.margin_z(k, self.radial_b)
    }

    /// Extremes over the workspace's samples.
    pub fn motion(&self, ws: &Workspace) -> EdgeMotion {
        let (mut k_max, mut k_min) = (0, 0);
        for k in 1..ws.samples() {
            if self.z(ws, k) > self.z(ws, k_max) {
                k_max = k;
            }
            if self.z(ws, k) < self.z(ws, k_min) {
                k_min = k;
            }
        }
        let (hi, lo) = (self.z(ws, k_max), self.z(ws, k_min));
        EdgeMotion {
            max_z_mm: hi,
            min_z_mm: lo,
            peak_to_peak_mm: hi - lo,
            k_max,
            k_min,
        }
    }
}

/// One entry of a sparse slide derivative: d(quantity)/d(sigma of a joint)
/// on both sides of the joint's rest place (per mm of slide).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideEntry {
    /// Column: index into [`SlideJacobian::joints`].
    pub joint: usize,
    /// Derivative for a slide onto the outward path segment.
    pub outward: f64,
    /// Derivative for a slide onto the inward path segment.
    pub inward: f64,
}

impl SlideEntry {
    fn on(&self, side: Side) -> f64 {
        match side {
            Side::Outward => self.outward,
            Side::Inward => self.inward,
        }
    }
}

/// Exact derivatives of link peak strains, link areas and margin z with
/// respect to sliding each interior joint along its path (see the module
/// doc), at one evaluated gait.
#[derive(Debug, Clone, PartialEq)]
pub struct SlideJacobian {
    joints: Vec<(usize, usize)>,
    column: Vec<Vec<Option<usize>>>,
    tangents: Vec<[Vector2<f64>; 2]>,
    peak: Vec<Vec<SlideEntry>>,
    area: Vec<Vec<SlideEntry>>,
}

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

fn v2(p: nalgebra::Point3<f64>) -> Vector2<f64> {
    Vector2::new(p.x, p.y)
}

impl SlideJacobian {
    /// Builds the derivatives from `ws`, evaluated on `skel` with `record`.
    pub fn new(skel: &Skeleton, ws: &Workspace) -> Result<SlideJacobian> {
        if !ws.options().record {
            return Err(Error::setting(
                "workspace",
                "slide derivatives need a workspace built with `record`",
            ));
        }
        let joints = interior_joints(skel);
        let mut column: Vec<Vec<Option<usize>>> = (1..=skel.radials())
            .map(|r| vec![None; skel.segments(r) + 1])
            .collect();
        let mut tangents = Vec::with_capacity(joints.len());
        for (c, &(r, j)) in joints.iter().enumerate() {
            column[r - 1][j] = Some(c);
            let path = RadialPath::of(skel, r);
            let s = path.joint_arcs()[j];
            tangents.push([
                path.tangent(s, Side::Outward),
                path.tangent(s, Side::Inward),
            ]);
        }
        let mut jac = SlideJacobian {
            joints,
            column,
            tangents,
            peak: Vec::new(),
            area: Vec::new(),
        };
        for (l, link) in skel.links().iter().enumerate() {
            let (r, s) = (link.radial, link.joint);
            let k = ws.peak_sample(l);
            let d = v3(ws.position(k, r + 1, s)) - v3(ws.position(k, r, s));
            let dist = d.norm();
            let l0 = link.rest_length;
            let rest_d = v2(skel.rest_joint(r + 1, s)) - v2(skel.rest_joint(r, s));
            let mut peak = Vec::new();
            for (q, sign) in [(r, -1.0), (r + 1, 1.0)] {
                for j in 1..=s.min(skel.segments(q).saturating_sub(1)) {
                    let Some(c) = jac.column[q - 1][j] else {
                        continue;
                    };
                    let mut both = [0.0; 2];
                    for (side, out) in both.iter_mut().enumerate() {
                        let t = jac.tangents[c][side];
                        let dp = joint_velocity(skel, ws, q, j, s, k, t);
                        let mut de = d.dot(&(dp * sign)) / (dist * l0);
                        if j == s {
                            let dl0 = sign * rest_d.dot(&t) / l0;
                            de -= dist * dl0 / (l0 * l0);
                        }
                        *out = de;
                    }
                    peak.push(SlideEntry {
                        joint: c,
                        outward: both[0],
                        inward: both[1],
                    });
                }
            }
            jac.peak.push(peak);
            let quad = [(r, s - 1), (r, s), (r + 1, s), (r + 1, s - 1)];
            let pts: Vec<Vector2<f64>> = quad
                .iter()
                .map(|&(q, j)| v2(skel.rest_joint(q, j)))
                .collect();
            let twice: f64 = (0..4)
                .map(|i| {
                    let (a, b) = (pts[i], pts[(i + 1) % 4]);
                    a.x * b.y - b.x * a.y
                })
                .sum();
            let mut area = Vec::new();
            for (i, &(q, j)) in quad.iter().enumerate() {
                let Some(c) = jac.column[q - 1][j] else {
                    continue;
                };
                let (next, prev) = (pts[(i + 1) % 4], pts[(i + 3) % 4]);
                let grad = Vector2::new(next.y - prev.y, prev.x - next.x);
                let f = 0.5 * twice.signum();
                let [to, ti] = jac.tangents[c];
                area.push(SlideEntry {
                    joint: c,
                    outward: f * grad.dot(&to),
                    inward: f * grad.dot(&ti),
                });
            }
            jac.area.push(area);
        }
        Ok(jac)
    }

    /// The interior joints (r, j), one per column.
    pub fn joints(&self) -> &[(usize, usize)] {
        &self.joints
    }

    /// The column of joint (r, j), if it is interior.
    pub fn column_of(&self, r: usize, j: usize) -> Option<usize> {
        self.column
            .get(r.wrapping_sub(1))?
            .get(j)
            .copied()
            .flatten()
    }

    /// d(peak strain of link `l`)/d sigma (per mm), nonzero entries.
    pub fn peak(&self, l: usize) -> &[SlideEntry] {
        &self.peak[l]
    }

    /// d(area of link `l`)/d sigma (mm^2 per mm), nonzero entries.
    pub fn area(&self, l: usize) -> &[SlideEntry] {
        &self.area[l]
    }

    /// d(margin z of radial `r` at sample `k`)/d sigma (mm per mm), for the
    /// interior joints of radial `r`. `ws` must be the workspace this
    /// Jacobian was built from.
    pub fn margin_z(&self, skel: &Skeleton, ws: &Workspace, r: usize, k: usize) -> Vec<SlideEntry> {
        let n = skel.segments(r);
        (1..n)
            .filter_map(|j| {
                let c = self.column_of(r, j)?;
                let [to, ti] = self.tangents[c];
                Some(SlideEntry {
                    joint: c,
                    outward: joint_velocity(skel, ws, r, j, n, k, to).z,
                    inward: joint_velocity(skel, ws, r, j, n, k, ti).z,
                })
            })
            .collect()
    }

    /// The derivative along pattern joint rates: sum of entry * rate, each
    /// on the side the joint moves to.
    pub fn along(entries: &[SlideEntry], rates: &[JointRate]) -> f64 {
        entries
            .iter()
            .map(|e| e.on(rates[e.joint].side) * rates[e.joint].rate)
            .sum()
    }
}

/// dP_{q,s}(sample k)/d sigma_{q,j} for a slide of joint j along tangent t.
fn joint_velocity(
    skel: &Skeleton,
    ws: &Workspace,
    q: usize,
    j: usize,
    s: usize,
    k: usize,
    t: Vector2<f64>,
) -> Vector3<f64> {
    let seg = |i: usize, sign: f64| -> Vector3<f64> {
        let v = v2(skel.rest_joint(q, i)) - v2(skel.rest_joint(q, i - 1));
        let l = skel.segment(q, i).0;
        let dl = sign * v.dot(&t) / l;
        let db = sign * (v.y * t.x - v.x * t.y) / (l * l);
        let w = v3(ws.position(k, q, i)) - v3(ws.position(k, q, i - 1));
        w * (dl / l) + Vector3::new(w.y, -w.x, 0.0) * db
    };
    let mut dp = Vector3::zeros();
    if s >= j {
        dp += seg(j, 1.0);
    }
    if s > j {
        dp += seg(j + 1, -1.0);
    }
    dp
}

/// What the per-joint gradient map differentiates.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum MapObjective {
    /// The largest peak strain over all links (decides feasibility under a
    /// uniform limit; only the joints that move the worst link show).
    #[default]
    Max,
    /// The link-area-weighted mean peak strain (every joint shows).
    Mean,
}

/// Settings of [`local_sensitivity`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalSettings {
    /// The gait.
    pub gait: Gait,
    /// Samples per cycle.
    pub samples: usize,
    /// Pattern pivot (normalized); `None`: `irjp::default_pivot`.
    pub pivot: Option<[f64; 2]>,
    /// Central-difference step of alpha (rad) for the amplitude derivative.
    pub fd_step_alpha: f64,
    /// Central-difference step of the spacing factor for the amplitude.
    pub fd_step_spacing: f64,
    /// What the joint map differentiates.
    pub objective: MapObjective,
    /// Joint-move tolerances for the rebuilt skeletons.
    pub irjp: IrjpOptions,
}

impl LocalSettings {
    /// Defaults for `gait`: 100 samples, default pivot, steps 1e-5.
    pub fn new(gait: Gait) -> LocalSettings {
        LocalSettings {
            gait,
            samples: 100,
            pivot: None,
            fd_step_alpha: 1e-5,
            fd_step_spacing: 1e-5,
            objective: MapObjective::default(),
            irjp: IrjpOptions::default(),
        }
    }
}

/// A value with its derivatives with respect to the pattern parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Derivatives {
    /// The value.
    pub value: f64,
    /// d value / d alpha, per degree.
    pub d_alpha_per_deg: f64,
    /// d value / d spacing factor.
    pub d_spacing: f64,
}

/// Peak strain of one region (or of the whole fin) with derivatives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeakDerivatives {
    /// Region name (`all` for the whole fin).
    pub name: String,
    /// Peak strain (fraction) and its derivatives.
    #[serde(flatten)]
    pub peak_strain: Derivatives,
    /// Radial r of the worst link (link r-(r+1)).
    pub worst_radial: usize,
    /// Joint s of the worst link.
    pub worst_joint: usize,
}

/// The exceed-area fraction with derivatives at a fixed exceeding set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExceedDerivatives {
    /// Fraction and derivatives (the set of links over their limit fixed).
    #[serde(flatten)]
    pub fraction: Derivatives,
    /// Links over their limit.
    pub links_over: usize,
    /// alpha interval (deg, relative to now) over which no link crosses its
    /// limit, to first order; `null` ends: no crossing on that side.
    pub set_fixed_alpha_deg: [Option<f64>; 2],
    /// The same for the spacing factor (relative to 1).
    pub set_fixed_spacing: [Option<f64>; 2],
}

/// The mid-span trailing-edge motion with derivatives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EdgeDerivatives {
    /// Where the point is.
    pub point: MidspanTrailingEdge,
    /// Largest z (mm) and its derivatives.
    pub max_z_mm: Derivatives,
    /// Peak-to-peak z (mm) and its derivatives.
    pub peak_to_peak_mm: Derivatives,
}

/// The largest feasible amplitude with difference derivatives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AmplitudeDerivatives {
    /// Amplitude (mm) and central-difference derivatives.
    #[serde(flatten)]
    pub amplitude_mm: Derivatives,
    /// Step of alpha (deg).
    pub step_alpha_deg: f64,
    /// Step of the spacing factor.
    pub step_spacing: f64,
}

/// One joint of the per-joint gradient map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointGradient {
    /// Radial.
    pub radial: usize,
    /// Joint.
    pub joint: usize,
    /// Rest x (mm).
    pub x_mm: f64,
    /// Rest y (mm).
    pub y_mm: f64,
    /// d objective / d sigma for an outward slide (fraction per mm).
    pub outward_per_mm: f64,
    /// d objective / d sigma for an inward slide (equal on straight radials).
    pub inward_per_mm: f64,
}

/// Everything [`local_sensitivity`] measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalReport {
    /// The gait (degrees).
    pub gait: GaitDeg,
    /// Samples per cycle.
    pub samples: usize,
    /// Pivot (u, v) of the pattern parameters.
    pub pivot_uv: [f64; 2],
    /// Largest peak strain over the fin.
    pub max_peak_strain: PeakDerivatives,
    /// Per region (with a region file).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub regions: Vec<PeakDerivatives>,
    /// Exceed-area fraction (with a region file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exceed_area_fraction: Option<ExceedDerivatives>,
    /// Trailing edge at mid-span.
    pub trailing_edge_midspan: EdgeDerivatives,
    /// Largest feasible amplitude (with a region file and an oracle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_amplitude: Option<AmplitudeDerivatives>,
    /// What the joint map differentiates.
    pub map_objective: MapObjective,
    /// How each derivative was obtained.
    pub methods: Vec<String>,
    /// The per-joint gradient map (written as CSV, not in the JSON).
    #[serde(skip)]
    pub joint_map: Vec<JointGradient>,
}

fn deriv(value: f64, d_alpha_rad: f64, d_spacing: f64) -> Derivatives {
    Derivatives {
        value,
        d_alpha_per_deg: d_alpha_rad * std::f64::consts::PI / 180.0,
        d_spacing,
    }
}

/// Linearized interval of a parameter over which no link crosses its limit.
fn fixed_interval(gaps: &[(f64, f64)]) -> [Option<f64>; 2] {
    let (mut lo, mut hi): (Option<f64>, Option<f64>) = (None, None);
    for &(gap, rate) in gaps {
        if rate == 0.0 {
            continue;
        }
        let dp = gap / rate;
        if dp > 0.0 {
            hi = Some(hi.map_or(dp, |h| h.min(dp)));
        } else if dp < 0.0 {
            lo = Some(lo.map_or(dp, |l| l.max(dp)));
        }
    }
    [lo, hi]
}

/// Local sensitivity of `skel` (from `source`) to its IRJP at the identity
/// pattern: see the module doc. `regions` (set, level k) adds per-region
/// peaks and the exceed-area fraction; with an `oracle` too, the largest
/// feasible amplitude.
///
/// ```
/// use raygait::analysis::sensitivity::{local_sensitivity, LocalSettings};
/// use raygait::prelude::*;
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
/// let gait = Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
/// let r = local_sensitivity(&skel, &root.join("data/skeletons/cownose.csv"), &LocalSettings::new(gait), None, None)?;
/// // At the identity pattern the value is the skeleton's own peak strain.
/// let mut ws = Workspace::uniform(&skel, r.samples, EvalOptions::default())?;
/// evaluate(&skel, &mut ws, &gait)?;
/// assert!((r.max_peak_strain.peak_strain.value - ws.max_peak_strain()).abs() < 1e-12);
/// assert!(r.max_peak_strain.peak_strain.d_alpha_per_deg.is_finite());
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn local_sensitivity(
    skel: &Skeleton,
    source: &Path,
    settings: &LocalSettings,
    regions: Option<(&RegionSet, f64)>,
    oracle: Option<&dyn AmplitudeOracle>,
) -> Result<LocalReport> {
    settings.gait.validate()?;
    let mut ws = Workspace::uniform(
        skel,
        settings.samples,
        EvalOptions {
            derivatives: false,
            record: true,
        },
    )?;
    evaluate(skel, &mut ws, &settings.gait)?;
    let at = Point {
        skel,
        ws: &ws,
        jac: SlideJacobian::new(skel, &ws)?,
        rates: pattern_rates(skel, settings.pivot)?,
    };
    let pivot_uv = settings.pivot.unwrap_or_else(|| default_pivot(skel));
    let links = skel.links();
    let worst = (0..links.len())
        .max_by(|&a, &b| ws.peak_strain(a).total_cmp(&ws.peak_strain(b)))
        .unwrap_or(0);
    let mut methods = vec![
        "peak strains, exceed-area fraction, trailing-edge motion: exact joint-slide derivatives (Danskin at the peak sample) times exact pattern joint rates".to_string(),
    ];
    let (mut region_rows, mut exceed, mut amplitude) = (Vec::new(), None, None);
    if let Some((set, level)) = regions {
        let limits = Limits::new(skel, set, level)?;
        region_rows = at.region_peaks(set, &limits);
        exceed = Some(at.exceed_area(&limits));
        if let Some(oracle) = oracle {
            let a = amplitude_derivatives(skel, source, settings, pivot_uv, (set, level), oracle)?;
            methods.push(format!(
                "largest feasible amplitude: central differences of the amplitude oracle on rebuilt skeletons, steps alpha {:.3e} deg, spacing {:.1e}",
                a.step_alpha_deg, a.step_spacing
            ));
            amplitude = Some(a);
        }
    }
    Ok(LocalReport {
        gait: settings.gait.into(),
        samples: settings.samples,
        pivot_uv,
        max_peak_strain: at.peak("all", worst),
        regions: region_rows,
        exceed_area_fraction: exceed,
        trailing_edge_midspan: at.trailing_edge()?,
        max_amplitude: amplitude,
        map_objective: settings.objective,
        methods,
        joint_map: joint_map(skel, &ws, &at.jac, settings.objective),
    })
}

/// One evaluated gait with its joint-slide Jacobian and pattern rates:
/// what every exact derivative of [`local_sensitivity`] is built from.
struct Point<'a> {
    skel: &'a Skeleton,
    ws: &'a Workspace,
    jac: SlideJacobian,
    rates: PatternRates,
}

impl Point<'_> {
    /// d(peak strain of link `l`) / d(alpha, spacing).
    fn d_link(&self, l: usize) -> (f64, f64) {
        (
            SlideJacobian::along(self.jac.peak(l), &self.rates.alpha),
            SlideJacobian::along(self.jac.peak(l), &self.rates.spacing),
        )
    }

    fn peak(&self, name: &str, l: usize) -> PeakDerivatives {
        let (da, df) = self.d_link(l);
        let link = &self.skel.links()[l];
        PeakDerivatives {
            name: name.into(),
            peak_strain: deriv(self.ws.peak_strain(l), da, df),
            worst_radial: link.radial,
            worst_joint: link.joint,
        }
    }

    /// Each region's worst link and its derivatives.
    fn region_peaks(&self, set: &RegionSet, limits: &Limits) -> Vec<PeakDerivatives> {
        let n = self.skel.links().len();
        set.regions
            .iter()
            .enumerate()
            .filter_map(|(i, reg)| {
                (0..n)
                    .filter(|&l| limits.region_of[l] == i)
                    .max_by(|&a, &b| self.ws.peak_strain(a).total_cmp(&self.ws.peak_strain(b)))
                    .map(|l| self.peak(&reg.name, l))
            })
            .collect()
    }

    /// The exceed-area fraction, its derivatives with the set of links over
    /// their limits held fixed, and the intervals over which that set stays.
    fn exceed_area(&self, limits: &Limits) -> ExceedDerivatives {
        let links = self.skel.links();
        let n = links.len();
        let total: f64 = links.iter().map(|l| l.area).sum();
        let over: Vec<bool> = (0..n)
            .map(|l| self.ws.peak_strain(l) > limits.link[l])
            .collect();
        let over_area = (0..n)
            .filter(|&l| over[l])
            .fold(0.0, |a, l| a + links[l].area);
        let frac = over_area / total;
        let (mut da, mut df) = (0.0, 0.0);
        for (l, &is_over) in over.iter().enumerate() {
            let (aa, af) = (
                SlideJacobian::along(self.jac.area(l), &self.rates.alpha),
                SlideJacobian::along(self.jac.area(l), &self.rates.spacing),
            );
            let w = if is_over { 1.0 - frac } else { -frac };
            da += w * aa / total;
            df += w * af / total;
        }
        let gap = |l: usize| limits.link[l] - self.ws.peak_strain(l);
        let gaps_a: Vec<(f64, f64)> = (0..n).map(|l| (gap(l), self.d_link(l).0)).collect();
        let gaps_f: Vec<(f64, f64)> = (0..n).map(|l| (gap(l), self.d_link(l).1)).collect();
        let ia = fixed_interval(&gaps_a);
        ExceedDerivatives {
            fraction: deriv(frac, da, df),
            links_over: over.iter().filter(|&&o| o).count(),
            set_fixed_alpha_deg: [ia[0].map(f64::to_degrees), ia[1].map(f64::to_degrees)],
            set_fixed_spacing: fixed_interval(&gaps_f),
        }
    }

    /// The mid-span trailing edge's highest z and peak-to-peak motion.
    fn trailing_edge(&self) -> Result<EdgeDerivatives> {
        let edge = MidspanTrailingEdge::new(self.skel)?;
        let motion = edge.motion(self.ws);
        let edge_d = |k: usize, rates: &[JointRate]| {
            let za = self.jac.margin_z(self.skel, self.ws, edge.radial_a, k);
            let zb = self.jac.margin_z(self.skel, self.ws, edge.radial_b, k);
            (1.0 - edge.weight) * SlideJacobian::along(&za, rates)
                + edge.weight * SlideJacobian::along(&zb, rates)
        };
        let (r_a, r_f) = (&self.rates.alpha, &self.rates.spacing);
        let (dmax_a, dmax_f) = (edge_d(motion.k_max, r_a), edge_d(motion.k_max, r_f));
        let (dmin_a, dmin_f) = (edge_d(motion.k_min, r_a), edge_d(motion.k_min, r_f));
        Ok(EdgeDerivatives {
            point: edge,
            max_z_mm: deriv(motion.max_z_mm, dmax_a, dmax_f),
            peak_to_peak_mm: deriv(motion.peak_to_peak_mm, dmax_a - dmin_a, dmax_f - dmin_f),
        })
    }
}

/// The largest feasible amplitude and its central differences in alpha and
/// spacing, from the oracle on rebuilt skeletons.
fn amplitude_derivatives(
    skel: &Skeleton,
    source: &Path,
    settings: &LocalSettings,
    pivot_uv: [f64; 2],
    (set, level): (&RegionSet, f64),
    oracle: &dyn AmplitudeOracle,
) -> Result<AmplitudeDerivatives> {
    let (ha, hf) = (settings.fd_step_alpha, settings.fd_step_spacing);
    if !(ha > 0.0 && hf > 0.0) {
        return Err(Error::setting(
            "fd_step",
            "difference steps must be positive",
        ));
    }
    let at = |alpha: f64, spacing: f64| -> Result<f64> {
        let p = Pattern {
            alpha,
            spacing,
            pivot: Some(pivot_uv),
        };
        let s = apply_pattern(skel, &p, &settings.irjp, source)?;
        let lim = Limits::new(&s, set, level)?;
        oracle.max_amplitude(&s, &lim)
    };
    let value = oracle.max_amplitude(skel, &Limits::new(skel, set, level)?)?;
    let da = (at(ha, 1.0)? - at(-ha, 1.0)?) / (2.0 * ha);
    let df = (at(0.0, 1.0 + hf)? - at(0.0, 1.0 - hf)?) / (2.0 * hf);
    Ok(AmplitudeDerivatives {
        amplitude_mm: deriv(value, da, df),
        step_alpha_deg: ha.to_degrees(),
        step_spacing: hf,
    })
}

/// The per-joint gradient of `objective` (see [`MapObjective`]).
///
/// `ws` must hold a recorded evaluation (`EvalOptions::record`). The
/// entry of the joint that moves the worst link most agrees with a
/// forward difference of a real slide of that joint:
///
/// ```
/// use raygait::analysis::sensitivity::{joint_map, MapObjective, SlideJacobian};
/// use raygait::geometry::irjp::{slide, IrjpOptions};
/// use raygait::prelude::*;
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/skeletons/cownose.csv");
/// let (skel, _) = read_skeleton(&path, SkeletonOptions::default())?;
/// let gait = Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
/// let opts = EvalOptions { derivatives: false, record: true };
/// let peak = |s: &Skeleton| -> raygait::Result<f64> {
///     let mut ws = Workspace::uniform(s, 64, opts)?;
///     evaluate(s, &mut ws, &gait)?;
///     Ok(ws.max_peak_strain())
/// };
/// let mut ws = Workspace::uniform(&skel, 64, opts)?;
/// evaluate(&skel, &mut ws, &gait)?;
/// let map = joint_map(&skel, &ws, &SlideJacobian::new(&skel, &ws)?, MapObjective::Max);
/// let g = map.iter().max_by(|a, b| a.outward_per_mm.abs().total_cmp(&b.outward_per_mm.abs())).unwrap();
/// let h = 1e-5;
/// let moved = slide(&skel, g.radial, g.joint, h, &IrjpOptions::default(), &path)?;
/// let fd = (peak(&moved)? - peak(&skel)?) / h;
/// assert!(g.outward_per_mm != 0.0);
/// assert!((fd - g.outward_per_mm).abs() < 1e-3 * g.outward_per_mm.abs() + 1e-9, "{fd} vs {}", g.outward_per_mm);
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn joint_map(
    skel: &Skeleton,
    ws: &Workspace,
    jac: &SlideJacobian,
    objective: MapObjective,
) -> Vec<JointGradient> {
    let n = jac.joints().len();
    let (mut out, mut inw) = (vec![0.0; n], vec![0.0; n]);
    let links = skel.links();
    match objective {
        MapObjective::Max => {
            let worst = (0..links.len())
                .max_by(|&a, &b| ws.peak_strain(a).total_cmp(&ws.peak_strain(b)))
                .unwrap_or(0);
            for e in jac.peak(worst) {
                out[e.joint] += e.outward;
                inw[e.joint] += e.inward;
            }
        }
        MapObjective::Mean => {
            let total: f64 = links.iter().map(|l| l.area).sum();
            let mean = (0..links.len())
                .map(|l| links[l].area * ws.peak_strain(l))
                .sum::<f64>()
                / total;
            for (l, link) in links.iter().enumerate() {
                for e in jac.peak(l) {
                    out[e.joint] += link.area * e.outward / total;
                    inw[e.joint] += link.area * e.inward / total;
                }
                let w = (ws.peak_strain(l) - mean) / total;
                for e in jac.area(l) {
                    out[e.joint] += w * e.outward;
                    inw[e.joint] += w * e.inward;
                }
            }
        }
    }
    jac.joints()
        .iter()
        .enumerate()
        .map(|(c, &(r, j))| {
            let p = skel.rest_joint(r, j);
            JointGradient {
                radial: r,
                joint: j,
                x_mm: p.x,
                y_mm: p.y,
                outward_per_mm: out[c],
                inward_per_mm: inw[c],
            }
        })
        .collect()
}
