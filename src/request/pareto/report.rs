//! The Pareto front of thrust against efficiency
//! ([`crate::analysis::maxamp::pareto_front`]) written as a table
//! (`pareto.csv`, `pareto.json`) and a figure (`pareto.svg`, `pareto.png`),
//! with the species' Table 1 gait (Russo et al. 2015) estimated at the same
//! flow and marked, only when the skeleton is that species' shipped one
//! (the reconstructed specimen in `data/skeletons/`, or the first-wave
//! preset in `data/skeletons/legacy_*`).

use crate::analysis::envelope::table1;
use crate::analysis::hydro::{estimate, HydroSettings, HydroWorkspace};
use crate::analysis::maxamp::{Model, ParetoFront};
use crate::error::{Error, Result};
use crate::io::table::Table;
use crate::io::OutputSet;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::Limits;
use crate::model::skeleton::Skeleton;
use crate::plot::pareto::{Mark, ParetoFigure, SIZE};
use crate::synth::skeleton::{generate, SynthParams};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The shipped species whose skeleton `skel` is (its rest joints within
/// 1e-6 mm of the reconstructed specimen's or the first-wave preset's),
/// if any.
pub fn shipped_species(skel: &Skeleton) -> Option<&'static str> {
    let same = |other: &Skeleton| {
        other.radials() == skel.radials()
            && (1..=skel.radials()).all(|r| {
                let (a, b) = (skel.radial_joints(r), other.radial_joints(r));
                a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p - q).norm() <= 1e-6)
            })
    };
    [
        ("cownose", SynthParams::reconstructed_cownose()),
        ("cownose", SynthParams::cownose()),
        ("atlantic", SynthParams::reconstructed_atlantic()),
        ("atlantic", SynthParams::atlantic()),
    ]
    .into_iter()
    .find(|(_, params)| generate(params).is_ok_and(|g| same(&g)))
    .map(|(name, _)| name)
}

/// The species' Table 1 gait at the front's flow.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Point {
    /// `cownose` or `atlantic`.
    pub species: String,
    /// The gait (degrees, cycles).
    pub gait: GaitDeg,
    /// Mean thrust (N).
    pub thrust_n: f64,
    /// Froude efficiency; `null` without positive thrust or input power.
    pub efficiency: Option<f64>,
    /// Whether every link is within its limit.
    pub feasible: bool,
}

/// What `pareto.json` and `hydro pareto --json` hold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoReport {
    /// The front.
    #[serde(flatten)]
    pub front: ParetoFront,
    /// The species' Table 1 gait, for a shipped species' skeleton.
    pub table1: Option<Table1Point>,
}

/// The report of `front` on `model`: with the Table 1 gait of the species
/// whose shipped skeleton the model's is. `steps` samples per cycle.
pub fn report(
    model: &Model,
    limits: &Limits,
    front: ParetoFront,
    steps: usize,
) -> Result<ParetoReport> {
    let skel = model.skeleton();
    let table1 = match shipped_species(skel).and_then(|s| table1(s).map(|g| (s, g))) {
        None => None,
        Some((species, g)) => {
            let gait = Gait::from(g);
            let mut ws = Workspace::uniform(skel, steps, EvalOptions::default())?;
            evaluate(skel, &mut ws, &gait)?;
            let feasible = crate::model::regions::Verdict::new(skel, &ws, limits).feasible;
            let settings = HydroSettings {
                steps,
                ..HydroSettings::default()
            };
            let mut hw = HydroWorkspace::new(skel, settings)?;
            let est = estimate(skel, &mut hw, &gait, &front.flow)?;
            Some(Table1Point {
                species: species.to_string(),
                gait: g,
                thrust_n: est.thrust_n,
                efficiency: est.efficiency,
                feasible,
            })
        }
    };
    Ok(ParetoReport { front, table1 })
}

impl ParetoReport {
    /// The front as CSV: `thrust_n,efficiency,power_w,strouhal,
    /// thrust_floor_n,theta_max_deg,nc,ns,delta_deg,phase,binding_region,
    /// status`, by increasing thrust.
    pub fn to_csv(&self) -> String {
        let mut table = Table::new(
            &[],
            "thrust_n,efficiency,power_w,strouhal,thrust_floor_n,theta_max_deg,nc,ns,delta_deg,phase,binding_region,status".split(','),
        );
        for p in &self.front.points {
            let g = &p.gait;
            table.row(&[
                p.thrust_n.into(),
                p.efficiency.into(),
                p.power_w.into(),
                p.strouhal.into(),
                p.thrust_floor_n.into(),
                g.theta_max_deg.into(),
                g.nc.into(),
                g.ns.into(),
                g.delta_deg.into(),
                g.phase.into(),
                p.binding_region.as_deref().into(),
                p.status.name().into(),
            ]);
        }
        table.finish()
    }

    /// The front as a short text table.
    pub fn human(&self) -> String {
        let f = &self.front;
        let mut out = format!(
            "Pareto front, thrust against efficiency, at U = {} m/s, f = {} Hz: {} points from {} solves ({} without a feasible gait)\n  thrust (N)  efficiency  theta_max (deg)      Nc      Ns  delta (deg)  binding",
            f.flow.speed,
            f.flow.frequency,
            f.points.len(),
            f.solves,
            f.failed
        );
        for p in &f.points {
            let g = &p.gait;
            let _ = write!(
                out,
                "\n  {:10.4}  {:10.4}  {:15.4}  {:6.3}  {:6.3}  {:11.4}  {}",
                p.thrust_n,
                p.efficiency,
                g.theta_max_deg,
                g.nc,
                g.ns,
                g.delta_deg,
                p.binding_region.as_deref().unwrap_or("none")
            );
        }
        if let Some(t) = &self.table1 {
            let _ = write!(
                out,
                "\n{} Table 1 gait: thrust {:.4} N, efficiency {}, {}",
                t.species,
                t.thrust_n,
                t.efficiency
                    .map_or("undefined".into(), |e| format!("{e:.4}")),
                if t.feasible {
                    "within every limit"
                } else {
                    "over a limit"
                }
            );
        }
        out
    }

    /// The figure's mark of the Table 1 gait.
    fn mark(&self) -> Option<Mark> {
        let t = self.table1.as_ref()?;
        Some(Mark {
            label: format!(
                "{} Table 1 gait ({})",
                t.species,
                if t.feasible {
                    "feasible"
                } else {
                    "over a limit"
                }
            ),
            thrust_n: t.thrust_n,
            efficiency: t.efficiency?,
        })
    }
}

/// Writes `pareto.csv`, `pareto.json`, `pareto.svg` and `pareto.png` of
/// `report` into `out_dir` as one set; `subject` names the skeleton in the
/// figure's heading.
pub fn write_outputs(report: &ParetoReport, subject: &str, out_dir: &Path) -> Result<Vec<PathBuf>> {
    let out = OutputSet::open(out_dir)?;
    let mut json = serde_json::to_string_pretty(report)
        .map_err(|e| Error::setting("pareto", e.to_string()))?;
    json.push('\n');
    out.write("pareto.json", json.as_bytes())?;
    out.write("pareto.csv", report.to_csv().as_bytes())?;
    let fig = ParetoFigure {
        front: &report.front,
        subject,
        mark: report.mark(),
    };
    crate::plot::save(&fig, &out.path("pareto"), SIZE)?;
    out.commit()
}
