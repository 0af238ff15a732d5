//! `raygait fit`: gait inputs from a tracked fin edge, under strain limits
//! (`raygait::request::fit`), with a spinner or the solver's steps.

use super::progress::Spinner;
use clap::Args;
use raygait::analysis::fit::{FitProgress, FitStep};
use raygait::request::fit::FitRequest;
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
}

/// Runs `fit`.
pub fn run(a: FitArgs) -> anyhow::Result<ExitCode> {
    a.request.validate()?;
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

/// `--progress`: one line per solver step on stderr.
fn print_step(p: &FitStep<'_>) {
    eprintln!(
        "{} iter {:3}: merit {:.6e}  radius {:.2e}  ratio {:+.3}  violation {:.2e}",
        p.label, p.iter, p.merit, p.radius, p.ratio, p.violation
    );
}
