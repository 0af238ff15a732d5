//! `raygait rigidity`: the rigid-segment check on a radial scanned flat and
//! deformed (`raygait::request::rigidity`); `rigidity synth` writes the
//! synthetic example pair.

use clap::{Args, Subcommand};
use raygait::io::rigidity::synth_pair_csv;
use raygait::io::write_atomic;
use raygait::request::rigidity::RigidityRequest;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct RigidityArgs {
    #[command(subcommand)]
    cmd: Option<RigidityCmd>,
    #[command(flatten)]
    request: RigidityRequest,
    /// Print the report as JSON instead of the human summary.
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum RigidityCmd {
    /// Write the synthetic flat/deformed example pair (see data/rigidity/).
    Synth {
        /// Output folder (the shipped pair is data/rigidity).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs `rigidity`.
pub fn run(a: RigidityArgs) -> anyhow::Result<ExitCode> {
    if let Some(RigidityCmd::Synth { out }) = a.cmd {
        for (name, text) in synth_pair_csv()? {
            let p = out.join(name);
            write_atomic(&p, text.as_bytes())?;
            super::wrote(&p);
        }
        return Ok(ExitCode::SUCCESS);
    }
    super::answer(&a.request, a.json)
}
