//! The fit's intervals beyond Wald: profile likelihood and the residual
//! bootstrap, and the least-squares outlier warning (issue 16, part 1).

use crate::common::{raygait, skeleton};
use raygait::analysis::feasibility::GaitUncertainty;
use raygait::analysis::fit::{fit_track, CiMethod, FitOutcome, FitSettings, Loss};
use raygait::model::skeleton::Skeleton;
use raygait::model::track::Track;
use raygait::solvers::rng::SplitMix64;
use raygait::synth::track::{synth_track, TrackSynth, DEFAULT_STATIONS};
use raygait::Gait;
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::path::Path;

fn cownose_track(skel: &Skeleton, noise: f64, seed: u64) -> Track {
    let p = TrackSynth {
        gait: Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.3),
        period_s: 1.0,
        stations: DEFAULT_STATIONS.to_vec(),
        frames: 40,
        cycles: 1.0,
        noise,
        seed,
    };
    synth_track(skel, &p)
        .expect("synthetic track")
        .to_track(Path::new("synthetic"))
}

fn settings(ci: CiMethod) -> FitSettings {
    let mut s = FitSettings {
        ci,
        ..FitSettings::default()
    };
    s.fix.period_s = Some(1.0);
    s
}

fn fit(skel: &Skeleton, track: &Track, s: &FitSettings) -> FitOutcome {
    fit_track(skel, track, None, s).unwrap_or_else(|e| panic!("{e}"))
}

/// The intervals of theta_max, Nc, Ns, delta, phase (file units).
fn intervals(o: &FitOutcome) -> [[f64; 2]; 5] {
    let c = &o.report.fit.ci95;
    [c.theta_max_deg, c.nc, c.ns, c.delta_deg, c.phase].map(|v| v.expect("identified"))
}

#[test]
fn profile_intervals_meet_wald_at_small_noise_and_their_ends_raise_the_loss_by_t2_s2() {
    let skel = skeleton("cownose");
    let track = cownose_track(&skel, 0.005, 3);
    let wald = fit(&skel, &track, &settings(CiMethod::Wald));
    let prof = fit(&skel, &track, &settings(CiMethod::Profile));
    assert_eq!(prof.report.fit.ci_method, CiMethod::Profile);
    assert_eq!(wald.report.fit.ci_method, CiMethod::Wald);
    // At 0.5% noise the model is close to linear over the interval, where
    // the profile interval is the Wald one.
    for (j, (w, p)) in intervals(&wald).iter().zip(intervals(&prof)).enumerate() {
        let half = 0.5 * (w[1] - w[0]);
        for k in 0..2 {
            assert!(
                (w[k] - p[k]).abs() <= 0.05 * half,
                "unknown {j}: Wald {w:?}, profile {p:?}"
            );
        }
    }
    // Independent check of the defining equation: a whole fit with Nc held
    // at each profile end has 2 (F - F_min) = t^2 s^2.
    let n = track.samples.len() as f64;
    let f_min = wald.report.fit.cost;
    let s2 = 2.0 * f_min / (n - 5.0);
    let tq = StudentsT::new(0.0, 1.0, n - 5.0)
        .expect("t")
        .inverse_cdf(0.975);
    for end in intervals(&prof)[1] {
        let mut s = settings(CiMethod::Wald);
        s.fix.nc = Some(end);
        let held = fit(&skel, &track, &s);
        let z2 = 2.0 * (held.report.fit.cost - f_min) / s2;
        assert!(
            (z2 / (tq * tq) - 1.0).abs() < 0.02,
            "Nc held at {end}: rise {z2} s^2, want t^2 = {}",
            tq * tq
        );
    }
}

#[test]
fn bootstrap_is_reproducible_for_a_seed_and_matches_wald_under_normal_noise() {
    let skel = skeleton("cownose");
    let track = cownose_track(&skel, 0.03, 11);
    let boot = |seed: u64| {
        let mut s = settings(CiMethod::Bootstrap);
        s.boot = 60;
        s.seed = seed;
        fit(&skel, &track, &s)
    };
    let (a, b, c) = (boot(5), boot(5), boot(6));
    assert_eq!(a.report.fit.ci_method, CiMethod::Bootstrap);
    assert_eq!(intervals(&a), intervals(&b), "same seed, same intervals");
    assert_ne!(intervals(&a), intervals(&c), "another seed, other draws");
    match &a.uncertainty {
        GaitUncertainty::Samples(s) => assert_eq!(s.len(), 60),
        other => panic!("bootstrap gives samples, not {other:?}"),
    }
    let wald = fit(&skel, &track, &settings(CiMethod::Wald));
    let values = {
        let f = &a.report.fit;
        [f.theta_max_deg, f.nc, f.ns, f.delta_deg, f.phase]
    };
    for (j, (w, p)) in intervals(&wald).iter().zip(intervals(&a)).enumerate() {
        let (hw, hp) = (w[1] - w[0], p[1] - p[0]);
        assert!(
            p[0] < values[j] && values[j] < p[1],
            "unknown {j}: {p:?} misses the estimate {}",
            values[j]
        );
        // 60 replicates: the width's own sampling error is about 15%.
        assert!(
            (0.6..1.6).contains(&(hp / hw)),
            "unknown {j}: bootstrap width {hp} against Wald {hw}"
        );
    }
}

#[test]
fn too_few_bootstrap_replicates_are_refused_by_name() {
    let skel = skeleton("cownose");
    let track = cownose_track(&skel, 0.03, 11);
    let mut s = settings(CiMethod::Bootstrap);
    s.boot = 5;
    let e = fit_track(&skel, &track, None, &s).expect_err("5 replicates");
    assert!(e.to_string().contains("boot"), "{e}");
}

fn has_outlier_warning(o: &FitOutcome) -> bool {
    o.report
        .warnings
        .iter()
        .any(|w| w.contains("outliers") && w.contains("--loss huber"))
}

#[test]
fn least_squares_on_outliers_warns_and_suggests_huber() {
    let skel = skeleton("cownose");
    let clean = cownose_track(&skel, 0.03, 21);
    let mut dirty = clean.clone();
    let mut rng = SplitMix64(22);
    for s in dirty.samples.iter_mut() {
        if rng.uniform() < 0.05 {
            s.z_mm += 60.0 * if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
        }
    }
    let ls = settings(CiMethod::Wald);
    assert!(has_outlier_warning(&fit(&skel, &dirty, &ls)));
    assert!(!has_outlier_warning(&fit(&skel, &clean, &ls)));
    let huber = FitSettings {
        loss: Loss::Huber,
        ..ls
    };
    assert!(!has_outlier_warning(&fit(&skel, &dirty, &huber)));
}

#[test]
fn fit_json_names_its_interval_method() {
    let base = [
        "fit",
        "--skeleton",
        "data/skeletons/cownose.csv",
        "--track",
        "data/tracks/cownose.csv",
        "--period",
        "1",
        "--json",
    ];
    for (flags, want) in [
        (&[][..], "wald"),
        (&["--ci", "profile"][..], "profile"),
        (
            &["--ci", "bootstrap", "--boot", "30", "--seed", "4"][..],
            "bootstrap",
        ),
    ] {
        let args: Vec<&str> = base.iter().chain(flags).copied().collect();
        let (code, out, err) = raygait(&args, None);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
        assert_eq!(v["ci_method"], want, "{flags:?}");
        assert!(v["ci95"]["nc"].is_array(), "{out}");
    }
}

#[test]
fn fit_and_simulate_report_feasible_probability_with_its_monte_carlo_error() {
    let dir = crate::common::temp_dir("fit-feasibility");
    let (code, out, err) = raygait(
        &[
            "fit",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--track",
            "data/tracks/cownose.csv",
            "--period",
            "1",
            "--regions",
            "data/regions/cownose.toml",
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
    let f = &v["feasibility"];
    let p = f["feasible_probability"].as_f64().expect("probability");
    let se = f["feasible_probability_se"].as_f64().expect("its error");
    assert!(p > 0.0 && p < 1.0 && se > 0.0 && se < 0.01, "{f}");
    assert_eq!(f["method"], "sobol-rqmc");
    let first: f64 = f["regions"]
        .as_array()
        .expect("regions")
        .iter()
        .map(|r| r["fails_first_probability"].as_f64().expect("first"))
        .sum();
    assert!((first - (1.0 - p)).abs() < 0.02, "{first} vs 1 - {p}");
    assert_eq!(
        v["gait_covariance"]["matrix"]
            .as_array()
            .expect("rows")
            .len(),
        5
    );
    // simulate takes the fit's gait and its covariance from the file; the
    // same gait from flags is exact.
    let gait = dir.join("fit.json");
    std::fs::write(&gait, &out).expect("write the fit");
    let sim = |gait_args: &[&str]| {
        let mut args = vec![
            "simulate",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--regions",
            "data/regions/cownose.toml",
            "--json",
        ];
        args.extend_from_slice(gait_args);
        let (code, out, err) = raygait(&args, None);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
        v["feasibility"].clone()
    };
    let from_file = sim(&["--gait", gait.to_str().expect("path")]);
    assert_eq!(from_file["method"], "sobol-rqmc");
    let q = from_file["feasible_probability"].as_f64().expect("p");
    assert!((q - p).abs() < 4.0 * se + 0.01, "simulate {q}, fit {p}");
    let theta = format!("{}", v["theta_max_deg"]);
    let (nc, ns, delta) = (
        format!("{}", v["nc"]),
        format!("{}", v["ns"]),
        format!("{}", v["delta_deg"]),
    );
    let exact = sim(&[
        "--theta-max",
        &theta,
        "--nc",
        &nc,
        "--ns",
        &ns,
        "--delta",
        &delta,
    ]);
    assert_eq!(exact["method"], "exact");
    assert_eq!(exact["feasible_probability_se"], 0.0);
    let pe = exact["feasible_probability"].as_f64().expect("p");
    let regions = exact["regions"].as_array().expect("regions");
    let first: f64 = regions
        .iter()
        .map(|r| r["fails_first_probability"].as_f64().expect("first"))
        .sum();
    let first_se: f64 = regions
        .iter()
        .map(|r| r["fails_first_probability_se"].as_f64().expect("se"))
        .fold(0.0, f64::max);
    assert!(
        first_se > 0.0,
        "the fails-first counts are sampled: {exact}"
    );
    assert!((first - (1.0 - pe)).abs() < 0.01, "{first} vs 1 - {pe}");
}
