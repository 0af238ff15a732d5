//! The doors agree for the envelope, its query and the Pareto front: the
//! command line's `--json`, `raygait run` of a problem file with the same
//! inputs and the library's request give the same object, on a skeleton
//! that is not shipped; the clap defaults are the requests' own; a problem
//! file written with the envelope's old keys reads as the new ones.

use crate::common::{raygait, shipped};
use crate::doors::{flags_and_keys, json, three_doors, unshipped, Flags};
use clap::Parser;
use raygait::model::units::Quantity;
use raygait::request::envelope::query::EnvelopeQueryRequest;
use raygait::request::envelope::EnvelopeRequest;
use raygait::request::pareto::ParetoRequest;
use raygait::request::{from_toml, GridAxis};
use std::path::Path;

/// The file the CLI door wrote, as JSON.
fn written(path: &Path) -> serde_json::Value {
    json(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

#[test]
fn envelope_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-envelope");
    let regions = shipped("data/regions/cownose.toml");
    let (s, r) = (skel.to_str().unwrap(), regions.to_str().unwrap());
    let cli = [
        "envelope",
        "--skeleton",
        s,
        "--regions",
        r,
        "--x",
        "nc:0:1:3",
        "--y",
        "ns:0:0.5:2",
        "--fix",
        "delta=0.3",
        "--level",
        "0.5",
        "--steps",
        "32",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\nregions = '{r}'\nx = 'nc:0:1:3'\ny = {{ param = 'ns', from = 0, to = 0.5, n = 2 }}\nlevel = 0.5\nsteps = 32\n[fix]\ndelta = 0.3\n"
    );
    let answer = three_doors::<EnvelopeRequest>(&dir, &cli, &body);
    assert_eq!(
        answer["cells"].as_array().map(Vec::len),
        Some(6),
        "{answer}"
    );
    assert_eq!(answer["config"]["fixed"]["delta"], 0.3);
    assert_eq!(answer["config"]["level"], 0.5);
    // `--json` prints what the envelope file holds.
    assert_eq!(answer, written(&dir.join("out/envelope/envelope.json")));
    assert_eq!(answer, written(&dir.join("report/envelope.json")));
}

#[test]
fn an_envelope_of_a_gait_and_a_hydro_objective_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-envelope-gait");
    let regions = shipped("data/regions/cownose.toml");
    let gait = dir.join("gait.json");
    std::fs::write(
        &gait,
        r#"{"theta_max_deg": 1.2, "nc": 0.4, "ns": 0.2, "delta_deg": 0.3, "phase": 0.25}"#,
    )
    .expect("gait");
    let (s, r, g) = (
        skel.to_str().unwrap(),
        regions.to_str().unwrap(),
        gait.to_str().unwrap(),
    );
    let cli = [
        "envelope",
        "--skeleton",
        s,
        "--regions",
        r,
        "--x",
        "nc:0:1:2",
        "--y",
        "delta:0:1:2",
        "--gait",
        g,
        "--objective",
        "thrust",
        "--speed",
        "0.6",
        "--frequency",
        "1.3",
        "--steps",
        "32",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\nregions = '{r}'\nx = 'nc:0:1:2'\ny = 'delta:0:1:2'\ngait = '{g}'\nobjective = 'thrust'\nspeed = 0.6\nfrequency = 1.3\nsteps = 32\n"
    );
    let answer = three_doors::<EnvelopeRequest>(&dir, &cli, &body);
    let c = &answer["config"];
    // The gait's input that is not an axis and its phase are kept; delta
    // is an axis, so no ratio ties it; its theta_max is the contour.
    assert_eq!(c["fixed"]["ns"], 0.2, "{c}");
    assert_eq!(c["fixed"]["phase"], 0.25, "{c}");
    assert!(c["delta_ratio"].is_null(), "{c}");
    assert_eq!(c["contour_theta_max_deg"], 1.2);
    assert_eq!(c["objective"], "thrust");
    assert!(
        answer["cells"]
            .as_array()
            .expect("cells")
            .iter()
            .any(|cell| cell["best_value"].is_number()),
        "{answer}"
    );
}

#[test]
fn envelope_query_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-envelope-query");
    let regions = shipped("data/regions/cownose.toml");
    let out = dir.join("swept");
    let (code, _, err) = raygait(
        &[
            "envelope",
            "--skeleton",
            skel.to_str().unwrap(),
            "--regions",
            regions.to_str().unwrap(),
            "--x",
            "nc:0:1:3",
            "--y",
            "ns:0:1:3",
            "--fix",
            "delta=0.5",
            "--steps",
            "32",
            "--out",
            out.to_str().unwrap(),
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{err}");
    let file = out.join("envelope.json");
    let f = file.to_str().unwrap();
    let point = three_doors::<EnvelopeQueryRequest>(
        &dir,
        &[
            "envelope",
            "query",
            f,
            "--nc",
            "0.6",
            "--ns",
            "0.2",
            "--theta-max",
            "1",
            "--json",
        ],
        &format!("envelope = '{f}'\nnc = 0.6\nns = 0.2\ntheta_max = 1\n"),
    );
    assert_eq!(point["nc"], 0.6);
    assert!(point["feasible"].is_boolean(), "{point}");
    let region = three_doors::<EnvelopeQueryRequest>(
        &dir,
        &["envelope", "query", f, "--amplitude", "20", "--json"],
        &format!("envelope = '{f}'\namplitude = 20\n"),
    );
    assert_eq!(region["required"], 20.0);
    assert_eq!(region["total_cells"], 9);
}

#[test]
fn pareto_answers_alike_through_every_door() {
    let (dir, skel) = unshipped("doors-pareto");
    let regions = shipped("data/regions/cownose.toml");
    let (s, r) = (skel.to_str().unwrap(), regions.to_str().unwrap());
    let cli = [
        "hydro",
        "pareto",
        "--skeleton",
        s,
        "--regions",
        r,
        "--speed",
        "0.6",
        "--frequency",
        "1.3",
        "--fix",
        "delta=0",
        "--bounds",
        "nc=0:1",
        "--points",
        "3",
        "--steps",
        "32",
        "--json",
    ];
    let body = format!(
        "skeleton = '{s}'\nregions = '{r}'\nspeed = 0.6\nfrequency = 1.3\npoints = 3\nsteps = 32\n[fix]\ndelta = 0\n[bounds]\nnc = [0, 1]\n"
    );
    let answer = three_doors::<ParetoRequest>(&dir, &cli, &body);
    assert_eq!(answer["solves"], 3, "{answer}");
    // The skeleton is no shipped species': no Table 1 gait is marked.
    assert!(answer["table1"].is_null(), "{answer}");
    assert_eq!(answer, written(&dir.join("out/pareto/pareto.json")));
}

#[test]
fn clap_defaults_are_the_envelope_and_pareto_request_defaults() {
    let env = Flags::<EnvelopeRequest>::parse_from(["t", "--skeleton", "a.csv"]);
    let mut expected = EnvelopeRequest::default();
    expected.fin.skeleton = Some("a.csv".into());
    assert_eq!(env.request, expected);
    let query = Flags::<EnvelopeQueryRequest>::parse_from(["t", "e.json"]);
    let mut expected = EnvelopeQueryRequest::default();
    expected.envelope = Some("e.json".into());
    assert_eq!(query.request, expected);
    let pareto = Flags::<ParetoRequest>::parse_from(["t", "--skeleton", "a.csv"]);
    let mut expected = ParetoRequest::default();
    expected.fin.skeleton = Some("a.csv".into());
    assert_eq!(pareto.request, expected);
}

#[test]
fn envelope_and_pareto_keys_are_the_long_flags_in_snake_case() {
    // The problem-file-only key: the flow as one `[flow]` table.
    let (flags, mut keys) = flags_and_keys::<EnvelopeRequest>();
    keys.retain(|k| k != "flow");
    assert_eq!(flags, keys);
    // The envelope file is the query's one positional argument.
    let (flags, mut keys) = flags_and_keys::<EnvelopeQueryRequest>();
    keys.retain(|k| k != "envelope");
    assert_eq!(flags, keys);
    let (flags, keys) = flags_and_keys::<ParetoRequest>();
    assert_eq!(flags, keys);
}

#[test]
fn an_envelope_problem_with_the_old_keys_reads_as_the_new_ones() {
    let file = Path::new("p.toml");
    let old = "kind = 'envelope'\nskeleton = 's.csv'\nregions = 'r.toml'\noutput_dir = 'o'\ncontour_theta_max_deg = 1.2\nscan_step_deg = 0.5\ntheta_tol_deg = 0.001\n[flow]\nspeed = 0.6\nfrequency = 1.3\ndensity = 1000.0\n";
    let new = "kind = 'envelope'\nskeleton = 's.csv'\nregions = 'r.toml'\nout = 'o'\ncontour_theta_max = 1.2\nscan_step = 0.5\ntheta_tol = 0.001\n[flow]\nspeed = 0.6\nfrequency = 1.3\ndensity = 1000.0\n";
    let (old, new): (EnvelopeRequest, EnvelopeRequest) = (
        from_toml(old, file).unwrap_or_else(|e| panic!("{e}")),
        from_toml(new, file).unwrap_or_else(|e| panic!("{e}")),
    );
    assert_eq!(old, new);
    assert_eq!(old.report.out.as_deref(), Some(Path::new("o")));
    assert_eq!(old.scan_step, 0.5);
    assert!(old.flow_table.is_some());
}

#[test]
fn an_axis_reads_alike_as_text_and_as_a_table_and_a_bad_one_is_refused_with_its_reason() {
    let file = Path::new("p.toml");
    let text: EnvelopeRequest = from_toml("x = 'delta:-2:2:5'\n", file).expect("text");
    let table: EnvelopeRequest =
        from_toml("x = { param = 'delta', from = -2, to = 2, n = 5 }\n", file).expect("table");
    assert_eq!(text.x, table.x);
    assert!(matches!(text.x, GridAxis::Given(a) if a.n == 5 && a.lo() == Quantity::Deg(-2.0)));
    let bad: EnvelopeRequest = from_toml("x = 'nc:2:0:5'\n", file).expect("kept");
    let e = bad.x.axis("x").expect_err("from > to").to_string();
    assert!(e.contains("FROM must be less than TO"), "{e}");
}

#[test]
fn the_envelope_reads_the_gait_space_piece_and_refuses_what_does_not_apply_to_it() {
    use raygait::request::Request;
    let flags = Flags::<EnvelopeRequest>::parse_from([
        "t",
        "--skeleton",
        "a.csv",
        "--regions",
        "r.toml",
        "--fix",
        "delta=0.5,phase=0.25",
        "--bounds",
        "theta_max=0:5",
        "--delta-ratio",
        "-0.2",
    ]);
    let file = Path::new("p.toml");
    let keys: EnvelopeRequest = from_toml(
        "skeleton = 'a.csv'\nregions = 'r.toml'\ndelta_ratio = -0.2\n[fix]\ndelta = 0.5\nphase = 0.25\n[bounds]\ntheta_max = [0, 5]\n",
        file,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(flags.request, keys);
    let fixed: Vec<(&str, f64)> = keys
        .space
        .fix
        .iter()
        .map(|a| (a.name.as_str(), a.value))
        .collect();
    assert_eq!(fixed, [("delta", 0.5), ("phase", 0.25)]);
    assert_eq!(keys.space.bounds[0].range, [0.0, 5.0]);
    assert_eq!(keys.space.delta_ratio, Some(-0.2));
    // An envelope's free inputs are its axes: `free` is refused, by name.
    let freed: EnvelopeRequest = from_toml(
        "skeleton = 'a.csv'\nregions = 'r.toml'\nfree = ['delta']\n",
        file,
    )
    .expect("read");
    let e = freed
        .validate()
        .expect_err("free in an envelope")
        .to_string();
    assert!(e.contains("`free`") && e.contains("axes"), "{e}");
}
