//! The swap study problem kind and the shipped problems/paper/swap.toml.

use crate::common::{raygait, shipped, skeleton, temp_dir};
use raygait::model::gait::{ATLANTIC_TABLE1, COWNOSE_TABLE1};
use raygait::model::regions::{Limits, RegionSet, Verdict};
use raygait::studies::problem::{load_problem, parse_problem, run_problem, Problem};
use raygait::{evaluate, EvalOptions, Gait, Workspace};
use std::path::Path;

fn problem_text(steps: usize, extra: &str) -> String {
    let p = |rel: &str| format!("{:?}", shipped(rel).to_str().unwrap());
    format!(
        "kind = \"swap\"\nsteps = {steps}\noutput_dir = \"out\"\n\
         [[skeleton]]\nname = \"cownose\"\nskeleton = {}\nregions = {}\n\
         [[skeleton]]\nname = \"atlantic\"\nskeleton = {}\nregions = {}\n\
         [[inputs]]\nname = \"cownose\"\ngait = {{ theta_max_deg = 1.45, nc = 0.2, ns = 0.2, delta_deg = 0.5 }}\n\
         [[inputs]]\nname = \"atlantic\"\ngait = {{ theta_max_deg = 2.2, nc = 1.2, ns = 0.0, delta_deg = 2.0 }}\n\
         [[paper]]\nskeleton = \"cownose\"\ninputs = \"atlantic\"\nreports = \"about 34% of the fin over\"\n{extra}",
        p("data/skeletons/cownose.csv"),
        p("data/regions/cownose.toml"),
        p("data/skeletons/atlantic.csv"),
        p("data/regions/atlantic.toml"),
    )
}

#[test]
fn swap_study_writes_its_table_and_a_strain_map_per_run() {
    let dir = temp_dir("swap");
    let problem = dir.join("swap.toml");
    std::fs::write(&problem, problem_text(20, "")).expect("write problem");
    let (code, out, err) = raygait(&["run", problem.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("| skeleton | inputs |"), "{out}");
    let out_dir = dir.join("out");
    let csv = std::fs::read_to_string(out_dir.join("swap.csv")).expect("swap.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "two skeletons times two inputs");
    let md = std::fs::read_to_string(out_dir.join("swap.md")).expect("swap.md");
    // The table, then each reconstructed skeleton's provenance as its
    // file's header gives it (the first-wave skeletons have none).
    let mut provenance = vec![
        String::new(),
        "The specimens, from their files' headers:".to_string(),
    ];
    for sk in ["cownose", "atlantic"] {
        let text = std::fs::read_to_string(shipped(&format!("data/skeletons/{sk}.csv")))
            .expect("skeleton");
        let from_header: Vec<String> = text
            .lines()
            .filter_map(|l| l.strip_prefix("# "))
            .filter(|l| {
                ["RECONSTRUCTED", "calibrated on:", "held out:"]
                    .iter()
                    .any(|p| l.starts_with(p))
            })
            .map(|l| format!("- {sk} skeleton: {l}"))
            .collect();
        assert_eq!(from_header.len(), 3, "{sk}");
        provenance.extend(from_header);
    }
    let md_lines: Vec<&str> = md.lines().collect();
    assert_eq!(md_lines.len(), 2 + 4 + provenance.len(), "{md}");
    assert_eq!(
        md_lines[6..],
        provenance.iter().map(String::as_str).collect::<Vec<_>>()[..]
    );
    let legacy = dir.join("legacy.toml");
    let text = problem_text(4, "")
        .replace("skeletons/cownose", "skeletons/legacy_cownose")
        .replace("skeletons/atlantic", "skeletons/legacy_atlantic")
        .replace("output_dir = \"out\"", "output_dir = \"out-legacy\"");
    std::fs::write(&legacy, text).expect("write problem");
    let (code, _, err) = raygait(&["run", legacy.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    let md_legacy = std::fs::read_to_string(dir.join("out-legacy/swap.md")).expect("swap.md");
    assert_eq!(
        md_legacy.lines().count(),
        2 + 4,
        "no provenance: {md_legacy}"
    );
    assert!(
        md.contains("about 34% of the fin over"),
        "the paper's figure is beside ours"
    );

    let inputs = [
        ("cownose", Gait::from(COWNOSE_TABLE1)),
        ("atlantic", Gait::from(ATLANTIC_TABLE1)),
    ];
    for row in &rows {
        let (sk, inp) = (row[col("skeleton")], row[col("inputs")]);
        let skel = skeleton(sk);
        let set = RegionSet::read(&shipped(&format!("data/regions/{sk}.toml"))).expect("regions");
        let limits = Limits::new(&skel, &set, 0.0).expect("limits");
        let gait = inputs.iter().find(|(n, _)| *n == inp).expect("inputs").1;
        let mut ws = Workspace::uniform(&skel, 20, EvalOptions::default()).expect("ws");
        evaluate(&skel, &mut ws, &gait).expect("eval");
        let v = Verdict::new(&skel, &ws, &limits);
        let num = |c: &str| row[col(c)].parse::<f64>().expect(c);
        assert_eq!(num("peak_strain"), ws.max_peak_strain(), "{sk}/{inp}");
        assert_eq!(
            num("exceed_area_fraction"),
            v.exceed_area_fraction,
            "{sk}/{inp}"
        );
        assert_eq!(row[col("feasible")], v.feasible.to_string());
        let below: f64 = skel
            .links()
            .iter()
            .enumerate()
            .filter(|(l, _)| ws.peak_strain(*l) < 0.05)
            .map(|(_, k)| k.area)
            .sum::<f64>()
            / skel.links().iter().map(|k| k.area).sum::<f64>();
        assert!((num("area_below_5pct") - below).abs() < 1e-12);
        let stem = format!("map_{sk}_{inp}");
        for ext in ["svg", "png"] {
            let f = out_dir.join(format!("{stem}.{ext}"));
            assert!(
                std::fs::metadata(&f)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{} written",
                f.display()
            );
        }
        assert!(out_dir.join(format!("links_{sk}_{inp}.csv")).is_file());
    }
}

#[test]
fn swap_refuses_a_paper_entry_for_an_unknown_pair() {
    let dir = temp_dir("swap-bad");
    let problem = dir.join("swap.toml");
    let extra = "[[paper]]\nskeleton = \"skate\"\ninputs = \"cownose\"\nreports = \"x\"\n";
    std::fs::write(&problem, problem_text(10, extra)).expect("write problem");
    let (code, _, err) = raygait(&["run", problem.to_str().unwrap()], None);
    assert_eq!(code, 1);
    assert!(err.contains("`skate`"), "{err}");
    assert!(!dir.join("out/swap.csv").exists());
}

#[test]
fn the_shipped_swap_problem_runs_both_skeletons_under_both_table1_inputs() {
    let lp = load_problem(&shipped("problems/paper/swap.toml")).expect("problem");
    let Problem::Swap(p) = &lp.problem else {
        panic!("a swap problem");
    };
    let names: Vec<&str> = p.skeletons.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["cownose", "atlantic"]);
    for s in &p.skeletons {
        assert_eq!(
            lp.file
                .resolve(&s.skeleton)
                .canonicalize()
                .expect("skeleton"),
            shipped(&format!("data/skeletons/{}.csv", s.name))
                .canonicalize()
                .expect("shipped")
        );
        assert_eq!(
            lp.file.resolve(&s.regions).canonicalize().expect("regions"),
            shipped(&format!("data/regions/{}.toml", s.name))
                .canonicalize()
                .expect("shipped")
        );
    }
    let gaits: Vec<_> = p.inputs.iter().map(|i| (i.name.as_str(), i.gait)).collect();
    assert_eq!(
        gaits,
        [("cownose", COWNOSE_TABLE1), ("atlantic", ATLANTIC_TABLE1)]
    );
    assert_eq!(p.limits.level, 0.0);
    assert_eq!(p.paper.len(), 4, "the paper's statement for every pair");
}

/// The map files a swap run into `name` wrote, by file name, with `args`
/// after the problem.
fn swap_maps(name: &str, args: &[&str]) -> std::collections::BTreeMap<String, Vec<u8>> {
    let dir = temp_dir(name);
    let problem = dir.join("swap.toml");
    std::fs::write(&problem, problem_text(20, "")).expect("write problem");
    let mut argv = vec!["run", problem.to_str().unwrap()];
    argv.extend_from_slice(args);
    let (code, _, err) = raygait(&argv, None);
    assert_eq!(code, 0, "{err}");
    std::fs::read_dir(dir.join("out"))
        .expect("out")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.file_name().unwrap().to_str().unwrap().starts_with("map_"))
        .map(|p| {
            let bytes = std::fs::read(&p).expect("map");
            (p.file_name().unwrap().to_str().unwrap().to_string(), bytes)
        })
        .collect()
}

#[test]
fn run_scale_flag_overrides_the_files_shared_scale() {
    let default = swap_maps("swap-scale-default", &[]);
    let shared = swap_maps("swap-scale-shared", &["--scale", "shared"]);
    let per_map = swap_maps("swap-scale-per-map", &["--scale", "per-map"]);
    assert!(default.len() >= 4, "{:?}", default.keys());
    assert_eq!(default, shared, "the file's default is the shared scale");
    assert_eq!(
        default.keys().collect::<Vec<_>>(),
        per_map.keys().collect::<Vec<_>>()
    );
    let differ = default.iter().filter(|(k, v)| per_map[*k] != **v).count();
    assert!(differ > 0, "per-map scales change at least one map");
    let (code, _, err) = raygait(
        &["run", "problems/cownose.toml", "--scale", "per-map"],
        None,
    );
    assert_ne!(code, 0);
    assert!(
        err.contains("--scale applies to swap studies only"),
        "{err}"
    );
}

/// The title, the level and the folder are the shared pieces' keys: the
/// folder as `out` or its older spelling `output_dir`. A top-level
/// `regions` (each skeleton names its own) and an unknown key are
/// refused, the unknown key with its line and the keys allowed.
#[test]
fn swap_takes_the_shared_pieces_keys() {
    let read = |text: String| parse_problem(&text, Path::new("swap.toml"));
    let pieces = "out = \"elsewhere\"\ntitle = \"T\"\nlevel = 1.5";
    let lp = read(problem_text(20, "").replace("output_dir = \"out\"", pieces)).expect("parses");
    let Problem::Swap(p) = lp.problem else {
        panic!("kind is swap")
    };
    assert_eq!(p.report.out, Some("elsewhere".into()));
    assert_eq!(p.report.shown_title(), Some("T".to_string()));
    assert_eq!(p.limits.level, 1.5);
    let Problem::Swap(p) = read(problem_text(20, "")).expect("parses").problem else {
        panic!("kind is swap")
    };
    assert_eq!(p.report.out, Some("out".into()));
    assert_eq!((p.report.shown_title(), p.limits.level), (None, 0.0));

    let e = read(problem_text(20, "").replace("steps = 20", "steps = 20\ncolour = 1"))
        .expect_err("an unknown key")
        .to_string();
    assert!(e.starts_with("swap.toml:3: unknown key `colour`"), "{e}");
    assert!(e.contains("`out`") && e.contains("`level`"), "{e}");

    let lp = read(problem_text(20, "").replace("steps = 20", "steps = 20\nregions = \"r.toml\""))
        .expect("parses");
    let e = run_problem(&lp)
        .expect_err("regions at the top")
        .to_string();
    assert!(e.contains("`regions` is a key of each [[skeleton]]"), "{e}");
}
