//! The model's domain: gaits outside it are refused, and a non-finite
//! result is an error, never a verdict.

use crate::common::{raygait, skeleton, temp_dir};
use raygait::model::gait::{Gait, MAX_PHASE_CYCLES, MAX_WAVE_NUMBER};
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::Error;

const GAIT: [&str; 8] = [
    "--theta-max",
    "1.45",
    "--nc",
    "0.2",
    "--ns",
    "0.2",
    "--delta",
    "0.5",
];

fn simulate(skel: &str, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["simulate", "--skeleton", skel];
    args.extend_from_slice(&GAIT);
    args.extend_from_slice(extra);
    raygait(&args, None)
}

#[test]
fn wave_numbers_and_phases_outside_the_domain_are_refused_not_fed_to_sin() {
    let skel = skeleton("cownose");
    let mut ws = Workspace::uniform(&skel, 16, EvalOptions::default()).expect("workspace");
    for g in [
        Gait::from_degrees(1.45, 1e300, 0.2, 0.5, 0.0),
        Gait::from_degrees(1.45, 0.2, -2.0 * MAX_WAVE_NUMBER, 0.5, 0.0),
        Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 1e17),
        Gait::from_degrees(1.45, 0.2, 0.2, 0.5, -2.0 * MAX_PHASE_CYCLES),
    ] {
        let e = evaluate(&skel, &mut ws, &g).expect_err("outside the domain");
        assert!(matches!(e, Error::Setting { .. }), "{e}");
    }
    // The edges of the domain are inside it.
    let edge = Gait::from_degrees(
        1.45,
        MAX_WAVE_NUMBER,
        -MAX_WAVE_NUMBER,
        0.5,
        MAX_PHASE_CYCLES,
    );
    evaluate(&skel, &mut ws, &edge).expect("edge of the domain");
    assert!((0..skel.links().len()).all(|l| ws.peak_strain(l).is_finite()));

    let (code, out, err) = simulate("data/skeletons/cownose.csv", &["--phase", "1e17"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("`phase`") && err.contains("1e17"), "{err}");
    let (code, out, err) = raygait(
        &[
            "simulate",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--theta-max",
            "1.45",
            "--nc",
            "1e300",
            "--ns",
            "0.2",
            "--delta",
            "0.5",
        ],
        None,
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("`nc`") && err.contains("1e300"), "{err}");
}

#[test]
fn a_skeleton_whose_strains_would_overflow_is_refused_at_its_line_not_given_a_verdict() {
    // The shipped cownose skeleton scaled by 1e200: every length squared
    // would overflow, so every strain would be NaN.
    let text = std::fs::read_to_string(crate::common::shipped("data/skeletons/cownose.csv"))
        .expect("read");
    let mut scaled = String::new();
    for line in text.lines() {
        let f: Vec<&str> = line.split(',').collect();
        match f.first().map(|s| s.parse::<u32>().is_ok()) {
            Some(true) if f.len() == 5 => {
                let v = |s: &str| s.parse::<f64>().expect("number") * 1e200;
                scaled.push_str(&format!(
                    "{},{},{:e},{:e},{:e}\n",
                    f[0],
                    f[1],
                    v(f[2]),
                    v(f[3]),
                    v(f[4])
                ));
            }
            _ => {
                scaled.push_str(line);
                scaled.push('\n');
            }
        }
    }
    let dir = temp_dir("huge-skeleton");
    let path = dir.join("huge.csv");
    std::fs::write(&path, scaled).expect("write");
    let (code, out, err) = simulate(
        path.to_str().expect("utf-8"),
        &["--regions", "data/regions/cownose.toml", "--json"],
    );
    assert_eq!(code, 1, "{out}{err}");
    let first_row = text
        .lines()
        .position(|l| l.starts_with("1,0,"))
        .expect("radial 1, joint 0")
        + 1;
    assert!(
        err.contains(&format!(
            "{}:{first_row}: radial 1, joint 0: x = ",
            path.display()
        )) && err.contains("beyond the +-1e6 mm"),
        "{err}"
    );
    assert!(
        !out.contains("feasible"),
        "no verdict may be printed: {out}"
    );
}

#[test]
fn the_margin_curl_warning_starts_past_ninety_degrees() {
    let skel = skeleton("cownose");
    let s = skel.max_segments();
    let at = |curl_deg: f64| Gait::from_degrees(curl_deg / s as f64 - 0.5, 0.2, 0.2, 0.5, 0.0);
    assert!(at(89.0).domain_warning(s).is_none());
    let w = at(91.0).domain_warning(s).expect("folds over");
    assert!(w.contains("91 deg"), "{w}");
    let g = at(180.0);
    assert!((g.margin_curl(s).to_degrees() - 180.0).abs() < 1e-9);
}

#[test]
fn a_gait_that_folds_the_fin_over_itself_is_warned_about_and_a_physical_one_is_not() {
    // The cownose has S = 25 segments: theta_max 4 deg curls the margin
    // S * 4 = 100 deg, past 90; the Table 1 gait curls it S * 1.95 = 49 deg.
    let run = |theta: &str, delta: &str| {
        raygait(
            &[
                "simulate",
                "--skeleton",
                "data/skeletons/cownose.csv",
                "--theta-max",
                theta,
                "--nc",
                "0.2",
                "--ns",
                "0.2",
                "--delta",
                delta,
            ],
            None,
        )
    };
    let (code, out, err) = run("4", "0");
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        err.contains(&format!(
            "warning: the margin curls {} deg",
            4 * skeleton("cownose").max_segments()
        )),
        "{err}"
    );
    let (code, out, err) = run("1.45", "0.5");
    assert_eq!(code, 0, "{out}{err}");
    assert!(!err.contains("curls"), "{err}");
    // hydro judges the same gait the same way.
    let (code, out, err) = raygait(
        &[
            "hydro",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--theta-max",
            "4",
            "--nc",
            "0.2",
            "--ns",
            "0.2",
            "--delta",
            "0",
            "--speed",
            "0.5",
            "--frequency",
            "1",
        ],
        None,
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        err.contains(&format!(
            "warning: the margin curls {} deg",
            4 * skeleton("cownose").max_segments()
        )),
        "{err}"
    );
}

#[test]
fn envelope_and_maxamp_say_when_their_best_gait_curls_past_90_degrees() {
    // On the first-wave cownose skeleton, where these gaits curl.
    let (sk, rg) = (
        crate::common::shipped("data/skeletons/legacy_cownose.csv"),
        crate::common::shipped("data/regions/cownose.toml"),
    );
    let (sk, rg) = (sk.display().to_string(), rg.display().to_string());
    let s = skeleton("legacy_cownose").max_segments() as f64;
    // Low wave numbers and limits raised by two SDs (level -2) let
    // theta_max grow until S*(theta_max + |delta|) passes 90 deg; the
    // Table 1 wave numbers at level 0 keep it inside.
    let dir = temp_dir("domain-envelope");
    let out = dir.display().to_string();
    let (code, _, err) = raygait(
        &[
            "envelope",
            "--skeleton",
            &sk,
            "--regions",
            &rg,
            "--x",
            "nc:0:0.2:2",
            "--y",
            "ns:0:0.2:2",
            "--delta-ratio",
            "0.3448",
            "--level",
            "-2",
            "--out",
            &out,
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let env = raygait::analysis::envelope::Envelope::read(&dir.join("envelope.json")).unwrap();
    let curled = env
        .cells
        .iter()
        .filter(|c| {
            let t = c.theta_at_max_amplitude_deg.unwrap();
            s * (t + 0.3448 * t) > 90.0
        })
        .count();
    assert!(curled > 0, "no cell curls");
    assert_eq!(
        err.matches("curls the margin past 90 deg").count(),
        1,
        "one warning: {err}"
    );
    assert!(err.contains(&format!("in {curled} of 4 cells")), "{err}");
    let maxamp = |fix: &str, level: &str| {
        let (code, out, err) = raygait(
            &[
                "maxamp",
                "--skeleton",
                &sk,
                "--regions",
                &rg,
                "--fix",
                fix,
                "--delta-ratio",
                "0.3448",
                "--level",
                level,
                "--json",
            ],
            None,
        );
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()
    };
    let v = maxamp("nc=0,ns=0", "-2");
    let t = v["theta_max_deg"].as_f64().unwrap();
    assert!(s * 1.3448 * t > 90.0, "theta_max {t}");
    assert!(
        v["outside_domain"].as_str().unwrap().contains("90 deg"),
        "{v}"
    );
    let v = maxamp("nc=0.2,ns=0.2", "0");
    let t = v["theta_max_deg"].as_f64().unwrap();
    assert!(s * 1.3448 * t < 90.0, "theta_max {t}");
    assert!(v.get("outside_domain").is_none(), "{v}");
}

#[test]
fn sensitivity_commands_warn_when_their_gaits_fold_the_fin() {
    let dir = temp_dir("sensitivity-curl");
    let local = |theta: &str| {
        raygait(
            &[
                "sensitivity",
                "local",
                "--skeleton",
                "data/skeletons/cownose.csv",
                "--theta-max",
                theta,
                "--delta",
                "0",
                "--steps",
                "16",
            ],
            None,
        )
    };
    let (code, out, err) = local("4");
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        err.contains(&format!(
            "warning: the margin curls {} deg",
            4 * skeleton("cownose").max_segments()
        )),
        "{err}"
    );
    let (code, out, err) = local("1.45");
    assert_eq!(code, 0, "{out}{err}");
    assert!(!err.contains("curls"), "{err}");
    // A Morris study warns for the widest gait of its ranges: theta_max up
    // to 4 deg with delta 0 curls the cownose margin S * 4 = 100 deg.
    let out_dir = dir.join("morris");
    let (code, out, err) = raygait(
        &[
            "sensitivity",
            "morris",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--delta",
            "0",
            "--range",
            "theta_max=1:4,nc=0:0.5",
            "--trajectories",
            "2",
            "--steps",
            "16",
            "--out",
            out_dir.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        err.contains(&format!(
            "warning: the margin curls {} deg",
            4 * skeleton("cownose").max_segments()
        )),
        "{err}"
    );
}
