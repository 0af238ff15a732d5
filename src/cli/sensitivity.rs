//! `raygait sensitivity local|sobol|morris`: how the IRJP and the gait
//! inputs move strain, displacement and the largest feasible amplitude
//! (`raygait::request::sensitivity`, `raygait::request::global`).

use clap::{Args, Subcommand};
use raygait::request::global::{MorrisRequest, SobolRequest};
use raygait::request::sensitivity::LocalRequest;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum SensitivityCmd {
    /// Derivatives with respect to the IRJP angle and spacing, and the
    /// per-joint gradient map of peak strain.
    Local(LocalArgs),
    /// Sobol first-order and total indices with bootstrap intervals.
    Sobol(SobolArgs),
    /// Morris elementary effects (mu*, sigma).
    Morris(MorrisArgs),
}

// `--out-dir` is the old spelling of `--out` (see `deprecated`).
#[derive(Args)]
#[command(mut_arg("out", |a| a.alias("out-dir")))]
pub struct LocalArgs {
    #[command(flatten)]
    request: LocalRequest,
    /// Print the JSON report instead of the summary.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
#[command(mut_arg("out", |a| a.alias("out-dir")))]
pub struct SobolArgs {
    #[command(flatten)]
    request: SobolRequest,
    /// Print one JSON object (what sobol.json holds) instead of the
    /// summary.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
#[command(mut_arg("out", |a| a.alias("out-dir")))]
pub struct MorrisArgs {
    #[command(flatten)]
    request: MorrisRequest,
    /// Print one JSON object (what morris.json holds) instead of the
    /// summary.
    #[arg(long)]
    json: bool,
}

/// Runs a `sensitivity` subcommand.
pub fn run(c: SensitivityCmd) -> anyhow::Result<ExitCode> {
    match c {
        SensitivityCmd::Local(a) => super::answer(&a.request, a.json),
        SensitivityCmd::Sobol(a) => super::answer_counting(&a.request, a.json, "evaluations"),
        SensitivityCmd::Morris(a) => super::answer_counting(&a.request, a.json, "evaluations"),
    }
}
