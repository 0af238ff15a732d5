//! `maxamp --objective`: each objective's gradient through the search's
//! interface against central differences, the hydro objectives' answers
//! against brute-force scans of the feasible set, and the default left as
//! it was.

use crate::common::{raygait, shipped, skeleton};
use raygait::analysis::hydro::{estimate, FlowConditions, HydroSettings, HydroWorkspace};
use raygait::analysis::maxamp::{
    maximize, maximize_goal, GaitSpace, Goal, MaxAmpSettings, Model, Objective, Param, Status,
    Target,
};
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::Limits;
use raygait::model::units::Deg;
use raygait::solvers::rng::SplitMix64;
use raygait::synth::skeleton::{generate, SynthParams};
use raygait::Skeleton;

/// A small synthetic fin (8 radials, coarse joints) that solves fast.
fn small_fin() -> Skeleton {
    generate(&SynthParams {
        radials: 8,
        segment_length: 30.0,
        ..SynthParams::cownose()
    })
    .expect("synthetic skeleton")
}

fn flow() -> FlowConditions {
    FlowConditions::sea_water(0.688, 1.41)
}

const HYDRO: [Objective; 3] = [
    Objective::Thrust,
    Objective::Efficiency,
    Objective::ThrustPerPower,
];

#[test]
fn every_objective_gradient_matches_central_differences() {
    let skel = small_fin();
    let limits = Limits::uniform(&skel, 0.05);
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let deriv = EvalOptions {
        derivatives: true,
        record: false,
    };
    let mut wd = Workspace::uniform(&skel, 100, deriv).unwrap();
    let mut wp = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
    // Nc stays below 0.6: a faster chord-wise wave makes the input power
    // negative, where the efficiency is undefined.
    let spaces = [
        GaitSpace::builder()
            .free(Param::ThetaMax, Deg(0.0)..=Deg(6.0))
            .free(Param::Nc, 0.0..=0.6)
            .free(Param::Ns, 0.0..=1.0)
            .free(Param::Delta, Deg(0.0)..=Deg(3.0)),
        GaitSpace::builder()
            .free(Param::ThetaMax, Deg(0.0)..=Deg(6.0))
            .free(Param::Nc, 0.0..=0.6)
            .fix(Param::Ns, 0.3)
            .delta_ratio(0.3448),
    ]
    .map(|s| s.build().unwrap());
    let mut rng = SplitMix64(17);
    for objective in Objective::ALL {
        let mut goal = Goal::new(&model, objective, Some(flow()), 100).unwrap();
        for space in &spaces {
            let free = space.free_params();
            for _ in 0..3 {
                let x: [f64; 4] = std::array::from_fn(|i| {
                    let (lo, hi) = (space.lo[i], space.hi[i]);
                    if space.free[i] {
                        lo + (0.2 + 0.6 * rng.uniform()) * (hi - lo)
                    } else {
                        space.value[i]
                    }
                });
                evaluate(&skel, &mut wd, &space.gait(&x)).unwrap();
                let (v, g) = goal.free_gradient(&wd, space, &free, &x).unwrap().unwrap();
                let mut at = |x: [f64; 4]| {
                    let gait = space.gait(&x);
                    evaluate(&skel, &mut wp, &gait).unwrap();
                    goal.value(&wp, &gait).unwrap().unwrap()
                };
                for (j, p) in free.iter().enumerate() {
                    let h = 1e-7;
                    let (mut up, mut dn) = (x, x);
                    up[p.index()] += h;
                    dn[p.index()] -= h;
                    let fd = (at(up) - at(dn)) / (2.0 * h);
                    let err = (fd - g[j]).abs();
                    assert!(
                        err <= 1e-5 * fd.abs().max(g[j].abs()) + 1e-6 * v.abs().max(1e-3),
                        "{objective} d/d{}: exact {} vs fd {fd} (value {v})",
                        p.name(),
                        g[j]
                    );
                }
            }
        }
    }
}

/// The objective of `gait` straight from the estimate (not through `Goal`).
fn direct(objective: Objective, est: &raygait::analysis::hydro::HydroEstimate) -> Option<f64> {
    match objective {
        Objective::Thrust => Some(est.thrust_n),
        Objective::Efficiency => (est.power_w > 0.0).then(|| est.thrust_n * 0.688 / est.power_w),
        Objective::ThrustPerPower => (est.power_w > 0.0).then(|| est.thrust_n / est.power_w),
        Objective::Amplitude => None,
    }
}

#[test]
fn hydro_objectives_beat_a_brute_force_scan_of_the_feasible_gaits() {
    // theta_max and Nc free (Ns fixed, delta tied): a scan of theta_max in
    // steps of 0.01 deg over the whole range at 21 values of Nc, every
    // feasible point's objective computed from the estimate directly.
    let skel = small_fin();
    let limits = Limits::uniform(&skel, 0.05);
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let space = GaitSpace::builder()
        .free(Param::ThetaMax, Deg(0.0)..=Deg(8.0))
        .free(Param::Nc, 0.0..=1.0)
        .fix(Param::Ns, 0.2)
        .delta_ratio(0.3448)
        .build()
        .unwrap();
    let settings = HydroSettings::default();
    let mut hw = HydroWorkspace::new(&skel, settings).unwrap();
    let mut wp = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
    let (n_nc, n_theta) = (20, 800);
    let mut scan = Vec::new();
    for i in 0..=n_nc {
        for k in 1..=n_theta {
            let x = [
                (8.0 * k as f64 / n_theta as f64).to_radians(),
                i as f64 / n_nc as f64,
                0.2,
                0.0,
            ];
            let gait = space.gait(&x);
            evaluate(&skel, &mut wp, &gait).unwrap();
            if model.worst_link(&wp).1 <= 1.0 {
                scan.push(estimate(&skel, &mut hw, &gait, &flow()).unwrap());
            }
        }
    }
    assert!(scan.len() > 1000, "the scan must see the feasible set");
    for objective in HYDRO {
        let mut goal = Goal::new(&model, objective, Some(flow()), 100).unwrap();
        let got = maximize_goal(&mut goal, &space, &MaxAmpSettings::default()).unwrap();
        assert_eq!(got.status, Status::Solved, "{objective}");
        evaluate(&skel, &mut wp, &got.gait).unwrap();
        assert!(
            model.worst_link(&wp).1 <= 1.0,
            "{objective}: answer infeasible"
        );
        let est = estimate(&skel, &mut hw, &got.gait, &flow()).unwrap();
        let value = got.objective.1.unwrap();
        assert!((value - direct(objective, &est).unwrap()).abs() <= 1e-12 * value.abs());
        let best = scan
            .iter()
            .filter_map(|e| direct(objective, e))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            value >= best - 1e-3 * best.abs(),
            "{objective}: solver {value} vs scan {best}"
        );
    }
}

#[test]
fn the_default_objective_is_the_amplitude_search_unchanged() {
    let skel = skeleton("cownose");
    let set =
        raygait::model::regions::RegionSet::read(&shipped("data/regions/cownose.toml")).unwrap();
    let limits = Limits::new(&skel, &set, 0.0).unwrap();
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let space = GaitSpace::builder()
        .free(Param::Nc, 0.0..=1.0)
        .free(Param::Ns, 0.0..=0.6)
        .build()
        .unwrap();
    let s = MaxAmpSettings::default();
    let plain = maximize(&model, &space, &s).unwrap();
    let mut goal = Goal::new(&model, Objective::Amplitude, Some(flow()), 100).unwrap();
    let via_goal = maximize_goal(&mut goal, &space, &s).unwrap();
    assert_eq!(plain, via_goal);
    assert_eq!(
        plain.objective,
        (Objective::Amplitude, Some(plain.amplitude_mm))
    );
    assert!(plain.hydro.is_none());
    // On the command line: no flag and `--objective amplitude` print the
    // same, and the flow is ignored by the amplitude.
    let (sk, rg) = (
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    let base = [
        "maxamp",
        "--skeleton",
        sk.to_str().unwrap(),
        "--regions",
        rg.to_str().unwrap(),
        "--fix",
        "nc=0.2,ns=0.2",
        "--delta-ratio",
        "0.3448",
    ];
    let (c0, plain_out, e0) = raygait(&base, None);
    let (c1, amp_out, e1) = raygait(&[&base[..], &["--objective", "amplitude"]].concat(), None);
    assert_eq!((c0, c1), (0, 0), "{e0}{e1}");
    assert_eq!(plain_out, amp_out);
    assert!(
        plain_out.starts_with("largest amplitude at tip"),
        "{plain_out}"
    );
}

#[test]
fn maxamp_objective_json_agrees_with_hydro_at_the_answer() {
    let (sk, rg) = (
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    let sk = sk.to_str().unwrap();
    let flow = ["--speed", "0.688", "--frequency", "1.41"];
    let (code, out, err) = raygait(
        &[
            &[
                "maxamp",
                "--skeleton",
                sk,
                "--regions",
                rg.to_str().unwrap(),
                "--fix",
                "ns=0.2",
                "--bounds",
                "nc=0:1",
                "--delta-ratio",
                "0.3448",
                "--objective",
                "thrust",
                "--json",
            ][..],
            &flow,
        ]
        .concat(),
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["objective"], "thrust");
    assert_eq!(v["status"], "solved");
    for key in ["amplitude_mm", "binding_region", "peak_strain_ratio"] {
        assert!(v.get(key).is_some(), "missing `{key}`");
    }
    let num = |k: &str| format!("{}", v[k].as_f64().unwrap());
    let (code, hy, err) = raygait(
        &[
            &[
                "hydro",
                "--skeleton",
                sk,
                "--theta-max",
                &num("theta_max_deg"),
                "--nc",
                &num("nc"),
                "--ns",
                &num("ns"),
                "--delta",
                &num("delta_deg"),
                "--json",
            ][..],
            &flow,
        ]
        .concat(),
        None,
    );
    assert_eq!(code, 0, "{err}");
    let h: serde_json::Value = serde_json::from_str(&hy).unwrap();
    let (a, b) = (
        v["objective_value"].as_f64().unwrap(),
        h["thrust_n"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 1e-9 * b.abs(), "{a} vs {b}");
    assert_eq!(v["hydro"]["thrust_n"], v["objective_value"]);
}

#[test]
fn maxamp_refuses_a_hydro_objective_without_flow_and_unknown_names() {
    let (sk, rg) = (
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    let base = [
        "maxamp",
        "--skeleton",
        sk.to_str().unwrap(),
        "--regions",
        rg.to_str().unwrap(),
    ];
    let (code, _, err) = raygait(&[&base[..], &["--objective", "efficiency"]].concat(), None);
    assert_eq!(code, 1);
    assert!(err.contains("`efficiency` needs the flow"), "{err}");
    let (code, _, err) = raygait(&[&base[..], &["--objective", "speed"]].concat(), None);
    assert_eq!(code, 1);
    assert!(err.contains("thrust-per-power"), "{err}");
    let (code, _, err) = raygait(&[&base[..], &["--speed", "0.7"]].concat(), None);
    assert_eq!(code, 2, "speed without frequency is a usage error");
    assert!(err.contains("--frequency"), "{err}");
    let (code, _, err) = raygait(
        &[
            &base[..],
            &["--objective", "thrust", "--speed", "0", "--frequency", "1"],
        ]
        .concat(),
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("speed"), "{err}");
}

#[test]
fn a_maxamp_problem_compares_its_reference_gait_with_the_optimum() {
    let dir = crate::common::temp_dir("objective-reference");
    let text = std::fs::read_to_string(shipped("problems/hydro_cownose.toml")).unwrap();
    let root = crate::common::root();
    let text = text
        .replace("\"../data/", &format!("\"{}/data/", root.display()))
        .replace("\"../out/hydro_cownose\"", "\"out\"");
    let problem = dir.join("hydro.toml");
    std::fs::write(&problem, text).unwrap();
    let (code, out, err) = raygait(&["run", problem.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("of the optimum"), "{out}");
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("out").join(f)).unwrap()).unwrap()
    };
    let (opt, r) = (read("maxamp.json"), read("reference.json"));
    assert_eq!(opt["objective"], "thrust-per-power");
    assert_eq!(r["optimum"], opt["objective_value"]);
    // The reference's value straight from the estimate at the Table 1 gait.
    let skel = skeleton("cownose");
    let mut hw = HydroWorkspace::new(&skel, HydroSettings::default()).unwrap();
    let gait = raygait::model::gait::Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
    let est = estimate(&skel, &mut hw, &gait, &flow()).unwrap();
    let v = r["objective_value"].as_f64().unwrap();
    assert!((v - est.thrust_n / est.power_w).abs() <= 1e-12 * v);
    let o = opt["objective_value"].as_f64().unwrap();
    assert_eq!(r["ratio_to_optimum"].as_f64().unwrap(), v / o);
    assert!(v <= o, "the optimum is no worse than a feasible reference");
    assert_eq!(r["feasible"], true);
}
