//! The forward model against invariants, hand-computed cases and finite
//! differences.

use crate::common::{chains, skeleton};
use raygait::model::gait::{Gait, N_PARAMS};
use raygait::model::kinematics::{evaluate, EvalOptions, Stations, Workspace};
use raygait::solvers::rng::SplitMix64;
use raygait::Skeleton;

const REC: EvalOptions = EvalOptions {
    derivatives: false,
    record: true,
};
const DER: EvalOptions = EvalOptions {
    derivatives: true,
    record: false,
};

fn run(skel: &Skeleton, gait: Gait, n: usize, opts: EvalOptions) -> Workspace {
    let mut ws = Workspace::uniform(skel, n, opts).expect("workspace");
    evaluate(skel, &mut ws, &gait).expect("evaluate");
    ws
}

#[test]
fn segment_lengths_are_preserved_at_every_sample() {
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        let gait = Gait::from_degrees(2.5, 0.7, 0.4, 1.0, 0.13);
        let ws = run(&skel, gait, 37, REC);
        let mut worst = 0.0f64;
        for k in 0..ws.samples() {
            for r in 1..=skel.radials() {
                for s in 1..=skel.segments(r) {
                    let (a, b) = (ws.position(k, r, s - 1), ws.position(k, r, s));
                    let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2))
                        .sqrt();
                    worst = worst.max((d - skel.segment(r, s).0).abs());
                }
            }
        }
        assert!(worst < 1e-9, "{name}: worst length error {worst:e} mm");
    }
}

#[test]
fn zero_gait_gives_the_rest_pose_and_zero_strain() {
    let skel = skeleton("cownose");
    let ws = run(&skel, Gait::default(), 10, REC);
    for k in 0..10 {
        for r in 1..=skel.radials() {
            for j in 0..=skel.segments(r) {
                let p = ws.position(k, r, j);
                let q = skel.rest_joint(r, j);
                assert!((p[0] - q.x).abs() < 1e-9 && (p[1] - q.y).abs() < 1e-9 && p[2] == 0.0);
            }
        }
    }
    for l in 0..skel.links().len() {
        assert!(
            ws.peak_strain(l).abs() < 1e-12,
            "link {l}: {}",
            ws.peak_strain(l)
        );
    }
}

#[test]
fn delta_alone_gives_a_static_upward_curl() {
    let skel = skeleton("atlantic");
    let delta = 1.5f64.to_radians();
    let ws = run(&skel, Gait::from_degrees(0.0, 0.8, 0.3, 1.5, 0.0), 8, REC);
    for r in 1..=skel.radials() {
        for s in 1..=skel.segments(r) {
            let p0 = ws.position(0, r, s);
            for k in 1..8 {
                assert_eq!(ws.position(k, r, s), p0, "static");
            }
            let (a, b) = (ws.position(0, r, s - 1), ws.position(0, r, s));
            let elev = ((b[2] - a[2]) / skel.segment(r, s).0).asin();
            assert!(
                (elev - s as f64 * delta).abs() < 1e-12,
                "segment elevation is s*delta"
            );
            assert!(b[2] > a[2], "curls upward");
        }
    }
}

#[test]
fn up_down_ratio_tends_to_the_small_angle_limit() {
    let skel = skeleton("cownose");
    let (t, d) = (0.01, 0.005);
    let ws = run(&skel, Gait::from_degrees(t, 0.6, 0.0, d, 0.0), 400, DER);
    let s = raygait::analysis::report::SimulateSummary::new(
        &skel,
        &ws,
        &Gait::from_degrees(t, 0.6, 0.0, d, 0.0),
    );
    let want = (t + d) / (t - d);
    let got = s.up_down_ratio.expect("goes below the rest plane");
    assert!(
        (got - want).abs() / want < 1e-3,
        "ratio {got}, limit {want}"
    );
}

/// Steps between successive peak times, unwrapped around the cycle.
fn unwrapped_lags(peaks: &[usize], n: usize) -> Vec<usize> {
    peaks.windows(2).map(|w| (w[1] + n - w[0]) % n).collect()
}

/// Sample index of the largest value of `f(k)`.
fn argmax(n: usize, f: impl Fn(usize) -> f64) -> usize {
    (0..n).fold(0, |b, k| if f(k) > f(b) { k } else { b })
}

#[test]
fn chordwise_wave_travels_toward_the_trailing_edge() {
    let skel = skeleton("atlantic");
    let n = 200;
    let ws = run(&skel, Gait::from_degrees(2.0, 0.5, 0.0, 0.0, 0.0), n, REC);
    let peaks: Vec<usize> = (1..=skel.radials())
        .map(|r| argmax(n, |k| ws.margin_z(k, r)))
        .collect();
    let lags = unwrapped_lags(&peaks, n);
    assert!(
        lags.iter().all(|&l| l < n / 4),
        "later toward the trailing edge: {peaks:?}"
    );
    let lag = lags.iter().sum::<usize>() as f64 / n as f64;
    let want = 0.5 * (skel.radials() - 1) as f64 / skel.radials() as f64;
    assert!(
        (lag - want).abs() < 2.0 / n as f64,
        "lag {lag} cycles, want {want}"
    );
}

#[test]
fn spanwise_wave_travels_outward() {
    let skel = skeleton("cownose");
    let n = 200;
    let ws = run(&skel, Gait::from_degrees(2.0, 0.0, 0.5, 0.0, 0.0), n, REC);
    let r = 16;
    let elevation = |k: usize, s: usize| {
        let (a, b) = (ws.position(k, r, s - 1), ws.position(k, r, s));
        ((b[2] - a[2]) / skel.segment(r, s).0).asin() / s as f64
    };
    let peaks: Vec<usize> = (1..=skel.segments(r))
        .map(|s| argmax(n, |k| elevation(k, s)))
        .collect();
    let lags = unwrapped_lags(&peaks, n);
    assert!(
        lags.iter().all(|&l| l < n / 4),
        "later toward the margin: {peaks:?}"
    );
    let lag = lags.iter().sum::<usize>() as f64 / n as f64;
    let want = 0.5 * (skel.segments(r) - 1) as f64 / skel.max_segments() as f64;
    assert!(
        (lag - want).abs() < 2.0 / n as f64,
        "lag {lag} cycles, want {want}"
    );
}

#[test]
fn two_radial_case_matches_the_hand_computation() {
    // Radial 1: (0,0)-(10,0); radial 2: (0,5)-(10,5); beta = 90 deg, R = 2,
    // S = 1. Nc = 0.5 gives Phi = pi/2: theta_1 = tm*sin(pi/2 - w) = tm*cos w,
    // theta_2 = tm*sin(pi - w) = tm*sin w. Tips: (10 cos th, y, 10 sin th);
    // link^2 = 25 + 200 (1 - cos(th1 - th2)).
    let skel = chains(&[&[(0.0, 0.0), (10.0, 0.0)], &[(0.0, 5.0), (10.0, 5.0)]]);
    let link = skel.links()[0];
    assert_eq!(
        (link.radial, link.joint, link.rest_length, link.area),
        (1, 1, 5.0, 50.0)
    );
    let tm = 10f64.to_radians();
    let n = 8;
    let ws = run(&skel, Gait::from_degrees(10.0, 0.5, 0.0, 0.0, 0.0), n, REC);
    let mut peak = f64::NEG_INFINITY;
    for k in 0..n {
        let w = std::f64::consts::TAU * k as f64 / n as f64;
        let (t1, t2) = (tm * w.cos(), tm * w.sin());
        let tip1 = ws.position(k, 1, 1);
        assert!((tip1[0] - 10.0 * t1.cos()).abs() < 1e-12);
        assert!((tip1[1] - 0.0).abs() < 1e-12);
        assert!((tip1[2] - 10.0 * t1.sin()).abs() < 1e-12);
        assert!((ws.margin_z(k, 2) - 10.0 * t2.sin()).abs() < 1e-12);
        let eps = (25.0 + 200.0 * (1.0 - (t1 - t2).cos())).sqrt() / 5.0 - 1.0;
        assert!((ws.strain(k, 0) - eps).abs() < 1e-12, "k {k}");
        peak = peak.max(eps);
    }
    assert!((ws.peak_strain(0) - peak).abs() < 1e-12);
}

#[test]
fn link_areas_tile_the_planform_of_a_grid() {
    // Three parallel radials 4 mm apart, joints every 10 mm: every link
    // stands for a 4 x 10 rectangle.
    let skel = chains(&[
        &[(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)],
        &[(0.0, 4.0), (10.0, 4.0), (20.0, 4.0)],
        &[(0.0, 8.0), (10.0, 8.0)],
    ]);
    let areas: Vec<f64> = skel.links().iter().map(|l| l.area).collect();
    assert_eq!(areas, vec![40.0, 40.0, 40.0]);
    assert_eq!(skel.max_segments(), 2);
    assert_eq!((skel.chord(), skel.span()), (8.0, 20.0));
}

#[test]
fn any_sampling_gives_the_same_values_at_the_same_phases() {
    // Blocking of samples inside the kernel must not change any value.
    let skel = skeleton("cownose");
    let gait = Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
    let all = run(&skel, gait, 100, DER);
    let some: Vec<f64> = [3usize, 64, 65, 99]
        .iter()
        .map(|&k| k as f64 / 100.0)
        .collect();
    let mut ws = Workspace::with_phases(&skel, &some, DER).expect("ws");
    evaluate(&skel, &mut ws, &gait).expect("eval");
    for (i, &k) in [3usize, 64, 65, 99].iter().enumerate() {
        for r in 1..=skel.radials() {
            assert_eq!(ws.margin_z(i, r), all.margin_z(k, r));
            assert_eq!(ws.margin_z_gradient(i, r), all.margin_z_gradient(k, r));
        }
    }
}

fn fd_check(skel: &Skeleton, gait: Gait, n: usize) {
    let ws = run(skel, gait, n, DER);
    let stations = Stations::new(skel, &[0.0, 0.2, 0.4, 0.6, 0.8, 1.0]).expect("stations");
    let base = gait.to_array();
    for p in 0..N_PARAMS {
        // Angles are ~0.03 rad and positions ~300 mm: a 1e-6 step keeps the
        // rounding noise of the differences (~1e-14 mm / h) far below 1e-5.
        let h = 1e-6;
        let mut lo = base;
        let mut hi = base;
        lo[p] -= h;
        hi[p] += h;
        let (wl, wh) = (
            run(skel, Gait::from_array(lo), n, DER),
            run(skel, Gait::from_array(hi), n, DER),
        );
        let close = |an: f64, fd: f64, scale: f64| (an - fd).abs() <= 1e-5 * an.abs().max(scale);
        for k in (0..n).step_by(7) {
            for r in (1..=skel.radials()).step_by(3) {
                let fd = (wh.margin_z(k, r) - wl.margin_z(k, r)) / (2.0 * h);
                let an = ws.margin_z_gradient(k, r)[p];
                assert!(close(an, fd, 1e-2), "dz/d{p} k {k} r {r}: {an} vs {fd}");
            }
            for i in 0..6 {
                let fd = (stations.z(&wh, k, i) - stations.z(&wl, k, i)) / (2.0 * h);
                let an = stations.z_gradient(&ws, k, i)[p];
                assert!(close(an, fd, 1e-2), "station dz/d{p}: {an} vs {fd}");
            }
        }
        for l in (0..skel.links().len()).step_by(5) {
            if wl.peak_sample(l) != ws.peak_sample(l) || wh.peak_sample(l) != ws.peak_sample(l) {
                continue; // the max switched sample: not differentiable there
            }
            let fd = (wh.peak_strain(l) - wl.peak_strain(l)) / (2.0 * h);
            let an = ws.peak_strain_gradient(l)[p];
            assert!(close(an, fd, 1e-2), "peak strain {l} d/d{p}: {an} vs {fd}");
        }
    }
}

#[test]
fn derivatives_match_finite_differences_on_seeded_random_gaits() {
    let mut rng = SplitMix64(2015);
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        for _ in 0..3 {
            let gait = Gait::from_degrees(
                rng.range(0.5, 3.0),
                rng.range(0.0, 1.5),
                rng.range(0.0, 1.0),
                rng.range(-1.5, 1.5),
                rng.range(0.0, 1.0),
            );
            fd_check(&skel, gait, 23);
        }
    }
}

#[test]
fn skeleton_csv_round_trips_exactly() {
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        let text = raygait::io::skeleton::skeleton_csv(&skel, &["round trip".into()]);
        let rows = raygait::io::skeleton::parse_joint_table(text.as_bytes(), "rt.csv".as_ref())
            .expect("parse");
        let (back, warnings) =
            Skeleton::from_rows(&rows, "rt.csv".as_ref(), Default::default()).expect("valid");
        assert!(warnings.is_empty());
        assert_eq!(back, skel);
    }
}

#[test]
fn synthetic_skeletons_match_the_published_dimensions() {
    // The reconstructed specimens and the first-wave (legacy) ones share
    // the published span and chord; the segment count is not published.
    for prefix in ["", "legacy_"] {
        let c = skeleton(&format!("{prefix}cownose"));
        assert_eq!((c.span(), c.chord()), (279.0, 344.0));
        let a = skeleton(&format!("{prefix}atlantic"));
        assert!((a.span() - 162.0).abs() < 1e-9 && (a.chord() - 343.0).abs() < 1e-9);
        assert_eq!((c.radials(), a.radials()), (32, 32));
    }
    let c = skeleton("legacy_cownose");
    for s in [&c, &skeleton("legacy_atlantic")] {
        assert!(
            (20..=30).contains(&s.max_segments()),
            "S = {}",
            s.max_segments()
        );
    }
    // Longer radials get more segments, not longer ones.
    let longest = (1..=c.radials())
        .max_by(|&a, &b| c.radial_length(a).total_cmp(&c.radial_length(b)))
        .expect("radials");
    let shortest = (1..=c.radials())
        .min_by(|&a, &b| c.radial_length(a).total_cmp(&c.radial_length(b)))
        .expect("radials");
    assert!(c.segments(longest) > 3 * c.segments(shortest));
    let mean = |r: usize| c.radial_length(r) / c.segments(r) as f64;
    assert!(mean(longest) < 1.5 * mean(shortest) && mean(shortest) < 1.5 * mean(longest));
}

#[test]
fn workspace_views_refuse_missing_options_and_bad_indices_instead_of_panicking() {
    let skel = skeleton("cownose");
    let gait = Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
    let mut bare = Workspace::uniform(&skel, 8, EvalOptions::default()).expect("workspace");
    evaluate(&skel, &mut bare, &gait).expect("evaluate");
    assert!(bare.recording().is_err(), "no record was asked for");
    assert!(bare.derivatives().is_err(), "no derivatives were asked for");

    let opts = EvalOptions {
        derivatives: true,
        record: true,
    };
    let mut ws = Workspace::uniform(&skel, 8, opts).expect("workspace");
    evaluate(&skel, &mut ws, &gait).expect("evaluate");
    let rec = ws.recording().expect("recorded");
    let r = skel.radials();
    let n = skel.segments(r);
    assert_eq!(
        rec.position(&skel, 3, r, n).expect("margin joint"),
        ws.position(3, r, n)
    );
    assert!(
        rec.position(&skel, 3, r, n + 1).is_err(),
        "beyond the margin"
    );
    assert!(rec.position(&skel, 8, 1, 0).is_err(), "sample out of range");
    assert!(rec.position(&skel, 0, 0, 0).is_err(), "radials are 1-based");
    let links = skel.links().len();
    assert_eq!(
        rec.strain(2, links - 1).expect("last link"),
        ws.strain(2, links - 1)
    );
    assert!(rec.strain(2, links).is_err());
    let d = ws.derivatives().expect("derivatives");
    assert_eq!(d.margin_z(1, r).expect("tip"), ws.margin_z_gradient(1, r));
    assert_eq!(
        d.peak_strain(0).expect("link 0"),
        ws.peak_strain_gradient(0)
    );
    assert!(d.peak_strain(links).is_err());
    assert!(d.margin_z(1, r + 1).is_err());
}
