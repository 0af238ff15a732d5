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

use raygait::prelude::*;
use raygait::request::envelope::EnvelopeRequest;
use raygait::request::{answer, Assign, GridAxis, LimitsSpec, Place};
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

    // Nc from 0 to 2 in 9 steps, Ns from 0 to 1 in 5, delta fixed at 0.5 deg:
    // the request `raygait envelope` builds from its flags. Without an
    // output folder it is computed in memory and writes nothing.
    let mut request = EnvelopeRequest::default();
    request.fin.skeleton = Some(skel_path);
    request.limits = LimitsSpec {
        regions: Some(regions_path),
        level,
    };
    request.x = GridAxis::Given(Axis::new(Param::Nc, 0.0, 2.0, 9)?);
    request.y = GridAxis::Given(Axis::new(Param::Ns, 0.0, 1.0, 5)?);
    request.space.fix = vec![Assign::new("delta", 0.5)];
    let outcome = answer(&request, &Place::cwd(), &|_, _| {})?;
    for note in &outcome.notes {
        eprintln!("{note}");
    }
    let envelope = outcome.answer.envelope;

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
