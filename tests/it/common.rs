//! Shared test helpers.
#![allow(dead_code)]

use nalgebra::Point3;
use raygait::io::skeleton::read_skeleton;
use raygait::model::skeleton::{Skeleton, SkeletonOptions};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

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

/// Shipped folders a command may name relative to the repository root,
/// linked into every [`sandbox`]: read through the link, never written.
const LINKED: [&str; 2] = ["data", "tests/data"];

/// Shipped folders copied into every [`sandbox`], not linked: a problem
/// file resolves its outputs against its own folder (`output_dir =
/// "../out/x"`), which through a link would land in the checkout.
const COPIED: [&str; 1] = ["problems"];

/// A fresh temporary folder that stands in for the repository root: the
/// shipped inputs at their usual relative paths ([`LINKED`], [`COPIED`]),
/// and nothing else, so what a command run in it writes stays in it.
pub fn sandbox(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    for rel in LINKED {
        let link = dir.join(rel);
        if let Some(parent) = link.parent() {
            std::fs::create_dir_all(parent).expect("sandbox dir");
        }
        std::os::unix::fs::symlink(shipped(rel), &link).expect("sandbox link");
    }
    for rel in COPIED {
        copy_tree(&shipped(rel), &dir.join(rel));
    }
    dir
}

/// A fresh [`sandbox`] of its own for each call, so runs share nothing.
pub fn fresh_sandbox() -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    sandbox(&format!("sandbox-{}", NEXT.fetch_add(1, Ordering::Relaxed)))
}

/// The raygait binary, to be run in `cwd`.
pub fn raygait_in(cwd: &Path) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_raygait"));
    cmd.current_dir(cwd);
    cmd
}

/// Runs the raygait binary in `cwd`, or when that is None in a
/// [`fresh_sandbox`] (removed afterwards: none of its files is returned);
/// returns (exit code, stdout, stderr). No run writes into the checkout.
pub fn raygait(args: &[&str], cwd: Option<&Path>) -> (i32, String, String) {
    let scratch = cwd.is_none().then(fresh_sandbox);
    let dir = cwd.or(scratch.as_deref()).expect("a folder to run in");
    let out = raygait_in(dir).args(args).output().expect("run raygait");
    if let Some(s) = scratch {
        // Removes the links, not what they point to.
        let _ = std::fs::remove_dir_all(s);
    }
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
/// skeleton, whose header named its old name and path, under that name, and
/// the regions without the `distribution = "normal"` keys and the header
/// lines that say why (issue 27; a region without the key is normal). Runs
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
    let regions = std::fs::read_to_string(shipped("data/regions/cownose.toml")).expect("regions");
    let mut why = false;
    let first: String = regions
        .lines()
        .filter(|l| {
            why = (why || l.starts_with("# Law: ")) && !l.starts_with("# Strains are");
            !why && *l != "distribution = \"normal\""
        })
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(first.len() < regions.len(), "the regions say their law");
    std::fs::write(dir.join("data/regions/cownose.toml"), first).expect("regions");
    dir
}

/// Makes the process `cmd` starts end at a known point of its output: the
/// kernel cuts the first write that would take any file it writes past
/// `bytes` at `bytes`, and the next one ends the process by SIGXFSZ, with
/// no chance to clean up, as a kill. A timed kill lands anywhere; this one
/// lands at the same byte on every run. Core dumps are off, so the signal
/// leaves no core file behind.
pub fn killed_at_byte(cmd: &mut Command, bytes: libc::rlim_t) -> &mut Command {
    use std::os::unix::process::CommandExt;
    let limit = |n| libc::rlimit {
        rlim_cur: n,
        rlim_max: n,
    };
    let (core, size) = (limit(0), limit(bytes));
    // SAFETY: between fork and exec the closure only calls setrlimit and
    // signal, which are async-signal-safe, and allocates nothing.
    unsafe {
        cmd.pre_exec(move || {
            let ok = libc::setrlimit(libc::RLIMIT_CORE, &core) == 0
                && libc::setrlimit(libc::RLIMIT_FSIZE, &size) == 0
                && libc::signal(libc::SIGXFSZ, libc::SIG_DFL) != libc::SIG_ERR;
            if ok {
                Ok(())
            } else {
                Err(std::io::Error::last_os_error())
            }
        })
    }
}

/// Whether `status` is that of a run [`killed_at_byte`].
pub fn killed_by_the_size_limit(status: std::process::ExitStatus) -> bool {
    use std::os::unix::process::ExitStatusExt;
    status.signal() == Some(libc::SIGXFSZ)
}
