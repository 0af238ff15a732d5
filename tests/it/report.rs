//! The HTML reports (issue 26) as files: the contract flags, what a page
//! holds and what it must not (a reference to anything outside it), the
//! vendored three.js turned into a classic script with every export, the
//! problem kind, and the refusals. The pages in a real browser are
//! python/tests/test_report_browser.py.

use crate::common::{raygait, sandbox};
use raygait::plot::html::three_script;

const FIN: [&str; 4] = [
    "--skeleton",
    "data/skeletons/cownose.csv",
    "--regions",
    "data/regions/cownose.toml",
];
const TABLE1: [&str; 8] = [
    "--theta-max",
    "1.45",
    "--nc",
    "0.2",
    "--ns",
    "0.2",
    "--delta",
    "0.5",
];

/// What no self-contained page may hold: a tag that loads another file.
fn outside_references(html: &str) -> Vec<String> {
    let lower = html.to_lowercase();
    [
        "<script src",
        "<link",
        "<img",
        "<iframe",
        "@import",
        "url(http",
    ]
    .iter()
    .filter(|t| lower.contains(*t))
    .map(|t| t.to_string())
    .collect()
}

#[test]
fn report_writes_one_self_contained_page_with_the_verdict_and_a_canvas() {
    let dir = sandbox("report-page");
    let mut args = vec!["report"];
    args.extend(FIN);
    args.extend(TABLE1);
    args.extend(["--out", "out/r", "--json"]);
    let (code, stdout, stderr) = raygait(&args, Some(&dir));
    assert_eq!(code, 0, "{stderr}");
    let answer: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    assert!(stderr.contains("wrote out/r/report.html"), "{stderr}");
    let names: Vec<_> = std::fs::read_dir(dir.join("out/r"))
        .expect("out")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names, ["report.html"]);
    let html = std::fs::read_to_string(dir.join("out/r/report.html")).expect("page");
    assert_eq!(outside_references(&html), Vec::<String>::new());
    assert!(html.contains("<canvas id=\"fin3d\""));
    let line = answer["verdict_line"].as_str().expect("line");
    assert!(line.starts_with("FEASIBLE"), "{line}");
    assert!(html.contains(line), "the page states the verdict line");
    let p = answer["feasible_probability"].as_f64().expect("p");
    assert!(
        html.contains(&format!("{p:.4}")),
        "the page states the probability"
    );
    // The sections of the issue, in order.
    let at = |id: &str| {
        html.find(&format!("<section id=\"{id}\""))
            .unwrap_or(usize::MAX)
    };
    let order = ["fin", "verdict", "headroom", "strain", "provenance"].map(at);
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
    assert_eq!(at("fit"), usize::MAX, "no track, no fit section");
    assert_eq!(at("flow"), usize::MAX, "no flow, no flow section");
    // The remake command names the same inputs and folder.
    assert!(html.contains(
        "raygait report --skeleton data/skeletons/cownose.csv --regions data/regions/cownose.toml \
         --theta-max 1.45 --nc 0.2 --ns 0.2 --delta 0.5 --phase 0 --out out/r"
    ));
    let sum = raygait::io::fnv1a64(
        &std::fs::read(crate::common::shipped("data/skeletons/cownose.csv")).expect("csv"),
    );
    assert!(
        html.contains(&format!("{sum:016x}")),
        "the skeleton's checksum"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn three_script_defines_every_name_the_module_exports() {
    let module =
        std::fs::read_to_string(crate::common::shipped("assets/three/three.module.min.js"))
            .expect("three.js");
    let clause = &module[module.rfind("export{").expect("export clause")..];
    let exported = clause.matches(" as ").count();
    assert!(exported > 400, "{exported}");
    let script = three_script().expect("script");
    assert!(!script.contains("export{"));
    assert!(script.contains("WebGLRenderer:") && script.contains("PerspectiveCamera:"));
    let object = &script[script.rfind("Object.freeze({").expect("THREE")..];
    assert_eq!(object.matches(':').count(), exported);
    let version =
        std::fs::read_to_string(crate::common::shipped("assets/three/VERSION")).expect("VERSION");
    assert!(version.contains(raygait::plot::html::THREE_VERSION));
}

#[test]
fn report_problem_kind_writes_the_page_the_command_writes() {
    let dir = sandbox("report-problem");
    std::fs::write(
        dir.join("problems/report.toml"),
        "kind = \"report\"\nskeleton = \"../data/skeletons/cownose.csv\"\n\
         regions = \"../data/regions/cownose.toml\"\n\
         gait = { theta_max_deg = 1.45, nc = 0.2, ns = 0.2, delta_deg = 0.5 }\n\
         out = \"../out/problem\"\n",
    )
    .expect("problem");
    let (code, stdout, stderr) = raygait(&["run", "problems/report.toml", "--json"], Some(&dir));
    assert_eq!(code, 0, "{stderr}");
    let answer: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    let mut args = vec!["report"];
    args.extend(FIN);
    args.extend(TABLE1);
    args.extend(["--out", "out/cli", "--json"]);
    let (code, cli, stderr) = raygait(&args, Some(&dir));
    assert_eq!(code, 0, "{stderr}");
    let cli: serde_json::Value = serde_json::from_str(&cli).expect("json");
    for key in ["verdict_line", "feasible_probability", "headroom", "gait"] {
        assert_eq!(answer[key], cli[key], "{key}");
    }
    assert!(dir.join("out/problem/report.html").is_file());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn report_refuses_a_missing_folder_a_bad_confidence_and_a_gait_with_a_track() {
    let mut args = vec!["report"];
    args.extend(FIN);
    args.extend(TABLE1);
    let (code, _, stderr) = raygait(&args, None);
    assert_eq!(code, 2, "--out is required: {stderr}");
    args.extend(["--out", "out/r", "--confidence", "1.5"]);
    let (code, _, stderr) = raygait(&args, None);
    assert_eq!(code, 1);
    assert!(stderr.contains("1.5 is not in (0, 1)"), "{stderr}");
    let mut args = vec!["report"];
    args.extend(FIN);
    args.extend(TABLE1);
    args.extend(["--track", "data/tracks/cownose.csv", "--out", "out/r"]);
    let (code, _, stderr) = raygait(&args, None);
    assert_eq!(code, 2, "{stderr}");
    let mut args = vec!["report", "--skeleton", "data/skeletons/cownose.csv"];
    args.extend(TABLE1);
    args.extend(["--out", "out/r"]);
    let (code, _, stderr) = raygait(&args, None);
    assert_eq!(code, 2, "--regions is required: {stderr}");
}

#[test]
fn envelope_report_has_a_cell_per_grid_point_and_refuses_another_skeleton() {
    let dir = sandbox("envelope-report");
    let mut args = vec!["envelope"];
    args.extend(FIN);
    args.extend([
        "--x",
        "nc:0:1:3",
        "--y",
        "ns:0:0.5:2",
        "--delta-ratio",
        "0.3448",
        "--out",
        "out/env",
    ]);
    let (code, _, stderr) = raygait(&args, Some(&dir));
    assert_eq!(code, 0, "{stderr}");
    let (code, stdout, stderr) = raygait(
        &[
            "envelope",
            "report",
            "out/env/envelope.json",
            "--out",
            "out/page",
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("6 cells"), "{stdout}");
    let html = std::fs::read_to_string(dir.join("out/page/report.html")).expect("page");
    assert_eq!(outside_references(&html), Vec::<String>::new());
    for k in 0..6 {
        assert_eq!(
            html.matches(&format!("class=\"cell\" data-k=\"{k}\""))
                .count(),
            1,
            "cell {k}"
        );
    }
    assert!(html.contains("<canvas id=\"fin3d\""));
    let (code, _, stderr) = raygait(
        &[
            "envelope",
            "report",
            "out/env/envelope.json",
            "--skeleton",
            "data/skeletons/atlantic.csv",
            "--out",
            "out/other",
        ],
        Some(&dir),
    );
    assert_eq!(code, 1);
    assert!(
        stderr.contains("data/skeletons/atlantic.csv has checksum"),
        "{stderr}"
    );
    assert!(!dir.join("out/other").exists());
    let _ = std::fs::remove_dir_all(dir);
}
