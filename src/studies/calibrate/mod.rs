//! The calibration of the synthetic anatomy against the findings, and the
//! robustness of each finding to that unknown anatomy.
//!
//! No CT joint coordinates are published (Russo et al. 2015; `MODEL.md`),
//! so every skeleton is generated ([`crate::synth::skeleton`]) from a few
//! parameters the paper does not fix: the joint-line spacing, the IRJP
//! angle alpha and convergence gamma, the root x and the tip's chord
//! fraction. `kind = "calibrate"` draws `samples` points uniformly from a
//! box of those parameters (per specimen, [`SplitMix64`] from `seed`),
//! regenerates each named specimen's skeleton in memory and evaluates every
//! finding of a findings problem on it through
//! [`evaluate_findings_on`], the findings check's own measuring and judging.
//!
//! The findings are split into a `calibrate` and a `validate` list; every
//! finding of the file must be in exactly one. The chosen sample makes the
//! most calibration findings hold; ties go to the largest worst margin
//! ([`margin`](crate::studies::findings::Condition::margin) over every
//! calibration condition, so the smallest worst normalized violation),
//! then to the lowest index. The held-out
//! findings are reported at that sample, never used to choose it. For each
//! finding the fraction f of evaluated samples in which it holds is
//! reported with its binomial standard error sqrt(f (1 - f) / n).

use crate::error::{Error, InputError, Result};
use crate::io::OutputSet;
use crate::model::skeleton::Skeleton;
use crate::plot::kit::save;
use crate::plot::studies::{FractionBar, FractionsFigure};
use crate::request::{Report, Unknown};
use crate::solvers::progress::{Counter, OnProgress};
use crate::solvers::rng::SplitMix64;
use crate::studies::experiments::json;
use crate::studies::file::ProblemFile;
use crate::studies::findings::{
    evaluate_findings_on, read_findings, FindingsProblem, FindingsReport,
};
use crate::synth::skeleton::{generate, Planform, SynthParams};
use rayon::prelude::*;
use report::reconstructed;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

pub mod crossval;
mod report;

/// The most samples a calibrate problem may ask for: each runs a whole
/// findings file, a fraction of a second, so this bounds a run to minutes.
pub const MAX_CALIBRATE_SAMPLES: usize = 4096;

/// `kind = "calibrate"`: generator parameters sampled against the findings.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CalibrateProblem {
    /// The title (the figure's, "Robustness of the findings" when none is
    /// given) and the output folder.
    #[serde(flatten)]
    pub report: Report,
    /// The findings problem (`kind = "findings"`) evaluated at each sample.
    pub findings: PathBuf,
    /// Number of samples, 1 to [`MAX_CALIBRATE_SAMPLES`].
    pub samples: usize,
    /// Seed of the sampler.
    #[serde(default)]
    pub seed: u64,
    /// Findings used to choose the sample.
    pub calibrate: Vec<String>,
    /// Held-out findings, reported at the chosen sample.
    pub validate: Vec<String>,
    /// Seeds of the cross-validation ([`crossval`]): at each, `samples`
    /// new points are drawn and the choice is made again, by the rule and
    /// with each finding left out in turn. Empty: none (at least 8 when
    /// given).
    #[serde(default)]
    pub cv_seeds: Vec<u64>,
    /// The box, per specimen of the findings file (`[box.<specimen>]`).
    #[serde(rename = "box")]
    pub boxes: BTreeMap<String, SpecimenBox>,
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

/// The generator preset a specimen's skeleton starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// [`SynthParams::cownose`].
    Cownose,
    /// [`SynthParams::atlantic`].
    Atlantic,
}

/// Bounds `[lo, hi]` on the generator parameters of one specimen (mm,
/// degrees); a parameter without bounds keeps the preset's value.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenBox {
    /// The preset the other parameters come from.
    pub preset: Preset,
    /// Joint-line spacing (mm).
    #[serde(default)]
    pub segment_length: Option<[f64; 2]>,
    /// IRJP angle alpha (degrees).
    #[serde(default)]
    pub irjp_alpha_deg: Option<[f64; 2]>,
    /// IRJP convergence gamma.
    #[serde(default)]
    pub irjp_gamma: Option<[f64; 2]>,
    /// Root x (mm).
    #[serde(default)]
    pub root_x: Option<[f64; 2]>,
    /// Chord fraction of the tip (rhomboid planforms only).
    #[serde(default)]
    pub tip_v: Option<[f64; 2]>,
    /// The specimen's own planform, fixed, instead of the preset's: for a
    /// species the presets do not describe (from a planform photo).
    #[serde(default)]
    pub planform: Option<Planform>,
    /// Its span, midline to tip (mm), fixed.
    #[serde(default)]
    pub span: Option<f64>,
    /// Its chord (mm), fixed.
    #[serde(default)]
    pub chord: Option<f64>,
    /// Its number of radials R, fixed.
    #[serde(default)]
    pub radials: Option<usize>,
}

impl SpecimenBox {
    fn bounds(&self) -> [(&'static str, Option<[f64; 2]>); 5] {
        [
            ("segment_length", self.segment_length),
            ("irjp_alpha_deg", self.irjp_alpha_deg),
            ("irjp_gamma", self.irjp_gamma),
            ("root_x", self.root_x),
            ("tip_v", self.tip_v),
        ]
    }

    /// The preset with the fixed planform keys applied.
    fn base(&self) -> SynthParams {
        let preset = match self.preset {
            Preset::Cownose => SynthParams::cownose(),
            Preset::Atlantic => SynthParams::atlantic(),
        };
        SynthParams {
            planform: self.planform.unwrap_or(preset.planform),
            span: self.span.unwrap_or(preset.span),
            chord: self.chord.unwrap_or(preset.chord),
            radials: self.radials.unwrap_or(preset.radials),
            ..preset
        }
    }
}

/// One sampled dimension.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Dim {
    /// Specimen whose skeleton it shapes.
    pub specimen: String,
    /// Generator parameter.
    pub parameter: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Dim {
    fn key(&self) -> String {
        format!("{}.{}", self.specimen, self.parameter)
    }
}

/// One evaluated sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sample {
    /// Index, from 0, in draw order.
    pub index: usize,
    /// `<specimen>.<parameter>` to its value.
    pub parameters: BTreeMap<String, f64>,
    /// Why the skeleton or a finding could not be made (then nothing held).
    pub refused: Option<String>,
    /// Each finding to whether it holds.
    pub holds: BTreeMap<String, bool>,
    /// Calibration findings that hold.
    pub calibrate_held: usize,
    /// Smallest margin over every calibration condition (None: refused or
    /// a non-finite measurement).
    pub worst_margin: Option<f64>,
    /// Each finding to the smallest margin over its own conditions.
    #[serde(skip)]
    pub margins: BTreeMap<String, f64>,
}

impl Sample {
    /// The findings of `ids` that hold here, and the smallest margin over
    /// their conditions (`None` when it is not finite).
    pub fn tally(&self, ids: &[String]) -> (usize, Option<f64>) {
        let held = ids
            .iter()
            .filter(|id| self.holds.get(*id) == Some(&true))
            .count();
        let worst = ids
            .iter()
            .filter_map(|id| self.margins.get(id))
            .fold(f64::INFINITY, |a, &m| a.min(m));
        (held, worst.is_finite().then_some(worst))
    }
}

/// One finding's robustness.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Robustness {
    /// Finding.
    pub id: String,
    /// `calibrate` or `validate`.
    pub role: String,
    /// Samples in which it holds.
    pub held: usize,
    /// Samples evaluated (not refused).
    pub evaluated: usize,
    /// held / evaluated.
    pub fraction: f64,
    /// Binomial standard error of the fraction.
    pub se: f64,
    /// Whether it holds on the skeletons the findings file names.
    pub holds_on_files: bool,
    /// Samples in which it holds among the best-calibrated ones (those
    /// making the most calibration findings hold, [`Chosen::best`]).
    pub held_among_best: usize,
}

/// The chosen sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Chosen {
    /// Its index.
    pub index: usize,
    /// Calibration findings that hold, of how many.
    pub calibrate_held: usize,
    /// Number of calibration findings.
    pub calibrate_total: usize,
    /// Each held-out finding to whether it holds there.
    pub validate: BTreeMap<String, bool>,
    /// The command that writes each specimen's skeleton at this sample.
    pub commands: Vec<String>,
    /// Evaluated samples making as many calibration findings hold as it
    /// does: the ones the calibration cannot tell apart but by margin.
    pub best: usize,
    /// Of those, the samples in which every held-out finding holds.
    pub validate_together_best: usize,
    /// Of every evaluated sample, those in which every held-out finding
    /// holds: the base rate the calibration is to beat.
    pub validate_together_all: usize,
}

/// Everything the run found (`calibrate.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct CalibrateReport {
    /// The sampled box.
    pub dims: Vec<Dim>,
    /// Seed.
    pub seed: u64,
    /// Per finding, in the order of the findings file.
    pub robustness: Vec<Robustness>,
    /// The chosen sample.
    pub chosen: Chosen,
    /// Every sample.
    pub samples: Vec<Sample>,
    /// The cross-validation over `cv_seeds`, when asked for.
    pub cross_validation: Option<crossval::CrossValidation>,
}

fn bad(file: &ProblemFile, what: String) -> Error {
    Error::input(&file.path, None, InputError::other(None, what))
}

/// A fault in the `[box.<name>]` table of the problem file.
fn bad_box(file: &ProblemFile, name: &str, what: String) -> Error {
    Error::input(
        &file.path,
        None,
        InputError::other(Some(format!("[box.{name}]")), what),
    )
}

/// The sampled dimensions, checked against the findings file.
fn dims(file: &ProblemFile, p: &CalibrateProblem, f: &FindingsProblem) -> Result<Vec<Dim>> {
    let mut out = Vec::new();
    for (name, b) in &p.boxes {
        if !f.specimens.iter().any(|s| &s.name == name) {
            return Err(bad_box(
                file,
                name,
                format!("the findings file has no [[specimen]] named `{name}`"),
            ));
        }
        if let Err(e) = generate(&b.base()) {
            return Err(bad_box(
                file,
                name,
                format!("the fixed planform makes no skeleton: {e}"),
            ));
        }
        if b.tip_v.is_some() && b.base().planform != Planform::Rhomboid {
            return Err(bad_box(
                file,
                name,
                "`tip_v` moves only a rhomboid planform's tip".into(),
            ));
        }
        for (param, bounds) in b.bounds() {
            let Some([lo, hi]) = bounds else { continue };
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(bad_box(
                    file,
                    name,
                    format!("{param} = [{lo}, {hi}]: give finite bounds, lo <= hi"),
                ));
            }
            out.push(Dim {
                specimen: name.clone(),
                parameter: param.into(),
                lo,
                hi,
            });
        }
    }
    if out.is_empty() {
        return Err(bad(file, "no [box.<specimen>] bounds any parameter".into()));
    }
    Ok(out)
}

/// Refuses a split that misses, repeats or invents a finding.
fn check_split(file: &ProblemFile, p: &CalibrateProblem, f: &FindingsProblem) -> Result<()> {
    let ids: Vec<&str> = f.findings.iter().map(|x| x.id.as_str()).collect();
    for id in p.calibrate.iter().chain(&p.validate) {
        if !ids.contains(&id.as_str()) {
            return Err(bad(
                file,
                format!("`{id}` is not a finding of the findings file"),
            ));
        }
    }
    let both: Vec<&str> = ids
        .iter()
        .copied()
        .filter(|id| p.calibrate.iter().any(|c| c == id) && p.validate.iter().any(|v| v == id))
        .collect();
    let neither: Vec<&str> = ids
        .iter()
        .copied()
        .filter(|id| !p.calibrate.iter().chain(&p.validate).any(|c| c == id))
        .collect();
    if !both.is_empty() || !neither.is_empty() {
        return Err(bad(
            file,
            format!(
                "every finding must be in exactly one of `calibrate` and `validate`; in both: [{}]; in neither: [{}]",
                both.join(", "),
                neither.join(", ")
            ),
        ));
    }
    if p.calibrate.is_empty() {
        return Err(bad(file, "`calibrate` names no finding".into()));
    }
    Ok(())
}

fn set(params: &mut SynthParams, name: &str, v: f64) {
    match name {
        "segment_length" => params.segment_length = v,
        "irjp_alpha_deg" => params.irjp_alpha_deg = v,
        "irjp_gamma" => params.irjp_gamma = v,
        "root_x" => params.root_x = v,
        _ => params.tip_v = v,
    }
}

/// Each boxed specimen's generator parameters at one point.
fn synth_params(p: &CalibrateProblem, dims: &[Dim], x: &[f64]) -> BTreeMap<String, SynthParams> {
    let mut out: BTreeMap<String, SynthParams> =
        p.boxes.iter().map(|(n, b)| (n.clone(), b.base())).collect();
    for (d, &v) in dims.iter().zip(x) {
        if let Some(sp) = out.get_mut(&d.specimen) {
            set(sp, &d.parameter, v);
        }
    }
    out
}

/// The findings at one point, or why its skeletons could not be made.
fn evaluate_point(
    ff: &ProblemFile,
    f: &FindingsProblem,
    params: &BTreeMap<String, SynthParams>,
) -> std::result::Result<FindingsReport, String> {
    let mut skels: BTreeMap<String, Skeleton> = BTreeMap::new();
    for (name, sp) in params {
        skels.insert(name.clone(), generate(sp).map_err(|e| e.to_string())?);
    }
    evaluate_findings_on(ff, f, &skels).map_err(|e| e.to_string())
}

fn judge_sample(
    index: usize,
    p: &CalibrateProblem,
    dims: &[Dim],
    x: &[f64],
    got: std::result::Result<FindingsReport, String>,
) -> Sample {
    let parameters = dims.iter().zip(x).map(|(d, &v)| (d.key(), v)).collect();
    let report = match got {
        Ok(r) => r,
        Err(why) => {
            return Sample {
                index,
                parameters,
                refused: Some(why),
                holds: BTreeMap::new(),
                calibrate_held: 0,
                worst_margin: None,
                margins: BTreeMap::new(),
            }
        }
    };
    let margins = report
        .findings
        .iter()
        .map(|finding| {
            let m = finding.criterion.iter().fold(f64::INFINITY, |a, c| {
                let v = finding.measured.get(&c.quantity).copied();
                a.min(c.margin(v.unwrap_or(f64::NAN)))
            });
            (finding.id.clone(), m)
        })
        .collect();
    let mut s = Sample {
        index,
        parameters,
        refused: None,
        holds: report
            .findings
            .iter()
            .map(|x| (x.id.clone(), x.holds))
            .collect(),
        calibrate_held: 0,
        worst_margin: None,
        margins,
    };
    (s.calibrate_held, s.worst_margin) = s.tally(&p.calibrate);
    s
}

/// The sample with the most calibration findings holding, then the
/// largest worst margin, then the lowest index.
pub fn choose(samples: &[Sample]) -> Option<&Sample> {
    choose_by(samples, |s| (s.calibrate_held, s.worst_margin))
}

/// The sample with the largest `key` (findings held, then worst margin,
/// `None` lowest), then the lowest index.
fn choose_by(samples: &[Sample], key: impl Fn(&Sample) -> (usize, Option<f64>)) -> Option<&Sample> {
    let key = |s: &Sample| {
        let (held, worst) = key(s);
        (held, worst.unwrap_or(f64::NEG_INFINITY))
    };
    samples
        .iter()
        .filter(|s| s.refused.is_none())
        .fold(None, |best: Option<&Sample>, s| match best {
            Some(b) => {
                let (kb, ks) = (key(b), key(s));
                if ks.0 > kb.0 || (ks.0 == kb.0 && ks.1 > kb.1) {
                    Some(s)
                } else {
                    Some(b)
                }
            }
            None => Some(s),
        })
}

fn command(name: &str, b: &SpecimenBox, sp: &SynthParams) -> String {
    let preset = match b.preset {
        Preset::Cownose => "cownose",
        Preset::Atlantic => "atlantic",
    };
    let mut cmd = format!("raygait skeleton synth --preset {preset}");
    if let Some(p) = b.planform {
        let shape = match p {
            Planform::Rhomboid => "rhomboid",
            Planform::Ellipse => "ellipse",
        };
        let _ = write!(cmd, " --planform {shape}");
    }
    for (flag, v) in [("span", b.span), ("chord", b.chord)] {
        if let Some(v) = v {
            let _ = write!(cmd, " --{flag} {v}");
        }
    }
    if let Some(r) = b.radials {
        let _ = write!(cmd, " --radials {r}");
    }
    for (flag, param) in [
        ("segment-length", "segment_length"),
        ("irjp-alpha", "irjp_alpha_deg"),
        ("irjp-gamma", "irjp_gamma"),
        ("root-x", "root_x"),
        ("tip-v", "tip_v"),
    ] {
        if b.bounds().iter().any(|(n, v)| *n == param && v.is_some()) {
            let v = match param {
                "segment_length" => sp.segment_length,
                "irjp_alpha_deg" => sp.irjp_alpha_deg,
                "irjp_gamma" => sp.irjp_gamma,
                "root_x" => sp.root_x,
                _ => sp.tip_v,
            };
            let _ = write!(cmd, " --{flag} {v}");
        }
    }
    let _ = write!(cmd, " --out-file {name}.csv");
    cmd
}

/// Samples the box and evaluates every finding at each sample, in
/// parallel, reporting finished samples to `progress`; writes nothing.
pub(crate) fn evaluate_calibration(
    file: &ProblemFile,
    p: &CalibrateProblem,
    progress: OnProgress<'_>,
) -> Result<CalibrateReport> {
    if !(1..=MAX_CALIBRATE_SAMPLES).contains(&p.samples) {
        return Err(bad(
            file,
            format!(
                "`samples` = {}: must lie in 1..={MAX_CALIBRATE_SAMPLES}",
                p.samples
            ),
        ));
    }
    let (ff, f) = read_findings(&file.existing("findings", &p.findings)?)?;
    let f = &f;
    let dims = dims(file, p, f)?;
    check_split(file, p, f)?;
    // On the files as given first: an error there is the findings file's.
    let on_files = evaluate_findings_on(&ff, f, &BTreeMap::new())?;
    crossval::check_seeds(file, p)?;
    let done = Counter::new(p.samples * (1 + p.cv_seeds.len()), progress);
    let draw = |seed| sample_box(&ff, f, p, &dims, seed, &done);
    let samples = draw(p.seed);
    if samples.iter().all(|s| s.refused.is_some()) {
        return Err(bad(
            file,
            format!(
                "every one of the {} samples was refused; the first: {}",
                samples.len(),
                samples[0].refused.clone().unwrap_or_default()
            ),
        ));
    }
    let evaluated: Vec<&Sample> = samples.iter().filter(|s| s.refused.is_none()).collect();
    let most = evaluated
        .iter()
        .map(|s| s.calibrate_held)
        .max()
        .unwrap_or(0);
    let best: Vec<&Sample> = evaluated
        .iter()
        .copied()
        .filter(|s| s.calibrate_held == most)
        .collect();
    let holding = |set: &[&Sample], ids: &[String]| {
        set.iter()
            .filter(|s| ids.iter().all(|id| s.holds.get(id) == Some(&true)))
            .count()
    };
    let robustness = on_files
        .findings
        .iter()
        .map(|finding| {
            let one = std::slice::from_ref(&finding.id);
            let held = holding(&evaluated, one);
            let n = evaluated.len();
            let fraction = held as f64 / n as f64;
            Robustness {
                id: finding.id.clone(),
                role: if p.calibrate.contains(&finding.id) {
                    "calibrate"
                } else {
                    "validate"
                }
                .into(),
                held,
                evaluated: n,
                fraction,
                se: (fraction * (1.0 - fraction) / n as f64).sqrt(),
                holds_on_files: finding.holds,
                held_among_best: holding(&best, one),
            }
        })
        .collect();
    let chosen = choose(&samples).map(|s| {
        let x: Vec<f64> = dims.iter().map(|d| s.parameters[&d.key()]).collect();
        let params = synth_params(p, &dims, &x);
        Chosen {
            index: s.index,
            calibrate_held: s.calibrate_held,
            calibrate_total: p.calibrate.len(),
            validate: p
                .validate
                .iter()
                .map(|id| (id.clone(), s.holds[id]))
                .collect(),
            commands: params
                .iter()
                .map(|(n, sp)| command(n, &p.boxes[n], sp))
                .collect(),
            best: best.len(),
            validate_together_best: holding(&best, &p.validate),
            validate_together_all: holding(&evaluated, &p.validate),
        }
    });
    let chosen = chosen.ok_or_else(|| bad(file, "no sample was evaluated".into()))?;
    let cross_validation = (!p.cv_seeds.is_empty()).then(|| crossval::cross_validate(p, draw));
    Ok(CalibrateReport {
        dims,
        seed: p.seed,
        robustness,
        chosen,
        samples,
        cross_validation,
    })
}

/// `p.samples` points drawn uniformly from the box by the one stream of
/// `seed` (SplitMix64, unkeyed: one stream per run), each judged on every
/// finding, in parallel; each finished sample ticks `done`.
fn sample_box(
    ff: &ProblemFile,
    f: &FindingsProblem,
    p: &CalibrateProblem,
    dims: &[Dim],
    seed: u64,
    done: &Counter<'_>,
) -> Vec<Sample> {
    let mut rng = SplitMix64(seed);
    let points: Vec<Vec<f64>> = (0..p.samples)
        .map(|_| dims.iter().map(|d| rng.range(d.lo, d.hi)).collect())
        .collect();
    points
        .into_par_iter()
        .enumerate()
        .map(|(index, x)| {
            let got = evaluate_point(ff, f, &synth_params(p, dims, &x));
            done.tick();
            judge_sample(index, p, dims, &x, got)
        })
        .collect()
}

/// Runs the calibration: writes `calibrate.json`, `samples.csv`,
/// `calibrate.md`, the `robustness` figure (`.svg`, `.png`) and the chosen
/// sample's skeletons (`<specimen>.csv`) to the output folder; returns the
/// lines to show.
pub(crate) fn run_calibrate(
    file: &ProblemFile,
    p: &CalibrateProblem,
    progress: OnProgress<'_>,
) -> Result<Vec<String>> {
    let dir = file.output_dir(&p.report.out)?;
    let report = evaluate_calibration(file, p, progress)?;
    let out = OutputSet::open(&dir)?;
    out.write("calibrate.json", json(&report)?.as_bytes())?;
    out.write("samples.csv", report.csv().as_bytes())?;
    let md = report.markdown();
    out.write("calibrate.md", md.as_bytes())?;
    for (name, text) in reconstructed(file, p, &report)? {
        out.write(name, text.as_bytes())?;
    }
    let fig = FractionsFigure {
        title: p
            .report
            .shown_title()
            .unwrap_or_else(|| "Robustness of the findings".into()),
        subtitle: format!(
            "fraction of {} sampled anatomies in which each finding holds (blue: calibration, orange: held out), +-1 binomial SE",
            report.robustness.first().map_or(0, |r| r.evaluated)
        ),
        bars: report
            .robustness
            .iter()
            .map(|r| FractionBar {
                label: r.id.clone(),
                fraction: r.fraction,
                se: r.se,
                held_out: r.role == "validate",
            })
            .collect(),
    };
    let rows = u32::try_from(fig.bars.len()).unwrap_or(u32::MAX).min(200);
    save(&fig, &out.path("robustness"), (900, 140 + 34 * rows))?;
    let mut lines = out.warning_lines();
    out.commit()?;
    lines.extend(p.report.shown_title());
    lines.push(md);
    lines.push(format!("wrote {}", dir.display()));
    Ok(lines)
}
