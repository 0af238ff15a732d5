//! The `simulate`, `skeleton synth` and `run` commands and their contracts.

use crate::common::{raygait, shipped, temp_dir};

#[test]
fn simulate_json_carries_the_contract_keys() {
    let sk = shipped("data/skeletons/cownose.csv");
    let dir = temp_dir("simjson");
    let links = dir.join("links.csv");
    let pos = dir.join("pos.csv");
    let (code, out, err) = raygait(
        &[
            "simulate",
            "--skeleton",
            sk.to_str().unwrap(),
            "--theta-max",
            "1.45",
            "--nc",
            "0.2",
            "--ns",
            "0.2",
            "--delta",
            "0.5",
            "--steps",
            "20",
            "--json",
            "--links-csv",
            links.to_str().unwrap(),
            "--positions-csv",
            pos.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
    let skel = crate::common::skeleton("cownose");
    assert_eq!(v["radials"], skel.radials());
    assert_eq!(v["max_segments"], skel.max_segments());
    assert!(v["links"].as_u64().expect("links") > 300);
    let peak = v["peak_strain"].as_f64().expect("peak_strain");
    assert!(peak > 0.0 && peak < 1.0);
    assert!(v["margin_amplitude_mm"].as_f64().expect("amplitude") > 0.0);
    let ratio = v["up_down_ratio"].as_f64().expect("ratio");
    assert!(
        ratio > 1.5 && ratio < 2.5,
        "about 2:1 for the cownose inputs: {ratio}"
    );
    let links = std::fs::read_to_string(links).expect("links csv");
    let mut lines = links.lines();
    assert_eq!(
        lines.next(),
        Some("radial,joint,peak_strain,rest_length_mm,area_mm2")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().expect("number")).collect())
        .collect();
    assert_eq!(rows.len() as u64, v["links"].as_u64().unwrap());
    let max = rows.iter().map(|r| r[2]).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(max, peak, "the CSV peak is the JSON peak");
    let pos = std::fs::read_to_string(pos).expect("positions csv");
    assert!(pos.starts_with("step,radial,joint,x,y,z\n"));
    assert!(pos.lines().nth(1).expect("row").starts_with("0,1,0,"));
}

#[test]
fn simulate_refuses_a_bad_skeleton_with_exit_1_and_names_it() {
    let bad = shipped("tests/data/bad/joint_gap.csv");
    let (code, _, err) = raygait(
        &[
            "simulate",
            "--skeleton",
            bad.to_str().unwrap(),
            "--theta-max",
            "1",
            "--nc",
            "0",
            "--ns",
            "0",
            "--delta",
            "0",
        ],
        None,
    );
    assert_eq!(code, 1);
    assert!(
        err.contains("joint_gap.csv:3:") && err.contains("joint 1 is missing"),
        "{err}"
    );
}

#[test]
fn usage_errors_exit_2() {
    let (code, _, _) = raygait(&["simulate", "--theta-max", "x"], None);
    assert_eq!(code, 2);
}

#[test]
fn skeleton_synth_regenerates_the_legacy_files_byte_for_byte() {
    let dir = temp_dir("synth");
    for name in ["cownose", "atlantic"] {
        let rel = format!("data/skeletons/legacy_{name}.csv");
        let (code, _, err) = raygait(
            &["skeleton", "synth", "--preset", name, "--out-file", &rel],
            Some(&dir),
        );
        assert_eq!(code, 0, "{err}");
        let made = std::fs::read(dir.join(&rel)).expect("written");
        let shipped = std::fs::read(shipped(&rel)).expect("shipped");
        assert!(
            made == shipped,
            "{rel} differs from what the generator makes"
        );
        assert!(String::from_utf8_lossy(&made).starts_with("# SYNTHETIC skeleton"));
    }
}

#[test]
fn run_writes_the_summary_of_a_problem() {
    let dir = temp_dir("run");
    let problem = dir.join("p.toml");
    let sk = shipped("data/skeletons/atlantic.csv");
    std::fs::write(
        &problem,
        format!(
            "kind = \"simulate\"\nskeleton = {:?}\noutput_dir = \"out\"\nsteps = 50\n[gait]\ntheta_max_deg = 2.2\nnc = 1.2\nns = 0.0\ndelta_deg = 2.0\n",
            sk.to_str().unwrap()
        ),
    )
    .expect("write problem");
    let (code, out, err) = raygait(&["run", problem.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("peak strain"), "{out}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["samples"], 50);
    assert!(dir.join("out/links.csv").is_file());
}

#[test]
fn run_refuses_unknown_keys_and_missing_files() {
    let dir = temp_dir("runbad");
    let p = dir.join("unknown.toml");
    std::fs::write(&p, "kind = \"simulate\"\nskeleton = \"a.csv\"\ncolour = 3\n[gait]\ntheta_max_deg = 1\nnc = 0\nns = 0\ndelta_deg = 0\n").unwrap();
    let (code, _, err) = raygait(&["run", p.to_str().unwrap()], None);
    assert_eq!(code, 1);
    assert!(err.contains("unknown key `colour`"), "{err}");
    let p = dir.join("missing.toml");
    std::fs::write(&p, "kind = \"simulate\"\nskeleton = \"nowhere.csv\"\n[gait]\ntheta_max_deg = 1\nnc = 0\nns = 0\ndelta_deg = 0\n").unwrap();
    let (code, _, err) = raygait(&["run", p.to_str().unwrap()], None);
    assert_eq!(code, 1);
    assert!(
        err.contains("nowhere.csv") && err.contains("`skeleton` points to"),
        "{err}"
    );
}
