//! `raygait envelope`: sweeps, `envelope merge` and `envelope query`.

use super::progress::with_bar;
use clap::{Args, Subcommand};
use raygait::analysis::envelope::{Demand, Envelope, EnvelopeSetup, Shard, Study};
use raygait::analysis::maxamp::{Objective, Param, Target};
use raygait::model::gait::GaitDeg;
use raygait::request::FlowSpec;
use raygait::studies::envelope;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct EnvelopeArgs {
    #[command(subcommand)]
    cmd: Option<EnvelopeCmd>,
    #[command(flatten)]
    sweep: SweepArgs,
}

#[derive(Subcommand)]
enum EnvelopeCmd {
    /// Join the shard files of one envelope (from `--shard i/n` runs) into
    /// the whole envelope and its outputs.
    Merge(MergeArgs),
    /// Answer from a saved envelope, without simulating: the largest
    /// theta_max and amplitude at a point (and whether a gait is feasible),
    /// or, without a point, the region that reaches a demand.
    Query(QueryArgs),
}

#[derive(Args)]
struct SweepArgs {
    /// Joint table CSV (`radial,joint,x,y,z`, mm).
    #[arg(long, required = true)]
    skeleton: Option<PathBuf>,
    /// Largest |rest z| (mm) flattened with a warning. Default: 1% of the chord.
    #[arg(long)]
    max_rest_z: Option<f64>,
    /// Region file of failure-strain limits.
    #[arg(long, required = true)]
    regions: Option<PathBuf>,
    /// X axis `NAME:FROM:TO:N` (nc, ns or delta; delta in degrees).
    #[arg(long, default_value = "nc:0:2:41", allow_hyphen_values = true)]
    x: String,
    /// Y axis `NAME:FROM:TO:N`.
    #[arg(long, default_value = "ns:0:1:21", allow_hyphen_values = true)]
    y: String,
    /// Level k: limits are mean - k*SD of each region.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    level: f64,
    /// `tip` or `station:C`.
    #[arg(long, default_value = "tip")]
    target: String,
    /// What each cell maximizes within the limits: `amplitude` (at the
    /// target), or, from the first-order hydro estimate (needs --speed and
    /// --frequency), `thrust`, `efficiency` or `thrust-per-power`.
    #[arg(long, default_value = "amplitude")]
    objective: String,
    #[command(flatten)]
    flow: FlowSpec,
    /// A gait (a `raygait fit --json` output, or JSON/TOML with the gait
    /// keys) whose inputs that are not axes are kept in every cell: its Nc
    /// or Ns, its phase, and, unless delta is an axis, its up:down flap
    /// ratio. Its theta_max is the default contour.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["fix", "delta_ratio"])]
    gait: Option<PathBuf>,
    /// Values of the inputs that are not axes, e.g. `delta=0.5` or `ns=0.2`
    /// (names as maxamp --fix; degrees for delta; `phase` in cycles).
    /// Unless given, 0.
    #[arg(long, allow_hyphen_values = true)]
    fix: Option<String>,
    /// Tie delta to theta_max in every cell: delta = RATIO * theta_max.
    #[arg(long, allow_hyphen_values = true)]
    delta_ratio: Option<f64>,
    /// Bounds of theta_max (deg), e.g. `theta_max=0:5`. Unless given, 0:10.
    #[arg(long, allow_hyphen_values = true)]
    bounds: Option<String>,
    /// Whose Table 1 gait to mark: cownose, atlantic or both. Default: from
    /// the region file's `species`.
    #[arg(long)]
    species: Option<String>,
    /// theta_max (deg) of the feasible-boundary contour. Default: the
    /// marked species' Table 1 theta_max.
    #[arg(long)]
    contour_theta_max: Option<f64>,
    /// Samples per cycle.
    #[arg(long, default_value_t = 100)]
    steps: usize,
    /// Scan step in theta_max (deg).
    #[arg(long, default_value_t = 0.25)]
    scan_step: f64,
    /// Tolerance on theta_max (deg).
    #[arg(long, default_value_t = 1e-4)]
    theta_tol: f64,
    /// Output folder.
    #[arg(long, default_value = "out/envelope")]
    out: PathBuf,
    /// Compute one slice `I/N` of the cells (1 <= I <= N), for job arrays;
    /// join the slices with `raygait envelope merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

#[derive(Args)]
struct MergeArgs {
    /// The shard files (`envelope.shard-I-of-N.json`).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "out/envelope")]
    out: PathBuf,
}

#[derive(Args)]
struct QueryArgs {
    /// An `envelope.json` (a whole envelope: merge shard files first).
    envelope: PathBuf,
    /// Nc at the point (when Nc is an axis).
    #[arg(long, allow_hyphen_values = true)]
    nc: Option<f64>,
    /// Ns at the point (when Ns is an axis).
    #[arg(long, allow_hyphen_values = true)]
    ns: Option<f64>,
    /// delta (deg) at the point (when delta is an axis).
    #[arg(long, allow_hyphen_values = true)]
    delta: Option<f64>,
    /// A gait's theta_max (deg) to check at the point.
    #[arg(long, conflicts_with = "amplitude", allow_hyphen_values = true)]
    theta_max: Option<f64>,
    /// A required amplitude (mm): checked at the point, or, without a point,
    /// the region that reaches it.
    #[arg(long, conflicts_with = "value", allow_hyphen_values = true)]
    amplitude: Option<f64>,
    /// A required value of the envelope's objective, in its unit (thrust N,
    /// efficiency, thrust per power N/W; mm for the amplitude): checked at
    /// the point, or, without a point, the region that reaches it.
    #[arg(long, conflicts_with = "theta_max", allow_hyphen_values = true)]
    value: Option<f64>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `envelope` and its subcommands.
pub fn run(a: EnvelopeArgs) -> anyhow::Result<ExitCode> {
    match a.cmd {
        Some(EnvelopeCmd::Merge(m)) => merge(m),
        Some(EnvelopeCmd::Query(q)) => query(q),
        None => sweep(a.sweep),
    }
}

fn sweep(a: SweepArgs) -> anyhow::Result<ExitCode> {
    let (Some(skeleton), Some(regions)) = (a.skeleton, a.regions) else {
        anyhow::bail!("--skeleton and --regions are required for a sweep");
    };
    let bounds = a.bounds.as_deref().unwrap_or("");
    let given = a.gait.as_deref().map(super::gait::read_gait).transpose()?;
    let (fix, delta_ratio) = match &given {
        Some(g) => gait_fix(g, &a.x, &a.y)?,
        None => (a.fix.clone().unwrap_or_default(), a.delta_ratio),
    };
    let spec = super::space::space_spec(&fix, bounds, &[], delta_ratio)?;
    let mut setup = EnvelopeSetup::new(skeleton, regions);
    setup.max_rest_z = a.max_rest_z;
    setup.level = a.level;
    setup.target = Target::parse(&a.target)?;
    setup.objective = Objective::parse(&a.objective)?;
    setup.flow = a.flow.flow();
    setup.x = a.x;
    setup.y = a.y;
    setup.fix = spec.fix;
    setup.bounds = spec.bounds;
    setup.delta_ratio = delta_ratio;
    setup.species = a.species;
    setup.contour_theta_max_deg = a.contour_theta_max.or(given.map(|g| g.theta_max_deg));
    setup.steps = a.steps;
    setup.scan_step_deg = a.scan_step;
    setup.theta_tol_deg = a.theta_tol;
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    let study = Study::new(&setup, std::path::Path::new("."))?;
    for w in &study.warnings {
        eprintln!("warning: {w}");
    }
    let outcome = with_bar("cells", |progress| {
        envelope::run(&study, &a.out, shard, a.threads, progress)
    })?;
    for n in &outcome.notes {
        eprintln!("note: {n}");
    }
    warn_curled(&outcome.envelope, study.skel.max_segments());
    let c = &outcome.envelope.config;
    println!(
        "envelope: {} x {} cells over {} x {}{}; {} computed, {} resumed from the checkpoint",
        c.x.n,
        c.y.n,
        c.x.param.name(),
        c.y.param.name(),
        shard.map_or(String::new(), |s| format!(
            " (shard {}/{})",
            s.index, s.count
        )),
        outcome.computed,
        outcome.resumed
    );
    println!("{}", best_line(&outcome.envelope));
    for p in &outcome.written {
        super::wrote(p);
    }
    Ok(ExitCode::SUCCESS)
}

/// One warning, with a count, when cells' best gaits curl the margin of
/// the skeleton's `s` segments past 90 deg (the domain warning of
/// `simulate`, `hydro`, `fit` and `maxamp`).
fn warn_curled(env: &Envelope, s: usize) {
    let n = env.curled_cells(s);
    if n > 0 {
        eprintln!(
            "warning: in {n} of {} cells the best gait curls the margin past 90 deg (S = {s} segments x (theta_max + |delta|)); there the fin folds over itself and the model's shapes and strains are not physical",
            env.cells.len()
        );
    }
}

/// `--fix` and `--delta-ratio` of `--gait`: the gait's inputs that are not
/// axes (`x`, `y` as `NAME:FROM:TO:N`), its phase, and its delta/theta_max
/// unless delta is an axis.
fn gait_fix(g: &GaitDeg, x: &str, y: &str) -> anyhow::Result<(String, Option<f64>)> {
    let axis = |s: &str| Param::from_name(s.split(':').next().unwrap_or(""));
    let axes = [axis(x), axis(y)];
    let mut fix = vec![format!("phase={}", g.phase)];
    for (p, v) in [(Param::Nc, g.nc), (Param::Ns, g.ns)] {
        if !axes.contains(&Some(p)) {
            fix.push(format!("{}={v}", p.name()));
        }
    }
    let ratio = if axes.contains(&Some(Param::Delta)) {
        None
    } else {
        Some(raygait::request::maxamp::delta_ratio(g)?)
    };
    Ok((fix.join(","), ratio))
}

/// The cell with the best value of the objective (the largest amplitude
/// by default), in words.
fn best_line(env: &Envelope) -> String {
    let c = &env.config;
    let hydro = c.objective.is_hydro();
    let best = env
        .cells
        .iter()
        .filter_map(|cell| {
            let (v, t) = if hydro {
                (cell.best_value?, cell.theta_at_best_deg?)
            } else {
                (cell.max_amplitude_mm?, cell.theta_at_max_amplitude_deg?)
            };
            Some((v, t, cell))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let what = if hydro {
        format!("best {}", c.objective.name())
    } else {
        "largest amplitude".to_string()
    };
    let (digits, unit) = if hydro {
        (4, c.objective.unit())
    } else {
        (2, "mm")
    };
    match best {
        Some((v, t, cell)) => format!(
            "{what} {} at {} = {}, {} = {} (theta_max {t:.4} deg, binding {})",
            format!("{v:.digits$} {unit}").trim_end(),
            c.x.param.name(),
            cell.x,
            c.y.param.name(),
            cell.y,
            cell.binding_region.as_deref().unwrap_or("none")
        ),
        None => "no cell has a feasible gait".into(),
    }
}

fn merge(a: MergeArgs) -> anyhow::Result<ExitCode> {
    let env = raygait::io::envelope::merge(&a.files)?;
    let written = envelope::write_outputs(&env, &a.out)?;
    println!(
        "merged {} shard files: {} cells",
        a.files.len(),
        env.cells.len()
    );
    println!("{}", best_line(&env));
    for p in &written {
        super::wrote(p);
    }
    Ok(ExitCode::SUCCESS)
}

fn query(a: QueryArgs) -> anyhow::Result<ExitCode> {
    let env = Envelope::read(&a.envelope)?;
    env.check_whole(&a.envelope)?;
    let c = &env.config;
    let given = [
        (Param::Nc, a.nc),
        (Param::Ns, a.ns),
        (Param::Delta, a.delta),
    ];
    let axes = [c.x.param, c.y.param];
    for (p, v) in &given {
        if v.is_some() && !axes.contains(p) {
            anyhow::bail!(
                "--{} is not an axis of {}: its axes are {} and {}",
                p.name(),
                a.envelope.display(),
                c.x.param.name(),
                c.y.param.name()
            );
        }
    }
    let value = |p: Param| given.iter().find(|g| g.0 == p).and_then(|g| g.1);
    let (xv, yv) = (value(c.x.param), value(c.y.param));
    let demand = match (a.theta_max, a.amplitude, a.value) {
        (Some(t), _, _) => Some(Demand::ThetaMax(t)),
        (None, Some(m), _) => Some(Demand::Amplitude(m)),
        (None, None, Some(v)) => Some(Demand::Value(v)),
        (None, None, None) => None,
    };
    match (xv, yv) {
        (Some(x), Some(y)) => {
            let ans = env.forward(x, y, demand)?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&ans.to_json_value())?);
            } else {
                println!("{}", ans.human());
            }
        }
        (None, None) => {
            let Some(d) = demand else {
                anyhow::bail!(
                    "give a point (--{} and --{}) or a demand (--amplitude MM, --theta-max DEG or --value V)",
                    c.x.param.name(),
                    c.y.param.name()
                );
            };
            let ans = env.inverse(d)?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&ans)?);
            } else {
                println!("{}", ans.human());
            }
        }
        _ => anyhow::bail!(
            "a point needs both --{} and --{}",
            c.x.param.name(),
            c.y.param.name()
        ),
    }
    Ok(ExitCode::SUCCESS)
}
