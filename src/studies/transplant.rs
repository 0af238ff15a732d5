//! The paper's planform perturbation as a runnable study
//! (Russo et al. 2015, section 3.3, figures 7 and 11): one skeleton's joint
//! arrangement forced into another's planform
//! ([`crate::geometry::transplant`]), both run under the target's inputs
//! (part 1), the transplant under a second gait (part 2), and optionally
//! the transplant's largest feasible amplitude against the IRJP angle
//! (part 3). Writes its results (JSON, CSV, figures) to a folder, every
//! file atomically, and returns the lines to show the user.

use crate::analysis::amplitude::AmplitudeOracle;
use crate::analysis::sensitivity::{EdgeMotion, MidspanTrailingEdge};
use crate::error::Result;
use crate::geometry::irjp::{apply_pattern, IrjpOptions, Pattern};
use crate::geometry::transplant::{transplant, Transplant, TransplantSettings};
use crate::io::skeleton::skeleton_csv;
use crate::io::table::{Cell, Table};
use crate::io::OutputSet;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::{Limits, RegionSet, Verdict};
use crate::model::skeleton::Skeleton;
use crate::plot::kit::region_outline;
use crate::plot::save;
use crate::plot::studies::{planform_size, Curve, LinePlot, StrainMapFigure, StrainPanel};
use crate::request::{LimitsSpec, Report, Unknown};
use crate::studies::experiments::{default_steps, json};
use crate::synth::skeleton::SynthParams;
use plotters::style::RGBColor;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The paper's reference figures, shown beside the measured ones.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperFigures {
    /// Mid-span trailing-edge vertical displacement of the real cownose
    /// skeleton under its inputs (mm; "approximately 30 mm").
    pub real_mm: f64,
    /// The same for the transplanted skeleton (mm; "approximately 15 mm").
    pub transplant_mm: f64,
}

/// How the alpha sweep changes the IRJP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SweepMethod {
    /// Regenerate the source from a generator preset with
    /// `irjp_alpha_deg = alpha` and transplant it again (joints and
    /// segments change with alpha).
    Generator,
    /// Rotate the joint lines of the transplant by alpha (`irjp::Pattern`);
    /// only small angles keep every joint between its neighbours.
    Pattern,
}

/// The IRJP sweep of part 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// How alpha changes the skeleton.
    pub method: SweepMethod,
    /// Generator preset of the source (`atlantic`, `cownose` or their
    /// `reconstructed_` forms, see `SynthParams::named`), for
    /// `method = "generator"`.
    #[serde(default)]
    pub preset: Option<String>,
    /// The angles (deg).
    pub alpha_deg: Vec<f64>,
    /// Pivot (u, v) for `method = "pattern"`; default `irjp::default_pivot`.
    #[serde(default)]
    pub pivot: Option<[f64; 2]>,
}

/// `kind = "transplant"`: the paper's planform perturbation (see `transplant`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransplantProblem {
    /// The title and the output folder.
    #[serde(flatten)]
    pub report: Report,
    /// The skeleton whose joint arrangement is transplanted.
    pub source: PathBuf,
    /// The skeleton whose planform, R, span and aspect ratio it takes.
    pub target: PathBuf,
    /// The region file of failure-strain limits (applied to both
    /// skeletons; required) and the level k.
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// Samples per cycle.
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// Shortest added last piece (fraction of the median segment).
    #[serde(default = "default_min_fraction")]
    pub min_segment_fraction: f64,
    /// Cut radials that reach past the target margin.
    #[serde(default)]
    pub trim: bool,
    /// Part 1: the gait both skeletons run (the target's own inputs).
    pub part1: GaitDeg,
    /// Part 2: the gait that should bring the transplant's displacement
    /// close to the target's.
    pub part2: GaitDeg,
    /// Part 3: the IRJP sweep (largest feasible amplitude against alpha).
    #[serde(default)]
    pub sweep: Option<SweepSpec>,
    /// The paper's figures, for the side-by-side report.
    #[serde(default)]
    pub paper: Option<PaperFigures>,
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

fn default_min_fraction() -> f64 {
    0.35
}

/// One skeleton under one gait: the measured figures of parts 1 and 2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseResult {
    /// What ran.
    pub label: String,
    /// The gait (degrees).
    pub gait: GaitDeg,
    /// Mid-span trailing-edge motion.
    pub trailing_edge: EdgeMotion,
    /// Largest peak strain (fraction).
    pub peak_strain: f64,
    /// Every link within its limit.
    pub feasible: bool,
    /// Area fraction over its limit.
    pub exceed_area_fraction: f64,
    /// Largest peak strain / limit over the links.
    pub max_share_of_limit: f64,
    /// Per-link peak strains (for the figures).
    #[serde(skip)]
    pub link_peaks: Vec<f64>,
    /// z of the mid-span trailing edge at each sample (mm).
    #[serde(skip)]
    pub edge_z: Vec<f64>,
}

/// Runs `skel` under `gait` (`steps` samples per cycle) and measures its
/// mid-span trailing edge and its strains against `set`'s limits at level
/// `level`: one case of the study.
pub(crate) fn run_case(
    label: &str,
    skel: &Skeleton,
    gait: Gait,
    set: &RegionSet,
    level: f64,
    steps: usize,
) -> Result<CaseResult> {
    let mut ws = Workspace::uniform(skel, steps, EvalOptions::default())?;
    evaluate(skel, &mut ws, &gait)?;
    let edge = MidspanTrailingEdge::new(skel)?;
    let limits = Limits::new(skel, set, level)?;
    let v = Verdict::new(skel, &ws, &limits);
    Ok(CaseResult {
        label: label.into(),
        gait: gait.into(),
        trailing_edge: edge.motion(&ws),
        peak_strain: ws.max_peak_strain(),
        feasible: v.feasible,
        exceed_area_fraction: v.exceed_area_fraction,
        max_share_of_limit: v
            .link_share
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max),
        link_peaks: (0..skel.links().len()).map(|l| ws.peak_strain(l)).collect(),
        edge_z: (0..ws.samples()).map(|k| edge.z(&ws, k)).collect(),
    })
}

/// One angle of the sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct SweepPoint {
    /// alpha (deg).
    pub alpha_deg: f64,
    /// Largest feasible amplitude (mm); `null` when the skeleton was refused.
    pub amplitude_mm: Option<f64>,
    /// S of the swept skeleton.
    pub max_segments: Option<usize>,
    /// Why the skeleton was refused.
    pub refused: Option<String>,
}

/// Everything the transplant study measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct TransplantReport {
    /// How the transplant was built.
    pub transplant: Transplant,
    /// R, S, links, span, chord of the transplant.
    pub radials: usize,
    /// S of the transplant.
    pub max_segments: usize,
    /// Links of the transplant.
    pub links: usize,
    /// Span of the transplant (mm).
    pub span_mm: f64,
    /// Chord of the transplant (mm).
    pub chord_mm: f64,
    /// Target R.
    pub target_radials: usize,
    /// Target span (mm).
    pub target_span_mm: f64,
    /// Target chord (mm).
    pub target_chord_mm: f64,
    /// Part 1: target and transplant under `part1`.
    pub part1: [CaseResult; 2],
    /// Part 2: transplant under `part2`.
    pub part2: CaseResult,
    /// Largest feasible amplitude of the target (mm).
    pub target_amplitude_mm: f64,
    /// Part 3.
    pub sweep: Vec<SweepPoint>,
    /// Sweep method.
    pub sweep_method: Option<SweepMethod>,
    /// The paper's figures.
    pub paper: Option<PaperFigures>,
    /// Which measure is compared with the paper.
    pub compared_measure: &'static str,
    /// Both readings of figure 11 (see [`Figure11`]).
    pub figure11: Figure11,
}

/// One reading of figure 11's "vertical joint displacement at the mid-span
/// trailing edge", taken on the three cases of parts 1 and 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reading {
    /// The phase read (cycles, omega t / 2 pi) for the instant reading;
    /// `None` for the amplitude.
    pub phase_cycles: Option<f64>,
    /// The target under the part 1 gait (mm).
    pub target_mm: f64,
    /// The transplant under the part 1 gait (mm).
    pub transplant_mm: f64,
    /// The transplant under the part 2 gait (mm).
    pub part2_mm: f64,
}

/// Both readings of figure 11, and which one the paper's text supports.
///
/// In this model Nc only shifts each radial's phase (Phi = 2 pi Nc / R), so
/// the largest z over the cycle at a fixed joint of the cownose-like
/// planform barely moves with Nc; the paper nevertheless reports that Nc
/// 0.2 -> 0.7 with Ns 0 brings the transplant's displacement close to the
/// cownose's. Its figure 11 (like figures 4, 5 and 10) draws "displacement
/// plots": the fin at one instant of the cycle. So the text supports the
/// instant reading: every fin at the same phase, the one at which the
/// target's point is highest (its "approximately 30 mm").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Figure11 {
    /// The largest upward z over the cycle, each case at its own instant.
    pub amplitude: Reading,
    /// z at one instant: the sample at which the target's point is highest.
    pub instant: Reading,
    /// The reading the paper supports: `"instant"`.
    pub supported: &'static str,
    /// Why, in one sentence.
    pub why: &'static str,
}

impl Figure11 {
    /// Both readings of `target`, `transplant` and `part2`, each sampled at
    /// the same phases of one cycle.
    pub fn read(target: &CaseResult, transplant: &CaseResult, part2: &CaseResult) -> Figure11 {
        let k = target.trailing_edge.k_max;
        let at = |c: &CaseResult| c.edge_z.get(k).copied().unwrap_or(f64::NAN);
        Figure11 {
            amplitude: Reading {
                phase_cycles: None,
                target_mm: target.trailing_edge.max_z_mm,
                transplant_mm: transplant.trailing_edge.max_z_mm,
                part2_mm: part2.trailing_edge.max_z_mm,
            },
            instant: Reading {
                phase_cycles: Some(k as f64 / target.edge_z.len().max(1) as f64),
                target_mm: at(target),
                transplant_mm: at(transplant),
                part2_mm: at(part2),
            },
            supported: "instant",
            why: "figure 11 draws displacement plots, the fin at one instant, and in this model Nc cannot change the amplitude at a fixed joint, yet the paper reports Nc 0.7 bringing the displacement close",
        }
    }
}

fn synthetic_note(paths: &[&Path]) -> Vec<String> {
    let synthetic = paths.iter().any(|p| {
        crate::io::read_text(p)
            .map(|t| {
                t.lines()
                    .take_while(|l| l.starts_with('#'))
                    .any(|l| l.contains("SYNTHETIC"))
            })
            .unwrap_or(false)
    });
    if synthetic {
        vec!["SYNTHETIC: built from synthetic skeletons (see their headers), not CT data.".into()]
    } else {
        Vec::new()
    }
}

/// Runs the transplant study: `p` read from `problem_file`, paths already
/// resolved into `source`, `target`, `regions`; the largest feasible
/// amplitudes (target and sweep) from `oracle`; writes to `dir`.
pub(crate) fn run_transplant(
    p: &TransplantProblem,
    problem_file: &Path,
    paths: [&Path; 3],
    oracle: &dyn AmplitudeOracle,
    dir: &Path,
) -> Result<(TransplantReport, Vec<String>)> {
    let [source_path, target_path, regions_path] = paths;
    let out = OutputSet::open(dir)?;
    let opts = crate::model::skeleton::SkeletonOptions::default();
    let (source, _) = crate::io::skeleton::read_skeleton(source_path, opts)?;
    let (target, _) = crate::io::skeleton::read_skeleton(target_path, opts)?;
    let set = RegionSet::read(regions_path)?;
    let settings = TransplantSettings {
        min_segment_fraction: p.min_segment_fraction,
        trim: p.trim,
    };
    let label = dir.join("transplant.csv");
    let t = transplant(&source, &target, &settings, &label)?;
    let skel = t.skeleton.clone();
    let g1: Gait = p.part1.into();
    let g2: Gait = p.part2.into();
    let real = run_case(
        "target, part 1 gait",
        &target,
        g1,
        &set,
        p.limits.level,
        p.steps,
    )?;
    let moved = run_case(
        "transplant, part 1 gait",
        &skel,
        g1,
        &set,
        p.limits.level,
        p.steps,
    )?;
    let part2 = run_case(
        "transplant, part 2 gait",
        &skel,
        g2,
        &set,
        p.limits.level,
        p.steps,
    )?;
    let target_amplitude_mm =
        oracle.max_amplitude(&target, &Limits::new(&target, &set, p.limits.level)?)?;
    let mut sweep = Vec::new();
    if let Some(sw) = &p.sweep {
        for &a in &sw.alpha_deg {
            let built: Result<Skeleton> = match sw.method {
                SweepMethod::Generator => {
                    let mut params =
                        SynthParams::named(sw.preset.as_deref().unwrap_or("atlantic"))?;
                    params.irjp_alpha_deg = a;
                    crate::synth::skeleton::generate(&params)
                        .and_then(|s| transplant(&s, &target, &settings, &label))
                        .map(|t| t.skeleton)
                }
                SweepMethod::Pattern => {
                    let pat = Pattern {
                        alpha: a.to_radians(),
                        spacing: 1.0,
                        pivot: sw.pivot,
                    };
                    apply_pattern(&skel, &pat, &IrjpOptions::default(), &label)
                }
            };
            sweep.push(match built {
                Ok(s) => {
                    let lim = Limits::new(&s, &set, p.limits.level)?;
                    SweepPoint {
                        alpha_deg: a,
                        amplitude_mm: Some(oracle.max_amplitude(&s, &lim)?),
                        max_segments: Some(s.max_segments()),
                        refused: None,
                    }
                }
                Err(e) => SweepPoint {
                    alpha_deg: a,
                    amplitude_mm: None,
                    max_segments: None,
                    refused: Some(e.to_string()),
                },
            });
        }
    }
    let figure11 = Figure11::read(&real, &moved, &part2);
    let report = TransplantReport {
        radials: skel.radials(),
        max_segments: skel.max_segments(),
        links: skel.links().len(),
        span_mm: skel.span(),
        chord_mm: skel.chord(),
        target_radials: target.radials(),
        target_span_mm: target.span(),
        target_chord_mm: target.chord(),
        transplant: t,
        part1: [real, moved],
        part2,
        target_amplitude_mm,
        sweep,
        sweep_method: p.sweep.as_ref().map(|s| s.method),
        paper: p.paper,
        compared_measure: "max_z_mm: the largest upward displacement of the mid-span trailing edge from the rest plane over the cycle",
        figure11,
    };
    write_transplant(
        &report,
        p,
        problem_file,
        &[source_path, target_path],
        (&skel, &target),
        &set,
        &out,
    )?;
    let mut lines = out.warning_lines();
    out.commit()?;
    lines.extend(transplant_lines(&report, p, dir));
    Ok((report, lines))
}

fn write_transplant(
    rep: &TransplantReport,
    p: &TransplantProblem,
    problem_file: &Path,
    inputs: &[&Path],
    (skel, target): (&Skeleton, &Skeleton),
    set: &RegionSet,
    out: &OutputSet,
) -> Result<()> {
    let mut header = synthetic_note(inputs);
    header.extend([
        format!(
            "TRANSPLANT: the joint arrangement of {} forced into the planform of {}",
            p.source.display(),
            p.target.display()
        ),
        "(Russo et al. 2015, section 3.3): segments added at the margin, radials removed to match R,".into(),
        "scaled to the target span and aspect ratio. See raygait's transplant module.".into(),
        format!("Remake with: raygait run {}", problem_file.display()),
    ]);
    out.write("transplant.csv", skeleton_csv(skel, &header).as_bytes())?;
    out.write("summary.json", json(rep)?.as_bytes())?;
    out.write("sweep.csv", sweep_csv(&rep.sweep).as_bytes())?;
    save(
        &strain_maps(rep, (skel, target), set),
        &out.path("strain_map"),
        planform_size(target, 3, 110),
    )?;
    save(&edge_motion(rep), &out.path("edge_motion"), (820, 500))?;
    if let Some(fig) = sweep_plot(rep) {
        save(&fig, &out.path("sweep"), (820, 500))?;
    }
    Ok(())
}

/// Both readings of figure 11, side by side, and the one the paper supports.
fn figure11_lines(f: &Figure11, paper: Option<PaperFigures>) -> Vec<String> {
    let row = |name: &str, r: &Reading| {
        format!(
            "  {name:<44} target {:6.2} mm  transplant {:6.2} mm  part 2 {:6.2} mm  (transplant / target {:.2})",
            r.target_mm,
            r.transplant_mm,
            r.part2_mm,
            r.transplant_mm / r.target_mm
        )
    };
    vec![
        format!(
            "figure 11 read two ways{}:",
            paper.map_or(String::new(), |p| format!(
                " (paper: target about {} mm, transplant about {} mm)",
                p.real_mm, p.transplant_mm
            ))
        ),
        row("amplitude (largest z over the cycle):", &f.amplitude),
        row(
            &format!(
                "instant (phase {:.2}, the target's highest):",
                f.instant.phase_cycles.unwrap_or(f64::NAN)
            ),
            &f.instant,
        ),
        format!(
            "  the paper supports the {} reading: {}",
            f.supported, f.why
        ),
    ]
}

/// `sweep.csv`: one row per angle, the reason in the last column when the
/// skeleton was refused.
fn sweep_csv(sweep: &[SweepPoint]) -> String {
    let mut table = Table::new(
        &[],
        "alpha_deg,amplitude_mm,max_segments,refused".split(','),
    );
    for s in sweep {
        match (s.amplitude_mm, &s.refused) {
            (Some(a), _) => table.row(&[
                s.alpha_deg.into(),
                a.into(),
                s.max_segments.unwrap_or(0).into(),
                Cell::Empty,
            ]),
            (None, r) => table.row(&[
                s.alpha_deg.into(),
                Cell::Empty,
                Cell::Empty,
                r.as_deref().unwrap_or_default().into(),
            ]),
        }
    }
    table.finish()
}

/// The three peak-strain maps (target, transplant, transplant under part 2)
/// on one scale, the mid-span trailing edge marked.
fn strain_maps<'a>(
    rep: &TransplantReport,
    (skel, target): (&'a Skeleton, &'a Skeleton),
    set: &RegionSet,
) -> StrainMapFigure<'a> {
    let [real, moved] = &rep.part1;
    let top = [real.peak_strain, moved.peak_strain, rep.part2.peak_strain]
        .iter()
        .fold(0.0f64, |a, &b| a.max(b));
    let panel = |s: &'a Skeleton, c: &CaseResult, title: String| StrainPanel {
        skeleton: s,
        peak: c.link_peaks.clone(),
        title,
        mark: MidspanTrailingEdge::new(s).ok().map(|e| {
            let a = s.rest_joint(e.radial_a, s.segments(e.radial_a));
            let b = s.rest_joint(e.radial_b, s.segments(e.radial_b));
            (a.x + e.weight * (b.x - a.x), a.y + e.weight * (b.y - a.y))
        }),
        regions: set
            .regions
            .iter()
            .map(|r| region_outline(s, &r.polygon))
            .collect(),
    };
    let gait_text = |g: &GaitDeg| format!("Nc {}, Ns {}", g.nc, g.ns);
    StrainMapFigure {
        panels: vec![
            panel(
                target,
                real,
                format!("(a) target: {}", gait_text(&real.gait)),
            ),
            panel(
                skel,
                moved,
                format!("(b) transplant: {}", gait_text(&moved.gait)),
            ),
            panel(
                skel,
                &rep.part2,
                format!("(c) transplant: {}", gait_text(&rep.part2.gait)),
            ),
        ],
        max: top,
        mark_label: "mid-span trailing edge".into(),
    }
}

/// The mid-span trailing edge's z over one cycle, the paper's figures as
/// reference lines.
fn edge_motion(rep: &TransplantReport) -> LinePlot {
    let phase = |n: usize| (0..=n).map(move |k| k as f64 / n as f64);
    let curve = |c: &CaseResult, color: RGBColor| Curve {
        label: c.label.clone(),
        points: phase(c.edge_z.len())
            .zip(c.edge_z.iter().chain(c.edge_z.first()))
            .map(|(t, &z)| (t, z))
            .collect(),
        color,
        markers_only: false,
    };
    let mut refs = Vec::new();
    if let Some(pf) = &rep.paper {
        refs.push((
            format!("paper, target: about {} mm", pf.real_mm),
            pf.real_mm,
            RGBColor(120, 120, 120),
        ));
        refs.push((
            format!("paper, transplant: about {} mm", pf.transplant_mm),
            pf.transplant_mm,
            RGBColor(190, 190, 190),
        ));
    }
    LinePlot {
        title: "Mid-span trailing edge: vertical displacement over one cycle".into(),
        caption: "z of the trailing-edge margin at half span against phase, for the target, the transplant and part 2; flat lines: the paper's values".into(),
        x_label: "phase (cycles)".into(),
        y_label: "z (mm)".into(),
        curves: vec![
            curve(&rep.part1[0], RGBColor(31, 119, 180)),
            curve(&rep.part1[1], RGBColor(214, 39, 40)),
            curve(&rep.part2, RGBColor(44, 160, 44)),
        ],
        references: refs,
    }
}

/// The largest feasible amplitude against alpha, refused angles marked at
/// zero; `None` without a sweep.
fn sweep_plot(rep: &TransplantReport) -> Option<LinePlot> {
    if rep.sweep.is_empty() {
        return None;
    }
    let ok: Vec<(f64, f64)> = rep
        .sweep
        .iter()
        .filter_map(|s| s.amplitude_mm.map(|a| (s.alpha_deg, a)))
        .collect();
    let refused: Vec<(f64, f64)> = rep
        .sweep
        .iter()
        .filter(|s| s.amplitude_mm.is_none())
        .map(|s| (s.alpha_deg, 0.0))
        .collect();
    let mut curves = vec![Curve {
        label: "transplant".into(),
        points: ok,
        color: RGBColor(214, 39, 40),
        markers_only: false,
    }];
    if !refused.is_empty() {
        curves.push(Curve {
            label: "refused (joints would collide)".into(),
            points: refused,
            color: RGBColor(120, 120, 120),
            markers_only: true,
        });
    }
    Some(LinePlot {
        title: "Largest feasible amplitude against the IRJP angle alpha".into(),
        caption: "fin-tip peak-to-peak amplitude of the largest gait within the strain limits, per joint-line angle; grey: angles refused".into(),
        x_label: "alpha (deg)".into(),
        y_label: "fin-tip amplitude, peak-to-peak (mm)".into(),
        curves,
        references: vec![(
            format!("target ({:.0} mm)", rep.target_amplitude_mm),
            rep.target_amplitude_mm,
            RGBColor(31, 119, 180),
        )],
    })
}

fn transplant_lines(rep: &TransplantReport, p: &TransplantProblem, dir: &Path) -> Vec<String> {
    let t = &rep.transplant;
    let mut lines = Vec::new();
    lines.extend(p.report.shown_title());
    lines.push(format!(
        "transplant: R = {} (target {}), S = {}, {} links, span {:.3} mm (target {:.3}), chord {:.3} mm (target {:.3})",
        rep.radials,
        rep.target_radials,
        rep.max_segments,
        rep.links,
        rep.span_mm,
        rep.target_span_mm,
        rep.chord_mm,
        rep.target_chord_mm
    ));
    lines.push(format!(
        "  {} radials extended ({} joints added), {} already past the target margin{}, {} removed; {:.1}% of the link area lies outside the target planform",
        t.extended_radials,
        t.added_joints,
        t.beyond_target.len(),
        if p.trim { format!(" ({} trimmed, {} dropped)", t.trimmed_radials, t.dropped_radials.len()) } else { String::new() },
        t.removed_radials.len(),
        100.0 * t.outside_area_fraction
    ));
    let row = |c: &CaseResult, paper: Option<f64>| {
        format!(
            "  {:<26} max z {:6.2} mm  p-p {:6.2} mm{}  peak strain {:6.2}%  {} ({:.1}% of area over)",
            c.label,
            c.trailing_edge.max_z_mm,
            c.trailing_edge.peak_to_peak_mm,
            paper.map_or(String::new(), |v| format!("  (paper: about {v} mm)")),
            100.0 * c.peak_strain,
            if c.feasible { "feasible" } else { "NOT feasible" },
            100.0 * c.exceed_area_fraction
        )
    };
    lines.push("mid-span trailing edge (x = span/2), vertical displacement:".into());
    lines.push(row(&rep.part1[0], rep.paper.map(|p| p.real_mm)));
    lines.push(row(&rep.part1[1], rep.paper.map(|p| p.transplant_mm)));
    lines.push(row(&rep.part2, None));
    lines.extend(figure11_lines(&rep.figure11, rep.paper));
    if !rep.sweep.is_empty() {
        lines.push(format!(
            "largest feasible amplitude (target: {:.1} mm):",
            rep.target_amplitude_mm
        ));
        for s in &rep.sweep {
            match (s.amplitude_mm, &s.refused) {
                (Some(a), _) => lines.push(format!(
                    "  alpha {:+6.1} deg: {a:7.1} mm (S = {})",
                    s.alpha_deg,
                    s.max_segments.unwrap_or(0)
                )),
                (None, r) => lines.push(format!(
                    "  alpha {:+6.1} deg: refused: {}",
                    s.alpha_deg,
                    r.clone().unwrap_or_default()
                )),
            }
        }
    }
    lines.push(format!("wrote {}", dir.display()));
    lines
}
