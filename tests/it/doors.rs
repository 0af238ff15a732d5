//! The doors agree: the command line's `--json`, `raygait run` of a
//! problem file with the same inputs, and the library's request answer
//! give the same object, on a skeleton that is not shipped (synthesized
//! here); the clap defaults are the requests' own defaults; a request's
//! problem file refuses unknown keys and keeps the line of a bad value.

use crate::common::{raygait, shipped, temp_dir};
use clap::Parser;
use raygait::request::fit::FitRequest;
use raygait::request::hydro::HydroRequest;
use raygait::request::maxamp::MaxampRequest;
use raygait::request::simulate::SimulateRequest;
use raygait::request::{self, allowed_keys, from_toml, Place, Request};
use std::path::{Path, PathBuf};

/// A folder with a synthetic skeleton that no file of the checkout holds
/// (a narrower cownose with more radials and another joint pattern).
pub(crate) fn unshipped(name: &str) -> (PathBuf, PathBuf) {
    let dir = temp_dir(name);
    let skel = dir.join("fin.csv");
    let (code, _, err) = raygait(
        &[
            "skeleton",
            "synth",
            "--preset",
            "cownose",
            "--radials",
            "24",
            "--span",
            "240",
            "--irjp-alpha",
            "12",
            "--out",
            skel.to_str().unwrap(),
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{err}");
    (dir, skel)
}

pub(crate) fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

/// The answer of the library's request read from the problem text.
pub(crate) fn library<R: Request>(problem: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(problem).expect("problem");
    let r: R = from_toml(&text, problem).unwrap_or_else(|e| panic!("{e}"));
    let outcome = request::answer(
        &r,
        &Place::problem(problem),
        &raygait::solvers::progress::quiet,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    json(&request::to_json(&outcome.answer).expect("json"))
}

/// The three doors on one question: `cli` args, a problem file of `body`.
pub(crate) fn three_doors<R: Request>(dir: &Path, cli: &[&str], body: &str) -> serde_json::Value {
    let (code, out, err) = raygait(cli, Some(dir));
    assert_eq!(code, 0, "{err}");
    let problem = dir.join(format!("{}.toml", R::KIND));
    // The report folder inside the test's own folder: the library's door
    // runs in this process, whose working folder is the checkout.
    let keys = allowed_keys::<R>();
    let report = ["out", "output_dir"]
        .into_iter()
        .find(|k| keys.iter().any(|key| key == k))
        .map_or_else(String::new, |k| format!("{k} = 'report'\n"));
    let text = format!("kind = \"{}\"\n{report}{body}", R::KIND);
    std::fs::write(&problem, text).expect("write");
    let (code, run, err) = raygait(&["run", problem.to_str().unwrap(), "--json"], Some(dir));
    assert_eq!(code, 0, "{err}");
    let (cli, run) = (json(&out), json(&run));
    assert_eq!(cli, run, "the CLI and `raygait run` differ");
    assert_eq!(
        cli,
        library::<R>(&problem),
        "the CLI and the library differ"
    );
    cli
}

#[test]
fn simulate_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-simulate");
    let regions = shipped("data/regions/cownose.toml");
    let (s, r) = (skel.to_str().unwrap(), regions.to_str().unwrap());
    let cli = [
        "simulate",
        "--skeleton",
        s,
        "--regions",
        r,
        "--level",
        "1",
        "--theta-max",
        "1.2",
        "--nc",
        "0.3",
        "--ns",
        "0.1",
        "--delta",
        "0.4",
        "--phase",
        "0.25",
        "--steps",
        "64",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\nregions = '{r}'\nlevel = 1\ntheta_max = 1.2\nnc = 0.3\nns = 0.1\ndelta = 0.4\nphase = 0.25\nsteps = 64\n"
    );
    let answer = three_doors::<SimulateRequest>(&dir, &cli, &body);
    assert_eq!(answer["radials"], 24);
    assert_eq!(answer["samples"], 64);
    assert_eq!(answer["level"], 1.0);
    assert!(
        answer["feasibility"]["feasible_probability"].is_number(),
        "{answer}"
    );
}

#[test]
fn hydro_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-hydro");
    let s = skel.to_str().unwrap();
    let cli = [
        "hydro",
        "--skeleton",
        s,
        "--theta-max",
        "1.45",
        "--nc",
        "0.2",
        "--ns",
        "0.2",
        "--delta",
        "0.5",
        "--speed",
        "0.6",
        "--frequency",
        "1.3",
        "--strips",
        "12",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\ntheta_max = 1.45\nnc = 0.2\nns = 0.2\ndelta = 0.5\nspeed = 0.6\nfrequency = 1.3\nstrips = 12\n"
    );
    let answer = three_doors::<HydroRequest>(&dir, &cli, &body);
    assert_eq!(answer["speed_m_s"], 0.6);
    assert_eq!(answer["density_kg_m3"], 1025.0);
    assert!(
        answer["thrust_n"].as_f64().is_some_and(f64::is_finite),
        "{answer}"
    );
}

/// A noisy synthetic track of a known gait on the skeleton `skel`.
fn track(dir: &Path, skel: &Path) -> PathBuf {
    let out = dir.join("track.csv");
    let (code, _, err) = raygait(
        &[
            "track",
            "synth",
            "--skeleton",
            skel.to_str().unwrap(),
            "--theta-max",
            "1.3",
            "--nc",
            "0.35",
            "--ns",
            "0.15",
            "--delta",
            "0.2",
            "--frames",
            "60",
            "--noise",
            "0.05",
            "--out-file",
            out.to_str().unwrap(),
        ],
        Some(dir),
    );
    assert_eq!(code, 0, "{err}");
    out
}

#[test]
fn fit_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-fit");
    let track = track(&dir, &skel);
    let regions = shipped("data/regions/cownose.toml");
    let (s, t, r) = (
        skel.to_str().unwrap(),
        track.to_str().unwrap(),
        regions.to_str().unwrap(),
    );
    let cli = [
        "fit",
        "--skeleton",
        s,
        "--track",
        t,
        "--regions",
        r,
        "--period",
        "1",
        "--fix",
        "phase=0",
        "--starts",
        "2",
        "--ci",
        "profile",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\ntrack = '{t}'\nregions = '{r}'\nperiod = 1\nstarts = 2\nci = 'profile'\n[fix]\nphase = 0\n"
    );
    let answer = three_doors::<FitRequest>(&dir, &cli, &body);
    assert_eq!(answer["period_s"], 1.0, "{answer}");
    let nc = answer["nc"].as_f64().expect("nc");
    assert!(
        (nc - 0.35).abs() < 0.05,
        "the fit finds the track's Nc: {nc}"
    );
}

#[test]
fn maxamp_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-maxamp");
    let regions = shipped("data/regions/cownose.toml");
    let (s, r) = (skel.to_str().unwrap(), regions.to_str().unwrap());
    let cli = [
        "maxamp",
        "--skeleton",
        s,
        "--regions",
        r,
        "--level",
        "0.5",
        "--fix",
        "nc=0.3,ns=0.1",
        "--delta-ratio",
        "0.2",
        "--target",
        "station:0.5",
        "--steps",
        "48",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\nregions = '{r}'\nlevel = 0.5\ndelta_ratio = 0.2\ntarget = 'station:0.5'\nsteps = 48\n[fix]\nnc = 0.3\nns = 0.1\n"
    );
    let answer = three_doors::<MaxampRequest>(&dir, &cli, &body);
    assert_eq!(
        (answer["nc"].as_f64(), answer["ns"].as_f64()),
        (Some(0.3), Some(0.1))
    );
    let (t, d) = (
        answer["theta_max_deg"].as_f64().unwrap(),
        answer["delta_deg"].as_f64().unwrap(),
    );
    assert!(
        (d - 0.2 * t).abs() < 1e-9 * t.max(1.0),
        "delta = 0.2 theta_max: {answer}"
    );
    assert_eq!(answer["status"], "solved", "{answer}");
}

#[test]
fn maxamp_headroom_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-headroom");
    let regions = shipped("data/regions/cownose.toml");
    let gait = dir.join("gait.json");
    std::fs::write(
        &gait,
        r#"{"theta_max_deg": 0.8, "nc": 0.25, "ns": 0.1, "delta_deg": 0.2, "phase": 0}"#,
    )
    .expect("gait");
    let (s, r, g) = (
        skel.to_str().unwrap(),
        regions.to_str().unwrap(),
        gait.to_str().unwrap(),
    );
    let cli = [
        "maxamp",
        "--skeleton",
        s,
        "--regions",
        r,
        "--gait",
        g,
        "--confidence",
        "0.9",
        "--json",
    ];
    let body = format!("skeleton = '{s}'\nregions = '{r}'\ngait = '{g}'\nconfidence = 0.9\n");
    let answer = three_doors::<MaxampRequest>(&dir, &cli, &body);
    assert_eq!(answer["confidence"], 0.9, "{answer}");
    let p = answer["feasible_probability"]
        .as_f64()
        .expect("probability");
    assert!(
        p >= 0.9 - 3.0 * answer["feasible_probability_se"].as_f64().unwrap(),
        "{answer}"
    );
    let (given, largest) = (
        answer["given_amplitude_mm"].as_f64().unwrap(),
        answer["amplitude_mm"].as_f64().unwrap(),
    );
    let headroom = answer["headroom_percent"].as_f64().unwrap();
    assert!(
        (headroom - 100.0 * (largest / given - 1.0)).abs() < 1e-9,
        "{answer}"
    );
}

/// The request and a clap parser over it, as `cli/` flattens it.
#[derive(Parser)]
pub(crate) struct Flags<R: clap::Args> {
    #[command(flatten)]
    pub(crate) request: R,
}

#[test]
fn clap_defaults_are_the_request_defaults() {
    let sim =
        Flags::<SimulateRequest>::parse_from(["t", "--skeleton", "a.csv", "--gait", "g.json"]);
    let mut expected = SimulateRequest::default();
    expected.fin.skeleton = Some("a.csv".into());
    expected.gait.gait = Some("g.json".parse().expect("path"));
    assert_eq!(sim.request, expected);
    let hydro = Flags::<HydroRequest>::parse_from(["t", "--skeleton", "a.csv", "--gait", "g.json"]);
    let mut expected = HydroRequest::default();
    expected.fin.skeleton = Some("a.csv".into());
    expected.gait.gait = Some("g.json".parse().expect("path"));
    assert_eq!(hydro.request, expected);
    let fit = Flags::<FitRequest>::parse_from(["t", "--skeleton", "a.csv", "--track", "t.csv"]);
    let mut expected = FitRequest::default();
    expected.fin.skeleton = Some("a.csv".into());
    expected.track = Some("t.csv".into());
    assert_eq!(fit.request, expected);
    let maxamp = Flags::<MaxampRequest>::parse_from(["t", "--skeleton", "a.csv"]);
    let mut expected = MaxampRequest::default();
    expected.fin.skeleton = Some("a.csv".into());
    assert_eq!(maxamp.request, expected);
}

/// The long flags of request `R` in snake_case, and its problem keys, sorted.
pub(crate) fn flags_and_keys<R: Request + clap::Args>() -> (Vec<String>, Vec<String>) {
    let mut flags: Vec<String> = <Flags<R> as clap::CommandFactory>::command()
        .get_arguments()
        .filter_map(|a| a.get_long().map(|l| l.replace('-', "_")))
        .collect();
    let mut keys = allowed_keys::<R>();
    flags.sort();
    keys.sort();
    (flags, keys)
}

#[test]
fn problem_keys_are_the_long_flags_in_snake_case() {
    let (flags, keys) = flags_and_keys::<SimulateRequest>();
    assert_eq!(flags, keys);
    let (flags, keys) = flags_and_keys::<HydroRequest>();
    assert_eq!(flags, keys);
    // The problem-file-only keys: the settings or flow as one table (files
    // written before they were flags) and a maxamp reference gait.
    let (flags, mut keys) = flags_and_keys::<FitRequest>();
    keys.retain(|k| k != "fit");
    assert_eq!(flags, keys);
    let (flags, mut keys) = flags_and_keys::<MaxampRequest>();
    keys.retain(|k| k != "flow" && k != "reference");
    assert_eq!(flags, keys);
}

#[test]
fn a_problem_refuses_an_unknown_key_and_keeps_a_bad_value_s_line() {
    let file = Path::new("p.toml");
    let e = from_toml::<HydroRequest>("kind = \"hydro\"\nspeed = 1\nsped = 2\n", file)
        .expect_err("unknown key")
        .to_string();
    assert!(e.starts_with("p.toml:3: unknown key `sped`"), "{e}");
    assert!(e.contains("`speed`"), "{e}");
    let e = from_toml::<HydroRequest>("kind = \"hydro\"\n\nnc = \"x\"\n", file)
        .expect_err("bad value in a piece")
        .to_string();
    assert!(e.starts_with("p.toml:3:"), "{e}");
    let e = from_toml::<SimulateRequest>("steps = -1\n", file)
        .expect_err("bad count")
        .to_string();
    assert!(e.starts_with("p.toml:1:"), "{e}");
}

#[test]
fn a_gait_given_twice_or_half_is_refused() {
    let file = Path::new("p.toml");
    let twice = from_toml::<SimulateRequest>(
        "skeleton = 'a.csv'\ngait = 'g.json'\ntheta_max = 1\nnc = 0\nns = 0\ndelta = 0\n",
        file,
    )
    .expect("reads");
    assert!(twice
        .validate()
        .expect_err("twice")
        .to_string()
        .contains("give the gait once"));
    let half = from_toml::<SimulateRequest>("theta_max = 1\nnc = 0\n", file).expect("reads");
    assert!(half
        .validate()
        .expect_err("half")
        .to_string()
        .contains("give the gait"));
    let nan = from_toml::<SimulateRequest>("theta_max = nan\nnc = 0\nns = 0\ndelta = 0\n", file)
        .expect("reads");
    assert!(nan
        .validate()
        .expect_err("nan")
        .to_string()
        .contains("theta_max"));
}
