//! Folder outputs destroy nothing (issue 29, item 1): a symlink, FIFO or
//! device inside an output folder is never replaced by a regular file. The
//! run is refused before anything is written, naming the member, and the
//! folder keeps its old set; a run that fails part-way leaves the old set.
//!
//! Every command that writes a folder is run twice: once into an empty
//! folder (what it writes is the list of members to attack, so no name is
//! guessed), then again after some of those files were turned into a FIFO,
//! a symlink to a file outside the folder, and (where mknod is permitted)
//! a character device.

use crate::common::{raygait, shipped, temp_dir};
use raygait::io::OutputSet;
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Path, PathBuf};

fn mkfifo(p: &Path) {
    let ok = std::process::Command::new("mkfifo")
        .arg(p)
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "mkfifo {}", p.display());
}

/// A `/dev/null` look-alike at `p`, or false where mknod is not permitted.
fn null_device(p: &Path) -> bool {
    let ok = std::process::Command::new("mknod")
        .arg(p)
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        eprintln!("note: mknod not permitted here; the device member is not tested");
    }
    ok
}

/// The regular files of `dir`, sorted (relative names, any depth).
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).expect("dir") {
        let e = e.expect("entry");
        let kind = e.file_type().expect("type");
        if kind.is_dir() {
            out.extend(
                files(&e.path())
                    .into_iter()
                    .map(|f| Path::new(&e.file_name()).join(f)),
            );
        } else if kind.is_file() {
            out.push(PathBuf::from(e.file_name()));
        }
    }
    out.sort();
    out
}

/// Runs `args` (with `OUT` standing for the folder) into `out`: first into
/// no folder (exit 0), then with members of what it wrote made special;
/// checks the second run is refused naming one, and leaves all as they were.
fn refused_with_special_members(out: &Path, args: &[&str]) {
    let o = out.display().to_string();
    let args: Vec<&str> = args
        .iter()
        .map(|a| if *a == "OUT" { o.as_str() } else { a })
        .collect();
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 0, "{args:?}: {err}");
    let written = files(out);
    assert!(written.len() >= 2, "{args:?} wrote {written:?}");
    let (fifo, link) = (out.join(&written[0]), out.join(&written[1]));
    let elsewhere = out.with_file_name("elsewhere.txt");
    std::fs::write(&elsewhere, "mine").expect("write");
    std::fs::remove_file(&fifo).expect("rm");
    mkfifo(&fifo);
    std::fs::remove_file(&link).expect("rm");
    std::os::unix::fs::symlink(&elsewhere, &link).expect("symlink");
    let device = written.get(2).map(|w| out.join(w)).filter(|d| {
        std::fs::remove_file(d).expect("rm");
        null_device(d)
    });
    let before: Vec<(PathBuf, Vec<u8>)> = files(out)
        .into_iter()
        .map(|f| {
            let bytes = std::fs::read(out.join(&f)).expect("read");
            (f, bytes)
        })
        .collect();
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 1, "{args:?}: {err}");
    let named: Vec<&PathBuf> = [&fifo, &link]
        .into_iter()
        .chain(device.as_ref())
        .filter(|m| err.contains(&m.display().to_string()))
        .collect();
    assert_eq!(named.len(), 1, "names the member: {err}");
    assert!(err.contains("nothing was written"), "{err}");
    let meta = |p: &Path| std::fs::symlink_metadata(p).expect("still there");
    assert!(meta(&fifo).file_type().is_fifo(), "{args:?}: FIFO kept");
    assert!(meta(&link).file_type().is_symlink(), "{args:?}: link kept");
    assert_eq!(std::fs::read_link(&link).expect("link"), elsewhere);
    assert_eq!(std::fs::read_to_string(&elsewhere).expect("read"), "mine");
    if let Some(d) = &device {
        let m = meta(d);
        assert!(m.file_type().is_char_device(), "{args:?}: device kept");
        assert_eq!(m.rdev(), meta(Path::new("/dev/null")).rdev());
    }
    let after: Vec<(PathBuf, Vec<u8>)> = files(out)
        .into_iter()
        .map(|f| {
            let bytes = std::fs::read(out.join(&f)).expect("read");
            (f, bytes)
        })
        .collect();
    assert_eq!(before, after, "{args:?}: the old set is untouched");
    let parent: Vec<String> = std::fs::read_dir(out.parent().expect("parent"))
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(parent.is_empty(), "no lock or staging left: {parent:?}");
}

fn sk(name: &str) -> String {
    shipped(&format!("data/skeletons/{name}.csv"))
        .display()
        .to_string()
}

fn rg(name: &str) -> String {
    shipped(&format!("data/regions/{name}.toml"))
        .display()
        .to_string()
}

#[test]
fn envelope_and_envelope_merge_keep_special_members() {
    let dir = temp_dir("folders-envelope");
    let (s, r) = (sk("cownose"), rg("cownose"));
    let grid = ["--x", "nc:0:1:2", "--y", "ns:0:1:2"];
    let mut env = vec!["envelope", "--skeleton", &s, "--regions", &r];
    env.extend(grid);
    env.extend(["--out", "OUT"]);
    refused_with_special_members(&dir.join("env").join("o"), &env);
    let parts = dir.join("parts").display().to_string();
    let mut shards = Vec::new();
    for i in 1..=2 {
        let shard = format!("{i}/2");
        let mut a = vec!["envelope", "--skeleton", &s, "--regions", &r];
        a.extend(grid);
        a.extend(["--out", &parts, "--shard", &shard]);
        let (code, _, err) = raygait(&a, None);
        assert_eq!(code, 0, "{err}");
        shards.push(format!("{parts}/envelope.shard-{i}-of-2.json"));
    }
    let merge = ["envelope", "merge", &shards[0], &shards[1], "--out", "OUT"];
    refused_with_special_members(&dir.join("merge").join("o"), &merge);
}

#[test]
fn swap_pareto_local_sensitivity_and_vtk_keep_special_members() {
    let dir = temp_dir("folders-studies");
    let (s, r) = (sk("cownose"), rg("cownose"));
    let problem = dir.join("swap.toml");
    std::fs::write(
        &problem,
        format!(
            "kind = \"swap\"\nsteps = 12\noutput_dir = \"swap/o\"\n\
             [[skeleton]]\nname = \"cownose\"\nskeleton = {s:?}\nregions = {r:?}\n\
             [[inputs]]\nname = \"cownose\"\ngait = {{ theta_max_deg = 1.45, nc = 0.2, ns = 0.2, delta_deg = 0.5 }}\n"
        ),
    )
    .expect("problem");
    let p = problem.display().to_string();
    // `OUT` is unused: the problem names its folder.
    let out = dir.join("swap").join("o");
    refused_with_special_members(&out, &["run", &p]);
    let pareto = [
        "hydro",
        "pareto",
        "--skeleton",
        &s,
        "--regions",
        &r,
        "--speed",
        "0.688",
        "--frequency",
        "1.41",
        "--fix",
        "ns=0.2",
        "--bounds",
        "nc=0:0.6",
        "--delta-ratio",
        "0.3448",
        "--points",
        "4",
        "--out",
        "OUT",
    ];
    refused_with_special_members(&dir.join("pareto").join("o"), &pareto);
    let local = [
        "sensitivity",
        "local",
        "--skeleton",
        &s,
        "--regions",
        &r,
        "--level",
        "1",
        "--steps",
        "24",
        "--out",
        "OUT",
    ];
    refused_with_special_members(&dir.join("local").join("o"), &local);
    let vtk = [
        "simulate",
        "--skeleton",
        &s,
        "--theta-max",
        "1",
        "--nc",
        "0.2",
        "--ns",
        "0",
        "--delta",
        "0",
        "--steps",
        "4",
        "--vtk",
        "OUT",
    ];
    refused_with_special_members(&dir.join("vtk").join("o"), &vtk);
}

fn limits_args(extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "limits",
        "--tests",
        "data/tensile/cownose",
        "--sites",
        "data/tensile/cownose/sites.toml",
    ]
    .map(String::from)
    .to_vec();
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

#[test]
fn limits_keeps_special_members_and_a_failed_figure_leaves_the_old_files() {
    let dir = temp_dir("folders-limits");
    let args = limits_args(&["--output-dir", "OUT"]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    refused_with_special_members(&dir.join("set").join("o"), &args);
    // Without a folder: the region file and samples.csv stay old when a
    // figure cannot be written (its path is a folder).
    let (regions, samples, plots) = (dir.join("regions.toml"), dir.join("s.csv"), dir.join("p"));
    std::fs::write(&regions, "old").expect("write");
    std::fs::write(&samples, "old").expect("write");
    std::fs::create_dir_all(plots.join("bars_cownose.png")).expect("dir");
    let a = limits_args(&[
        "--out-file",
        regions.to_str().expect("utf-8"),
        "--samples-csv",
        samples.to_str().expect("utf-8"),
        "--plot-dir",
        plots.to_str().expect("utf-8"),
    ]);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let (code, _, err) = raygait(&a, None);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("bars_cownose.png"), "{err}");
    assert_eq!(std::fs::read_to_string(&regions).expect("read"), "old");
    assert_eq!(std::fs::read_to_string(&samples).expect("read"), "old");
    assert!(!plots.join("curves_cownose.svg").exists(), "no figure");
    std::fs::remove_dir(plots.join("bars_cownose.png")).expect("rm");
    let (code, _, err) = raygait(&a, None);
    assert_eq!(code, 0, "{err}");
    assert_ne!(std::fs::read_to_string(&regions).expect("read"), "old");
    assert!(plots.join("bars_cownose.png").is_file());
}

#[test]
fn a_member_made_special_during_a_run_is_refused_at_commit_with_the_folder_untouched() {
    let parent = temp_dir("folders-commit");
    let out = parent.join("o");
    std::fs::create_dir_all(out.join("sub")).expect("dir");
    std::fs::write(out.join("a.csv"), "old a").expect("write");
    std::fs::write(out.join("sub/b.csv"), "old b").expect("write");
    let set = OutputSet::open(&out).expect("open");
    set.write("a.csv", b"new a").expect("stage");
    std::os::unix::fs::symlink("../a.csv", out.join("sub/link")).expect("link");
    let e = set.commit().expect_err("refused");
    let msg = e.to_string();
    // The message docs/reference-exit-codes.md quotes.
    assert_eq!(
        msg,
        format!(
            "{}: is a symlink inside an output folder, which holds only files and folders: raygait would replace it by a regular file, so nothing was written; move it out, or choose another output folder",
            out.join("sub/link").display()
        )
    );
    assert_eq!(
        std::fs::read_to_string(out.join("a.csv")).expect("a"),
        "old a"
    );
    std::fs::remove_file(out.join("sub/link")).expect("rm");
    // A folder where the new set has a file (and the reverse) is refused
    // too: the swap would drop the folder's contents.
    let set = OutputSet::open(&out).expect("open");
    set.write("sub", b"a file now").expect("stage");
    let e = set.commit().expect_err("refused");
    assert!(e.to_string().contains("is a folder where"), "{e}");
    assert_eq!(
        std::fs::read_to_string(out.join("sub/b.csv")).expect("b"),
        "old b"
    );
    let set = OutputSet::open(&out).expect("open");
    set.write("a.csv/x", b"a folder now").expect("stage");
    let e = set.commit().expect_err("refused");
    assert!(e.to_string().contains("is a file where"), "{e}");
    assert_eq!(
        std::fs::read_to_string(out.join("a.csv")).expect("a"),
        "old a"
    );
    let left: Vec<_> = std::fs::read_dir(&parent).expect("dir").collect();
    assert_eq!(left.len(), 1, "only the folder: {left:?}");
}
