//! The fit figure's band: the 95% range of the margin displacement over
//! the fitted gait's uncertainty (issue 16, part 3), against a direct
//! computation on the full skeleton, containing the fit, widening with the
//! noise, and drawn.

use crate::common::{skeleton, temp_dir};
use raygait::analysis::feasibility::{gait_points, GaitUncertainty};
use raygait::analysis::fit::{fit_track, CiMethod, FitCurves, FitOutcome, FitSettings};
use raygait::model::kinematics::{evaluate, EvalOptions, Stations, Workspace};
use raygait::model::skeleton::Skeleton;
use raygait::model::track::Track;
use raygait::plot::fit::FitFigure;
use raygait::synth::track::{synth_track, TrackSynth, DEFAULT_STATIONS};
use raygait::Gait;
use std::path::Path;

fn cownose_fit(skel: &Skeleton, noise: f64, ci: CiMethod) -> (Track, FitOutcome) {
    let p = TrackSynth {
        gait: Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.3),
        period_s: 1.0,
        stations: DEFAULT_STATIONS.to_vec(),
        frames: 40,
        cycles: 1.0,
        noise,
        seed: 3,
    };
    let track = synth_track(skel, &p)
        .expect("synthetic track")
        .to_track(Path::new("synthetic"));
    let mut s = FitSettings {
        ci,
        boot: 40,
        ..FitSettings::default()
    };
    s.fix.period_s = Some(1.0);
    let outcome = fit_track(skel, &track, None, &s).unwrap_or_else(|e| panic!("{e}"));
    (track, outcome)
}

/// The 2.5% and 97.5% quantiles of z / C at station `i` and cycle
/// fraction `u` over the draws, straight from the full skeleton.
fn direct_band(skel: &Skeleton, o: &FitOutcome, i: usize, u: f64) -> (f64, f64) {
    let draws = gait_points(&o.uncertainty, &FitCurves::band_draws()).expect("draws");
    let st = Stations::new(skel, &DEFAULT_STATIONS).expect("stations");
    // Cycle fraction u is t/T + the fit's phase; each gait adds its own.
    let phase = u - o.gait.phase;
    let mut ws = Workspace::with_phases(skel, &[phase], EvalOptions::default()).expect("ws");
    let mut z: Vec<f64> = draws
        .iter()
        .map(|g| {
            evaluate(skel, &mut ws, g).expect("evaluate");
            st.z(&ws, 0, i) / skel.chord()
        })
        .collect();
    z.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = p * (z.len() - 1) as f64;
        let k = h.floor() as usize;
        z[k] + h.fract() * (z[k + 1] - z[k])
    };
    (q(0.025), q(0.975))
}

fn mean_width(c: &FitCurves) -> f64 {
    let b = c.band.as_ref().expect("band");
    let all: Vec<f64> = b.iter().flatten().map(|&(l, h)| h - l).collect();
    all.iter().sum::<f64>() / all.len() as f64
}

#[test]
fn fit_band_matches_a_direct_computation_and_contains_the_fit() {
    let skel = skeleton("cownose");
    for ci in [CiMethod::Wald, CiMethod::Bootstrap] {
        let (track, o) = cownose_fit(&skel, 0.03, ci);
        let c = FitCurves::new(&skel, &track, &o, 200).expect("curves");
        let band = c.band.as_ref().expect("an uncertain gait has a band");
        match &o.uncertainty {
            GaitUncertainty::Samples(s) => {
                assert_eq!(c.band_source, format!("{} bootstrap refits", s.len()))
            }
            GaitUncertainty::Normal { .. } => assert!(c.band_source.contains("Wald")),
        }
        for (i, st) in band.iter().enumerate() {
            for (k, &(lo, hi)) in st.iter().enumerate() {
                let z = c.model[i][k];
                assert!(lo < hi, "{ci:?} station {i} point {k}: empty band");
                assert!(
                    lo <= z + 1e-12 && z <= hi + 1e-12,
                    "{ci:?} station {i} point {k}: fit {z} outside [{lo}, {hi}]"
                );
            }
        }
        for (i, k) in [(0, 0), (2, 37), (3, 100), (5, 163)] {
            let (lo, hi) = direct_band(&skel, &o, i, c.cycle[k]);
            let (blo, bhi) = band[i][k];
            let w = hi - lo;
            assert!(
                (blo - lo).abs() <= 1e-9 * w.max(1e-6) && (bhi - hi).abs() <= 1e-9 * w.max(1e-6),
                "{ci:?} station {i} point {k}: [{blo}, {bhi}] against [{lo}, {hi}]"
            );
        }
    }
}

#[test]
fn fit_band_widens_with_the_noise_and_is_drawn() {
    let skel = skeleton("cownose");
    let (_, low) = cownose_fit(&skel, 0.01, CiMethod::Wald);
    let (track, high) = cownose_fit(&skel, 0.04, CiMethod::Wald);
    let cl = FitCurves::new(&skel, &track, &low, 200).expect("curves");
    let ch = FitCurves::new(&skel, &track, &high, 200).expect("curves");
    // The Wald SDs scale with the residual SD: four times the noise, about
    // four times the width.
    let ratio = mean_width(&ch) / mean_width(&cl);
    assert!((3.0..5.5).contains(&ratio), "width ratio {ratio}");
    let dir = temp_dir("fit-band");
    let fig = FitFigure {
        curves: &ch,
        title: "band".into(),
    };
    let written = raygait::plot::save(&fig, &dir.join("fit"), (1350, 820)).expect("figure");
    for p in written {
        assert!(
            std::fs::metadata(&p).expect("written").len() > 1000,
            "{p:?}"
        );
    }
    let svg = std::fs::read_to_string(dir.join("fit.svg")).expect("svg");
    assert!(svg.contains("95% band"));
}
