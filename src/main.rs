//! The `raygait` command line: parses arguments, calls the library, prints,
//! and maps errors to exit codes (0 success, 1 input refused, 2 usage,
//! 3 solver did not succeed when a hard failure was asked for).

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use raygait::gait::Gait;
use raygait::io::write_atomic;
use raygait::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::report::{links_csv, positions_csv, SimulateSummary};
use raygait::skeleton::{read_skeleton, SkeletonOptions};
use raygait::synth::{self, Planform, SynthParams};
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
    /// Simulate one gait on a skeleton: joint trajectories and link strains.
    Simulate(SimulateArgs),
    /// Run a study described in a problem TOML file.
    Run {
        /// The problem file.
        problem: PathBuf,
    },
    /// Skeleton tools.
    #[command(subcommand)]
    Skeleton(SkeletonCmd),
}

#[derive(Args)]
struct SkeletonInput {
    /// Joint table CSV (`radial,joint,x,y,z`, mm).
    #[arg(long)]
    skeleton: PathBuf,
    /// Largest |rest z| (mm) flattened with a warning; larger is refused.
    /// Default: 1% of the chord.
    #[arg(long)]
    max_rest_z: Option<f64>,
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    input: SkeletonInput,
    /// Amplitude of oscillation theta_max (degrees).
    #[arg(long, allow_hyphen_values = true)]
    theta_max: f64,
    /// Chord-wise travelling wave number Nc.
    #[arg(long, allow_hyphen_values = true)]
    nc: f64,
    /// Span-wise travelling wave number Ns.
    #[arg(long, allow_hyphen_values = true)]
    ns: f64,
    /// Asymmetric shift delta (degrees).
    #[arg(long, allow_hyphen_values = true)]
    delta: f64,
    /// Phase offset (cycles).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    phase: f64,
    /// Samples per cycle.
    #[arg(long, default_value_t = 100)]
    steps: usize,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
    /// Write `radial,joint,peak_strain,rest_length_mm,area_mm2`.
    #[arg(long)]
    links_csv: Option<PathBuf>,
    /// Write `step,radial,joint,x,y,z`.
    #[arg(long)]
    positions_csv: Option<PathBuf>,
}

#[derive(Subcommand)]
enum SkeletonCmd {
    /// Generate a synthetic skeleton (see `data/skeletons/*.csv` headers).
    Synth(SynthArgs),
    /// Read, validate and describe a skeleton.
    Info(SkeletonInput),
}

#[derive(Args)]
struct SynthArgs {
    /// Start from a species preset; other flags override its values.
    #[arg(long, value_parser = ["cownose", "atlantic"])]
    preset: String,
    /// Planform shape.
    #[arg(long)]
    planform: Option<Planform>,
    /// Span, midline to tip (mm).
    #[arg(long)]
    span: Option<f64>,
    /// Chord (mm).
    #[arg(long)]
    chord: Option<f64>,
    /// Fin root x (mm).
    #[arg(long)]
    root_x: Option<f64>,
    /// Chord fraction of the tip (rhomboid).
    #[arg(long)]
    tip_v: Option<f64>,
    /// Number of radials R.
    #[arg(long)]
    radials: Option<usize>,
    /// Joint-line spacing (mm).
    #[arg(long)]
    segment_length: Option<f64>,
    /// Joint-line angle alpha (degrees).
    #[arg(long, allow_hyphen_values = true)]
    irjp_alpha: Option<f64>,
    /// Joint-line convergence gamma.
    #[arg(long, allow_hyphen_values = true)]
    irjp_gamma: Option<f64>,
    /// Chord fraction of the joint-line pivot.
    #[arg(long)]
    irjp_pivot_v: Option<f64>,
    /// Output CSV file.
    #[arg(long)]
    out: PathBuf,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Simulate(a) => simulate(a),
        Command::Run { problem } => {
            let lp = raygait::problem::load_problem(&problem)?;
            for line in raygait::problem::run_problem(&lp)? {
                println!("{line}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Skeleton(SkeletonCmd::Synth(a)) => skeleton_synth(a),
        Command::Skeleton(SkeletonCmd::Info(a)) => {
            let (skel, warnings) = load(&a)?;
            for w in warnings {
                eprintln!("warning: {w}");
            }
            println!(
                "{}: R = {}, S = {}, {} joints, {} links, chord {:.2} mm, span {:.2} mm, link area {:.0} mm^2",
                a.skeleton.display(),
                skel.radials(),
                skel.max_segments(),
                (1..=skel.radials()).map(|r| skel.segments(r) + 1).sum::<usize>(),
                skel.links().len(),
                skel.chord(),
                skel.span(),
                skel.link_area()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn load(a: &SkeletonInput) -> anyhow::Result<(raygait::Skeleton, Vec<String>)> {
    Ok(read_skeleton(
        &a.skeleton,
        SkeletonOptions {
            max_rest_z: a.max_rest_z,
        },
    )?)
}

fn simulate(a: SimulateArgs) -> anyhow::Result<ExitCode> {
    let (skel, warnings) = load(&a.input)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let gait = Gait::from_degrees(a.theta_max, a.nc, a.ns, a.delta, a.phase);
    let opts = EvalOptions {
        derivatives: false,
        record: a.positions_csv.is_some(),
    };
    let mut ws = Workspace::uniform(&skel, a.steps, opts)?;
    evaluate(&skel, &mut ws, &gait)?;
    let summary = SimulateSummary::new(&skel, &ws, &gait);
    if let Some(p) = &a.links_csv {
        write_atomic(p, links_csv(&skel, &ws).as_bytes())?;
    }
    if let Some(p) = &a.positions_csv {
        write_atomic(p, positions_csv(&skel, &ws).as_bytes())?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!("{}", summary.human());
    }
    Ok(ExitCode::SUCCESS)
}

fn skeleton_synth(a: SynthArgs) -> anyhow::Result<ExitCode> {
    let mut p = match a.preset.as_str() {
        "cownose" => SynthParams::cownose(),
        _ => SynthParams::atlantic(),
    };
    let mut command = format!("raygait skeleton synth --preset {}", a.preset);
    macro_rules! set {
        ($field:ident, $flag:literal) => {
            if let Some(v) = a.$field {
                p.$field = v;
                command.push_str(&format!(concat!(" --", $flag, " {}"), v));
            }
        };
    }
    if let Some(v) = a.planform {
        p.planform = v;
        command.push_str(&format!(
            " --planform {}",
            if v == Planform::Rhomboid {
                "rhomboid"
            } else {
                "ellipse"
            }
        ));
    }
    set!(span, "span");
    set!(chord, "chord");
    set!(root_x, "root-x");
    set!(tip_v, "tip-v");
    set!(radials, "radials");
    set!(segment_length, "segment-length");
    if let Some(v) = a.irjp_alpha {
        p.irjp_alpha_deg = v;
        command.push_str(&format!(" --irjp-alpha {v}"));
    }
    set!(irjp_gamma, "irjp-gamma");
    set!(irjp_pivot_v, "irjp-pivot-v");
    let name = a
        .out
        .file_stem()
        .map_or_else(|| "skeleton".into(), |s| s.to_string_lossy().into_owned());
    command.push_str(&format!(" --out {}", a.out.display()));
    let skel = synth::generate(&p)?;
    let text = skel.to_csv(&synth::header(&p, &name, &command));
    write_atomic(&a.out, text.as_bytes()).with_context(|| "writing the skeleton")?;
    println!(
        "wrote {}: R = {}, S = {}, {} links, chord {:.1} mm, span {:.1} mm",
        a.out.display(),
        skel.radials(),
        skel.max_segments(),
        skel.links().len(),
        skel.chord(),
        skel.span()
    );
    Ok(ExitCode::SUCCESS)
}
