//! `raygait limits`: tensile records to a region file
//! (`raygait::request::limits`); `limits synth` writes the synthetic test
//! set.

use clap::{Args, Subcommand};
use raygait::request::limits::LimitsRequest;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct LimitsArgs {
    #[command(subcommand)]
    cmd: Option<LimitsCmd>,
    #[command(flatten)]
    request: LimitsRequest,
    /// Print the report as JSON instead of the human summary.
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum LimitsCmd {
    /// Write the synthetic tensile test set (see data/tensile/).
    Synth {
        /// Output folder (the shipped set is data/tensile).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs `limits`.
pub fn run(a: LimitsArgs) -> anyhow::Result<ExitCode> {
    if let Some(LimitsCmd::Synth { out }) = a.cmd {
        let written = raygait::io::tensile::write_synth_set(&out)?;
        eprintln!(
            "wrote {} files of synthetic tensile records under {}",
            written.len(),
            super::normalized(&out).display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    super::answer(&a.request, a.json)
}
