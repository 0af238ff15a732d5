//! The coverage study that chooses the default `fit --ci` method (issue
//! 16, section 1).
//!
//! A 95% interval method is calibrated when, over repeated experiments,
//! 95% of its intervals contain the true value. `kind = "coverage"` runs
//! that experiment by Monte Carlo: on each named skeleton (a joint table,
//! or one made by the skeleton generator [`crate::synth::skeleton`] from
//! parameters written in the problem file), replicate i draws a gait
//! uniformly from the problem's box, a phase uniformly in [0, 1) and a
//! noise level uniformly from `noise` (a fraction of the clean
//! peak-to-peak displacement, [`crate::synth::track`]), makes the track
//! with [`synth_track`] and fits it once per interval method. A gait whose
//! margin curl S (theta_max + |delta|) passes `max_curl_deg` is redrawn,
//! so every truth lies inside the model's domain of validity (MODEL.md).
//!
//! For each method, parameter and skeleton the report gives the coverage
//! c = k / n (k intervals containing the truth among the n replicates
//! that gave one) with its binomial standard error sqrt(c (1 - c) / n), the
//! replicates without an interval (a fit error or an unidentified
//! unknown) and those whose fit did not end `converged`, counted, never
//! dropped unseen; and per method the wall time of a fit (ms). The phase
//! is periodic: its interval covers the truth when it holds the truth plus
//! some whole number of cycles.
//!
//! Replicate i of skeleton k draws everything (gait, noise level, the
//! track's noise seed, the bootstrap's seed) from its own stream
//! [`SplitMix64::keyed`]`(seed, k * 2^32 + i)`, so the truths, the tracks,
//! the bootstrap draws and every covered/missed count depend on the seed
//! alone, not on the number of threads. With `boot_seed` every fit runs at
//! that one `--seed` instead, as a user's fits do; the other draws stay. Only the times do, and the last
//! bits of a Wald interval: faer splits the SVD's sums by thread count.

use crate::analysis::fit::{fit_track, CiMethod, FitSettings, FitStatus, NX, UNKNOWN_NAMES};
use crate::error::{Error, InputError, Result};
use crate::io::OutputSet;
use crate::model::gait::Gait;
use crate::model::limits::{self, MAX_NOISE_FRACTION, MIN_BOOT};
use crate::model::skeleton::Skeleton;
use crate::request::{Report, Unknown};
use crate::solvers::progress::{Counter, OnProgress};
use crate::solvers::rng::SplitMix64;
use crate::studies::calibrate::Preset;
use crate::studies::experiments::json;
use crate::studies::file::ProblemFile;
use crate::synth::skeleton::{generate, Planform, SynthParams};
use crate::synth::track::{synth_track, TrackSynth, DEFAULT_STATIONS};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

mod tables;

/// The most replicates per skeleton: each costs a fit per method (about
/// a quarter of a second with the bootstrap), so this bounds a run to hours.
pub const MAX_REPLICATES: usize = 20_000;

/// Draws per replicate before a gait box is judged to hold no gait within
/// the curl limit.
const MAX_DRAWS: usize = 1000;

/// `kind = "coverage"`: the Monte Carlo coverage of the fit's intervals.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CoverageProblem {
    /// The title and the output folder.
    #[serde(flatten)]
    pub report: Report,
    /// Replicates per skeleton, 1 to [`MAX_REPLICATES`].
    pub replicates: usize,
    /// Seed of every replicate's stream.
    #[serde(default)]
    pub seed: u64,
    /// Interval methods fitted on every replicate (default all three).
    #[serde(default = "all_methods")]
    pub methods: Vec<CiMethod>,
    /// Bootstrap replicates of each bootstrap fit (at least 20).
    #[serde(default = "default_boot")]
    pub boot: usize,
    /// The `--seed` of every fit; absent, each replicate draws its own
    /// 64-bit seed from its stream. A user's `fit --ci bootstrap` runs at
    /// one seed (the default 1), so the study at one fixed seed is the one
    /// that speaks for it (issue 27).
    #[serde(default)]
    pub boot_seed: Option<u64>,
    /// Noise SD range [lo, hi], fractions of the clean peak-to-peak
    /// displacement; each replicate draws its level uniformly.
    #[serde(default = "default_noise")]
    pub noise: [f64; 2],
    /// Frames of each track.
    #[serde(default = "default_frames")]
    pub frames: usize,
    /// Cycles each track spans.
    #[serde(default = "default_cycles")]
    pub cycles: f64,
    /// True period (s).
    #[serde(default = "default_period")]
    pub period_s: f64,
    /// Fit the period (else it is given to the fit, as `--period`).
    #[serde(default = "default_true")]
    pub fit_period: bool,
    /// Chord stations of the tracks.
    #[serde(default = "default_stations")]
    pub stations: Vec<f64>,
    /// Largest margin curl S (theta_max + |delta|) of a drawn gait (deg).
    #[serde(default = "default_curl")]
    pub max_curl_deg: f64,
    /// The box the true gaits are drawn from (`[gaits]`, degrees).
    pub gaits: GaitBox,
    /// The skeletons (`[[skeleton]]`).
    #[serde(rename = "skeleton")]
    pub skeletons: Vec<SkeletonSpec>,
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

fn all_methods() -> Vec<CiMethod> {
    vec![CiMethod::Wald, CiMethod::Profile, CiMethod::Bootstrap]
}
fn default_boot() -> usize {
    200
}
fn default_noise() -> [f64; 2] {
    [0.02, 0.04]
}
fn default_frames() -> usize {
    120
}
fn default_cycles() -> f64 {
    3.0
}
fn default_period() -> f64 {
    1.0
}
fn default_true() -> bool {
    true
}
fn default_stations() -> Vec<f64> {
    DEFAULT_STATIONS.to_vec()
}
fn default_curl() -> f64 {
    60.0
}

/// Ranges [lo, hi] of the true gait inputs (degrees for angles).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GaitBox {
    /// theta_max (deg).
    pub theta_max_deg: [f64; 2],
    /// Nc.
    pub nc: [f64; 2],
    /// Ns.
    pub ns: [f64; 2],
    /// delta (deg).
    pub delta_deg: [f64; 2],
}

/// One skeleton of the study: a joint table (`file`) or a generated one
/// (`synth`), exactly one of them.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkeletonSpec {
    /// Name in the report.
    pub name: String,
    /// Joint table CSV.
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// Generator parameters.
    #[serde(default)]
    pub synth: Option<SynthSpec>,
}

/// Generator parameters: a preset and the values that differ from it (mm,
/// degrees), as `raygait skeleton synth --preset P --flag value`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SynthSpec {
    /// The preset the other parameters come from.
    pub preset: Preset,
    /// Planform shape.
    #[serde(default)]
    pub planform: Option<Planform>,
    /// Span, midline to tip (mm).
    #[serde(default)]
    pub span: Option<f64>,
    /// Chord (mm).
    #[serde(default)]
    pub chord: Option<f64>,
    /// Fin root x (mm).
    #[serde(default)]
    pub root_x: Option<f64>,
    /// Chord fraction of the tip (rhomboid).
    #[serde(default)]
    pub tip_v: Option<f64>,
    /// Number of radials R.
    #[serde(default)]
    pub radials: Option<usize>,
    /// Joint-line spacing (mm).
    #[serde(default)]
    pub segment_length: Option<f64>,
    /// Joint-line angle alpha (deg).
    #[serde(default)]
    pub irjp_alpha_deg: Option<f64>,
    /// Joint-line convergence gamma.
    #[serde(default)]
    pub irjp_gamma: Option<f64>,
}

impl SynthSpec {
    /// The generator's parameters.
    pub fn params(&self) -> SynthParams {
        let mut p = match self.preset {
            Preset::Cownose => SynthParams::cownose(),
            Preset::Atlantic => SynthParams::atlantic(),
        };
        p.planform = self.planform.unwrap_or(p.planform);
        p.span = self.span.unwrap_or(p.span);
        p.chord = self.chord.unwrap_or(p.chord);
        p.root_x = self.root_x.unwrap_or(p.root_x);
        p.tip_v = self.tip_v.unwrap_or(p.tip_v);
        p.radials = self.radials.unwrap_or(p.radials);
        p.segment_length = self.segment_length.unwrap_or(p.segment_length);
        p.irjp_alpha_deg = self.irjp_alpha_deg.unwrap_or(p.irjp_alpha_deg);
        p.irjp_gamma = self.irjp_gamma.unwrap_or(p.irjp_gamma);
        p
    }
}

/// One method's fit of one replicate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodFit {
    /// The interval method.
    pub method: CiMethod,
    /// How the fit ended (`None`: it returned an error).
    pub status: Option<FitStatus>,
    /// The error, when the fit could not run.
    pub error: Option<String>,
    /// Estimate per unknown (file units, [`UNKNOWN_NAMES`] order).
    pub estimate: [Option<f64>; NX],
    /// 95% interval per unknown (file units); `None` when fixed, not
    /// identified, or the fit failed.
    pub ci95: [Option<[f64; 2]>; NX],
    /// Whether each interval contains the truth (`None` without one).
    pub covered: [Option<bool>; NX],
    /// Wall time of the fit (ms); varies with the machine's load.
    pub ms: f64,
}

/// One replicate: its truth and every method's fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replicate {
    /// Skeleton name.
    pub skeleton: String,
    /// Index within its skeleton, from 0.
    pub index: usize,
    /// True value per unknown (file units, [`UNKNOWN_NAMES`] order).
    pub truth: [f64; NX],
    /// Noise SD (fraction of the clean peak-to-peak displacement).
    pub noise: f64,
    /// Seed of the track's noise (`track synth --seed`).
    pub track_seed: u64,
    /// Seed of the bootstrap (`fit --seed`).
    pub boot_seed: u64,
    /// Per method, in the problem's order.
    pub fits: Vec<MethodFit>,
}

/// The coverage of one method for one parameter on one skeleton.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coverage {
    /// Skeleton name.
    pub skeleton: String,
    /// Interval method.
    pub method: CiMethod,
    /// Unknown (a name of [`UNKNOWN_NAMES`]).
    pub parameter: String,
    /// Replicates that gave an interval.
    pub with_interval: usize,
    /// Replicates without one (fit error or unidentified).
    pub without_interval: usize,
    /// Intervals containing the truth.
    pub covered: usize,
    /// covered / with_interval (`None` when no replicate gave one).
    pub coverage: Option<f64>,
    /// Binomial standard error of the coverage.
    pub se: Option<f64>,
}

/// The cost and the failures of one method on one skeleton.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodCost {
    /// Skeleton name.
    pub skeleton: String,
    /// Interval method.
    pub method: CiMethod,
    /// Fits run.
    pub fits: usize,
    /// Fits that returned an error.
    pub errors: usize,
    /// Fits that ended other than `converged`.
    pub not_converged: usize,
    /// Mean wall time of a fit (ms).
    pub mean_ms: f64,
}

/// Everything the study found (`coverage.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoverageReport {
    /// Seed.
    pub seed: u64,
    /// The `--seed` of every fit, when fixed.
    pub boot_seed: Option<u64>,
    /// Replicates per skeleton.
    pub replicates: usize,
    /// The gait box.
    pub gaits: GaitBox,
    /// Noise range.
    pub noise: [f64; 2],
    /// Per skeleton, method and parameter.
    pub coverage: Vec<Coverage>,
    /// Per skeleton and method.
    pub cost: Vec<MethodCost>,
    /// Methods whose coverage lies in [0.93, 0.97] for every parameter on
    /// every skeleton.
    pub calibrated: Vec<CiMethod>,
    /// Every replicate.
    pub replicate_fits: Vec<Replicate>,
}

fn bad(file: &ProblemFile, what: String) -> Error {
    Error::input(&file.path, None, InputError::other(None, what))
}

/// Refuses settings the study cannot run.
fn check(file: &ProblemFile, p: &CoverageProblem) -> Result<()> {
    if !(1..=MAX_REPLICATES).contains(&p.replicates) {
        return Err(bad(
            file,
            format!(
                "`replicates` = {}: must lie in 1..={MAX_REPLICATES}",
                p.replicates
            ),
        ));
    }
    if p.boot > limits::MAX_BOOT {
        return Err(bad(
            file,
            format!(
                "`boot` = {}: above the limit of {}",
                p.boot,
                limits::MAX_BOOT
            ),
        ));
    }
    if p.methods.is_empty() {
        return Err(bad(file, "`methods` names no interval method".into()));
    }
    if p.skeletons.is_empty() {
        return Err(bad(file, "no [[skeleton]] is named".into()));
    }
    if p.methods.contains(&CiMethod::Bootstrap) && p.boot < MIN_BOOT {
        return Err(bad(
            file,
            format!(
                "`boot` = {}: too few bootstrap replicates for 95% percentiles, give at least {MIN_BOOT} (as `fit --boot`)",
                p.boot
            ),
        ));
    }
    if p.noise[1] > MAX_NOISE_FRACTION {
        return Err(bad(
            file,
            format!(
                "`noise` = [{:?}, {:?}]: above {MAX_NOISE_FRACTION} (noise SD as a fraction of the clean peak-to-peak displacement), the track is noise alone",
                p.noise[0], p.noise[1]
            ),
        ));
    }
    let ranges = [
        ("noise", p.noise, 0.0),
        ("gaits.theta_max_deg", p.gaits.theta_max_deg, 0.0),
        ("gaits.nc", p.gaits.nc, f64::NEG_INFINITY),
        ("gaits.ns", p.gaits.ns, f64::NEG_INFINITY),
        ("gaits.delta_deg", p.gaits.delta_deg, f64::NEG_INFINITY),
    ];
    for (name, [lo, hi], least) in ranges {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo >= least) {
            return Err(bad(
                file,
                format!("`{name}` = [{lo}, {hi}]: give finite bounds, lo <= hi, lo >= {least}"),
            ));
        }
    }
    if !(p.max_curl_deg.is_finite() && p.max_curl_deg > 0.0) {
        return Err(bad(
            file,
            format!("`max_curl_deg` = {}: must be positive", p.max_curl_deg),
        ));
    }
    for (i, s) in p.skeletons.iter().enumerate() {
        if s.file.is_some() == s.synth.is_some() {
            return Err(bad(
                file,
                format!(
                    "[[skeleton]] {} (`{}`): give exactly one of `file` and `synth`",
                    i + 1,
                    s.name
                ),
            ));
        }
        if p.skeletons[..i].iter().any(|o| o.name == s.name) {
            return Err(bad(
                file,
                format!("[[skeleton]] `{}` is named twice", s.name),
            ));
        }
    }
    Ok(())
}

/// The study's skeletons, each with its name.
type Named = Vec<(String, Skeleton)>;

/// Every skeleton of the study, read or generated; with the warnings of
/// the files read.
fn skeletons(file: &ProblemFile, p: &CoverageProblem) -> Result<(Named, Vec<String>)> {
    let mut out = Vec::new();
    let mut lines = Vec::new();
    for s in &p.skeletons {
        let skel = match (&s.file, &s.synth) {
            (Some(f), _) => {
                let (skel, warnings) = file.skeleton("skeleton.file", f, None)?;
                lines.extend(warnings);
                skel
            }
            (None, Some(spec)) => generate(&spec.params()).map_err(|e| {
                bad(
                    file,
                    format!("[[skeleton]] `{}`: the generator refused: {e}", s.name),
                )
            })?,
            (None, None) => {
                return Err(bad(
                    file,
                    format!("[[skeleton]] `{}`: give `file` or `synth`", s.name),
                ))
            }
        };
        out.push((s.name.clone(), skel));
    }
    Ok((out, lines))
}

/// Whether `ci` contains `truth`; for the phase (`periodic`), whether it
/// contains truth + m for some whole number m.
pub fn covers(ci: [f64; 2], truth: f64, periodic: bool) -> bool {
    if periodic {
        let m = (ci[0] - truth).ceil();
        truth + m <= ci[1]
    } else {
        ci[0] <= truth && truth <= ci[1]
    }
}

/// The truth of replicate `index` of skeleton `k` and its two seeds.
fn draw(
    p: &CoverageProblem,
    skel: &Skeleton,
    k: usize,
    index: usize,
) -> std::result::Result<(Gait, f64, u64, u64), String> {
    let mut rng = SplitMix64::keyed(p.seed, ((k as u64) << 32) | index as u64);
    let b = &p.gaits;
    let s = skel.max_segments() as f64;
    for _ in 0..MAX_DRAWS {
        let theta = rng.range(b.theta_max_deg[0], b.theta_max_deg[1]);
        let nc = rng.range(b.nc[0], b.nc[1]);
        let ns = rng.range(b.ns[0], b.ns[1]);
        let delta = rng.range(b.delta_deg[0], b.delta_deg[1]);
        if s * (theta + delta.abs()) > p.max_curl_deg {
            continue;
        }
        let phase = rng.uniform();
        let noise = rng.range(p.noise[0], p.noise[1]);
        let (track_seed, drawn) = (rng.next_u64(), rng.next_u64());
        let boot_seed = p.boot_seed.unwrap_or(drawn);
        let gait = Gait::from_degrees(theta, nc, ns, delta, phase);
        return Ok((gait, noise, track_seed, boot_seed));
    }
    Err(format!(
        "no gait of the box within {MAX_DRAWS} draws has a margin curl S (theta_max + |delta|) within `max_curl_deg` = {} deg (S = {s}): narrow theta_max_deg and delta_deg",
        p.max_curl_deg
    ))
}

/// One method's fit of `track`, judged against `truth`.
fn fit_one(
    skel: &Skeleton,
    track: &crate::model::track::Track,
    settings: &FitSettings,
    truth: &[f64; NX],
) -> MethodFit {
    let t0 = Instant::now();
    let got = fit_track(skel, track, None, settings);
    let ms = 1e3 * t0.elapsed().as_secs_f64();
    let mut fit = MethodFit {
        method: settings.ci,
        status: None,
        error: None,
        estimate: [None; NX],
        ci95: [None; NX],
        covered: [None; NX],
        ms,
    };
    match got {
        Err(e) => fit.error = Some(e.to_string()),
        Ok(o) => {
            let f = &o.report.fit;
            let c = &f.ci95;
            fit.status = Some(f.status);
            fit.estimate = [
                f.theta_max_deg,
                f.nc,
                f.ns,
                f.delta_deg,
                f.phase,
                f.period_s,
            ]
            .map(Some);
            fit.ci95 = [
                c.theta_max_deg,
                c.nc,
                c.ns,
                c.delta_deg,
                c.phase,
                c.period_s,
            ];
            fit.covered =
                std::array::from_fn(|j| fit.ci95[j].map(|ci| covers(ci, truth[j], j == 4)));
        }
    }
    fit
}

/// One replicate: its track, then one fit per method.
fn replicate(
    p: &CoverageProblem,
    name: &str,
    skel: &Skeleton,
    k: usize,
    index: usize,
) -> std::result::Result<Replicate, String> {
    let (gait, noise, track_seed, boot_seed) = draw(p, skel, k, index)?;
    let synth = TrackSynth {
        gait,
        period_s: p.period_s,
        stations: p.stations.clone(),
        frames: p.frames,
        cycles: p.cycles,
        noise,
        seed: track_seed,
    };
    let track = synth_track(skel, &synth)
        .map_err(|e| e.to_string())?
        .to_track(Path::new(&format!("coverage {name} #{index}")));
    let truth = [
        gait.theta_max.to_degrees(),
        gait.nc,
        gait.ns,
        gait.delta.to_degrees(),
        gait.phase,
        p.period_s,
    ];
    let fits = p
        .methods
        .iter()
        .map(|&ci| {
            let mut s = FitSettings {
                ci,
                boot: p.boot,
                seed: boot_seed,
                ..FitSettings::default()
            };
            if !p.fit_period {
                s.fix.period_s = Some(p.period_s);
            }
            fit_one(skel, &track, &s, &truth)
        })
        .collect();
    Ok(Replicate {
        skeleton: name.to_string(),
        index,
        truth,
        noise,
        track_seed,
        boot_seed,
        fits,
    })
}

/// Runs every replicate in parallel, reporting finished replicates to
/// `progress`, and tallies them; writes nothing.
pub fn evaluate_coverage(
    file: &ProblemFile,
    p: &CoverageProblem,
    progress: OnProgress<'_>,
) -> Result<(CoverageReport, Vec<String>)> {
    check(file, p)?;
    let (skels, lines) = skeletons(file, p)?;
    let tasks: Vec<(usize, usize)> = (0..skels.len())
        .flat_map(|k| (0..p.replicates).map(move |i| (k, i)))
        .collect();
    let done = Counter::new(tasks.len(), progress);
    let reps = tasks
        .into_par_iter()
        .map(|(k, i)| {
            let (name, skel) = &skels[k];
            let r = replicate(p, name, skel, k, i);
            done.tick();
            r
        })
        .collect::<std::result::Result<Vec<Replicate>, String>>()
        .map_err(|why| bad(file, why))?;
    every_method_fits(file, p, &reps)?;
    let (coverage, cost) = tally(&skels, p, &reps);
    let calibrated = p
        .methods
        .iter()
        .copied()
        .filter(|&m| {
            coverage
                .iter()
                .filter(|c| c.method == m)
                .all(|c| c.coverage.is_some_and(|v| (0.93..=0.97).contains(&v)))
        })
        .collect();
    let report = CoverageReport {
        seed: p.seed,
        boot_seed: p.boot_seed,
        replicates: p.replicates,
        gaits: p.gaits,
        noise: p.noise,
        coverage,
        cost,
        calibrated,
        replicate_fits: reps,
    };
    Ok((report, lines))
}

/// Refuses a study in which every fit of one method on one skeleton
/// failed (too few frames, too few cycles to fit the period): its table
/// would be empty, so the first fit's error is the answer.
fn every_method_fits(file: &ProblemFile, p: &CoverageProblem, reps: &[Replicate]) -> Result<()> {
    for s in &p.skeletons {
        let mine: Vec<&Replicate> = reps.iter().filter(|r| r.skeleton == s.name).collect();
        for (m, method) in p.methods.iter().enumerate() {
            let mut errors = mine.iter().map(|r| r.fits[m].error.as_deref());
            if let Some(Some(first)) = errors.clone().next() {
                if errors.all(|e| e.is_some()) {
                    return Err(bad(
                        file,
                        format!(
                            "every {} fit on [[skeleton]] `{}` failed, the first with: {first}",
                            method.name(),
                            s.name
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The coverage of every (skeleton, method, free parameter) and the cost
/// of every (skeleton, method).
fn tally(
    skels: &[(String, Skeleton)],
    p: &CoverageProblem,
    reps: &[Replicate],
) -> (Vec<Coverage>, Vec<MethodCost>) {
    let params: Vec<usize> = (0..NX).filter(|&j| j < 5 || p.fit_period).collect();
    let mut coverage = Vec::new();
    let mut cost = Vec::new();
    for (name, _) in skels {
        let mine: Vec<&Replicate> = reps.iter().filter(|r| &r.skeleton == name).collect();
        for (m, &method) in p.methods.iter().enumerate() {
            let fits: Vec<&MethodFit> = mine.iter().map(|r| &r.fits[m]).collect();
            for &j in &params {
                let with: Vec<bool> = fits.iter().filter_map(|f| f.covered[j]).collect();
                let n = with.len();
                let k = with.iter().filter(|&&c| c).count();
                let c = (n > 0).then(|| k as f64 / n as f64);
                coverage.push(Coverage {
                    skeleton: name.clone(),
                    method,
                    parameter: UNKNOWN_NAMES[j].into(),
                    with_interval: n,
                    without_interval: fits.len() - n,
                    covered: k,
                    coverage: c,
                    se: c.map(|c| (c * (1.0 - c) / n as f64).sqrt()),
                });
            }
            cost.push(MethodCost {
                skeleton: name.clone(),
                method,
                fits: fits.len(),
                errors: fits.iter().filter(|f| f.error.is_some()).count(),
                not_converged: fits
                    .iter()
                    .filter(|f| f.status.is_some_and(|s| s != FitStatus::Converged))
                    .count(),
                mean_ms: fits.iter().map(|f| f.ms).sum::<f64>() / fits.len().max(1) as f64,
            });
        }
    }
    (coverage, cost)
}

/// Runs the study: writes `coverage.json`, `coverage.csv`,
/// `replicates.csv` and `coverage.md` to the output folder; returns the
/// lines to show.
pub(crate) fn run_coverage(
    file: &ProblemFile,
    p: &CoverageProblem,
    progress: OnProgress<'_>,
) -> Result<Vec<String>> {
    let dir = file.output_dir(&p.report.out)?;
    let (report, mut lines) = evaluate_coverage(file, p, progress)?;
    let out = OutputSet::open(&dir)?;
    out.write("coverage.json", json(&report)?.as_bytes())?;
    out.write("coverage.csv", report.coverage_csv().as_bytes())?;
    out.write("replicates.csv", report.replicates_csv().as_bytes())?;
    let md = report.markdown(&p.methods);
    out.write("coverage.md", md.as_bytes())?;
    lines.extend(out.warning_lines());
    out.commit()?;
    lines.extend(p.report.shown_title());
    lines.push(md);
    lines.push(format!("wrote {}", dir.display()));
    Ok(lines)
}
