//! `raygait sensitivity local|sobol|morris`: how the IRJP and the gait
//! inputs move strain, displacement and the largest feasible amplitude.

use super::irjp::parse_pair;
use super::progress::with_bar;
use super::simulate::load;
use clap::{Args, Subcommand};
use raygait::analysis::sensitivity::sobol::{parse_ranges, Factor, MorrisSettings, SobolSettings};
use raygait::analysis::sensitivity::{Base, FinSpec, LocalSettings, MapObjective, Output};
use raygait::model::gait::Gait;
use raygait::model::regions::RegionSet;
use raygait::request::Fin;
use raygait::studies::experiments::{
    default_oracle, global_base, run_local, run_morris, run_sobol,
};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum SensitivityCmd {
    /// Derivatives with respect to the IRJP angle and spacing, and the
    /// per-joint gradient map of peak strain.
    Local(LocalArgs),
    /// Sobol first-order and total indices with bootstrap intervals.
    Sobol(SobolArgs),
    /// Morris elementary effects (mu*, sigma).
    Morris(MorrisArgs),
}

/// The gait; every input defaults to the cownose ray's Table 1 value.
#[derive(Args)]
pub struct GaitArgs {
    /// Gait file instead of the gait flags (a `raygait fit --json` output,
    /// or JSON/TOML with the gait keys).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["theta_max", "nc", "ns", "delta", "phase"])]
    gait: Option<PathBuf>,
    /// theta_max (degrees).
    #[arg(long, default_value_t = 1.45, allow_hyphen_values = true)]
    theta_max: f64,
    /// Nc.
    #[arg(long, default_value_t = 0.2, allow_hyphen_values = true)]
    nc: f64,
    /// Ns.
    #[arg(long, default_value_t = 0.2, allow_hyphen_values = true)]
    ns: f64,
    /// delta (degrees).
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    delta: f64,
    /// Phase offset (cycles).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    phase: f64,
    /// Samples per cycle.
    #[arg(long, default_value_t = 100)]
    steps: usize,
}

impl GaitArgs {
    fn gait(&self) -> anyhow::Result<Gait> {
        Ok(match &self.gait {
            Some(p) => Gait::from(super::gait::read_gait(p)?),
            None => Gait::from_degrees(self.theta_max, self.nc, self.ns, self.delta, self.phase),
        })
    }
}

/// Region limits.
#[derive(Args)]
pub struct RegionArgs {
    /// Region file of failure-strain limits.
    #[arg(long)]
    regions: Option<PathBuf>,
    /// Level k: limit = mean - k*SD.
    #[arg(
        long,
        default_value_t = 0.0,
        allow_hyphen_values = true,
        requires = "regions"
    )]
    level: f64,
}

impl RegionArgs {
    fn read(&self) -> anyhow::Result<Option<(RegionSet, f64)>> {
        Ok(match &self.regions {
            Some(p) => Some((RegionSet::read(p)?, self.level)),
            None => None,
        })
    }
}

#[derive(Args)]
pub struct LocalArgs {
    #[command(flatten)]
    input: Fin,
    #[command(flatten)]
    gait: GaitArgs,
    #[command(flatten)]
    regions: RegionArgs,
    /// Pivot of the pattern parameters as u,v.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pivot: Option<[f64; 2]>,
    /// What the joint map differentiates.
    #[arg(long, value_enum, default_value_t = MapObjective::Max)]
    objective: MapObjective,
    /// Output folder: local.json, joint_map.csv and joint_map.svg/png.
    #[arg(long, alias = "out-dir", value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the JSON report instead of the summary.
    #[arg(long)]
    json: bool,
}

/// The fin model of a global study.
#[derive(Args)]
pub struct ModelArgs {
    /// Skeleton file: `alpha` and `spacing` move its joints along their
    /// radials (small changes only, about +-1 degree).
    #[arg(long, conflicts_with = "preset")]
    skeleton: Option<PathBuf>,
    /// Generator preset instead: `alpha` is added to its IRJP angle,
    /// `spacing` scales its segment length, and the skeleton is regenerated
    /// at every point (wide ranges work): `cownose`, `atlantic` (first
    /// wave), `reconstructed_cownose`, `reconstructed_atlantic` (shipped).
    #[arg(long, value_parser = ["cownose", "atlantic", "reconstructed_cownose", "reconstructed_atlantic"])]
    preset: Option<String>,
    #[command(flatten)]
    gait: GaitArgs,
    #[command(flatten)]
    regions: RegionArgs,
    /// Factor ranges: name=lo:hi,... (gait: theta_max, nc, ns, delta,
    /// phase; IRJP: alpha, spacing; preset only: irjp_gamma). Angles in
    /// degrees, e.g. theta_max=1:2,alpha=-10:10.
    #[arg(long, allow_hyphen_values = true)]
    range: String,
    /// The output studied.
    #[arg(long, value_enum, default_value_t = Output::PeakStrain)]
    output: Output,
    /// Pivot of the pattern as u,v.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pivot: Option<[f64; 2]>,
    /// Output folder.
    #[arg(long, alias = "out-dir", value_name = "DIR")]
    out: PathBuf,
}

impl ModelArgs {
    fn spec(&self) -> anyhow::Result<FinSpec> {
        Ok(FinSpec {
            base: global_base(self.skeleton.as_deref(), self.preset.as_deref())?,
            gait: self.gait.gait()?,
            output: self.output,
            regions: self.regions.read()?,
            samples: self.gait.steps,
            pivot: self.pivot,
        })
    }
}

#[derive(Args)]
pub struct SobolArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Base samples N (evaluations N (k + 2)); a power of two.
    #[arg(long, default_value_t = 1024)]
    samples: usize,
    /// Bootstrap resamples.
    #[arg(long, default_value_t = 1000)]
    bootstrap: usize,
    /// Interval confidence.
    #[arg(long, default_value_t = 0.95)]
    confidence: f64,
    /// Bootstrap seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args)]
pub struct MorrisArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Trajectories r (evaluations r (k + 1)).
    #[arg(long, default_value_t = 20)]
    trajectories: usize,
    /// Grid levels p (even).
    #[arg(long, default_value_t = 4)]
    levels: usize,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// The domain warning of a global study for its most curled gait: the
/// largest |theta_max| and |delta| its ranges reach, on the base skeleton
/// (a preset's is generated at its base inputs).
fn warn_global_domain(spec: &FinSpec, factors: &[Factor]) -> anyhow::Result<()> {
    let widest = |name: &str, base: f64| {
        factors
            .iter()
            .filter(|f| f.name == name)
            .fold(base.abs(), |m, f| m.max(f.lo.abs()).max(f.hi.abs()))
            .to_radians()
    };
    let mut gait = spec.gait;
    gait.theta_max = widest("theta_max", gait.theta_max.to_degrees());
    gait.delta = widest("delta", gait.delta.to_degrees());
    match &spec.base {
        Base::Skeleton(skel, _) => super::warn_domain(skel, &gait),
        Base::Synth(p) => super::warn_domain(&raygait::synth::skeleton::generate(p)?, &gait),
    }
    Ok(())
}

/// Runs a `sensitivity` subcommand.
pub fn run(c: SensitivityCmd) -> anyhow::Result<ExitCode> {
    let lines = match c {
        SensitivityCmd::Local(a) => {
            let (skel, _) = load(&a.input)?;
            let mut settings = LocalSettings::new(a.gait.gait()?);
            settings.samples = a.gait.steps;
            settings.pivot = a.pivot;
            settings.objective = a.objective;
            super::warn_domain(&skel, &settings.gait);
            let regions = a.regions.read()?;
            let oracle = default_oracle(&settings.gait, settings.samples);
            let (rep, lines) = run_local(
                &skel,
                a.input.file(),
                &settings,
                regions.as_ref().map(|(s, k)| (s, *k)),
                oracle.as_ref(),
                a.out.as_deref(),
            )?;
            if a.json {
                vec![serde_json::to_string_pretty(&rep)?]
            } else {
                lines
            }
        }
        SensitivityCmd::Sobol(a) => {
            let factors = parse_ranges(&a.model.range)?;
            let settings = SobolSettings {
                samples: a.samples,
                bootstrap: a.bootstrap,
                confidence: a.confidence,
                seed: a.seed,
            };
            let spec = a.model.spec()?;
            warn_global_domain(&spec, &factors)?;
            let oracle = default_oracle(&spec.gait, spec.samples);
            with_bar("evaluations", |progress| {
                run_sobol(
                    spec,
                    &factors,
                    &settings,
                    oracle.as_ref(),
                    &a.model.out,
                    progress,
                )
            })?
            .1
        }
        SensitivityCmd::Morris(a) => {
            let factors = parse_ranges(&a.model.range)?;
            let settings = MorrisSettings {
                trajectories: a.trajectories,
                levels: a.levels,
                seed: a.seed,
            };
            let spec = a.model.spec()?;
            warn_global_domain(&spec, &factors)?;
            let oracle = default_oracle(&spec.gait, spec.samples);
            with_bar("evaluations", |progress| {
                run_morris(
                    spec,
                    &factors,
                    &settings,
                    oracle.as_ref(),
                    &a.model.out,
                    progress,
                )
            })?
            .1
        }
    };
    super::print_lines(lines);
    Ok(ExitCode::SUCCESS)
}
