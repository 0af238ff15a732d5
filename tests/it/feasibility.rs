//! feasible_probability against independent truths: brute-force joint Monte
//! Carlo, the closed form under an exact gait, the level-k verdict, limits
//! far away, monotonicity in theta_max, and refused inputs.

use crate::common::{chains, shipped, skeleton};
use raygait::analysis::feasibility::{
    feasible_probability, Feasibility, FeasibilitySettings, GaitUncertainty,
};
use raygait::model::gait::Gait;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{failure_probability, Limits, RegionSet, Verdict};
use raygait::model::skeleton::Skeleton;
use raygait::solvers::rng::SplitMix64;
use rayon::prelude::*;
use std::path::Path;

/// Four straight radials of three segments, 30 mm square.
pub fn small() -> Skeleton {
    let r = |y: f64| [(0.0, y), (10.0, y), (20.0, y), (30.0, y)];
    let (a, b, c, d) = (r(0.0), r(10.0), r(20.0), r(30.0));
    chains(&[&a, &b, &c, &d])
}

/// Two regions, inner (u < 0.4) and outer, with (mean, sd) each.
pub fn two_regions(inner: (f64, f64), outer: (f64, f64)) -> RegionSet {
    let text = format!(
        "[[region]]\nname = \"inner\"\npolygon = [[0, 0], [0.4, 0], [0.4, 1], [0, 1]]\n\
         mean = {}\nsd = {}\nn = 4\n\
         [[region]]\nname = \"outer\"\npolygon = [[0.4, 0], [1, 0], [1, 1], [0.4, 1]]\n\
         mean = {}\nsd = {}\nn = 4\n",
        inner.0, inner.1, outer.0, outer.1
    );
    RegionSet::parse(&text, Path::new("<test>")).unwrap_or_else(|e| panic!("{e}"))
}

fn cownose_regions() -> RegionSet {
    RegionSet::read(&shipped("data/regions/cownose.toml")).expect("regions")
}

fn small_mean() -> Gait {
    Gait::from_degrees(5.0, 0.5, 0.3, 1.0, 0.0)
}

/// SDs of theta_max (rad), Nc and delta (rad); theta_max and Nc correlate
/// with RHO; Ns and phase are fixed.
const SD: [f64; 3] = [0.0087, 0.05, 0.0035];
const RHO: f64 = 0.5;

fn small_cov() -> Vec<Vec<f64>> {
    let mut c = vec![vec![0.0; 5]; 5];
    c[0][0] = SD[0] * SD[0];
    c[1][1] = SD[1] * SD[1];
    c[3][3] = SD[2] * SD[2];
    c[0][1] = RHO * SD[0] * SD[1];
    c[1][0] = c[0][1];
    c
}

/// The small case's uncertain gait.
fn small_gait() -> GaitUncertainty {
    GaitUncertainty::Normal {
        mean: small_mean(),
        cov: small_cov(),
    }
}

/// Largest peak strain of each region's links at `gait`.
fn region_peaks(
    skel: &Skeleton,
    ws: &mut Workspace,
    region_of: &[usize],
    nr: usize,
    gait: &Gait,
) -> Vec<f64> {
    evaluate(skel, ws, gait).expect("evaluate");
    let mut peak = vec![f64::NEG_INFINITY; nr];
    for (l, &r) in region_of.iter().enumerate() {
        peak[r] = peak[r].max(ws.peak_strain(l));
    }
    peak
}

/// The small case's region set: limits near the mean gait's peaks, so that
/// the answer is far from 0 and 1.
fn small_case() -> (Skeleton, Workspace, RegionSet, Vec<usize>) {
    let skel = small();
    let mut ws = Workspace::uniform(&skel, 16, EvalOptions::default()).expect("workspace");
    let probe = two_regions((0.5, 0.1), (0.5, 0.1));
    let region_of = Limits::new(&skel, &probe, 0.0).expect("limits").region_of;
    let peak = region_peaks(&skel, &mut ws, &region_of, 2, &small_mean());
    let set = two_regions(
        (1.1 * peak[0], 0.2 * peak[0]),
        (1.2 * peak[1], 0.25 * peak[1]),
    );
    (skel, ws, set, region_of)
}

#[test]
fn feasible_probability_matches_brute_force_joint_monte_carlo() {
    let (skel, ws, set, region_of) = small_case();
    let got = feasible_probability(
        &skel,
        &ws,
        &set,
        &small_gait(),
        &FeasibilitySettings::default(),
    )
    .expect("estimate");
    // Brute force: 10^6 joint draws of (gait, tissue), every link checked
    // against its region's drawn failure strain; fails first by the ratio
    // peak / threshold among the failed (non-positive thresholds first).
    const N: usize = 1_000_000;
    const CHUNK: usize = 10_000;
    let mu = small_mean();
    let counts: Vec<[usize; 3]> = (0..N / CHUNK)
        .into_par_iter()
        .map(|c| {
            let mut w = ws.clone();
            let mut rng = SplitMix64(0x5EED + c as u64);
            let mut n = [0usize; 3];
            for _ in 0..CHUNK {
                let (z1, z2, z3) = (rng.normal(), rng.normal(), rng.normal());
                let g = Gait {
                    theta_max: mu.theta_max + SD[0] * z1,
                    nc: mu.nc + SD[1] * (RHO * z1 + (1.0 - RHO * RHO).sqrt() * z2),
                    delta: mu.delta + SD[2] * z3,
                    ..mu
                };
                evaluate(&skel, &mut w, &g).expect("evaluate");
                let t: Vec<f64> = set
                    .regions
                    .iter()
                    .map(|r| r.mean + r.sd * rng.normal())
                    .collect();
                let over: Vec<bool> = (0..2)
                    .map(|r| {
                        region_of
                            .iter()
                            .enumerate()
                            .any(|(l, &q)| q == r && w.peak_strain(l) > t[r])
                    })
                    .collect();
                if !over[0] && !over[1] {
                    n[0] += 1;
                } else {
                    let peak = |r: usize| {
                        region_of
                            .iter()
                            .enumerate()
                            .filter(|(_, &q)| q == r)
                            .map(|(l, _)| w.peak_strain(l))
                            .fold(f64::MIN, f64::max)
                    };
                    let key = |r: usize| {
                        if t[r] > 0.0 {
                            peak(r) / t[r]
                        } else {
                            f64::INFINITY
                        }
                    };
                    let first = match (over[0], over[1]) {
                        (true, false) => 0,
                        (false, true) => 1,
                        _ => usize::from(key(1) > key(0)),
                    };
                    n[1 + first] += 1;
                }
            }
            n
        })
        .collect();
    let total = |k: usize| counts.iter().map(|c| c[k]).sum::<usize>() as f64 / N as f64;
    let check = |what: &str, est: f64, se: f64, truth: f64| {
        let se_bf = (truth * (1.0 - truth) / N as f64).sqrt();
        let combined = (se * se + se_bf * se_bf).sqrt();
        println!("{what}: estimate {est:.5} +- {se:.5}, brute force {truth:.5} +- {se_bf:.5}");
        assert!(
            (est - truth).abs() <= 4.0 * combined,
            "{what}: {est} +- {se} against brute force {truth} +- {se_bf}"
        );
    };
    let p = total(0);
    assert!(
        p > 0.1 && p < 0.9,
        "the case should be far from 0 and 1: {p}"
    );
    check(
        "feasible",
        got.feasible_probability,
        got.feasible_probability_se,
        p,
    );
    for r in 0..2 {
        let reg = &got.regions[r];
        check(
            &reg.name,
            reg.fails_first_probability,
            reg.fails_first_probability_se,
            total(1 + r),
        );
    }
    assert!(got.feasible_probability_se > 0.0 && got.feasible_probability_se < 0.01);
}

#[test]
fn gait_far_inside_the_limits_is_feasible_and_far_over_is_not() {
    let (skel, ws, _, _) = small_case();
    let gait = small_gait();
    let s = FeasibilitySettings::default();
    // Limits 100 SD above zero and far above any strain of these gaits.
    let inside = feasible_probability(
        &skel,
        &ws,
        &two_regions((1.0, 0.01), (1.0, 0.01)),
        &gait,
        &s,
    )
    .expect("inside");
    assert_eq!(inside.feasible_probability, 1.0);
    assert_eq!(inside.feasible_probability_se, 0.0);
    assert!(inside
        .regions
        .iter()
        .all(|r| r.fails_first_probability == 0.0));
    let over = feasible_probability(
        &skel,
        &ws,
        &two_regions((1e-6, 1e-7), (1e-6, 1e-7)),
        &gait,
        &s,
    )
    .expect("over");
    assert_eq!(over.feasible_probability, 0.0);
    let first: f64 = over.regions.iter().map(|r| r.fails_first_probability).sum();
    assert!(
        (first - 1.0).abs() < 1e-12,
        "someone fails first in every draw: {first}"
    );
    // The shipped cownose skeleton driven 20 degrees per joint.
    let cow = skeleton("cownose");
    let cws = Workspace::uniform(&cow, 50, EvalOptions::default()).expect("workspace");
    let hard = GaitUncertainty::Normal {
        mean: Gait::from_degrees(20.0, 0.2, 0.2, 0.5, 0.0),
        cov: small_cov(),
    };
    let f = feasible_probability(&cow, &cws, &cownose_regions(), &hard, &s).expect("hard");
    assert!(f.feasible_probability < 1e-12, "{}", f.feasible_probability);
}

/// theta_max variance only, with SD `sd_deg`.
fn theta_cov(sd_deg: f64) -> Vec<Vec<f64>> {
    let mut c = vec![vec![0.0; 5]; 5];
    c[0][0] = sd_deg.to_radians().powi(2);
    c
}

#[test]
fn larger_theta_max_never_raises_feasible_probability_on_cownose() {
    let skel = skeleton("cownose");
    let ws = Workspace::uniform(&skel, 50, EvalOptions::default()).expect("workspace");
    let set = cownose_regions();
    let s = FeasibilitySettings {
        points: 64,
        replicates: 4,
        ..Default::default()
    };
    let mut cov = theta_cov(0.1);
    cov[1][1] = 0.02 * 0.02;
    let mut last = f64::INFINITY;
    let mut seen = Vec::new();
    for i in 0..12 {
        let theta = 0.5 + 0.5 * i as f64;
        let mean = Gait::from_degrees(theta, 0.2, 0.2, 0.5, 0.0);
        let f = feasible_probability(
            &skel,
            &ws,
            &set,
            &GaitUncertainty::Normal {
                mean,
                cov: cov.clone(),
            },
            &s,
        )
        .expect("estimate");
        assert!(
            f.feasible_probability <= last + 1e-12,
            "theta_max {theta}: {} after {last}",
            f.feasible_probability
        );
        last = f.feasible_probability;
        seen.push(last);
    }
    assert!(
        seen[0] > 0.9 && last < 0.1,
        "the grid should span the drop: {seen:?}"
    );
}

/// Exact-gait results and verdicts on cownose at several gaits.
fn exact(skel: &Skeleton, ws: &Workspace, set: &RegionSet, gait: Gait) -> Feasibility {
    let g = GaitUncertainty::Normal {
        mean: gait,
        cov: vec![vec![0.0; 5]; 5],
    };
    feasible_probability(skel, ws, set, &g, &FeasibilitySettings::default()).expect("exact")
}

#[test]
fn zero_covariance_gives_the_closed_form_exactly() {
    let skel = skeleton("cownose");
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("workspace");
    let set = cownose_regions();
    let limits = Limits::new(&skel, &set, 0.0).expect("limits");
    for theta in [1.45, 2.5, 3.5] {
        let gait = Gait::from_degrees(theta, 0.2, 0.2, 0.5, 0.0);
        let f = exact(&skel, &ws, &set, gait);
        evaluate(&skel, &mut ws, &gait).expect("evaluate");
        let v = Verdict::new(&skel, &ws, &limits);
        let truth: f64 = v
            .regions
            .iter()
            .zip(&set.regions)
            .map(|(rv, r)| 1.0 - failure_probability(rv.peak_strain.expect("links"), r.mean, r.sd))
            .product();
        assert_eq!(f.method, "exact");
        assert_eq!(f.gait_evaluations, 1);
        assert_eq!(f.feasible_probability_se, 0.0);
        assert!(
            (f.feasible_probability - truth).abs() <= 1e-12,
            "{} vs {truth}",
            f.feasible_probability
        );
        // One sample is the same exact gait; two samples average.
        let one = feasible_probability(
            &skel,
            &ws,
            &set,
            &GaitUncertainty::Samples(vec![gait]),
            &FeasibilitySettings::default(),
        )
        .expect("one sample");
        assert_eq!(one.feasible_probability, f.feasible_probability);
        let other = Gait {
            theta_max: 1.2 * gait.theta_max,
            ..gait
        };
        let two = feasible_probability(
            &skel,
            &ws,
            &set,
            &GaitUncertainty::Samples(vec![gait, other]),
            &FeasibilitySettings::default(),
        )
        .expect("two samples");
        let mean =
            0.5 * (f.feasible_probability + exact(&skel, &ws, &set, other).feasible_probability);
        assert!((two.feasible_probability - mean).abs() <= 1e-15);
    }
}

#[test]
fn level_k_verdict_is_the_exact_gait_region_hold_probability_at_phi_k() {
    let skel = skeleton("cownose");
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("workspace");
    let set = cownose_regions();
    let (mut agree_ok, mut agree_over) = (0, 0);
    for theta in [1.45, 2.0, 2.5, 3.0, 4.0] {
        let gait = Gait::from_degrees(theta, 0.2, 0.2, 0.5, 0.0);
        let f = exact(&skel, &ws, &set, gait);
        evaluate(&skel, &mut ws, &gait).expect("evaluate");
        for k in [-1.0, 0.0, 0.5, 1.0, 1.5, 2.0] {
            let v = Verdict::new(&skel, &ws, &Limits::new(&skel, &set, k).expect("limits"));
            let phi_k = failure_probability(k, 0.0, 1.0);
            for (rv, rf) in v.regions.iter().zip(&f.regions) {
                let feasible = rv.links_over == 0;
                assert_eq!(
                    feasible,
                    rf.holds_probability >= phi_k,
                    "theta {theta}, k {k}, region {}",
                    rv.name
                );
                if feasible {
                    agree_ok += 1;
                } else {
                    agree_over += 1;
                }
            }
            assert_eq!(
                v.feasible,
                f.regions.iter().all(|r| r.holds_probability >= phi_k)
            );
        }
    }
    assert!(
        agree_ok > 10 && agree_over > 10,
        "both outcomes tested: {agree_ok} {agree_over}"
    );
}

#[test]
fn invalid_gait_uncertainty_is_a_clear_error_never_nan() {
    let (skel, ws, set, _) = small_case();
    let s = FeasibilitySettings::default();
    let run = |cov: Vec<Vec<f64>>| {
        feasible_probability(
            &skel,
            &ws,
            &set,
            &GaitUncertainty::Normal {
                mean: small_mean(),
                cov,
            },
            &s,
        )
        .map(|f| f.feasible_probability)
    };
    let with = |i: usize, j: usize, v: f64| {
        let mut c = small_cov();
        c[i][j] = v;
        c
    };
    let both = |i: usize, j: usize, v: f64| {
        let mut c = with(i, j, v);
        c[j][i] = v;
        c
    };
    let cases: Vec<(&str, Vec<Vec<f64>>, &str)> = vec![
        ("NaN", with(1, 2, f64::NAN), "finite"),
        ("infinite", with(0, 0, f64::INFINITY), "finite"),
        ("asymmetric", with(0, 3, 1e-6), "symmetric"),
        ("negative variance", with(2, 2, -1e-6), "negative"),
        (
            "indefinite",
            both(0, 1, 2.0 * SD[0] * SD[1]),
            "semi-definite",
        ),
        ("4 x 5", small_cov()[..4].to_vec(), "5 x 5"),
        (
            "5 x 4",
            small_cov().into_iter().map(|r| r[..4].to_vec()).collect(),
            "5 x 5",
        ),
    ];
    for (what, cov, word) in cases {
        let e = run(cov).expect_err(what).to_string();
        assert!(e.contains(word), "{what}: `{e}` should say `{word}`");
    }
    let none = feasible_probability(&skel, &ws, &set, &GaitUncertainty::Samples(vec![]), &s);
    assert!(none
        .expect_err("no samples")
        .to_string()
        .contains("no gait samples"));
    let one_rep = FeasibilitySettings { replicates: 1, ..s };
    let g = small_gait();
    assert!(feasible_probability(&skel, &ws, &set, &g, &one_rep).is_err());
    let bad_mean = GaitUncertainty::Normal {
        mean: Gait {
            nc: f64::NAN,
            ..small_mean()
        },
        cov: small_cov(),
    };
    assert!(feasible_probability(&skel, &ws, &set, &bad_mean, &s).is_err());
    let bad_sample = GaitUncertainty::Samples(vec![Gait {
        delta: f64::INFINITY,
        ..small_mean()
    }]);
    assert!(feasible_probability(&skel, &ws, &set, &bad_sample, &s).is_err());
}

#[test]
fn result_json_has_the_contract_keys() {
    let (skel, ws, set, _) = small_case();
    let g = small_gait();
    let f = feasible_probability(&skel, &ws, &set, &g, &FeasibilitySettings::default())
        .expect("estimate");
    let j = serde_json::to_value(&f).expect("json");
    assert!(j["feasible_probability"].is_f64());
    assert!(j["feasible_probability_se"].is_f64());
    assert_eq!(j["regions"].as_array().map(Vec::len), Some(2));
    assert!(j["regions"][0]["fails_first_probability"].is_f64());
    assert_eq!(j["regions"][1]["name"], "outer");
}
