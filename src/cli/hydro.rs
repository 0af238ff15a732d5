//! `raygait hydro`: the first-order thrust and power estimate of one gait
//! (`raygait::request::hydro`, `docs/hydro.md`), and `hydro pareto`, the
//! front of thrust against efficiency over the feasible gaits.

use super::simulate::load;
use raygait::model::gait::Gait;
use raygait::request::hydro::HydroRequest;
use raygait::request::{Fin, FlowSpec};
use std::path::PathBuf;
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

#[derive(clap::Args)]
struct ParetoArgs {
    #[command(flatten)]
    input: Fin,
    /// Region file of failure-strain limits.
    #[arg(long)]
    regions: PathBuf,
    /// Level k: every link's peak strain must stay at most mean - k*SD of
    /// its region.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    level: f64,
    #[command(flatten)]
    flow: FlowSpec,
    /// Fixed inputs, e.g. `theta_max=1.45` (names and units as maxamp
    /// --fix). Unless fixed or freed, delta is 0.
    #[arg(long, allow_hyphen_values = true)]
    fix: Option<String>,
    /// Bounds of free inputs, e.g. `nc=0:1` (as maxamp --bounds).
    #[arg(long, allow_hyphen_values = true)]
    bounds: Option<String>,
    /// Inputs to free beyond theta_max, nc, ns (e.g. `delta`).
    #[arg(long, value_delimiter = ',')]
    free: Vec<String>,
    /// Tie delta to theta_max: delta = RATIO * theta_max.
    #[arg(long, allow_hyphen_values = true)]
    delta_ratio: Option<f64>,
    /// Solves along the front (>= 2): the largest thrust, the best
    /// efficiency, and efficiency at thrust floors evenly between them.
    #[arg(long, default_value_t = 9)]
    points: usize,
    /// Samples per cycle.
    #[arg(long, default_value_t = 100)]
    steps: usize,
    /// Output folder.
    #[arg(long, default_value = "out/pareto")]
    out: PathBuf,
    /// Print one JSON object (what pareto.json holds) instead of the table.
    #[arg(long)]
    json: bool,
}

fn pareto(a: ParetoArgs) -> anyhow::Result<ExitCode> {
    use raygait::analysis::maxamp::{pareto_front, MaxAmpSettings, Model, Target};
    use raygait::model::regions::{Limits, RegionSet};
    use raygait::studies::pareto;
    let flow = a.flow.required()?;
    let (skel, _) = load(&a.input)?;
    let set = RegionSet::read(&a.regions)?;
    let limits = Limits::new(&skel, &set, a.level)?;
    let model = Model::new(&skel, &limits, Target::Tip)?;
    let spec = super::space::space_spec(
        a.fix.as_deref().unwrap_or(""),
        a.bounds.as_deref().unwrap_or(""),
        &a.free,
        a.delta_ratio,
    )?;
    let settings = MaxAmpSettings {
        steps: a.steps,
        ..MaxAmpSettings::default()
    };
    let space = spec.space()?;
    let front = super::progress::with_bar("solves", |p| {
        pareto_front(&model, &space, flow, &settings, a.points, p)
    })?;
    let curled = front
        .points
        .iter()
        .filter(|p| {
            Gait::from(p.gait)
                .domain_warning(skel.max_segments())
                .is_some()
        })
        .count();
    if curled > 0 {
        eprintln!(
            "warning: {curled} of the front's {} gaits curl the margin past 90 deg, where the model's shapes and strains are not physical",
            front.points.len()
        );
    }
    let report = pareto::report(&model, &limits, front, a.steps)?;
    let subject = a
        .input
        .skeleton
        .as_deref()
        .and_then(std::path::Path::file_name)
        .map_or("the skeleton".into(), |n| n.to_string_lossy().into_owned());
    let written = pareto::write_outputs(&report, &subject, &a.out)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{}", report.human());
    }
    for p in &written {
        super::wrote(p);
    }
    Ok(ExitCode::SUCCESS)
}
