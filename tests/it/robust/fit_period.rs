//! The fit must not converge to the wrong answer (issue 12, section 5): the
//! period is found from 1.5 to 500 cycles at high and low frame rates, and
//! a fit that does not explain its track is `poor_fit`, not `converged`.

use crate::common::{raygait, temp_dir};
use std::path::Path;

/// Writes a noisy cownose track (Table 1 gait) of `cycles` cycles of
/// `period` s in `frames` frames; returns its path and the noise SD (mm)
/// `track synth` reports.
fn track(dir: &Path, cycles: f64, frames: usize, period: f64) -> (String, f64) {
    let p = dir.join(format!("t{cycles}_{frames}.csv"));
    let (code, out, err) = raygait(
        &[
            "track",
            "synth",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--theta-max",
            "1.45",
            "--nc",
            "0.2",
            "--ns",
            "0.2",
            "--delta",
            "0.5",
            "--cycles",
            &cycles.to_string(),
            "--frames",
            &frames.to_string(),
            "--period",
            &period.to_string(),
            "--noise",
            "0.02",
            "--out",
            p.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(code, 0, "{out}{err}");
    let sd = err
        .split("noise SD ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .expect("noise SD reported");
    (p.display().to_string(), sd)
}

fn fit(track: &str, extra: &[&str]) -> (i32, serde_json::Value, String) {
    let mut args = vec![
        "fit",
        "--skeleton",
        "data/skeletons/cownose.csv",
        "--track",
        track,
        "--json",
    ];
    args.extend_from_slice(extra);
    let (code, out, err) = raygait(&args, None);
    let v = serde_json::from_str(&out).unwrap_or(serde_json::Value::Null);
    (code, v, err)
}

#[test]
fn the_period_is_found_from_one_and_a_half_to_five_hundred_cycles_at_any_frame_rate() {
    let dir = temp_dir("period-range");
    // (cycles, frames, period): 8 to 100 frames per cycle.
    for (cycles, frames, period) in [
        (1.5, 150, 1.0),
        (3.0, 24, 1.0),
        (60.0, 1800, 1.0),
        (60.0, 480, 2.5),
        (500.0, 5000, 1.0),
        (500.0, 15000, 0.4),
    ] {
        let (p, _) = track(&dir, cycles, frames, period);
        let (code, v, err) = fit(&p, &[]);
        assert_eq!(code, 0, "{cycles} cycles: {err}");
        let got = v["period_s"].as_f64().expect("period");
        let theta = v["theta_max_deg"].as_f64().expect("theta");
        assert!(
            (got / period - 1.0).abs() < 2e-3,
            "{cycles} cycles in {frames} frames: period {got} s, not {period} s"
        );
        assert!(
            (theta - 1.45).abs() < 0.05,
            "{cycles} cycles: theta_max {theta}"
        );
        assert_eq!(v["status"], "converged", "{cycles} cycles: {err}");
    }
}

#[test]
fn a_fit_that_does_not_explain_its_track_is_a_poor_fit_not_converged() {
    let dir = temp_dir("poor-fit");
    let (p, noise_sd) = track(&dir, 60.0, 1800, 1.0);
    // The period the fit found: the solver converges to a near-flat
    // gait whose residual is the signal itself.
    let (code, v, err) = fit(&p, &["--fix", "period=1.52"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["status"], "poor_fit", "{v}");
    let w = v["warnings"]
        .as_array()
        .expect("warnings")
        .iter()
        .filter_map(|w| w.as_str())
        .find(|w| w.contains("does not explain the track"))
        .expect("a warning says why")
        .to_string();
    assert!(err.contains("does not explain the track"), "{err}");
    // The noise SD it quotes is the data's: within 10% of the one the track
    // was made with.
    let quoted: f64 = w
        .split("noise SD ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .expect("noise SD quoted");
    assert!(
        (quoted / noise_sd - 1.0).abs() < 0.1,
        "{quoted} vs {noise_sd}"
    );
    let (code, _, _) = fit(&p, &["--fix", "period=1.52", "--strict"]);
    assert_eq!(code, 3, "--strict fails a poor fit");
    // A period pinned to a bound is poor too, even where the residual is
    // near the noise.
    let (code, v, err) = fit(&p, &["--bounds", "period=0.9:0.99"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v["status"], "poor_fit", "{v}");
    assert!(err.contains("sits on its bound"), "{err}");
    // The right period explains it.
    let (_, v, err) = fit(&p, &["--fix", "period=1"]);
    assert_eq!(v["status"], "converged", "{err}");
}
