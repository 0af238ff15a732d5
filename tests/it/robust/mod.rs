//! Robustness: malformed problem files, and outputs that survive a kill;
//! outputs that never destroy what they replace (`outputs`); counts
//! bounded before anything is allocated (`limits`); messages a person can
//! act on (`messages`); envelope cells checked for meaning (`cells`).

mod cells;
mod cli_props;
mod fit_period;
mod inputs;
mod limits;
mod messages;
mod outputs;
mod verdicts;

use crate::common::{shipped, temp_dir};
use raygait::error::InputError;
use raygait::solvers::rng::SplitMix64;
use raygait::studies::problem::load_problem;
use std::time::Duration;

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
    let args = |steps: &str| {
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
            out.display().to_string(),
        ]
    };
    let bin = env!("CARGO_BIN_EXE_raygait");
    let status = std::process::Command::new(bin)
        .args(args("7"))
        .status()
        .expect("run");
    assert!(status.success());
    let mut first = std::fs::read_to_string(&out).expect("first result");
    let per_step = whole_rows(&first).expect("whole") / 7;
    let mut rng = SplitMix64(7);
    let mut killed = 0;
    for _ in 0..12 {
        let mut child = std::process::Command::new(bin)
            .args(args("400"))
            .stdout(std::process::Stdio::null())
            .spawn()
            .expect("spawn");
        std::thread::sleep(Duration::from_millis((rng.uniform() * 400.0) as u64));
        if child.try_wait().expect("wait").is_none() {
            killed += 1;
        }
        let _ = child.kill();
        let finished = child.wait().expect("wait").success();
        let text = std::fs::read_to_string(&out).expect("a result is always there");
        let rows = whole_rows(&text).expect("never a torn file");
        let whole_new = rows == 400 * per_step;
        assert!(
            whole_new || (!finished && text == first),
            "either the previous result untouched or a whole new one ({rows} rows)"
        );
        if whole_new {
            first = text;
        }
    }
    assert!(killed > 0, "at least one run was killed mid-way");
}
