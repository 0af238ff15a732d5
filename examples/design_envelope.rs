//! A robot-fin designer's map: over a grid of wave numbers (Nc, Ns), the
//! largest flap (theta_max) the fin can make while every cross-brace stays
//! within its region's strain limit, and whether a chosen gait is inside it.
//!
//! ```sh
//! cargo run --release --example design_envelope
//! cargo run --release --example design_envelope -- SKELETON.csv REGIONS.toml LEVEL_K
//! ```
//!
//! With no arguments it uses the shipped (synthetic) cownose skeleton and
//! regions at level k = 0 (the mean failure strain). A larger k (limits at
//! mean - k*SD) is the designer's safety margin; see docs/guide-robot-fin.md.

use raygait::analysis::envelope::{Axis, Demand, Envelope, EnvelopeSetup, Study};
use raygait::io::envelope::{FORMAT, VERSION};
use raygait::io::{fnv1a64, read};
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
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let (skel_path, regions_path, level) = match args.as_slice() {
        [] => (
            root.join("data/skeletons/cownose.csv"),
            root.join("data/regions/cownose.toml"),
            0.0,
        ),
        [s, r, k] => (PathBuf::from(s), PathBuf::from(r), k.parse()?),
        _ => return Err("give no arguments, or SKELETON REGIONS LEVEL_K".into()),
    };
    let (skel, warnings) = read_skeleton(&skel_path, SkeletonOptions::default())?;
    let regions = RegionSet::read(&regions_path)?;
    let checksums = [fnv1a64(&read(&skel_path)?), fnv1a64(&read(&regions_path)?)];

    // Nc from 0 to 2 in 9 steps, Ns from 0 to 1 in 5, delta fixed at 0.5 deg.
    let mut setup = EnvelopeSetup::new(skel_path.clone(), regions_path.clone());
    setup.x = Axis::new(Param::Nc, 0.0, 2.0, 9)?;
    setup.y = Axis::new(Param::Ns, 0.0, 1.0, 5)?;
    setup.fix.insert("delta".into(), 0.5);
    setup.level = level;
    let study = Study::from_loaded(&setup, skel, warnings, regions, checksums)?;
    let todo: Vec<usize> = (0..study.config.cells()).collect();
    let cells = study.compute(&todo, 0, &|_| Ok(()))?;
    let config = study.config.clone();
    let envelope = Envelope {
        format: FORMAT.into(),
        version: VERSION,
        fingerprint: config.fingerprint(),
        config,
        shard: None,
        cells,
    };

    // The map: largest feasible theta_max (deg), Ns down, Nc across.
    let c = &envelope.config;
    print!("{:>8}", "Ns \\ Nc");
    for i in 0..c.x.n {
        print!("{:>7.2}", c.x.value(i).user());
    }
    println!();
    for (j, row) in envelope.theta_grid().iter().enumerate().rev() {
        print!("{:>8.2}", c.y.value(j).user());
        for v in row {
            match v {
                Some(t) => print!("{t:>7.2}"),
                None => print!("{:>7}", "-"),
            }
        }
        println!();
    }

    // Is the cownose gait of Table 1 (theta_max 1.45 deg at Nc 0.2, Ns 0.2)
    // inside the envelope, and by how much?
    let a = envelope.forward(0.2, 0.2, Some(Demand::ThetaMax(1.45)))?;
    println!(
        "theta_max 1.45 deg at Nc 0.2, Ns 0.2: {} (largest {} deg)",
        match a.feasible {
            Some(true) => "inside the envelope",
            Some(false) => "outside the envelope",
            None => "not judged",
        },
        a.theta_max_deg
            .map_or("-".to_string(), |t| format!("{t:.3}"))
    );
    Ok(())
}
