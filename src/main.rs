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
    /// The largest feasible flap: maximize the peak-to-peak amplitude at the
    /// fin tip (or a chord station) subject to every link's strain limit.
    Maxamp(cli::maxamp::MaxampArgs),
    /// Design the fin: the joint pattern (IRJP angle and spacing, pivot,
    /// segment length, radials) of a synthetic skeleton that maximizes the
    /// maxamp objective within the strain limits.
    Design(Box<cli::design::DesignArgs>),
    /// Envelopes: the largest feasible theta_max and amplitude over a grid of
    /// two gait inputs (resumable, shardable); `merge` and `query` subcommands.
    Envelope(Box<cli::envelope::EnvelopeArgs>),
    /// Run a study described in a problem TOML file.
    Run {
        /// The problem file.
        problem: PathBuf,
        /// Print the report as JSON: for the request kinds (simulate, hydro, fit,
        /// maxamp)
        /// the command's `--json` object; for `kind = "findings"`
        /// `{"findings": [...]}`.
        #[arg(long)]
        json: bool,
        /// Colour scale of a swap study's strain maps, over the file's
        /// `scale` key: one shared by all maps of a kind, or one per map
        /// (`kind = "swap"` only).
        #[arg(long, value_enum)]
        scale: Option<raygait::studies::swap::MapScale>,
    },
    /// Skeleton tools: generate synthetic skeletons, describe a skeleton.
    #[command(subcommand)]
    Skeleton(cli::skeleton::SkeletonCmd),
    /// Tensile tests of the cross-bracing to regional failure limits (a
    /// region file), with the paper's t-test and ANOVA and the failure
    /// strain's law (normal, lognormal or Weibull) chosen by AIC.
    Limits(cli::limits::LimitsArgs),
    /// Check the rigid-segment / hinge-joint model on a radial scanned flat
    /// and deformed.
    Rigidity(cli::rigidity::RigidityArgs),
    /// Change a skeleton's inter-radial joint pattern (rotate or space the
    /// joint lines, slide joints) and write the new skeleton.
    Irjp(cli::irjp::IrjpArgs),
    /// IRJP and gait sensitivity: local derivatives and joint map, Sobol
    /// indices, Morris effects.
    #[command(subcommand)]
    Sensitivity(cli::sensitivity::SensitivityCmd),
    /// Fit gait inputs to a tracked fin edge (tidy or DeepLabCut CSV),
    /// within strain limits when --regions is given.
    Fit(Box<cli::fit::FitArgs>),
    /// First-order hydrodynamics of one gait: strip-theory thrust, power,
    /// Froude efficiency and Strouhal number at a speed and frequency.
    Hydro(Box<cli::hydro::HydroArgs>),
    /// One gait on one fin as a self-contained HTML report: the fin moving
    /// in 3-D, the fit, the verdict with its probability, the headroom, the
    /// flow, the strain map and the provenance (DIR/report.html).
    Report(Box<cli::report::ReportArgs>),
    /// Track tools: synthetic tracks, reading a track.
    #[command(subcommand)]
    Track(cli::track::TrackCmd),
}

fn main() -> ExitCode {
    restore_sigpipe();
    let parsed = Cli::parse();
    for w in cli::deprecated::warnings(&std::env::args_os().collect::<Vec<_>>()) {
        eprintln!("{w}");
    }
    let result = match parsed.command {
        Command::Simulate(a) => cli::simulate::run(a),
        Command::Maxamp(a) => cli::maxamp::run(a),
        Command::Design(a) => cli::design::run(*a),
        Command::Envelope(a) => cli::envelope::run(*a),
        Command::Run {
            problem,
            json,
            scale,
        } => cli::run_problem(&problem, json, scale),
        Command::Skeleton(c) => cli::skeleton::run(c),
        Command::Limits(a) => cli::limits::run(a),
        Command::Rigidity(a) => cli::rigidity::run(a),
        Command::Irjp(a) => cli::irjp::run(a),
        Command::Sensitivity(c) => cli::sensitivity::run(c),
        Command::Fit(a) => cli::fit::run(*a),
        Command::Hydro(a) => cli::hydro::run(*a),
        Command::Report(a) => cli::report::run(*a),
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

/// Rust ignores SIGPIPE, so writing to a closed stdout (`raygait hydro ...
/// | head -1`) makes `println!` panic. With the default action restored the
/// process ends quietly when its reader goes away, as Unix tools do.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called once at the start of main, before any thread exists;
    // SIG_DFL is a valid action for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
