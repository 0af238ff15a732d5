//! Gait files that could be read two ways, or that carry more than a gait
//! (issue 29, items 5 and 6): every reader of a gait file (`maxamp`,
//! `envelope`, `simulate`) refuses the same files, a gait outside the
//! model's domain included, and `maxamp --confidence` reads the covariance
//! in the order its `names` give, warning when the fit did not converge.

use crate::common::{raygait, temp_dir};
use serde_json::{json, Value};
use std::path::Path;

const SK: [&str; 4] = [
    "--skeleton",
    "data/skeletons/cownose.csv",
    "--regions",
    "data/regions/cownose.toml",
];

/// The command lines that read gait file `g`, writing into `out`.
fn readers(g: &str, out: &str) -> Vec<Vec<String>> {
    let lines: [&[&str]; 3] = [
        &["maxamp", "--gait", g, "--steps", "20"],
        &[
            "envelope",
            "--gait",
            g,
            "--x",
            "nc:0:1:2",
            "--y",
            "ns:0:1:2",
            "--steps",
            "20",
            "--threads",
            "1",
            "--out",
            out,
        ],
        &["simulate", "--gait", g, "--steps", "20"],
    ];
    lines
        .iter()
        .map(|l| {
            let mut v: Vec<String> = l.iter().map(|s| s.to_string()).collect();
            v.splice(1..1, SK.iter().map(|s| s.to_string()));
            v
        })
        .collect()
}

fn run(args: &[String]) -> (i32, String, String) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    raygait(&args, None)
}

#[test]
fn every_reader_refuses_a_gait_file_that_reads_two_ways_or_leaves_the_model() {
    let dir = temp_dir("gait-files-ambiguous");
    let cases = [
        (
            "spellings",
            r#"{"theta_max_deg": 1.45, "theta_max": 2, "nc": 0.2, "ns": 0.2, "delta_deg": 0.5}"#,
            "both `theta_max_deg` and `theta_max`",
        ),
        (
            "twice",
            r#"{"theta_max_deg": 1.45, "nc": 0.2, "nc": 0.7, "ns": 0.2, "delta_deg": 0.5}"#,
            "key `nc` is given twice",
        ),
        (
            "mixed",
            r#"{"theta_max_deg": 1.45, "nc": 0.2, "ns": 0.2, "delta_deg": 0.5, "gait": {"theta_max_deg": 2, "nc": 0, "ns": 0, "delta_deg": 0}}"#,
            "top level and under `gait`",
        ),
        (
            "huge",
            r#"{"theta_max_deg": 1e308, "nc": 0.2, "ns": 0.2, "delta_deg": 0.5}"#,
            "gait key `theta_max` is 1e308 deg",
        ),
        (
            "huge_delta",
            "theta_max = 1.45\nnc = 0.2\nns = 0.2\ndelta = -91\n",
            "gait key `delta` is -91 deg",
        ),
    ];
    for (name, text, says) in cases {
        let g = dir.join(format!("{name}.gait"));
        std::fs::write(&g, text).expect("write");
        let out = dir.join(format!("{name}-out"));
        for args in readers(&g.display().to_string(), &out.display().to_string()) {
            let (code, stdout, err) = run(&args);
            let line = args.join(" ");
            assert_eq!(code, 1, "{line}: refused\n{stdout}{err}");
            assert!(
                err.contains(&g.display().to_string()) && err.contains(says),
                "{line}: names the file and `{says}`:\n{err}"
            );
            assert!(stdout.is_empty(), "{line}: no answer: {stdout}");
        }
        assert!(!out.exists(), "{name}: a refused envelope writes nothing");
    }
}

/// A gait file of the cownose Table 1 gait with the covariance `matrix`
/// (file units) under `names`, and the fit's `status`.
fn gait_file(dir: &Path, name: &str, names: &[&str], matrix: &[[f64; 5]], status: &str) -> String {
    let g = dir.join(name);
    let text = json!({
        "theta_max_deg": 1.45, "nc": 0.2, "ns": 0.2, "delta_deg": 0.5, "phase": 0.0,
        "status": status,
        "gait_covariance": {"names": names, "matrix": matrix},
    });
    std::fs::write(&g, text.to_string()).expect("write");
    g.display().to_string()
}

fn confidence(g: &str) -> (i32, Option<f64>, String) {
    let mut args: Vec<&str> = vec!["maxamp"];
    args.extend(SK);
    args.extend([
        "--gait",
        g,
        "--confidence",
        "0.9",
        "--steps",
        "20",
        "--json",
    ]);
    let (code, out, err) = raygait(&args, None);
    let amp = serde_json::from_str::<Value>(&out)
        .ok()
        .and_then(|v| v["amplitude_mm"].as_f64());
    (code, amp, err)
}

const NAMES: [&str; 5] = ["theta_max_deg", "nc", "ns", "delta_deg", "phase"];

/// theta_max SD 0.3 deg, nc SD 0.01: the two differ by a factor 30, so
/// reading one for the other moves the answer.
fn diagonal() -> [[f64; 5]; 5] {
    let mut m = [[0.0; 5]; 5];
    m[0][0] = 0.09;
    m[1][1] = 1e-4;
    m
}

#[test]
fn confidence_reads_the_covariance_in_the_order_of_its_names() {
    let dir = temp_dir("gait-files-names");
    let m = diagonal();
    let (code, canonical, err) = confidence(&gait_file(&dir, "a.json", &NAMES, &m, "converged"));
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "a converged fit: {err}");
    let canonical = canonical.expect("an amplitude");
    // The same covariance with theta_max and nc swapped in names, rows and
    // columns is the same input: the same answer, to the bit.
    let mut p = [[0.0; 5]; 5];
    let swap = [1, 0, 2, 3, 4];
    for a in 0..5 {
        for b in 0..5 {
            p[a][b] = m[swap[a]][swap[b]];
        }
    }
    let names = ["nc", "theta_max", "ns", "delta", "phase"];
    let (_, permuted, err) = confidence(&gait_file(&dir, "b.json", &names, &p, "converged"));
    assert_eq!(permuted, Some(canonical), "{err}");
    // The names swapped over the same matrix: another covariance (theta_max
    // SD 0.01 deg, nc SD 0.3), so another answer, by far more than the
    // search's tolerance.
    let (_, swapped, err) = confidence(&gait_file(&dir, "c.json", &names, &m, "converged"));
    let swapped = swapped.unwrap_or_else(|| panic!("{err}"));
    assert!(
        (swapped - canonical).abs() > 1.0,
        "{swapped} vs {canonical}"
    );
    for bad in [
        &NAMES[..4],
        &["theta_max_deg", "nc", "nc", "delta_deg", "phase"],
    ] {
        let (code, amp, err) = confidence(&gait_file(&dir, "d.json", bad, &m, "converged"));
        assert_eq!((code, amp), (1, None), "{bad:?}: {err}");
        assert!(
            err.contains("gait_covariance") && err.contains("`names`"),
            "{err}"
        );
    }
}

#[test]
fn confidence_warns_of_a_fit_that_did_not_converge() {
    let dir = temp_dir("gait-files-status");
    let g = gait_file(&dir, "failed.json", &NAMES, &diagonal(), "failed");
    let (code, amp, err) = confidence(&g);
    assert_eq!(code, 0, "{err}");
    assert!(amp.is_some());
    assert!(
        err.contains("warning") && err.contains(&g) && err.contains("status is `failed`"),
        "{err}"
    );
}

#[test]
fn a_covariance_wider_than_the_model_is_blamed_on_the_covariance() {
    let dir = temp_dir("gait-files-wide");
    let mut m = [[0.0; 5]; 5];
    m[0][0] = 1e300;
    let (code, _, err) = confidence(&gait_file(&dir, "wide.json", &NAMES, &m, "converged"));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("standard deviation of theta_max") && !err.contains("per-joint angles"),
        "{err}"
    );
}
