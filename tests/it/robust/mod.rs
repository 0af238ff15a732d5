//! Robustness: malformed problem files, and outputs that survive a kill;
//! outputs that never destroy what they replace (`outputs`); counts
//! bounded before anything is allocated (`limits`); messages a person can
//! act on (`messages`); envelope cells checked for meaning (`cells`).

mod bounds;
mod cells;
mod cli_props;
mod file_props;
mod fit_period;
mod folders;
mod gait_files;
mod inputs;
mod limits;
mod messages;
mod outputs;
mod plain;
mod verdicts;

use crate::common::{killed_at_byte, killed_by_the_size_limit, raygait_in, shipped, temp_dir};
use raygait::error::InputError;
use raygait::studies::problem::load_problem;
use std::path::Path;
use std::process::Stdio;

/// Runs raygait and asserts a clean refusal (exit 1, no panic, nothing on
/// stdout) whose message holds every one of `says`; returns the message.
fn refused(args: &[&str], says: &[&str]) -> String {
    let (code, out, err) = crate::common::raygait(args, None);
    assert_eq!((code, out.as_str()), (1, ""), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for s in says {
        assert!(err.contains(s), "{args:?}: `{s}` not in {err}");
    }
    err
}

fn problem_error(name: &str) -> (InputError, String) {
    let e = load_problem(&shipped(&format!("tests/data/bad/{name}")))
        .and_then(|lp| raygait::studies::problem::run_problem(&lp).map(|_| ()))
        .expect_err("refused");
    let msg = e.to_string();
    assert!(msg.contains(name), "names the file: {msg}");
    (e.input_error().cloned().expect("input error"), msg)
}

#[test]
fn problem_with_an_unknown_key_is_refused_naming_the_key_and_line() {
    let (e, msg) = problem_error("problem_unknown_key.toml");
    assert!(
        matches!(e, InputError::UnknownKey { ref key, .. } if key == "colour"),
        "{e:?}"
    );
    assert!(msg.contains("problem_unknown_key.toml:3:"), "{msg}");
}

#[test]
fn problem_pointing_to_a_missing_file_is_refused_naming_it() {
    let (e, _) = problem_error("problem_missing_file.toml");
    assert!(
        matches!(e, InputError::MissingFile { ref item, ref target, .. }
            if item == "skeleton" && target.ends_with("no_such_skeleton.csv")),
        "{e:?}"
    );
}

#[test]
fn problem_missing_a_key_names_the_key_in_its_field() {
    let dir = temp_dir("problem-missing-key");
    let p = dir.join("no_gait_nc.toml");
    std::fs::write(
        &p,
        "kind = \"simulate\"\nskeleton = \"x.csv\"\n\n[gait]\ntheta_max_deg = 1.45\nns = 0.2\ndelta_deg = 0.5\n",
    )
    .unwrap();
    let e = load_problem(&p).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::Toml { key: Some(k), reason })
            if k == "nc" && reason.contains("missing field `nc`")),
        "{e:?}"
    );
}

#[test]
fn problem_of_an_unknown_kind_is_refused() {
    let (e, _) = problem_error("problem_unknown_kind.toml");
    assert!(
        matches!(e, InputError::Toml { ref reason, .. } if reason.contains("teleport")),
        "{e:?}"
    );
}

/// Counts complete data rows of a positions CSV, or None if the file is
/// not a whole one (no header, or a torn last line).
fn whole_rows(text: &str) -> Option<usize> {
    if !text.starts_with("step,radial,joint,x,y,z\n") || !text.ends_with('\n') {
        return None;
    }
    let rows = text.lines().skip(1);
    let mut n = 0;
    for r in rows {
        if r.split(',').count() != 6 {
            return None;
        }
        n += 1;
    }
    Some(n)
}

#[test]
fn killing_a_run_mid_write_leaves_the_previous_result_intact() {
    let dir = temp_dir("kill");
    let out = dir.join("positions.csv");
    let sk = shipped("data/skeletons/cownose.csv");
    let args = |steps: &str, to: &Path| {
        vec![
            "simulate".to_string(),
            "--skeleton".into(),
            sk.display().to_string(),
            "--theta-max".into(),
            "1.45".into(),
            "--nc".into(),
            "0.2".into(),
            "--ns".into(),
            "0.2".into(),
            "--delta".into(),
            "0.5".into(),
            "--steps".into(),
            steps.into(),
            "--positions-csv".into(),
            to.display().to_string(),
        ]
    };
    let run = |steps: &str, to: &Path, kill_at: Option<libc::rlim_t>| {
        let mut cmd = raygait_in(&dir);
        cmd.args(args(steps, to)).stdout(Stdio::null());
        if let Some(bytes) = kill_at {
            killed_at_byte(&mut cmd, bytes);
        }
        cmd.status().expect("run")
    };
    assert!(run("7", &out, None).success());
    let mut first = std::fs::read_to_string(&out).expect("first result");
    let per_step = whole_rows(&first).expect("whole") / 7;
    // The new result, made elsewhere, to place the kills inside its write.
    let elsewhere = dir.join("whole.csv");
    assert!(run("400", &elsewhere, None).success());
    let new = std::fs::read_to_string(&elsewhere).expect("new result");
    let size = new.len() as libc::rlim_t;
    let mut killed = 0;
    // Killed before its first byte, after one, mid-way, one byte short of
    // the end; then a run left to finish.
    for kill_at in [Some(0), Some(1), Some(size / 2), Some(size - 1), None] {
        let status = run("400", &out, kill_at);
        let finished = status.success();
        if kill_at.is_some() {
            assert!(
                killed_by_the_size_limit(status),
                "killed mid-write: {status:?}"
            );
            killed += 1;
        }
        let text = std::fs::read_to_string(&out).expect("a result is always there");
        let rows = whole_rows(&text).expect("never a torn file");
        let whole_new = rows == 400 * per_step;
        assert!(
            whole_new || (!finished && text == first),
            "either the previous result untouched or a whole new one ({rows} rows)"
        );
        assert_eq!(
            whole_new, finished,
            "only a finished run replaces the result"
        );
        if whole_new {
            assert_eq!(text, new, "the whole new result");
            first = text;
        }
    }
    assert!(killed > 0, "at least one run was killed mid-way");
    assert_eq!(first, new, "the run left to finish replaced the result");
}
