//! The `raygait` command line: parses arguments, calls the library, prints,
//! and maps errors to exit codes (0 success, 1 input refused, 2 usage,
//! 3 solver did not succeed when a hard failure was asked for). Each
//! command's arguments and handler live in `cli/`.

mod cli;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "raygait",
    version,
    about = "Gait feasibility optimizer for batoid pectoral fins"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one gait on a skeleton: joint trajectories, link strains and,
    /// with --regions, the feasibility verdict.
    Simulate(cli::simulate::SimulateArgs),
    /// Run a study described in a problem TOML file.
    Run {
        /// The problem file.
        problem: PathBuf,
    },
    /// Skeleton tools: generate synthetic skeletons, describe a skeleton.
    #[command(subcommand)]
    Skeleton(cli::skeleton::SkeletonCmd),
    /// Fit gait inputs to a tracked fin edge (tidy or DeepLabCut CSV),
    /// within strain limits when --regions is given.
    Fit(Box<cli::fit::FitArgs>),
    /// Track tools: synthetic tracks, reading a track.
    #[command(subcommand)]
    Track(cli::track::TrackCmd),
}

fn main() -> ExitCode {
    let parsed = Cli::parse();
    let result = match parsed.command {
        Command::Simulate(a) => cli::simulate::run(a),
        Command::Run { problem } => cli::run_problem(&problem),
        Command::Skeleton(c) => cli::skeleton::run(c),
        Command::Fit(a) => cli::fit::run(*a),
        Command::Track(c) => cli::track::run(c),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
