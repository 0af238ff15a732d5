//! The doors agree for the questions that read or write skeletons, scans
//! and tensile records (`limits`, `rigidity`, `irjp`, `skeleton synth`,
//! `track synth`): the command line's `--json`, `raygait run` of a problem
//! file with the same inputs, and the library's request answer give the
//! same object on inputs synthesized here, not shipped; the clap defaults
//! are the requests' own defaults, and the problem keys are the long flags.

use crate::common::{raygait, temp_dir};
use crate::doors::{three_doors, unshipped, Flags};
use clap::{CommandFactory, Parser};
use raygait::io::skeleton::read_skeleton;
use raygait::model::skeleton::SkeletonOptions;
use raygait::request::design::DesignRequest;
use raygait::request::irjp::IrjpRequest;
use raygait::request::limits::LimitsRequest;
use raygait::request::rigidity::RigidityRequest;
use raygait::request::skeleton_synth::SkeletonSynthRequest;
use raygait::request::track_synth::TrackSynthRequest;
use raygait::request::{allowed_keys, Request};
use std::path::Path;

fn ok(args: &[&str], dir: &Path) {
    let (code, _, err) = raygait(args, Some(dir));
    assert_eq!(code, 0, "{args:?}: {err}");
}

fn text(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[test]
fn limits_answers_alike_through_every_door() {
    let dir = temp_dir("doors-limits");
    let set = dir.join("tensile");
    ok(&["limits", "synth", "--out", text(&set)], &dir);
    let (c, a) = (set.join("cownose"), set.join("atlantic"));
    let (cs, as_) = (c.join("sites.toml"), a.join("sites.toml"));
    let cli = [
        "limits",
        "--tests",
        text(&c),
        text(&a),
        "--sites",
        text(&cs),
        text(&as_),
        "--no-plots",
        "--json",
    ];
    let body = format!(
        "tests = ['{}', '{}']\nsites = ['{}', '{}']\nno_plots = true\n",
        text(&c),
        text(&a),
        text(&cs),
        text(&as_)
    );
    let answer = three_doors::<LimitsRequest>(&dir, &cli, &body);
    assert_eq!(answer["species"].as_array().map(Vec::len), Some(2));
    assert_eq!(answer["comparisons"].as_array().map(Vec::len), Some(1));
    for species in ["cownose", "atlantic"] {
        assert!(dir.join(format!("regions_{species}.toml")).is_file());
        assert!(dir.join(format!("report/regions_{species}.toml")).is_file());
    }
    assert!(dir.join("report/limits.json").is_file());
}

#[test]
fn rigidity_answers_alike_through_every_door() {
    let dir = temp_dir("doors-rigidity");
    let scans = dir.join("scans");
    ok(&["rigidity", "synth", "--out", text(&scans)], &dir);
    let flat = scans.join("cownose_flat.csv");
    let deformed = scans.join("cownose_deformed.csv");
    let cli = [
        "rigidity",
        "--flat",
        text(&flat),
        "--deformed",
        text(&deformed),
        "--radial",
        "17",
        "--align",
        "yaw",
        "--tolerance",
        "1.5",
        "--segment-tolerance",
        "8",
        "--json",
    ];
    let body = format!(
        "flat = '{}'\ndeformed = '{}'\nradial = 17\nalign = 'yaw'\ntolerance = 1.5\nsegment_tolerance = 8\n",
        text(&flat),
        text(&deformed)
    );
    let answer = three_doors::<RigidityRequest>(&dir, &cli, &body);
    let radials = answer["radials"].as_array().expect("radials");
    assert_eq!(radials.len(), 1, "{answer}");
    assert_eq!(radials[0]["radial"], 17);
}

#[test]
fn irjp_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-irjp");
    let out = dir.join("turned.csv");
    let cli = [
        "irjp",
        "--skeleton",
        text(&skel),
        "--alpha",
        "-0.5",
        "--spacing",
        "1.02",
        "--slide",
        "12:3:0.3",
        "--out-file",
        text(&out),
        "--json",
    ];
    let body = format!(
        "skeleton = '{}'\nalpha = -0.5\nspacing = 1.02\nslide = [[12, 3, 0.3]]\nout_file = '{}'\n",
        text(&skel),
        text(&out)
    );
    let answer = three_doors::<IrjpRequest>(&dir, &cli, &body);
    assert_eq!(answer["radials"], 24);
    assert_eq!(answer["out_file"], text(&out));
    assert!(answer["largest_move_mm"].as_f64().is_some_and(|d| d > 0.0));
    let (turned, _) = read_skeleton(&out, SkeletonOptions::default()).expect("written");
    assert_eq!(turned.radials(), 24);
}

#[test]
fn skeleton_synth_answers_alike_through_every_door() {
    let dir = temp_dir("doors-skeleton-synth");
    let out = dir.join("made.csv");
    let cli = [
        "skeleton",
        "synth",
        "--preset",
        "atlantic",
        "--radials",
        "20",
        "--irjp-alpha",
        "-5",
        "--planform",
        "rhomboid",
        "--out-file",
        text(&out),
        "--json",
    ];
    let body = format!(
        "preset = 'atlantic'\nradials = 20\nirjp_alpha = -5\nplanform = 'rhomboid'\nout_file = '{}'\n",
        text(&out)
    );
    let answer = three_doors::<SkeletonSynthRequest>(&dir, &cli, &body);
    assert_eq!(answer["radials"], 20);
    assert_eq!(answer["params"]["irjp_alpha_deg"], -5.0);
    let (made, _) = read_skeleton(&out, SkeletonOptions::default()).expect("written");
    assert_eq!(made.radials(), 20);
}

#[test]
fn track_synth_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-track-synth");
    let cli = [
        "track",
        "synth",
        "--skeleton",
        text(&skel),
        "--theta-max",
        "1.2",
        "--nc",
        "0.3",
        "--ns",
        "0.1",
        "--delta",
        "0.4",
        "--frames",
        "40",
        "--noise",
        "0.02",
        "--seed",
        "7",
        "--json",
    ];
    let body = format!(
        "skeleton = '{}'\ntheta_max = 1.2\nnc = 0.3\nns = 0.1\ndelta = 0.4\nframes = 40\nnoise = 0.02\nseed = 7\n",
        text(&skel)
    );
    let answer = three_doors::<TrackSynthRequest>(&dir, &cli, &body);
    assert_eq!(answer["frames"], 40);
    assert!(answer["noise_sd_mm"].as_f64().is_some_and(|s| s > 0.0));
    let csv = answer["track_csv"]
        .as_str()
        .expect("the track, with no file");
    assert!(csv.starts_with("# SYNTHETIC"), "{csv}");
}

#[test]
fn track_synth_prints_the_track_without_a_file() {
    let (dir, skel) = unshipped("doors-track-stdout");
    let args = [
        "track",
        "synth",
        "--skeleton",
        text(&skel),
        "--theta-max",
        "1.2",
        "--nc",
        "0.3",
        "--ns",
        "0.1",
        "--delta",
        "0.4",
        "--frames",
        "10",
    ];
    let (code, plain, err) = raygait(&args, Some(&dir));
    assert_eq!(code, 0, "{err}");
    let (code, json, err) = raygait(&[&args[..], &["--json"]].concat(), Some(&dir));
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&json).expect("json");
    assert_eq!(json["track_csv"].as_str(), Some(plain.as_str()));
}

/// `parse` with the flags clap requires, against the default with them set.
fn defaults_hold<R>(args: &[&str], set: impl FnOnce(&mut R))
where
    R: Request + clap::Args + clap::FromArgMatches + PartialEq + std::fmt::Debug,
{
    let parsed = Flags::<R>::parse_from([&["t"], args].concat());
    let mut expected = R::default();
    set(&mut expected);
    assert_eq!(parsed.request, expected, "{}", R::KIND);
}

#[test]
fn clap_defaults_are_the_request_defaults() {
    defaults_hold::<DesignRequest>(&["--preset", "cownose", "--vary", "radials=20:30"], |r| {
        r.preset = Some("cownose".into());
        r.vary = vec!["radials=20:30".parse().expect("a bound")];
    });
    defaults_hold::<LimitsRequest>(&["--tests", "t", "--sites", "s.toml"], |r| {
        r.tests = vec!["t".into()];
        r.sites = vec!["s.toml".into()];
    });
    defaults_hold::<RigidityRequest>(&["--flat", "f.csv", "--deformed", "d.csv"], |r| {
        r.flat = Some("f.csv".into());
        r.deformed = Some("d.csv".into());
    });
    defaults_hold::<IrjpRequest>(&["--skeleton", "a.csv", "--out-file", "o.csv"], |r| {
        r.fin.skeleton = Some("a.csv".into());
        r.out_file = Some("o.csv".into());
    });
    defaults_hold::<SkeletonSynthRequest>(&["--preset", "cownose", "--out-file", "o.csv"], |r| {
        r.preset = Some("cownose".into());
        r.out_file = Some("o.csv".into());
    });
    defaults_hold::<TrackSynthRequest>(&["--skeleton", "a.csv", "--gait", "g.json"], |r| {
        r.fin.skeleton = Some("a.csv".into());
        r.gait.gait = Some("g.json".parse().expect("path"));
    });
}

fn keys_are_flags<R: Request + clap::Args>() {
    let mut flags: Vec<String> = Flags::<R>::command()
        .get_arguments()
        .filter_map(|a| a.get_long().map(|l| l.replace('-', "_")))
        .collect();
    let mut keys = allowed_keys::<R>();
    flags.sort();
    keys.sort();
    assert_eq!(flags, keys, "{}", R::KIND);
}

#[test]
fn problem_keys_are_the_long_flags_in_snake_case() {
    keys_are_flags::<LimitsRequest>();
    keys_are_flags::<RigidityRequest>();
    keys_are_flags::<IrjpRequest>();
    keys_are_flags::<SkeletonSynthRequest>();
    keys_are_flags::<TrackSynthRequest>();
    keys_are_flags::<DesignRequest>();
}
