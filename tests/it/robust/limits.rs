//! Every count is bounded before anything is allocated (issue 12, section
//! 3): each limit of `model::limits` refuses a count above it with an error
//! that states the limit, through the command line (exit 1, no panic) and
//! the library.

use crate::common::{raygait, shipped, skeleton, temp_dir};
use raygait::analysis::sensitivity::sobol::{morris, saltelli_design, Factor, MorrisSettings};
use raygait::error::{Error, InputError};
use raygait::io::skeleton::parse_joint_table;
use raygait::model::kinematics::{EvalOptions, Workspace};
use raygait::model::limits::{
    check_memory, MAX_INPUT_BYTES, MAX_JOB_BYTES, MAX_JOINTS, MAX_REGIONS, MAX_SAMPLES, MAX_STEPS,
};
use raygait::model::regions::RegionSet;
use raygait::solvers::progress::quiet;
use std::path::Path;

/// Runs raygait and asserts a clean refusal (exit 1, no panic) whose
/// message holds `says`.
fn refused(args: &[&str], says: &str) {
    let (code, _, err) = raygait(args, None);
    assert_eq!(code, 1, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(says), "{args:?}: `{says}` not in {err}");
}

fn simulate_steps(steps: &str) -> Vec<String> {
    let sk = shipped("data/skeletons/cownose.csv").display().to_string();
    [
        "simulate",
        "--skeleton",
        &sk,
        "--theta-max",
        "1",
        "--nc",
        "0",
        "--ns",
        "0",
        "--delta",
        "0",
        "--steps",
        steps,
    ]
    .map(String::from)
    .to_vec()
}

#[test]
fn steps_of_u64_max_or_a_hundred_million_are_refused_stating_the_limit() {
    let limit = format!("above the limit of {MAX_STEPS}");
    for steps in [
        "18446744073709551615",
        "100000000",
        &(MAX_STEPS + 1).to_string(),
    ] {
        let args = simulate_steps(steps);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, &limit);
    }
    let args = simulate_steps("1000");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 0, "a count within the limit runs: {err}");
}

#[test]
fn a_workspace_too_big_for_memory_is_refused_before_it_is_allocated() {
    let skel = skeleton("cownose");
    let opts = EvalOptions {
        derivatives: true,
        record: true,
    };
    assert!(
        Workspace::bytes(&skel, MAX_STEPS, opts) > MAX_JOB_BYTES as u128,
        "the case needs more than the budget"
    );
    let e = Workspace::uniform(&skel, MAX_STEPS, opts).expect_err("refused");
    let msg = e.to_string();
    assert!(msg.contains("of memory"), "{msg}");
    // The same count without the recording fits.
    let plain = Workspace::bytes(&skel, MAX_STEPS, EvalOptions::default());
    assert!(plain < Workspace::bytes(&skel, MAX_STEPS, opts) / 10);
    // The estimate counts what the sizes allocate: linear in the samples.
    let (a, b) = (
        Workspace::bytes(&skel, 8_000, opts),
        Workspace::bytes(&skel, 16_000, opts),
    );
    let c = Workspace::bytes(&skel, 24_000, opts);
    assert_eq!(b - a, c - b);
    assert!(check_memory("job", u128::MAX).is_err());
    assert!(check_memory("job", 1 << 20).is_ok());
}

#[test]
fn frames_and_segment_lengths_that_would_not_fit_are_refused() {
    let dir = temp_dir("limits-frames");
    let out = dir.join("t.csv").display().to_string();
    let sk = shipped("data/skeletons/cownose.csv").display().to_string();
    refused(
        &[
            "track",
            "synth",
            "--skeleton",
            &sk,
            "--theta-max",
            "1",
            "--nc",
            "0",
            "--ns",
            "0",
            "--delta",
            "0",
            "--frames",
            "1000000000000",
            "--out-file",
            &out,
        ],
        "above the limit of",
    );
    assert!(!Path::new(&out).exists());
    let csv = dir.join("s.csv").display().to_string();
    refused(
        &[
            "skeleton",
            "synth",
            "--preset",
            "cownose",
            "--segment-length",
            "0.0001",
            "--out-file",
            &csv,
        ],
        &format!("above the limit of {MAX_JOINTS}"),
    );
}

#[test]
fn sobol_samples_and_morris_trajectories_are_bounded() {
    let e = saltelli_design(2, MAX_SAMPLES + 1).expect_err("refused");
    assert!(
        e.to_string().contains(&format!("limit of {MAX_SAMPLES}")),
        "{e}"
    );
    let factors = [Factor {
        name: "x".into(),
        lo: 0.0,
        hi: 1.0,
    }];
    let settings = MorrisSettings {
        trajectories: usize::MAX,
        ..MorrisSettings::default()
    };
    let e = morris(&factors, &settings, |x| Ok(x[0]), &quiet).expect_err("refused");
    assert!(e.to_string().contains("trajectories"), "{e}");
}

#[test]
fn a_file_over_the_input_limit_is_refused_unread() {
    let dir = temp_dir("limits-bytes");
    let big = dir.join("big.csv");
    // Sparse: the size says too big, and nothing is read.
    std::fs::File::create(&big)
        .and_then(|f| f.set_len(MAX_INPUT_BYTES + 1))
        .expect("sparse file");
    let e = raygait::io::read(&big).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::TooLarge { max_mb: 256 })),
        "{e:?}"
    );
    let b = big.display().to_string();
    refused(
        &[
            "simulate",
            "--skeleton",
            &b,
            "--theta-max",
            "1",
            "--nc",
            "0",
            "--ns",
            "0",
            "--delta",
            "0",
        ],
        "larger than the 256 MB",
    );
    // A folder given as an input file says so.
    let d = dir.display().to_string();
    refused(
        &[
            "simulate",
            "--skeleton",
            &d,
            "--theta-max",
            "1",
            "--nc",
            "0",
            "--ns",
            "0",
            "--delta",
            "0",
        ],
        "is a folder, not a file",
    );
}

#[test]
fn joints_and_regions_over_their_limits_are_refused_with_the_file() {
    let mut text = String::from("radial,joint,x,y,z\n");
    for j in 0..=MAX_JOINTS {
        text.push_str(&format!("1,{j},{j},0,0\n"));
    }
    let e = parse_joint_table(text.as_bytes(), Path::new("many.csv")).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::TooMany { max, .. }) if *max == MAX_JOINTS),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("many.csv:"), "{e}");
    let region = "[[region]]\nname = \"r\"\npolygon = [[0, 0], [1, 0], [1, 1]]\nmean = 0.1\nsd = 0.01\nn = 3\n";
    let text = region.repeat(MAX_REGIONS + 1);
    let e = RegionSet::parse(&text, Path::new("many.toml")).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::TooMany { max, .. }) if *max == MAX_REGIONS),
        "{e:?}"
    );
    assert!(matches!(e, Error::Input { .. }));
}

#[test]
fn envelope_grids_and_threads_are_bounded() {
    let dir = temp_dir("limits-env");
    let out = dir.join("env").display().to_string();
    let sk = shipped("data/skeletons/cownose.csv").display().to_string();
    let rg = shipped("data/regions/cownose.toml").display().to_string();
    let base = [
        "envelope",
        "--skeleton",
        &sk,
        "--regions",
        &rg,
        "--out",
        &out,
    ];
    let mut big = base.to_vec();
    big.extend(["--x", "nc:0:1:10000", "--y", "ns:0:1:10000"]);
    refused(&big, "above the limit of 1000000");
    let mut threads = base.to_vec();
    threads.extend(["--x", "nc:0:1:2", "--y", "ns:0:1:2", "--threads", "10000"]);
    refused(&threads, "above the limit of 1024");
}

#[test]
fn strips_past_their_limit_and_a_joint_line_spacing_that_reaches_zero_are_refused() {
    let dir = crate::common::temp_dir("strips-gamma");
    let (code, _, err) = crate::common::raygait(
        &[
            "hydro",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--theta-max",
            "1",
            "--nc",
            "0",
            "--ns",
            "0",
            "--delta",
            "0",
            "--speed",
            "0.5",
            "--frequency",
            "1",
            "--strips",
            "18446744073709551615",
        ],
        None,
    );
    assert_eq!(code, 1, "refused, not a capacity overflow: {err}");
    assert!(err.contains("above the limit of 100000"), "{err}");
    // gamma = -1 with the pivot at the leading edge: the spacing
    // 1 + gamma v is 0 at the trailing edge (this ran for ever).
    let out = dir.join("s.csv").display().to_string();
    let synth = |gamma: &str, pivot: &str| {
        crate::common::raygait(
            &[
                "skeleton",
                "synth",
                "--preset",
                "cownose",
                "--irjp-pivot-v",
                pivot,
                &format!("--irjp-gamma={gamma}"),
                "--out-file",
                &out,
            ],
            None,
        )
    };
    let (code, _, err) = synth("-1", "0");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("gamma must lie in (-1, inf)"), "{err}");
    // Refused from the settings, before any joint line is laid: nothing
    // was written (a run that never ends would keep this test from ending).
    assert!(!Path::new(&out).exists(), "refused before the synthesis");
    let (code, _, err) = synth("-0.99", "0");
    assert_eq!(code, 0, "just inside the range: {err}");
    let (code, _, err) = synth("2.5", "0.5");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("gamma must lie in (-2, 2)"), "{err}");
}
