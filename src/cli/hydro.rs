//! `raygait hydro`: the first-order thrust and power estimate of one gait
//! (`raygait::analysis::hydro`, `docs/hydro.md`), and `hydro pareto`, the
//! front of thrust against efficiency over the feasible gaits.

use super::gait::GaitInput;
use super::simulate::{load, SkeletonInput};
use anyhow::Context;
use raygait::analysis::hydro::{
    estimate, FlowConditions, HydroEstimate, HydroSettings, HydroWorkspace, SEA_WATER_DENSITY,
};
use raygait::model::gait::{Gait, GaitDeg};
use serde::Serialize;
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
    /// Joint table CSV (`radial,joint,x,y,z`, mm).
    #[arg(long, required = true)]
    skeleton: Option<PathBuf>,
    /// Largest |rest z| (mm) flattened with a warning; larger is refused.
    /// Default: 1% of the chord.
    #[arg(long, allow_hyphen_values = true)]
    max_rest_z: Option<f64>,
    /// Radials that cross each other in the rest pose are a warning, not an
    /// error.
    #[arg(long)]
    allow_crossing_radials: bool,
    #[command(flatten)]
    gait: GaitInput,
    #[command(flatten)]
    flow: FlowArgs,
    /// Span-wise strips.
    #[arg(long, default_value_t = HydroSettings::default().strips)]
    strips: usize,
    /// Samples per cycle.
    #[arg(long, default_value_t = HydroSettings::default().steps)]
    steps: usize,
    /// Harmonics of the motion kept.
    #[arg(long, default_value_t = HydroSettings::default().harmonics)]
    harmonics: usize,
    /// Add the exact gradients with respect to the gait inputs.
    #[arg(long)]
    gradient: bool,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
}

/// The flow a gait swims in, as `hydro`, `maxamp --objective` and
/// `envelope --objective` take it. Speed and frequency come together or
/// not at all; no clap defaults and no `Option<FlowArgs>`, because clap
/// would then count the flow as given (or require it) where it is optional.
#[derive(clap::Args)]
pub struct FlowArgs {
    /// Swimming speed U (m/s).
    #[arg(long, requires = "frequency")]
    speed: Option<f64>,
    /// Fin-beat frequency f (Hz).
    #[arg(long, requires = "speed")]
    frequency: Option<f64>,
    /// Fluid density (kg/m^3) [default: sea water, 1025].
    #[arg(long, requires = "speed")]
    density: Option<f64>,
}

impl FlowArgs {
    /// The flow conditions when given (checked by the library where they
    /// are used).
    pub fn flow(&self) -> Option<FlowConditions> {
        Some(FlowConditions {
            speed: self.speed?,
            frequency: self.frequency?,
            density: self.density.unwrap_or(SEA_WATER_DENSITY),
        })
    }

    /// The flow, which the command needs.
    pub fn required(&self) -> anyhow::Result<FlowConditions> {
        self.flow()
            .context("give the flow: --speed U (m/s) and --frequency F (Hz)")
    }
}

/// What `hydro --json` prints: the inputs, then the estimate's keys.
#[derive(Serialize)]
struct HydroJson<'a> {
    gait: GaitDeg,
    speed_m_s: f64,
    frequency_hz: f64,
    density_kg_m3: f64,
    #[serde(flatten)]
    estimate: &'a HydroEstimate,
}

/// Runs `hydro` and `hydro pareto`.
pub fn run(a: HydroArgs) -> anyhow::Result<ExitCode> {
    match a.cmd {
        Some(HydroCmd::Pareto(p)) => pareto(p),
        None => one_gait(a.one),
    }
}

fn one_gait(a: OneGaitArgs) -> anyhow::Result<ExitCode> {
    let gait_deg = a.gait.gait_deg()?;
    let input = SkeletonInput {
        skeleton: a.skeleton.context("--skeleton is required")?,
        max_rest_z: a.max_rest_z,
        allow_crossing_radials: a.allow_crossing_radials,
    };
    let (skel, _) = load(&input)?;
    let settings = HydroSettings {
        strips: a.strips,
        steps: a.steps,
        harmonics: a.harmonics,
        gradient: a.gradient,
    };
    let flow = a.flow.required()?;
    let mut ws = HydroWorkspace::new(&skel, settings)?;
    let gait = Gait::from(gait_deg);
    super::warn_domain(&skel, &gait);
    let est = estimate(&skel, &mut ws, &gait, &flow)?;
    if a.json {
        let json = HydroJson {
            gait: gait_deg,
            speed_m_s: flow.speed,
            frequency_hz: flow.frequency,
            density_kg_m3: flow.density,
            estimate: &est,
        };
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!("{}", est.human());
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(clap::Args)]
struct ParetoArgs {
    #[command(flatten)]
    input: SkeletonInput,
    /// Region file of failure-strain limits.
    #[arg(long)]
    regions: PathBuf,
    /// Level k: every link's peak strain must stay at most mean - k*SD of
    /// its region.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    level: f64,
    #[command(flatten)]
    flow: FlowArgs,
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
    let front = pareto_front(&model, &spec.space()?, flow, &settings, a.points)?;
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
        .file_name()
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
