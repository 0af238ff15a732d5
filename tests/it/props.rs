//! Property tests over random valid skeletons and gaits (proptest).

use nalgebra::Point3;
use proptest::prelude::*;
use raygait::model::gait::{Gait, N_PARAMS};
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::synth::skeleton::{generate, Planform, SynthParams};
use raygait::Skeleton;
use std::path::Path;

/// A jittered fan: radial r at y = r*dy, joint j at x = root + j*dx, each
/// perturbed, with per-radial joint counts. Valid by construction: joints
/// advance in x, radials stay apart in y.
fn jittered() -> impl Strategy<Value = Skeleton> {
    (2usize..8, 2usize..9, 2.0f64..10.0, 3.0f64..12.0).prop_flat_map(|(r_n, max_j, dy, dx)| {
        let counts = proptest::collection::vec(2usize..=max_j, r_n);
        let jitter = proptest::collection::vec(-0.3f64..0.3, r_n * max_j * 2);
        (counts, jitter).prop_map(move |(counts, jit)| {
            let chains: Vec<Vec<Point3<f64>>> = counts
                .iter()
                .enumerate()
                .map(|(r, &n)| {
                    (0..n)
                        .map(|j| {
                            let k = (r * max_j + j) * 2;
                            Point3::new(
                                5.0 + dx * (j as f64 + jit[k]),
                                dy * (r as f64 + 0.4 * jit[k + 1]),
                                0.0,
                            )
                        })
                        .collect()
                })
                .collect();
            Skeleton::from_chains(&chains, Path::new("<prop>")).expect("valid by construction")
        })
    })
}

/// A synthetic skeleton with random generator inputs.
fn synthetic() -> impl Strategy<Value = Skeleton> {
    (
        prop_oneof![Just(Planform::Rhomboid), Just(Planform::Ellipse)],
        100.0f64..300.0,
        100.0f64..350.0,
        3usize..14,
        0.1f64..0.4,
        -30.0f64..30.0,
        -0.4f64..0.4,
    )
        .prop_map(|(planform, span, chord, radials, seg, alpha, gamma)| {
            let p = SynthParams {
                planform,
                span,
                chord,
                root_x: 0.15 * span,
                radials,
                segment_length: seg * span / 4.0,
                irjp_alpha_deg: alpha,
                irjp_gamma: gamma,
                ..SynthParams::cownose()
            };
            generate(&p).expect("generator inputs are in range")
        })
}

fn skeletons() -> impl Strategy<Value = Skeleton> {
    prop_oneof![jittered(), synthetic()]
}

fn gaits() -> impl Strategy<Value = Gait> {
    (
        0.0f64..6.0,
        -2.0f64..2.0,
        -1.5f64..1.5,
        -3.0f64..3.0,
        -1.0f64..1.0,
    )
        .prop_map(|(t, nc, ns, d, ph)| Gait::from_degrees(t, nc, ns, d, ph))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn segment_lengths_are_preserved(skel in skeletons(), gait in gaits(), n in 1usize..40) {
        let opts = EvalOptions { derivatives: false, record: true };
        let mut ws = Workspace::uniform(&skel, n, opts).expect("ws");
        evaluate(&skel, &mut ws, &gait).expect("eval");
        for k in 0..n {
            for r in 1..=skel.radials() {
                for s in 1..=skel.segments(r) {
                    let (a, b) = (ws.position(k, r, s - 1), ws.position(k, r, s));
                    let d = ((b[0]-a[0]).powi(2) + (b[1]-a[1]).powi(2) + (b[2]-a[2]).powi(2)).sqrt();
                    prop_assert!((d - skel.segment(r, s).0).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn strains_are_finite(skel in skeletons(), gait in gaits()) {
        let opts = EvalOptions { derivatives: true, record: true };
        let mut ws = Workspace::uniform(&skel, 17, opts).expect("ws");
        evaluate(&skel, &mut ws, &gait).expect("eval");
        for l in 0..skel.links().len() {
            prop_assert!(ws.peak_strain(l).is_finite());
            prop_assert!(ws.peak_strain(l) >= -1.0);
            prop_assert!(ws.peak_strain_gradient(l).iter().all(|g| g.is_finite()));
            for k in 0..17 {
                prop_assert!(ws.strain(k, l).is_finite());
                prop_assert!(ws.strain(k, l) <= ws.peak_strain(l));
            }
        }
    }

    #[test]
    fn skeleton_written_and_read_back_is_identical(skel in skeletons()) {
        let text = raygait::io::skeleton::skeleton_csv(&skel, &["property test".into()]);
        let rows = raygait::io::skeleton::parse_joint_table(text.as_bytes(), Path::new("p.csv"))
            .expect("parse");
        let (back, warnings) = Skeleton::from_rows(&rows, Path::new("p.csv"), Default::default())
            .expect("valid");
        prop_assert!(warnings.is_empty());
        prop_assert_eq!(back, skel);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn derivatives_agree_with_finite_differences(skel in skeletons(), gait in gaits()) {
        let n = 11;
        let opts = EvalOptions { derivatives: true, record: false };
        let eval = |g: Gait| {
            let mut ws = Workspace::uniform(&skel, n, opts).expect("ws");
            evaluate(&skel, &mut ws, &g).expect("eval");
            ws
        };
        let ws = eval(gait);
        let base = gait.to_array();
        let h = 1e-6;
        for p in 0..N_PARAMS {
            let (mut lo, mut hi) = (base, base);
            lo[p] -= h;
            hi[p] += h;
            let (wl, wh) = (eval(Gait::from_array(lo)), eval(Gait::from_array(hi)));
            for k in 0..n {
                for r in 1..=skel.radials() {
                    let fd = (wh.margin_z(k, r) - wl.margin_z(k, r)) / (2.0 * h);
                    let an = ws.margin_z_gradient(k, r)[p];
                    prop_assert!((an - fd).abs() <= 1e-5 * an.abs().max(1e-2), "dz p{} {} vs {}", p, an, fd);
                }
            }
            for l in 0..skel.links().len() {
                if wl.peak_sample(l) != ws.peak_sample(l) || wh.peak_sample(l) != ws.peak_sample(l) {
                    continue;
                }
                let fd = (wh.peak_strain(l) - wl.peak_strain(l)) / (2.0 * h);
                let an = ws.peak_strain_gradient(l)[p];
                prop_assert!((an - fd).abs() <= 1e-5 * an.abs().max(1e-2), "deps p{} {} vs {}", p, an, fd);
            }
        }
    }
}
