//! The property of `cli_props` for the values files give (issue 29):
//! every numeric key of a gait file, read by every command that reads one,
//! and every numeric key of the shipped problem files, given each hostile
//! value of [`HOSTILE`], never panics or aborts, never prints NaN or inf,
//! and exits 0 only with well-formed output (one JSON value under
//! `--json`). A run is bounded by the inputs' documented limits; the
//! [`HANG`] net only turns a hang into a failure.
//!
//! The default tests try NaN and two more values per key, rotating through
//! the rest; the whole matrix is behind `#[ignore]`:
//! `cargo test --release --test it robust::file_props -- --ignored`.

use super::cli_props::{non_finite_word, run_all, run_or_hang, HANG, HOSTILE};
use crate::common::{fresh_sandbox, raygait_in, root, temp_dir};
use std::path::{Path, PathBuf};

/// A hostile value as TOML writes it (TOML spells NaN and inf in lower
/// case; u64::MAX is past TOML's integers, a refusal to test as well).
fn toml_value(v: &str) -> String {
    match v {
        "NaN" => "nan".into(),
        other => other.into(),
    }
}

/// The value sets of the default test (NaN, and two more rotating) or of
/// the whole matrix.
fn values(n: usize, all: bool) -> Vec<&'static str> {
    if all {
        return HOSTILE.to_vec();
    }
    let rest = &HOSTILE[1..];
    vec![
        HOSTILE[0],
        rest[(2 * n) % rest.len()],
        rest[(2 * n + 1) % rest.len()],
    ]
}

/// One run: its command line and the file's text (`{file}`: the written
/// file; `{out}`, in both: a fresh output folder).
struct Case {
    label: String,
    args: Vec<String>,
    text: String,
    json: bool,
}

/// Runs `case` in a fresh sandbox; returns what is wrong, if anything.
fn check(case: &Case, dir: &Path, n: usize) -> Option<String> {
    let own = dir.join(format!("case{n}"));
    std::fs::create_dir_all(&own).expect("dir");
    let file = own.join("input.toml");
    let out = own.join("out");
    let text = case.text.replace("{out}", &out.display().to_string());
    std::fs::write(&file, text).expect("write");
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| {
            a.replace("{file}", &file.display().to_string())
                .replace("{out}", &out.display().to_string())
        })
        .collect();
    let cwd = fresh_sandbox();
    let run = run_or_hang(raygait_in(&cwd).args(&args));
    let _ = std::fs::remove_dir_all(&cwd);
    let _ = std::fs::remove_dir_all(&own);
    let line = format!("{} ({})", args.join(" "), case.label);
    let Some(run) = run else {
        return Some(format!("{line}: still running after {HANG:?}"));
    };
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    let code = run.status.code().unwrap_or(-1);
    let say = |what: &str| Some(format!("{line}: {what} (exit {code})\n{stderr}"));
    if !(0..=3).contains(&code) || stderr.contains("panicked") {
        return say("a panic, abort or signal");
    }
    if code != 0 {
        return None;
    }
    if let Some(w) = non_finite_word(&stdout) {
        return say(&format!("`{w}` in the output:\n{stdout}"));
    }
    if case.json && serde_json::from_str::<serde_json::Value>(&stdout).is_err() {
        return say(&format!("not one JSON value:\n{stdout}"));
    }
    None
}

const GAIT_KEYS: [(&str, &str); 5] = [
    ("theta_max_deg", "1.45"),
    ("nc", "0.2"),
    ("ns", "0.2"),
    ("delta_deg", "0.5"),
    ("phase", "0"),
];

/// The commands that read a gait file, on the shipped cownose data.
fn gait_readers() -> Vec<(Vec<String>, bool)> {
    let sk = |v: &[&str]| {
        let mut a: Vec<String> = v.iter().map(|s| s.to_string()).collect();
        let data = |p: &str| root().join(p).display().to_string();
        a.splice(
            1..1,
            [
                "--skeleton".into(),
                data("data/skeletons/cownose.csv"),
                "--regions".into(),
                data("data/regions/cownose.toml"),
            ],
        );
        a
    };
    vec![
        (
            sk(&["simulate", "--gait", "{file}", "--steps", "20", "--json"]),
            true,
        ),
        (
            sk(&["maxamp", "--gait", "{file}", "--steps", "20", "--json"]),
            true,
        ),
        (
            sk(&[
                "hydro",
                "--gait",
                "{file}",
                "--steps",
                "20",
                "--speed",
                "0.5",
                "--frequency",
                "1",
                "--json",
            ]),
            true,
        ),
        (
            sk(&[
                "envelope",
                "--gait",
                "{file}",
                "--x",
                "nc:0:1:2",
                "--y",
                "ns:0:1:2",
                "--steps",
                "20",
                "--threads",
                "1",
                "--out",
                "{out}",
            ]),
            false,
        ),
    ]
}

fn gait_cases(all: bool) -> Vec<Case> {
    let mut out = Vec::new();
    for (n, (key, _)) in GAIT_KEYS.iter().enumerate() {
        for value in values(n, all) {
            let text: String = GAIT_KEYS
                .iter()
                .map(|(k, v)| {
                    let v = if k == key {
                        toml_value(value)
                    } else {
                        v.to_string()
                    };
                    format!("{k} = {v}\n")
                })
                .collect();
            for (args, json) in gait_readers() {
                out.push(Case {
                    label: format!("gait file {key} = {value}"),
                    args,
                    text: text.clone(),
                    json,
                });
            }
        }
    }
    out
}

/// The shipped problems that run in seconds, each with `steps = 20` added
/// where the file does not set it.
const PROBLEMS: [&str; 3] = ["cownose.toml", "maxamp_cownose.toml", "hydro_cownose.toml"];

/// The shipped problem `name` as a table, its paths made absolute and its
/// output folder `{out}`.
fn problem(name: &str) -> toml::Table {
    let dir = root().join("problems");
    let text = std::fs::read_to_string(dir.join(name)).expect("problem");
    let mut t: toml::Table = text.parse().expect("toml");
    for key in ["skeleton", "regions"] {
        if let Some(toml::Value::String(p)) = t.get(key) {
            let abs: PathBuf = dir.join(p);
            t.insert(key.into(), abs.display().to_string().into());
        }
    }
    t.insert("output_dir".into(), "{out}".into());
    t.entry("steps").or_insert(20.into());
    t
}

/// Every numeric leaf of `t` (top level and one table down), as its path.
fn numeric_keys(t: &toml::Table) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (k, v) in t {
        match v {
            toml::Value::Integer(_) | toml::Value::Float(_) => out.push(vec![k.clone()]),
            toml::Value::Table(inner) => out.extend(
                inner
                    .iter()
                    .filter(|(_, v)| v.is_integer() || v.is_float())
                    .map(|(ik, _)| vec![k.clone(), ik.clone()]),
            ),
            _ => {}
        }
    }
    out
}

/// `t` as TOML text with the leaf at `path` replaced by `value` written
/// as TOML spells it.
fn with_value(t: &toml::Table, path: &[String], value: &str) -> String {
    let mut t = t.clone();
    let marker = "@@HOSTILE@@";
    let mut at = &mut t;
    for p in &path[..path.len() - 1] {
        at = at
            .get_mut(p)
            .and_then(toml::Value::as_table_mut)
            .expect("table");
    }
    at.insert(path[path.len() - 1].clone(), marker.into());
    toml::to_string(&t)
        .expect("toml")
        .replace(&format!("\"{marker}\""), &toml_value(value))
}

fn problem_cases(all: bool) -> Vec<Case> {
    let mut out = Vec::new();
    for name in PROBLEMS {
        let t = problem(name);
        let keys = numeric_keys(&t);
        assert!(!keys.is_empty(), "{name}: numeric keys found");
        for path in keys {
            for value in values(out.len(), all) {
                out.push(Case {
                    label: format!("{name}: {} = {value}", path.join(".")),
                    args: vec!["run".into(), "{file}".into()],
                    text: with_value(&t, &path, value),
                    json: false,
                });
            }
        }
    }
    out
}

#[test]
fn every_gait_file_key_survives_a_sample_of_hostile_values() {
    run_all(&gait_cases(false), &temp_dir("file-props-gait"), check);
}

#[test]
fn every_numeric_key_of_the_quick_shipped_problems_survives_a_sample_of_hostile_values() {
    let cases = problem_cases(false);
    assert!(cases.len() >= 20, "{} cases: keys found", cases.len());
    run_all(&cases, &temp_dir("file-props-problem"), check);
}

#[test]
#[ignore = "the whole matrix, a few minutes: cargo test --release --test it robust::file_props -- --ignored"]
fn every_file_key_survives_every_hostile_value() {
    let dir = temp_dir("file-props-all");
    run_all(&gait_cases(true), &dir, check);
    run_all(&problem_cases(true), &dir, check);
}
