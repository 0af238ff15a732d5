//! The CLI layer, outermost: one module per command, its clap arguments and
//! its handler. It parses command-line strings, calls the library, prints,
//! and maps errors to exit codes.
//!
//! May use: every layer of the library (`raygait::...`); nothing uses it.

pub mod deprecated;
pub mod design;
pub mod envelope;
pub mod fit;
pub mod hydro;
pub mod irjp;
pub mod limits;
pub mod maxamp;
pub mod progress;
pub mod report;
pub mod rigidity;
pub mod sensitivity;
pub mod simulate;
pub mod skeleton;
pub mod track;

use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;

/// `raygait run PROBLEM [--json] [--scale shared|per-map]`.
pub fn run_problem(
    problem: &Path,
    json: bool,
    scale: Option<raygait::studies::swap::MapScale>,
) -> anyhow::Result<ExitCode> {
    let mut lp = raygait::studies::problem::load_problem(problem)?;
    if let Some(scale) = scale {
        match &mut lp.problem {
            raygait::studies::problem::Problem::Swap(p) => p.scale = scale,
            _ => anyhow::bail!(
                "{}: --scale applies to swap studies only (kind = \"swap\")",
                normalized(problem).display()
            ),
        }
    }
    if json {
        let (report, notes) = raygait::studies::problem::run_problem_json(&lp)?;
        print_lines(notes);
        println!("{report}");
        return Ok(ExitCode::SUCCESS);
    }
    let unit = match lp.problem {
        raygait::studies::problem::Problem::Envelope(_) => "cells",
        raygait::studies::problem::Problem::Calibrate(_) => "samples",
        raygait::studies::problem::Problem::Coverage(_) => "replicates",
        raygait::studies::problem::Problem::Pareto(_) => "solves",
        raygait::studies::problem::Problem::Design(_) => "solves",
        _ => "evaluations",
    };
    let lines = progress::with_bar(unit, |p| {
        raygait::studies::problem::run_problem_with(&lp, p)
    });
    print_lines(lines?);
    Ok(ExitCode::SUCCESS)
}

/// Answers a request of the library (`raygait::request`) from the working
/// folder: its notes on stderr, then its answer as JSON or as the human
/// summary on stdout; exit code 3 with `strict` unless it succeeded.
pub fn answer<R: raygait::request::Request>(request: &R, json: bool) -> anyhow::Result<ExitCode> {
    answer_strict(request, json, false)
}

/// [`answer`], with `--strict`.
pub fn answer_strict<R: raygait::request::Request>(
    request: &R,
    json: bool,
    strict: bool,
) -> anyhow::Result<ExitCode> {
    let place = raygait::request::Place::cwd();
    let outcome = raygait::request::answer(request, &place, &raygait::solvers::progress::quiet)?;
    show(outcome, json, strict)
}

/// [`answer`], with a progress bar counting `unit`s while it works.
pub fn answer_counting<R: raygait::request::Request>(
    request: &R,
    json: bool,
    unit: &'static str,
) -> anyhow::Result<ExitCode> {
    let place = raygait::request::Place::cwd();
    let outcome = progress::with_bar(unit, |p| raygait::request::answer(request, &place, p))?;
    show(outcome, json, false)
}

/// Prints a request's outcome: its notes on stderr, then its answer as
/// JSON or as the human summary; exit code 3 with `strict` unless it
/// succeeded.
pub fn show<A: raygait::request::Answer>(
    outcome: raygait::request::Outcome<A>,
    json: bool,
    strict: bool,
) -> anyhow::Result<ExitCode> {
    print_lines(outcome.notes);
    if json {
        println!("{}", raygait::request::to_json(&outcome.answer)?);
    } else {
        // The commands that only write files say so on stderr and leave
        // stdout empty.
        let human = outcome.answer.human();
        if !human.is_empty() {
            println!("{human}");
        }
    }
    Ok(if strict && !outcome.answer.succeeded() {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}

/// `path` with `.` and `name/..` removed, as the user would write it
/// (`problems/paper/../../out/swap` is `out/swap`). Lexical only: a `..`
/// after a symbolic link would name another folder, which no path raygait
/// builds has.
pub fn normalized(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}

/// "wrote PATH" on stderr, the path normalized.
pub fn wrote(path: &Path) {
    eprintln!("wrote {}", normalized(path).display());
}

/// A study's report lines: messages (`wrote ...`, `warning: ...`,
/// `note: ...`) to stderr with their paths normalized, results to stdout.
pub fn print_lines(lines: impl IntoIterator<Item = String>) {
    for line in lines {
        if let Some(rest) = line.strip_prefix("wrote ") {
            let path = rest.split(" (").next().unwrap_or(rest);
            let tail = &rest[path.len()..];
            eprintln!("wrote {}{tail}", normalized(Path::new(path)).display());
        } else if line.starts_with("warning: ") || line.starts_with("note: ") {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }
}
