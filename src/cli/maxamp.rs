//! `raygait maxamp`: the largest feasible flap amplitude of a skeleton, and,
//! with `--gait`, the headroom of a given gait against it.

use crate::cli::simulate::load;
use clap::Args;
use raygait::analysis::feasibility::FeasibilitySettings;
use raygait::analysis::maxamp::{
    largest_theta_at_confidence, maximize_goal, ConfidenceKeys, Goal, MaxAmpReport, MaxAmpSettings,
    Model, Objective, Status, Target,
};
use raygait::analysis::space::{GaitSpace, SpaceSpec};
use raygait::model::gait::{Gait, GaitDeg};
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet};
use raygait::request::Fin;
use raygait::request::FlowSpec;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct MaxampArgs {
    #[command(flatten)]
    input: Fin,
    /// Region file of failure-strain limits.
    #[arg(long)]
    regions: PathBuf,
    /// Level k: every link's peak strain must stay at most mean - k*SD of
    /// its region.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    level: f64,
    /// The point whose peak-to-peak vertical displacement is maximized:
    /// `tip` (the margin joint with the largest rest x) or `station:C`
    /// (chord fraction C along the margin).
    #[arg(long, default_value = "tip")]
    target: String,
    /// What to maximize within the limits: `amplitude` (at the target),
    /// or, from the first-order hydro estimate (needs --speed and
    /// --frequency), `thrust`, `efficiency` or `thrust-per-power`.
    #[arg(long, default_value = "amplitude")]
    objective: String,
    #[command(flatten)]
    flow: FlowSpec,
    /// A gait to measure the headroom of (a `raygait fit --json` output, or
    /// JSON/TOML with the gait keys): its Nc, Ns, phase and up:down flap
    /// ratio are fixed, theta_max is searched, and the report adds how much
    /// larger its flap can be.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["fix", "free", "delta_ratio"])]
    gait: Option<PathBuf>,
    /// Fixed inputs, e.g. `nc=0.2,ns=0.1` (names theta_max, nc, ns, delta,
    /// phase, or theta_max_deg, delta_deg; theta_max and delta in degrees,
    /// phase in cycles). Unless fixed or freed, delta is 0.
    #[arg(long, allow_hyphen_values = true)]
    fix: Option<String>,
    /// Bounds of free inputs, e.g. `theta_max=0:5,nc=0:1.5` (names and
    /// units as --fix). Unless given: theta_max 0:10, nc 0:2.5, ns -1:1,
    /// delta -10:10 (as fit).
    #[arg(long, allow_hyphen_values = true)]
    bounds: Option<String>,
    /// Inputs to free beyond theta_max, nc, ns (e.g. `delta`).
    #[arg(long, value_delimiter = ',')]
    free: Vec<String>,
    /// Tie delta to theta_max: delta = RATIO * theta_max (a fixed up:down
    /// flap ratio (1 + RATIO)/(1 - RATIO)).
    #[arg(long, allow_hyphen_values = true)]
    delta_ratio: Option<f64>,
    /// Confidence P (0 < P < 1): the largest amplitude whose probability
    /// that every link holds is at least P, each region's failure strain
    /// Normal(mean, SD) and, when --gait is a `fit --json` file with
    /// `gait_covariance`, the gait uncertain too. theta_max must be the only
    /// free input (--gait, or --fix the others). Instead of --level.
    #[arg(long, value_name = "P", conflicts_with_all = ["level", "objective", "free"])]
    confidence: Option<f64>,
    /// Samples per cycle.
    #[arg(long, default_value_t = 100)]
    steps: usize,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
    /// Exit with code 3 unless the status is `solved`.
    #[arg(long)]
    strict: bool,
}

/// How much larger a given gait's flap can be (`maxamp --gait`): the
/// keys `maxamp --json` adds beside the report's own, whose
/// `binding_region` names the region that stops the flap growing.
#[derive(Serialize)]
struct Headroom {
    /// The given gait (degrees, cycles).
    given_gait: GaitDeg,
    /// Its peak-to-peak amplitude at the target (mm).
    given_amplitude_mm: f64,
    /// (largest feasible / given - 1) x 100: negative when the given gait
    /// is over its limits.
    headroom_percent: f64,
    /// Largest feasible minus given amplitude (mm).
    headroom_mm: f64,
}

/// What `maxamp --json` prints: the report's keys, and with `--gait` the
/// headroom keys.
#[derive(Serialize)]
struct MaxampJson<'a> {
    #[serde(flatten)]
    report: &'a MaxAmpReport,
    #[serde(flatten)]
    headroom: Option<Headroom>,
}

/// What `maxamp --confidence --json` prints: the report's keys, the
/// confidence keys and with `--gait` the headroom keys.
#[derive(Serialize)]
struct ConfidenceJson<'a> {
    #[serde(flatten)]
    report: &'a MaxAmpReport,
    #[serde(flatten)]
    confidence: ConfidenceKeys<'a>,
    #[serde(flatten)]
    headroom: Option<Headroom>,
}

/// The headroom of gait `g` against the largest feasible amplitude
/// `largest_mm` at the model's target.
fn headroom(
    skel: &raygait::Skeleton,
    model: &Model,
    steps: usize,
    g: GaitDeg,
    largest_mm: f64,
) -> anyhow::Result<Headroom> {
    let mut ws = Workspace::uniform(skel, steps, EvalOptions::default())?;
    evaluate(skel, &mut ws, &Gait::from(g))?;
    let (given, _, _) = model.amplitude(&ws);
    if given <= 0.0 {
        anyhow::bail!(
            "the gait of --gait does not flap (amplitude {given} mm at the target): its headroom in percent is undefined"
        );
    }
    Ok(Headroom {
        given_gait: g,
        given_amplitude_mm: given,
        headroom_percent: 100.0 * (largest_mm / given - 1.0),
        headroom_mm: largest_mm - given,
    })
}

/// The space of `--gait`: the gait's Nc, Ns, phase and delta/theta_max fixed.
fn gait_space(g: &GaitDeg, bounds: &str) -> anyhow::Result<SpaceSpec> {
    let ratio = super::gait::delta_ratio(g)?;
    let fix = format!("nc={},ns={},phase={}", g.nc, g.ns, g.phase);
    Ok(super::space::space_spec(&fix, bounds, &[], Some(ratio))?)
}

/// `maxamp --confidence P`: the largest amplitude with probability at
/// least `p` of holding, and with `--gait` the headroom of that gait.
fn confidence(
    a: &MaxampArgs,
    p: f64,
    model: &Model,
    space: &GaitSpace,
    settings: &MaxAmpSettings,
    given: Option<GaitDeg>,
) -> anyhow::Result<ExitCode> {
    let skel = model.skeleton();
    let cov = match &a.gait {
        Some(path) => super::gait::read_gait_covariance(path)?,
        None => None,
    };
    let cov = cov.unwrap_or_else(|| vec![vec![0.0; 5]; 5]);
    let fs = FeasibilitySettings::default();
    let sol = largest_theta_at_confidence(model, space, &cov, p, settings, &fs)?;
    super::warn_domain(skel, &sol.result.gait);
    let report = sol.result.report(model, space, settings);
    let headroom = given
        .map(|g| headroom(skel, model, a.steps, g, report.amplitude_mm))
        .transpose()?;
    if a.json {
        let json = ConfidenceJson {
            report: &report,
            confidence: sol.keys(),
            headroom,
        };
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!("{}", sol.human(model));
        if let Some(h) = &headroom {
            println!(
                "headroom over the given gait ({:.2} mm): {:+.1}% ({:+.2} mm) at probability {p}",
                h.given_amplitude_mm, h.headroom_percent, h.headroom_mm
            );
        }
    }
    let solved = sol.result.status == Status::Solved;
    Ok(if a.strict && !solved {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}

/// Runs `maxamp`.
pub fn run(a: MaxampArgs) -> anyhow::Result<ExitCode> {
    let (skel, _) = load(&a.input)?;
    let set = RegionSet::read(&a.regions)?;
    let limits = Limits::new(&skel, &set, a.level)?;
    let target = Target::parse(&a.target)?;
    let model = Model::new(&skel, &limits, target)?;
    let bounds = a.bounds.as_deref().unwrap_or("");
    let given = a.gait.as_deref().map(super::gait::read_gait).transpose()?;
    let spec = match &given {
        Some(g) => gait_space(g, bounds)?,
        None => super::space::space_spec(
            a.fix.as_deref().unwrap_or(""),
            bounds,
            &a.free,
            a.delta_ratio,
        )?,
    };
    let space = spec.space()?;
    let settings = MaxAmpSettings {
        steps: a.steps,
        ..MaxAmpSettings::default()
    };
    if let Some(p) = a.confidence {
        return confidence(&a, p, &model, &space, &settings, given);
    }
    let objective = Objective::parse(&a.objective)?;
    if given.is_some() && objective != Objective::Amplitude {
        anyhow::bail!(
            "--gait measures the amplitude headroom of a gait: use it with --objective amplitude"
        );
    }
    let mut goal = Goal::new(&model, objective, a.flow.flow(), a.steps)?;
    let result = maximize_goal(&mut goal, &space, &settings)?;
    super::warn_domain(&skel, &result.gait);
    let report = result.report(&model, &space, &settings);
    let headroom = given
        .map(|g| headroom(&skel, &model, a.steps, g, report.amplitude_mm))
        .transpose()?;
    if a.json {
        let json = MaxampJson {
            report: &report,
            headroom,
        };
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!("{}", report.human(&model));
        if let Some(h) = &headroom {
            let bound = match (&report.binding_region, report.binding_bounds.as_slice()) {
                (Some(r), _) => format!("region {r} binds"),
                (None, []) => "no limit binds".to_string(),
                (None, b) => format!("bound {} binds", b.join(", ")),
            };
            println!(
                "headroom over the given gait ({:.2} mm): {:+.1}% ({:+.2} mm); {bound}",
                h.given_amplitude_mm, h.headroom_percent, h.headroom_mm
            );
        }
    }
    if a.strict && result.status != Status::Solved {
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}
