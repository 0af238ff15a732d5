//! `sensitivity sobol` and `sensitivity morris` (problem kinds `sobol` and
//! `morris`): global sensitivity of one output of the fin model over gait
//! and IRJP factors, as Sobol indices or Morris elementary effects. The
//! two are one request, [`GlobalRequest`], over their [`Estimator`]: the
//! fin model and its factors ([`GlobalSpec`]), the gait, the limits and
//! the report folder are read, validated and run once for both.

use super::sensitivity::{default_oracle, finite_pivot, table1_flags, table1_gait};
use super::simulate::STEPS;
use super::{
    parse_pair, Answer, Fin, GaitSpec, LimitsSpec, Outcome, Place, Report, Request, Unknown,
};
use crate::analysis::sensitivity::sobol::{
    morris, parse_ranges, sobol_indices, Factor, MorrisResult, MorrisSettings, SobolResult,
    SobolSettings,
};
use crate::analysis::sensitivity::{Base, FinModel, FinSpec, Output};
use crate::error::{Error, Result};
use crate::io::report::{morris_csv, sobol_csv};
use crate::io::OutputSet;
use crate::model::gait::{Gait, GaitDeg};
use crate::plot::save;
use crate::plot::studies::{MorrisFigure, SobolFigure};
use crate::solvers::progress::OnProgress;
use crate::synth::skeleton::{generate, SynthParams};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The fin model of a global study: the skeleton it starts from, the
/// factors and their ranges, the output studied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct GlobalSpec {
    /// Skeleton file: `alpha` and `spacing` move its joints along their
    /// radials (small changes only, about +-1 degree).
    #[arg(long, conflicts_with = "preset")]
    pub skeleton: Option<PathBuf>,
    /// Generator preset instead: `alpha` is added to its IRJP angle,
    /// `spacing` scales its segment length, and the skeleton is regenerated
    /// at every point (wide ranges work): `cownose`, `atlantic` (first
    /// wave), `reconstructed_cownose`, `reconstructed_atlantic` (shipped).
    #[arg(long, value_parser = ["cownose", "atlantic", "reconstructed_cownose", "reconstructed_atlantic"])]
    pub preset: Option<String>,
    /// Factor ranges: name=lo:hi,... (gait: theta_max, nc, ns, delta,
    /// phase; IRJP: alpha, spacing; preset only: irjp_gamma). Angles in
    /// degrees, e.g. theta_max=1:2,alpha=-10:10.
    #[arg(long, allow_hyphen_values = true)]
    #[serde(alias = "ranges")]
    pub range: String,
    /// The output studied.
    #[arg(long, value_enum, default_value_t)]
    pub output: Output,
    /// Samples per cycle.
    #[arg(long, default_value_t = STEPS)]
    pub steps: usize,
    /// Pivot of the pattern as u,v.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub pivot: Option<[f64; 2]>,
}

impl Default for GlobalSpec {
    fn default() -> Self {
        GlobalSpec {
            skeleton: None,
            preset: None,
            range: String::new(),
            output: Output::default(),
            steps: STEPS,
            pivot: None,
        }
    }
}

/// What `sensitivity sobol|morris --json` prints (and sobol.json or
/// morris.json holds): the output studied, its unit and the base gait,
/// then the result's keys.
#[derive(Debug, Clone, Serialize)]
pub struct GlobalAnswer<T> {
    /// The output studied.
    pub output: Output,
    /// Its unit.
    pub output_unit: &'static str,
    /// The gait the factors vary (degrees, cycles).
    pub base_gait: GaitDeg,
    /// The indices or effects.
    #[serde(flatten)]
    pub result: T,
}

fn unit_of(output: Output) -> &'static str {
    match output {
        Output::PeakStrain => "strain",
        Output::ExceedArea => "area fraction",
        Output::EdgeDisplacement | Output::Amplitude => "mm",
    }
}

fn output_name(output: Output) -> &'static str {
    match output {
        Output::PeakStrain => "peak_strain",
        Output::ExceedArea => "exceed_area",
        Output::EdgeDisplacement => "edge_displacement",
        Output::Amplitude => "amplitude",
    }
}

impl GlobalSpec {
    /// Refuses a skeleton given with a preset, an unknown preset, bad
    /// ranges and a pivot that is not finite.
    pub fn validate(&self) -> Result<()> {
        if self.skeleton.is_some() && self.preset.is_some() {
            return Err(exactly_one());
        }
        if let Some(name) = &self.preset {
            SynthParams::named(name)?;
        }
        parse_ranges(&self.range)?;
        finite_pivot(self.pivot)
    }

    /// The skeleton the factors change: the preset's generator, or the
    /// skeleton (in memory, or its file read).
    fn base(&self, at: &Place) -> Result<Base> {
        match (&self.preset, self.skeleton.is_some() || at.holds_skeleton()) {
            (Some(name), false) => Ok(Base::Synth(Box::new(SynthParams::named(name)?))),
            (None, true) => {
                let fin = Fin {
                    skeleton: self.skeleton.clone(),
                    ..Fin::default()
                };
                let (skel, _) = at.skeleton(&fin)?;
                Ok(Base::Skeleton(Box::new(skel), at.resolve(fin.file())))
            }
            _ => Err(exactly_one()),
        }
    }
}

fn exactly_one() -> Error {
    Error::setting(
        "skeleton/preset",
        "give exactly one of a skeleton file and a generator preset",
    )
}

/// The domain warning of a global study for its most curled gait: the
/// largest |theta_max| and |delta| its ranges reach, on the base skeleton
/// (a preset's is generated at its base inputs).
fn domain_warning(spec: &FinSpec, factors: &[Factor]) -> Result<Option<String>> {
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
    Ok(match &spec.base {
        Base::Skeleton(skel, _) => gait.domain_warning(skel.max_segments()),
        Base::Synth(p) => gait.domain_warning(generate(p)?.max_segments()),
    })
}

/// A global study's estimator: its settings (flags and keys of their
/// own), the result it computes on the fin model and the files it writes.
pub trait Estimator:
    Serialize
    + serde::de::DeserializeOwned
    + Default
    + Clone
    + PartialEq
    + std::fmt::Debug
    + clap::Args
    + clap::FromArgMatches
{
    /// The problem-file `kind`.
    const KIND: &'static str;
    /// What it computes.
    type Result: Serialize;

    /// Refuses settings the estimator cannot run with.
    fn validate(&self) -> Result<()>;

    /// The result of the study of `model` over `factors`.
    fn estimate(
        &self,
        model: &FinModel,
        factors: &[Factor],
        progress: OnProgress<'_>,
    ) -> Result<Self::Result>;

    /// Writes the answer's files (its JSON, table and figure) into `out`.
    fn files(answer: &GlobalAnswer<Self::Result>, out: &OutputSet) -> Result<()>;
}

/// A global study of one output: the fin model and its factors, the base
/// gait, the limits, the estimator `E` and the report folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default, bound = "")]
#[command(mut_args(table1_flags))]
pub struct GlobalRequest<E: Estimator> {
    /// The fin model and its factors.
    #[command(flatten)]
    #[serde(flatten)]
    pub global: GlobalSpec,
    /// The base gait (factors override their entries); what it leaves
    /// out is Table 1's cownose gait.
    #[command(flatten)]
    #[serde(flatten)]
    pub gait: GaitSpec,
    /// The strain limits (for `exceed-area` and `amplitude`).
    #[command(flatten)]
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// The estimator's settings.
    #[command(flatten)]
    #[serde(flatten)]
    pub estimator: E,
    /// The report folder (`<kind>.json`, `<kind>.csv` and
    /// `<kind>.svg/png`) and title.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl<E: Estimator> Default for GlobalRequest<E> {
    fn default() -> Self {
        GlobalRequest {
            global: GlobalSpec::default(),
            gait: GaitSpec::default(),
            limits: LimitsSpec::default(),
            estimator: E::default(),
            report: Report::default(),
            unknown: Unknown::default(),
        }
    }
}

impl<E: Estimator> Request for GlobalRequest<E>
where
    GlobalAnswer<E::Result>: Answer,
{
    const KIND: &'static str = E::KIND;
    type Answer = GlobalAnswer<E::Result>;

    fn validate(&self) -> Result<()> {
        self.global.validate()?;
        table1_gait(&self.gait).validate()?;
        self.limits.validate()?;
        self.estimator.validate()
    }

    /// The fin model built from the spec, the gait and the limits; the
    /// estimator's result on it, and its files in the report folder (when
    /// there is one).
    fn run(&self, at: &Place, progress: OnProgress<'_>) -> Result<Outcome<Self::Answer>> {
        let factors = parse_ranges(&self.global.range)?;
        let spec = FinSpec {
            base: self.global.base(at)?,
            gait: Gait::from(table1_gait(&self.gait).load(at)?.gait),
            output: self.global.output,
            regions: at
                .regions(&self.limits)?
                .map(|set| (set, self.limits.level)),
            samples: self.global.steps,
            pivot: self.global.pivot,
        };
        let mut notes: Vec<String> = domain_warning(&spec, &factors)?
            .map(|w| format!("warning: {w}"))
            .into_iter()
            .collect();
        let oracle = default_oracle(&spec.gait, spec.samples);
        let (output, base_gait) = (spec.output, spec.gait.into());
        let folder = at.output_dir(&self.report.out)?;
        let out = folder.as_deref().map(OutputSet::open).transpose()?;
        let model = FinModel::new(spec, &factors, Some(oracle.as_ref()))?;
        let answer = GlobalAnswer {
            output,
            output_unit: unit_of(output),
            base_gait,
            result: self.estimator.estimate(&model, &factors, progress)?,
        };
        if let (Some(o), Some(dir)) = (out, folder) {
            E::files(&answer, &o)?;
            notes.extend(o.warning_lines());
            o.commit()?;
            notes.push(format!("wrote {}", dir.display()));
        }
        Ok(Outcome { answer, notes })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        use super::keys::piece;
        piece::<GlobalSpec>(text)?;
        piece::<GaitSpec>(text)?;
        piece::<LimitsSpec>(text)?;
        piece::<Report>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}

/// Sobol first-order and total indices of one output, with bootstrap
/// intervals.
pub type SobolRequest = GlobalRequest<Sobol>;

/// Morris elementary effects (mu*, sigma) of one output.
pub type MorrisRequest = GlobalRequest<Morris>;

/// The Sobol estimator's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct Sobol {
    /// Base samples N (evaluations N (k + 2)); a power of two.
    #[arg(long, default_value_t = SobolSettings::default().samples)]
    pub samples: usize,
    /// Bootstrap resamples.
    #[arg(long, default_value_t = SobolSettings::default().bootstrap)]
    pub bootstrap: usize,
    /// Interval confidence.
    #[arg(long, default_value_t = SobolSettings::default().confidence)]
    pub confidence: f64,
    /// Bootstrap seed.
    #[arg(long, default_value_t = SobolSettings::default().seed)]
    pub seed: u64,
}

impl Default for Sobol {
    fn default() -> Self {
        let s = SobolSettings::default();
        Sobol {
            samples: s.samples,
            bootstrap: s.bootstrap,
            confidence: s.confidence,
            seed: s.seed,
        }
    }
}

impl Sobol {
    fn settings(&self) -> SobolSettings {
        SobolSettings {
            samples: self.samples,
            bootstrap: self.bootstrap,
            confidence: self.confidence,
            seed: self.seed,
        }
    }
}

impl Estimator for Sobol {
    const KIND: &'static str = "sobol";
    type Result = SobolResult;

    fn validate(&self) -> Result<()> {
        self.settings().validate()
    }

    fn estimate(
        &self,
        model: &FinModel,
        factors: &[Factor],
        progress: OnProgress<'_>,
    ) -> Result<SobolResult> {
        sobol_indices(factors, &self.settings(), |x| model.eval(x), progress)
    }

    fn files(answer: &GlobalAnswer<SobolResult>, out: &OutputSet) -> Result<()> {
        let result = &answer.result;
        out.write("sobol.json", super::to_json(answer)?.as_bytes())?;
        out.write("sobol.csv", sobol_csv(result).as_bytes())?;
        let fig = SobolFigure {
            result,
            title: format!("Sobol indices of {}", output_name(answer.output)),
        };
        let width = (260 + 130 * result.factors.len() as u32).max(640);
        save(&fig, &out.path("sobol"), (width, 480)).map(|_| ())
    }
}

impl Answer for GlobalAnswer<SobolResult> {
    fn human(&self) -> String {
        let r = &self.result;
        let mut lines = vec![format!(
            "Sobol indices of {} ({} evaluations, N = {}, {:.0}% bootstrap intervals):",
            output_name(self.output),
            r.evaluations,
            r.samples,
            100.0 * r.confidence
        )];
        for i in &r.indices {
            lines.push(format!(
                "  {:>14}: S1 {:+.4} [{:+.4}, {:+.4}]   ST {:+.4} [{:+.4}, {:+.4}]",
                i.name, i.s1, i.s1_lo, i.s1_hi, i.st, i.st_lo, i.st_hi
            ));
        }
        lines.extend(r.notes.iter().map(|n| format!("  note: {n}")));
        lines.join("\n")
    }
}

/// The Morris estimator's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct Morris {
    /// Trajectories r (evaluations r (k + 1)).
    #[arg(long, default_value_t = MorrisSettings::default().trajectories)]
    pub trajectories: usize,
    /// Grid levels p (even).
    #[arg(long, default_value_t = MorrisSettings::default().levels)]
    pub levels: usize,
    /// Seed.
    #[arg(long, default_value_t = MorrisSettings::default().seed)]
    pub seed: u64,
}

impl Default for Morris {
    fn default() -> Self {
        let s = MorrisSettings::default();
        Morris {
            trajectories: s.trajectories,
            levels: s.levels,
            seed: s.seed,
        }
    }
}

impl Morris {
    fn settings(&self) -> MorrisSettings {
        MorrisSettings {
            trajectories: self.trajectories,
            levels: self.levels,
            seed: self.seed,
        }
    }
}

impl Estimator for Morris {
    const KIND: &'static str = "morris";
    type Result = MorrisResult;

    fn validate(&self) -> Result<()> {
        self.settings().validate()
    }

    fn estimate(
        &self,
        model: &FinModel,
        factors: &[Factor],
        progress: OnProgress<'_>,
    ) -> Result<MorrisResult> {
        morris(factors, &self.settings(), |x| model.eval(x), progress)
    }

    fn files(answer: &GlobalAnswer<MorrisResult>, out: &OutputSet) -> Result<()> {
        let result = &answer.result;
        out.write("morris.json", super::to_json(answer)?.as_bytes())?;
        out.write("morris.csv", morris_csv(result).as_bytes())?;
        let fig = MorrisFigure {
            result,
            title: format!("Morris screening of {}", output_name(answer.output)),
            unit: answer.output_unit.into(),
        };
        save(&fig, &out.path("morris"), (720, 520)).map(|_| ())
    }
}

impl Answer for GlobalAnswer<MorrisResult> {
    fn human(&self) -> String {
        let r = &self.result;
        let mut lines = vec![format!(
            "Morris effects of {} ({} evaluations, {} trajectories, {} levels), per factor range:",
            output_name(self.output),
            r.evaluations,
            r.trajectories,
            r.levels
        )];
        for e in &r.effects {
            lines.push(format!(
                "  {:>14}: mu* {:.4e}  mu {:+.4e}  sigma {:.4e}",
                e.name, e.mu_star, e.mu, e.sigma
            ));
        }
        lines.join("\n")
    }
}
