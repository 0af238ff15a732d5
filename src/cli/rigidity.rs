//! `raygait rigidity`: the rigid-segment check on a radial scanned flat and
//! deformed; `rigidity synth` writes the synthetic example pair.

use clap::{Args, Subcommand};
use raygait::analysis::rigidity::{Align, RigidityOptions};
use raygait::io::rigidity::{check_files, synth_pair_csv};
use raygait::io::skeleton::read_joint_table;
use raygait::io::write_atomic;
use raygait::plot::rigidity::RadialFigure;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct RigidityArgs {
    #[command(subcommand)]
    cmd: Option<RigidityCmd>,
    /// The radial(s) digitized flat (skeleton CSV `radial,joint,x,y,z`, mm).
    #[arg(long, required = true, value_name = "FILE")]
    flat: Option<PathBuf>,
    /// The same radial(s) digitized deformed (same format, z free).
    #[arg(long, required = true, value_name = "FILE")]
    deformed: Option<PathBuf>,
    /// Check only this radial. Default: every radial in both files.
    #[arg(long, value_name = "R")]
    radial: Option<u32>,
    /// Registration of the scans: `root` (root joints coincide, axes
    /// shared) or `yaw` (also fit one rotation about the vertical axis).
    #[arg(long, value_enum, default_value_t = Align::Root)]
    align: Align,
    /// Largest model-CT difference (percent of the radial length) for the
    /// radial to pass; the paper found under 2%.
    #[arg(long, default_value_t = 2.0)]
    tolerance: f64,
    /// A segment is named when its length changes, or it leaves its hinge
    /// plane, by more than this percentage of its rest length. Keep it well
    /// above the digitizing noise (2 sigma / segment length).
    #[arg(long, default_value_t = 10.0)]
    segment_tolerance: f64,
    /// Print the report as JSON instead of the human summary.
    #[arg(long)]
    json: bool,
    /// Draw each radial's side view to BASE.svg/.png (BASE_r<R> with
    /// several radials).
    #[arg(long, value_name = "BASE")]
    plot: Option<PathBuf>,
}

#[derive(Subcommand)]
enum RigidityCmd {
    /// Write the synthetic flat/deformed example pair (see data/rigidity/).
    Synth {
        /// Output folder (the shipped pair is data/rigidity).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs `rigidity`.
pub fn run(a: RigidityArgs) -> anyhow::Result<ExitCode> {
    if let Some(RigidityCmd::Synth { out }) = a.cmd {
        for (name, text) in synth_pair_csv()? {
            let p = out.join(name);
            write_atomic(&p, text.as_bytes())?;
            super::wrote(&p);
        }
        return Ok(ExitCode::SUCCESS);
    }
    let (Some(flat), Some(deformed)) = (a.flat, a.deformed) else {
        anyhow::bail!("--flat and --deformed are both needed");
    };
    let opts = RigidityOptions {
        align: a.align,
        tolerance: a.tolerance / 100.0,
        segment_tolerance: a.segment_tolerance / 100.0,
        ..RigidityOptions::default()
    };
    let report = check_files(&flat, &deformed, a.radial, &opts)?;
    if let Some(base) = &a.plot {
        let rows = read_joint_table(&flat)?;
        let several = report.radials.len() > 1;
        for r in &report.radials {
            let joints: Vec<_> = {
                let mut js: Vec<_> = rows.iter().filter(|j| j.radial == r.radial).collect();
                js.sort_by_key(|j| j.joint);
                js.iter().map(|j| j.position).collect()
            };
            let path = if several {
                let name = base
                    .file_name()
                    .map_or_else(|| "rigidity".into(), |n| n.to_string_lossy().into_owned());
                base.with_file_name(format!("{name}_r{}", r.radial))
            } else {
                base.clone()
            };
            raygait::plot::save(&RadialFigure::new(r, &joints), &path, (900, 860))?
                .iter()
                .for_each(|p| super::wrote(p));
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{}", report.human());
    }
    Ok(ExitCode::SUCCESS)
}
