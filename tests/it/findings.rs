//! The findings check: its criteria on a hand-computed case, its refusals,
//! and the shipped `problems/paper/findings.toml` against the data shipped.

use crate::common::{raygait, shipped, temp_dir};
use raygait::studies::findings::{Condition, Op};
use std::collections::BTreeSet;
use std::path::Path;

/// Two parallel radials of one 100 mm segment each, 10 mm apart, and one
/// region over the whole fin: under Nc = Ns = 0 both move as one sheet.
fn hand_made(dir: &Path) {
    std::fs::write(
        dir.join("sheet.csv"),
        "radial,joint,x,y,z\n1,0,0,0,0\n1,1,100,0,0\n2,0,0,10,0\n2,1,100,10,0\n",
    )
    .expect("skeleton");
    std::fs::write(
        dir.join("sheet.toml"),
        "[[region]]\nname = \"all\"\npolygon = [[0, 0], [1, 0], [1, 1], [0, 1]]\nmean = 0.1\nsd = 0.01\nn = 4\n",
    )
    .expect("regions");
}

/// theta = 10 deg sin(-omega t) + 5 deg on one segment: the margin z is
/// 100 sin(theta), between 100 sin(15 deg) and -100 sin(5 deg), and 100
/// samples per cycle hit both extremes exactly (k = 75 and 25).
const DOWN_OVER_UP: f64 = 0.336_743_931_317_476_8;

fn hand_problem(findings: &str) -> String {
    format!(
        r#"kind = "findings"
steps = 100
output_dir = "out"

[[specimen]]
name = "sheet"
skeleton = "sheet.csv"
regions = "sheet.toml"
gait = {{ theta_max_deg = 10.0, nc = 0.0, ns = 0.0, delta_deg = 5.0 }}

{findings}"#
    )
}

#[test]
fn criteria_hold_and_fail_on_a_hand_computed_flap() {
    let expected = 5f64.to_radians().sin() / 15f64.to_radians().sin();
    assert!((expected - DOWN_OVER_UP).abs() < 1e-15);
    let dir = temp_dir("findings-hand");
    hand_made(&dir);
    let text = hand_problem(
        r#"[[finding]]
id = "ratio_as_computed"
paper = "down/up = sin 5 deg / sin 15 deg"
measure = { of = "up_down", specimen = "sheet" }
criterion = [
  { quantity = "down_over_up", op = "at_least", value = 0.3367438 },
  { quantity = "down_over_up", op = "at_most", value = 0.3367440 },
]

[[finding]]
id = "ratio_too_high"
paper = "a bound the flap does not reach"
measure = { of = "up_down", specimen = "sheet" }
criterion = [{ quantity = "down_over_up", op = "at_least", value = 0.34 }]

[[finding]]
id = "sheet_unstrained"
paper = "a rigid sheet strains nowhere"
measure = { of = "swap", skeleton = "sheet", inputs = "sheet" }
criterion = [{ quantity = "max_share_of_limit", op = "at_most", value = 1e-12 }]

[[finding]]
id = "sheet_strained"
paper = "a bound a rigid sheet cannot reach"
measure = { of = "swap", skeleton = "sheet", inputs = "sheet" }
criterion = [{ quantity = "peak_strain", op = "at_least", value = 1e-9 }]
"#,
    );
    let problem = dir.join("hand.toml");
    std::fs::write(&problem, text).expect("problem");
    let (code, stdout, stderr) = raygait(&["run", problem.to_str().expect("path"), "--json"], None);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    let f = v["findings"].as_array().expect("findings");
    assert_eq!(f.len(), 4);
    for one in f {
        for key in ["id", "holds", "measured", "paper", "criterion"] {
            assert!(!one[key].is_null(), "{key} missing in {one}");
        }
    }
    let holds: Vec<bool> = f
        .iter()
        .map(|x| x["holds"].as_bool().expect("bool"))
        .collect();
    assert_eq!(holds, [true, false, true, false]);
    let ratio = f[0]["measured"]["down_over_up"].as_f64().expect("ratio");
    assert!((ratio - DOWN_OVER_UP).abs() < 1e-12, "{ratio}");
    let up = f[0]["measured"]["up_mm"].as_f64().expect("up");
    assert!((up - 100.0 * 15f64.to_radians().sin()).abs() < 1e-9, "{up}");
    assert!(
        f[2]["measured"]["peak_strain"]
            .as_f64()
            .expect("strain")
            .abs()
            < 1e-12
    );
    assert!(dir.join("out/findings.json").is_file() && dir.join("out/findings.md").is_file());
}

#[test]
fn a_criterion_on_a_quantity_not_measured_is_refused_naming_the_finding() {
    let dir = temp_dir("findings-unknown");
    hand_made(&dir);
    let text = hand_problem(
        r#"[[finding]]
id = "wrong_quantity"
paper = "-"
measure = { of = "up_down", specimen = "sheet" }
criterion = [{ quantity = "exceed_area_fraction", op = "at_most", value = 0.1 }]
"#,
    );
    let problem = dir.join("unknown.toml");
    std::fs::write(&problem, text).expect("problem");
    let (code, _, stderr) = raygait(&["run", problem.to_str().expect("path")], None);
    assert_eq!(code, 1, "{stderr}");
    for part in [
        "unknown.toml",
        "wrong_quantity",
        "exceed_area_fraction",
        "down_over_up",
    ] {
        assert!(stderr.contains(part), "{part} not in: {stderr}");
    }
}

#[test]
fn a_criterion_value_that_is_not_finite_and_a_repeated_id_are_refused() {
    let dir = temp_dir("findings-hostile");
    hand_made(&dir);
    let finding = |id: &str, value: &str| {
        format!(
            "[[finding]]\nid = \"{id}\"\npaper = \"-\"\nmeasure = {{ of = \"up_down\", specimen = \"sheet\" }}\ncriterion = [{{ quantity = \"down_over_up\", op = \"at_most\", value = {value} }}]\n\n"
        )
    };
    let cases = [
        (
            finding("a", "nan"),
            "criterion on `down_over_up` has value NaN",
        ),
        (finding("a", "-inf"), "has value -inf"),
        (
            finding("a", "1") + &finding("a", "2"),
            "finding id `a` is given twice",
        ),
    ];
    for (i, (findings, want)) in cases.iter().enumerate() {
        let problem = dir.join(format!("bad{i}.toml"));
        std::fs::write(&problem, hand_problem(findings)).expect("problem");
        let (code, stdout, stderr) = raygait(&["run", problem.to_str().expect("path")], None);
        assert_eq!(code, 1, "case {i}: {stdout}{stderr}");
        assert!(
            stderr.contains(want) && stderr.contains(&format!("bad{i}.toml")),
            "case {i}: {stderr}"
        );
    }
    // The same finding once, with a finite value, runs.
    let problem = dir.join("good.toml");
    std::fs::write(&problem, hand_problem(&finding("a", "1"))).expect("problem");
    let (code, _, stderr) = raygait(&["run", problem.to_str().expect("path")], None);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn run_json_is_refused_for_a_kind_without_a_json_report() {
    let (code, stdout, stderr) = raygait(&["run", "problems/paper/swap.toml", "--json"], None);
    assert_eq!(code, 1, "{stdout}");
    assert!(stderr.contains("kind = \"findings\""), "{stderr}");
}

#[test]
fn a_condition_never_holds_on_a_value_that_is_not_finite() {
    let c = |op| Condition {
        quantity: "q".into(),
        op,
        value: 1.0,
        why: String::new(),
    };
    for op in [Op::AtLeast, Op::AtMost] {
        assert!(c(op).holds(1.0), "{op:?} at the bound");
        assert!(!c(op).holds(f64::NAN), "{op:?} on NaN");
    }
    assert!(!c(Op::AtLeast).holds(f64::NEG_INFINITY) && !c(Op::AtMost).holds(f64::INFINITY));
    assert!(c(Op::AtLeast).holds(2.0) && !c(Op::AtMost).holds(2.0));
}

/// The shipped findings file run with its skeletons renamed by `prefix`
/// (`""`: the reconstructed specimens; `"legacy_"`: the first wave); the
/// findings of its `--json` report.
fn shipped_findings(prefix: &str) -> Vec<serde_json::Value> {
    let dir = temp_dir(&format!("findings-shipped-{prefix}"));
    let text = std::fs::read_to_string(shipped("problems/paper/findings.toml")).expect("problem");
    let text = text
        .replace("skeletons/", &format!("skeletons/{prefix}"))
        .replace("../../data/", &format!("{}/", shipped("data").display()))
        .replace("../../out/findings", &dir.join("out").display().to_string());
    let problem = dir.join("findings.toml");
    std::fs::write(&problem, text).expect("problem");
    let (code, stdout, stderr) = raygait(&["run", problem.to_str().expect("path"), "--json"], None);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    let f = v["findings"].as_array().expect("findings").clone();
    assert_eq!(f.len(), 12);
    f
}

fn failing(f: &[serde_json::Value]) -> BTreeSet<&str> {
    f.iter()
        .filter(|x| x["holds"] == false)
        .map(|x| x["id"].as_str().expect("id"))
        .collect()
}

/// On the reconstructed specimens (`problems/paper/reconstruct.toml`)
/// every finding holds but figure 11's three: `transplant_part2` holds in
/// none of the 1024 sampled anatomies, and the transplant moves 0.68 of
/// the cownose, above the two-sided ratio's 0.35-0.65 (docs/replication.md);
/// on the first-wave specimens four failed.
#[test]
fn every_shipped_finding_holds_on_the_reconstructed_specimens_but_figure_11() {
    let f = shipped_findings("");
    assert_eq!(
        failing(&f),
        BTreeSet::from([
            "transplant_amplitude",
            "transplant_instant",
            "transplant_part2"
        ]),
        "{f:?}"
    );
    for id in ["transplant_amplitude", "transplant_instant"] {
        let x = f.iter().find(|x| x["id"] == id).expect(id);
        let r = x["measured"]["transplant_over_target"]
            .as_f64()
            .expect("ratio");
        assert!(r > 0.65 && r < 0.75, "{id}: {r}");
    }
    let legacy = shipped_findings("legacy_");
    assert_eq!(
        failing(&legacy),
        BTreeSet::from([
            "atlantic_own_inputs",
            "transplant_amplitude",
            "transplant_instant",
            "transplant_part2",
        ])
    );
    let by_id = |id: &str| f.iter().find(|x| x["id"] == id).expect(id);
    let target = by_id("transplant_amplitude")["measured"]["target_mm"]
        .as_f64()
        .expect("mm");
    // In a sandbox: the study's outputs (`../../out/transplant`) land there.
    let (code, stdout, stderr) = raygait(&["run", "problems/paper/transplant.toml"], None);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains(&format!("max z {target:6.2} mm")),
        "the transplant study's target {target:.2} mm not in: {stdout}"
    );
}

/// Both transplant readings of the shipped findings file judge the ratio
/// two-sided, the paper's 15/30 within 0.15: a transplant that barely
/// moves fails as one that moves like the target does.
#[test]
fn the_transplant_ratio_is_two_sided_about_one_half() {
    let path = shipped("problems/paper/findings.toml");
    let text = std::fs::read_to_string(&path).expect("findings");
    let lp = raygait::studies::problem::parse_problem(&text, &path).expect("parses");
    let raygait::studies::problem::Problem::Findings(p) = lp.problem else {
        panic!("not a findings problem");
    };
    for id in ["transplant_amplitude", "transplant_instant"] {
        let f = p.findings.iter().find(|f| f.id == id).expect(id);
        let ratio: Vec<&Condition> = f
            .criterion
            .iter()
            .filter(|c| c.quantity == "transplant_over_target")
            .collect();
        let holds = |r: f64| ratio.iter().all(|c| c.holds(r));
        for (r, want) in [
            (0.0, false),
            (0.34, false),
            (0.35, true),
            (0.5, true),
            (0.65, true),
            (0.66, false),
            (0.7, false),
            (1.0, false),
        ] {
            assert_eq!(holds(r), want, "{id} at {r}");
        }
    }
}
