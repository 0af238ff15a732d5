//! `raygait simulate`: one gait on one skeleton.

use clap::Args;
use raygait::gait::Gait;
use raygait::io::write_atomic;
use raygait::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::regions::{Limits, RegionSet, Verdict};
use raygait::report::{links_csv, positions_csv, SimulateJson, SimulateSummary};
use raygait::skeleton::{read_skeleton, SkeletonOptions};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct SkeletonInput {
    /// Joint table CSV (`radial,joint,x,y,z`, mm).
    #[arg(long)]
    pub skeleton: PathBuf,
    /// Largest |rest z| (mm) flattened with a warning; larger is refused.
    /// Default: 1% of the chord.
    #[arg(long)]
    pub max_rest_z: Option<f64>,
}

#[derive(Args)]
pub struct SimulateArgs {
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
    /// Region file of failure-strain limits: adds the feasibility verdict.
    #[arg(long)]
    regions: Option<PathBuf>,
    /// Level k: a link is within its limit when its peak strain is at most
    /// mean - k*SD of its region.
    #[arg(
        long,
        default_value_t = 0.0,
        allow_hyphen_values = true,
        requires = "regions"
    )]
    level: f64,
}

/// Reads the skeleton named by the arguments, printing any warnings.
pub fn load(a: &SkeletonInput) -> anyhow::Result<(raygait::Skeleton, Vec<String>)> {
    let (skel, warnings) = read_skeleton(
        &a.skeleton,
        SkeletonOptions {
            max_rest_z: a.max_rest_z,
        },
    )?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    Ok((skel, warnings))
}

/// Runs `simulate`.
pub fn run(a: SimulateArgs) -> anyhow::Result<ExitCode> {
    let (skel, _) = load(&a.input)?;
    let gait = Gait::from_degrees(a.theta_max, a.nc, a.ns, a.delta, a.phase);
    let opts = EvalOptions {
        derivatives: false,
        record: a.positions_csv.is_some(),
    };
    let mut ws = Workspace::uniform(&skel, a.steps, opts)?;
    evaluate(&skel, &mut ws, &gait)?;
    let summary = SimulateSummary::new(&skel, &ws, &gait);
    let verdict = match &a.regions {
        Some(path) => {
            let set = RegionSet::read(path)?;
            let limits = Limits::new(&skel, &set, a.level)?;
            Some(Verdict::new(&skel, &ws, &set, &limits))
        }
        None => None,
    };
    if let Some(p) = &a.links_csv {
        write_atomic(p, links_csv(&skel, &ws).as_bytes())?;
    }
    if let Some(p) = &a.positions_csv {
        write_atomic(p, positions_csv(&skel, &ws).as_bytes())?;
    }
    if a.json {
        let json = SimulateJson {
            summary: &summary,
            verdict: verdict.as_ref(),
        };
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!("{}", summary.human());
        if let Some(v) = &verdict {
            println!("{}", v.human());
        }
    }
    Ok(ExitCode::SUCCESS)
}
