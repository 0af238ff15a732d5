//! `raygait fit`: gait inputs from a tracked fin edge, under strain limits.

use super::progress::Spinner;
use super::simulate::load;
use super::track::{load_track, DlcArgs};
use anyhow::Context;
use clap::Args;
use raygait::analysis::fit::{
    fit_track_with, CiMethod, Constraint, FitCurves, FitProgress, FitSettings, FitStatus, FitStep,
    Loss,
};
use raygait::model::regions::{Limits, RegionSet};
use raygait::plot::fit::FitFigure;
use raygait::request::Fin;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct FitArgs {
    #[command(flatten)]
    input: Fin,
    /// Track: tidy CSV (`t,station,z`, z in mm) or DeepLabCut CSV.
    #[arg(long)]
    track: PathBuf,
    #[command(flatten)]
    dlc: DlcArgs,
    /// Region file of failure-strain limits: the fit stays within them.
    #[arg(long)]
    regions: Option<PathBuf>,
    /// Level k: each link's limit is mean - k*SD of its region.
    #[arg(
        long,
        default_value_t = 0.0,
        allow_hyphen_values = true,
        requires = "regions"
    )]
    level: f64,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
    /// Draw the model-against-data figure to BASE.svg and BASE.png.
    #[arg(long, value_name = "BASE")]
    plot: Option<PathBuf>,
    /// The gait period (s); fitted when absent (the track must then span
    /// at least 1.5 cycles).
    #[arg(long)]
    period: Option<f64>,
    /// Hold unknowns fixed: name=value,... (theta_max and delta in
    /// degrees, phase in cycles, period in s; names theta_max, nc, ns,
    /// delta, phase, period, or the JSON names theta_max_deg, delta_deg,
    /// period_s).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Bound unknowns: name=lo:hi,... (units and names as --fix; also the
    /// JSON names theta_max_deg, delta_deg, period_s). Defaults: theta_max
    /// 0:10, nc 0:2.5, ns -1:1, delta -10:10, phase free, period 0.5..2x
    /// the track's periodogram estimate.
    #[arg(
        long,
        alias = "bound",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    bounds: Vec<String>,
    /// Loss: linear (least squares), huber or soft-l1 (robust to tracking
    /// outliers).
    #[arg(long, value_enum, default_value_t = Loss::Linear)]
    loss: Loss,
    /// Robust loss scale (mm); default 1.345 x 1.4826 x MAD of the
    /// least-squares residuals.
    #[arg(long)]
    loss_scale: Option<f64>,
    /// Weight samples by their tracking likelihood.
    #[arg(long)]
    likelihood_weights: bool,
    /// How the 95% intervals are made: wald (s^2 (J'WJ)^-1), profile
    /// (profile likelihood) or bootstrap (residual bootstrap, --boot N).
    #[arg(long, value_enum, default_value_t = CiMethod::default())]
    ci: CiMethod,
    /// Bootstrap replicates with --ci bootstrap (at least 20).
    #[arg(long, default_value_t = 200)]
    boot: usize,
    /// Seed of the bootstrap's resampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Screened starts refined by Gauss-Newton.
    #[arg(long, default_value_t = 3)]
    starts: usize,
    /// Iteration limit of each solver run.
    #[arg(long, default_value_t = 100)]
    max_iters: u64,
    /// Print each solver step to stderr.
    #[arg(long)]
    progress: bool,
    /// Exit with code 3 unless the fit converged (and is feasible, with limits).
    #[arg(long)]
    strict: bool,
}

fn settings(a: &FitArgs) -> anyhow::Result<FitSettings> {
    let mut s = FitSettings {
        loss: a.loss,
        loss_scale_mm: a.loss_scale,
        likelihood_weights: a.likelihood_weights,
        starts: a.starts,
        max_iters: a.max_iters,
        ci: a.ci,
        boot: a.boot,
        seed: a.seed,
        ..FitSettings::default()
    };
    for item in &a.fix {
        let (name, v) = item
            .split_once('=')
            .with_context(|| format!("--fix `{item}`: write name=value"))?;
        let v: f64 = v
            .trim()
            .parse()
            .with_context(|| format!("--fix `{item}`: `{v}` is not a number"))?;
        s.fix.set(name.trim(), v)?;
    }
    if let Some(p) = a.period {
        s.fix.set("period_s", p)?;
    }
    for item in &a.bounds {
        let parsed = item.split_once('=').and_then(|(name, range)| {
            let (lo, hi) = range.split_once(':')?;
            Some((
                name.trim(),
                lo.trim().parse::<f64>().ok()?,
                hi.trim().parse::<f64>().ok()?,
            ))
        });
        let (name, lo, hi) =
            parsed.with_context(|| format!("--bounds `{item}`: write name=lo:hi with numbers"))?;
        s.bounds.set(name, [lo, hi])?;
    }
    Ok(s)
}

/// Runs `fit`.
pub fn run(a: FitArgs) -> anyhow::Result<ExitCode> {
    let (skel, _) = load(&a.input)?;
    let track = load_track(&a.track, &a.dlc)?;
    let s = settings(&a)?;
    let limits = match &a.regions {
        Some(p) => {
            let set = RegionSet::read(p)?;
            Some(Limits::new(&skel, &set, a.level)?)
        }
        None => None,
    };
    let constraint = limits.as_ref().map(|limits| Constraint { limits });
    let spinner = std::sync::Arc::new(if a.progress {
        Spinner::hidden()
    } else {
        Spinner::start("solver steps", "screening start points")
    });
    let progress: FitProgress = if a.progress {
        std::sync::Arc::new(print_step)
    } else {
        let spinner = spinner.clone();
        std::sync::Arc::new(move |step: &FitStep<'_>| spinner.step(step.label))
    };
    let outcome = fit_track_with(&skel, &track, constraint, &s, Some(progress));
    spinner.finish();
    let outcome = outcome?;
    super::warn_domain(&skel, &outcome.gait);
    let r = &outcome.report;
    if let Some(base) = &a.plot {
        let curves = FitCurves::new(&skel, &track, &outcome, 200)?;
        let title = format!(
            "{}: theta_max {:.3} deg, Nc {:.3}, Ns {:.3}, delta {:.3} deg, nrmse {:.2}%",
            a.track.display(),
            r.fit.theta_max_deg,
            r.fit.nc,
            r.fit.ns,
            r.fit.delta_deg,
            100.0 * r.fit.nrmse
        );
        let written = raygait::plot::save(
            &FitFigure {
                curves: &curves,
                title,
            },
            base,
            (1350, 820),
        )?;
        written.iter().for_each(|p| super::wrote(p));
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(r)?);
    } else {
        println!("{}", outcome.human());
    }
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    let ok = r.fit.status == FitStatus::Converged && r.fit.feasible != Some(false);
    Ok(if a.strict && !ok {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}

/// `--progress`: one line per solver step on stderr.
fn print_step(p: &FitStep<'_>) {
    eprintln!(
        "{} iter {:3}: merit {:.6e}  radius {:.2e}  ratio {:+.3}  violation {:.2e}",
        p.label, p.iter, p.merit, p.radius, p.ratio, p.violation
    );
}
