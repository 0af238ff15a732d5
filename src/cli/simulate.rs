//! `raygait simulate`: one gait on one skeleton.

use clap::Args;
use raygait::request::simulate::SimulateRequest;
use raygait::request::Fin;
use std::process::ExitCode;

#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    request: SimulateRequest,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
}

/// Reads the skeleton named by the fin flags, printing any warnings.
pub fn load(fin: &Fin) -> anyhow::Result<(raygait::Skeleton, Vec<String>)> {
    let (skel, warnings) = fin.load(&raygait::request::Place::cwd())?;
    super::print_lines(warnings.iter().cloned());
    Ok((skel, warnings))
}

/// Runs `simulate`.
pub fn run(a: SimulateArgs) -> anyhow::Result<ExitCode> {
    super::answer(&a.request, a.json)
}
