//! IRJP changes: paths and lengths kept, refusals named, pattern rates
//! against differences and a hand-computed rotation.

use crate::common::{chains, raygait, shipped, skeleton, temp_dir};
use nalgebra::Point2;
use raygait::geometry::irjp::{
    apply_pattern, interior_joints, length_change, pattern_arcs, pattern_rates, rebuild, rest_arcs,
    slide, slide_many, IrjpOptions, Pattern, RadialPath,
};
use raygait::io::skeleton::read_skeleton;
use raygait::model::skeleton::SkeletonOptions;
use raygait::solvers::rng::SplitMix64;
use raygait::{InputError, Skeleton};
use std::path::Path;

const SRC: &str = "<test skeleton>";

fn src() -> &'static Path {
    Path::new(SRC)
}

/// Distance from `p` to the polyline `path`.
fn off_path(path: &[Point2<f64>], p: Point2<f64>) -> f64 {
    path.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let t = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            (p - (a + (b - a) * t)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

fn assert_on_paths(original: &Skeleton, changed: &Skeleton, what: &str) {
    assert_eq!(original.radials(), changed.radials());
    for r in 1..=original.radials() {
        assert_eq!(
            original.segments(r),
            changed.segments(r),
            "{what}: radial {r}"
        );
        let path: Vec<Point2<f64>> = original
            .radial_joints(r)
            .iter()
            .map(|p| Point2::new(p.x, p.y))
            .collect();
        for q in changed.radial_joints(r) {
            let d = off_path(&path, Point2::new(q.x, q.y));
            assert!(
                d < 1e-9,
                "{what}: radial {r} joint off its path by {d:e} mm"
            );
        }
        let n = original.segments(r);
        assert_eq!(original.rest_joint(r, 0), changed.rest_joint(r, 0));
        assert_eq!(original.rest_joint(r, n), changed.rest_joint(r, n));
    }
}

#[test]
fn moving_joints_keeps_every_radials_path_and_total_length() {
    let mut rng = SplitMix64(6);
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        let mut moves = Vec::new();
        for (r, j) in interior_joints(&skel) {
            if rng.uniform() < 0.5 {
                let (l, _) = skel.segment(r, j + 1);
                moves.push((r, j, rng.range(-0.3, 0.3) * l));
            }
        }
        let slid = slide_many(&skel, &moves, &IrjpOptions::default(), src()).expect("slides");
        let pattern = Pattern {
            alpha: 0.3f64.to_radians(),
            spacing: 1.004,
            pivot: None,
        };
        let turned =
            apply_pattern(&skel, &pattern, &IrjpOptions::default(), src()).expect("pattern");
        for (what, changed) in [("slides", &slid), ("pattern", &turned)] {
            assert_on_paths(&skel, changed, &format!("{name} {what}"));
            let (dl, r) = length_change(&skel, changed);
            assert!(
                dl < 1e-9,
                "{name} {what}: radial {r} length changed by {dl:e} mm"
            );
            assert_ne!(changed, &skel, "{name} {what}: nothing moved");
        }
    }
}

#[test]
fn a_bent_radial_keeps_its_path_and_loses_exactly_the_corner_cut() {
    // Radial 1 bends at joint 1 (90 degrees); sliding joint 1 outward by d
    // cuts the corner: new length = (1 - d) + hypot(1 ... ) by hand below.
    let skel = chains(&[
        &[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (10.0, 20.0)],
        &[(0.0, 5.0), (8.0, 5.0), (8.0, 12.0), (8.0, 21.0)],
    ]);
    let d = 2.0;
    let moved = slide(&skel, 1, 1, d, &IrjpOptions::default(), src()).expect("slide");
    assert_on_paths(&skel, &moved, "bent");
    let j1 = moved.rest_joint(1, 1);
    assert!(
        (j1.x - 10.0).abs() < 1e-12 && (j1.y - 2.0).abs() < 1e-12,
        "joint 1 at {j1:?}"
    );
    let expected = 10f64.hypot(2.0) + 8.0 + 10.0;
    assert!((moved.radial_length(1) - expected).abs() < 1e-12);
    let (dl, r) = length_change(&skel, &moved);
    assert_eq!(r, 1);
    assert!((dl - (30.0 - expected)).abs() < 1e-12);
}

#[test]
fn the_identity_pattern_returns_the_same_skeleton_bit_for_bit() {
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        let same = apply_pattern(&skel, &Pattern::identity(), &IrjpOptions::default(), src())
            .expect("identity");
        assert_eq!(same, skel, "{name}");
        let arcs = pattern_arcs(&skel, &Pattern::identity(), src()).expect("arcs");
        assert_eq!(arcs, rest_arcs(&skel), "{name}");
    }
}

#[test]
fn slides_rebuild_lengths_angles_and_links() {
    let skel = chains(&[
        &[(0.0, 0.0), (4.0, 0.0), (8.0, 0.0), (12.0, 0.0)],
        &[(0.0, 6.0), (4.0, 6.0), (8.0, 6.0), (12.0, 6.0)],
    ]);
    let moved = slide(&skel, 2, 1, 1.5, &IrjpOptions::default(), src()).expect("slide");
    assert_eq!(moved.segment(2, 1).0, 5.5);
    assert_eq!(moved.segment(2, 2).0, 2.5);
    assert_eq!(moved.segment(2, 3).0, 4.0);
    let link = moved.links()[0];
    assert_eq!((link.radial, link.joint), (1, 1));
    assert!((link.rest_length - 1.5f64.hypot(6.0)).abs() < 1e-12);
    assert!((moved.links()[1].rest_length - 6.0).abs() < 1e-12);
}

#[test]
fn a_joint_moved_onto_or_past_its_neighbour_is_refused_naming_it() {
    let skel = skeleton("atlantic");
    let opts = IrjpOptions::default();
    let (l2, _) = skel.segment(10, 3);
    let e = slide(&skel, 10, 2, l2 * 1.01, &opts, src()).unwrap_err();
    assert_eq!(
        e.input_error(),
        Some(&InputError::JointCrossing {
            radial: 10,
            joint: 2,
            past: 3,
            is_margin: false
        }),
        "{e}"
    );
    let n = skel.segments(10);
    let e = slide(&skel, 10, n - 1, 100.0, &opts, src()).unwrap_err();
    assert!(
        matches!(
            e.input_error(),
            Some(InputError::JointCrossing { radial: 10, joint, past, is_margin: true })
                if *joint as usize == n - 1 && *past as usize == n
        ),
        "{e}"
    );
    let text = e.to_string();
    assert!(
        text.contains(SRC) && text.contains("radial 10") && text.contains("margin joint"),
        "{text}"
    );
    let e = slide(&skel, 10, 1, -100.0, &opts, src()).unwrap_err();
    assert!(e.to_string().contains("root joint"), "{e}");
}

#[test]
fn a_segment_left_shorter_than_the_tolerance_is_refused_naming_it() {
    let skel = skeleton("cownose");
    let (l, _) = skel.segment(12, 4);
    let e = slide(&skel, 12, 3, l * 0.95, &IrjpOptions::default(), src()).unwrap_err();
    match e.input_error() {
        Some(InputError::SegmentTooShort {
            radial: 12,
            segment: 4,
            length,
            min,
        }) => {
            assert!((length - 0.05 * l).abs() < 1e-9 && *min > *length);
        }
        other => panic!("wrong error {other:?}: {e}"),
    }
    let loose = IrjpOptions {
        min_segment_fraction: 0.01,
    };
    slide(&skel, 12, 3, l * 0.95, &loose, src()).expect("allowed with a lower tolerance");
}

#[test]
fn root_and_margin_joints_never_move() {
    let skel = skeleton("cownose");
    let n = skel.segments(5);
    for j in [0, n] {
        let e = slide(&skel, 5, j, 0.1, &IrjpOptions::default(), src()).unwrap_err();
        assert!(e.to_string().contains("only joints 1.."), "{e}");
    }
    let mut arcs = rest_arcs(&skel);
    arcs[4][n] -= 0.1;
    let e = rebuild(&skel, &arcs, &IrjpOptions::default(), src()).unwrap_err();
    assert!(e.to_string().contains("stay fixed"), "{e}");
}

#[test]
fn a_large_rotation_is_refused_with_the_joint_that_collides() {
    let skel = skeleton("atlantic");
    let p = Pattern {
        alpha: 10f64.to_radians(),
        spacing: 1.0,
        pivot: None,
    };
    let e = apply_pattern(&skel, &p, &IrjpOptions::default(), src()).unwrap_err();
    assert!(
        matches!(
            e.input_error(),
            Some(InputError::JointCrossing { .. } | InputError::SegmentTooShort { .. })
        ),
        "{e}"
    );
    assert!(e.to_string().contains("radial "), "{e}");
}

#[test]
fn a_rotation_moves_joints_onto_the_rotated_joint_lines_by_hand() {
    // Straight span-wise radials at y = 0, 10, 20; joints at x = 10, 20, 30
    // so the joint lines are x = const (direction +y). Rotating by alpha
    // about c maps the line through P to the line through
    // c + R(P - c) with direction (sin a, cos a); on the radial y = y_r
    // the new joint is at x = Q'x + (y_r - Q'y) tan a.
    let rows: Vec<Vec<(f64, f64)>> = [0.0, 10.0, 20.0]
        .iter()
        .map(|&y| (0..=4).map(|i| (10.0 * i as f64, y)).collect())
        .collect();
    let refs: Vec<&[(f64, f64)]> = rows.iter().map(|r| r.as_slice()).collect();
    let skel = chains(&refs);
    let (a, uv) = (4f64.to_radians(), [0.5, 0.25]);
    let c = (uv[0] * skel.span(), skel.y_min() + uv[1] * skel.chord());
    let p = Pattern {
        alpha: a,
        spacing: 1.0,
        pivot: Some(uv),
    };
    let moved = apply_pattern(&skel, &p, &IrjpOptions::default(), src()).expect("rotation");
    for r in 1..=3 {
        for j in 1..4 {
            let q = skel.rest_joint(r, j);
            let (dx, dy) = (q.x - c.0, q.y - c.1);
            let (qx, qy) = (
                c.0 + a.cos() * dx + a.sin() * dy,
                c.1 - a.sin() * dx + a.cos() * dy,
            );
            let x = qx + (q.y - qy) * a.tan();
            let got = moved.rest_joint(r, j);
            assert!(
                (got.x - x).abs() < 1e-12 && got.y == q.y,
                "radial {r} joint {j}: {got:?} vs x = {x}"
            );
        }
    }
}

#[test]
fn pattern_rates_match_central_differences_of_the_pattern() {
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        for pivot in [None, Some([0.4, 0.2])] {
            let rates = pattern_rates(&skel, pivot).expect("rates");
            let arcs = |alpha: f64, spacing: f64| {
                pattern_arcs(
                    &skel,
                    &Pattern {
                        alpha,
                        spacing,
                        pivot,
                    },
                    src(),
                )
                .expect("arcs")
            };
            let h = 1e-6;
            let (ap, am) = (arcs(h, 1.0), arcs(-h, 1.0));
            let (fp, fm) = (arcs(0.0, 1.0 + h), arcs(0.0, 1.0 - h));
            for (c, &(r, j)) in rates.joints.iter().enumerate() {
                let fd_a = (ap[r - 1][j] - am[r - 1][j]) / (2.0 * h);
                let fd_f = (fp[r - 1][j] - fm[r - 1][j]) / (2.0 * h);
                let (ea, ef) = (rates.alpha[c].rate, rates.spacing[c].rate);
                assert!(
                    (fd_a - ea).abs() <= 1e-5 * ea.abs() + 1e-6,
                    "{name} r {r} j {j}: dsigma/dalpha {ea} vs FD {fd_a}"
                );
                assert!(
                    (fd_f - ef).abs() <= 1e-5 * ef.abs() + 1e-6,
                    "{name} r {r} j {j}: dsigma/df {ef} vs FD {fd_f}"
                );
            }
        }
    }
}

#[test]
fn path_points_at_joint_arcs_are_the_joints() {
    let skel = skeleton("cownose");
    for r in [1, 16, 32] {
        let path = RadialPath::of(&skel, r);
        for (j, &s) in path.joint_arcs().iter().enumerate() {
            let p = path.point(s);
            let q = skel.rest_joint(r, j);
            assert_eq!((p.x, p.y), (q.x, q.y));
        }
        assert_eq!(path.length(), skel.radial_length(r));
    }
}

#[test]
fn irjp_cli_writes_a_readable_skeleton_and_refuses_collisions() {
    let dir = temp_dir("irjp-cli");
    let out = dir.join("turned.csv");
    let cownose = shipped("data/skeletons/cownose.csv");
    let (code, _, stderr) = raygait(
        &[
            "irjp",
            "--skeleton",
            cownose.to_str().expect("path"),
            "--alpha",
            "0.5",
            "--spacing",
            "1.002",
            "--slide",
            "12:4:0.3",
            "--out-file",
            out.to_str().expect("path"),
        ],
        None,
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("largest joint move"), "{stderr}");
    let text = std::fs::read_to_string(&out).expect("written");
    assert!(
        text.contains("IRJP changed from") && text.contains("source: SYNTHETIC"),
        "{text:.400}"
    );
    let (back, _) = read_skeleton(&out, SkeletonOptions::default()).expect("reads back");
    assert_on_paths(&skeleton("cownose"), &back, "cli");
    let (code, _, stderr) = raygait(
        &[
            "irjp",
            "--skeleton",
            cownose.to_str().expect("path"),
            "--slide",
            "12:4:-40",
            "--out-file",
            dir.join("bad.csv").to_str().expect("path"),
        ],
        None,
    );
    assert_eq!(code, 1);
    assert!(
        stderr.contains("cownose.csv") && stderr.contains("radial 12"),
        "{stderr}"
    );
    assert!(!dir.join("bad.csv").exists());
}
