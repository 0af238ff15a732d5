//! `raygait hydro`: the first-order thrust and power estimate of one gait
//! (`raygait::request::hydro`, `docs/hydro.md`), and `hydro pareto`, the
//! front of thrust against efficiency over the feasible gaits.

use raygait::request::hydro::HydroRequest;
use raygait::request::pareto::ParetoRequest;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct HydroArgs {
    #[command(subcommand)]
    cmd: Option<HydroCmd>,
    #[command(flatten)]
    one: OneGaitArgs,
}

#[derive(clap::Subcommand)]
enum HydroCmd {
    /// The Pareto front of mean thrust against Froude efficiency over the
    /// gaits within every strain limit, at one speed and frequency: a
    /// table (pareto.csv, pareto.json) and a figure (pareto.svg, .png).
    Pareto(ParetoArgs),
}

/// The estimate of one gait.
#[derive(clap::Args)]
struct OneGaitArgs {
    #[command(flatten)]
    request: HydroRequest,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
}

/// Runs `hydro` and `hydro pareto`.
pub fn run(a: HydroArgs) -> anyhow::Result<ExitCode> {
    match a.cmd {
        Some(HydroCmd::Pareto(p)) => pareto(p),
        None => super::answer(&a.one.request, a.one.json),
    }
}

/// The front: the pareto request, written to `out/pareto` unless `--out`
/// names another folder.
#[derive(clap::Args)]
#[command(mut_arg("regions", |a| a.required(true)))]
#[command(mut_arg("out", |a| a.default_value("out/pareto").help("Output folder")))]
struct ParetoArgs {
    #[command(flatten)]
    request: ParetoRequest,
    /// Print one JSON object (what pareto.json holds) instead of the table.
    #[arg(long)]
    json: bool,
}

fn pareto(a: ParetoArgs) -> anyhow::Result<ExitCode> {
    super::answer_counting(&a.request, a.json, "solves")
}
