//! Envelopes: cells against direct maxamp calls, monotonicity in the level,
//! interrupted and resumed runs, shards, queries, and refused inputs.

use crate::common::{
    killed_at_byte, killed_by_the_size_limit, raygait, raygait_in, shipped, temp_dir,
};
use raygait::analysis::envelope::{self, Axis, Demand, Envelope, EnvelopeSetup, Study};
use raygait::plot::envelope::contour;
use std::path::{Path, PathBuf};

fn files() -> (String, String) {
    (
        shipped("data/skeletons/cownose.csv").display().to_string(),
        shipped("data/regions/cownose.toml").display().to_string(),
    )
}

fn sweep_args<'a>(sk: &'a str, rg: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["envelope", "--skeleton", sk, "--regions", rg, "--out", out];
    a.extend_from_slice(extra);
    a
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

const OUTPUTS: [&str; 4] = [
    "envelope.json",
    "envelope.csv",
    "envelope.svg",
    "envelope.png",
];

fn same_outputs(a: &Path, b: &Path) {
    for f in OUTPUTS {
        assert!(
            read(&a.join(f)) == read(&b.join(f)),
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn envelope_cells_match_direct_maxamp_calls() {
    let (sk, rg) = files();
    let dir = temp_dir("env-vs-maxamp");
    let out = dir.display().to_string();
    let args = sweep_args(
        &sk,
        &rg,
        &out,
        &[
            "--x",
            "nc:0.1:1.9:4",
            "--y",
            "ns:0:0.9:4",
            "--delta-ratio",
            "0.3",
        ],
    );
    let (code, stdout, err) = raygait(&args, None);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("16 computed, 0 resumed"), "{stdout}");
    let env = Envelope::read(&dir.join("envelope.json")).expect("envelope");
    for cell in env.cells.iter().step_by(3) {
        let fix = format!("nc={},ns={}", cell.x, cell.y);
        let (code, out, err) = raygait(
            &[
                "maxamp",
                "--skeleton",
                &sk,
                "--regions",
                &rg,
                "--fix",
                &fix,
                "--delta-ratio",
                "0.3",
                "--json",
            ],
            None,
        );
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let t = v["theta_max_deg"].as_f64().unwrap();
        let a = v["amplitude_mm"].as_f64().unwrap();
        let want_t = cell.theta_at_max_amplitude_deg.unwrap();
        let want_a = cell.max_amplitude_mm.unwrap();
        assert!(
            (t - want_t).abs() <= 1e-12 * want_t,
            "cell {}: theta {t} vs {want_t}",
            cell.k
        );
        assert!(
            (a - want_a).abs() <= 1e-9 * want_a,
            "cell {}: amplitude {a} vs {want_a}",
            cell.k
        );
        assert_eq!(
            v["binding_region"].as_str(),
            cell.binding_region.as_deref(),
            "cell {}",
            cell.k
        );
    }
    // The CSV holds the same numbers as the JSON.
    let csv = String::from_utf8(read(&dir.join("envelope.csv"))).unwrap();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("nc,ns,theta_max_deg,amplitude_mm,"));
    for (line, cell) in lines.zip(&env.cells) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[2].parse::<f64>().unwrap(), cell.theta_max_deg.unwrap());
        assert_eq!(f[3].parse::<f64>().unwrap(), cell.amplitude_mm.unwrap());
    }
}

fn study(x: &str, y: &str, level: f64) -> Study {
    let mut s = EnvelopeSetup::new(
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    s.x = Axis::parse(x, "x").unwrap();
    s.y = Axis::parse(y, "y").unwrap();
    s.level = level;
    Study::new(&s, Path::new(".")).expect("study")
}

#[test]
fn envelope_stricter_level_never_enlarges_any_cell() {
    let all: Vec<usize> = (0..35).collect();
    let none = |_: &envelope::Cell| Ok(());
    let mut prev: Option<Vec<envelope::Cell>> = None;
    for k in [0.0, 0.7, 1.5] {
        let cells = study("nc:0:2:7", "delta:0:1.5:5", k)
            .compute(&all, 0, &none)
            .unwrap();
        if let Some(p) = &prev {
            for (a, b) in p.iter().zip(&cells) {
                let (ta, tb) = (
                    a.theta_max_deg.unwrap_or(0.0),
                    b.theta_max_deg.unwrap_or(0.0),
                );
                assert!(tb <= ta + 1e-4, "cell {}: {tb} at level {k} > {ta}", a.k);
                let (aa, ab) = (
                    a.max_amplitude_mm.unwrap_or(0.0),
                    b.max_amplitude_mm.unwrap_or(0.0),
                );
                assert!(
                    ab <= aa * (1.0 + 1e-4) + 1e-9,
                    "cell {}: amplitude grew",
                    a.k
                );
            }
        }
        prev = Some(cells);
    }
}

fn checkpoint_records(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

#[test]
fn envelope_killed_and_resumed_is_identical_to_a_whole_run() {
    let (sk, rg) = files();
    let root = temp_dir("env-resume");
    let (whole, cut) = (root.join("whole"), root.join("cut"));
    let (ws, cs) = (whole.display().to_string(), cut.display().to_string());
    // Many cells, so the checkpoint outgrows the kill point many times over.
    let grid = [
        "--x",
        "nc:0:2:21",
        "--y",
        "ns:0:1:11",
        "--steps",
        "400",
        "--threads",
        "1",
    ];
    // Killed when the checkpoint reaches 8 KiB: some 25 records of about
    // 300 bytes in, far short of the 231.
    let mut cmd = raygait_in(&root);
    cmd.args(sweep_args(&sk, &rg, &cs, &grid))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    let status = killed_at_byte(&mut cmd, 8192).status().expect("run");
    assert!(
        killed_by_the_size_limit(status),
        "the run ended before it could be killed: {status:?}"
    );
    let ckpt = cut.join("envelope.ckpt");
    let done = checkpoint_records(&ckpt);
    assert!((5..231).contains(&done), "killed after {done} cells");
    assert!(
        !cut.join("envelope.json").exists(),
        "no output from a killed run"
    );
    // A record cut short by the kill is dropped and recomputed; fake one.
    let mut text = std::fs::read_to_string(&ckpt).unwrap();
    text.push_str("{\"k\":7,\"x\":0.");
    std::fs::write(&ckpt, text).unwrap();
    let (code, out, err) = raygait(&sweep_args(&sk, &rg, &cs, &grid), None);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("cut short"), "{err}");
    let resumed: usize = out
        .split(" resumed")
        .next()
        .and_then(|s| s.rsplit(", ").next())
        .and_then(|s| s.trim().parse().ok())
        .expect("resumed count");
    assert!(resumed >= 5, "{out}");
    assert!(
        out.contains(&format!("{} computed", 231 - resumed)),
        "no lost or repeated cells: {out}"
    );
    assert!(
        !ckpt.exists(),
        "the checkpoint is removed once the outputs are written"
    );
    let (code, _, err) = raygait(&sweep_args(&sk, &rg, &ws, &grid), None);
    assert_eq!(code, 0, "{err}");
    same_outputs(&whole, &cut);
}

#[test]
fn envelope_shards_merge_to_the_whole() {
    let (sk, rg) = files();
    let root = temp_dir("env-shards");
    let (whole, parts, merged) = (root.join("whole"), root.join("parts"), root.join("merged"));
    let grid = ["--x", "nc:0:2:9", "--y", "ns:0:1:5"];
    let (code, _, err) = raygait(
        &sweep_args(&sk, &rg, &whole.display().to_string(), &grid),
        None,
    );
    assert_eq!(code, 0, "{err}");
    let ps = parts.display().to_string();
    let mut shard_files = Vec::new();
    for i in 1..=3 {
        let shard = format!("{i}/3");
        let mut a = sweep_args(&sk, &rg, &ps, &grid);
        a.extend_from_slice(&["--shard", &shard]);
        let (code, _, err) = raygait(&a, None);
        assert_eq!(code, 0, "{err}");
        let f = parts.join(format!("envelope.shard-{i}-of-3.json"));
        assert!(f.exists());
        shard_files.push(f.display().to_string());
    }
    // A missing shard is named.
    let (code, _, err) = raygait(
        &[
            "envelope",
            "merge",
            &shard_files[0],
            &shard_files[2],
            "--out",
            &merged.display().to_string(),
        ],
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("shard 2/3 is missing"), "{err}");
    let mut a = vec!["envelope", "merge"];
    a.extend(shard_files.iter().map(String::as_str));
    let ms = merged.display().to_string();
    a.extend_from_slice(&["--out", &ms]);
    let (code, out, err) = raygait(&a, None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("45 cells"), "{out}");
    same_outputs(&whole, &merged);
    // A shard of another grid is refused.
    let other = root.join("other");
    let os = other.display().to_string();
    let mut b = sweep_args(&sk, &rg, &os, &["--x", "nc:0:2:9", "--y", "ns:0:1:6"]);
    b.extend_from_slice(&["--shard", "2/3"]);
    assert_eq!(raygait(&b, None).0, 0);
    let o = other
        .join("envelope.shard-2-of-3.json")
        .display()
        .to_string();
    let (code, _, err) = raygait(
        &["envelope", "merge", &shard_files[0], &o, &shard_files[2]],
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("another run"), "{err}");
}

#[test]
fn envelope_refuses_a_damaged_or_foreign_checkpoint() {
    let (sk, rg) = files();
    let dir = temp_dir("env-ckpt");
    let ds = dir.display().to_string();
    let grid = ["--x", "nc:0:2:3", "--y", "ns:0:1:2"];
    let study = study("nc:0:2:3", "ns:0:1:2", 0.0);
    let fp = study.config.fingerprint();
    let ckpt = dir.join("envelope.ckpt");
    let header = format!("raygait-envelope-checkpoint 1 {fp} 6 whole");
    let sum = |s: &str| format!("{:016x}", raygait::io::fnv1a64(s.as_bytes()));
    let model = study.model().unwrap();
    let mut goal = study.goal(&model).unwrap();
    let cell = study
        .cell(&mut goal, &mut study.workspace().unwrap(), 2)
        .unwrap();
    let body = serde_json::to_string(&cell).unwrap();
    // A complete record whose checksum does not match.
    let bad = body.replace("\"k\":2", "\"k\":3");
    std::fs::write(
        &ckpt,
        format!("{header}\t{}\n{bad}\t{}\n", sum(&header), sum(&body)),
    )
    .unwrap();
    let (code, _, err) = raygait(&sweep_args(&sk, &rg, &ds, &grid), None);
    assert_eq!(code, 1);
    assert!(
        err.contains("envelope.ckpt:2") && err.contains("checksum mismatch"),
        "{err}"
    );
    // A checkpoint of other settings.
    let other = header.replace(" 6 ", " 7 ");
    std::fs::write(&ckpt, format!("{other}\t{}\n", sum(&other))).unwrap();
    let (code, _, err) = raygait(&sweep_args(&sk, &rg, &ds, &grid), None);
    assert_eq!(code, 1);
    assert!(err.contains("made by another run"), "{err}");
    // A valid record is resumed, not recomputed.
    std::fs::write(
        &ckpt,
        format!("{header}\t{}\n{body}\t{}\n", sum(&header), sum(&body)),
    )
    .unwrap();
    let (code, out, err) = raygait(&sweep_args(&sk, &rg, &ds, &grid), None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("5 computed, 1 resumed"), "{out}");
}

#[test]
fn envelope_refuses_malformed_grids_with_exit_1() {
    let (sk, rg) = files();
    let dir = temp_dir("env-grids");
    let ds = dir.display().to_string();
    let cases: [(&[&str], &str); 10] = [
        (&["--x", "nc:0:2"], "NAME:FROM:TO:N"),
        (&["--x", "speed:0:2:5"], "not a gait input"),
        (&["--x", "theta_max:0:2:5"], "solves for"),
        (&["--x", "nc:2:0:5"], "FROM must be less than TO"),
        (&["--x", "nc:0:2:0"], "N must be"),
        (&["--x", "nc:0:2:2.5"], "whole number"),
        (&["--x", "nc:0:inf:5"], "finite"),
        (&["--x", "ns:0:1:3"], "both axes are ns"),
        (&["--fix", "nc=0.2"], "is an axis"),
        (&["--shard", "4/3"], "I/N"),
    ];
    for (extra, want) in cases {
        let (code, _, err) = raygait(&sweep_args(&sk, &rg, &ds, extra), None);
        assert_eq!(code, 1, "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: `{err}` lacks `{want}`");
    }
    assert!(!dir.join("envelope.json").exists());
}

fn small_envelope(name: &str) -> (PathBuf, Envelope) {
    let (sk, rg) = files();
    let dir = temp_dir(name);
    let (code, _, err) = raygait(
        &sweep_args(
            &sk,
            &rg,
            &dir.display().to_string(),
            &["--x", "nc:0:1:3", "--y", "ns:0:1:3"],
        ),
        None,
    );
    assert_eq!(code, 0, "{err}");
    let p = dir.join("envelope.json");
    let env = Envelope::read(&p).unwrap();
    (p, env)
}

#[test]
fn envelope_query_interpolates_and_checks_gaits() {
    let (p, env) = small_envelope("env-query");
    let ps = p.display().to_string();
    let cell = |k: usize| env.cells[k].clone();
    // At a grid point: the cell itself.
    let (code, out, err) = raygait(
        &[
            "envelope", "query", &ps, "--nc", "0.5", "--ns", "0.5", "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["theta_max_deg"].as_f64(), cell(4).theta_max_deg);
    assert_eq!(v["amplitude_mm"].as_f64(), cell(4).max_amplitude_mm);
    assert_eq!(v["nc"], 0.5);
    assert!(v.get("feasible").is_none(), "no gait given, no verdict");
    // Midway between four cells: their mean.
    let ans = env
        .forward(0.25, 0.75, Some(Demand::ThetaMax(0.1)))
        .unwrap();
    let mean = [3, 4, 6, 7]
        .iter()
        .map(|&k| cell(k).theta_max_deg.unwrap())
        .sum::<f64>()
        / 4.0;
    assert!((ans.theta_max_deg.unwrap() - mean).abs() < 1e-12);
    assert_eq!(ans.feasible, Some(true));
    assert!((ans.margin.unwrap().unwrap() - (mean - 0.1)).abs() < 1e-12);
    // A gait over the envelope, with the contract keys.
    let t = cell(0).theta_max_deg.unwrap();
    let over = format!("{}", t + 0.01);
    let (code, out, _) = raygait(
        &[
            "envelope",
            "query",
            &ps,
            "--nc",
            "0",
            "--ns",
            "0",
            "--theta-max",
            &over,
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in ["theta_max_deg", "amplitude_mm", "feasible", "margin"] {
        assert!(v.get(key).is_some(), "missing `{key}`: {out}");
    }
    assert_eq!(v["feasible"], false);
    assert!((v["margin"].as_f64().unwrap() + 0.01).abs() < 1e-9);
    let amp = format!("{}", cell(0).max_amplitude_mm.unwrap() - 1.0);
    let (_, out, _) = raygait(
        &[
            "envelope",
            "query",
            &ps,
            "--nc",
            "0",
            "--ns",
            "0",
            "--amplitude",
            &amp,
            "--json",
        ],
        None,
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["feasible"], true);
    assert!((v["margin"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    // The inverse query: the cells that reach an amplitude, as stretches.
    let need = cell(1).max_amplitude_mm.unwrap();
    let inv = env
        .inverse(Demand::Amplitude(need))
        .expect("a finite demand");
    let reach = env
        .cells
        .iter()
        .filter(|c| c.max_amplitude_mm.is_some_and(|a| a >= need))
        .count();
    assert_eq!(inv.cells_reaching, reach);
    assert!(inv.stretches.iter().all(|s| s.y_from <= s.y_to));
    let (code, out, err) = raygait(
        &[
            "envelope",
            "query",
            &ps,
            "--amplitude",
            &need.to_string(),
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["cells_reaching"], reach);
    // Off the grid, or a non-axis input, is refused.
    let (code, _, err) = raygait(
        &["envelope", "query", &ps, "--nc", "1.5", "--ns", "0"],
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("outside the envelope's grid"), "{err}");
    let (code, _, err) = raygait(
        &["envelope", "query", &ps, "--delta", "1", "--ns", "0"],
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("not an axis"), "{err}");
}

#[test]
fn envelope_refuses_malformed_files_with_exit_1() {
    let (good, env) = small_envelope("env-badfiles");
    let dir = good.parent().unwrap().to_path_buf();
    let text = std::fs::read_to_string(&good).unwrap();
    let mut missing = env.clone();
    missing.cells.remove(4);
    let mut off = env.clone();
    off.cells[2].x = 0.3;
    let mut unsolved = env.clone();
    unsolved.cells[1].theta_max_deg = None;
    let mut edited = env.clone();
    edited.config.level = 2.0;
    let made = [
        ("missing_cell", missing.to_json().unwrap(), "expected 4"),
        ("off_grid", off.to_json().unwrap(), "not on the grid"),
        (
            "inconsistent",
            unsolved.to_json().unwrap(),
            "exactly when the status is solved",
        ),
        (
            "edited_config",
            edited.to_json().unwrap(),
            "fingerprint does not match",
        ),
        (
            "truncated",
            text[..text.len() / 2].to_string(),
            "not valid JSON",
        ),
    ];
    let mut cases: Vec<(PathBuf, &str)> = Vec::new();
    for (name, body, want) in &made {
        let p = dir.join(format!("{name}.json"));
        std::fs::write(&p, body).unwrap();
        cases.push((p, want));
    }
    for (name, want) in [
        ("envelope_empty.json", "empty"),
        ("envelope_not_json.json", "not valid JSON"),
        ("envelope_wrong_format.json", "not an envelope file"),
        ("envelope_version.json", "version"),
    ] {
        cases.push((shipped(&format!("tests/data/bad/{name}")), want));
    }
    for (p, want) in cases {
        let ps = p.display().to_string();
        let (code, _, err) = raygait(&["envelope", "query", &ps, "--nc", "0", "--ns", "0"], None);
        assert_eq!(code, 1, "{ps}: {err}");
        assert!(
            err.contains(&ps) && err.contains(want),
            "{ps}: `{err}` lacks `{want}`"
        );
    }
}

#[test]
fn contour_of_a_linear_grid_is_the_straight_level_line() {
    // v = x on a 5 x 3 grid: the level 1.5 contour is the line x = 1.5.
    let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
    let ys = [0.0, 0.5, 1.0];
    let g: Vec<Vec<Option<f64>>> = ys
        .iter()
        .map(|_| xs.iter().map(|&x| Some(x)).collect())
        .collect();
    let segs = contour(&g, &xs, &ys, 1.5);
    assert_eq!(segs.len(), 2);
    for s in &segs {
        assert!(s.iter().all(|p| (p.0 - 1.5).abs() < 1e-12));
    }
    // A missing cell counts as zero: it closes the contour around it.
    let mut h = vec![vec![Some(2.0); 3]; 3];
    h[1][1] = None;
    let ring = contour(&h, &[0.0, 1.0, 2.0], &[0.0, 1.0, 2.0], 1.0);
    assert_eq!(ring.len(), 4);
}

#[test]
fn envelope_problem_file_runs_and_the_shipped_one_parses() {
    let dir = temp_dir("env-problem");
    let (sk, rg) = files();
    let p = dir.join("env.toml");
    std::fs::write(
        &p,
        format!(
            "kind = \"envelope\"\nskeleton = \"{sk}\"\nregions = \"{rg}\"\nx = \"nc:0:2:5\"\ny = \"delta:0:1:3\"\n\
             output_dir = \"{}\"\n[fix]\nns = 0.2\n",
            dir.join("out").display()
        ),
    )
    .unwrap();
    let (code, out, err) = raygait(&["run", p.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("15 computed"), "{out}");
    let env = Envelope::read(&dir.join("out/envelope.json")).unwrap();
    assert_eq!(env.config.fixed.get("ns"), Some(&0.2));
    let m = dir.join("max.toml");
    std::fs::write(
        &m,
        format!(
            "kind = \"maxamp\"\nskeleton = \"{sk}\"\nregions = \"{rg}\"\noutput_dir = \"{}\"\n[fix]\nnc = 0.2\nns = 0.2\n",
            dir.join("mx").display()
        ),
    )
    .unwrap();
    let (code, out, err) = raygait(&["run", m.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("binding: region"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("mx/maxamp.json")).unwrap())
            .unwrap();
    assert_eq!(v["status"], "solved");
    let shipped_problem =
        raygait::studies::problem::load_problem(&shipped("problems/envelope_cownose.toml"));
    assert!(shipped_problem.is_ok(), "{:?}", shipped_problem.err());
}

#[test]
fn envelope_and_checkpoint_faults_name_their_cell_in_fields() {
    use raygait::error::InputError;
    let (good, env) = small_envelope("env-fields");
    let mut bad_axis = env.clone();
    bad_axis.config.x.n = 0;
    let e = Envelope::parse(&bad_axis.to_json().unwrap(), &good).unwrap_err();
    assert!(
        matches!(e.input_error(), Some(InputError::Envelope { item: Some(i), reason })
            if i == "config.x" && reason.contains("N must be between")),
        "{e:?}"
    );
    assert!(e.to_string().contains("config.x: invalid setting"), "{e}");
    // A well-formed record of a cell outside the run.
    let study = study("nc:0:1:3", "ns:0:1:3", 0.0);
    let fp = study.config.fingerprint();
    let header = format!("raygait-envelope-checkpoint 1 {fp} 9 whole");
    let sum = |s: &str| format!("{:016x}", raygait::io::fnv1a64(s.as_bytes()));
    let mut stray = env.cells[0].clone();
    stray.k = 11;
    let body = serde_json::to_string(&stray).unwrap();
    let ckpt = good.with_file_name("stray.ckpt");
    std::fs::write(
        &ckpt,
        format!("{header}\t{}\n{body}\t{}\n", sum(&header), sum(&body)),
    )
    .unwrap();
    let e = raygait::io::envelope::read_checkpoint(&ckpt, &study, None).unwrap_err();
    assert!(
        matches!(
            e.input_error(),
            Some(InputError::Checkpoint { cell: Some(11), .. })
        ),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .ends_with(":2: checkpoint: cell 11 is not part of this run"),
        "{e}"
    );
}
