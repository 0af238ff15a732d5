//! Shared test helpers.
#![allow(dead_code)]

use nalgebra::Point3;
use raygait::io::skeleton::read_skeleton;
use raygait::model::skeleton::{Skeleton, SkeletonOptions};
use std::path::{Path, PathBuf};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A shipped file, by path relative to the repository root.
pub fn shipped(rel: &str) -> PathBuf {
    root().join(rel)
}

/// A shipped skeleton.
pub fn skeleton(name: &str) -> Skeleton {
    let p = shipped(&format!("data/skeletons/{name}.csv"));
    read_skeleton(&p, SkeletonOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// A skeleton from chains given as (x, y) lists.
pub fn chains(cs: &[&[(f64, f64)]]) -> Skeleton {
    let c: Vec<Vec<Point3<f64>>> = cs
        .iter()
        .map(|c| c.iter().map(|&(x, y)| Point3::new(x, y, 0.0)).collect())
        .collect();
    Skeleton::from_chains(&c, Path::new("<test>")).unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh, empty temporary folder for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("raygait-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Runs the raygait binary; returns (exit code, stdout, stderr).
pub fn raygait(args: &[&str], cwd: Option<&Path>) -> (i32, String, String) {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_raygait"));
    cmd.args(args);
    cmd.current_dir(cwd.map_or_else(root, Path::to_path_buf));
    let out = cmd.output().expect("run raygait");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Copies the folder `from` to `to`, recursively.
pub fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read dir") {
        let e = e.expect("entry");
        let target = to.join(e.file_name());
        if e.file_type().expect("type").is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).expect("copy");
        }
    }
}

/// A folder holding `data/skeletons/cownose.csv` and
/// `data/regions/cownose.toml` as the first wave shipped them: the legacy
/// skeleton, whose header named its old name and path, under that name. Runs
/// recorded before the reconstruction (tests/data/envelope_v1) remake in it
/// byte for byte.
pub fn first_wave_cownose(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    std::fs::create_dir_all(dir.join("data/skeletons")).expect("dir");
    std::fs::create_dir_all(dir.join("data/regions")).expect("dir");
    let legacy =
        std::fs::read_to_string(shipped("data/skeletons/legacy_cownose.csv")).expect("legacy");
    let was = legacy
        .replacen("skeleton `legacy_cownose`", "skeleton `cownose`", 1)
        .replacen(
            "--out-file data/skeletons/legacy_cownose.csv",
            "--out-file data/skeletons/cownose.csv",
            1,
        );
    assert_ne!(was, legacy, "the legacy header names its remake path");
    std::fs::write(dir.join("data/skeletons/cownose.csv"), was).expect("skeleton");
    std::fs::copy(
        shipped("data/regions/cownose.toml"),
        dir.join("data/regions/cownose.toml"),
    )
    .expect("regions");
    dir
}
