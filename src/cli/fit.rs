//! `raygait fit`: gait inputs from a tracked fin edge, under strain limits
//! (`raygait::request::fit`), with a spinner or the solver's steps.

use super::progress::{Bar, Spinner};
use clap::Args;
use raygait::analysis::fit::{FitProgress, FitStep};
use raygait::request::fit::FitRequest;
use raygait::request::fit_batch::{fit_batch, track_files, write_batch};
use raygait::request::{Place, Request};
use std::process::ExitCode;

#[derive(Args)]
pub struct FitArgs {
    #[command(flatten)]
    request: FitRequest,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
    /// Print each solver step to stderr.
    #[arg(long)]
    progress: bool,
    /// Exit with code 3 unless the fit converged (and is feasible, with limits).
    #[arg(long)]
    strict: bool,
    /// Fit every track of this folder (its .csv files; an .h5 is a row with
    /// its error), one row per video, into `fits.csv` and `fits.json` in
    /// `--out DIR` (required); the other options apply to each.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["track", "plot"])]
    track_dir: Option<std::path::PathBuf>,
}

/// Runs `fit`.
pub fn run(a: FitArgs) -> anyhow::Result<ExitCode> {
    a.request.validate()?;
    if let Some(dir) = &a.track_dir {
        return run_batch(&a, dir);
    }
    let spinner = std::sync::Arc::new(if a.progress {
        Spinner::hidden()
    } else {
        Spinner::start("solver steps", "screening start points")
    });
    let progress: FitProgress = if a.progress {
        std::sync::Arc::new(print_step)
    } else {
        let spinner = spinner.clone();
        std::sync::Arc::new(move |step: &FitStep<'_>| spinner.step(step.label))
    };
    let outcome = a.request.run_with(&Place::cwd(), Some(progress));
    spinner.finish();
    super::show(outcome?, a.json, a.strict)
}

/// `--track-dir`: every track of `dir`, a bar on stderr, the rows into
/// `--out`; exit 3 with `--strict` unless every video converged.
fn run_batch(a: &FitArgs, dir: &std::path::Path) -> anyhow::Result<ExitCode> {
    let Some(out) = &a.request.report.out else {
        anyhow::bail!("--track-dir needs --out DIR: the folder for fits.csv and fits.json");
    };
    let files = track_files(dir)?;
    let bar = Bar::new("videos");
    let rows = fit_batch(&a.request, &files, &Place::cwd(), &|k| {
        bar.update(k, files.len())
    });
    bar.finish();
    let [csv, json] = write_batch(out, &rows)?;
    let failed = rows.iter().filter(|r| r.error.is_some()).count();
    let converged = rows.iter().filter(|r| r.status == "converged").count();
    if a.json {
        println!("{}", serde_json::to_string(&rows)?);
    } else {
        println!(
            "{} videos: {converged} converged, {failed} could not be fitted",
            rows.len()
        );
    }
    eprintln!("wrote {}\nwrote {}", csv.display(), json.display());
    Ok(if a.strict && converged < rows.len() {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}

/// `--progress`: one line per solver step on stderr.
fn print_step(p: &FitStep<'_>) {
    eprintln!(
        "{} iter {:3}: merit {:.6e}  radius {:.2e}  ratio {:+.3}  violation {:.2e}",
        p.label, p.iter, p.merit, p.radius, p.ratio, p.violation
    );
}
