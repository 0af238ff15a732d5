//! `sensitivity local` (problem kind `sensitivity`): how the inter-radial
//! joint pattern moves strain, the trailing edge and the largest feasible
//! amplitude, as derivatives with respect to the IRJP angle and spacing,
//! and the per-joint gradient map of peak strain (see
//! [`crate::analysis::sensitivity`]).

use super::pieces::finite;
use super::simulate::STEPS;
use super::{
    parse_pair, Answer, Fin, GaitSpec, LimitsSpec, Outcome, Place, Report, Request, Unknown,
};
use crate::analysis::amplitude::AmplitudeOracle;
use crate::analysis::sensitivity::{
    local_sensitivity, Derivatives, LocalReport, LocalSettings, MapObjective,
};
use crate::error::Result;
use crate::io::report::joint_map_csv;
use crate::io::OutputSet;
use crate::model::gait::{Gait, COWNOSE_TABLE1};
use crate::model::regions::RegionSet;
use crate::model::skeleton::Skeleton;
use crate::plot::save;
use crate::plot::studies::{planform_size, JointMapFigure};
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The amplitude oracle of the sensitivity requests and the studies
/// around `gait`: `maxamp`'s one-dimensional search (Nc, Ns, phase and
/// delta/theta_max of `gait` held fixed, theta_max searched in [0, 10] deg
/// to 1e-4 deg), evaluating `samples` phases per cycle. The one place to
/// plug in another oracle.
pub fn default_oracle(gait: &Gait, samples: usize) -> Box<dyn AmplitudeOracle> {
    Box::new(crate::analysis::maxamp::MaxampOracle::for_gait(
        gait, samples,
    ))
}

/// The gait of the sensitivity studies: every input the request leaves
/// out is the cownose ray's Table 1 value ([`COWNOSE_TABLE1`]), on every
/// door (the flags show it as their default, see [`table1_flags`]).
pub(crate) fn table1_gait(gait: &GaitSpec) -> GaitSpec {
    gait.or(COWNOSE_TABLE1)
}

/// A gait flag of a sensitivity study: optional, with its Table 1
/// default shown in its help (the other gait flags need not come with it).
pub(crate) fn table1_flags(a: clap::Arg) -> clap::Arg {
    let t = COWNOSE_TABLE1;
    let default = match a.get_id().as_str() {
        "theta_max" => t.theta_max_deg,
        "nc" => t.nc,
        "ns" => t.ns,
        "delta" => t.delta_deg,
        _ => return a,
    };
    let help = a.get_help().map(ToString::to_string).unwrap_or_default();
    // GaitSpec's own rules make the other commands' gait compulsory and
    // whole; here each input may come alone.
    let reset = || clap::builder::Resettable::<clap::Id>::Reset;
    a.required_unless_present(reset())
        .requires(reset())
        .help(format!("{help} [default: {default}]"))
}

/// Refuses a pivot that is not two finite numbers.
pub(crate) fn finite_pivot(pivot: Option<[f64; 2]>) -> Result<()> {
    pivot.map_or(Ok(()), |[u, v]| {
        finite("pivot", u)?;
        finite("pivot", v)
    })
}

/// Local IRJP sensitivity of one skeleton under one gait: derivatives
/// with respect to the IRJP angle and spacing, and the per-joint gradient
/// map of peak strain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
#[command(mut_args(table1_flags))]
pub struct LocalRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// The gait; what it leaves out is Table 1's cownose gait.
    #[command(flatten)]
    #[serde(flatten)]
    pub gait: GaitSpec,
    /// The strain limits.
    #[command(flatten)]
    #[serde(flatten)]
    pub limits: LimitsSpec,
    /// Samples per cycle.
    #[arg(long, default_value_t = STEPS)]
    pub steps: usize,
    /// Pivot of the pattern parameters as u,v.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub pivot: Option<[f64; 2]>,
    /// What the joint map differentiates.
    #[arg(long, value_enum, default_value_t)]
    pub objective: MapObjective,
    /// The report folder (local.json, joint_map.csv and joint_map.svg/png)
    /// and title.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for LocalRequest {
    fn default() -> Self {
        LocalRequest {
            fin: Fin::default(),
            gait: GaitSpec::default(),
            limits: LimitsSpec::default(),
            steps: STEPS,
            pivot: None,
            objective: MapObjective::default(),
            report: Report::default(),
            unknown: Unknown::default(),
        }
    }
}

/// The `sensitivity local --json` object is the report itself (what
/// local.json holds); its summary is the lines the command prints.
impl Answer for LocalReport {
    fn human(&self) -> String {
        let d = |v: &Derivatives, unit: &str, scale: f64| {
            format!(
                "{:.5}{unit}  d/dalpha {:+.5e}{unit}/deg  d/dspacing {:+.5e}{unit}",
                scale * v.value,
                scale * v.d_alpha_per_deg,
                scale * v.d_spacing
            )
        };
        let mut lines = vec![format!(
            "local IRJP sensitivity at the identity pattern, pivot (u, v) = ({:.3}, {:.3}):",
            self.pivot_uv[0], self.pivot_uv[1]
        )];
        lines.push(format!(
            "  max peak strain: {} (link radial {}-{}, joint {})",
            d(&self.max_peak_strain.peak_strain, "%", 100.0),
            self.max_peak_strain.worst_radial,
            self.max_peak_strain.worst_radial + 1,
            self.max_peak_strain.worst_joint
        ));
        for r in &self.regions {
            lines.push(format!(
                "  region {:>4} peak: {}",
                r.name,
                d(&r.peak_strain, "%", 100.0)
            ));
        }
        if let Some(e) = &self.exceed_area_fraction {
            lines.push(format!(
                "  exceed-area fraction: {} ({} links over)",
                d(&e.fraction, "", 1.0),
                e.links_over
            ));
        }
        let te = &self.trailing_edge_midspan;
        lines.push(format!(
            "  mid-span trailing edge (x = {:.1} mm): max z {}",
            te.point.x_mm,
            d(&te.max_z_mm, " mm", 1.0)
        ));
        lines.push(format!(
            "  mid-span trailing edge peak-to-peak: {}",
            d(&te.peak_to_peak_mm, " mm", 1.0)
        ));
        if let Some(a) = &self.max_amplitude {
            lines.push(format!(
                "  largest feasible amplitude: {}",
                d(&a.amplitude_mm, " mm", 1.0)
            ));
        }
        lines.join("\n")
    }
}

impl Request for LocalRequest {
    const KIND: &'static str = "sensitivity";
    type Answer = LocalReport;

    fn validate(&self) -> Result<()> {
        table1_gait(&self.gait).validate()?;
        self.limits.validate()?;
        finite_pivot(self.pivot)
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<LocalReport>> {
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let mut settings = LocalSettings::new(Gait::from(table1_gait(&self.gait).load(at)?.gait));
        settings.samples = self.steps;
        settings.pivot = self.pivot;
        settings.objective = self.objective;
        if let Some(w) = settings.gait.domain_warning(skel.max_segments()) {
            notes.push(format!("warning: {w}"));
        }
        let regions = at.regions(&self.limits)?;
        let oracle = default_oracle(&settings.gait, settings.samples);
        let answer = local_sensitivity(
            &skel,
            &at.resolve(self.fin.file()),
            &settings,
            regions.as_ref().map(|set| (set, self.limits.level)),
            Some(oracle.as_ref()),
        )?;
        if let Some(dir) = at.output_dir(&self.report.out)? {
            notes.extend(write_local(&skel, &answer, &dir)?);
        }
        Ok(Outcome { answer, notes })
    }

    fn check_pieces(text: &str) -> std::result::Result<(), toml::de::Error> {
        use super::keys::piece;
        piece::<Fin>(text)?;
        piece::<GaitSpec>(text)?;
        piece::<LimitsSpec>(text)?;
        piece::<Report>(text)
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}

/// Local IRJP sensitivity of `skel` (read from `source`, which errors
/// name), with the lines a study shows: the summary, then, with `dir`,
/// the files written there (local.json, joint_map.csv and
/// joint_map.svg/png).
pub fn run_local(
    skel: &Skeleton,
    source: &Path,
    settings: &LocalSettings,
    regions: Option<(&RegionSet, f64)>,
    oracle: &dyn AmplitudeOracle,
    dir: Option<&Path>,
) -> Result<(LocalReport, Vec<String>)> {
    let rep = local_sensitivity(skel, source, settings, regions, Some(oracle))?;
    let mut lines: Vec<String> = rep.human().lines().map(String::from).collect();
    if let Some(dir) = dir {
        lines.extend(write_local(skel, &rep, dir)?);
    }
    Ok((rep, lines))
}

/// Writes local.json, joint_map.csv and joint_map.svg/png of `rep` into
/// `dir` as one set; returns its warnings and the `wrote` line.
fn write_local(skel: &Skeleton, rep: &LocalReport, dir: &Path) -> Result<Vec<String>> {
    let out = OutputSet::open(dir)?;
    let mut lines = out.warning_lines();
    out.write("local.json", super::to_json(rep)?.as_bytes())?;
    out.write("joint_map.csv", joint_map_csv(&rep.joint_map).as_bytes())?;
    let fig = JointMapFigure {
        skeleton: skel,
        map: &rep.joint_map,
        title: format!(
            "d({} peak strain)/d(outward joint slide)",
            match rep.map_objective {
                MapObjective::Max => "largest",
                MapObjective::Mean => "area-mean",
            }
        ),
        label: "strain per mm of slide".into(),
    };
    save(&fig, &out.path("joint_map"), planform_size(skel, 1, 120))?;
    out.commit()?;
    lines.push(format!("wrote {}", dir.display()));
    Ok(lines)
}
