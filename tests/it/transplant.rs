//! The planform transplant, the amplitude oracle against a dense scan, and
//! the shipped transplant problem.

use crate::common::{raygait, shipped, skeleton, temp_dir};
use crate::oracle::{AmplitudeStatus, BisectionAmplitude, DeltaRule};
use raygait::analysis::amplitude::AmplitudeOracle;
use raygait::analysis::report::margin_range;
use raygait::geometry::transplant::{planform, transplant, TransplantSettings};
use raygait::model::gait::{Gait, COWNOSE_TABLE1};
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet};
use raygait::model::skeleton::tip_radial;
use raygait::synth::skeleton::{generate, SynthParams};
use raygait::Skeleton;
use std::path::Path;

fn label() -> &'static Path {
    Path::new("<transplant>")
}

#[test]
fn the_transplant_has_the_targets_r_span_chord_and_aspect_ratio() {
    let (source, target) = (skeleton("atlantic"), skeleton("cownose"));
    let t =
        transplant(&source, &target, &TransplantSettings::default(), label()).expect("transplant");
    let s = &t.skeleton;
    assert_eq!(s.radials(), target.radials());
    assert!((s.span() - target.span()).abs() < 1e-9, "span {}", s.span());
    assert!(
        (s.chord() - target.chord()).abs() < 1e-9,
        "chord {}",
        s.chord()
    );
    assert!((s.span() / s.chord() - target.span() / target.chord()).abs() < 1e-12);
    assert!((s.y_min() - target.y_min()).abs() < 1e-12);
    assert!(t.extended_radials > 0 && t.added_joints > t.extended_radials);
    assert!(s.max_segments() > source.max_segments());
    assert!(t.outside_area_fraction < 0.1, "{}", t.outside_area_fraction);
}

#[test]
fn radials_are_removed_evenly_to_match_a_smaller_target() {
    let source = skeleton("atlantic");
    let mut p = SynthParams::cownose();
    p.radials = 20;
    let target = generate(&p).expect("target");
    let t =
        transplant(&source, &target, &TransplantSettings::default(), label()).expect("transplant");
    assert_eq!(t.skeleton.radials(), 20);
    assert!((t.skeleton.span() - target.span()).abs() < 1e-9);
    assert!((t.skeleton.chord() - target.chord()).abs() < 1e-9);
    assert_eq!(t.removed_radials.len(), 12);
    assert!(!t.removed_radials.contains(&1) && !t.removed_radials.contains(&32));
    let gaps: Vec<usize> = t.removed_radials.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(
        gaps.iter().all(|&g| (1..=3).contains(&g)),
        "evenly spread: {:?}",
        t.removed_radials
    );
    let e = transplant(&target, &source, &TransplantSettings::default(), label()).unwrap_err();
    assert!(e.to_string().contains("only removed"), "{e}");
}

#[test]
fn the_source_joints_are_kept_up_to_the_final_scaling() {
    // Every joint of every kept source radial reappears, mapped by
    // x -> sx x, y -> y_min_t + (y - y_lo) sy; extensions continue the last
    // segment's direction with the radial's median segment length.
    let (source, target) = (skeleton("atlantic"), skeleton("cownose"));
    let t =
        transplant(&source, &target, &TransplantSettings::default(), label()).expect("transplant");
    let s = &t.skeleton;
    let y_lo = (1..=s.radials())
        .flat_map(|r| source.radial_joints(r).iter().map(|p| p.y))
        .fold(f64::INFINITY, f64::min);
    for r in 1..=source.radials() {
        let n = source.segments(r);
        for j in 0..=n {
            let p = source.rest_joint(r, j);
            let q = s.rest_joint(r, j);
            let (x, y) = (p.x * t.scale_x, target.y_min() + (p.y - y_lo) * t.scale_y);
            assert!(
                (q.x - x).abs() < 1e-9 && (q.y - y).abs() < 1e-9,
                "radial {r} joint {j}"
            );
        }
        if s.segments(r) > n {
            let last = source.rest_joint(r, n) - source.rest_joint(r, n - 1);
            let mut l: Vec<f64> = (1..=n).map(|k| source.segment(r, k).0).collect();
            l.sort_by(f64::total_cmp);
            let typical = if n % 2 == 1 {
                l[n / 2]
            } else {
                0.5 * (l[n / 2 - 1] + l[n / 2])
            };
            for j in n + 1..s.segments(r) {
                let d = s.rest_joint(r, j) - s.rest_joint(r, j - 1);
                let unscaled = (d.x / t.scale_x, d.y / t.scale_y);
                assert!((unscaled.0.hypot(unscaled.1) - typical).abs() < 1e-9);
                let cross = unscaled.0 * last.y - unscaled.1 * last.x;
                assert!(
                    cross.abs() < 1e-9 * typical * last.norm(),
                    "along the last segment"
                );
            }
        }
    }
    // The added margin joints lie on the (scaled) target margin.
    let c = source.chord() / target.chord();
    let poly: Vec<(f64, f64)> = planform(&target)
        .iter()
        .map(|p| {
            let (fx, fy) = (c * p.x, source.y_min() + c * (p.y - target.y_min()));
            (fx * t.scale_x, target.y_min() + (fy - y_lo) * t.scale_y)
        })
        .collect();
    let dist = |x: f64, y: f64| {
        (0..poly.len())
            .map(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                let u = (((x - a.0) * dx + (y - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                (x - a.0 - u * dx).hypot(y - a.1 - u * dy)
            })
            .fold(f64::INFINITY, f64::min)
    };
    for r in 1..=s.radials() {
        if s.segments(r) > source.segments(r) {
            let m = s.rest_joint(r, s.segments(r));
            assert!(
                dist(m.x, m.y) < 1e-9,
                "radial {r}: margin off the target by {}",
                dist(m.x, m.y)
            );
        }
    }
}

#[test]
fn trimming_cuts_radials_back_to_the_target_or_refuses_when_r_cannot_match() {
    let (source, target) = (skeleton("atlantic"), skeleton("cownose"));
    let trim = TransplantSettings {
        trim: true,
        ..Default::default()
    };
    let e = transplant(&source, &target, &trim, label()).unwrap_err();
    assert!(
        e.to_string().contains("lie inside the target planform"),
        "{e}"
    );
    let mut p = SynthParams::cownose();
    p.radials = 24;
    let small = generate(&p).expect("target");
    let t = transplant(&source, &small, &trim, label()).expect("trimmed transplant");
    assert_eq!(t.skeleton.radials(), 24);
    assert!(t.trimmed_radials > 0);
    assert!((t.skeleton.span() - small.span()).abs() < 1e-9);
    // The final scaling to the target span stretches x a little past the
    // fill outline, so a sliver stays outside; trimming still shrinks it.
    let untrimmed =
        transplant(&source, &small, &TransplantSettings::default(), label()).expect("transplant");
    assert!(
        t.outside_area_fraction < 0.5 * untrimmed.outside_area_fraction
            && t.outside_area_fraction < 0.03,
        "trimmed {} vs untrimmed {}",
        t.outside_area_fraction,
        untrimmed.outside_area_fraction
    );
}

fn feasible(skel: &Skeleton, o: &BisectionAmplitude, limits: &Limits, theta: f64) -> bool {
    let mut ws = Workspace::uniform(skel, o.samples, EvalOptions::default()).expect("ws");
    evaluate(skel, &mut ws, &o.gait(theta)).expect("eval");
    (0..skel.links().len()).all(|l| ws.peak_strain(l) <= limits.link[l])
}

#[test]
fn the_bisection_amplitude_matches_a_dense_scan() {
    let set = RegionSet::read(&shipped("data/regions/cownose.toml")).expect("regions");
    for (name, gait) in [
        ("cownose", Gait::from(COWNOSE_TABLE1)),
        ("atlantic", Gait::from_degrees(2.2, 1.2, 0.0, 2.0, 0.0)),
    ] {
        let skel = skeleton(name);
        let limits = Limits::new(&skel, &set, 0.0).expect("limits");
        let mut o = BisectionAmplitude::for_gait(&gait);
        o.samples = 40;
        let sol = o.solve(&skel, &limits).expect("solve");
        assert_eq!(sol.status, AmplitudeStatus::Crossing);
        let step = 2e-5;
        let first_bad = (1..)
            .map(|i| i as f64 * step)
            .find(|&t| !feasible(&skel, &o, &limits, t))
            .expect("a crossing below 90 degrees");
        assert!(
            sol.theta_max < first_bad && sol.theta_max >= first_bad - step,
            "{name}: bisection {} vs dense scan crossing in ({}, {}]",
            sol.theta_max,
            first_bad - step,
            first_bad
        );
        assert!(feasible(&skel, &o, &limits, sol.theta_max));
        assert!(!feasible(&skel, &o, &limits, sol.theta_max + 1e-9));
        let mut ws = Workspace::uniform(&skel, o.samples, EvalOptions::default()).expect("ws");
        evaluate(&skel, &mut ws, &o.gait(sol.theta_max)).expect("eval");
        let (hi, lo) = margin_range(&ws, tip_radial(&skel));
        assert_eq!(sol.amplitude_mm, hi - lo);
        assert_eq!(
            o.max_amplitude(&skel, &limits).expect("oracle"),
            sol.amplitude_mm
        );
    }
}

#[test]
fn the_bisection_amplitude_reports_how_it_ended() {
    let skel = skeleton("cownose");
    let gait = Gait::from(COWNOSE_TABLE1);
    let mut o = BisectionAmplitude::for_gait(&gait);
    o.samples = 20;
    let loose = Limits::uniform(&skel, 10.0);
    let s = o.solve(&skel, &loose).expect("solve");
    assert_eq!(s.status, AmplitudeStatus::FeasibleToUpperBound);
    assert_eq!(s.theta_max, o.theta_hi);
    o.delta = DeltaRule::Fixed(5f64.to_radians());
    let tight = Limits::uniform(&skel, -0.5);
    let s = o.solve(&skel, &tight).expect("solve");
    assert_eq!(
        (s.status, s.amplitude_mm),
        (AmplitudeStatus::InfeasibleAtZero, 0.0)
    );
    let wrong = Limits::uniform(&skeleton("atlantic"), 0.1);
    assert!(o.solve(&skel, &wrong).is_err());
    let closure = |s: &Skeleton, _: &Limits| -> raygait::Result<f64> { Ok(s.span()) };
    assert_eq!(
        closure.max_amplitude(&skel, &loose).expect("closure"),
        skel.span()
    );
}

#[test]
fn the_shipped_transplant_problem_reproduces_the_study() {
    let dir = temp_dir("transplant");
    let text = std::fs::read_to_string(shipped("problems/paper/transplant.toml")).expect("problem");
    let abs = |rel: &str| shipped(rel).display().to_string();
    let text = text
        .replace(
            "../../data/skeletons/atlantic.csv",
            &abs("data/skeletons/atlantic.csv"),
        )
        .replace(
            "../../data/skeletons/cownose.csv",
            &abs("data/skeletons/cownose.csv"),
        )
        .replace(
            "../../data/regions/cownose.toml",
            &abs("data/regions/cownose.toml"),
        )
        .replace(
            "../../out/transplant",
            &dir.join("out").display().to_string(),
        );
    let problem = dir.join("transplant.toml");
    std::fs::write(&problem, text).expect("write problem");
    let (code, stdout, stderr) = raygait(&["run", problem.to_str().expect("path")], None);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("(paper: about 30 mm)"), "{stdout}");
    let out = dir.join("out");
    for f in [
        "summary.json",
        "transplant.csv",
        "sweep.csv",
        "strain_map.png",
        "strain_map.svg",
        "edge_motion.png",
        "sweep.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("json"))
            .expect("parses");
    assert_eq!(v["radials"], v["target_radials"]);
    assert_eq!(v["span_mm"].as_f64(), v["target_span_mm"].as_f64());
    assert!(v["part1"][0]["trailing_edge"]["max_z_mm"]
        .as_f64()
        .is_some());
    // The verdict agrees with its own numbers (on the reconstructed
    // specimens part 2 stays within the limits, against the paper).
    let p2 = &v["part2"];
    let share = p2["max_share_of_limit"].as_f64().expect("share");
    let over = p2["exceed_area_fraction"].as_f64().expect("area");
    assert_eq!(p2["feasible"], share <= 1.0);
    assert_eq!(over == 0.0, share <= 1.0);
    let f = &v["figure11"];
    assert_eq!(f["supported"], "instant");
    let mm = |reading: &str, case: &str| f[reading][case].as_f64().expect("a number");
    assert_eq!(mm("amplitude", "target_mm"), mm("instant", "target_mm"));
    for case in ["transplant_mm", "part2_mm"] {
        assert!(
            mm("instant", case) <= mm("amplitude", case),
            "{case}: one instant above the largest z over the cycle"
        );
    }
    assert!(
        stdout.contains("the paper supports the instant reading"),
        "{stdout}"
    );
    assert_eq!(v["sweep"].as_array().map(Vec::len), Some(13));
    let csv = std::fs::read_to_string(out.join("transplant.csv")).expect("csv");
    assert!(csv.starts_with("# SYNTHETIC"), "{csv:.200}");
    let (back, _) =
        raygait::io::skeleton::read_skeleton(&out.join("transplant.csv"), Default::default())
            .expect("reads back");
    assert_eq!(back.radials(), 32);
}

#[test]
fn a_transplant_problem_with_an_unknown_key_is_refused_with_its_line() {
    let p = shipped("tests/data/bad/transplant_unknown_key.toml");
    let (code, _, stderr) = raygait(&["run", p.to_str().expect("path")], None);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("transplant_unknown_key.toml:") && stderr.contains("trimm"),
        "{stderr}"
    );
}

/// The region file is required (it is the optional `regions` of the
/// shared limits piece): a problem without one is refused before anything
/// is written.
#[test]
fn a_transplant_problem_without_regions_is_refused() {
    let file = shipped("tests/data/bad/transplant_unknown_key.toml");
    let text = std::fs::read_to_string(&file).expect("reads");
    let text: String = text
        .lines()
        .filter(|l| !l.starts_with("regions") && !l.starts_with("trimm"))
        .map(|l| format!("{l}\n"))
        .collect();
    let lp = raygait::studies::problem::parse_problem(&text, &file).expect("parses");
    let e = raygait::studies::problem::run_problem(&lp)
        .expect_err("no regions")
        .to_string();
    assert!(
        e.contains("name the region file") && e.contains("`regions`"),
        "{e}"
    );
}

/// Why figure 11 cannot be the amplitude: in this model Nc only shifts each
/// radial's phase, so the largest z over the cycle of every margin joint is
/// the same for Nc 0.2 and 0.7, while the fin at one instant changes.
#[test]
fn nc_moves_the_margin_at_an_instant_but_not_its_amplitude() {
    let skel = skeleton("cownose");
    let n = 2000;
    let opts = EvalOptions {
        derivatives: false,
        record: false,
    };
    let run = |nc: f64| {
        let mut g = Gait::from(COWNOSE_TABLE1);
        g.nc = nc;
        let mut ws = Workspace::uniform(&skel, n, opts).expect("workspace");
        evaluate(&skel, &mut ws, &g).expect("evaluate");
        ws
    };
    let (a, b) = (run(0.2), run(0.7));
    let mut largest_instant_change = 0.0f64;
    for r in 1..=skel.radials() {
        let max_z = |ws: &Workspace| {
            (0..n)
                .map(|k| ws.margin_z(k, r))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let (za, zb) = (max_z(&a), max_z(&b));
        // a phase shift off the sample grid moves a sampled maximum by at
        // most about z (pi/n)^2 / 2
        assert!(
            (za - zb).abs() <= 1e-5 * za.abs().max(1.0),
            "radial {r}: amplitude {za} mm at Nc 0.2, {zb} mm at Nc 0.7"
        );
        for k in 0..n {
            largest_instant_change =
                largest_instant_change.max((a.margin_z(k, r) - b.margin_z(k, r)).abs());
        }
    }
    assert!(
        largest_instant_change > 5.0,
        "Nc 0.2 -> 0.7 moves no margin joint at any instant by more than {largest_instant_change} mm"
    );
}
