//! The doors agree on the sensitivity studies (`sensitivity local`,
//! `sensitivity sobol`, `sensitivity morris`): the command line's `--json`,
//! `raygait run` of a problem file with the same inputs, and the library's
//! request answer give the same object on a skeleton that is not shipped
//! (synthesized here); what a study leaves out of its gait is Table 1's
//! cownose gait on every door; the clap defaults are the requests'
//! defaults, and the problem keys are the long flags in snake_case.

use crate::common::{raygait, shipped, temp_dir};
use clap::{CommandFactory, Parser};
use raygait::model::gait::COWNOSE_TABLE1;
use raygait::request::global::{MorrisRequest, SobolRequest};
use raygait::request::sensitivity::LocalRequest;
use raygait::request::{self, allowed_keys, from_toml, Place, Request};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A folder with a synthetic skeleton that no file of the checkout holds.
fn unshipped(name: &str) -> (PathBuf, PathBuf) {
    let dir = temp_dir(name);
    let skel = dir.join("fin.csv");
    let (code, _, err) = raygait(
        &[
            "skeleton",
            "synth",
            "--preset",
            "cownose",
            "--radials",
            "16",
            "--span",
            "220",
            "--irjp-alpha",
            "14",
            "--out",
            skel.to_str().unwrap(),
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{err}");
    (dir, skel)
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

/// The command's `--json`, `raygait run --json` of a problem file of
/// `body`, and the library's answer to the request that file holds:
/// asserted equal, and returned.
fn three_doors<R: Request>(dir: &Path, cli: &[&str], body: &str) -> Value {
    let (code, out, err) = raygait(cli, Some(dir));
    assert_eq!(code, 0, "{err}");
    let problem = dir.join(format!("{}.toml", R::KIND));
    std::fs::write(&problem, format!("kind = \"{}\"\n{body}", R::KIND)).expect("write");
    let (code, run, err) = raygait(&["run", problem.to_str().unwrap(), "--json"], Some(dir));
    assert_eq!(code, 0, "{err}");
    let r: R = from_toml(&std::fs::read_to_string(&problem).expect("read"), &problem)
        .unwrap_or_else(|e| panic!("{e}"));
    let outcome = request::answer(
        &r,
        &Place::problem(&problem),
        &raygait::solvers::progress::quiet,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let library = json(&request::to_json(&outcome.answer).expect("json"));
    let (cli, run) = (json(&out), json(&run));
    assert_eq!(cli, run, "the CLI and `raygait run` differ");
    assert_eq!(cli, library, "the CLI and the library differ");
    cli
}

/// Whether a gait in the answer (degrees, through radians and back) is
/// `expected` to rounding.
fn same_gait(gait: &Value, expected: [f64; 4]) -> bool {
    ["theta_max_deg", "nc", "ns", "delta_deg"]
        .iter()
        .zip(expected)
        .all(|(key, x)| gait[key].as_f64().is_some_and(|v| (v - x).abs() < 1e-12))
}

fn table1() -> [f64; 4] {
    let t = COWNOSE_TABLE1;
    [t.theta_max_deg, t.nc, t.ns, t.delta_deg]
}

/// The JSON file `name` a problem wrote into `dir`.
fn written(dir: &Path, name: &str) -> Value {
    json(&std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}")))
}

#[test]
fn local_sensitivity_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-sens-local");
    let regions = shipped("data/regions/cownose.toml");
    let (s, r) = (skel.to_str().unwrap(), regions.to_str().unwrap());
    let cli = [
        "sensitivity",
        "local",
        "--skeleton",
        s,
        "--regions",
        r,
        "--level",
        "1",
        "--steps",
        "24",
        "--pivot",
        "0.2,0.5",
        "--objective",
        "mean",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\nregions = '{r}'\nlevel = 1\nsteps = 24\npivot = [0.2, 0.5]\nobjective = 'mean'\nout = 'local-out'\n"
    );
    let answer = three_doors::<LocalRequest>(&dir, &cli, &body);
    assert!(
        same_gait(&answer["gait"], table1()),
        "no gait given is Table 1's: {answer}"
    );
    assert_eq!(answer["samples"], 24);
    assert_eq!(answer["map_objective"], "mean");
    assert_eq!(answer["pivot_uv"], serde_json::json!([0.2, 0.5]));
    assert!(answer["max_amplitude"].is_object(), "{answer}");
    assert_eq!(written(&dir, "local-out/local.json"), answer);
}

#[test]
fn sobol_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-sens-sobol");
    let s = skel.to_str().unwrap();
    let cli = [
        "sensitivity",
        "sobol",
        "--skeleton",
        s,
        "--range",
        "theta_max=1:2,nc=0:1",
        "--theta-max",
        "1.2",
        "--ns",
        "0.3",
        "--samples",
        "8",
        "--bootstrap",
        "20",
        "--confidence",
        "0.9",
        "--seed",
        "3",
        "--steps",
        "24",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\nrange = 'theta_max=1:2,nc=0:1'\ntheta_max = 1.2\nns = 0.3\nsamples = 8\nbootstrap = 20\nconfidence = 0.9\nseed = 3\nsteps = 24\nout = 'sobol-out'\n"
    );
    let answer = three_doors::<SobolRequest>(&dir, &cli, &body);
    let [_, nc, _, delta] = table1();
    assert!(
        same_gait(&answer["base_gait"], [1.2, nc, 0.3, delta]),
        "what is left out is Table 1's: {answer}"
    );
    assert_eq!(answer["output"], "peak_strain");
    assert_eq!(answer["evaluations"], 8 * (2 + 2));
    assert_eq!(answer["confidence"], 0.9);
    assert_eq!(written(&dir, "sobol-out/sobol.json"), answer);
}

#[test]
fn morris_answers_alike_through_every_door_with_the_old_problem_keys() {
    let (dir, skel) = unshipped("doors-sens-morris");
    let s = skel.to_str().unwrap();
    let cli = [
        "sensitivity",
        "morris",
        "--skeleton",
        s,
        "--range",
        "nc=0:1,alpha=-1:1",
        "--output",
        "edge-displacement",
        "--theta-max",
        "1.3",
        "--nc",
        "0.4",
        "--ns",
        "0.1",
        "--delta",
        "0.6",
        "--trajectories",
        "3",
        "--levels",
        "6",
        "--seed",
        "2",
        "--steps",
        "24",
        "--json",
    ];
    // `ranges`, `output_dir` and a `[gait]` table are the keys problem
    // files had before the request types.
    let body = format!(
        "skeleton = '{s}'\nranges = 'nc=0:1,alpha=-1:1'\noutput = 'edge_displacement'\ntrajectories = 3\nlevels = 6\nseed = 2\nsteps = 24\noutput_dir = 'morris-out'\n\n[gait]\ntheta_max_deg = 1.3\nnc = 0.4\nns = 0.1\ndelta_deg = 0.6\n"
    );
    let answer = three_doors::<MorrisRequest>(&dir, &cli, &body);
    assert_eq!(answer["output"], "edge_displacement");
    assert_eq!(answer["output_unit"], "mm");
    assert_eq!(answer["evaluations"], 3 * (2 + 1));
    assert_eq!(answer["levels"], 6);
    assert_eq!(written(&dir, "morris-out/morris.json"), answer);
}

/// The request and a clap parser over it, as `cli/` flattens it.
#[derive(Parser)]
struct Flags<R: clap::Args> {
    #[command(flatten)]
    request: R,
}

#[test]
fn clap_defaults_are_the_sensitivity_requests_defaults() {
    let local = Flags::<LocalRequest>::parse_from(["t", "--skeleton", "a.csv"]);
    let mut expected = LocalRequest::default();
    expected.fin.skeleton = Some("a.csv".into());
    assert_eq!(local.request, expected);
    let sobol = Flags::<SobolRequest>::parse_from(["t", "--range", "nc=0:1"]);
    let mut expected = SobolRequest::default();
    expected.global.range = "nc=0:1".into();
    assert_eq!(sobol.request, expected);
    let morris = Flags::<MorrisRequest>::parse_from(["t", "--range", "nc=0:1"]);
    let mut expected = MorrisRequest::default();
    expected.global.range = "nc=0:1".into();
    assert_eq!(morris.request, expected);
}

/// The long flags of request `R`, in snake_case, sorted.
fn flags<R: clap::Args>() -> Vec<String> {
    let mut f: Vec<String> = Flags::<R>::command()
        .get_arguments()
        .filter_map(|a| a.get_long().map(|l| l.replace('-', "_")))
        .collect();
    f.sort();
    f
}

fn keys<R: Request>() -> Vec<String> {
    let mut k = allowed_keys::<R>();
    k.sort();
    k
}

#[test]
fn sensitivity_problem_keys_are_the_long_flags_in_snake_case() {
    assert_eq!(flags::<LocalRequest>(), keys::<LocalRequest>());
    assert_eq!(flags::<SobolRequest>(), keys::<SobolRequest>());
    assert_eq!(flags::<MorrisRequest>(), keys::<MorrisRequest>());
}

#[test]
fn the_gait_flags_show_table_1_as_their_default() {
    let t = COWNOSE_TABLE1;
    let shown = [
        ("theta_max", t.theta_max_deg),
        ("nc", t.nc),
        ("ns", t.ns),
        ("delta", t.delta_deg),
    ];
    for cmd in [
        Flags::<LocalRequest>::command(),
        Flags::<SobolRequest>::command(),
        Flags::<MorrisRequest>::command(),
    ] {
        for (id, value) in shown {
            let arg = cmd.get_arguments().find(|a| a.get_id() == id).expect(id);
            let help = arg.get_help().expect("help").to_string();
            assert!(help.ends_with(&format!("[default: {value}]")), "{help}");
            assert!(!arg.is_required_set(), "--{id} is optional");
        }
    }
}

#[test]
fn a_sensitivity_gait_given_twice_is_refused_in_a_problem_and_by_the_flags() {
    let file = Path::new("p.toml");
    let twice = from_toml::<LocalRequest>("skeleton = 'a.csv'\ngait = 'g.json'\nnc = 0.3\n", file)
        .expect("reads");
    let e = twice.validate().expect_err("twice").to_string();
    assert!(e.contains("give the gait once"), "{e}");
    let dir = temp_dir("doors-sens-twice");
    let (code, _, err) = raygait(
        &[
            "sensitivity",
            "local",
            "--skeleton",
            "a.csv",
            "--gait",
            "g.json",
            "--nc",
            "0.3",
        ],
        Some(&dir),
    );
    assert_eq!(code, 2, "clap refuses it: {err}");
    assert!(err.contains("--gait"), "{err}");
}
