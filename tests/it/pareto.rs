//! `hydro pareto`: the front against a brute-force scan of the feasible
//! gaits (no scanned gait with at least a front point's thrust is more
//! efficient than it beyond a tolerance), its monotonicity, every point
//! feasible and its estimate reproduced, the thrust floor as a constraint,
//! and the command's outputs.

use crate::common::{raygait, shipped, temp_dir};
use raygait::analysis::hydro::{estimate, FlowConditions, HydroSettings, HydroWorkspace};
use raygait::analysis::maxamp::{
    maximize_goal, pareto_front, GaitSpace, Goal, MaxAmpSettings, Model, Objective, Param, Target,
};
use raygait::model::gait::Gait;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::Limits;
use raygait::model::units::Deg;
use raygait::synth::skeleton::{generate, SynthParams};
use raygait::Skeleton;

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

/// theta_max and Nc free, Ns fixed, delta tied: a space a scan can cover.
fn space() -> GaitSpace {
    GaitSpace::builder()
        .free(Param::ThetaMax, Deg(0.0)..=Deg(6.0))
        .free(Param::Nc, 0.0..=0.6)
        .fix(Param::Ns, 0.3)
        .delta_ratio(0.3)
        .build()
        .expect("space")
}

#[test]
fn pareto_front_is_monotone_feasible_and_not_dominated_by_a_scan() {
    let skel = small_fin();
    let limits = Limits::uniform(&skel, 0.05);
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let s = MaxAmpSettings::default();
    let calls = std::sync::Mutex::new(Vec::new());
    let record = |done: usize, total: usize| calls.lock().unwrap().push((done, total));
    let front = pareto_front(&model, &space(), flow(), &s, 7, &record).unwrap();
    let calls = calls.into_inner().unwrap();
    assert_eq!(
        calls,
        (0..=7).map(|d| (d, 7)).collect::<Vec<_>>(),
        "one tick a solve"
    );
    let pts = &front.points;
    assert!(pts.len() >= 4, "{} points: {pts:?}", pts.len());
    for w in pts.windows(2) {
        assert!(w[1].thrust_n > w[0].thrust_n, "{w:?}");
        assert!(w[1].efficiency < w[0].efficiency, "{w:?}");
    }
    // Each point is feasible, and its numbers are the estimate's.
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
    let mut hw = HydroWorkspace::new(&skel, HydroSettings::default()).unwrap();
    for p in pts {
        let g = Gait::from(p.gait);
        evaluate(&skel, &mut ws, &g).unwrap();
        assert!(model.worst_link(&ws).1 <= 1.0, "{p:?}");
        let est = estimate(&skel, &mut hw, &g, &flow()).unwrap();
        assert!((est.thrust_n - p.thrust_n).abs() <= 1e-12 * p.thrust_n.abs());
        assert!((est.efficiency.unwrap() - p.efficiency).abs() <= 1e-12);
        // An efficiency exists only where the fin makes thrust.
        assert!(p.thrust_n > 0.0, "{p:?}");
        if let Some(f) = p.thrust_floor_n {
            assert!(p.thrust_n >= f, "{p:?}");
        }
    }
    // The scan: theta_max every 0.02 deg, Nc every 0.025.
    let mut scan = Vec::new();
    for i in 0..=300 {
        for j in 0..=24 {
            let t = i as f64 * 0.02;
            let g = Gait::from_degrees(t, j as f64 * 0.025, 0.3, 0.3 * t, 0.0);
            evaluate(&skel, &mut ws, &g).unwrap();
            if model.worst_link(&ws).1 > 1.0 {
                continue;
            }
            let est = estimate(&skel, &mut hw, &g, &flow()).unwrap();
            if let Some(e) = est.efficiency {
                scan.push((est.thrust_n, e));
            }
        }
    }
    assert!(scan.len() > 1000, "{} feasible scan points", scan.len());
    let mut worst = f64::NEG_INFINITY;
    for p in pts {
        for &(t, e) in &scan {
            if t >= p.thrust_n {
                worst = worst.max(e / p.efficiency - 1.0);
            }
        }
    }
    assert!(
        worst <= 2e-3,
        "a scanned feasible gait with at least a front point's thrust is {:.3}% more efficient",
        100.0 * worst
    );
    // The scan reaches no more thrust than the front's thrust end, beyond
    // 0.1%.
    let tmax = scan.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    assert!(
        tmax <= pts.last().unwrap().thrust_n * (1.0 + 1e-3),
        "{tmax}"
    );
}

#[test]
fn a_thrust_floor_holds_and_costs_efficiency() {
    let skel = small_fin();
    let limits = Limits::uniform(&skel, 0.05);
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let s = MaxAmpSettings::default();
    let free = maximize_goal(
        &mut Goal::new(&model, Objective::Efficiency, Some(flow()), 100).unwrap(),
        &space(),
        &s,
    )
    .unwrap();
    let top = maximize_goal(
        &mut Goal::new(&model, Objective::Thrust, Some(flow()), 100).unwrap(),
        &space(),
        &s,
    )
    .unwrap();
    let (t_free, t_top) = (free.hydro.unwrap().thrust_n, top.hydro.unwrap().thrust_n);
    assert!(t_top > t_free, "{t_top} {t_free}");
    let floor = 0.5 * (t_free + t_top);
    let goal = Goal::new(&model, Objective::Efficiency, Some(flow()), 100).unwrap();
    let r = maximize_goal(&mut goal.with_thrust_floor(floor).unwrap(), &space(), &s).unwrap();
    let h = r.hydro.unwrap();
    assert!(h.thrust_n >= floor, "{} < floor {floor}", h.thrust_n);
    assert!(h.efficiency.unwrap() <= free.hydro.unwrap().efficiency.unwrap() + 1e-12);
    // The floor is refused for the amplitude and when not positive.
    assert!(Goal::amplitude(&model).with_thrust_floor(1.0).is_err());
    let g = Goal::new(&model, Objective::Thrust, Some(flow()), 100).unwrap();
    assert!(g.with_thrust_floor(f64::NAN).is_err());
}

#[test]
fn hydro_pareto_command_writes_table_and_figure_with_the_species_mark() {
    let dir = temp_dir("pareto-cli");
    let out = dir.join("front").display().to_string();
    let (sk, rg) = (
        shipped("data/skeletons/cownose.csv").display().to_string(),
        shipped("data/regions/cownose.toml").display().to_string(),
    );
    let args = [
        "hydro",
        "pareto",
        "--skeleton",
        &sk,
        "--regions",
        &rg,
        "--speed",
        "0.688",
        "--frequency",
        "1.41",
        "--fix",
        "ns=0.2",
        "--bounds",
        "nc=0:0.6",
        "--delta-ratio",
        "0.3448",
        "--points",
        "4",
        "--out",
        &out,
        "--json",
    ];
    let (code, stdout, err) = raygait(&args, None);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let points = v["points"].as_array().unwrap();
    assert!(points.len() >= 2, "{stdout}");
    assert_eq!(v["table1"]["species"], "cownose");
    let dir = std::path::Path::new(&out);
    let csv = std::fs::read_to_string(dir.join("pareto.csv")).unwrap();
    assert!(csv.starts_with("thrust_n,efficiency,power_w,strouhal,"));
    assert_eq!(csv.lines().count(), points.len() + 1);
    let svg = std::fs::read_to_string(dir.join("pareto.svg")).unwrap();
    assert!(svg.contains("cownose Table 1 gait") && svg.contains("mean thrust (N)"));
    assert!(dir.join("pareto.png").exists());
    // A skeleton that is not a shipped species' has no Table 1 mark.
    let other = temp_dir("pareto-other");
    let skel_file = other.join("fin.csv");
    std::fs::write(
        &skel_file,
        raygait::io::skeleton::skeleton_csv(&small_fin(), &[]),
    )
    .unwrap();
    let regions = other.join("uniform.toml");
    std::fs::write(
        &regions,
        "species = \"a robot fin\"\n[[region]]\nname = \"all\"\npolygon = [[0, 0], [1, 0], [1, 1], [0, 1]]\nmean = 0.05\nsd = 0.01\nn = 4\n",
    )
    .unwrap();
    let out2 = other.join("front").display().to_string();
    let sk2 = skel_file.display().to_string();
    let rg2 = regions.display().to_string();
    let mut a2 = args.to_vec();
    a2[3] = &sk2;
    a2[5] = &rg2;
    a2[19] = &out2;
    let (code, stdout, err) = raygait(&a2, None);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(v["table1"].is_null(), "{stdout}");
}
