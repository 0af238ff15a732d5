//! `raygait design`: the joint pattern of a synthetic skeleton that
//! maximizes the maxamp objective within the limits
//! (`raygait::request::design`).

use clap::Args;
use raygait::request::design::DesignRequest;
use std::process::ExitCode;

#[derive(Args)]
pub struct DesignArgs {
    #[command(flatten)]
    request: DesignRequest,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
    /// Exit with code 3 unless the status is `solved`.
    #[arg(long)]
    strict: bool,
}

/// Runs `design`.
pub fn run(a: DesignArgs) -> anyhow::Result<ExitCode> {
    super::answer_strict(&a.request, a.json, a.strict)
}
