//! A property of the whole command line (issue 12, section 7): every
//! numeric flag of every subcommand, given a hostile value (NaN, inf, -0,
//! huge, tiny, negative, u64::MAX...) with the rest of a working command on
//! the shipped data, never panics or aborts, never prints NaN or inf, and
//! exits 0 only with well-formed output (valid JSON under `--json`).
//!
//! The flags are read from the binary's own `--help` (a flag is numeric when
//! clap refuses `abc` for it as a number), so new flags and subcommands are
//! covered without editing this file; a subcommand with numeric flags but
//! no working command line in [`base`] fails the test.
//!
//! The default test tries a fixed sample of the values per flag; the whole
//! matrix is behind `#[ignore]`:
//! `cargo test --release --test it robust::cli_props -- --ignored`.

use crate::common::{fresh_sandbox, raygait, raygait_in, root, temp_dir};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Duration;

pub(super) const HOSTILE: [&str; 11] = [
    "NaN",
    "inf",
    "-inf",
    "-0",
    "1e308",
    "1e-308",
    "-1",
    "0",
    "18446744073709551615",
    "-9223372036854775808",
    "1e12",
];

/// A run still going after this long is taken for a hang, the fault this
/// test finds (`skeleton synth --irjp-gamma -1` never ended): a safety net
/// that turns a hang into a failure instead of a stuck suite, not a bound
/// on speed (the base lines end within seconds).
pub(super) const HANG: Duration = Duration::from_secs(300);

pub(super) const GAIT: [&str; 8] = [
    "--theta-max",
    "1.45",
    "--nc",
    "0.2",
    "--ns",
    "0.2",
    "--delta",
    "0.5",
];

/// A working command line of each subcommand with numeric flags, on the
/// shipped data (`{out}`: a fresh folder of the run).
fn base(command: &str) -> Option<Vec<&'static str>> {
    let sk = ["--skeleton", "data/skeletons/cownose.csv"];
    let rg = ["--regions", "data/regions/cownose.toml"];
    let steps = ["--steps", "20"];
    let v: Vec<&'static str> = match command {
        "simulate" => [&sk[..], &GAIT, &rg, &steps, &["--json"]].concat(),
        "report" => [&sk[..], &GAIT, &rg, &steps, &["--out", "{out}", "--json"]].concat(),
        "design" => [
            &["--preset", "cownose", "--vary", "irjp_alpha=0:10"][..],
            &rg,
            &["--fix", "nc=0.2,ns=0.2", "--grid", "2", "--starts", "1"],
            &["--max-iters", "3", "--draws", "2"],
            &steps,
            &["--json"],
        ]
        .concat(),
        "maxamp" => [
            &sk[..],
            &rg,
            &["--fix", "nc=0.2,ns=0.2,delta=0.5"],
            &steps,
            &["--json"],
        ]
        .concat(),
        "envelope" => [
            &sk[..],
            &rg,
            &[
                "--x",
                "nc:0:1:2",
                "--y",
                "ns:0:1:2",
                "--out",
                "{out}",
                "--threads",
                "1",
            ],
            &steps,
        ]
        .concat(),
        "envelope query" => vec![
            "tests/data/envelope_v1/envelope.json",
            "--nc",
            "0.5",
            "--ns",
            "0.5",
            "--json",
        ],
        "skeleton synth" => vec!["--preset", "cownose", "--out-file", "{out}/s.csv"],
        "skeleton info" => sk.to_vec(),
        "rigidity" => vec![
            "--flat",
            "data/rigidity/cownose_flat.csv",
            "--deformed",
            "data/rigidity/cownose_deformed.csv",
            "--json",
        ],
        "irjp" => [&sk[..], &["--alpha", "0.5", "--out-file", "{out}/i.csv"]].concat(),
        "sensitivity local" => [&sk[..], &GAIT, &rg, &steps, &["--json"]].concat(),
        "sensitivity sobol" => [
            &sk[..],
            &rg,
            &GAIT,
            &steps,
            &[
                "--range",
                "theta_max=1:2",
                "--samples",
                "8",
                "--bootstrap",
                "10",
                "--out",
                "{out}",
            ],
        ]
        .concat(),
        "sensitivity morris" => [
            &sk[..],
            &rg,
            &GAIT,
            &steps,
            &[
                "--range",
                "theta_max=1:2",
                "--trajectories",
                "3",
                "--out",
                "{out}",
            ],
        ]
        .concat(),
        "fit" => [&sk[..], &["--track", "data/tracks/cownose.csv", "--json"]].concat(),
        "hydro" => [
            &sk[..],
            &GAIT,
            &steps,
            &["--speed", "0.5", "--frequency", "1", "--json"],
        ]
        .concat(),
        "hydro pareto" => [
            &sk[..],
            &rg,
            &steps,
            &[
                "--speed",
                "0.5",
                "--frequency",
                "1",
                "--points",
                "2",
                "--out",
                "{out}",
                "--json",
            ],
        ]
        .concat(),
        "track synth" => [
            &sk[..],
            &GAIT,
            &["--frames", "30", "--out-file", "{out}/t.csv"],
        ]
        .concat(),
        "track info" => vec![
            "--track",
            "data/tracks/dlc_example.csv",
            "--dlc-config",
            "data/tracks/dlc_example.toml",
        ],
        _ => return None,
    };
    Some(v)
}

/// The folder the probes run in: a probe whose value clap takes as a path
/// (`--out=abc`) runs the command, which must not write into the checkout.
fn probe_dir() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| temp_dir("cli-props-probe"))
}

/// Runs `cmd` to its end with its output captured, or kills it after
/// [`HANG`] and returns None.
pub(super) fn run_or_hang(cmd: &mut Command) -> Option<Output> {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut out = child.stdout.take().expect("piped stdout");
    let mut err = child.stderr.take().expect("piped stderr");
    let (tx, rx) = std::sync::mpsc::channel();
    // Both pipes end when the child does, or is killed: the ends are the
    // signal, not a poll.
    std::thread::spawn(move || {
        let e = std::thread::spawn(move || {
            let mut b = Vec::new();
            let _ = err.read_to_end(&mut b);
            b
        });
        let mut o = Vec::new();
        let _ = out.read_to_end(&mut o);
        let _ = tx.send((o, e.join().unwrap_or_default()));
    });
    let ended = rx.recv_timeout(HANG);
    if ended.is_err() {
        let _ = child.kill();
    }
    let status = child.wait().expect("wait");
    let (stdout, stderr) = ended.ok()?;
    Some(Output {
        status,
        stdout,
        stderr,
    })
}

/// The subcommands of `path` (a command line prefix) from its `--help`.
fn subcommands(path: &[String]) -> Vec<String> {
    let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
    args.push("--help");
    let (_, help, _) = raygait(&args, None);
    let Some(list) = help.split("Commands:\n").nth(1) else {
        return Vec::new();
    };
    list.lines()
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(String::from)
        .collect()
}

/// Every leaf command, as its words (`["sensitivity", "sobol"]`); a command
/// with subcommands and flags of its own (`envelope`) is a leaf too.
fn commands() -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut todo = vec![Vec::new()];
    while let Some(path) = todo.pop() {
        let subs = subcommands(&path);
        if !path.is_empty() && (subs.is_empty() || !flags(&path).is_empty()) {
            out.push(path.clone());
        }
        for s in subs {
            let mut p = path.clone();
            p.push(s);
            todo.push(p);
        }
    }
    out.sort();
    out
}

/// The flags of `path` that take a value, from its `--help`.
fn flags(path: &[String]) -> Vec<String> {
    let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
    args.push("--help");
    let (_, help, _) = raygait(&args, None);
    let options = help.split("Options:\n").nth(1).unwrap_or("");
    options
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let l = l
                .strip_prefix("-")
                .filter(|r| r.len() > 3 && &r[1..3] == ", ")
                .map_or(l, |r| &r[3..]);
            let flag = l.strip_prefix("--")?.split([' ', '=']).next()?;
            let takes_value = l[2 + flag.len()..].starts_with(" <");
            takes_value.then(|| format!("--{flag}"))
        })
        .collect()
}

/// The flags of `path` whose value clap parses as a number.
fn numeric_flags(path: &[String]) -> Vec<String> {
    flags(path)
        .into_iter()
        .filter(|f| {
            let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
            let probe = format!("{f}=abc");
            args.push(&probe);
            let (code, _, err) = raygait(&args, Some(probe_dir()));
            code == 2 && err.contains("invalid value 'abc'") && !err.contains("possible values")
        })
        .collect()
}

/// A word of output that is a NaN or an infinity.
pub(super) fn non_finite_word(text: &str) -> Option<String> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '.'))
        .find(|w| matches!(w.to_ascii_lowercase().as_str(), "nan" | "inf" | "infinity"))
        .map(String::from)
}

/// One case: `command` with `flag` set to `value`.
struct Case {
    command: Vec<String>,
    flag: String,
    value: &'static str,
}

fn args_of(case: &Case, out: &Path) -> Vec<String> {
    let base = base(&case.command.join(" ")).expect("a base command line");
    let out = out.display().to_string();
    let mut args: Vec<String> = case.command.clone();
    let mut skip = false;
    for a in base {
        if skip {
            skip = false;
            continue;
        }
        if a == case.flag {
            skip = true;
            continue;
        }
        args.push(a.replace("{out}", &out));
    }
    args.push(format!("{}={}", case.flag, case.value));
    args
}

/// Runs one case; returns what is wrong with it, if anything.
fn check(case: &Case, dir: &Path, n: usize) -> Option<String> {
    let out = dir.join(format!("run{n}"));
    std::fs::create_dir_all(&out).expect("out dir");
    let args = args_of(case, &out);
    let cwd = fresh_sandbox();
    let run = run_or_hang(raygait_in(&cwd).args(&args));
    let _ = std::fs::remove_dir_all(&cwd);
    let line = args.join(" ");
    let Some(run) = run else {
        return Some(format!(
            "{line}: still running after {HANG:?}, taken for a hang"
        ));
    };
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    let _ = std::fs::remove_dir_all(&out);
    let code = run.status.code().unwrap_or(-1);
    let say = |what: &str| Some(format!("{line}: {what} (exit {code})\n{stderr}"));
    if !(0..=3).contains(&code) {
        return say("exit code not 0-3 (panic, abort or signal)");
    }
    if stderr.contains("panicked") {
        return say("panicked");
    }
    if code != 0 {
        return None;
    }
    if let Some(w) = non_finite_word(&stdout) {
        return say(&format!("`{w}` in the output:\n{stdout}"));
    }
    if args.iter().any(|a| a == "--json")
        && serde_json::from_str::<serde_json::Value>(&stdout).is_err()
    {
        return say(&format!("not one JSON value:\n{stdout}"));
    }
    None
}

/// The cases: each numeric flag of each command with `values(flag)`.
fn cases(values: &dyn Fn(usize) -> Vec<&'static str>) -> Vec<Case> {
    let mut out = Vec::new();
    let mut uncovered = Vec::new();
    for command in commands() {
        let numeric = numeric_flags(&command);
        let name = command.join(" ");
        if numeric.is_empty() {
            continue;
        }
        if base(&name).is_none() {
            uncovered.push(name);
            continue;
        }
        for flag in numeric {
            for value in values(out.len()) {
                out.push(Case {
                    command: command.clone(),
                    flag: flag.clone(),
                    value,
                });
            }
        }
    }
    assert!(
        uncovered.is_empty(),
        "subcommands with numeric flags but no base command line in cli_props::base: {uncovered:?}"
    );
    out
}

/// Runs every case on two threads through `check`, and fails with every
/// case whose check found a fault (the file props run their cases so too).
pub(super) fn run_all<C: Sync>(
    cases: &[C],
    dir: &Path,
    check: impl Fn(&C, &Path, usize) -> Option<String> + Sync,
) {
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let n = next.fetch_add(1, Ordering::Relaxed);
                let Some(case) = cases.get(n) else { break };
                if let Some(f) = check(case, dir, n) {
                    failures.lock().expect("failures").push(f);
                }
            });
        }
    });
    let failures = failures.into_inner().expect("failures");
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n\n")
    );
}

fn working_base_lines_run(dir: &Path) {
    for command in commands() {
        let name = command.join(" ");
        if base(&name).is_none() {
            continue;
        }
        let case = Case {
            command,
            flag: "--help".into(),
            value: "",
        };
        let out: PathBuf = dir.join("base");
        std::fs::create_dir_all(&out).expect("dir");
        let mut args = args_of(&case, &out);
        args.pop();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = raygait(&args, None);
        assert_eq!(code, 0, "the base line of `{name}` works: {err}");
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn every_numeric_flag_survives_a_sample_of_hostile_values() {
    let dir = temp_dir("cli-props");
    working_base_lines_run(&dir);
    // NaN for every flag, and two more values, rotating through the rest.
    let cases = cases(&|n| {
        let rest = &HOSTILE[1..];
        vec![
            HOSTILE[0],
            rest[(2 * n) % rest.len()],
            rest[(2 * n + 1) % rest.len()],
        ]
    });
    assert!(cases.len() > 300, "{} cases: flags found", cases.len());
    assert!(
        !root().join("abc").exists(),
        "a probe wrote into the checkout"
    );
    run_all(&cases, &dir, check);
}

#[test]
#[ignore = "the whole matrix, a few minutes: cargo test --release --test it robust::cli_props -- --ignored"]
fn every_numeric_flag_survives_every_hostile_value() {
    let dir = temp_dir("cli-props-all");
    working_base_lines_run(&dir);
    run_all(&cases(&|_| HOSTILE.to_vec()), &dir, check);
}
