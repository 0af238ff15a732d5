//! `raygait simulate`: one gait on one skeleton.

use clap::{Args, ValueEnum};
use raygait::analysis::feasibility::{
    feasible_probability, Feasibility, FeasibilitySettings, GaitUncertainty,
};
use raygait::analysis::report::{SimulateJson, SimulateSummary};
use raygait::io::report::{links_csv, links_csv_with_regions, positions_csv};
use raygait::io::skeleton::read_skeleton;
use raygait::io::write_atomic;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet, Verdict};
use raygait::model::skeleton::SkeletonOptions;
use raygait::plot::deformed::{DeformedFin, DEFORMED_PHASES};
use raygait::plot::strainmap::{ColorBy, StrainMap};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct SkeletonInput {
    /// Joint table CSV (`radial,joint,x,y,z`, mm).
    #[arg(long)]
    pub skeleton: PathBuf,
    /// Largest |rest z| (mm) flattened with a warning; larger is refused.
    /// Default: 1% of the chord.
    #[arg(long, allow_hyphen_values = true)]
    pub max_rest_z: Option<f64>,
    /// Radials that cross each other in the rest pose are a warning, not an
    /// error.
    #[arg(long)]
    pub allow_crossing_radials: bool,
}

#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    input: SkeletonInput,
    #[command(flatten)]
    gait: super::gait::GaitInput,
    /// Samples per cycle.
    #[arg(long, default_value_t = 100)]
    steps: usize,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
    /// Write `radial,joint,peak_strain,rest_length_mm,area_mm2`; with
    /// --regions also `region,limit,share_of_limit,failure_probability`.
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
    /// Draw the planform strain map to BASE.svg and BASE.png.
    #[arg(long, alias = "strain-map", value_name = "BASE")]
    plot: Option<PathBuf>,
    /// What colours the strain map: peak strain, its share of the regional
    /// limit, or the probability that it exceeds its region's
    /// Normal(mean, SD) failure strain (both need --regions).
    #[arg(long, value_enum, default_value_t = ColorArg::Strain)]
    color_by: ColorArg,
    /// Draw the fin deformed at phases 0, 1/3 and 2/3 of the cycle to
    /// BASE.svg and BASE.png.
    #[arg(long, alias = "deformed", value_name = "BASE")]
    plot_deformed: Option<PathBuf>,
    /// Write a VTK time series for ParaView into DIR (fin.pvd plus one .vtp
    /// per sample, strain as cell data on the links).
    #[arg(long, value_name = "DIR")]
    vtk: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ColorArg {
    /// Peak strain (percent).
    Strain,
    /// Peak strain / regional limit.
    Share,
    /// Probability the link fails: Phi((peak - mean) / SD) of its region,
    /// the gait exact.
    FailureProbability,
}

impl From<ColorArg> for ColorBy {
    fn from(c: ColorArg) -> ColorBy {
        match c {
            ColorArg::Strain => ColorBy::Strain,
            ColorArg::Share => ColorBy::Share,
            ColorArg::FailureProbability => ColorBy::FailureProbability,
        }
    }
}

/// Reads the skeleton named by the arguments, printing any warnings.
pub fn load(a: &SkeletonInput) -> anyhow::Result<(raygait::Skeleton, Vec<String>)> {
    let (skel, warnings) = read_skeleton(
        &a.skeleton,
        SkeletonOptions {
            max_rest_z: a.max_rest_z,
            allow_crossing: a.allow_crossing_radials,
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
    let gd = a.gait.gait_deg()?;
    let gait = raygait::model::gait::Gait::from(gd);
    let color_by = ColorBy::from(a.color_by);
    if color_by == ColorBy::Share && a.regions.is_none() {
        anyhow::bail!("--color-by share colours by strain / regional limit: give --regions FILE");
    }
    if color_by == ColorBy::FailureProbability && a.regions.is_none() {
        anyhow::bail!(
            "--color-by failure-probability needs each region's failure strain: give --regions FILE"
        );
    }
    let opts = EvalOptions {
        derivatives: false,
        record: a.positions_csv.is_some() || a.vtk.is_some(),
    };
    let mut ws = Workspace::uniform(&skel, a.steps, opts)?;
    super::warn_domain(&skel, &gait);
    evaluate(&skel, &mut ws, &gait)?;
    let summary = SimulateSummary::new(&skel, &ws, &gait);
    let regions = match &a.regions {
        Some(path) => {
            let set = RegionSet::read(path)?;
            let limits = Limits::new(&skel, &set, a.level)?;
            let verdict = Verdict::new(&skel, &ws, &limits);
            Some((set, limits, verdict))
        }
        None => None,
    };
    if let Some(p) = &a.links_csv {
        let text = match &regions {
            Some((set, limits, verdict)) => {
                links_csv_with_regions(&skel, &ws, set, limits, verdict)
            }
            None => links_csv(&skel, &ws),
        };
        write_atomic(p, text.as_bytes())?;
        super::wrote(p);
    }
    if let Some(p) = &a.positions_csv {
        write_atomic(p, positions_csv(&skel, &ws).as_bytes())?;
        super::wrote(p);
    }
    let name = a
        .input
        .skeleton
        .file_stem()
        .map_or_else(|| "fin".into(), |s| s.to_string_lossy().into_owned());
    let inputs = format!(
        "theta_max {} deg, Nc {}, Ns {}, delta {} deg",
        gd.theta_max_deg, gd.nc, gd.ns, gd.delta_deg
    );
    if let Some(base) = &a.plot {
        let map = StrainMap::new(
            &skel,
            &ws,
            regions.as_ref().map(|(s, l, _)| (s, l)),
            color_by,
            &format!("{name}: {inputs}"),
        )?;
        map.save(base)?.iter().for_each(|p| super::wrote(p));
    }
    if let Some(base) = &a.plot_deformed {
        let fin = DeformedFin::new(&skel, &gait, &DEFORMED_PHASES, &format!("{name}: {inputs}"))?;
        fin.save(base)?.iter().for_each(|p| super::wrote(p));
    }
    if let Some(dir) = &a.vtk {
        let limits = regions.as_ref().map(|(_, l, _)| l);
        let (_, warnings) = raygait::io::vtk::write_series(dir, &skel, &ws, limits)?;
        for w in warnings {
            eprintln!("warning: {w}");
        }
        super::wrote(dir);
    }
    let verdict = regions.as_ref().map(|(_, _, v)| v);
    let feasibility = match &regions {
        Some((set, _, _)) => Some(feasibility(&skel, &a, gait, set)?),
        None => None,
    };
    if a.json {
        let json = SimulateJson {
            summary: &summary,
            verdict,
            feasibility: feasibility.as_ref(),
        };
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!("{}", summary.human());
        if let Some(v) = verdict {
            println!("{}", v.human());
        }
        if let Some(f) = &feasibility {
            println!("{}", f.human());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The probability that the gait holds: under the covariance of a
/// `--gait FILE` that carries one (`gait_covariance`), else as exact.
fn feasibility(
    skel: &raygait::Skeleton,
    a: &SimulateArgs,
    gait: raygait::model::gait::Gait,
    set: &RegionSet,
) -> anyhow::Result<Feasibility> {
    let cov = match &a.gait.gait {
        Some(path) => super::gait::read_gait_covariance(path)?,
        None => None,
    };
    let uncertainty = GaitUncertainty::Normal {
        mean: gait,
        cov: cov.unwrap_or_else(|| vec![vec![0.0; 5]; 5]),
    };
    let ws = Workspace::uniform(skel, a.steps, EvalOptions::default())?;
    Ok(feasible_probability(
        skel,
        &ws,
        set,
        &uncertainty,
        &FeasibilitySettings::default(),
    )?)
}
