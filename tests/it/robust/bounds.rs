//! Issue 29, items 2, 3, 4, 8, 10 and 11: a two-radial skeleton is made
//! (no panic), bootstrap and polygon counts are bounded, flow values,
//! gauge lengths and the track generator's values have documented ranges,
//! and a refused envelope run leaves no checkpoint behind.

use super::refused;
use crate::common::{raygait, shipped, skeleton, temp_dir};
use raygait::analysis::envelope::{EnvelopeSetup, Study};
use raygait::analysis::hydro::{estimate, FlowConditions, HydroSettings, HydroWorkspace};
use raygait::error::InputError;
use raygait::model::limits::{
    FLOW_DENSITY_KG_M3, FLOW_FREQUENCY_HZ, FLOW_SPEED_M_S, MAX_POLYGON_VERTICES,
    MAX_REGION_VERTICES,
};
use raygait::model::regions::RegionSet;
use raygait::solvers::progress::quiet;
use raygait::Gait;
use std::path::Path;

#[test]
fn two_radials_make_a_skeleton_for_every_preset_and_planform() {
    let dir = temp_dir("bounds-radials");
    for preset in [
        "cownose",
        "atlantic",
        "reconstructed_cownose",
        "reconstructed_atlantic",
    ] {
        for planform in ["rhomboid", "ellipse"] {
            let out = dir.join(format!("{preset}-{planform}.csv"));
            let o = out.display().to_string();
            let args = [
                "skeleton",
                "synth",
                "--preset",
                preset,
                "--planform",
                planform,
                "--span",
                "300",
                "--radials",
                "2",
                "--out-file",
                &o,
            ];
            let (code, _, err) = raygait(&args, None);
            assert_eq!(code, 0, "{preset} {planform}: {err}");
            let (skel, _) = raygait::io::skeleton::read_skeleton(&out, Default::default())
                .unwrap_or_else(|e| panic!("{preset} {planform} reads back: {e}"));
            assert_eq!(skel.radials(), 2, "{preset} {planform}");
            // The second radial is the one that ends at the tip, x = span.
            let tip = skel.radial_joints(2).last().expect("joints").x;
            assert!((tip - 300.0).abs() < 1e-6, "{preset} {planform}: {tip}");
        }
    }
}

#[test]
fn bootstrap_replicates_above_the_cap_are_refused_by_fit_and_coverage() {
    let track = shipped("data/tracks/cownose.csv").display().to_string();
    let sk = shipped("data/skeletons/cownose.csv").display().to_string();
    let fit = |boot: &str| {
        let args = [
            "fit",
            "--skeleton",
            &sk,
            "--track",
            &track,
            "--ci",
            "bootstrap",
            "--boot",
            boot,
        ];
        let start = std::time::Instant::now();
        refused(&args, &["boot", "above the limit of 1048576"]);
        assert!(start.elapsed().as_secs() < 30, "refused before any refit");
    };
    fit("1048577");
    fit("18446744073709551615");
    let dir = temp_dir("bounds-coverage");
    let text = std::fs::read_to_string(shipped("problems/paper/coverage.toml")).expect("read");
    let text = text
        .replace("boot = 200", "boot = 1000000000")
        .replace("../../data/", &format!("{}/", shipped("data").display()))
        .replace("../../out/coverage", "out");
    assert!(text.contains("boot = 1000000000"), "the key is in the file");
    let problem = dir.join("coverage.toml");
    std::fs::write(&problem, text).expect("write");
    let p = problem.display().to_string();
    refused(&["run", &p], &["`boot` = 1000000000", "1048576"]);
    assert!(!dir.join("out").exists(), "nothing written");
}

/// A region file of `polygons`, each as TOML text of its vertices.
fn region_file(polygons: &[Vec<[f64; 2]>]) -> String {
    let mut s = String::new();
    for (i, p) in polygons.iter().enumerate() {
        let v: Vec<String> = p.iter().map(|[u, v]| format!("[{u}, {v}]")).collect();
        s.push_str(&format!(
            "[[region]]\nname = \"R{}\"\npolygon = [{}]\nmean = 0.1\nsd = 0.01\nn = 4\n",
            i + 1,
            v.join(", ")
        ));
    }
    s
}

/// Slice `i` of `k` of the disc of radius 0.5 about (0.5, 0.5), its arc
/// drawn with `arc` vertices: every slice's box holds the centre, so every
/// pair of slices gets the full overlap check.
fn slice(i: usize, k: usize, arc: usize) -> Vec<[f64; 2]> {
    let mut p = vec![[0.5, 0.5]];
    for j in 0..arc {
        let a = std::f64::consts::TAU * (i as f64 + j as f64 / (arc - 1) as f64) / k as f64;
        p.push([0.5 + 0.5 * a.cos(), 0.5 + 0.5 * a.sin()]);
    }
    p
}

#[test]
fn polygon_vertices_are_bounded_and_a_file_at_the_bounds_validates_quickly() {
    let file = Path::new("regions.toml");
    let over = region_file(&[slice(0, 4, MAX_POLYGON_VERTICES)]);
    let e = RegionSet::parse(&over, file).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::TooMany { max, .. }) if *max == MAX_POLYGON_VERTICES),
        "{e:?}"
    );
    assert!(e.to_string().contains("regions.toml:3:"), "{e}");
    // The total cap split into 2, 4 and 10 slices: the overlap check is
    // quadratic in the vertices of each pair whose boxes overlap.
    let mut at_cap = Vec::new();
    for per in [
        MAX_POLYGON_VERTICES,
        MAX_POLYGON_VERTICES / 2,
        MAX_POLYGON_VERTICES / 5,
    ] {
        let k = MAX_REGION_VERTICES / per;
        at_cap = (0..k).map(|i| slice(i, k, per - 1)).collect();
        let start = std::time::Instant::now();
        let set = RegionSet::parse(&region_file(&at_cap), file).expect("at the caps");
        let took = start.elapsed();
        eprintln!("{k} regions of {per} vertices validated in {took:?}");
        assert!(took.as_secs_f64() < 2.0, "{k} x {per}: {took:?}");
        assert_eq!(set.regions.len(), k);
    }
    at_cap.push(vec![[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]]);
    let e = RegionSet::parse(&region_file(&at_cap), file).expect_err("over the total");
    assert!(
        matches!(e.input_error(), Some(InputError::TooMany { max, .. }) if *max == MAX_REGION_VERTICES),
        "{e:?}"
    );
}

/// `command` (its words) on the shipped cownose at the Table 1 gait, then
/// `extra`.
fn on_cownose(command: &[&str], extra: &[&str]) -> Vec<String> {
    let sk = shipped("data/skeletons/cownose.csv").display().to_string();
    let head = command.iter().copied().chain(["--skeleton", sk.as_str()]);
    let gait = super::cli_props::GAIT.into_iter();
    head.chain(gait)
        .chain(extra.iter().copied())
        .map(String::from)
        .collect()
}

fn hydro(flow: &[&str]) -> Vec<String> {
    on_cownose(&["hydro"], flow)
}

#[test]
fn flow_values_outside_their_ranges_are_refused_by_every_command() {
    for (flow, item) in [
        (
            ["--speed", "0.5", "--frequency", "1", "--density", "1e308"],
            "density",
        ),
        (
            ["--speed", "1e308", "--frequency", "1", "--density", "1025"],
            "speed",
        ),
        (
            ["--speed", "1e-300", "--frequency", "1", "--density", "1025"],
            "speed",
        ),
        (
            [
                "--speed",
                "0.5",
                "--frequency",
                "1e308",
                "--density",
                "1025",
            ],
            "frequency",
        ),
        (
            ["--speed", "0.5", "--frequency", "nan", "--density", "1025"],
            "frequency",
        ),
    ] {
        let args = hydro(&flow);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, &[item, "is outside"]);
    }
    let sk = shipped("data/skeletons/cownose.csv").display().to_string();
    let rg = shipped("data/regions/cownose.toml").display().to_string();
    let maxamp = [
        "maxamp",
        "--skeleton",
        &sk,
        "--regions",
        &rg,
        "--fix",
        "nc=0.2,ns=0.2",
        "--objective",
        "efficiency",
        "--speed",
        "1e308",
        "--frequency",
        "1",
    ];
    refused(&maxamp, &["speed", "is outside"]);
    let dir = temp_dir("bounds-flow-envelope");
    let out = dir.join("o");
    let o = out.display().to_string();
    let mut env = vec![
        "envelope",
        "--skeleton",
        &sk,
        "--regions",
        &rg,
        "--x",
        "nc:0:1:2",
        "--y",
        "ns:0:1:2",
        "--objective",
        "thrust",
        "--frequency",
        "1",
        "--out",
        &o,
        "--speed",
    ];
    env.push("1e308");
    refused(&env, &["speed", "is outside"]);
    assert!(!out.exists(), "a refused run leaves nothing behind");
    env.pop();
    env.push("0.5");
    let (code, _, err) = raygait(&env, None);
    assert_eq!(code, 0, "the corrected run is not blocked: {err}");
}

#[test]
fn every_corner_of_the_flow_ranges_gives_a_finite_estimate() {
    let skel = skeleton("cownose");
    let mut ws = HydroWorkspace::new(&skel, HydroSettings::default()).expect("ws");
    let gait = Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0);
    for speed in FLOW_SPEED_M_S {
        for frequency in FLOW_FREQUENCY_HZ {
            for density in FLOW_DENSITY_KG_M3 {
                let flow = FlowConditions {
                    speed,
                    frequency,
                    density,
                };
                let e = estimate(&skel, &mut ws, &gait, &flow)
                    .unwrap_or_else(|e| panic!("{flow:?}: {e}"));
                // serde_json writes a non-finite number as null; the
                // efficiency alone is null by design, where power <= 0.
                let json = serde_json::to_string(&e).expect("json");
                let json = json.replace("\"efficiency\":null", "");
                assert!(!json.contains("null"), "{flow:?}: {json}");
                assert!(e.thrust_n.is_finite() && e.power_w.is_finite(), "{flow:?}");
            }
        }
    }
}

#[test]
fn gauge_lengths_outside_a_plausible_range_are_refused_at_their_line() {
    let dir = temp_dir("bounds-gauge");
    let rec = std::fs::read_to_string(shipped("tests/data/bad/tensile_negative_gauge.csv"))
        .expect("read");
    assert!(rec.contains("gauge_length_mm: -42"), "{rec}");
    for (gauge, accepted) in [
        ("43100", false),
        ("1e308", false),
        ("0.0431", false),
        ("42", true),
    ] {
        let p = dir.join(format!("g{gauge}.csv"));
        std::fs::write(&p, rec.replace("-42", gauge)).expect("write");
        let got = raygait::io::tensile::read_record(&p, None);
        match (got, accepted) {
            (Ok(s), true) => assert_eq!(s.gauge_length_mm, 42.0),
            (Err(e), false) => {
                let msg = e.to_string();
                assert!(
                    matches!(e.input_error(), Some(InputError::OutOfRange { item, .. }) if item == "gauge_length_mm"),
                    "{e:?}"
                );
                assert!(msg.contains(&format!("g{gauge}.csv:2:")), "{msg}");
                assert!(msg.contains("1 mm to 500 mm"), "{msg}");
            }
            (got, _) => panic!("gauge {gauge}: {got:?}"),
        }
    }
}

fn track_synth(extra: &[&str]) -> Vec<String> {
    on_cownose(&["track", "synth"], extra)
}

#[test]
fn track_synth_refuses_values_whose_file_its_reader_would_refuse() {
    let dir = temp_dir("bounds-track");
    let out = dir.join("t.csv").display().to_string();
    let side = dir.join("t.toml").display().to_string();
    for (extra, item) in [
        (vec!["--cycles", "1e-308"], "cycles"),
        (vec!["--period", "1e-308"], "period"),
        (vec!["--noise", "1e308"], "noise"),
        (vec!["--noise", "nan"], "noise"),
        (
            vec!["--format", "dlc", "--px-per-mm", "1e-310"],
            "px_per_mm",
        ),
        (vec!["--format", "dlc", "--dropout", "2"], "dropout"),
        (vec!["--format", "dlc", "--dropout", "nan"], "dropout"),
        (vec!["--format", "dlc", "--zero-px", "1e308"], "zero_px"),
    ] {
        let mut e = extra.clone();
        e.extend(["--out-file", &out, "--dlc-config-out", &side]);
        let args = track_synth(&e);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, &[item, "is outside"]);
        assert!(!Path::new(&out).exists(), "{extra:?}: nothing written");
    }
    // At the edges of the ranges the file is written and reads back.
    let args = track_synth(&[
        "--format",
        "dlc",
        "--noise",
        "10",
        "--px-per-mm",
        "0.01",
        "--dropout",
        "0.5",
        "--period",
        "0.001",
        "--out-file",
        &out,
        "--dlc-config-out",
        &side,
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 0, "{err}");
    let opts = raygait::model::track::DlcConfig::read(Path::new(&side))
        .and_then(|c| c.resolve())
        .expect("sidecar");
    let track = raygait::io::track::read_track(Path::new(&out), Some(&opts)).expect("reads");
    assert!(track.samples.iter().all(|s| s.z_mm.is_finite()));
}

#[test]
fn a_refused_envelope_run_leaves_no_checkpoint_and_blocks_no_rerun() {
    let dir = temp_dir("bounds-ckpt");
    let out = dir.join("o");
    let mut s = EnvelopeSetup::new(
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    s.x = raygait::analysis::envelope::Axis::parse("nc:0:1:2", "x").expect("x");
    s.y = raygait::analysis::envelope::Axis::parse("ns:0:1:2", "y").expect("y");
    let study = Study::new(&s, Path::new(".")).expect("study");
    let sweep = |threads| {
        raygait::request::envelope::sweep::run(&study, &out, None, threads, &quiet, &|| Ok(()))
    };
    let e = sweep(1025).expect_err("refused");
    assert!(e.to_string().contains("above the limit of 1024"), "{e}");
    assert!(!out.join("envelope.ckpt").exists(), "no checkpoint");
    assert!(!out.exists(), "no folder");
    let (code, _, err) = raygait(
        &[
            "envelope",
            "--skeleton",
            &shipped("data/skeletons/cownose.csv").display().to_string(),
            "--regions",
            &shipped("data/regions/cownose.toml").display().to_string(),
            "--x",
            "nc:0:1:2",
            "--y",
            "ns:0:1:2",
            "--threads",
            "1025",
            "--out",
            &out.display().to_string(),
        ],
        None,
    );
    assert_eq!(code, 1, "{err}");
    assert!(!out.exists(), "the command leaves nothing either");
    sweep(1).expect("the next run is not blocked");
    assert!(out.join("envelope.json").is_file());
    assert!(!out.join("envelope.ckpt").exists());
}
