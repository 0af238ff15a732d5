//! `raygait report`: one gait on one fin as a self-contained HTML page.

use clap::Args;
use raygait::request::report::ReportRequest;
use std::process::ExitCode;

#[derive(Args)]
#[command(mut_arg("regions", |a| a.required(true)))]
#[command(mut_arg("out", |a| a.required(true).help("Write DIR/report.html")))]
#[command(mut_arg("theta_max", |a| a.required_unless_present("track")))]
#[command(mut_arg("nc", |a| a.required_unless_present("track")))]
#[command(mut_arg("ns", |a| a.required_unless_present("track")))]
#[command(mut_arg("delta", |a| a.required_unless_present("track")))]
pub struct ReportArgs {
    #[command(flatten)]
    request: ReportRequest,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
}

/// Runs `report`.
pub fn run(a: ReportArgs) -> anyhow::Result<ExitCode> {
    super::answer(&a.request, a.json)
}
