//! `raygait design` (issue 30): the design against a brute-force grid made
//! outside it by `skeleton synth` and `maxamp`, its gait on the written
//! skeleton, its doors, its robustness and its refusals.

use crate::common::{raygait, shipped, temp_dir};
use std::path::Path;

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn text(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// The maxamp objective of the `skeleton synth` skeleton at `flags`, by
/// the two commands, as a user would run them: theta_max bounded where the
/// margin of the skeleton's S segments curls 90 deg at the up:down ratio,
/// S theta_max (1 + 0.3448) = 90 deg, as `design` bounds it.
fn synth_maxamp(dir: &Path, flags: &[String]) -> f64 {
    let csv = dir.join("grid.csv");
    let mut synth = vec![
        "skeleton",
        "synth",
        "--preset",
        "cownose",
        "--out-file",
        text(&csv),
        "--json",
    ];
    synth.extend(flags.iter().map(String::as_str));
    let (code, out, err) = raygait(&synth, Some(dir));
    assert_eq!(code, 0, "{err}");
    let s = json(&out)["max_segments"].as_f64().expect("S");
    let bound = format!("theta_max=0:{}", 90.0 / (s * (1.0 + 0.3448)));
    let regions = shipped("data/regions/cownose.toml");
    let (code, out, err) = raygait(
        &[
            "maxamp",
            "--skeleton",
            text(&csv),
            "--regions",
            text(&regions),
            "--fix",
            "nc=0.2,ns=0.2",
            "--delta-ratio",
            "0.3448",
            "--bounds",
            &bound,
            "--json",
        ],
        Some(dir),
    );
    assert_eq!(code, 0, "{err}");
    json(&out)["objective_value"].as_f64().expect("a value")
}

/// The contract's design (draws 0: the robustness is tested apart).
fn contract_design(dir: &Path, out: &Path) -> serde_json::Value {
    let regions = shipped("data/regions/cownose.toml");
    let (code, stdout, err) = raygait(
        &[
            "design",
            "--preset",
            "cownose",
            "--regions",
            text(&regions),
            "--fix",
            "nc=0.2,ns=0.2",
            "--delta-ratio",
            "0.3448",
            "--vary",
            "irjp_alpha=-30:30,segment_length=8:18",
            "--objective",
            "amplitude",
            "--draws",
            "0",
            "--out",
            text(out),
            "--json",
        ],
        Some(dir),
    );
    assert_eq!(code, 0, "{err}");
    json(&stdout)
}

#[test]
fn design_is_within_one_percent_of_a_15_by_15_brute_force_grid() {
    let dir = temp_dir("design-grid");
    let d = contract_design(&dir, &dir.join("out"));
    let n = 15;
    let at = |i: usize, lo: f64, hi: f64| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let mut grid = vec![vec![0.0; n]; n];
    for (i, row) in grid.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let flags = [
                format!("--irjp-alpha={}", at(i, -30.0, 30.0)),
                format!("--segment-length={}", at(j, 8.0, 18.0)),
            ];
            *v = synth_maxamp(&dir, &flags);
        }
    }
    let (bi, bj, best) = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| (i, j, grid[i][j]))
        .fold(
            (0, 0, f64::NEG_INFINITY),
            |a, b| if b.2 > a.2 { b } else { a },
        );
    // What a point between grid nodes can add: the largest step from the
    // best node to a neighbour.
    let step = [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)]
        .iter()
        .filter_map(|&(di, dj)| {
            let (i, j) = (bi as i64 + di, bj as i64 + dj);
            ((0..n as i64).contains(&i) && (0..n as i64).contains(&j))
                .then(|| (grid[i as usize][j as usize] - best).abs())
        })
        .fold(0.0, f64::max);
    let value = d["objective_value"].as_f64().expect("value");
    assert!(
        value >= 0.99 * best,
        "design {value} < 99% of the grid's best {best}"
    );
    assert!(
        value <= best + step,
        "design {value} above the grid's best {best} by more than its resolution {step}"
    );
    // The design's value is what the two commands give at its variables.
    let v = &d["variables"];
    let flags = [
        format!("--irjp-alpha={}", v["irjp_alpha"].as_f64().unwrap()),
        format!("--segment-length={}", v["segment_length"].as_f64().unwrap()),
    ];
    let again = synth_maxamp(&dir, &flags);
    assert!((again - value).abs() <= 1e-9 * value, "{again} != {value}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_design_gait_is_feasible_on_the_written_skeleton_and_its_remake_line_remakes_it() {
    let dir = temp_dir("design-gait");
    let out = dir.join("out");
    let d = contract_design(&dir, &out);
    let csv = out.join("skeleton.csv");
    assert_eq!(d["skeleton_file"], text(&csv));
    for key in [
        "status",
        "objective",
        "objective_value",
        "baseline_value",
        "variables",
        "gait",
        "inner_solves",
    ] {
        assert!(!d[key].is_null(), "no `{key}`: {d}");
    }
    let regions = shipped("data/regions/cownose.toml");
    let design_json = out.join("design.json");
    let (code, sim, err) = raygait(
        &[
            "simulate",
            "--skeleton",
            text(&csv),
            "--regions",
            text(&regions),
            "--gait",
            text(&design_json),
            "--json",
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{err}");
    let sim = json(&sim);
    assert_eq!(sim["feasible"], true, "{sim}");
    let written = std::fs::read_to_string(&csv).expect("skeleton");
    let remake = written
        .lines()
        .find_map(|l| l.strip_prefix("# Remake byte for byte with: raygait "))
        .expect("a remake line");
    std::fs::remove_file(&csv).expect("remove");
    let args: Vec<&str> = remake.split_whitespace().collect();
    let (code, _, err) = raygait(&args, Some(&dir));
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&csv).expect("remade"), written);
    for f in [
        "design.txt",
        "history.csv",
        "objective.svg",
        "objective.png",
    ] {
        assert!(out.join(f).is_file(), "no {f}");
    }
    let history = std::fs::read_to_string(out.join("history.csv")).expect("history");
    let rows = history.lines().filter(|l| !l.starts_with('#')).count() - 1;
    assert_eq!(rows as u64, d["inner_solves"].as_u64().unwrap());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn design_answers_alike_on_the_command_line_and_in_a_problem_file() {
    let dir = temp_dir("design-doors");
    let out = dir.join("out");
    let cli = contract_design(&dir, &out);
    let regions = shipped("data/regions/cownose.toml");
    let problem = dir.join("design.toml");
    std::fs::write(
        &problem,
        format!(
            "kind = 'design'\npreset = 'cownose'\nregions = '{}'\ndelta_ratio = 0.3448\nobjective = 'amplitude'\ndraws = 0\nout = '{}'\n[fix]\nnc = 0.2\nns = 0.2\n[vary]\nirjp_alpha = [-30, 30]\nsegment_length = [8, 18]\n",
            text(&regions),
            text(&out)
        ),
    )
    .expect("problem");
    let (code, run, err) = raygait(&["run", text(&problem), "--json"], Some(&dir));
    assert_eq!(code, 0, "{err}");
    assert_eq!(cli, json(&run));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_design_built_to_zero_tolerance_is_the_design_and_draws_repeat_by_seed() {
    let dir = temp_dir("design-robust");
    let run = |tol: &str| {
        let (code, out, err) = raygait(
            &[
                "design",
                "--preset",
                "cownose",
                "--uniform-limit",
                "0.08",
                "--fix",
                "nc=0.2,ns=0.2",
                "--delta-ratio",
                "0.3448",
                "--vary",
                "irjp_alpha=0:30",
                "--grid",
                "4",
                "--draws",
                "6",
                "--tolerance-mm",
                tol,
                "--json",
            ],
            Some(&dir),
        );
        assert_eq!(code, 0, "{err}");
        json(&out)
    };
    let exact = run("0");
    let r = &exact["robustness"];
    let v = exact["objective_value"].as_f64().unwrap();
    assert!(
        (r["objective_mean"].as_f64().unwrap() - v).abs() <= 1e-9 * v,
        "{r}"
    );
    assert_eq!(r["design_gait_feasible_fraction"], 1.0, "{r}");
    assert_eq!(r["knife_edge"], false);
    assert!(
        r["tissue_feasible_probability"].is_null(),
        "no tissue law under a uniform limit"
    );
    let loose = run("1.5");
    assert_eq!(loose["robustness"], run("1.5")["robustness"]);
    assert_ne!(loose["robustness"]["objective_mean"], r["objective_mean"]);
    let _ = std::fs::remove_dir_all(dir);
}

fn refused(args: &[&str], expect: &str) {
    let regions = shipped("data/regions/cownose.toml");
    let mut all = vec!["design", "--preset", "cownose", "--regions", text(&regions)];
    all.extend(args);
    let (code, _, err) = raygait(&all, None);
    assert_eq!(code, 1, "{args:?}: {err}");
    assert!(err.contains(expect), "{args:?}: `{expect}` not in {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_bounds_an_empty_space_and_an_infeasible_baseline_are_refused_clearly() {
    refused(
        &["--vary", "irjp_alpha=30:-30"],
        "the lower below the upper",
    );
    refused(
        &["--vary", "irjp_alpha=0:nan"],
        "NaN is not a finite number",
    );
    refused(
        &["--vary", "irjp_beta=0:1"],
        "`irjp_beta` is not a design variable",
    );
    refused(&["--vary", "radials=2.2:2.8"], "holds no whole number");
    refused(
        &["--vary", "irjp_alpha=-85:0"],
        "leaves the generator's domain",
    );
    refused(&["--vary", "irjp_alpha=0:1,irjp_alpha=2:3"], "given twice");
    refused(
        &[
            "--vary",
            "irjp_alpha=0:10",
            "--fix",
            "nc=0.2,ns=0.2",
            "--delta-ratio",
            "0.3448",
            "--bounds",
            "theta_max=2:2.5",
        ],
        "the preset's own skeleton has no feasible gait",
    );
    refused(
        &[
            "--vary",
            "irjp_alpha=0:10",
            "--fix",
            "nc=0.2,ns=0.2",
            "--bounds",
            "theta_max=4:6",
        ],
        "the preset's own skeleton: invalid setting `design`: outside the model's domain",
    );
    let dir = temp_dir("design-empty");
    let problem = dir.join("empty.toml");
    std::fs::write(
        &problem,
        "kind = 'design'\npreset = 'cownose'\nuniform_limit = 0.05\n",
    )
    .expect("problem");
    let (code, _, err) = raygait(&["run", text(&problem)], Some(&dir));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("the design space is empty"), "{err}");
    let (code, _, err) = raygait(
        &[
            "design",
            "--preset",
            "cownose",
            "--uniform-limit",
            "-0.1",
            "--vary",
            "irjp_alpha=0:1",
        ],
        Some(&dir),
    );
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("a strain limit must be a positive number"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
