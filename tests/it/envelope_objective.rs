//! `envelope --objective`: a hydro envelope's cells against direct
//! `maximize_goal` calls and a brute-force scan of theta_max, the file's
//! round trip and its query, and the default envelope unchanged against
//! a file written before objectives existed.

use crate::common::{raygait, shipped, temp_dir};
use raygait::analysis::envelope::{Axis, Demand, Envelope, EnvelopeSetup, Study};
use raygait::analysis::hydro::FlowConditions;
use raygait::analysis::maxamp::{maximize_goal, Goal, MaxAmpSettings, Objective, Param, Status};
use raygait::model::gait::Gait;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use std::path::Path;

/// The flow of `problems/hydro_cownose.toml` (2 disc lengths/s, St 0.3).
fn flow() -> FlowConditions {
    FlowConditions::sea_water(0.688, 1.41)
}

/// A 3 x 2 cownose envelope over (Nc, Ns) with delta tied at the Table 1
/// ratio, maximizing `objective`.
fn hydro_study(objective: Objective) -> Study {
    let mut s = EnvelopeSetup::new(
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    s.x = Axis::new(Param::Nc, 0.0, 0.6, 3).unwrap();
    s.y = Axis::new(Param::Ns, 0.0, 0.5, 2).unwrap();
    s.delta_ratio = Some(0.3448);
    s.objective = objective;
    s.flow = Some(flow());
    Study::new(&s, Path::new(".")).expect("study")
}

fn whole(study: &Study) -> Envelope {
    let todo: Vec<usize> = (0..study.config.cells()).collect();
    let cells = study.compute(&todo, 1, &|_| Ok(())).expect("cells");
    let config = study.config.clone();
    Envelope {
        format: raygait::io::envelope::FORMAT.into(),
        version: raygait::io::envelope::VERSION,
        fingerprint: config.fingerprint(),
        config,
        shard: None,
        cells,
    }
}

fn settings(study: &Study) -> MaxAmpSettings {
    MaxAmpSettings {
        steps: study.config.steps,
        scan_step_deg: study.config.scan_step_deg,
        theta_tol_deg: study.config.theta_tol_deg,
        ..MaxAmpSettings::default()
    }
}

#[test]
fn hydro_envelope_cells_equal_direct_maximize_goal() {
    for objective in [Objective::Thrust, Objective::ThrustPerPower] {
        let study = hydro_study(objective);
        let env = whole(&study);
        let model = study.model().unwrap();
        for cell in &env.cells {
            assert_eq!(cell.status, Status::Solved, "{objective} cell {}", cell.k);
            let mut goal = Goal::new(&model, objective, Some(flow()), 100).unwrap();
            let r = maximize_goal(&mut goal, &study.cell_space(cell.k), &settings(&study))
                .expect("maximize_goal");
            assert_eq!(r.status, Status::Solved);
            let want = r.objective.1.expect("a defined value");
            let got = cell.best_value.expect("a best value");
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{objective} cell {}: {got} vs maximize_goal {want}",
                cell.k
            );
            let t = cell.theta_at_best_deg.unwrap();
            assert!(
                (t - r.gait.theta_max.to_degrees()).abs() <= 1e-9,
                "cell {}",
                cell.k
            );
        }
    }
}

#[test]
fn hydro_envelope_cell_is_not_beaten_by_a_dense_scan() {
    let study = hydro_study(Objective::Thrust);
    let env = whole(&study);
    let model = study.model().unwrap();
    let mut goal = study.goal(&model).unwrap();
    let mut ws = Workspace::uniform(&study.skel, 100, EvalOptions::default()).unwrap();
    let c = &env.config;
    for cell in [&env.cells[1], &env.cells[4]] {
        let best = cell.best_value.unwrap();
        let top = cell.theta_max_deg.unwrap();
        let (mut scanned, mut feasible) = (f64::NEG_INFINITY, 0);
        // theta_max from 0 to the cell's largest feasible value and 1 deg
        // past it, in steps of 0.005 deg: every feasible point counts.
        let n = ((top + 1.0) / 0.005).ceil() as usize;
        for i in 0..=n {
            let t = i as f64 * 0.005;
            let gait = Gait::from_degrees(t, cell.x, cell.y, 0.3448 * t, 0.0);
            evaluate(&study.skel, &mut ws, &gait).unwrap();
            if model.worst_link(&ws).1 > 1.0 {
                continue;
            }
            feasible += 1;
            if let Some(v) = goal.value(&ws, &gait).unwrap() {
                scanned = scanned.max(v);
            }
        }
        assert!(feasible > 10, "cell {}: {feasible} feasible points", cell.k);
        assert!(
            scanned <= best * (1.0 + 1e-3),
            "cell {} ({} = {}, {} = {}): scan {scanned} N beats the cell's {best} N",
            cell.k,
            c.x.param.name(),
            cell.x,
            c.y.param.name(),
            cell.y
        );
        // And the cell's best is a value the scan nearly reaches.
        assert!(scanned >= best * (1.0 - 1e-2), "cell {}", cell.k);
    }
}

#[test]
fn hydro_envelope_file_round_trips_and_queries_answer_in_its_objective() {
    let study = hydro_study(Objective::Thrust);
    let env = whole(&study);
    let text = env.to_json().unwrap();
    assert!(text.contains("\"objective\": \"thrust\""), "{text}");
    let back = Envelope::parse(&text, Path::new("envelope.json")).unwrap();
    assert_eq!(back, env);
    // At a grid node the query gives the cell's best thrust, in N.
    let cell = &env.cells[4];
    let ans = env.forward(cell.x, cell.y, None).unwrap();
    assert_eq!(ans.objective, Some(Objective::Thrust));
    assert_eq!(ans.best_value, Some(cell.best_value));
    assert_eq!(ans.best_unit.as_deref(), Some("N"));
    let v = ans.to_json_value();
    assert_eq!(v["best_value"].as_f64(), cell.best_value);
    assert!(ans.human().contains("best thrust:"), "{}", ans.human());
    // A demand of thrust: just under the cell's best is met, just over not.
    let b = cell.best_value.unwrap();
    let under = env.forward(cell.x, cell.y, Some(Demand::Value(0.999 * b)));
    assert_eq!(under.unwrap().feasible, Some(true));
    let over = env
        .forward(cell.x, cell.y, Some(Demand::Value(1.001 * b)))
        .unwrap();
    assert_eq!(over.feasible, Some(false));
    assert_eq!(over.margin_unit.as_deref(), Some("N"));
    let inv = env.inverse(Demand::Value(b)).unwrap();
    assert_eq!(inv.demand, "thrust_n");
    let reaching = env
        .cells
        .iter()
        .filter(|c| c.best_value.is_some_and(|v| v >= b))
        .count();
    assert_eq!(inv.cells_reaching, reaching);
    // A hydro cell value in an amplitude envelope is refused.
    let mut amp = back.clone();
    amp.config.objective = Objective::Amplitude;
    amp.config.flow = None;
    amp.fingerprint = amp.config.fingerprint();
    let err = Envelope::parse(&amp.to_json().unwrap(), Path::new("e.json")).unwrap_err();
    assert!(err.to_string().contains("best_value"), "{err}");
}

#[test]
fn default_envelope_is_byte_identical_to_one_written_before_objectives() {
    // tests/data/envelope_v1 was written by the build before `--objective`
    // existed, with these arguments (paths relative to the repository).
    let args = |out: &str, extra: &[&str]| {
        let mut a: Vec<String> = [
            "envelope",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--regions",
            "data/regions/cownose.toml",
            "--x",
            "nc:0:1:3",
            "--y",
            "ns:0:1:2",
            "--fix",
            "delta=0.5",
            "--out",
            out,
        ]
        .map(String::from)
        .to_vec();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let old = shipped("tests/data/envelope_v1");
    let dir = crate::common::first_wave_cownose("env-default-unchanged");
    for (name, extra) in [
        ("default", &[][..]),
        ("explicit", &["--objective", "amplitude"]),
    ] {
        let out = dir.join(name).display().to_string();
        let a = args(&out, extra);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let (code, _, err) = raygait(&a, Some(&dir));
        assert_eq!(code, 0, "{err}");
        for f in ["envelope.json", "envelope.csv"] {
            let (new, was) = (
                std::fs::read(Path::new(&out).join(f)).unwrap(),
                std::fs::read(old.join(f)).unwrap(),
            );
            assert!(
                new == was,
                "{name}: {f} differs from the one before objectives"
            );
        }
    }
    // The old file reads as an amplitude envelope.
    let env = Envelope::read(&old.join("envelope.json")).unwrap();
    assert_eq!(env.config.objective, Objective::Amplitude);
    assert_eq!(env.config.flow, None);
    let (code, out, err) = raygait(
        &[
            "envelope",
            "query",
            &old.join("envelope.json").display().to_string(),
            "--nc",
            "0.5",
            "--ns",
            "0",
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        v.get("objective").is_none() && v.get("best_value").is_none(),
        "{out}"
    );
    assert_eq!(v["amplitude_mm"].as_f64(), env.cells[1].max_amplitude_mm);
}

#[test]
fn envelope_objective_cli_writes_its_objective_and_refuses_a_missing_flow() {
    let dir = temp_dir("env-objective-cli");
    let out = dir.join("thrust").display().to_string();
    let (sk, rg) = (
        shipped("data/skeletons/cownose.csv").display().to_string(),
        shipped("data/regions/cownose.toml").display().to_string(),
    );
    let base = [
        "envelope",
        "--skeleton",
        &sk,
        "--regions",
        &rg,
        "--x",
        "nc:0:0.6:2",
        "--y",
        "ns:0:0.5:2",
        "--delta-ratio",
        "0.3448",
        "--objective",
        "thrust",
    ];
    let mut a = base.to_vec();
    a.extend(["--out", &out]);
    let (code, _, err) = raygait(&a, None);
    assert_eq!(code, 1, "no flow must be refused");
    assert!(err.contains("speed") && err.contains("frequency"), "{err}");
    a.extend(["--speed", "0.688", "--frequency", "1.41"]);
    let (code, stdout, err) = raygait(&a, None);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("best thrust") && stdout.contains(" N at "),
        "{stdout}"
    );
    let env = Envelope::read(&Path::new(&out).join("envelope.json")).unwrap();
    assert_eq!(env.config.objective, Objective::Thrust);
    assert!(env.cells.iter().all(|c| c.best_value.is_some()));
    let csv = std::fs::read_to_string(Path::new(&out).join("envelope.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",status,thrust_n,theta_at_best_deg"),
        "{csv}"
    );
    let svg = std::fs::read_to_string(Path::new(&out).join("envelope.svg")).unwrap();
    assert!(svg.contains("mean thrust (N)") && svg.contains("Largest mean thrust"));
}
