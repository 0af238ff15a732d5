//! The rigid-segment / hinge-joint check from a fin scanned flat and then
//! scanned deformed (Russo et al. 2015, sections 3.1 and 4.1.1, figure 8).
//!
//! The paper digitized one radial in both scans, rotated the rigid segments
//! of the flat radial at its joints until it matched the deformed one, and
//! found the rigid-body model within 2% of the CT. raygait does the same as
//! inverse kinematics of the model's chain (`MODEL.md`, eqs 4-6):
//!
//! - The flat scan gives, as the model reads a rest pose, each segment's
//!   length L_s and transverse angle beta_s = atan2(dx, dy) from its
//!   projection on the xy-plane; its root joint is the origin.
//! - The model joints are P_s = P_(s-1) + L_s (cos t_s sin b_s,
//!   cos t_s cos b_s, sin t_s) with b_s = beta_s + psi: each segment keeps its
//!   length and its hinge (a horizontal axis normal to its transverse
//!   direction) and rotates by its elevation t_s.
//! - The deformed scan is translated so its root joint is the origin (the
//!   model's root never moves). The scans are taken to share the vertical
//!   axis (the scanner table). With `Align::Root` they share the horizontal
//!   orientation too (psi = 0); with `Align::Yaw` one rotation psi of the whole
//!   radial about the vertical axis through the root is fitted as well, for
//!   scans not registered to each other.
//! - The elevations (and psi) minimise sum_j |P_j - D_j|^2 over joints
//!   j = 1..n, by Levenberg-Marquardt from the closed-form start
//!   t_s = atan2(dz, dh) of each deformed segment.
//!
//! Reported: each joint's residual |P_j - D_j| (mm); the difference between
//! model and CT as the paper normalizes it, the largest joint residual over
//! the radial's rest length (percent; also the RMS); the fitted elevations
//! t_s and the hinge angle t_s - t_(s-1) at each joint (degrees). Each
//! segment is also checked on its own: its CT length against its rest
//! length (stretched or shortened, as a bent segment's chord is) and its
//! offset from its hinge plane (twisted or bent sideways). Segments beyond
//! the tolerance are named.

use crate::error::{Error, InputError, Result};
use crate::model::skeleton::JointRow;
use crate::solvers::lm::{levenberg_marquardt, LmStatus};
use nalgebra::{DVector, Point3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// How the deformed scan is registered to the flat one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Align {
    /// Root joints coincide; the scans share their axes.
    #[default]
    Root,
    /// Root joints coincide; one rotation about the vertical axis is fitted.
    Yaw,
}

/// Settings of the check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidityOptions {
    /// Registration of the two scans.
    pub align: Align,
    /// The radial passes when the model-CT difference (largest joint
    /// residual / radial length) is at most this (fraction, > 0; the
    /// paper's 2%).
    pub tolerance: f64,
    /// A segment is named when its length changes by more than this
    /// fraction of its rest length, or it leaves its hinge plane by more
    /// than this fraction of its rest length (fraction, > 0). Digitizing
    /// noise of SD sigma on every coordinate of both scans changes a length
    /// by about 2 sigma, so this must sit well above 2 sigma / L.
    pub segment_tolerance: f64,
    /// Iteration limit of the fit.
    pub max_iterations: usize,
}

impl Default for RigidityOptions {
    fn default() -> Self {
        RigidityOptions {
            align: Align::Root,
            tolerance: 0.02,
            segment_tolerance: 0.10,
            max_iterations: 200,
        }
    }
}

pub use crate::model::chain::Chain;

/// How the fit ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitStatus {
    /// The step or the gradient vanished: a minimum.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// No step reduced the residual although the gradient is not small.
    Stalled,
}

/// The fitted pose of one radial.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainFit {
    /// Elevation of each segment (rad).
    pub theta: Vec<f64>,
    /// Yaw of the whole radial (rad; 0 with `Align::Root`).
    pub psi: f64,
    /// Sum of squared joint residuals (mm^2).
    pub cost: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// How it ended.
    pub status: FitStatus,
}

fn residual(chain: &Chain, target: &[Point3<f64>], theta: &[f64], psi: f64) -> DVector<f64> {
    let joints = chain.joints(theta, psi);
    let n = chain.segments();
    DVector::from_iterator(
        3 * n,
        (1..=n).flat_map(|j| {
            let d = joints[j] - target[j];
            [d.x, d.y, d.z]
        }),
    )
}

/// Fits elevations (and, with `Align::Yaw`, the yaw) so `chain`'s joints
/// land on `target` (n + 1 joints, mm, root at the origin) in the least
/// squares sense. Preconditions: `target.len() == chain.segments() + 1`,
/// all finite.
///
/// ```
/// use nalgebra::Point3;
/// use raygait::analysis::rigidity::{fit_chain, Align};
/// use raygait::model::chain::Chain;
/// // A straight three-segment radial along x, bent by known elevations:
/// // the fit recovers them.
/// let flat: Vec<Point3<f64>> = (0..4).map(|i| Point3::new(10.0 * i as f64, 0.0, 0.0)).collect();
/// let chain = Chain::from_joints(&flat).expect("no zero-length segment");
/// let truth = [0.05, 0.10, 0.15];
/// let bent = chain.joints(&truth, 0.0);
/// let fit = fit_chain(&chain, &bent, Align::Root, 50);
/// for (a, b) in fit.theta.iter().zip(truth) {
///     assert!((a - b).abs() < 1e-9, "{a} vs {b}");
/// }
/// assert!(fit.cost < 1e-18);
/// ```
pub fn fit_chain(
    chain: &Chain,
    target: &[Point3<f64>],
    align: Align,
    max_iterations: usize,
) -> ChainFit {
    let n = chain.segments();
    let with_psi = align == Align::Yaw;
    let tip = target[n] - target[0];
    let rest_tip = chain.joints(&vec![0.0; n], 0.0)[n];
    let psi = if with_psi && tip.x.hypot(tip.y) > 1e-9 * chain.length() {
        let a = tip.x.atan2(tip.y) - rest_tip.x.atan2(rest_tip.y);
        a.sin().atan2(a.cos())
    } else {
        0.0
    };
    let theta: Vec<f64> = (0..n)
        .map(|s| {
            let d = target[s + 1] - target[s];
            let (sb, cb) = (chain.betas[s] + psi).sin_cos();
            d.z.atan2(d.x * sb + d.y * cb)
        })
        .collect();
    let x0 = DVector::from_iterator(
        n + usize::from(with_psi),
        theta.iter().copied().chain(with_psi.then_some(psi)),
    );
    let split = |x: &DVector<f64>| {
        (
            x.rows(0, n).as_slice().to_vec(),
            if with_psi { x[n] } else { 0.0 },
        )
    };
    let fit = levenberg_marquardt(
        x0,
        |x| {
            let (theta, psi) = split(x);
            residual(chain, target, &theta, psi)
        },
        |x| {
            let (theta, psi) = split(x);
            chain.jacobian(&theta, psi, with_psi)
        },
        chain.length().powi(2),
        max_iterations,
    );
    let (theta, psi) = split(&fit.x);
    ChainFit {
        theta,
        psi,
        cost: fit.cost,
        iterations: fit.iterations,
        status: match fit.status {
            LmStatus::Converged => FitStatus::Converged,
            LmStatus::MaxIterations => FitStatus::MaxIterations,
            LmStatus::Stalled => FitStatus::Stalled,
        },
    }
}

/// One joint of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointReport {
    /// Joint number (0 at the root).
    pub joint: usize,
    /// |model - CT| (mm).
    pub residual_mm: f64,
    /// The model's joint (mm, in the deformed scan's frame).
    pub model_mm: [f64; 3],
    /// The CT joint (mm, as digitized).
    pub ct_mm: [f64; 3],
}

/// One segment of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentReport {
    /// Segment number (1-based; joins joint s-1 to joint s).
    pub segment: usize,
    /// Rest length from the flat scan (mm).
    pub rest_length_mm: f64,
    /// Joint-to-joint length in the deformed scan (mm).
    pub ct_length_mm: f64,
    /// ct_length / rest_length - 1 (fraction; positive: stretched).
    pub length_change: f64,
    /// Offset of the deformed segment from its hinge plane (mm, signed).
    pub off_plane_mm: f64,
    /// Fitted elevation theta_s (degrees).
    pub elevation_deg: f64,
    /// Hinge angle at joint s-1: theta_s - theta_(s-1) (degrees).
    pub hinge_deg: f64,
    /// Why the segment is named, if it is: `stretched`, `shortened (bent or
    /// compressed)`, `off its hinge plane (twisted or bent sideways)`.
    pub finding: Option<String>,
}

/// The check of one radial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadialReport {
    /// Radial number.
    pub radial: u32,
    /// Rest length of the radial (mm).
    pub radial_length_mm: f64,
    /// Largest joint residual (mm).
    pub max_residual_mm: f64,
    /// Joint of the largest residual.
    pub max_residual_joint: usize,
    /// RMS of the joint residuals over joints 1..n (mm).
    pub rms_residual_mm: f64,
    /// Model-CT difference: largest residual / radial length (percent).
    pub difference_percent: f64,
    /// RMS residual / radial length (percent).
    pub rms_percent: f64,
    /// Fitted rotation of the deformed radial about the vertical axis
    /// through its root, counterclockwise seen from above (x toward y;
    /// degrees; 0 with `--align root`).
    pub yaw_deg: f64,
    /// Largest |z - z_root| of the flat scan (mm): the model flattens it.
    pub flat_max_dz_mm: f64,
    /// Per joint.
    pub joints: Vec<JointReport>,
    /// Per segment.
    pub segments: Vec<SegmentReport>,
    /// Segments named (bent, stretched or off their hinge plane).
    pub flagged_segments: Vec<usize>,
    /// No segment named and the difference within the tolerance.
    pub rigid: bool,
    /// How the fit ended.
    pub status: FitStatus,
    /// Fit iterations.
    pub iterations: usize,
}

/// The whole check (`raygait rigidity --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigidityReport {
    /// Registration used.
    pub align: Align,
    /// Tolerance of the model-CT difference (percent of the radial length).
    pub tolerance_percent: f64,
    /// Tolerance of each segment's length change and hinge-plane offset
    /// (percent of its rest length).
    pub segment_tolerance_percent: f64,
    /// Per radial.
    pub radials: Vec<RadialReport>,
    /// Notes (flat scan not flat, radials in only one file).
    pub warnings: Vec<String>,
}

/// Why a flat/deformed pair cannot be checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairFault {
    /// The scans hold different numbers of joints (or fewer than two).
    JointCount {
        /// Joints of the flat scan.
        flat: usize,
        /// Joints of the deformed scan.
        deformed: usize,
    },
    /// This segment (1-based) of the flat scan has zero planar length.
    ZeroSegment(usize),
    /// A coordinate is not finite.
    NonFinite,
}

/// Checks one radial: `flat` and `deformed` joints 0..=n (mm, as digitized,
/// the same joints in the same order).
///
/// A radial along x whose three segments rise by 5, 10 and 15 degrees
/// about their hinges is a rigid chain; stretching its last segment by
/// 2 mm is not.
///
/// ```
/// use nalgebra::Point3;
/// use raygait::analysis::rigidity::{check_radial, RigidityOptions};
/// let flat: Vec<Point3<f64>> = (0..4).map(|i| Point3::new(10.0 * i as f64, 5.0, 0.0)).collect();
/// let mut bent = vec![flat[0]];
/// for (s, deg) in [5.0f64, 10.0, 15.0].iter().enumerate() {
///     let t = deg.to_radians();
///     let p = bent[s] + nalgebra::Vector3::new(10.0 * t.cos(), 0.0, 10.0 * t.sin());
///     bent.push(p);
/// }
/// let opts = RigidityOptions::default();
/// let rigid = check_radial(1, &flat, &bent, &opts).expect("a checkable pair");
/// assert!(rigid.rigid && rigid.max_residual_mm < 1e-6);
/// bent[3].x += 2.0;
/// let stretched = check_radial(1, &flat, &bent, &opts).expect("a checkable pair");
/// assert!(!stretched.rigid && stretched.flagged_segments.contains(&3));
/// ```
pub fn check_radial(
    radial: u32,
    flat: &[Point3<f64>],
    deformed: &[Point3<f64>],
    opts: &RigidityOptions,
) -> std::result::Result<RadialReport, PairFault> {
    if flat.len() != deformed.len() || flat.len() < 2 {
        return Err(PairFault::JointCount {
            flat: flat.len(),
            deformed: deformed.len(),
        });
    }
    if flat
        .iter()
        .chain(deformed)
        .any(|p| !p.coords.iter().all(|c| c.is_finite()))
    {
        return Err(PairFault::NonFinite);
    }
    let chain = Chain::from_joints(flat).map_err(PairFault::ZeroSegment)?;
    let n = chain.segments();
    let origin = deformed[0].coords;
    let target: Vec<Point3<f64>> = deformed.iter().map(|p| p - origin).collect();
    let fit = fit_chain(&chain, &target, opts.align, opts.max_iterations);
    let model = chain.joints(&fit.theta, fit.psi);
    let joints: Vec<JointReport> = (0..=n)
        .map(|j| JointReport {
            joint: j,
            residual_mm: (model[j] - target[j]).norm(),
            model_mm: (model[j] + origin).coords.into(),
            ct_mm: deformed[j].coords.into(),
        })
        .collect();
    let (max_j, max_r) = joints
        .iter()
        .map(|j| (j.joint, j.residual_mm))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let rms = (joints
        .iter()
        .skip(1)
        .map(|j| j.residual_mm.powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let length = chain.length();
    let tol = opts.segment_tolerance;
    let mut segments = Vec::with_capacity(n);
    let mut flagged = Vec::new();
    for s in 0..n {
        let d = target[s + 1] - target[s];
        let rest = chain.lengths[s];
        let (sb, cb) = (chain.betas[s] + fit.psi).sin_cos();
        let off = d.x * cb - d.y * sb;
        let change = d.norm() / rest - 1.0;
        let finding = if change > tol {
            Some("stretched".to_string())
        } else if change < -tol {
            Some("shortened (bent or compressed)".to_string())
        } else if off.abs() > tol * rest {
            Some("off its hinge plane (twisted or bent sideways)".to_string())
        } else {
            None
        };
        if finding.is_some() {
            flagged.push(s + 1);
        }
        let prev = if s == 0 { 0.0 } else { fit.theta[s - 1] };
        segments.push(SegmentReport {
            segment: s + 1,
            rest_length_mm: rest,
            ct_length_mm: d.norm(),
            length_change: change,
            off_plane_mm: off,
            elevation_deg: fit.theta[s].to_degrees(),
            hinge_deg: (fit.theta[s] - prev).to_degrees(),
            finding,
        });
    }
    let difference = 100.0 * max_r / length;
    Ok(RadialReport {
        radial,
        radial_length_mm: length,
        max_residual_mm: max_r,
        max_residual_joint: max_j,
        rms_residual_mm: rms,
        difference_percent: difference,
        rms_percent: 100.0 * rms / length,
        yaw_deg: (-fit.psi).to_degrees(),
        flat_max_dz_mm: flat
            .iter()
            .map(|p| (p.z - flat[0].z).abs())
            .fold(0.0, f64::max),
        joints,
        segments,
        rigid: flagged.is_empty() && difference <= 100.0 * opts.tolerance,
        flagged_segments: flagged,
        status: fit.status,
        iterations: fit.iterations,
    })
}

type Radials = BTreeMap<u32, Vec<JointRow>>;

/// Groups a joint table by radial, each radial's joints numbered 0..n.
fn radials_of(rows: &[JointRow], file: &Path) -> Result<Radials> {
    let mut by: BTreeMap<u32, BTreeMap<u32, JointRow>> = BTreeMap::new();
    for row in rows {
        let joints = by.entry(row.radial).or_default();
        if let Some(first) = joints.get(&row.joint) {
            return Err(Error::input(
                file,
                Some(row.line),
                InputError::DuplicateJoint {
                    radial: row.radial,
                    joint: row.joint,
                    first_line: first.line,
                },
            ));
        }
        joints.insert(row.joint, *row);
    }
    let mut out = BTreeMap::new();
    for (radial, joints) in by {
        for (want, (&joint, row)) in (0u32..).zip(&joints) {
            if joint != want {
                return Err(Error::input(
                    file,
                    Some(row.line),
                    InputError::JointGap {
                        radial,
                        missing: want,
                    },
                ));
            }
        }
        if joints.len() < 2 {
            let line = joints.values().next().map(|r| r.line);
            return Err(Error::input(
                file,
                line,
                InputError::TooFewJoints {
                    radial,
                    joints: joints.len(),
                },
            ));
        }
        out.insert(radial, joints.into_values().collect());
    }
    Ok(out)
}

/// Checks the radial `radial`, or every radial in both tables, of a flat
/// and a deformed joint table (rows as the skeleton CSV gives them; the
/// deformed one is not flat and may hold a single radial). `files` name the
/// two tables in messages; [`crate::io::rigidity::check_files`] reads them
/// from disk.
///
/// The shipped synthetic scans (radials 9 and 17 posed with every hinge at
/// 1.95 deg, with 0.1 mm digitizing noise) read as rigid segments:
///
/// ```
/// use raygait::analysis::rigidity::{check_tables, RigidityOptions};
/// use raygait::io::skeleton::read_joint_table;
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (flat, deformed) = (
///     root.join("data/rigidity/cownose_flat.csv"),
///     root.join("data/rigidity/cownose_deformed.csv"),
/// );
/// let report = check_tables(
///     [&read_joint_table(&flat)?, &read_joint_table(&deformed)?],
///     [&flat, &deformed],
///     None,
///     &RigidityOptions::default(),
/// )?;
/// let radials: Vec<u32> = report.radials.iter().map(|r| r.radial).collect();
/// assert_eq!(radials, [9, 17]);
/// assert!(report.radials.iter().all(|r| r.rigid && r.difference_percent < 2.0));
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn check_tables(
    [flat_rows, deformed_rows]: [&[JointRow]; 2],
    [flat, deformed]: [&Path; 2],
    radial: Option<u32>,
    opts: &RigidityOptions,
) -> Result<RigidityReport> {
    for (item, v) in [
        ("tolerance", opts.tolerance),
        ("segment-tolerance", opts.segment_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::setting(
                item,
                format!("{} % must be a positive percentage", 100.0 * v),
            ));
        }
    }
    let fr = radials_of(flat_rows, flat)?;
    let dr = radials_of(deformed_rows, deformed)?;
    let mut warnings = Vec::new();
    let chosen = chosen_radials(&fr, &dr, [flat, deformed], radial, &mut warnings)?;
    let radials = chosen
        .into_iter()
        .map(|r| check_pair(r, (&fr[&r], &dr[&r]), [flat, deformed], opts, &mut warnings))
        .collect::<Result<Vec<_>>>()?;
    Ok(RigidityReport {
        align: opts.align,
        tolerance_percent: 100.0 * opts.tolerance,
        segment_tolerance_percent: 100.0 * opts.segment_tolerance,
        radials,
        warnings,
    })
}

/// The radials to check: `radial` if given (it must be in both files), else
/// every radial in both, with a warning naming those in only one.
fn chosen_radials(
    fr: &Radials,
    dr: &Radials,
    [flat, deformed]: [&Path; 2],
    radial: Option<u32>,
    warnings: &mut Vec<String>,
) -> Result<Vec<u32>> {
    Ok(match radial {
        Some(r) => {
            for (rs, file) in [(fr, flat), (dr, deformed)] {
                if !rs.contains_key(&r) {
                    return Err(Error::input(
                        file,
                        None,
                        InputError::RadialMismatch {
                            radial: r,
                            what: format!(
                                "not in this file (it has radials {}): pick one of those with --radial",
                                rs.keys().map(u32::to_string).collect::<Vec<_>>().join(", ")
                            ),
                        },
                    ));
                }
            }
            vec![r]
        }
        None => {
            let common: Vec<u32> = fr.keys().filter(|r| dr.contains_key(r)).copied().collect();
            if common.is_empty() {
                return Err(Error::input(
                    deformed,
                    None,
                    InputError::other(None, format!(
                        "no radial is in both {} and this file: digitize the same radial(s) in both scans, numbered alike",
                        flat.display()
                    )),
                ));
            }
            let only: Vec<String> = fr
                .keys()
                .chain(dr.keys())
                .filter(|r| !common.contains(r))
                .map(u32::to_string)
                .collect();
            if !only.is_empty() {
                warnings.push(format!(
                    "radials in only one of the two files, not checked: {}",
                    only.join(", ")
                ));
            }
            common
        }
    })
}

/// Checks radial `r` given as its joints in the flat and the deformed scan;
/// warns when the flat scan is not flat.
fn check_pair(
    r: u32,
    (f, d): (&[JointRow], &[JointRow]),
    [flat, deformed]: [&Path; 2],
    opts: &RigidityOptions,
    warnings: &mut Vec<String>,
) -> Result<RadialReport> {
    if f.len() != d.len() {
        return Err(Error::input(
            deformed,
            d.last().map(|j| j.line),
            InputError::RadialMismatch {
                radial: r,
                what: format!(
                    "{} joints here but {} in {}: digitize the same joints in both scans",
                    d.len(),
                    f.len(),
                    flat.display()
                ),
            },
        ));
    }
    let fp: Vec<Point3<f64>> = f.iter().map(|j| j.position).collect();
    let dp: Vec<Point3<f64>> = d.iter().map(|j| j.position).collect();
    let rep = check_radial(r, &fp, &dp, opts).map_err(|fault| match fault {
        PairFault::ZeroSegment(s) => Error::input(
            flat,
            Some(f[s].line),
            InputError::ZeroSegment {
                radial: r,
                segment: s as u32,
                a: s as u32 - 1,
                b: s as u32,
            },
        ),
        // Both tables were parsed finite and their lengths compared above.
        other => Error::input(
            deformed,
            None,
            InputError::RadialMismatch {
                radial: r,
                what: format!("{other:?}"),
            },
        ),
    })?;
    if rep.flat_max_dz_mm > 0.02 * rep.radial_length_mm {
        warnings.push(format!(
            "radial {r}: the flat scan is not flat (|z - z_root| up to {:.2} mm, {:.1}% of the radial): the model takes its projection on the xy-plane as the rest pose",
            rep.flat_max_dz_mm,
            100.0 * rep.flat_max_dz_mm / rep.radial_length_mm
        ));
    }
    Ok(rep)
}

impl RigidityReport {
    /// A human summary.
    pub fn human(&self) -> String {
        let mut out = Vec::new();
        for r in &self.radials {
            out.push(format!(
                "radial {}: {} segments, rest length {:.1} mm; model vs CT: max residual {:.3} mm (joint {}) = {:.2}% of the radial length, RMS {:.3} mm = {:.2}%{}",
                r.radial,
                r.segments.len(),
                r.radial_length_mm,
                r.max_residual_mm,
                r.max_residual_joint,
                r.difference_percent,
                r.rms_residual_mm,
                r.rms_percent,
                if self.align == Align::Yaw {
                    format!("; fitted yaw {:.3} deg", r.yaw_deg)
                } else {
                    String::new()
                }
            ));
            out.push(format!(
                "  {:>3} {:>9} {:>9} {:>8} {:>9} {:>10} {:>9} {:>9}",
                "seg", "rest mm", "CT mm", "length", "off mm", "elev deg", "hinge deg", "resid mm"
            ));
            for (s, j) in r.segments.iter().zip(r.joints.iter().skip(1)) {
                out.push(format!(
                    "  {:>3} {:>9.3} {:>9.3} {:>+7.2}% {:>9.3} {:>10.3} {:>9.3} {:>9.3}{}",
                    s.segment,
                    s.rest_length_mm,
                    s.ct_length_mm,
                    100.0 * s.length_change,
                    s.off_plane_mm,
                    s.elevation_deg,
                    s.hinge_deg,
                    j.residual_mm,
                    s.finding
                        .as_ref()
                        .map_or_else(String::new, |f| format!("  <- {f}"))
                ));
            }
            let verdict = if r.rigid {
                format!(
                    "  rigid segments and hinge joints explain the deformed radial within {:.1}%",
                    self.tolerance_percent
                )
            } else if r.flagged_segments.is_empty() {
                format!(
                    "  no single segment is out of tolerance, but the difference exceeds {:.1}%",
                    self.tolerance_percent
                )
            } else {
                format!(
                    "  segments that must have bent or stretched (beyond {:.1}% of their length): {}",
                    self.segment_tolerance_percent,
                    r.flagged_segments
                        .iter()
                        .map(|s| s.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            out.push(verdict);
            if r.status != FitStatus::Converged {
                out.push(format!(
                    "  the fit did not converge ({:?} after {} iterations): the angles are the best found",
                    r.status, r.iterations
                ));
            }
        }
        for w in &self.warnings {
            out.push(format!("warning: {w}"));
        }
        out.join("\n")
    }
}
