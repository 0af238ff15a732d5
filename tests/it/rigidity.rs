//! The rigid-segment check: the chain Jacobian against finite differences,
//! exact recovery of model-made poses (also from the kinematics module),
//! stretch and off-plane detection, file errors, the shipped example.

use crate::common::{raygait, shipped, skeleton, temp_dir};
use nalgebra::{Point3, Rotation3, Vector3};
use raygait::analysis::rigidity::{
    check_radial, Align, Chain, FitStatus, PairFault, RigidityOptions,
};
use raygait::error::InputError;
use raygait::io::rigidity::check_files;
use raygait::model::gait::Gait;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::solvers::rng::SplitMix64;
use std::path::{Path, PathBuf};

/// A random flat radial of `n` segments: lengths 5-15 mm, transverse
/// angles wandering around `heading`.
fn flat_radial(rng: &mut SplitMix64, n: usize, heading: f64) -> Vec<Point3<f64>> {
    let mut p = Point3::new(rng.range(20.0, 60.0), rng.range(0.0, 300.0), 0.0);
    let mut out = vec![p];
    for _ in 0..n {
        let (l, b) = (rng.range(5.0, 15.0), heading + rng.range(-0.3, 0.3));
        p += Vector3::new(l * b.sin(), l * b.cos(), 0.0);
        out.push(p);
    }
    out
}

fn angles(rng: &mut SplitMix64, n: usize) -> Vec<f64> {
    let mut t = 0.0;
    (0..n)
        .map(|_| {
            t += rng.range(-0.05, 0.12);
            t
        })
        .collect()
}

/// The model's pose of `flat` at `theta` (and yaw `psi`, rad, in the
/// model's beta convention), moved to `offset`.
fn posed(flat: &[Point3<f64>], theta: &[f64], psi: f64, offset: Vector3<f64>) -> Vec<Point3<f64>> {
    let chain = Chain::from_joints(flat).expect("chain");
    chain
        .joints(theta, psi)
        .iter()
        .map(|p| p + offset)
        .collect()
}

#[test]
fn chain_jacobian_matches_finite_differences() {
    let mut rng = SplitMix64(11);
    for with_psi in [false, true] {
        for _ in 0..5 {
            let heading = rng.range(0.5, 1.5);
            let flat = flat_radial(&mut rng, 9, heading);
            let chain = Chain::from_joints(&flat).expect("chain");
            let theta = angles(&mut rng, 9);
            let psi = rng.range(-0.2, 0.2);
            let j = chain.jacobian(&theta, psi, with_psi);
            let h = 1e-6;
            for col in 0..j.ncols() {
                let (mut tp, mut tm) = (theta.clone(), theta.clone());
                let (mut pp, mut pm) = (psi, psi);
                if col < 9 {
                    tp[col] += h;
                    tm[col] -= h;
                } else {
                    pp += h;
                    pm -= h;
                }
                let (a, b) = (chain.joints(&tp, pp), chain.joints(&tm, pm));
                for joint in 1..=9 {
                    let fd = (a[joint] - b[joint]) / (2.0 * h);
                    for k in 0..3 {
                        let exact = j[(3 * (joint - 1) + k, col)];
                        assert!(
                            (fd[k] - exact).abs() <= 1e-5 * exact.abs().max(1.0),
                            "column {col}, joint {joint}, axis {k}: {} vs {exact}",
                            fd[k]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn fit_recovers_known_joint_angles_exactly_from_a_model_made_radial() {
    let mut rng = SplitMix64(3);
    for _ in 0..20 {
        let n = 12;
        let heading = rng.range(0.3, 1.6);
        let flat = flat_radial(&mut rng, n, heading);
        let theta = angles(&mut rng, n);
        let offset = Vector3::new(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), 30.0);
        let deformed = posed(&flat, &theta, 0.0, offset);
        let r = check_radial(1, &flat, &deformed, &RigidityOptions::default()).expect("checked");
        assert_eq!(r.status, FitStatus::Converged);
        for (s, seg) in r.segments.iter().enumerate() {
            assert!(
                (seg.elevation_deg - theta[s].to_degrees()).abs() < 1e-9,
                "segment {}: {} vs {}",
                s + 1,
                seg.elevation_deg,
                theta[s].to_degrees()
            );
            let prev = if s == 0 { 0.0 } else { theta[s - 1] };
            assert!((seg.hinge_deg - (theta[s] - prev).to_degrees()).abs() < 1e-9);
            assert!(seg.length_change.abs() < 1e-12 && seg.finding.is_none());
        }
        assert!(r.max_residual_mm < 1e-10, "{}", r.max_residual_mm);
        assert!(r.rigid && r.flagged_segments.is_empty());
    }
}

#[test]
fn fit_recovers_the_gait_angles_of_the_kinematics_module() {
    // An independent maker of deformed radials: the forward model itself,
    // at one phase of the cownose Table 1 gait, theta_rs = s*theta_max*
    // sin(r*Phi + s*Psi - 2*pi*tau) + s*delta.
    let skel = skeleton("cownose");
    let gait = Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
    let tau = 0.3;
    let opts = EvalOptions {
        derivatives: false,
        record: true,
    };
    let mut ws = Workspace::with_phases(&skel, &[tau], opts).expect("workspace");
    evaluate(&skel, &mut ws, &gait).expect("evaluated");
    let phi = std::f64::consts::TAU * gait.nc / skel.radials() as f64;
    let psi = std::f64::consts::TAU * gait.ns / skel.max_segments() as f64;
    for r in [3, 17, 30] {
        let flat = skel.radial_joints(r);
        let deformed: Vec<Point3<f64>> = (0..=skel.segments(r))
            .map(|j| Point3::from(ws.position(0, r, j)))
            .collect();
        let rep =
            check_radial(r as u32, flat, &deformed, &RigidityOptions::default()).expect("checked");
        for (s0, seg) in rep.segments.iter().enumerate() {
            let s = (s0 + 1) as f64;
            let theta =
                s * gait.theta_max * (r as f64 * phi + s * psi - std::f64::consts::TAU * tau).sin()
                    + s * gait.delta;
            assert!(
                (seg.elevation_deg - theta.to_degrees()).abs() < 1e-9,
                "radial {r}, segment {}: {} vs {}",
                s0 + 1,
                seg.elevation_deg,
                theta.to_degrees()
            );
        }
        assert!(
            rep.max_residual_mm < 1e-9 && rep.rigid,
            "{}",
            rep.max_residual_mm
        );
    }
}

#[test]
fn yaw_alignment_recovers_a_rotated_scan_and_root_alignment_shows_it() {
    let mut rng = SplitMix64(5);
    let n = 10;
    let flat = flat_radial(&mut rng, n, 1.0);
    let theta = angles(&mut rng, n);
    let model = posed(&flat, &theta, 0.0, Vector3::zeros());
    let yaw = 3f64.to_radians();
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    let offset = Vector3::new(4.0, -2.0, 12.0);
    let deformed: Vec<Point3<f64>> = model.iter().map(|p| rot * p + offset).collect();
    let yaw_opts = RigidityOptions {
        align: Align::Yaw,
        ..RigidityOptions::default()
    };
    let r = check_radial(1, &flat, &deformed, &yaw_opts).expect("checked");
    assert!((r.yaw_deg - 3.0).abs() < 1e-9, "yaw {}", r.yaw_deg);
    for (s, seg) in r.segments.iter().enumerate() {
        assert!((seg.elevation_deg - theta[s].to_degrees()).abs() < 1e-9);
    }
    assert!(r.max_residual_mm < 1e-9 && r.rigid);
    let root = check_radial(1, &flat, &deformed, &RigidityOptions::default()).expect("checked");
    assert!(root.max_residual_mm > 1.0, "{}", root.max_residual_mm);
    assert!(
        !root.rigid,
        "an unregistered scan fails the root-aligned check"
    );
}

#[test]
fn a_lengthened_segment_is_reported_as_stretched() {
    let mut rng = SplitMix64(9);
    let n = 12;
    let flat = flat_radial(&mut rng, n, 0.9);
    let theta = angles(&mut rng, n);
    let chain = Chain::from_joints(&flat).expect("chain");
    let mut longer = chain.clone();
    longer.lengths[4] *= 1.2;
    let deformed = longer.joints(&theta, 0.0);
    let r = check_radial(1, &flat, &deformed, &RigidityOptions::default()).expect("checked");
    assert_eq!(r.flagged_segments, vec![5]);
    assert_eq!(r.segments[4].finding.as_deref(), Some("stretched"));
    assert!((r.segments[4].length_change - 0.2).abs() < 1e-12);
    assert!(
        r.max_residual_mm > 0.1 * chain.lengths[4],
        "{}",
        r.max_residual_mm
    );
    assert!(!r.rigid);
}

#[test]
fn a_joint_moved_off_the_hinge_plane_is_reported() {
    let mut rng = SplitMix64(13);
    let n = 8;
    let flat = flat_radial(&mut rng, n, 1.1);
    let theta = angles(&mut rng, n);
    let chain = Chain::from_joints(&flat).expect("chain");
    let mut deformed = chain.joints(&theta, 0.0);
    // Bend segment 4 sideways: its outer joint and all beyond move by 20% of
    // its length along the horizontal normal of its transverse direction.
    let b = chain.betas[3];
    let side = Vector3::new(b.cos(), -b.sin(), 0.0) * (0.2 * chain.lengths[3]);
    for p in deformed.iter_mut().skip(4) {
        *p += side;
    }
    let r = check_radial(1, &flat, &deformed, &RigidityOptions::default()).expect("checked");
    assert_eq!(r.flagged_segments, vec![4], "{:?}", r.segments);
    let f = r.segments[3].finding.as_deref().expect("named");
    assert!(f.starts_with("off its hinge plane"), "{f}");
    assert!((r.segments[3].off_plane_mm - 0.2 * chain.lengths[3]).abs() < 1e-9);
}

fn write(dir: &Path, name: &str, rows: &[(u32, u32, [f64; 3])]) -> PathBuf {
    let mut text = String::from("radial,joint,x,y,z\n");
    for (r, j, p) in rows {
        text.push_str(&format!("{r},{j},{},{},{}\n", p[0], p[1], p[2]));
    }
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

#[test]
fn mismatched_scans_are_refused_with_the_radial_named() {
    let dir = temp_dir("rigidity-bad");
    let flat = write(
        &dir,
        "flat.csv",
        &[
            (4, 0, [0.0, 0.0, 0.0]),
            (4, 1, [10.0, 0.0, 0.0]),
            (4, 2, [20.0, 0.0, 0.0]),
        ],
    );
    let short = write(
        &dir,
        "short.csv",
        &[(4, 0, [0.0, 0.0, 5.0]), (4, 1, [9.0, 0.0, 9.0])],
    );
    let opts = RigidityOptions::default();
    let p = |x: f64| Point3::new(x, 0.0, 0.0);
    assert_eq!(
        check_radial(4, &[p(0.0), p(1.0)], &[p(0.0)], &opts),
        Err(PairFault::JointCount {
            flat: 2,
            deformed: 1
        })
    );
    let e = check_files(&flat, &short, None, &opts).expect_err("refused");
    assert!(
        matches!(
            e.input_error(),
            Some(InputError::RadialMismatch { radial: 4, .. })
        ),
        "{e}"
    );
    assert!(e.to_string().contains("short.csv:3:"), "{e}");
    let e = check_files(&flat, &flat, Some(5), &opts).expect_err("refused");
    assert!(e.to_string().contains("radial 5: not in this file"), "{e}");
    let zero = write(
        &dir,
        "zero.csv",
        &[
            (4, 0, [0.0, 0.0, 0.0]),
            (4, 1, [0.0, 0.0, 3.0]),
            (4, 2, [20.0, 0.0, 0.0]),
        ],
    );
    let e = check_files(&zero, &flat, None, &opts).expect_err("refused");
    assert!(
        matches!(
            e.input_error(),
            Some(InputError::ZeroSegment {
                radial: 4,
                segment: 1,
                ..
            })
        ),
        "{e}"
    );
    let (code, _, err) = raygait(
        &[
            "rigidity",
            "--flat",
            flat.to_str().unwrap(),
            "--deformed",
            short.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(code, 1, "{err}");
}

#[test]
fn shipped_example_passes_within_the_noise() {
    let dir = temp_dir("rigidity-cli");
    let base = dir.join("side");
    let (code, out, err) = raygait(
        &[
            "rigidity",
            "--flat",
            "data/rigidity/cownose_flat.csv",
            "--deformed",
            "data/rigidity/cownose_deformed.csv",
            "--json",
            "--plot",
            base.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    let radials = v["radials"].as_array().expect("radials");
    assert_eq!(radials.len(), 2);
    for r in radials {
        let diff = r["difference_percent"].as_f64().expect("number");
        assert!(diff > 0.0 && diff < 2.0, "{diff}");
        assert_eq!(r["rigid"], true);
        assert_eq!(r["status"], "converged");
        // The deformed scan was posed at 1.95 deg per hinge; with 0.1 mm
        // digitizing noise the tip elevation comes back within a few degrees.
        let segs = r["segments"].as_array().expect("segments");
        let tip = segs.last().expect("segment")["elevation_deg"]
            .as_f64()
            .expect("number");
        let want = 1.95 * segs.len() as f64;
        assert!((tip - want).abs() < 3.0, "{tip} vs {want}");
        let radial = r["radial"].as_u64().expect("radial");
        for ext in ["svg", "png"] {
            let p = dir.join(format!("side_r{radial}.{ext}"));
            assert!(p.is_file(), "{}", p.display());
        }
    }
}

#[test]
fn rigidity_synth_regenerates_the_shipped_pair_byte_for_byte() {
    let dir = temp_dir("rigidity-synth");
    let (code, _, err) = raygait(&["rigidity", "synth", "--out", "data/rigidity"], Some(&dir));
    assert_eq!(code, 0, "{err}");
    for name in ["cownose_flat.csv", "cownose_deformed.csv"] {
        let rel = format!("data/rigidity/{name}");
        let made = std::fs::read(dir.join(&rel)).expect("written");
        let ship = std::fs::read(shipped(&rel)).expect("shipped");
        assert!(made == ship, "{rel} differs from what the generator makes");
        assert!(String::from_utf8_lossy(&ship).starts_with("# SYNTHETIC"));
    }
}
