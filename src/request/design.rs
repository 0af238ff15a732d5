//! `design`: the joint pattern (and size) of a synthetic skeleton that lets
//! the fin flap hardest, or push most, within its limits
//! ([`crate::analysis::design`]); the designed skeleton, its report, the
//! convergence history, a figure and the design's robustness.

use super::lists::{bound_map, Bound, SpaceArgs};
use super::skeleton_synth::{SkeletonSynthRequest, PRESETS};
use super::{Answer, FlowSpec, LimitsSpec, Outcome, Place, Report, Request, Unknown};
use crate::analysis::design::{
    design, robustness, DesignResult, DesignSettings, DesignSpace, DesignStatus, Inner,
    LimitSource, Robustness, RobustnessSettings, Variable,
};
use crate::analysis::maxamp::{MaxAmpReport, MaxAmpSettings, Objective, Target};
use crate::error::{Error, Result};
use crate::io::OutputSet;
use crate::model::gait::GaitDeg;
use crate::solvers::progress::OnProgress;
use crate::synth::skeleton::{generate, header, Planform};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Design the fin's joint pattern: the skeleton generator's parameters
/// that maximize the maxamp objective within the limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct DesignRequest {
    /// The preset whose planform is kept and whose own skeleton is the
    /// baseline (as `skeleton synth --preset`).
    #[arg(long, required = true, value_parser = PRESETS)]
    pub preset: Option<String>,
    /// Planform shape (as `skeleton synth`).
    #[arg(long)]
    pub planform: Option<Planform>,
    /// Span, midline to tip (mm).
    #[arg(long)]
    pub span: Option<f64>,
    /// Chord (mm).
    #[arg(long)]
    pub chord: Option<f64>,
    /// Fin root x (mm).
    #[arg(long)]
    pub root_x: Option<f64>,
    /// Chord fraction of the tip (rhomboid).
    #[arg(long)]
    pub tip_v: Option<f64>,
    /// The design variables and their bounds: NAME=LO:HI,... with NAME
    /// one of irjp_alpha (deg), irjp_gamma, irjp_pivot_v, segment_length
    /// (mm), radials (whole numbers).
    #[arg(long, required = true, value_delimiter = ',', allow_hyphen_values = true, value_parser = Bound::lenient)]
    #[serde(with = "bound_map")]
    pub vary: Vec<Bound>,
    /// The strain limits: a region file at level k.
    #[command(flatten)]
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// One strain limit (fraction, 0.05 = 5%) for every link, an
    /// artificial fin's material, instead of a region file.
    #[arg(
        long,
        value_name = "STRAIN",
        conflicts_with = "regions",
        allow_hyphen_values = true
    )]
    pub uniform_limit: Option<f64>,
    /// The point whose amplitude counts: `tip` or `station:C`.
    #[arg(long, default_value = "tip")]
    pub target: String,
    /// What to maximize: `amplitude`, or (with --speed and --frequency)
    /// `thrust`, `efficiency` or `thrust-per-power`.
    #[arg(long, default_value = "amplitude")]
    pub objective: String,
    /// The flow of a hydro objective.
    #[command(flatten)]
    #[serde(flatten)]
    pub flow: FlowSpec,
    /// The gait space searched on every candidate skeleton (as maxamp).
    #[command(flatten)]
    #[serde(flatten)]
    pub space: SpaceArgs,
    /// Samples per cycle.
    #[arg(long, default_value_t = MaxAmpSettings::default().steps)]
    pub steps: usize,
    /// Seed-grid points per design variable.
    #[arg(long, default_value_t = DesignSettings::default().grid)]
    pub grid: usize,
    /// Nelder-Mead runs, from the best seeds.
    #[arg(long, default_value_t = DesignSettings::default().starts)]
    pub starts: usize,
    /// Iterations per Nelder-Mead run.
    #[arg(long, default_value_t = DesignSettings::default().max_iters)]
    pub max_iters: u64,
    /// Manufacturing tolerance of the robustness check: SD of each built
    /// joint's x and y offset (mm).
    #[arg(long, default_value_t = RobustnessSettings::default().tolerance_mm)]
    pub tolerance_mm: f64,
    /// Built fins drawn for the robustness check (0: none).
    #[arg(long, default_value_t = RobustnessSettings::default().draws)]
    pub draws: usize,
    /// Seed of the robustness draws.
    #[arg(long, default_value_t = RobustnessSettings::default().seed)]
    pub seed: u64,
    /// The report folder and title.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for DesignRequest {
    fn default() -> Self {
        DesignRequest {
            preset: None,
            planform: None,
            span: None,
            chord: None,
            root_x: None,
            tip_v: None,
            vary: Vec::new(),
            limits: LimitsSpec::default(),
            uniform_limit: None,
            target: "tip".into(),
            objective: Objective::default().name().into(),
            flow: FlowSpec::default(),
            space: SpaceArgs::default(),
            steps: MaxAmpSettings::default().steps,
            grid: DesignSettings::default().grid,
            starts: DesignSettings::default().starts,
            max_iters: DesignSettings::default().max_iters,
            tolerance_mm: RobustnessSettings::default().tolerance_mm,
            draws: RobustnessSettings::default().draws,
            seed: RobustnessSettings::default().seed,
            report: Report::default(),
            unknown: Unknown::default(),
        }
    }
}

/// What `design --json` prints. `status`, `objective`, `objective_value`,
/// `baseline_value`, `variables`, `gait`, `skeleton_file` and
/// `inner_solves` are a contract.
#[derive(Debug, Clone, Serialize)]
pub struct DesignAnswer {
    /// How the outer search ended: `solved` or `max_iterations`.
    pub status: DesignStatus,
    /// What was maximized.
    pub objective: Objective,
    /// Its value at the design, in [`Objective::unit`].
    pub objective_value: f64,
    /// The same objective on the preset's own skeleton, measured the same
    /// way.
    pub baseline_value: f64,
    /// (design / baseline - 1) x 100; `null` when the baseline's is 0.
    pub improvement_percent: Option<f64>,
    /// The design's variables (name to value; degrees, mm).
    pub variables: BTreeMap<String, f64>,
    /// The preset's values of the same variables.
    pub baseline_variables: BTreeMap<String, f64>,
    /// The bounds searched.
    pub bounds: BTreeMap<String, [f64; 2]>,
    /// Each variable's main effect on the objective over the seed grid.
    pub influence: BTreeMap<String, f64>,
    /// The best feasible gait on the design (degrees, cycles), as `fit
    /// --json` writes its gait, so that `--gait` reads this file.
    pub gait: GaitDeg,
    /// The designed skeleton's joint table; `null` without `--out`.
    pub skeleton_file: Option<PathBuf>,
    /// Inner (maxamp) solves of the search.
    pub inner_solves: usize,
    /// The region that binds on the design; `null` when none does.
    pub binding_region: Option<String>,
    /// The maxamp report on the design.
    pub design: MaxAmpReport,
    /// The maxamp report on the baseline.
    pub baseline: MaxAmpReport,
    /// The design as built and under tissue scatter; `null` with 0 draws.
    pub robustness: Option<Robustness>,
    #[serde(skip)]
    human: String,
}

impl Answer for DesignAnswer {
    fn human(&self) -> String {
        self.human.clone()
    }

    fn succeeded(&self) -> bool {
        self.status == DesignStatus::Solved
    }
}

impl DesignRequest {
    /// The synth request of the preset, the planform overrides and `x`.
    fn synth(&self, space: Option<(&DesignSpace, &[f64])>) -> SkeletonSynthRequest {
        let mut r = SkeletonSynthRequest {
            preset: self.preset.clone(),
            planform: self.planform,
            span: self.span,
            chord: self.chord,
            root_x: self.root_x,
            tip_v: self.tip_v,
            ..SkeletonSynthRequest::default()
        };
        for ((v, _), &value) in space
            .map_or(&[][..], |s| s.0.variables())
            .iter()
            .zip(space.map_or(&[][..], |s| s.1))
        {
            match v {
                Variable::IrjpAlpha => r.irjp_alpha = Some(value),
                Variable::IrjpGamma => r.irjp_gamma = Some(value),
                Variable::IrjpPivotV => r.irjp_pivot_v = Some(value),
                Variable::SegmentLength => r.segment_length = Some(value),
                Variable::Radials => r.radials = Some(value.round() as usize),
            }
        }
        r
    }

    fn space(&self) -> Result<DesignSpace> {
        let (base, _) = self.synth(None).params()?;
        self.vary.iter().try_for_each(Bound::check)?;
        let vars = self
            .vary
            .iter()
            .map(|b| Ok((Variable::parse(&b.name)?, b.range)))
            .collect::<Result<Vec<_>>>()?;
        DesignSpace::new(base, vars)
    }

    fn settings(&self) -> (DesignSettings, RobustnessSettings) {
        (
            DesignSettings {
                grid: self.grid,
                starts: self.starts,
                max_iters: self.max_iters,
                ..DesignSettings::default()
            },
            RobustnessSettings {
                draws: self.draws,
                tolerance_mm: self.tolerance_mm,
                seed: self.seed,
                ..RobustnessSettings::default()
            },
        )
    }

    fn inner(&self, at: &Place) -> Result<Inner> {
        let limits = match (self.uniform_limit, at.regions(&self.limits)?) {
            (Some(_), Some(_)) => {
                return Err(Error::setting(
                    "uniform_limit",
                    "give the limits once: a region file or a uniform limit",
                ))
            }
            (Some(l), None) => LimitSource::Uniform(l),
            (None, Some(set)) => LimitSource::Regions {
                set,
                level: self.limits.level,
            },
            (None, None) => return Err(Error::setting(
                "regions",
                "give the limits: --regions FILE, or --uniform-limit STRAIN for an artificial fin",
            )),
        };
        limits.validate()?;
        let objective = Objective::parse(&self.objective)?;
        let flow = match objective {
            Objective::Amplitude => None,
            _ => Some(self.flow.required()?),
        };
        Ok(Inner {
            limits,
            target: Target::parse(&self.target)?,
            objective,
            flow,
            space: self.space.spec()?.space()?,
            settings: MaxAmpSettings {
                steps: self.steps,
                ..MaxAmpSettings::default()
            },
        })
    }
}

fn by_name(space: &DesignSpace, x: &[f64]) -> BTreeMap<String, f64> {
    let vars = space.variables().iter();
    vars.zip(x)
        .map(|((v, _), &value)| (v.name().into(), value))
        .collect()
}

fn human(a: &DesignAnswer, space: &DesignSpace) -> String {
    let unit = a.objective.unit();
    let mut out = format!(
        "design: {} over {} variables (level k = {}), {} inner solves, status {}",
        a.objective.name(),
        space.variables().len(),
        a.design.level,
        a.inner_solves,
        if a.status == DesignStatus::Solved {
            "solved"
        } else {
            "max_iterations"
        }
    );
    for (v, [lo, hi]) in space.variables() {
        let _ = write!(
            out,
            "\n  {:<15} {:>10.4}   (bounds {lo}:{hi}; baseline {:.4})",
            v.name(),
            a.variables[v.name()],
            a.baseline_variables[v.name()]
        );
    }
    let gain = a
        .improvement_percent
        .map_or_else(|| "undefined".into(), |p| format!("{p:+.1}%"));
    let d = &a.design;
    let _ = write!(
        out,
        "\nobjective: {:.6} {unit} (baseline {:.6} {unit}: {gain})\n\
         gait: theta_max {:.4} deg, Nc {:.4}, Ns {:.4}, delta {:.4} deg\n\
         binding: region {} (baseline: {})",
        a.objective_value,
        a.baseline_value,
        d.theta_max_deg,
        d.nc,
        d.ns,
        d.delta_deg,
        d.binding_region.as_deref().unwrap_or("none"),
        a.baseline.binding_region.as_deref().unwrap_or("none"),
    );
    if !d.binding_bounds.is_empty() {
        let _ = write!(
            out,
            "\nat bounds: {} (theta_max's upper bound is at most where the margin curls 90 deg)",
            d.binding_bounds.join(", ")
        );
    }
    if let Some(r) = &a.robustness {
        let num = |v: Option<f64>| v.map_or_else(|| "none".into(), |v| format!("{v:.6}"));
        let _ = write!(
            out,
            "\nrobustness ({} built fins, joints off by N(0, {} mm) in x and y): objective mean {}, 5th percentile {}; the design gait within every limit on {} of them",
            r.draws,
            r.tolerance_mm,
            num(r.objective_mean),
            num(r.objective_p05),
            num(r.design_gait_feasible_fraction),
        );
        if let Some(p) = r.tissue_feasible_probability {
            let _ = write!(
                out,
                "; under tissue scatter every region holds with probability {p:.2}"
            );
        }
        if r.knife_edge {
            let _ = write!(
                out,
                "\nKNIFE EDGE: the 5th percentile as built is more than {:.0}% below the design's objective",
                100.0 * r.knife_edge_fraction
            );
        }
    }
    out
}

/// Writes the design's files into `dir`: the answer, its report, the
/// skeleton, the history and the figure.
fn write_outputs(
    dir: &std::path::Path,
    r: &DesignRequest,
    (space, result): (&DesignSpace, &DesignResult),
    answer: &DesignAnswer,
    skeleton: &str,
    notes: &mut Vec<String>,
) -> Result<()> {
    let o = OutputSet::open(dir)?;
    notes.extend(o.warning_lines());
    o.write("skeleton.csv", skeleton.as_bytes())?;
    o.write("design.json", super::to_json(answer)?.as_bytes())?;
    o.write("design.txt", format!("{}\n", answer.human).as_bytes())?;
    let comments = [format!(
        "design history of {} ({}), preset {}: one row per inner maxamp solve",
        answer.objective.name(),
        answer.objective.unit(),
        r.preset.as_deref().unwrap_or("")
    )];
    let history = crate::io::design::history_csv(space, &result.history, &comments);
    o.write("history.csv", history.as_bytes())?;
    let influence = result.influence();
    let mut order: Vec<usize> = (0..influence.len()).collect();
    order.sort_by(|&a, &b| influence[b].total_cmp(&influence[a]));
    let (i, j) = (order[0], order.get(1).copied());
    let points: Vec<(f64, f64, Option<f64>)> = result
        .history
        .iter()
        .map(|h| (h.x[i], j.map_or(0.0, |j| h.x[j]), h.value))
        .collect();
    let name = |k: usize| space.variables()[k].0.name();
    let value_name = format!("{} ({})", answer.objective.name(), answer.objective.unit());
    let title = format!(
        "Design of {}: {}",
        r.preset.as_deref().unwrap_or(""),
        answer.objective.name()
    );
    let fig = crate::plot::design::DesignFigure {
        names: (name(i), j.map(name), &value_name),
        points: &points,
        design: (result.x[i], j.map_or(0.0, |j| result.x[j]), result.value),
        title: &title,
    };
    for (path, bytes) in crate::plot::render(&fig, &o.path("objective"), crate::plot::design::SIZE)?
    {
        let file = path.file_name().map(PathBuf::from).unwrap_or_default();
        o.write(file, &bytes)?;
    }
    o.commit().map(|_| ())
}

impl Request for DesignRequest {
    const KIND: &'static str = "design";
    type Answer = DesignAnswer;

    fn validate(&self) -> Result<()> {
        self.limits.validate()?;
        let space = self.space()?;
        Target::parse(&self.target)?;
        if Objective::parse(&self.objective)? != Objective::Amplitude {
            self.flow.required()?;
        }
        if let Some(l) = self.uniform_limit {
            LimitSource::Uniform(l).validate()?;
        }
        self.space.validate()?;
        let (ds, rs) = self.settings();
        ds.validate(space.variables().len())?;
        rs.validate()?;
        crate::model::limits::check_count("steps", self.steps, crate::model::limits::MAX_STEPS)
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<DesignAnswer>> {
        let space = self.space()?;
        let inner = self.inner(at)?;
        let (ds, rs) = self.settings();
        let base_skel = generate(space.base())?;
        let base = inner
            .solve(&base_skel)
            .map_err(|e| Error::setting("baseline", format!("the preset's own skeleton: {e}")))?;
        let baseline_value = Inner::value(&base).ok_or_else(|| {
            Error::setting(
                "baseline",
                format!(
                    "the preset's own skeleton has no feasible gait under these limits (maxamp status {}): loosen the limits or the gait bounds",
                    base.status.name()
                ),
            )
        })?;
        let result = design(&space, &inner, &ds)?;
        let synth = self.synth(Some((&space, &result.x)));
        let (params, mut command) = synth.params()?;
        let skel = generate(&params)?;
        let folder = at.output_dir(&self.report.out)?;
        let skeleton_file = folder.as_ref().map(|d| d.join("skeleton.csv"));
        let robust = (rs.draws > 0)
            .then(|| robustness(&skel, &result.inner.gait, result.value, &inner, &rs))
            .transpose()?;
        let design_report = inner.report(&skel, &result.inner)?;
        let baseline_x: Vec<f64> = space
            .variables()
            .iter()
            .map(|(v, _)| v.get(space.base()))
            .collect();
        let mut answer = DesignAnswer {
            status: result.status,
            objective: inner.objective,
            objective_value: result.value,
            baseline_value,
            improvement_percent: (baseline_value != 0.0)
                .then(|| 100.0 * (result.value / baseline_value - 1.0)),
            variables: by_name(&space, &result.x),
            baseline_variables: by_name(&space, &baseline_x),
            bounds: space
                .variables()
                .iter()
                .map(|(v, b)| (v.name().into(), *b))
                .collect(),
            influence: by_name(&space, &result.influence()),
            gait: result.inner.gait.into(),
            skeleton_file: skeleton_file.clone(),
            inner_solves: result.inner_solves(),
            binding_region: design_report.binding_region.clone(),
            design: design_report,
            baseline: inner.report(&base_skel, &base)?,
            robustness: robust,
            human: String::new(),
        };
        answer.human = human(&answer, &space);
        let mut notes = Vec::new();
        if let (Some(dir), Some(file)) = (&folder, &skeleton_file) {
            command.push_str(&format!(" --out-file {}", file.display()));
            let lines = header(&params, "skeleton", &command);
            let text = crate::io::skeleton::skeleton_csv(&skel, &lines);
            write_outputs(dir, self, (&space, &result), &answer, &text, &mut notes)?;
            notes.push(format!("wrote {}", dir.display()));
        }
        Ok(Outcome { answer, notes })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        use super::keys::piece;
        piece::<LimitsSpec>(text)?;
        piece::<Report>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
