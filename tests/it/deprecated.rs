//! Every deprecated flag spelling still works, exactly as its new spelling,
//! and warns on stderr. The binary's unit test
//! `every_deprecated_spelling_has_an_integration_test` checks that each
//! hidden alias in the command tree has its case in `CASES`.

use crate::common::{raygait, shipped, temp_dir};
use std::collections::BTreeMap;
use std::path::Path;

/// (command path, old flag, new flag, arguments after the command path):
/// `{}` stands for the flag and `@PATH` for a shipped file. Outputs are
/// relative, so the two spellings run in folders of their own and write
/// the same relative paths.
#[rustfmt::skip]
const CASES: &[(&str, &str, &str, &str)] = &[
    ("raygait fit", "--bound", "--bounds",
        "--skeleton @data/skeletons/cownose.csv --track @data/tracks/cownose.csv --fix nc=0.2,ns=0.2,delta=0.5,phase=0.25 --period 1 --starts 1 {} theta_max=1:2 --json"),
    ("raygait fit", "--dlc-zero-px", "--zero-px",
        "--skeleton @data/skeletons/cownose.csv --track @data/tracks/dlc_example.csv --dlc-map edge1=0.0833,edge2=0.25,edge3=0.4167,edge4=0.5833,edge5=0.75,edge6=0.9167 --px-per-mm 2 --fps 30 {} 400 --fix nc=0.2,ns=0.2,delta=0.5,phase=0.25 --period 1 --starts 1"),
    ("raygait report", "--dlc-zero-px", "--zero-px",
        "--skeleton @data/skeletons/cownose.csv --regions @data/regions/cownose.toml --track @data/tracks/dlc_example.csv --dlc-map edge1=0.0833,edge2=0.25,edge3=0.4167,edge4=0.5833,edge5=0.75,edge6=0.9167 --px-per-mm 2 --fps 30 {} 400 --out out"),
    ("raygait track info", "--dlc-zero-px", "--zero-px",
        "--track @data/tracks/dlc_example.csv --dlc-map edge1=0.0833,edge2=0.25,edge3=0.4167,edge4=0.5833,edge5=0.75,edge6=0.9167 --px-per-mm 2 --fps 30 {} 400"),
    ("raygait sensitivity local", "--out-dir", "--out",
        "--skeleton @data/skeletons/cownose.csv --steps 24 {} out"),
    ("raygait sensitivity sobol", "--out-dir", "--out",
        "--skeleton @data/skeletons/cownose.csv --range theta_max=1:2,nc=0:1 --samples 8 --bootstrap 20 --steps 24 {} out"),
    ("raygait sensitivity morris", "--out-dir", "--out",
        "--skeleton @data/skeletons/cownose.csv --range theta_max=1:2,nc=0:1 --trajectories 3 --steps 24 {} out"),
    ("raygait irjp", "--out", "--out-file",
        "--skeleton @data/skeletons/cownose.csv --alpha 0.5 {} moved.csv"),
    ("raygait limits", "--out", "--out-file",
        "--tests @data/tensile/cownose --sites @data/tensile/cownose/sites.toml --no-plots {} regions.toml"),
    ("raygait limits", "--plots", "--plot-dir",
        "--tests @data/tensile/cownose --sites @data/tensile/cownose/sites.toml --out-file regions.toml {} figures"),
    ("raygait skeleton synth", "--out", "--out-file",
        "--preset cownose {} cownose.csv"),
    ("raygait track synth", "--out", "--out-file",
        "--skeleton @data/skeletons/cownose.csv --theta-max 1.45 --nc 0.2 --ns 0.2 --delta 0.5 --frames 20 {} track.csv"),
    ("raygait simulate", "--strain-map", "--plot",
        "--skeleton @data/skeletons/cownose.csv --theta-max 1.45 --nc 0.2 --ns 0.2 --delta 0.5 --steps 24 {} map"),
    ("raygait simulate", "--deformed", "--plot-deformed",
        "--skeleton @data/skeletons/cownose.csv --theta-max 1.45 --nc 0.2 --ns 0.2 --delta 0.5 --steps 24 {} fin"),
];

/// Every file under `dir`, by relative path, with its bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).expect("read dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).expect("under root");
                out.insert(rel.display().to_string(), std::fs::read(&p).expect("read"));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// Runs one case with `flag` in a fresh folder: (code, stdout, stderr, files).
fn run(
    i: usize,
    command: &str,
    flag: &str,
    args: &str,
) -> (i32, String, String, BTreeMap<String, Vec<u8>>) {
    let dir = temp_dir(&format!("deprecated-{i}-{}", flag.trim_start_matches('-')));
    let mut argv: Vec<String> = command.split(' ').skip(1).map(String::from).collect();
    for a in args.split_whitespace() {
        argv.push(match (a, a.strip_prefix('@')) {
            ("{}", _) => flag.to_string(),
            (_, Some(rel)) => shipped(rel).display().to_string(),
            _ => a.to_string(),
        });
    }
    let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
    let (code, out, err) = raygait(&argv, Some(&dir));
    let written = files(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    (code, out, err, written)
}

#[test]
fn every_deprecated_spelling_works_as_its_new_one_and_warns() {
    for (i, (command, old, new, args)) in CASES.iter().enumerate() {
        let (code_new, out_new, err_new, files_new) = run(i, command, new, args);
        assert_eq!(code_new, 0, "{command} {new}: {err_new}");
        assert!(
            !err_new.contains("deprecated"),
            "{command} {new}: {err_new}"
        );
        let (code_old, out_old, err_old, files_old) = run(i, command, old, args);
        let warning = format!(
            "warning: `{command} {old}` is deprecated and will be removed in the next release: use `{new}`"
        );
        assert!(err_old.contains(&warning), "{command} {old}: {err_old}");
        assert_eq!(err_old.matches("deprecated").count(), 1, "{err_old}");
        assert_eq!(code_old, code_new, "{command} {old}: {err_old}");
        assert_eq!(out_old, out_new, "{command} {old}: stdout differs");
        assert_eq!(
            files_old.keys().collect::<Vec<_>>(),
            files_new.keys().collect::<Vec<_>>(),
            "{command} {old}: other files written"
        );
        for (name, bytes) in &files_new {
            assert!(&files_old[name] == bytes, "{command} {old}: {name} differs");
        }
        assert!(
            !files_new.is_empty() || !out_new.is_empty(),
            "{command}: the case gives nothing to compare"
        );
    }
}

#[test]
fn the_equals_form_of_an_old_spelling_warns_too() {
    let dir = temp_dir("deprecated-equals");
    let skel = shipped("data/skeletons/cownose.csv");
    let (code, _, err) = raygait(
        &[
            "irjp",
            "--skeleton",
            skel.to_str().expect("path"),
            "--out=a.csv",
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("a.csv").is_file());
    assert!(err.contains("`raygait irjp --out` is deprecated"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
