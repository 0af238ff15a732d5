//! The calibrate kind: its fractions against an independent recomputation
//! (each sampled skeleton written by `skeleton synth` and judged by the
//! findings kind), its choice against a brute-force argmax, and its refusals.

use crate::common::{raygait, shipped, temp_dir};
use std::collections::BTreeMap;
use std::path::Path;

const CALIBRATE: [&str; 9] = [
    "cownose_own_inputs",
    "cownose_atlantic_inputs",
    "atlantic_cownose_inputs",
    "atlantic_own_inputs",
    "up_down_cownose",
    "up_down_atlantic",
    "fit_cownose",
    "fit_atlantic",
    "rigid_segments",
];

/// The shipped findings file, its paths made absolute, in `dir`; its
/// Atlantic skeleton is `atlantic` when given.
fn findings_file(dir: &Path, name: &str, atlantic: Option<&Path>) -> std::path::PathBuf {
    let mut text =
        std::fs::read_to_string(shipped("problems/paper/findings.toml")).expect("findings");
    if let Some(a) = atlantic {
        text = text.replace(
            "../../data/skeletons/atlantic.csv",
            &a.display().to_string(),
        );
    }
    let text = text
        .replace("../../data/", &format!("{}/", shipped("data").display()))
        .replace(
            "../../out/findings",
            &dir.join(format!("out-{name}")).display().to_string(),
        );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("findings file");
    path
}

fn quoted(ids: &[&str]) -> String {
    ids.iter()
        .map(|i| format!("\"{i}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A calibrate problem over the Atlantic segment length and IRJP angle.
fn calibrate_file(dir: &Path, samples: usize, calibrate: &[&str], validate: &[&str], extra: &str) {
    findings_file(dir, "findings", None);
    let text = format!(
        r#"kind = "calibrate"
findings = "findings.toml"
samples = {samples}
seed = 7
output_dir = "out"
calibrate = [{}]
validate = [{}]

[box.atlantic]
preset = "atlantic"
segment_length = [8.0, 14.0]
irjp_alpha_deg = [-20.0, 20.0]
{extra}
"#,
        quoted(calibrate),
        quoted(validate)
    );
    std::fs::write(dir.join("calibrate.toml"), text).expect("calibrate file");
}

fn run_in(dir: &Path) -> (i32, String, String) {
    let p = dir.join("calibrate.toml");
    raygait(&["run", p.to_str().expect("path")], None)
}

/// The findings on one skeleton, by the findings kind: id to (holds, the
/// smallest normalized margin over its conditions).
fn direct(dir: &Path, i: usize, seg: &str, alpha: &str) -> BTreeMap<String, (bool, f64)> {
    let skel = dir.join(format!("atlantic_{i}.csv"));
    let synth = [
        "skeleton",
        "synth",
        "--preset",
        "atlantic",
        "--segment-length",
        seg,
        "--irjp-alpha",
        alpha,
        "--out-file",
        skel.to_str().expect("path"),
    ];
    let (code, _, stderr) = raygait(&synth, None);
    assert_eq!(code, 0, "{stderr}");
    let f = findings_file(dir, &format!("direct_{i}"), Some(&skel));
    let (code, stdout, stderr) = raygait(&["run", f.to_str().expect("path"), "--json"], None);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    let mut out = BTreeMap::new();
    for x in v["findings"].as_array().expect("findings") {
        let mut worst = f64::INFINITY;
        for c in x["criterion"].as_array().expect("criterion") {
            let m = x["measured"][c["quantity"].as_str().expect("q")]
                .as_f64()
                .expect("measured");
            let value = c["value"].as_f64().expect("value");
            let scale = if value == 0.0 { 1.0 } else { value.abs() };
            let d = if c["op"] == "at_least" {
                m - value
            } else {
                value - m
            };
            worst = worst.min(d / scale);
        }
        out.insert(
            x["id"].as_str().expect("id").to_string(),
            (x["holds"] == true, worst),
        );
    }
    out
}

#[test]
fn calibrate_fractions_and_choice_match_a_direct_run_on_each_sampled_skeleton() {
    let dir = temp_dir("calibrate-direct");
    let validate = [
        "transplant_amplitude",
        "transplant_instant",
        "transplant_part2",
    ];
    calibrate_file(&dir, 4, &CALIBRATE, &validate, "");
    let (code, stdout, stderr) = run_in(&dir);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("4 samples (seed 7), 0 refused"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("out/samples.csv")).expect("csv");
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("out/calibrate.json")).expect("json"),
    )
    .expect("json");
    assert!(dir.join("out/robustness.svg").is_file() && dir.join("out/robustness.png").is_file());
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(
        header[..3],
        [
            "sample",
            "atlantic.segment_length",
            "atlantic.irjp_alpha_deg"
        ]
    );
    let runs: Vec<BTreeMap<String, (bool, f64)>> = lines
        .enumerate()
        .map(|(i, l)| {
            let cells: Vec<&str> = l.split(',').collect();
            let seg: f64 = cells[1].parse().expect("segment length");
            let alpha: f64 = cells[2].parse().expect("alpha");
            assert!((8.0..=14.0).contains(&seg) && (-20.0..=20.0).contains(&alpha));
            direct(&dir, i, cells[1], cells[2])
        })
        .collect();
    assert_eq!(runs.len(), 4);
    let rob = report["robustness"].as_array().expect("robustness");
    assert_eq!(rob.len(), 12);
    for r in rob {
        let id = r["id"].as_str().expect("id");
        let held = runs.iter().filter(|run| run[id].0).count();
        let f = held as f64 / 4.0;
        assert_eq!(r["held"].as_u64(), Some(held as u64), "{id}");
        assert_eq!(r["evaluated"].as_u64(), Some(4), "{id}");
        assert!(
            (r["fraction"].as_f64().expect("f") - f).abs() < 1e-12,
            "{id}"
        );
        let se = (f * (1.0 - f) / 4.0).sqrt();
        assert!((r["se"].as_f64().expect("se") - se).abs() < 1e-12, "{id}");
    }
    // Brute force: most calibration findings held, then the largest worst
    // margin over their conditions, then the lowest index.
    let score = |run: &BTreeMap<String, (bool, f64)>| {
        let held = CALIBRATE.iter().filter(|id| run[**id].0).count();
        let worst = CALIBRATE
            .iter()
            .map(|id| run[*id].1)
            .fold(f64::INFINITY, f64::min);
        (held, worst)
    };
    let mut best = 0;
    for (i, run) in runs.iter().enumerate() {
        let (s, b) = (score(run), score(&runs[best]));
        if s.0 > b.0 || (s.0 == b.0 && s.1 > b.1) {
            best = i;
        }
    }
    let chosen = &report["chosen"];
    assert_eq!(chosen["index"].as_u64(), Some(best as u64), "{stdout}");
    assert_eq!(
        chosen["calibrate_held"].as_u64(),
        Some(score(&runs[best]).0 as u64)
    );
    for id in validate {
        assert_eq!(
            chosen["validate"][id].as_bool(),
            Some(runs[best][id].0),
            "{id}"
        );
    }
    let margin = report["samples"][best]["worst_margin"].as_f64().expect("m");
    assert!((margin - score(&runs[best]).1).abs() < 1e-9);
    // The best-calibrated set and the held-out base rate, counted directly.
    let most = runs.iter().map(|r| score(r).0).max().expect("runs");
    let top: Vec<&BTreeMap<String, (bool, f64)>> =
        runs.iter().filter(|r| score(r).0 == most).collect();
    assert_eq!(chosen["best"].as_u64(), Some(top.len() as u64));
    for r in rob {
        let id = r["id"].as_str().expect("id");
        let among = top.iter().filter(|run| run[id].0).count();
        assert_eq!(r["held_among_best"].as_u64(), Some(among as u64), "{id}");
    }
    let together = |set: &[&BTreeMap<String, (bool, f64)>]| {
        set.iter()
            .filter(|run| validate.iter().all(|id| run[*id].0))
            .count() as u64
    };
    let all: Vec<&BTreeMap<String, (bool, f64)>> = runs.iter().collect();
    assert_eq!(
        chosen["validate_together_best"].as_u64(),
        Some(together(&top))
    );
    assert_eq!(
        chosen["validate_together_all"].as_u64(),
        Some(together(&all))
    );
    // The chosen skeleton is written, with its provenance, and its joints
    // are the ones `skeleton synth` makes at that sample.
    let written = std::fs::read_to_string(dir.join("out/atlantic.csv")).expect("written");
    assert!(written.starts_with("# SYNTHETIC skeleton `atlantic`"));
    assert!(
        written.contains(&format!("its sample {best} of 4 (seed 7)")),
        "{written}"
    );
    assert!(written.contains(&format!("# calibrated on: {}", CALIBRATE.join(", "))));
    let joints = |t: &str| {
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .map(String::from)
            .collect::<Vec<_>>()
    };
    let direct_file =
        std::fs::read_to_string(dir.join(format!("atlantic_{best}.csv"))).expect("direct");
    assert_eq!(joints(&written), joints(&direct_file));
}

/// Runs a header's `skeleton synth ...` line (without `raygait `) with its
/// `--out-file` pointed at `out`; returns `out`.
fn run_synth_line(line: &str, out: &Path) -> std::path::PathBuf {
    let mut args: Vec<String> = line.split_whitespace().map(String::from).collect();
    let at = args
        .iter()
        .position(|a| a == "--out-file")
        .expect("--out-file");
    args[at + 1] = out.display().to_string();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, stderr) = raygait(&args, None);
    assert_eq!(code, 0, "{stderr}");
    out.to_path_buf()
}

/// The shipped default skeletons are byte for byte what
/// `problems/paper/reconstruct.toml` writes, run as its header says, and
/// the plain `skeleton synth` line in their header makes the same joints.
#[test]
fn the_shipped_skeletons_are_what_the_reconstruction_writes() {
    let dir = temp_dir("reconstruct");
    for d in ["data", "problems"] {
        crate::common::copy_tree(&shipped(d), &dir.join(d));
    }
    let (code, stdout, stderr) = raygait(&["run", "problems/paper/reconstruct.toml"], Some(&dir));
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("held out: 4 of 4 hold there"), "{stdout}");
    for name in ["cownose", "atlantic"] {
        let made =
            std::fs::read_to_string(dir.join(format!("out/reconstruct/{name}.csv"))).expect("made");
        let ours = std::fs::read_to_string(shipped(&format!("data/skeletons/{name}.csv")))
            .expect("shipped");
        assert!(
            made == ours,
            "data/skeletons/{name}.csv differs from what the reconstruction writes"
        );
        let line = ours
            .lines()
            .find_map(|l| {
                l.strip_prefix("# The same joints under a plain synthetic header: raygait ")
            })
            .expect("the plain synth line");
        let plain = run_synth_line(line, &dir.join(format!("plain_{name}.csv")));
        let rows = |t: &str| {
            t.lines()
                .filter(|l| !l.starts_with('#'))
                .map(String::from)
                .collect::<Vec<_>>()
        };
        let plain = std::fs::read_to_string(&plain).expect("plain");
        assert_eq!(rows(&plain), rows(&ours), "{name}");
    }
}

#[test]
fn calibrate_refuses_a_finding_in_neither_list_or_in_both() {
    let dir = temp_dir("calibrate-split");
    let validate = ["transplant_amplitude", "transplant_instant"];
    calibrate_file(&dir, 2, &CALIBRATE, &validate, "");
    let (code, _, stderr) = run_in(&dir);
    assert_eq!(code, 1, "{stderr}");
    for part in ["calibrate.toml", "in neither: [transplant_part2]"] {
        assert!(stderr.contains(part), "{part} not in: {stderr}");
    }
    let validate = [
        "transplant_amplitude",
        "transplant_instant",
        "transplant_part2",
        "rigid_segments",
    ];
    calibrate_file(&dir, 2, &CALIBRATE, &validate, "");
    let (code, _, stderr) = run_in(&dir);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("in both: [rigid_segments]"), "{stderr}");
    let mut more = CALIBRATE.to_vec();
    more.push("no_such_finding");
    calibrate_file(&dir, 2, &more, &validate[..3], "");
    let (code, _, stderr) = run_in(&dir);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("`no_such_finding` is not a finding"),
        "{stderr}"
    );
    assert!(!dir.join("out").exists(), "a refused run wrote its folder");
}

#[test]
fn calibrate_refuses_bad_keys_bounds_and_sample_counts_naming_the_file() {
    let dir = temp_dir("calibrate-keys");
    let validate = [
        "transplant_amplitude",
        "transplant_instant",
        "transplant_part2",
    ];
    for (extra, samples, expect) in [
        ("segment_lenght = [6.0, 9.0]", 2, "segment_lenght"),
        ("tip_v = [0.4, 0.6]", 2, "tip_v"),
        ("root_x = [50.0, 30.0]", 2, "root_x = [50, 30]"),
        ("", 0, "`samples` = 0"),
        ("", 5000, "`samples` = 5000"),
    ] {
        calibrate_file(&dir, samples, &CALIBRATE, &validate, extra);
        let (code, _, stderr) = run_in(&dir);
        assert_eq!(code, 1, "{extra}: {stderr}");
        assert!(stderr.contains(expect), "{expect} not in: {stderr}");
        assert!(stderr.contains("calibrate.toml"), "no file named: {stderr}");
    }
}

#[test]
fn calibrate_refuses_a_findings_file_of_another_kind() {
    let dir = temp_dir("calibrate-kind");
    let validate = [
        "transplant_amplitude",
        "transplant_instant",
        "transplant_part2",
    ];
    calibrate_file(&dir, 2, &CALIBRATE, &validate, "");
    let swap = std::fs::read_to_string(shipped("problems/paper/swap.toml")).expect("swap");
    std::fs::write(dir.join("findings.toml"), swap).expect("findings");
    let (code, _, stderr) = run_in(&dir);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("findings.toml") && stderr.contains("swap"),
        "{stderr}"
    );
}

/// The library's reconstructed parameter sets make the shipped joints, and
/// each shipped skeleton, reconstructed or first-wave, is recognized as its
/// species (for the Table 1 mark of `hydro pareto`).
#[test]
fn the_reconstructed_parameters_make_the_shipped_skeletons() {
    use raygait::request::pareto::report::shipped_species;
    use raygait::synth::skeleton::{generate, SynthParams};
    let cases = [
        ("cownose", SynthParams::reconstructed_cownose()),
        ("atlantic", SynthParams::reconstructed_atlantic()),
    ];
    for (name, params) in cases {
        let made = generate(&params).expect("generate");
        assert_eq!(made, crate::common::skeleton(name), "{name}");
        assert_eq!(shipped_species(&made), Some(name));
        let legacy = crate::common::skeleton(&format!("legacy_{name}"));
        assert_eq!(shipped_species(&legacy), Some(name));
        assert_ne!(legacy, made);
    }
}

/// A species the presets do not describe: its planform fixed in the box
/// (`planform`, `span`, `chord`, `radials`), its anatomy sampled. Every
/// written skeleton has that planform, and its synth line remakes it; a
/// planform the generator cannot make is refused naming the box.
#[test]
fn calibrate_takes_a_fixed_planform_for_a_new_species() {
    let dir = temp_dir("calibrate-planform");
    std::fs::write(
        dir.join("all.toml"),
        "[[region]]\nname = \"all\"\npolygon = [[0, 0], [1, 0], [1, 1], [0, 1]]\nmean = 0.1\nsd = 0.01\nn = 4\n",
    )
    .expect("regions");
    let sk = shipped("data/skeletons/cownose.csv").display().to_string();
    std::fs::write(
        dir.join("findings.toml"),
        format!(
            r#"kind = "findings"
steps = 40
output_dir = "out-findings"

[[specimen]]
name = "skate"
skeleton = "{sk}"
regions = "all.toml"
gait = {{ theta_max_deg = 1.0, nc = 0.2, ns = 0.2, delta_deg = 0.3 }}

[[finding]]
id = "within"
paper = "a made-up statement"
measure = {{ of = "swap", skeleton = "skate", inputs = "skate" }}
criterion = [{{ quantity = "max_share_of_limit", op = "at_most", value = 1.0 }}]
"#
        ),
    )
    .expect("findings");
    let problem = |extra: &str| {
        format!(
            "kind = \"calibrate\"\nfindings = \"findings.toml\"\nsamples = 3\nseed = 5\noutput_dir = \"out\"\ncalibrate = [\"within\"]\nvalidate = []\n\n[box.skate]\npreset = \"cownose\"\nsegment_length = [9.0, 13.0]\n{extra}"
        )
    };
    let file = dir.join("calibrate.toml");
    let fixed = "planform = \"ellipse\"\nspan = 200.0\nchord = 250.0\nradials = 20\n";
    std::fs::write(&file, problem(fixed)).expect("problem");
    let (code, stdout, stderr) = raygait(&["run", file.to_str().expect("path")], None);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("3 samples (seed 5), 0 refused"), "{stdout}");
    let written = dir.join("out/skate.csv");
    let (skel, _) = raygait::io::skeleton::read_skeleton(&written, Default::default())
        .expect("the chosen skeleton");
    assert_eq!(skel.radials(), 20);
    assert!((skel.span() - 200.0).abs() < 1e-9 && (skel.chord() - 250.0).abs() < 1e-9);
    let text = std::fs::read_to_string(&written).expect("text");
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("# The same joints under a plain synthetic header: raygait "))
        .expect("synth line");
    assert!(
        line.contains("--planform ellipse --span 200 --chord 250 --radials 20"),
        "{line}"
    );
    let plain = run_synth_line(line, &dir.join("plain.csv"));
    let (again, _) =
        raygait::io::skeleton::read_skeleton(&plain, Default::default()).expect("plain");
    assert_eq!(again, skel);
    std::fs::write(&file, problem("span = -5.0\n")).expect("problem");
    let (code, _, stderr) = raygait(&["run", file.to_str().expect("path")], None);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("calibrate.toml")
            && stderr.contains("[box.skate]")
            && stderr.contains("span"),
        "{stderr}"
    );
}

/// The cross-validation against a direct count: at each of 8 seeds the
/// samples are those of a plain run at that seed, each judged by the
/// findings kind on its own `skeleton synth` file; the rule's choice is
/// that run's, and each finding's left-out choice the brute-force argmax
/// of the other eleven (held, then worst margin, then lowest index).
#[test]
fn cross_validation_table_is_a_direct_count_over_its_seeds() {
    let validate = [
        "transplant_amplitude",
        "transplant_instant",
        "transplant_part2",
    ];
    let every: Vec<&str> = CALIBRATE.iter().chain(&validate).copied().collect();
    let seeds: Vec<u64> = (1..=8).collect();
    let dir = temp_dir("calibrate-cv");
    calibrate_file(&dir, 3, &CALIBRATE, &validate, "");
    let with_cv = std::fs::read_to_string(dir.join("calibrate.toml"))
        .expect("problem")
        .replace(
            "seed = 7\n",
            "seed = 7\ncv_seeds = [1, 2, 3, 4, 5, 6, 7, 8]\n",
        );
    std::fs::write(dir.join("calibrate.toml"), with_cv).expect("problem");
    let (code, stdout, stderr) = run_in(&dir);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("cross-validation over 8 seeds (1, 2, 3, 4, 5, 6, 7, 8)"),
        "{stdout}"
    );
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("out/calibrate.json")).expect("json"),
    )
    .expect("json");
    let cv = &report["cross_validation"];
    let (mut rule_holds, mut left_holds) = (BTreeMap::new(), BTreeMap::new());
    for (k, &seed) in seeds.iter().enumerate() {
        let sd = dir.join(format!("seed{seed}"));
        std::fs::create_dir_all(&sd).expect("dir");
        calibrate_file(&sd, 3, &CALIBRATE, &validate, "");
        let text = std::fs::read_to_string(sd.join("calibrate.toml")).expect("problem");
        std::fs::write(
            sd.join("calibrate.toml"),
            text.replace("seed = 7\n", &format!("seed = {seed}\n")),
        )
        .expect("problem");
        let (code, _, stderr) = run_in(&sd);
        assert_eq!(code, 0, "{stderr}");
        let plain: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(sd.join("out/calibrate.json")).expect("json"),
        )
        .expect("json");
        let runs: Vec<BTreeMap<String, (bool, f64)>> = plain["samples"]
            .as_array()
            .expect("samples")
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let p = &s["parameters"];
                let seg = p["atlantic.segment_length"]
                    .as_f64()
                    .expect("seg")
                    .to_string();
                let alpha = p["atlantic.irjp_alpha_deg"]
                    .as_f64()
                    .expect("alpha")
                    .to_string();
                direct(&sd, i, &seg, &alpha)
            })
            .collect();
        let got = &cv["per_seed"][k];
        assert_eq!(got["seed"].as_u64(), Some(seed));
        let rule = plain["chosen"]["index"].as_u64().expect("index") as usize;
        assert_eq!(got["rule"].as_u64(), Some(rule as u64), "seed {seed}");
        for id in &every {
            *rule_holds.entry(*id).or_insert(0u64) += u64::from(runs[rule][*id].0);
            let score = |run: &BTreeMap<String, (bool, f64)>| {
                let others = every.iter().filter(|o| *o != id);
                let held = others.clone().filter(|o| run[**o].0).count();
                (
                    held,
                    others.map(|o| run[*o].1).fold(f64::INFINITY, f64::min),
                )
            };
            let mut best = 0;
            for (i, run) in runs.iter().enumerate() {
                let (s, b) = (score(run), score(&runs[best]));
                if s.0 > b.0 || (s.0 == b.0 && s.1 > b.1) {
                    best = i;
                }
            }
            let pick = &got["left_out"][*id];
            assert_eq!(pick[0].as_u64(), Some(best as u64), "seed {seed} {id}");
            assert_eq!(
                pick[1].as_bool(),
                Some(runs[best][*id].0),
                "seed {seed} {id}"
            );
            *left_holds.entry(*id).or_insert(0u64) += u64::from(runs[best][*id].0);
        }
    }
    let rows = cv["findings"].as_array().expect("findings");
    assert_eq!(rows.len(), 12);
    for (r, id) in rows.iter().zip(&every) {
        assert_eq!(r["id"].as_str(), Some(*id));
        assert_eq!(r["seeds"].as_u64(), Some(8));
        assert_eq!(r["rule_holds"].as_u64(), Some(rule_holds[id]), "{id}");
        assert_eq!(r["left_out_holds"].as_u64(), Some(left_holds[id]), "{id}");
        assert!(
            stdout.contains(&format!(
                "| {id} | {} | {} of 8 | {} of 8 |",
                r["role"].as_str().expect("role"),
                rule_holds[id],
                left_holds[id]
            )),
            "{id}: {stdout}"
        );
    }
    // Fewer than 8 seeds, or a seed twice, is refused by name.
    for seeds in ["[1, 2, 3]", "[1, 2, 3, 4, 5, 6, 7, 7]"] {
        let text = std::fs::read_to_string(dir.join("calibrate.toml"))
            .expect("problem")
            .replace("[1, 2, 3, 4, 5, 6, 7, 8]", seeds);
        std::fs::write(dir.join("bad.toml"), text).expect("problem");
        let (code, _, stderr) =
            raygait(&["run", dir.join("bad.toml").to_str().expect("path")], None);
        assert_eq!(code, 1, "{seeds}");
        assert!(
            stderr.contains("bad.toml") && stderr.contains("`cv_seeds`"),
            "{stderr}"
        );
    }
}
