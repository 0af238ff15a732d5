//! `raygait maxamp`: the largest feasible flap amplitude of a skeleton
//! (`raygait::request::maxamp`), and, with `--gait`, the headroom of a
//! given gait against it.

use clap::Args;
use raygait::request::maxamp::MaxampRequest;
use std::process::ExitCode;

#[derive(Args)]
#[command(mut_arg("regions", |a| a.required(true)))]
pub struct MaxampArgs {
    #[command(flatten)]
    request: MaxampRequest,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
    /// Exit with code 3 unless the status is `solved`.
    #[arg(long)]
    strict: bool,
}

/// Runs `maxamp`.
pub fn run(a: MaxampArgs) -> anyhow::Result<ExitCode> {
    super::answer_strict(&a.request, a.json, a.strict)
}
