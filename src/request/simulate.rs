//! `simulate`: one gait on one skeleton (the kinematics of Russo et al.
//! 2015, section 2), with the feasibility verdict when limits are given.

use super::{
    Answer, Fin, GaitSpec, LimitsSpec, Outcome, PathOrFlag, Place, Report, Request, Unknown,
};
use crate::analysis::feasibility::{
    feasible_probability, Feasibility, FeasibilitySettings, GaitUncertainty,
};
use crate::analysis::report::{SimulateSummary, VerdictLine};
use crate::error::{Error, Result};
use crate::io::report::{links_csv, links_csv_with_regions, positions_csv};
use crate::io::{write_atomic, OutputSet};
use crate::model::gait::Gait;
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::{RegionSet, Verdict};
use crate::plot::deformed::{DeformedFin, DEFORMED_PHASES};
use crate::plot::strainmap::{ColorBy, StrainMap};
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Samples per cycle unless given.
pub(crate) const STEPS: usize = 100;

/// Simulate one gait on a skeleton: joint trajectories, link strains and,
/// with limits, the feasibility verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct SimulateRequest {
    /// The fin.
    #[command(flatten)]
    #[serde(flatten)]
    pub fin: Fin,
    /// The gait.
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
    /// Write `radial,joint,peak_strain,rest_length_mm,area_mm2`; with
    /// --regions also `region,limit,share_of_limit,failure_probability`.
    #[arg(long)]
    pub links_csv: Option<PathBuf>,
    /// Write `step,radial,joint,x,y,z` (in a problem file, `true` writes
    /// positions.csv into the report folder).
    #[arg(long, value_name = "PATH")]
    pub positions_csv: Option<PathOrFlag>,
    /// Draw the planform strain map to BASE.svg and BASE.png.
    #[arg(long, alias = "strain-map", value_name = "BASE")]
    pub plot: Option<PathBuf>,
    /// What colours the strain map: peak strain, its share of the regional
    /// limit, or the probability that it exceeds its region's failure
    /// strain (its region's law; both need --regions).
    #[arg(long, value_enum, default_value_t)]
    pub color_by: ColorBy,
    /// Draw the fin deformed at phases 0, 1/3 and 2/3 of the cycle to
    /// BASE.svg and BASE.png.
    #[arg(long, alias = "deformed", value_name = "BASE")]
    pub plot_deformed: Option<PathBuf>,
    /// Write a VTK time series for ParaView into DIR (fin.pvd plus one .vtp
    /// per sample, strain as cell data on the links).
    #[arg(long, value_name = "DIR")]
    pub vtk: Option<PathBuf>,
    /// The report folder and title.
    #[command(flatten)]
    #[serde(flatten)]
    pub report: Report,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

impl Default for SimulateRequest {
    fn default() -> Self {
        SimulateRequest {
            fin: Fin::default(),
            gait: GaitSpec::default(),
            limits: LimitsSpec::default(),
            steps: STEPS,
            links_csv: None,
            positions_csv: None,
            plot: None,
            color_by: ColorBy::default(),
            plot_deformed: None,
            vtk: None,
            report: Report::default(),
            unknown: Unknown::default(),
        }
    }
}

/// The `simulate --json` object: the summary, plus the verdict keys
/// (`feasible`, `exceed_area_fraction`, `regions`, ...), the
/// probability that the gait holds (`feasibility`) and the verdict line's
/// keys (`verdict_line`, `feasible_probability`, `fails_first_region`,
/// `fails_first_probability`) when limits are given.
#[derive(Debug, Clone, Serialize)]
pub struct SimulateAnswer {
    /// The summary.
    #[serde(flatten)]
    pub summary: SimulateSummary,
    /// The verdict, when a region file was given.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
    /// The probability that the gait holds, when a region file was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasibility: Option<Feasibility>,
    /// The verdict line and its numbers, when a region file was given.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub verdict_line: Option<VerdictLine>,
}

impl Answer for SimulateAnswer {
    fn human(&self) -> String {
        let mut out = self.summary.human();
        if let (Some(v), Some(f), Some(line)) =
            (&self.verdict, &self.feasibility, &self.verdict_line)
        {
            out.push('\n');
            out.push_str(&line.verdict_line);
            out.push('\n');
            out.push_str(&v.human());
            out.push('\n');
            out.push_str(&f.human());
        }
        out
    }
}

impl Request for SimulateRequest {
    const KIND: &'static str = "simulate";
    type Answer = SimulateAnswer;

    fn validate(&self) -> Result<()> {
        self.gait.validate()?;
        self.limits.validate()?;
        if self.limits.regions.is_none() {
            match self.color_by {
                ColorBy::Share => return Err(Error::setting(
                    "color_by",
                    "--color-by share colours by strain / regional limit: give --regions FILE",
                )),
                ColorBy::FailureProbability => return Err(Error::setting(
                    "color_by",
                    "--color-by failure-probability needs each region's failure strain: give --regions FILE",
                )),
                ColorBy::Strain => {}
            }
        }
        Ok(())
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<SimulateAnswer>> {
        let (skel, mut notes) = at.skeleton(&self.fin)?;
        let file = self.gait.load(at)?;
        let gait = Gait::from(file.gait);
        let folder = at.output_dir(&self.report.out)?;
        let out = folder.as_deref().map(OutputSet::open).transpose()?;
        if let Some(o) = &out {
            notes.extend(o.warning_lines());
        }
        let positions = PathOrFlag::target(&self.positions_csv, at, None, "positions.csv");
        let in_folder = matches!(self.positions_csv, Some(PathOrFlag::Flag(true)));
        let opts = EvalOptions {
            derivatives: false,
            record: positions.is_some() || in_folder || self.vtk.is_some(),
        };
        let mut ws = Workspace::uniform(&skel, self.steps, opts)?;
        if let Some(w) = gait.domain_warning(skel.max_segments()) {
            notes.push(format!("warning: {w}"));
        }
        evaluate(&skel, &mut ws, &gait)?;
        let regions = at.regions(&self.limits)?;
        let judged = match &regions {
            Some(set) => {
                let limits = self.limits.limits(&skel, set)?;
                let verdict = Verdict::new(&skel, &ws, &limits);
                Some((set, limits, verdict))
            }
            None => None,
        };
        let links = (self.links_csv.is_some() || out.is_some()).then(|| match &judged {
            Some((set, limits, verdict)) => {
                links_csv_with_regions(&skel, &ws, set, limits, verdict)
            }
            None => links_csv(&skel, &ws),
        });
        if let (Some(p), Some(text)) = (&self.links_csv, &links) {
            let p = at.resolve(p);
            write_atomic(&p, text.as_bytes())?;
            notes.push(format!("wrote {}", p.display()));
        }
        if let Some(p) = &positions {
            write_atomic(p, positions_csv(&skel, &ws).as_bytes())?;
            notes.push(format!("wrote {}", p.display()));
        }
        let title = format!(
            "{}: theta_max {} deg, Nc {}, Ns {}, delta {} deg",
            self.fin.name(),
            file.gait.theta_max_deg,
            file.gait.nc,
            file.gait.ns,
            file.gait.delta_deg
        );
        if let Some(base) = &self.plot {
            let pair = judged.as_ref().map(|(s, l, _)| (*s, l));
            let map = StrainMap::new(&skel, &ws, pair, self.color_by, &title)?;
            notes.extend(wrote(map.save(&at.resolve(base))?));
        }
        if let Some(base) = &self.plot_deformed {
            let fin = DeformedFin::new(&skel, &gait, &DEFORMED_PHASES, &title)?;
            notes.extend(wrote(fin.save(&at.resolve(base))?));
        }
        if let Some(dir) = &self.vtk {
            let dir = at.resolve(dir);
            let limits = judged.as_ref().map(|(_, l, _)| l);
            let (_, warnings) = crate::io::vtk::write_series(&dir, &skel, &ws, limits)?;
            notes.extend(warnings.iter().map(|w| format!("warning: {w}")));
            notes.push(format!("wrote {}", dir.display()));
        }
        let feasibility = match &judged {
            Some((set, _, _)) => Some(holds(&skel, self.steps, gait, file.covariance, set)?),
            None => None,
        };
        let verdict = judged.map(|(_, _, v)| v);
        let verdict_line = verdict
            .as_ref()
            .zip(feasibility.as_ref())
            .map(|(v, f)| VerdictLine::new(v.feasible, v.level, f));
        let answer = SimulateAnswer {
            summary: SimulateSummary::new(&skel, &ws, &gait),
            feasibility,
            verdict,
            verdict_line,
        };
        if let (Some(o), Some(dir)) = (out, &folder) {
            o.write("summary.json", super::to_json(&answer)?.as_bytes())?;
            o.write("links.csv", links.unwrap_or_default().as_bytes())?;
            if in_folder {
                o.write("positions.csv", positions_csv(&skel, &ws).as_bytes())?;
            }
            o.commit()?;
            notes.push(format!("wrote {}", dir.display()));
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

fn wrote(paths: [PathBuf; 2]) -> impl Iterator<Item = String> {
    paths.into_iter().map(|p| format!("wrote {}", p.display()))
}

/// The probability that the gait holds: under the covariance of a gait
/// file that carries one, else as exact.
pub(crate) fn holds(
    skel: &crate::Skeleton,
    steps: usize,
    gait: Gait,
    cov: Option<Vec<Vec<f64>>>,
    set: &RegionSet,
) -> Result<Feasibility> {
    let uncertainty = GaitUncertainty::Normal {
        mean: gait,
        cov: cov.unwrap_or_else(|| vec![vec![0.0; 5]; 5]),
    };
    let ws = Workspace::uniform(skel, steps, EvalOptions::default())?;
    feasible_probability(
        skel,
        &ws,
        set,
        &uncertainty,
        &FeasibilitySettings::default(),
    )
}
