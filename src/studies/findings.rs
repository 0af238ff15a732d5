//! The findings check: each published finding of Russo et al. (2015)
//! measured on the data a problem file names, and judged under a criterion
//! written in that file.
//!
//! The findings are those of sections 4.1 (the rigid-segment check, the
//! up:down flap ratios and the fit errors of the Table 1 inputs) and 4.3
//! (the swap study of figure 10 and the planform perturbation of figure 11).
//! Every number comes from the library's own computation: the swap row
//! ([`crate::studies::swap::measure_row`]), the transplant cases and both
//! readings of figure 11 ([`crate::studies::transplant`]), the simulate
//! summary ([`crate::analysis::report::SimulateSummary`]), the fit
//! ([`crate::analysis::fit::fit_track`]) and the rigidity check
//! ([`crate::io::rigidity::check_files`]).
//!
//! A criterion is a list of conditions, each a measured quantity, a
//! comparison (`at_least`, `at_most`) and a value: a threshold, a direction
//! (a position such as `peak_v`, 0 at the leading edge) or a ratio (such as
//! `transplant_over_target`). A finding holds when every condition does.
//! The paper's words are carried along for the report and never compared.

use crate::analysis::fit::{fit_track, FitSettings};
use crate::analysis::report::{margin_range, SimulateSummary};
use crate::analysis::rigidity::RigidityOptions;
use crate::error::{toml_error, Error, InputError, Result};
use crate::geometry::transplant::{transplant, TransplantSettings};
use crate::io::rigidity::check_files;
use crate::io::track::read_track;
use crate::io::OutputSet;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::{Limits, RegionSet, Verdict};
use crate::model::skeleton::Skeleton;
use crate::request::{keys_of, refuse_unknown, LimitsSpec, Report, Unknown};
use crate::studies::experiments::{default_steps, json};
use crate::studies::file::ProblemFile;
use crate::studies::swap::{measure_row, SwapRow};
use crate::studies::transplant::{run_case, CaseResult, Figure11};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `kind = "findings"`: the published findings, each under its criterion.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FindingsProblem {
    /// The title and the output folder (`findings.json`, `findings.md`).
    #[serde(flatten)]
    pub report: Report,
    /// The level k of the limits mean - k*SD (each specimen names its
    /// region file).
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// Samples per cycle.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// The specimens: skeleton, limits, own inputs and tracked fin edge.
    #[serde(rename = "specimen")]
    pub specimens: Vec<Specimen>,
    /// The planform perturbation, for `of = "transplant"` findings.
    #[serde(default)]
    pub transplant: Option<TransplantSpec>,
    /// The rigid-segment check's scans, for `of = "rigidity"` findings.
    #[serde(default)]
    pub rigidity: Option<RigiditySpec>,
    /// The findings.
    #[serde(rename = "finding")]
    pub findings: Vec<FindingSpec>,
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

/// One specimen.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Specimen {
    /// Short name, used by the findings.
    pub name: String,
    /// Joint table CSV.
    pub skeleton: PathBuf,
    /// Region file of its failure-strain limits.
    pub regions: PathBuf,
    /// Tracked fin edge (tidy CSV), for `of = "fit"` findings.
    #[serde(default)]
    pub track: Option<PathBuf>,
    /// Its own (Table 1) inputs, in degrees.
    pub gait: GaitDeg,
}

/// The planform perturbation (paper section 3.3, figure 11).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransplantSpec {
    /// Specimen whose joint arrangement is moved.
    pub source: String,
    /// Specimen whose planform, limits and inputs (part 1) it takes.
    pub target: String,
    /// Part 2 inputs (degrees).
    pub part2: GaitDeg,
    /// Shortest added segment, as a fraction of the radial's median.
    #[serde(default = "default_min_fraction")]
    pub min_segment_fraction: f64,
    /// Cut radials back to the target outline.
    #[serde(default)]
    pub trim: bool,
}

fn default_min_fraction() -> f64 {
    TransplantSettings::default().min_segment_fraction
}

/// The rigid-segment check's scans.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigiditySpec {
    /// Flat scan (joint table).
    pub flat: PathBuf,
    /// Deformed scan (joint table).
    pub deformed: PathBuf,
}

/// What a finding measures.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
#[serde(tag = "of", rename_all = "snake_case", deny_unknown_fields)]
pub enum Measure {
    /// One swap run: `skeleton` driven by the inputs of specimen `inputs`.
    /// Quantities: `peak_strain`, `peak_u`, `peak_v`, `area_below_5pct`,
    /// `max_share_of_limit`, `exceed_area_fraction`.
    Swap {
        /// Specimen whose skeleton runs.
        skeleton: String,
        /// Specimen whose inputs drive it.
        inputs: String,
    },
    /// The mid-span trailing edge of the transplant study under one
    /// reading of figure 11. Quantities: `target_mm`, `transplant_mm`,
    /// `transplant_over_target`, `part2_mm`, `part2_over_target`,
    /// `part1_max_share_of_limit`, `part2_max_share_of_limit`,
    /// `part2_exceed_area_fraction`.
    Transplant {
        /// How displacement is read.
        reading: ReadingKind,
    },
    /// The up:down flap of a specimen under its own inputs, at the margin
    /// joint of largest motion. Quantities: `up_mm`, `down_mm`,
    /// `down_over_up` (0 when the joint never goes below rest).
    UpDown {
        /// Specimen.
        specimen: String,
    },
    /// The fit of a gait to the specimen's track (no limits). Quantities:
    /// `error_by_amplitude`, `nrmse`.
    Fit {
        /// Specimen.
        specimen: String,
    },
    /// The rigid-segment check. Quantity: `difference_percent` (largest
    /// over the radials).
    Rigidity,
}

/// Which reading of figure 11 (see [`Figure11`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReadingKind {
    /// The largest upward z over the cycle.
    Amplitude,
    /// z at the instant the target's point is highest.
    Instant,
}

/// A comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Op {
    /// measured >= value.
    AtLeast,
    /// measured <= value.
    AtMost,
}

/// One condition of a criterion.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Condition {
    /// Name of a measured quantity.
    pub quantity: String,
    /// The comparison.
    pub op: Op,
    /// The value compared with.
    pub value: f64,
    /// Why this value (the paper's wording and the tolerance).
    #[serde(default)]
    pub why: String,
}

impl Condition {
    /// Whether `measured` meets the condition; a non-finite value never does.
    pub fn holds(&self, measured: f64) -> bool {
        measured.is_finite()
            && match self.op {
                Op::AtLeast => measured >= self.value,
                Op::AtMost => measured <= self.value,
            }
    }

    /// How far `measured` lies inside the condition, in units of |value|
    /// (of 1 when the value is 0): non-negative exactly when it
    /// [`holds`](Condition::holds), negative by the normalized violation
    /// when not; negative infinity for a non-finite measurement.
    pub fn margin(&self, measured: f64) -> f64 {
        if !measured.is_finite() {
            return f64::NEG_INFINITY;
        }
        let scale = if self.value == 0.0 {
            1.0
        } else {
            self.value.abs()
        };
        match self.op {
            Op::AtLeast => (measured - self.value) / scale,
            Op::AtMost => (self.value - measured) / scale,
        }
    }
}

/// One finding in the problem file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FindingSpec {
    /// Short identifier.
    pub id: String,
    /// The paper's statement (quoted or restated).
    pub paper: String,
    /// What is measured.
    pub measure: Measure,
    /// Every condition must hold; at least one.
    pub criterion: Vec<Condition>,
}

/// One evaluated finding.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// Short identifier.
    pub id: String,
    /// Every condition of the criterion holds.
    pub holds: bool,
    /// The measured quantities.
    pub measured: BTreeMap<String, f64>,
    /// The paper's statement.
    pub paper: String,
    /// The criterion.
    pub criterion: Vec<Condition>,
    /// What was measured.
    pub measure: Measure,
}

/// Every finding evaluated (`findings.json`, `run --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FindingsReport {
    /// In the order of the problem file.
    pub findings: Vec<Finding>,
}

struct Loaded<'a> {
    spec: &'a Specimen,
    skel: Skeleton,
    set: RegionSet,
    limits: Limits,
    gait: Gait,
}

fn bad(file: &ProblemFile, what: String) -> Error {
    Error::input(&file.path, None, InputError::other(None, what))
}

fn load_specimens<'a>(
    file: &ProblemFile,
    p: &'a FindingsProblem,
    replaced: &BTreeMap<String, Skeleton>,
) -> Result<Vec<Loaded<'a>>> {
    if let Some(name) = replaced
        .keys()
        .find(|n| !p.specimens.iter().any(|s| &s.name == *n))
    {
        return Err(bad(file, format!("no [[specimen]] is named `{name}`")));
    }
    if p.limits.regions.is_some() {
        return Err(bad(
            file,
            "`regions` is a key of each [[specimen]], which names its own region file".into(),
        ));
    }
    let mut out: Vec<Loaded> = Vec::new();
    for spec in &p.specimens {
        if out.iter().any(|l| l.spec.name == spec.name) {
            return Err(bad(
                file,
                format!("two [[specimen]] entries are named `{}`", spec.name),
            ));
        }
        let skel = match replaced.get(&spec.name) {
            Some(s) => s.clone(),
            None => file.skeleton("skeleton", &spec.skeleton, None)?.0,
        };
        let set = RegionSet::read(&file.existing("regions", &spec.regions)?)?;
        let limits = Limits::new(&skel, &set, p.limits.level)?;
        let gait = Gait::from(spec.gait);
        gait.validate()?;
        out.push(Loaded {
            spec,
            skel,
            set,
            limits,
            gait,
        });
    }
    Ok(out)
}

/// A problem file that must be of `kind = "findings"`.
#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum FindingsOnly {
    Findings(FindingsProblem),
}

/// Reads a `kind = "findings"` problem file (any other kind is refused,
/// with the file and line).
pub(crate) fn read_findings(path: &Path) -> Result<(ProblemFile, FindingsProblem)> {
    let bytes = crate::io::read(path)?;
    let text =
        std::str::from_utf8(&bytes).map_err(|_| Error::input(path, None, InputError::NotText))?;
    let FindingsOnly::Findings(p) = toml::from_str(text).map_err(|e| toml_error(text, path, &e))?;
    refuse_unknown(text, path, &p.unknown, || keys_of(&p))?;
    let file = ProblemFile {
        path: path.to_path_buf(),
    };
    Ok((file, p))
}

/// Evaluates every finding of `p` (read from `file`); writes nothing.
pub fn evaluate_findings(file: &ProblemFile, p: &FindingsProblem) -> Result<FindingsReport> {
    evaluate_findings_on(file, p, &BTreeMap::new())
}

/// [`evaluate_findings`] with the skeletons of the specimens named in
/// `replaced` taken from it instead of their files (their regions, inputs
/// and tracks as the file gives them); refused when `replaced` names a
/// specimen the file does not have.
pub fn evaluate_findings_on(
    file: &ProblemFile,
    p: &FindingsProblem,
    replaced: &BTreeMap<String, Skeleton>,
) -> Result<FindingsReport> {
    check_findings(file, p)?;
    let specimens = load_specimens(file, p, replaced)?;
    let get = |name: &str| {
        specimens
            .iter()
            .find(|l| l.spec.name == name)
            .ok_or_else(|| bad(file, format!("no [[specimen]] is named `{name}`")))
    };
    let mut cases: Option<[CaseResult; 3]> = None;
    let mut out = Vec::new();
    for f in &p.findings {
        let measured = match &f.measure {
            Measure::Swap { skeleton, inputs } => {
                let sk = get(skeleton)?;
                swap_quantities(&swap(sk, &get(inputs)?.gait, p.steps)?)
            }
            Measure::Transplant { reading } => {
                if cases.is_none() {
                    cases = Some(transplant_cases(file, p, &get)?);
                }
                match &cases {
                    Some(c) => transplant_quantities(c, *reading),
                    None => BTreeMap::new(),
                }
            }
            Measure::UpDown { specimen } => up_down(get(specimen)?, p.steps)?,
            Measure::Fit { specimen } => fit_error(file, get(specimen)?)?,
            Measure::Rigidity => rigidity(file, p)?,
        };
        out.push(judge(file, f, measured)?);
    }
    Ok(FindingsReport { findings: out })
}

/// Refuses, before any work, a finding id given twice and a criterion
/// whose value is not a finite number (no measurement could meet it).
fn check_findings(file: &ProblemFile, p: &FindingsProblem) -> Result<()> {
    for (i, f) in p.findings.iter().enumerate() {
        if p.findings[..i].iter().any(|o| o.id == f.id) {
            return Err(bad(
                file,
                format!(
                    "finding id `{}` is given twice: each finding needs its own id",
                    crate::error::clip(&f.id)
                ),
            ));
        }
        if let Some(c) = f.criterion.iter().find(|c| !c.value.is_finite()) {
            return Err(bad(
                file,
                format!(
                    "finding `{}`: the criterion on `{}` has value {}, not a finite number",
                    crate::error::clip(&f.id),
                    crate::error::clip(&c.quantity),
                    c.value
                ),
            ));
        }
    }
    Ok(())
}

/// `f` judged on `measured`: refused when its criterion is empty or names
/// a quantity not measured.
fn judge(file: &ProblemFile, f: &FindingSpec, measured: BTreeMap<String, f64>) -> Result<Finding> {
    if f.criterion.is_empty() {
        return Err(bad(
            file,
            format!("finding `{}` has no criterion: give at least one", f.id),
        ));
    }
    let mut holds = true;
    for c in &f.criterion {
        match measured.get(&c.quantity) {
            Some(&v) => holds &= c.holds(v),
            None => {
                return Err(bad(
                    file,
                    format!(
                        "finding `{}`: `{}` is not measured by `of = {}` (measured: {})",
                        f.id,
                        c.quantity,
                        serde_json::to_value(&f.measure)
                            .ok()
                            .and_then(|v| v["of"].as_str().map(str::to_string))
                            .unwrap_or_default(),
                        measured.keys().cloned().collect::<Vec<_>>().join(", ")
                    ),
                ))
            }
        }
    }
    Ok(Finding {
        id: f.id.clone(),
        holds,
        measured,
        paper: f.paper.clone(),
        criterion: f.criterion.clone(),
        measure: f.measure.clone(),
    })
}

fn evaluated(skel: &Skeleton, gait: &Gait, steps: usize) -> Result<Workspace> {
    let opts = EvalOptions {
        derivatives: false,
        record: false,
    };
    let mut ws = Workspace::uniform(skel, steps, opts)?;
    evaluate(skel, &mut ws, gait)?;
    Ok(ws)
}

fn swap(sk: &Loaded, gait: &Gait, steps: usize) -> Result<SwapRow> {
    let ws = evaluated(&sk.skel, gait, steps)?;
    let verdict = Verdict::new(&sk.skel, &ws, &sk.limits);
    Ok(measure_row(&sk.skel, &ws, &verdict, &sk.spec.name, ""))
}

fn swap_quantities(r: &SwapRow) -> BTreeMap<String, f64> {
    BTreeMap::from([
        ("peak_strain".into(), r.peak_strain),
        ("peak_u".into(), r.peak_u),
        ("peak_v".into(), r.peak_v),
        ("area_below_5pct".into(), r.area_below_5pct),
        ("max_share_of_limit".into(), r.max_share_of_limit),
        ("exceed_area_fraction".into(), r.exceed_area_fraction),
    ])
}

/// Target and transplant under the target's inputs, the transplant under
/// part 2, all against the target's limits.
fn transplant_cases<'a>(
    file: &ProblemFile,
    p: &FindingsProblem,
    get: &impl Fn(&str) -> Result<&'a Loaded<'a>>,
) -> Result<[CaseResult; 3]> {
    let t = p.transplant.as_ref().ok_or_else(|| {
        bad(
            file,
            "an `of = \"transplant\"` finding needs a [transplant] table".into(),
        )
    })?;
    let (src, tgt) = (get(&t.source)?, get(&t.target)?);
    let settings = TransplantSettings {
        min_segment_fraction: t.min_segment_fraction,
        trim: t.trim,
    };
    let label = file.path.with_file_name("transplant");
    let moved = transplant(&src.skel, &tgt.skel, &settings, &label)?.skeleton;
    let part2 = Gait::from(t.part2);
    part2.validate()?;
    let run = |label: &str, s: &Skeleton, g: Gait| {
        run_case(label, s, g, &tgt.set, p.limits.level, p.steps)
    };
    Ok([
        run("target", &tgt.skel, tgt.gait)?,
        run("transplant", &moved, tgt.gait)?,
        run("transplant, part 2", &moved, part2)?,
    ])
}

fn transplant_quantities(cases: &[CaseResult; 3], reading: ReadingKind) -> BTreeMap<String, f64> {
    let [target, moved, part2] = cases;
    let fig = Figure11::read(target, moved, part2);
    let r = match reading {
        ReadingKind::Amplitude => fig.amplitude,
        ReadingKind::Instant => fig.instant,
    };
    BTreeMap::from([
        ("target_mm".into(), r.target_mm),
        ("transplant_mm".into(), r.transplant_mm),
        (
            "transplant_over_target".into(),
            r.transplant_mm / r.target_mm,
        ),
        ("part2_mm".into(), r.part2_mm),
        ("part2_over_target".into(), r.part2_mm / r.target_mm),
        ("part1_max_share_of_limit".into(), moved.max_share_of_limit),
        ("part2_max_share_of_limit".into(), part2.max_share_of_limit),
        (
            "part2_exceed_area_fraction".into(),
            part2.exceed_area_fraction,
        ),
    ])
}

fn up_down(sp: &Loaded, steps: usize) -> Result<BTreeMap<String, f64>> {
    let ws = evaluated(&sp.skel, &sp.gait, steps)?;
    let summary = SimulateSummary::new(&sp.skel, &ws, &sp.gait);
    let (hi, lo) = margin_range(&ws, summary.amplitude_radial);
    let down = (-lo).max(0.0);
    Ok(BTreeMap::from([
        ("up_mm".into(), hi),
        ("down_mm".into(), down),
        ("down_over_up".into(), down / hi),
    ]))
}

fn fit_error(file: &ProblemFile, sp: &Loaded) -> Result<BTreeMap<String, f64>> {
    let path = sp.spec.track.as_ref().ok_or_else(|| {
        bad(
            file,
            format!(
                "an `of = \"fit\"` finding on `{}` needs its [[specimen]] to name a `track`",
                sp.spec.name
            ),
        )
    })?;
    let track = read_track(&file.existing("track", path)?, None)?;
    let o = fit_track(&sp.skel, &track, None, &FitSettings::default())?;
    Ok(BTreeMap::from([
        ("error_by_amplitude".into(), o.report.fit.error_by_amplitude),
        ("nrmse".into(), o.report.fit.nrmse),
    ]))
}

fn rigidity(file: &ProblemFile, p: &FindingsProblem) -> Result<BTreeMap<String, f64>> {
    let r = p.rigidity.as_ref().ok_or_else(|| {
        bad(
            file,
            "an `of = \"rigidity\"` finding needs a [rigidity] table".into(),
        )
    })?;
    let rep = check_files(
        &file.existing("flat", &r.flat)?,
        &file.existing("deformed", &r.deformed)?,
        None,
        &RigidityOptions::default(),
    )?;
    let worst = rep
        .radials
        .iter()
        .map(|r| r.difference_percent)
        .fold(f64::NAN, f64::max);
    Ok(BTreeMap::from([("difference_percent".into(), worst)]))
}

impl FindingsReport {
    /// The report as a markdown table, one row per finding.
    pub fn markdown(&self) -> String {
        let mut out = String::from(
            "| finding | holds | measured | criterion | paper |\n|---|---|---|---|---|\n",
        );
        for f in &self.findings {
            let mut measured: Vec<String> = Vec::new();
            for c in &f.criterion {
                let v = f.measured.get(&c.quantity).copied().unwrap_or(f64::NAN);
                let shown = format!("{} = {v:.4}", c.quantity);
                if !measured.contains(&shown) {
                    measured.push(shown);
                }
            }
            let criterion: Vec<String> = f
                .criterion
                .iter()
                .map(|c| {
                    let op = match c.op {
                        Op::AtLeast => ">=",
                        Op::AtMost => "<=",
                    };
                    format!("{} {op} {}", c.quantity, c.value)
                })
                .collect();
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} |",
                f.id,
                if f.holds { "yes" } else { "**no**" },
                measured.join("; "),
                criterion.join("; "),
                f.paper
            );
        }
        out
    }
}

/// Runs the findings check: writes `findings.json` and `findings.md` to
/// the output folder; returns the report and the lines to show.
pub(crate) fn run_findings(
    file: &ProblemFile,
    p: &FindingsProblem,
) -> Result<(FindingsReport, Vec<String>)> {
    let dir = file.output_dir(&p.report.out)?;
    let out = OutputSet::open(&dir)?;
    let report = evaluate_findings(file, p)?;
    out.write("findings.json", json(&report)?.as_bytes())?;
    let md = report.markdown();
    out.write("findings.md", md.as_bytes())?;
    let mut lines = out.warning_lines();
    out.commit()?;
    lines.extend(p.report.shown_title());
    let held = report.findings.iter().filter(|f| f.holds).count();
    lines.push(md);
    lines.push(format!("{held} of {} findings hold", report.findings.len()));
    lines.push(format!("wrote {}", dir.display()));
    Ok((report, lines))
}
