//! Outputs never destroy what they replace (issue 12, section 2): devices
//! and FIFOs are written in place, symlinks are followed, write errors are
//! errors, and a folder of outputs is replaced as a whole under a lock.
//!
//! The devices are look-alikes made here with `mknod`; no test points an
//! output at the real /dev/null or /dev/full.

use crate::common::{raygait, shipped, temp_dir};
use raygait::error::Error;
use raygait::io::{write_atomic, OutputSet};
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Path, PathBuf};

/// A dead PID: above Linux's largest `pid_max` (2^22).
const DEAD_PID: u32 = 4_000_000_000;

/// Makes character device `name` (major, minor) in `dir`, or None (with a
/// note) where mknod is not permitted.
fn char_device(dir: &Path, name: &str, major: u32, minor: u32) -> Option<PathBuf> {
    let p = dir.join(name);
    let ok = std::process::Command::new("mknod")
        .arg(&p)
        .arg("c")
        .arg(major.to_string())
        .arg(minor.to_string())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        eprintln!("note: mknod not permitted here; skipping the device part of this test");
        return None;
    }
    Some(p)
}

fn assert_char_device(p: &Path, major: u64, minor: u64) {
    let m = std::fs::symlink_metadata(p).expect("still there");
    assert!(
        m.file_type().is_char_device(),
        "{} is still a device",
        p.display()
    );
    let rdev = m.rdev();
    assert_eq!(((rdev >> 8) & 0xfff, rdev & 0xff), (major, minor));
}

#[test]
fn a_null_look_alike_survives_as_a_device_and_a_full_one_is_an_error() {
    let dir = temp_dir("devices");
    let Some(null) = char_device(&dir, "null", 1, 3) else {
        return;
    };
    let full = char_device(&dir, "full", 1, 7).expect("mknod worked once");
    write_atomic(&null, b"step,value\n1,2\n").expect("a null device takes anything");
    assert_char_device(&null, 1, 3);
    let e = write_atomic(&full, b"step,value\n1,2\n").expect_err("a full device is an error");
    match &e {
        Error::Io { path, os } => {
            assert_eq!(path, &full);
            assert_eq!(os.raw_os_error(), Some(28), "ENOSPC: {os}");
        }
        other => panic!("an I/O error, not {other:?}"),
    }
    assert_char_device(&full, 1, 7);
    // No temporary was made beside them.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn a_command_writing_to_a_full_device_fails_with_exit_code_1() {
    let dir = temp_dir("devices-cli");
    let Some(full) = char_device(&dir, "full", 1, 7) else {
        return;
    };
    let sk = shipped("data/skeletons/cownose.csv");
    let (code, _, err) = raygait(
        &[
            "simulate",
            "--skeleton",
            &sk.display().to_string(),
            "--theta-max",
            "1",
            "--nc",
            "0",
            "--ns",
            "0",
            "--delta",
            "0",
            "--links-csv",
            &full.display().to_string(),
        ],
        None,
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains(&full.display().to_string()), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    assert_char_device(&full, 1, 7);
}

#[test]
fn a_fifo_is_written_in_place_and_survives() {
    let dir = temp_dir("fifo");
    let fifo = dir.join("pipe");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(&fifo).expect("read the fifo"))
    };
    let bytes = b"radial,joint\n1,0\n".repeat(10_000);
    write_atomic(&fifo, &bytes).expect("written");
    assert_eq!(reader.join().expect("reader"), bytes);
    let m = std::fs::symlink_metadata(&fifo).expect("still there");
    assert!(m.file_type().is_fifo(), "still a FIFO");
}

#[test]
fn a_symlink_is_followed_and_its_target_replaced() {
    let dir = temp_dir("symlink");
    let real = dir.join("real.csv");
    std::fs::write(&real, "old\n").expect("write");
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).expect("link");
    write_atomic(&link, b"new\n").expect("written");
    assert!(std::fs::symlink_metadata(&link)
        .expect("link")
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&real).expect("real"), "new\n");
    // A dangling link: the file it names is created, the link kept.
    let dangling = dir.join("dangling.csv");
    std::os::unix::fs::symlink("made.csv", &dangling).expect("link");
    write_atomic(&dangling, b"made\n").expect("written");
    assert!(std::fs::symlink_metadata(&dangling)
        .expect("link")
        .file_type()
        .is_symlink());
    assert_eq!(
        std::fs::read_to_string(dir.join("made.csv")).expect("made"),
        "made\n"
    );
}

#[test]
fn a_folder_given_as_an_output_file_is_refused_by_name() {
    let dir = temp_dir("folder-as-file");
    let e = write_atomic(&dir, b"x").expect_err("refused");
    assert!(matches!(e, Error::Output { .. }), "{e:?}");
    assert!(e.to_string().contains("is a folder"), "{e}");
    let file = dir.join("file");
    std::fs::write(&file, "x").expect("write");
    let e = write_atomic(&file.join("inner.csv"), b"x").expect_err("refused");
    assert_eq!(
        e.to_string(),
        format!(
            "{}: is a file, not a folder: remove it or choose another output folder",
            file.display()
        )
    );
}

#[test]
fn stray_temporaries_of_dead_runs_are_removed_by_the_next_write() {
    let dir = temp_dir("stray");
    let stray = dir.join(format!(".out.csv.{DEAD_PID}.tmp"));
    let other = dir.join(format!(".other.csv.{DEAD_PID}.tmp"));
    std::fs::write(&stray, "torn").expect("write");
    std::fs::write(&other, "torn").expect("write");
    write_atomic(&dir.join("out.csv"), b"whole\n").expect("written");
    assert!(!stray.exists(), "the stray temporary of out.csv is gone");
    assert!(
        other.exists(),
        "another file's temporary is left to its own writes"
    );
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).expect("read")
}

#[test]
fn an_output_set_leaves_the_old_set_or_the_new_one() {
    let parent = temp_dir("set");
    let out = parent.join("out");
    std::fs::create_dir(&out).expect("dir");
    for (f, t) in [
        ("a.csv", "old a"),
        ("b.csv", "old b"),
        ("notes.txt", "mine"),
    ] {
        std::fs::write(out.join(f), t).expect("write");
    }
    // Abandoned half-way: the old set untouched, nothing left beside it.
    {
        let set = OutputSet::open(&out).expect("open");
        set.write("a.csv", b"new a").expect("stage");
        assert_eq!(
            read(&out.join("a.csv")),
            "old a",
            "nothing shows before commit"
        );
    }
    assert_eq!(read(&out.join("a.csv")), "old a");
    assert_eq!(read(&out.join("b.csv")), "old b");
    assert_eq!(names(&parent), ["out"]);
    // Committed: the new set, and the folder's other files kept.
    let set = OutputSet::open(&out).expect("open");
    set.write("a.csv", b"new a").expect("stage");
    set.write("b.csv", b"new b").expect("stage");
    set.write("sub/c.csv", b"new c").expect("stage");
    let written = set.commit().expect("commit");
    assert_eq!(
        written,
        [out.join("a.csv"), out.join("b.csv"), out.join("sub/c.csv")],
        "under the folder as given"
    );
    assert_eq!(read(&out.join("a.csv")), "new a");
    assert_eq!(read(&out.join("b.csv")), "new b");
    assert_eq!(read(&out.join("sub/c.csv")), "new c");
    assert_eq!(read(&out.join("notes.txt")), "mine");
    assert_eq!(
        names(&parent),
        ["out"],
        "no lock, staging or old folder left"
    );
}

#[test]
fn an_output_set_through_a_symlinked_folder_keeps_the_link() {
    let parent = temp_dir("set-link");
    std::fs::create_dir(parent.join("real")).expect("dir");
    std::os::unix::fs::symlink("real", parent.join("out")).expect("link");
    let set = OutputSet::open(&parent.join("out")).expect("open");
    set.write("a.csv", b"new").expect("stage");
    set.commit().expect("commit");
    let link = std::fs::symlink_metadata(parent.join("out")).expect("link");
    assert!(link.file_type().is_symlink());
    assert_eq!(read(&parent.join("real/a.csv")), "new");
}

#[test]
fn a_second_run_into_a_locked_folder_is_refused_naming_the_folder_and_the_pid() {
    let parent = temp_dir("locked");
    let out = parent.join("out");
    let held = OutputSet::open(&out).expect("first run");
    let e = OutputSet::open(&out).expect_err("second run refused");
    let msg = e.to_string();
    assert!(msg.starts_with(&out.display().to_string()), "{msg}");
    assert!(
        msg.contains(&format!("PID {}", std::process::id())),
        "{msg}"
    );
    // Another process, through `raygait run`.
    let problem = parent.join("p.toml");
    let sk = shipped("data/skeletons/cownose.csv");
    std::fs::write(
        &problem,
        format!(
            "kind = \"simulate\"\nskeleton = \"{}\"\nsteps = 4\noutput_dir = \"out\"\n\n\
             [gait]\ntheta_max_deg = 1\nnc = 0\nns = 0\ndelta_deg = 0\n",
            sk.display()
        ),
    )
    .expect("problem");
    let p = problem.display().to_string();
    let (code, _, err) = raygait(&["run", &p], None);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(&format!("PID {}", std::process::id())),
        "{err}"
    );
    assert!(
        err.contains(&out.display().to_string()),
        "names the folder: {err}"
    );
    assert!(!out.join("summary.json").exists());
    drop(held);
    let (code, stdout, err) = raygait(&["run", &p], None);
    assert_eq!(code, 0, "{err}");
    assert!(
        !stdout.contains("warning"),
        "a lock released cleanly is not stale: {stdout}"
    );
    assert!(out.join("summary.json").is_file());
    assert!(out.join("links.csv").is_file());
}

#[test]
fn a_stale_lock_is_taken_over_with_a_warning() {
    let parent = temp_dir("stale");
    let out = parent.join("out");
    std::fs::write(parent.join(".out.lock"), DEAD_PID.to_string()).expect("lock");
    let set = OutputSet::open(&out).expect("a stale lock is taken over");
    let w = set.warnings().join("\n");
    assert!(w.contains(&format!("PID {DEAD_PID}")), "{w}");
    assert!(w.contains("no longer running"), "{w}");
    assert_eq!(
        read(&parent.join(".out.lock")),
        std::process::id().to_string(),
        "the lock now names this run"
    );
    drop(set);
    assert_eq!(names(&parent), Vec::<String>::new());
}

#[test]
fn an_interrupted_commit_is_put_right_by_the_next_run() {
    let parent = temp_dir("interrupted");
    let out = parent.join("out");
    // Killed between the two renames: the old set aside, no target.
    let old = parent.join(format!(".out.old.{DEAD_PID}"));
    let staging = parent.join(format!(".out.staging.{DEAD_PID}"));
    std::fs::create_dir(&old).expect("dir");
    std::fs::create_dir(&staging).expect("dir");
    std::fs::write(old.join("a.csv"), "old a").expect("write");
    std::fs::write(staging.join("a.csv"), "half").expect("write");
    let set = OutputSet::open(&out).expect("open");
    assert_eq!(read(&out.join("a.csv")), "old a", "the old set is back");
    let w = set.warnings().join("\n");
    assert!(w.contains("restored the previous outputs"), "{w}");
    assert!(w.contains(&staging.display().to_string()), "{w}");
    drop(set);
    assert_eq!(names(&parent), ["out"]);
}

#[test]
fn an_output_folder_that_is_a_file_is_refused_once_by_name() {
    let parent = temp_dir("folder-is-file");
    let out = parent.join("out");
    std::fs::write(&out, "x").expect("write");
    let e = OutputSet::open(&out).expect_err("refused");
    assert_eq!(
        e.to_string(),
        format!(
            "{}: is a file, not a folder: remove it or choose another output folder",
            out.display()
        )
    );
}

fn envelope_args(out: &str, extra: &[&str]) -> Vec<String> {
    let sk = shipped("data/skeletons/cownose.csv").display().to_string();
    let rg = shipped("data/regions/cownose.toml").display().to_string();
    let mut v: Vec<String> = [
        "envelope",
        "--skeleton",
        &sk,
        "--regions",
        &rg,
        "--x",
        "nc:0:1:2",
        "--y",
        "ns:0:1:2",
        "--out",
        out,
    ]
    .map(String::from)
    .to_vec();
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

#[test]
fn envelope_outputs_are_one_set_under_the_lock() {
    let parent = temp_dir("env-set");
    let out = parent.join("env");
    let o = out.display().to_string();
    let held = OutputSet::open(&out).expect("held");
    let args = envelope_args(&o, &[]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(&format!("PID {}", std::process::id())),
        "{err}"
    );
    assert!(
        !out.join("envelope.json").exists(),
        "refused before any work"
    );
    drop(held);
    std::fs::create_dir_all(&out).expect("dir");
    std::fs::write(out.join("envelope.csv"), "old").expect("old");
    std::fs::write(out.join("mine.txt"), "kept").expect("mine");
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        names(&out),
        [
            "envelope.csv",
            "envelope.json",
            "envelope.png",
            "envelope.svg",
            "mine.txt"
        ],
        "the new set, the folder's other files, and no checkpoint"
    );
    assert_ne!(read(&out.join("envelope.csv")), "old");
    assert_eq!(names(&parent), ["env"]);
    // Saved with a byte-order mark, the envelope still reads.
    let json = out.join("envelope.json");
    let mut bytes = raygait::io::BOM.to_vec();
    bytes.extend(std::fs::read(&json).expect("json"));
    let bom = parent.join("bom.json");
    std::fs::write(&bom, bytes).expect("write");
    let plain = raygait::analysis::envelope::Envelope::read(&json).expect("plain");
    let with = raygait::analysis::envelope::Envelope::read(&bom).expect("with a BOM");
    assert_eq!(plain.cells.len(), with.cells.len());
    let b = bom.display().to_string();
    let (code, _, err) = raygait(&["envelope", "query", &b, "--amplitude", "NaN"], None);
    assert_eq!(code, 1, "NaN is not a demand: {err}");
    assert!(err.contains("finite"), "{err}");
}
