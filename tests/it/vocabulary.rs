//! One vocabulary across commands: real defaults in every `--help`,
//! normalised paths, messages on stderr, and the gait hand-off (`--gait
//! FILE`) from a fit to the next command.

use crate::common::{raygait, shipped, temp_dir};
use serde_json::Value;

/// Every command path, found from the `Commands:` lists of the helps.
fn command_paths() -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut todo = vec![Vec::<String>::new()];
    while let Some(path) = todo.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let (code, help, err) = raygait(&args, None);
        assert_eq!(code, 0, "{path:?}: {err}");
        let mut in_commands = false;
        for line in help.lines() {
            if line == "Commands:" {
                in_commands = true;
            } else if in_commands && line.starts_with("  ") {
                let name = line.split_whitespace().next().expect("a name");
                if name != "help" {
                    let mut sub = path.clone();
                    sub.push(name.to_string());
                    todo.push(sub);
                }
            } else {
                in_commands = false;
            }
        }
        out.push(path);
    }
    out
}

/// The option blocks of a long help: each starts at a line `  -x, --name`
/// or `      --name`.
fn option_blocks(help: &str) -> Vec<String> {
    let mut blocks: Vec<String> = Vec::new();
    for line in help.lines() {
        let t = line.trim_start();
        let indent = line.len() - t.len();
        if (2..=6).contains(&indent) && t.starts_with('-') {
            blocks.push(String::new());
        }
        if let Some(b) = blocks.last_mut() {
            b.push_str(line);
            b.push('\n');
        }
    }
    blocks
}

#[test]
fn every_help_shows_real_defaults() {
    let paths = command_paths();
    assert!(paths.len() >= 20, "found only {paths:?}");
    for path in paths {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let (_, help, _) = raygait(&args, None);
        for block in option_blocks(&help) {
            let name = block.split_whitespace().next().unwrap_or("");
            assert!(
                !block.contains("[default: ]") && !block.contains("[default: \"\"]"),
                "raygait {} {name}: an empty default:\n{block}",
                path.join(" ")
            );
            let prose = block
                .split("[default:")
                .next()
                .unwrap_or("")
                .to_lowercase()
                .contains("default");
            assert!(
                !(prose && block.contains("[default:")),
                "raygait {} {name}: a prose default beside clap's:\n{block}",
                path.join(" ")
            );
        }
    }
}

#[test]
fn run_prints_paths_normalised_and_messages_on_stderr() {
    let dir = temp_dir("run-paths");
    std::fs::create_dir_all(dir.join("problems/paper")).expect("dir");
    let problem = format!(
        "kind = \"maxamp\"\nskeleton = {:?}\nregions = {:?}\noutput_dir = \"../../out/m\"\n\
         delta_ratio = 0.3448\n[fix]\nnc = 0.2\nns = 0.2\n",
        shipped("data/skeletons/cownose.csv").display().to_string(),
        shipped("data/regions/cownose.toml").display().to_string(),
    );
    std::fs::write(dir.join("problems/paper/m.toml"), problem).expect("write");
    let (code, out, err) = raygait(&["run", "problems/paper/m.toml"], Some(&dir));
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("out/m/maxamp.json").is_file());
    assert!(err.lines().any(|l| l == "wrote out/m"), "{err}");
    assert!(!out.contains("wrote") && !out.contains(".."), "{out}");
    assert!(!err.contains(".."), "{err}");
    assert!(out.contains("amplitude"), "results on stdout: {out}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `raygait fit --json` of the shipped cownose track under its limits,
/// written to `dir/fit.json`: the gait keys at its top level.
fn fitted(dir: &std::path::Path) -> Value {
    let (code, out, err) = raygait(
        &[
            "fit",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--track",
            "data/tracks/cownose.csv",
            "--regions",
            "data/regions/cownose.toml",
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    std::fs::write(dir.join("fit.json"), &out).expect("write");
    serde_json::from_str(&out).expect("json")
}

/// The gait flags of a fit's gait, each number printed so it reads back
/// exactly.
fn gait_flags(g: &Value) -> Vec<String> {
    let n = |k: &str| {
        g[k].as_f64()
            .unwrap_or_else(|| panic!("{k} in {g}"))
            .to_string()
    };
    vec![
        "--theta-max".into(),
        n("theta_max_deg"),
        "--nc".into(),
        n("nc"),
        "--ns".into(),
        n("ns"),
        "--delta".into(),
        n("delta_deg"),
        "--phase".into(),
        n("phase"),
    ]
}

fn run_with(args: &[&str], more: &[String]) -> (String, String) {
    let mut all: Vec<&str> = args.to_vec();
    all.extend(more.iter().map(String::as_str));
    let (code, out, err) = raygait(&all, None);
    assert_eq!(code, 0, "{all:?}: {err}");
    (out, err)
}

#[test]
fn a_fitted_gait_hands_off_to_simulate_maxamp_and_sensitivity() {
    let dir = temp_dir("gait-handoff");
    let g = fitted(&dir);
    let file = dir.join("fit.json").display().to_string();
    let by_file = vec!["--gait".to_string(), file.clone()];
    let flags = gait_flags(&g);
    let sk = ["--skeleton", "data/skeletons/cownose.csv"];

    let sim = [
        "simulate",
        sk[0],
        sk[1],
        "--regions",
        "data/regions/cownose.toml",
        "--json",
    ];
    // The same gait either way; only the file carries the fit's
    // covariance, which feasible_probability then samples (issue 16).
    let json = |out: String| -> serde_json::Value {
        let mut v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
        let f = v
            .as_object_mut()
            .expect("an object")
            .remove("feasibility")
            .expect("feasibility with --regions");
        // The verdict line's keys restate `feasibility`'s numbers.
        for key in [
            "verdict_line",
            "feasible_probability",
            "fails_first_region",
            "fails_first_probability",
        ] {
            v.as_object_mut()
                .expect("an object")
                .remove(key)
                .expect(key);
        }
        v["feasibility_method"] = f["method"].clone();
        v
    };
    let (mut a, mut b) = (
        json(run_with(&sim, &by_file).0),
        json(run_with(&sim, &flags).0),
    );
    assert_eq!(a["feasibility_method"], "sobol-rqmc");
    assert_eq!(b["feasibility_method"], "exact");
    a["feasibility_method"] = serde_json::Value::Null;
    b["feasibility_method"] = serde_json::Value::Null;
    assert_eq!(a, b);

    let local = [
        "sensitivity",
        "local",
        sk[0],
        sk[1],
        "--steps",
        "24",
        "--json",
    ];
    assert_eq!(run_with(&local, &by_file).0, run_with(&local, &flags).0);

    let maxamp = [
        "maxamp",
        sk[0],
        sk[1],
        "--regions",
        "data/regions/cownose.toml",
        "--json",
    ];
    let (with_gait, _) = run_with(&maxamp, &by_file);
    let n = |k: &str| g[k].as_f64().expect("number");
    let by_hand = vec![
        "--fix".to_string(),
        format!("nc={},ns={},phase={}", n("nc"), n("ns"), n("phase")),
        "--delta-ratio".to_string(),
        (n("delta_deg") / n("theta_max_deg")).to_string(),
    ];
    let (plain, _) = run_with(&maxamp, &by_hand);
    let with_gait: Value = serde_json::from_str(&with_gait).expect("json");
    let plain: Value = serde_json::from_str(&plain).expect("json");
    for (k, v) in plain.as_object().expect("object") {
        assert_eq!(&with_gait[k], v, "maxamp --gait differs in `{k}`");
    }
    let largest = plain["amplitude_mm"].as_f64().expect("amplitude");
    let given = with_gait["given_amplitude_mm"].as_f64().expect("given");
    let percent = with_gait["headroom_percent"].as_f64().expect("percent");
    let mm = with_gait["headroom_mm"].as_f64().expect("mm");
    assert!((mm - (largest - given)).abs() < 1e-9, "{with_gait}");
    assert!((percent - 100.0 * (largest / given - 1.0)).abs() < 1e-9);
    // The given amplitude, independently: the peak-to-peak z of the tip (the
    // margin joint of the radial the human report names) in the positions
    // that simulate records for the same gait.
    let (human, _) = run_with(&maxamp[..maxamp.len() - 1], &by_file);
    assert!(human.contains("headroom over the given gait"), "{human}");
    let radial: usize = human
        .split("margin joint of radial ")
        .nth(1)
        .and_then(|t| t.split(')').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no tip radial in {human}"));
    let csv = dir.join("positions.csv").display().to_string();
    let sim_csv = ["simulate", sk[0], sk[1], "--positions-csv", &csv];
    run_with(&sim_csv, &by_file);
    let rows: Vec<[f64; 6]> = std::fs::read_to_string(&csv)
        .expect("positions")
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            [v[0], v[1], v[2], v[3], v[4], v[5]]
        })
        .filter(|r| r[1] as usize == radial)
        .collect();
    let tip = rows.iter().map(|r| r[2] as usize).max().expect("joints");
    let z: Vec<f64> = rows
        .iter()
        .filter(|r| r[2] as usize == tip)
        .map(|r| r[5])
        .collect();
    let zmax = z.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let zmin = z.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        (given - (zmax - zmin)).abs() < 1e-3,
        "given amplitude {given} against {} from the positions",
        zmax - zmin
    );
    let theta_ratio = plain["theta_max_deg"].as_f64().expect("theta") / n("theta_max_deg");
    assert!(
        theta_ratio > 1.0,
        "theta_max grows with the headroom: {theta_ratio}"
    );
    assert!(percent > 0.0, "the fitted gait lies within its limits");
    assert_eq!(with_gait["binding_region"], plain["binding_region"]);
    assert!(with_gait["binding_region"].is_string(), "{with_gait}");
    assert_eq!(with_gait["given_gait"]["nc"], g["nc"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_gait_file_in_toml_with_either_spelling_reads_the_same() {
    let dir = temp_dir("gait-toml");
    let a = dir.join("a.toml");
    let b = dir.join("b.json");
    std::fs::write(
        &a,
        "[gait]\ntheta_max = 1.45\nnc = 0.2\nns = 0.2\ndelta = 0.5\n",
    )
    .expect("w");
    std::fs::write(
        &b,
        r#"{"theta_max_deg": 1.45, "nc": 0.2, "ns": 0.2, "delta_deg": 0.5, "phase": 0}"#,
    )
    .expect("w");
    let sim = [
        "simulate",
        "--skeleton",
        "data/skeletons/cownose.csv",
        "--json",
    ];
    let flags: Vec<String> = "--theta-max 1.45 --nc 0.2 --ns 0.2 --delta 0.5"
        .split(' ')
        .map(String::from)
        .collect();
    let want = run_with(&sim, &flags).0;
    for f in [&a, &b] {
        let got = run_with(&sim, &["--gait".into(), f.display().to_string()]).0;
        assert_eq!(got, want, "{}", f.display());
    }
    std::fs::write(
        &a,
        "theta_max_deg = 1.45\nnc = 0.2\nns = \"x\"\ndelta_deg = 0.5\n",
    )
    .expect("w");
    let (code, _, err) = raygait(
        &[&sim[..], &["--gait", a.to_str().expect("p")]].concat(),
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("a.toml") && err.contains("`ns`"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fix_and_bounds_take_the_json_spellings_as_equal_aliases() {
    let base = [
        "maxamp",
        "--skeleton",
        "data/skeletons/cownose.csv",
        "--regions",
        "data/regions/cownose.toml",
        "--json",
    ];
    let short = run_with(
        &base,
        &[
            "--fix".into(),
            "nc=0.2,ns=0.2,delta=0.3".into(),
            "--bounds".into(),
            "theta_max=0:5".into(),
        ],
    )
    .0;
    let long = run_with(
        &base,
        &[
            "--fix".into(),
            "nc=0.2,ns=0.2,delta_deg=0.3".into(),
            "--bounds".into(),
            "theta_max_deg=0:5".into(),
        ],
    )
    .0;
    assert_eq!(short, long);
    let (code, _, err) = raygait(
        &[&base[..], &["--fix", "delta=0.3,delta_deg=0.3"]].concat(),
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("given twice"), "{err}");
}

#[test]
fn envelope_with_a_gait_file_is_the_envelope_of_its_numbers() {
    let dir = temp_dir("gait-envelope");
    let g = fitted(&dir);
    let n = |k: &str| g[k].as_f64().expect("number");
    let sweep = |out: &str, more: &[String]| -> Vec<u8> {
        let mut args: Vec<String> = "envelope --skeleton data/skeletons/cownose.csv \
             --regions data/regions/cownose.toml --x nc:0.1:0.3:3 --y ns:0.1:0.3:3 --steps 24 --out"
            .split_whitespace()
            .map(String::from)
            .collect();
        args.push(dir.join(out).display().to_string());
        args.extend_from_slice(more);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = raygait(&args, None);
        assert_eq!(code, 0, "{err}");
        std::fs::read(dir.join(out).join("envelope.json")).expect("envelope.json")
    };
    let by_file = sweep(
        "a",
        &["--gait".into(), dir.join("fit.json").display().to_string()],
    );
    let by_hand = sweep(
        "b",
        &[
            "--fix".into(),
            format!("phase={}", n("phase")),
            "--delta-ratio".into(),
            (n("delta_deg") / n("theta_max_deg")).to_string(),
            "--contour-theta-max".into(),
            n("theta_max_deg").to_string(),
        ],
    );
    assert!(by_file == by_hand, "the two envelope.json files differ");
    let _ = std::fs::remove_dir_all(&dir);
}
