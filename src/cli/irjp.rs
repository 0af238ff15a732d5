//! `raygait irjp`: change a skeleton's inter-radial joint pattern and write
//! the new skeleton (`raygait::request::irjp`).

use clap::Args;
use raygait::request::irjp::IrjpRequest;
use std::process::ExitCode;

#[derive(Args)]
pub struct IrjpArgs {
    #[command(flatten)]
    request: IrjpRequest,
    /// Print one JSON object (the skeleton written and the largest joint
    /// move) on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `irjp`.
pub fn run(a: IrjpArgs) -> anyhow::Result<ExitCode> {
    super::answer(&a.request, a.json)
}
