//! The coverage kind (issue 16, section 1): its table against a recount
//! of its own replicate rows, one row remade by `track synth` and `fit`,
//! the same intervals on one thread and on two, and its refusals.

use crate::common::{raygait, shipped, temp_dir};
use raygait::studies::coverage::{covers, evaluate_coverage, CoverageProblem};
use raygait::studies::file::ProblemFile;
use raygait::studies::problem::{parse_problem, Problem};
use std::collections::BTreeMap;
use std::path::Path;

/// A small coverage problem over the shipped cownose skeleton and a
/// generated one; `extra` lines go before the tables.
fn problem_text(replicates: usize, methods: &str, extra: &str) -> String {
    format!(
        r#"kind = "coverage"
replicates = {replicates}
seed = 5
methods = [{methods}]
boot = 20
output_dir = "out"
{extra}

[gaits]
theta_max_deg = [0.8, 2.0]
nc = [0.1, 1.2]
ns = [-0.2, 0.4]
delta_deg = [-0.8, 0.8]

[[skeleton]]
name = "cownose"
file = "{}"

[[skeleton]]
name = "generated"
synth = {{ preset = "cownose", span = 220.0, radials = 24, segment_length = 9.0 }}
"#,
        shipped("data/skeletons/cownose.csv").display()
    )
}

/// The CSV `text` as rows of column name to value.
fn rows(text: &str) -> Vec<BTreeMap<String, String>> {
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().expect("header").split(',').collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), head.len(), "{l}");
            head.iter()
                .zip(cells)
                .map(|(h, c)| (h.to_string(), c.to_string()))
                .collect()
        })
        .collect()
}

fn num(row: &BTreeMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = `{}`", row[key]))
}

const PARAMS: [&str; 6] = [
    "theta_max_deg",
    "nc",
    "ns",
    "delta_deg",
    "phase",
    "period_s",
];

#[test]
fn coverage_table_is_a_recount_of_its_replicate_rows() {
    let dir = temp_dir("coverage-recount");
    let text = problem_text(3, r#""wald", "profile", "bootstrap""#, "");
    std::fs::write(dir.join("coverage.toml"), text).expect("problem");
    let p = dir.join("coverage.toml");
    let (code, stdout, stderr) = raygait(&["run", p.to_str().expect("path")], None);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("| wald | nc |"), "{stdout}");
    let read = |name: &str| std::fs::read_to_string(dir.join("out").join(name)).expect(name);
    let reps = rows(&read("replicates.csv"));
    assert_eq!(reps.len(), 2 * 3 * 3, "skeletons x replicates x methods");
    // Recount: (skeleton, method, parameter) -> (with an interval, covered).
    let mut count: BTreeMap<(String, String, String), (usize, usize, usize)> = BTreeMap::new();
    for r in &reps {
        for (j, param) in PARAMS.iter().enumerate() {
            let key = (
                r["skeleton"].clone(),
                r["method"].clone(),
                param.to_string(),
            );
            let e = count.entry(key).or_default();
            if r[&format!("{param}_lo")].is_empty() {
                e.2 += 1;
                continue;
            }
            let (lo, hi) = (
                num(r, &format!("{param}_lo")),
                num(r, &format!("{param}_hi")),
            );
            let truth = num(r, &format!("true_{param}"));
            // Independent of `covers`: the phase is periodic, so shift the
            // truth by whole cycles to the one nearest the interval's centre.
            let t = if j == 4 {
                truth + (0.5 * (lo + hi) - truth).round()
            } else {
                truth
            };
            let inside = lo <= t && t <= hi;
            assert_eq!(
                r[&format!("{param}_covered")],
                if inside { "1" } else { "0" },
                "{param} of {r:?}"
            );
            e.0 += 1;
            e.1 += usize::from(inside);
        }
    }
    let table = rows(&read("coverage.csv"));
    assert_eq!(
        table.len(),
        count.len(),
        "one row per skeleton, method, unknown"
    );
    for t in &table {
        let key = (
            t["skeleton"].clone(),
            t["method"].clone(),
            t["parameter"].clone(),
        );
        let (n, k, missing) = count[&key];
        assert_eq!(num(t, "with_interval") as usize, n, "{key:?}");
        assert_eq!(num(t, "covered") as usize, k, "{key:?}");
        assert_eq!(num(t, "without_interval") as usize, missing, "{key:?}");
        let c = k as f64 / n as f64;
        assert!((num(t, "coverage") - c).abs() < 1e-12, "{key:?}");
        assert!((num(t, "se") - (c * (1.0 - c) / n as f64).sqrt()).abs() < 1e-12);
    }
    let json: serde_json::Value =
        serde_json::from_str(&read("coverage.json")).expect("coverage.json");
    assert_eq!(json["replicate_fits"].as_array().expect("rows").len(), 6);
    assert_eq!(json["cost"].as_array().expect("cost").len(), 2 * 3);
}

#[test]
fn a_replicate_row_is_remade_by_track_synth_and_fit() {
    let dir = temp_dir("coverage-remake");
    std::fs::write(dir.join("coverage.toml"), problem_text(1, r#""wald""#, "")).expect("problem");
    let p = dir.join("coverage.toml");
    let (code, _, stderr) = raygait(&["run", p.to_str().expect("path")], None);
    assert_eq!(code, 0, "{stderr}");
    let reps = rows(&std::fs::read_to_string(dir.join("out/replicates.csv")).expect("rows"));
    let r = reps
        .iter()
        .find(|r| r["skeleton"] == "cownose")
        .expect("a cownose row");
    let track = dir.join("track.csv");
    let skel = shipped("data/skeletons/cownose.csv");
    let (code, _, stderr) = raygait(
        &[
            "track",
            "synth",
            "--skeleton",
            skel.to_str().expect("path"),
            "--theta-max",
            &r["true_theta_max_deg"],
            "--nc",
            &r["true_nc"],
            "--ns",
            &r["true_ns"],
            "--delta",
            &r["true_delta_deg"],
            "--phase",
            &r["true_phase"],
            "--period",
            "1",
            "--frames",
            "120",
            "--cycles",
            "3",
            "--noise",
            &r["noise"],
            "--seed",
            &r["track_seed"],
            "--out-file",
            track.to_str().expect("path"),
        ],
        None,
    );
    assert_eq!(code, 0, "{stderr}");
    let (code, out, stderr) = raygait(
        &[
            "fit",
            "--skeleton",
            skel.to_str().expect("path"),
            "--track",
            track.to_str().expect("path"),
            "--ci",
            "wald",
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("fit json");
    for param in PARAMS {
        let ci = v["ci95"][param].as_array().expect("an interval");
        let (lo, hi) = (
            num(r, &format!("{param}_lo")),
            num(r, &format!("{param}_hi")),
        );
        let width = hi - lo;
        // The file rounds z to 0.1 micrometre; the study fits the exact
        // track, so the two agree to a small fraction of the width.
        for (got, want) in [(ci[0].as_f64(), lo), (ci[1].as_f64(), hi)] {
            let got = got.expect("number");
            assert!(
                (got - want).abs() <= 1e-3 * width,
                "{param}: fit {got}, study {want} (width {width})"
            );
        }
    }
}

fn coverage_problem(text: &str) -> (ProblemFile, CoverageProblem) {
    let lp = parse_problem(text, Path::new("coverage.toml")).expect("parses");
    match lp.problem {
        Problem::Coverage(p) => (lp.file, *p),
        _ => panic!("not a coverage problem"),
    }
}

#[test]
fn coverage_counts_do_not_depend_on_the_thread_count() {
    let (file, p) = coverage_problem(&problem_text(2, r#""wald", "bootstrap""#, ""));
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| evaluate_coverage(&file, &p, &|_, _| {}))
            .expect("runs")
            .0
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.coverage, two.coverage, "every count and coverage");
    assert_eq!(one.replicate_fits.len(), two.replicate_fits.len());
    for (a, b) in one.replicate_fits.iter().zip(&two.replicate_fits) {
        assert_eq!(
            (a.truth, a.noise, a.track_seed, a.boot_seed),
            (b.truth, b.noise, b.track_seed, b.boot_seed)
        );
        for (fa, fb) in a.fits.iter().zip(&b.fits) {
            assert_eq!((fa.status, fa.covered), (fb.status, fb.covered));
            // faer's SVD sums in a thread-dependent order: the last bits.
            for (ca, cb) in fa.ci95.iter().zip(&fb.ci95) {
                let (ca, cb) = (ca.expect("interval"), cb.expect("interval"));
                for k in 0..2 {
                    assert!((ca[k] - cb[k]).abs() <= 1e-12 * (1.0 + ca[k].abs()));
                }
            }
        }
    }
    let mut other = p.clone();
    other.seed += 1;
    let (three, _) = evaluate_coverage(&file, &other, &|_, _| {}).expect("runs");
    assert_ne!(
        one.replicate_fits[0].truth, three.replicate_fits[0].truth,
        "another seed draws other gaits"
    );
}

#[test]
fn periodic_phase_intervals_cover_the_truth_up_to_whole_cycles() {
    assert!(covers([0.9, 1.1], 0.05, true), "0.05 + 1 lies in it");
    assert!(!covers([0.9, 1.1], 0.05, false));
    assert!(covers([-0.2, 0.1], 0.95, true), "0.95 - 1 lies in it");
    assert!(!covers([0.2, 0.4], 0.5, true));
    assert!(covers([0.2, 0.4], 0.4, false), "the ends belong to it");
}

#[test]
fn coverage_refuses_bad_problems_by_name() {
    let dir = temp_dir("coverage-refusals");
    let cases = [
        (
            problem_text(2, r#""wald""#, "").replace(
                "name = \"generated\"\n",
                &format!(
                    "name = \"generated\"\nfile = \"{}\"\n",
                    shipped("data/skeletons/cownose.csv").display()
                ),
            ),
            "exactly one of `file` and `synth`",
        ),
        (
            problem_text(2, r#""wald""#, "").replace("[0.8, 2.0]", "[10.0, 20.0]"),
            "max_curl_deg",
        ),
        (problem_text(0, r#""wald""#, ""), "replicates"),
        (
            problem_text(2, r#""wald""#, "noise = [0.04, 0.02]"),
            "noise",
        ),
        (problem_text(2, r#""walds""#, ""), "walds"),
        // Issue 29, item 7: what `fit` refuses, and studies whose every
        // fit fails, are refused rather than run to an empty table.
        (
            problem_text(2, r#""bootstrap""#, "").replace("boot = 20", "boot = 19"),
            "`boot` = 19",
        ),
        (
            problem_text(2, r#""wald""#, "noise = [0.0, 1e308]"),
            "`noise` = [0.0, 1e308]",
        ),
        (
            problem_text(2, r#""wald""#, "frames = 2"),
            "every wald fit on [[skeleton]] `cownose` failed",
        ),
        (
            problem_text(2, r#""wald""#, "cycles = 1.2"),
            "every wald fit on [[skeleton]] `cownose` failed",
        ),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{i}.toml"));
        std::fs::write(&p, text).expect("problem");
        let (code, _, stderr) = raygait(&["run", p.to_str().expect("path")], None);
        assert_ne!(code, 0, "case {i} ran");
        assert!(stderr.contains(want), "case {i}: {stderr}");
        assert!(
            stderr.contains(&format!("bad{i}.toml")),
            "case {i}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "case {i}: {stderr}");
    }
}

#[test]
fn shipped_coverage_problems_load_with_the_documented_skeletons() {
    let default_seed = raygait::analysis::fit::FitSettings::default().seed;
    for (name, replicates, methods, boot_seed) in [
        ("coverage", 1000, 2, None),
        ("coverage_bootstrap", 300, 3, None),
        (
            "coverage_bootstrap_default_seed",
            300,
            1,
            Some(default_seed),
        ),
    ] {
        let path = shipped(&format!("problems/paper/{name}.toml"));
        let lp = raygait::studies::problem::load_problem(&path).expect("loads");
        let Problem::Coverage(p) = lp.problem else {
            panic!("{name}: not a coverage problem")
        };
        assert_eq!(
            (p.replicates, p.methods.len(), p.boot_seed, p.seed),
            (replicates, methods, boot_seed, 2016),
            "{name}"
        );
        let names: Vec<&str> = p.skeletons.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["cownose", "atlantic", "generated"]);
        for s in &p.skeletons[..2] {
            let f = lp.file.resolve(s.file.as_ref().expect("a joint table"));
            assert!(f.is_file(), "{}", f.display());
        }
        // docs/uncertainty.md quotes R = 24, S = 22 for the generated one.
        let spec = p.skeletons[2].synth.as_ref().expect("generated");
        let skel = raygait::synth::skeleton::generate(&spec.params()).expect("generates");
        assert_eq!((skel.radials(), skel.max_segments()), (24, 22));
    }
}

/// `boot_seed` fixes every fit's `--seed`, as a user's fits have it, and
/// leaves the truths and tracks as they were drawn.
#[test]
fn a_fixed_boot_seed_runs_every_fit_at_that_seed_on_the_same_truths() {
    let (file, drawn) = coverage_problem(&problem_text(2, r#""bootstrap""#, ""));
    let (file1, fixed) = coverage_problem(&problem_text(2, r#""bootstrap""#, "boot_seed = 1"));
    let a = evaluate_coverage(&file, &drawn, &|_, _| {})
        .expect("runs")
        .0;
    let b = evaluate_coverage(&file1, &fixed, &|_, _| {})
        .expect("runs")
        .0;
    assert_eq!(b.boot_seed, Some(1));
    for (x, y) in a.replicate_fits.iter().zip(&b.replicate_fits) {
        assert_eq!(
            (x.truth, x.noise, x.track_seed),
            (y.truth, y.noise, y.track_seed)
        );
        assert_ne!(x.boot_seed, 1);
        assert_eq!(y.boot_seed, 1);
    }
    assert!(b.markdown(&fixed.methods).contains("every fit at --seed 1"));
}

/// docs/uncertainty.md's table of the bootstrap at the default seed is a
/// recount of the shipped rows of that study (its `replicates.csv`), and
/// the study remakes the first replicate of each skeleton: same truth,
/// seeds and intervals.
#[test]
fn default_seed_bootstrap_table_is_the_shipped_replicates_and_remade_by_the_study() {
    let shipped_rows = rows(
        &std::fs::read_to_string(shipped(
            "docs/figures/coverage/bootstrap_default_seed_replicates.csv",
        ))
        .expect("rows"),
    );
    assert_eq!(shipped_rows.len(), 900);
    let doc = std::fs::read_to_string(shipped("docs/uncertainty.md")).expect("doc");
    let at = doc
        .find("**The bootstrap at the default seed**")
        .expect("section");
    let table: Vec<&str> = doc[at..]
        .lines()
        .skip_while(|l| !l.starts_with("| method |"))
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert_eq!(
        table[0],
        "| method | parameter | cownose | atlantic | generated |"
    );
    assert_eq!(table.len(), 2 + PARAMS.len());
    for (line, param) in table[2..].iter().zip(PARAMS) {
        let mut want = format!("| bootstrap | {param} |");
        for skel in ["cownose", "atlantic", "generated"] {
            let mine: Vec<_> = shipped_rows
                .iter()
                .filter(|r| r["skeleton"] == skel)
                .collect();
            assert!(mine
                .iter()
                .all(|r| r["boot_seed"] == "1" && r["method"] == "bootstrap"));
            let n = mine.len() as f64;
            let k = mine
                .iter()
                .filter(|r| r[&format!("{param}_covered")] == "1")
                .count() as f64;
            let c = k / n;
            want += &format!(
                " {:.1} +- {:.1} |",
                100.0 * c,
                100.0 * (c * (1.0 - c) / n).sqrt()
            );
        }
        assert_eq!(*line, want);
    }
    let dir = temp_dir("coverage-default-seed");
    for d in ["data", "problems"] {
        crate::common::copy_tree(&shipped(d), &dir.join(d));
    }
    let path = dir.join("problems/paper/coverage_bootstrap_default_seed.toml");
    let text = std::fs::read_to_string(&path).expect("problem");
    std::fs::write(
        &path,
        text.replace("replicates = 300\n", "replicates = 1\n"),
    )
    .expect("problem");
    let (code, _, stderr) = raygait(
        &["run", "problems/paper/coverage_bootstrap_default_seed.toml"],
        Some(&dir),
    );
    assert_eq!(code, 0, "{stderr}");
    let again = rows(
        &std::fs::read_to_string(dir.join("out/coverage_bootstrap_default_seed/replicates.csv"))
            .expect("rows"),
    );
    assert_eq!(again.len(), 3);
    for r in &again {
        let old = shipped_rows
            .iter()
            .find(|o| o["skeleton"] == r["skeleton"] && o["replicate"] == "0")
            .expect("replicate 0");
        for (key, value) in r {
            if key == "ms" {
                continue;
            }
            match (value.parse::<f64>(), old[key].parse::<f64>()) {
                // faer's sums depend on the thread count: the last bits.
                (Ok(a), Ok(b))
                    if key.ends_with("_lo")
                        || key.ends_with("_hi")
                        || PARAMS.contains(&key.as_str()) =>
                {
                    assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{key}: {a} {b}")
                }
                _ => assert_eq!(value, &old[key], "{key}"),
            }
        }
    }
}
