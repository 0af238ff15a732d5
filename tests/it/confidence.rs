//! `maxamp --confidence` against independent truths: the level-k answer
//! where the two must agree (one region, an exact gait) and bound it
//! (several regions), a brute-force scan of feasible_probability over
//! theta_max, monotonicity in P, refused P, and the command's keys.

use crate::common::{chains, raygait, shipped, skeleton};
use crate::feasibility::{small, two_regions};
use raygait::analysis::feasibility::{feasible_probability, FeasibilitySettings, GaitUncertainty};
use raygait::analysis::maxamp::{
    largest_theta, largest_theta_at_confidence, ConfidenceSolution, GaitSpace, MaxAmpSettings,
    Model, Param, Status, Target,
};
use raygait::model::kinematics::{EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet};
use raygait::model::units::Deg;
use raygait::Skeleton;
use statrs::distribution::{ContinuousCDF, Normal};
use std::path::Path;

/// theta_max free in [0, hi_deg], Nc, Ns fixed, delta tied to theta_max.
fn theta_space(nc: f64, ns: f64, ratio: f64, hi_deg: f64) -> GaitSpace {
    GaitSpace::builder()
        .fix(Param::Nc, nc)
        .fix(Param::Ns, ns)
        .delta_ratio(ratio)
        .free(Param::ThetaMax, Deg(0.0)..=Deg(hi_deg))
        .build()
        .expect("space")
}

fn exact() -> Vec<Vec<f64>> {
    vec![vec![0.0; 5]; 5]
}

/// One region over the whole fin.
fn one_region(mean: f64, sd: f64) -> RegionSet {
    let text = format!(
        "[[region]]\nname = \"all\"\npolygon = [[0, 0], [1, 0], [1, 1], [0, 1]]\n\
         mean = {mean}\nsd = {sd}\nn = 4\n"
    );
    RegionSet::parse(&text, Path::new("<test>")).unwrap_or_else(|e| panic!("{e}"))
}

fn solve(
    skel: &Skeleton,
    set: &RegionSet,
    sp: &GaitSpace,
    cov: &[Vec<f64>],
    p: f64,
    fs: &FeasibilitySettings,
) -> ConfidenceSolution {
    let limits = Limits::new(skel, set, 0.0).expect("limits");
    let model = Model::new(skel, &limits, Target::Tip).expect("model");
    let s = MaxAmpSettings::default();
    largest_theta_at_confidence(&model, sp, cov, p, &s, fs).unwrap_or_else(|e| panic!("{e}"))
}

/// The level-k answer: (largest feasible theta_max (rad), its amplitude).
fn level_k(skel: &Skeleton, set: &RegionSet, sp: &GaitSpace, k: f64) -> (f64, f64) {
    let limits = Limits::new(skel, set, k).expect("limits");
    let model = Model::new(skel, &limits, Target::Tip).expect("model");
    let s = MaxAmpSettings::default();
    let mut ws = Workspace::uniform(skel, s.steps, EvalOptions::default()).expect("ws");
    let t = Param::ThetaMax.index();
    let sol = largest_theta(&model, &mut ws, sp, &sp.base(), sp.lo[t], sp.hi[t], &s).expect("1-D");
    assert_eq!(sol.status, Status::Solved);
    (sol.theta_max, sol.best_amplitude)
}

#[test]
fn confidence_phi_k_is_the_level_k_answer_for_one_region_and_an_exact_gait() {
    let skel = skeleton("cownose");
    let set = one_region(0.0989, 0.0264);
    let sp = theta_space(0.2, 0.2, 0.5 / 1.45, 10.0);
    let tol = MaxAmpSettings::default().theta_tol_deg.to_radians();
    for k in [-1.0, 0.0, 0.5, 1.0, 2.0, 3.0] {
        let p = Normal::standard().cdf(k);
        let sol = solve(
            &skel,
            &set,
            &sp,
            &exact(),
            p,
            &FeasibilitySettings::default(),
        );
        let (theta, amp) = level_k(&skel, &set, &sp, k);
        assert_eq!(sol.result.status, Status::Solved, "k = {k}");
        // Both end within their tolerance of the same boundary, on its
        // feasible side.
        let got = sol.result.gait.theta_max;
        assert!((got - theta).abs() <= tol, "k = {k}: {got} vs {theta}");
        assert!(
            (sol.result.amplitude_mm - amp).abs() <= 1e-3 * amp,
            "k = {k}"
        );
        let f = sol.feasibility.expect("feasibility");
        assert_eq!(f.method, "exact");
        assert!(f.feasible_probability >= p && f.feasible_probability - p < 1e-4);
    }
}

#[test]
fn with_several_regions_the_confidence_answer_is_at_most_the_level_k_one() {
    let skel = skeleton("cownose");
    let set = RegionSet::read(&shipped("data/regions/cownose.toml")).expect("regions");
    let sp = theta_space(0.2, 0.2, 0.5 / 1.45, 10.0);
    let tol = MaxAmpSettings::default().theta_tol_deg.to_radians();
    let mut strictly = 0;
    for k in [0.0, 0.5, 1.0, 1.5] {
        let p = Normal::standard().cdf(k);
        let sol = solve(
            &skel,
            &set,
            &sp,
            &exact(),
            p,
            &FeasibilitySettings::default(),
        );
        let (theta, _) = level_k(&skel, &set, &sp, k);
        let got = sol.result.gait.theta_max;
        assert!(got <= theta + tol, "k = {k}: {got} > {theta}");
        if got < theta - 10.0 * tol {
            strictly += 1;
        }
    }
    // Ten regions each below 1: the product is below every factor, and
    // the answer strictly smaller.
    assert_eq!(strictly, 4);
}

/// The small fin's two regions, limits near its peaks at 5 deg.
fn small_set() -> RegionSet {
    let skel = small();
    let probe = two_regions((0.5, 0.1), (0.5, 0.1));
    let region_of = Limits::new(&skel, &probe, 0.0).expect("limits").region_of;
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("ws");
    let gait = theta_space(0.5, 0.3, 0.2, 15.0).gait(&[5f64.to_radians(), 0.5, 0.3, 0.0]);
    raygait::model::kinematics::evaluate(&skel, &mut ws, &gait).expect("evaluate");
    let mut peak = [0.0f64; 2];
    for (l, &r) in region_of.iter().enumerate() {
        peak[r] = peak[r].max(ws.peak_strain(l));
    }
    two_regions(
        (1.1 * peak[0], 0.2 * peak[0]),
        (1.2 * peak[1], 0.25 * peak[1]),
    )
}

/// theta_max (0.5 deg SD) and Nc (0.05) correlated, delta 0.2 deg.
fn small_cov() -> Vec<Vec<f64>> {
    let sd = [0.5f64.to_radians(), 0.05, 0.0, 0.2f64.to_radians(), 0.0];
    let mut c = vec![vec![0.0; 5]; 5];
    for i in 0..5 {
        c[i][i] = sd[i] * sd[i];
    }
    c[0][1] = 0.5 * sd[0] * sd[1];
    c[1][0] = c[0][1];
    c
}

fn quick() -> FeasibilitySettings {
    FeasibilitySettings {
        points: 64,
        ..FeasibilitySettings::default()
    }
}

#[test]
fn confidence_answer_is_the_largest_theta_of_a_brute_force_scan() {
    let skel = small();
    let set = small_set();
    let sp = theta_space(0.5, 0.3, 0.2, 15.0);
    let cov = small_cov();
    let fs = quick();
    let ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("ws");
    // Independently: feasible_probability itself at each theta_max.
    let p_at = |theta: f64| {
        let mean = sp.gait(&[theta, 0.5, 0.3, 0.0]);
        let g = GaitUncertainty::Normal {
            mean,
            cov: cov.clone(),
        };
        feasible_probability(&skel, &ws, &set, &g, &fs)
            .expect("probability")
            .feasible_probability
    };
    let tol = MaxAmpSettings::default().theta_tol_deg.to_radians();
    for p in [0.5, 0.8, 0.95] {
        let sol = solve(&skel, &set, &sp, &cov, p, &fs);
        assert_eq!(sol.result.status, Status::Solved);
        let got = sol.result.gait.theta_max;
        let h = 0.05f64.to_radians();
        let mut t = 0.0;
        while t <= got {
            assert!(
                p_at(t) >= p,
                "P = {p}: {} deg below the answer",
                t.to_degrees()
            );
            t += h;
        }
        // The first scan point past the answer is already under P, and so
        // is the answer plus a few tolerances: nothing larger qualifies.
        assert!(p_at(t) < p, "P = {p}");
        assert!(p_at(got + 3.0 * tol) < p, "P = {p}");
        let f = sol.feasibility.expect("feasibility");
        assert_eq!(f.method, "sobol-rqmc");
        assert_eq!(f.feasible_probability, p_at(got));
        assert!(f.feasible_probability >= p && f.feasible_probability_se > 0.0);
    }
}

#[test]
fn higher_confidence_never_gives_a_larger_amplitude() {
    let cases: [(Skeleton, RegionSet, GaitSpace, Vec<Vec<f64>>); 2] = [
        (
            skeleton("cownose"),
            RegionSet::read(&shipped("data/regions/cownose.toml")).expect("regions"),
            theta_space(0.2, 0.2, 0.5 / 1.45, 10.0),
            exact(),
        ),
        (
            small(),
            small_set(),
            theta_space(0.5, 0.3, 0.2, 15.0),
            small_cov(),
        ),
    ];
    for (skel, set, sp, cov) in &cases {
        let mut last = (f64::INFINITY, f64::INFINITY);
        for p in [0.1, 0.3, 0.5, 0.7, 0.9, 0.95, 0.99] {
            let sol = solve(skel, set, sp, cov, p, &quick());
            let now = (sol.result.gait.theta_max, sol.result.amplitude_mm);
            assert!(
                now.0 <= last.0 && now.1 <= last.1,
                "P = {p}: {now:?} after {last:?}"
            );
            last = now;
        }
    }
}

#[test]
fn confidence_outside_the_open_unit_interval_is_refused() {
    let skel = chains(&[
        &[(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)],
        &[(0.0, 10.0), (10.0, 10.0), (20.0, 10.0)],
    ]);
    let set = one_region(0.1, 0.02);
    let limits = Limits::new(&skel, &set, 0.0).expect("limits");
    let model = Model::new(&skel, &limits, Target::Tip).expect("model");
    let sp = theta_space(0.2, 0.2, 0.0, 10.0);
    let (s, fs) = (MaxAmpSettings::default(), FeasibilitySettings::default());
    for p in [0.0, 1.0, -0.5, 1.5, f64::NAN, f64::INFINITY] {
        let e = largest_theta_at_confidence(&model, &sp, &exact(), p, &s, &fs)
            .expect_err("refused")
            .to_string();
        assert!(
            e.contains("confidence") && e.contains("between 0 and 1"),
            "{e}"
        );
    }
    // Nc free as well: refused, not approximated.
    let both = GaitSpace::builder()
        .fix(Param::Ns, 0.2)
        .free(Param::Nc, 0.0..=1.0)
        .free(Param::ThetaMax, Deg(0.0)..=Deg(10.0))
        .build()
        .expect("space");
    let e = largest_theta_at_confidence(&model, &both, &exact(), 0.9, &s, &fs)
        .expect_err("refused")
        .to_string();
    assert!(e.contains("theta_max alone"), "{e}");
    let base = [
        "maxamp",
        "--skeleton",
        "data/skeletons/cownose.csv",
        "--regions",
        "data/regions/cownose.toml",
        "--fix",
        "nc=0.2,ns=0.2",
        "--confidence",
    ];
    for bad in ["1.5", "nan", "0"] {
        let args: Vec<&str> = base.iter().copied().chain([bad]).collect();
        let (code, _, err) = raygait(&args, None);
        assert_ne!(code, 0);
        assert!(
            err.contains("confidence") && !err.contains("panicked"),
            "{err}"
        );
    }
}

#[test]
fn maxamp_confidence_json_has_the_contract_keys() {
    let (code, out, err) = raygait(
        &[
            "maxamp",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--regions",
            "data/regions/cownose.toml",
            "--fix",
            "nc=0.2,ns=0.2",
            "--delta-ratio",
            "0.3448",
            "--confidence",
            "0.9",
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    for key in ["theta_max_deg", "amplitude_mm", "status", "level"] {
        assert!(v.get(key).is_some(), "{key}");
    }
    assert_eq!(v["confidence"], 0.9);
    let p = v["feasible_probability"].as_f64().expect("probability");
    assert!((0.9..0.9001).contains(&p), "{p}");
    assert_eq!(v["feasible_probability_se"], 0.0);
    assert!((v["confidence_level_k"].as_f64().unwrap() - 1.281_551_565_5).abs() < 1e-8);
    assert!(v["feasibility"]["regions"].is_array());
    let (code, human, _) = raygait(
        &[
            "maxamp",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--regions",
            "data/regions/cownose.toml",
            "--fix",
            "nc=0.2,ns=0.2",
            "--confidence",
            "0.9",
        ],
        None,
    );
    assert_eq!(code, 0);
    assert!(
        human.contains("with probability >= 0.9 that every link holds"),
        "{human}"
    );
}
