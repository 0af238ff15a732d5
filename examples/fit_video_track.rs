//! From a tracked fin edge to a gait and its headroom: fit the four model
//! inputs (and the period) to a track, judge the fitted gait against the
//! regional strain limits, and ask how much larger the flap could be with
//! the same wave numbers.
//!
//! ```sh
//! cargo run --release --example fit_video_track
//! cargo run --release --example fit_video_track -- SKELETON.csv TRACK.csv REGIONS.toml
//! ```
//!
//! With no arguments it uses the shipped (synthetic) cownose skeleton,
//! track and regions. A DeepLabCut file needs its body-part map: see
//! `raygait::model::track::DlcConfig` and docs/guide-video-to-headroom.md.

use raygait::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let (skel_path, track_path, regions_path) = match args.as_slice() {
        [] => (
            root.join("data/skeletons/cownose.csv"),
            root.join("data/tracks/cownose.csv"),
            root.join("data/regions/cownose.toml"),
        ),
        [s, t, r] => (s.clone(), t.clone(), r.clone()),
        _ => return Err("give no arguments, or SKELETON TRACK REGIONS".into()),
    };
    let (skel, _) = read_skeleton(&skel_path, SkeletonOptions::default())?;
    let track = read_track(&track_path, None)?;
    for w in &track.warnings {
        eprintln!("warning: {w}");
    }
    let regions = RegionSet::read(&regions_path)?;
    let limits = Limits::new(&skel, &regions, 0.0)?;

    // The fit, within the limits; the period is fitted too.
    let fit = fit_track(
        &skel,
        &track,
        Some(Constraint { limits: &limits }),
        &FitSettings::default(),
    )?;
    let f = &fit.report.fit;
    println!(
        "fitted    theta_max {:.3} deg, Nc {:.3}, Ns {:.3}, delta {:.3} deg, period {:.3} s",
        f.theta_max_deg, f.nc, f.ns, f.delta_deg, f.period_s
    );
    println!("error     NRMSE {:.2}% ({:?})", 100.0 * f.nrmse, f.status);

    // Its verdict.
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default())?;
    evaluate(&skel, &mut ws, &fit.gait)?;
    let verdict = Verdict::new(&skel, &ws, &limits);
    println!(
        "verdict   {} (peak strain {:.2}%)",
        if verdict.feasible {
            "FEASIBLE"
        } else {
            "NOT FEASIBLE"
        },
        100.0 * ws.max_peak_strain()
    );

    // Headroom: the largest feasible theta_max with the fitted Nc, Ns, delta.
    let space = GaitSpace::builder()
        .fix(Param::Nc, f.nc)
        .fix(Param::Ns, f.ns)
        .fix(Param::Delta, Deg(f.delta_deg))
        .free(Param::ThetaMax, Deg(0.0)..=Deg(10.0))
        .build()?;
    let model = MaxAmpModel::new(&skel, &limits, Target::Tip)?;
    let best = maximize(&model, &space, &MaxAmpSettings::default())?;
    let (now, _, _) = model.amplitude(&ws);
    println!(
        "headroom  theta_max up to {:.3} deg: tip amplitude {:.1} mm against {:.1} mm now (+{:.0}%), bound by {}",
        best.gait.theta_max.to_degrees(),
        best.amplitude_mm,
        now,
        100.0 * (best.amplitude_mm / now - 1.0),
        best.binding_regions.first().map_or("no region", String::as_str)
    );
    Ok(())
}
