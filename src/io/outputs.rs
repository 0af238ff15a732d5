//! A set of output files written into one folder as a whole: the folder
//! holds either the old set or the new one, never a mix.
//!
//! [`OutputSet::open`] locks the folder (a `.<name>.lock` file beside it,
//! holding the PID), removes what an interrupted run left behind, and
//! creates a staging folder `.<name>.staging.<pid>` beside the target.
//! Files are written into the staging folder; [`OutputSet::commit`] carries
//! over (hard-links, or copies) every entry of the old folder that the new
//! set does not replace, then swaps the folders by two renames. A run killed
//! between the two renames leaves `.<name>.old.<pid>`, which the next
//! `open` puts back if the target is missing.
//!
//! The lock is an OS file lock, so a run that dies (even by SIGKILL) frees
//! it; the PID left in the file is then reported as a stale lock taken over.
//!
//! An output folder holds only regular files and folders. A member that is
//! anything else (a symlink, FIFO, socket or device) cannot be swapped with
//! the rest of the set without replacing it by a regular file (issue 29,
//! item 1), so the run is refused, naming the member: by [`OutputSet::open`]
//! before anything is staged, and again by [`OutputSet::commit`] (for one
//! made while the run worked) before the folder is touched. The same holds
//! for a folder where the new set has a file, or a file where it has a
//! folder.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Folder `dir` being rewritten as a whole; see the module docs. Dropping
/// it without [`OutputSet::commit`] leaves the old folder untouched.
#[derive(Debug)]
pub struct OutputSet {
    given: PathBuf,
    target: PathBuf,
    staging: PathBuf,
    warnings: Vec<String>,
    // Declared last: dropped after the staging folder is removed.
    _lock: Lock,
}

impl OutputSet {
    /// Locks output folder `dir` and opens a staging folder beside it. A
    /// symlink to a folder is followed: the folder it names is rewritten.
    ///
    /// Refused when `dir` is a file, when it is (or holds) the current
    /// folder, when it holds a member that is not a regular file or folder
    /// (the error names the member; see the module docs), or while another
    /// run holds its lock (the error names the folder and that run's PID).
    /// A lock left by a run that died is taken over, with a warning in
    /// [`OutputSet::warnings`].
    pub fn open(dir: &Path) -> Result<OutputSet> {
        let target = match std::fs::canonicalize(dir) {
            Ok(real) => real,
            Err(_) => std::path::absolute(dir).map_err(|e| Error::io(dir, e))?,
        };
        let (Some(parent), Some(name)) = (target.parent(), target.file_name()) else {
            return Err(Error::output(dir, "is not a folder name: name a folder"));
        };
        if std::fs::metadata(&target).is_ok_and(|m| !m.is_dir()) {
            return Err(Error::output(
                dir,
                "is a file, not a folder: remove it or choose another output folder",
            ));
        }
        let cwd = std::env::current_dir().and_then(std::fs::canonicalize);
        if cwd.is_ok_and(|c| c.starts_with(&target)) {
            return Err(Error::output(
                dir,
                "is the current folder or holds it: choose an output folder of its own",
            ));
        }
        crate::io::create_folder(parent)?;
        let name = name.to_string_lossy().into_owned();
        let mut warnings = Vec::new();
        let lock = Lock::take(&parent.join(format!(".{name}.lock")), dir, &mut warnings)?;
        let mut set = OutputSet {
            given: dir.to_path_buf(),
            target: target.clone(),
            staging: parent.join(format!(".{name}.staging.{}", std::process::id())),
            warnings,
            _lock: lock,
        };
        set.recover(parent, &name)?;
        if set.target.is_dir() {
            check_members(&set.target, &set.given)?;
        }
        std::fs::create_dir(&set.staging).map_err(|e| Error::io(&set.staging, e))?;
        Ok(set)
    }

    /// Warnings from opening (a stale lock taken over, an interrupted run
    /// cleaned up), for the caller to show.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The warnings as a report prints them, one `warning: ...` line each.
    pub(crate) fn warning_lines(&self) -> Vec<String> {
        self.warnings
            .iter()
            .map(|w| format!("warning: {w}"))
            .collect()
    }

    /// The folder the set is committed to (absolute, symlinks resolved).
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Where output `name` (relative to the folder) is staged; pass it to a
    /// writer that takes a path, such as `plot::save`.
    pub fn path(&self, name: impl AsRef<Path>) -> PathBuf {
        self.staging.join(name)
    }

    /// Stages `bytes` as output `name` (relative to the folder).
    pub fn write(&self, name: impl AsRef<Path>, bytes: &[u8]) -> Result<()> {
        crate::io::write_atomic(&self.path(name), bytes)
    }

    /// Makes the staged files the folder's contents, keeping the old
    /// folder's other entries, and returns the final path of every staged
    /// file (sorted), under the folder as given to [`OutputSet::open`].
    /// Refused, with the folder untouched, when the old folder holds a
    /// member that is not a regular file or folder, or one whose kind
    /// (file or folder) differs from the new set's (the error names it).
    pub fn commit(self) -> Result<Vec<PathBuf>> {
        let staged = list_files(&self.staging, Path::new(""))?;
        if self.target.is_dir() {
            carry_over(&self.target, &self.staging, &self.given)?;
            let old = self.old_path();
            std::fs::rename(&self.target, &old).map_err(|e| Error::io(&self.target, e))?;
            if let Err(e) = std::fs::rename(&self.staging, &self.target) {
                // Put the old set back; the next open does it if this fails.
                let _ = std::fs::rename(&old, &self.target);
                return Err(Error::io(&self.target, e));
            }
            std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, e))?;
        } else {
            std::fs::rename(&self.staging, &self.target).map_err(|e| Error::io(&self.target, e))?;
        }
        Ok(staged.into_iter().map(|p| self.given.join(p)).collect())
    }

    fn old_path(&self) -> PathBuf {
        let name = self
            .staging
            .file_name()
            .unwrap_or_default()
            .to_string_lossy();
        self.staging
            .with_file_name(name.replacen(".staging.", ".old.", 1))
    }

    /// Removes stagings of earlier runs; puts back an old folder that an
    /// interrupted commit left without a replacement. Runs under the lock,
    /// so nothing found here belongs to a live run.
    fn recover(&mut self, parent: &Path, name: &str) -> Result<()> {
        let Ok(entries) = std::fs::read_dir(parent) else {
            return Ok(());
        };
        for e in entries.flatten() {
            let file = e.file_name().to_string_lossy().into_owned();
            let p = e.path();
            if file.starts_with(&format!(".{name}.staging.")) {
                std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?;
                self.warnings.push(format!(
                    "removed {}, left by an interrupted run",
                    p.display()
                ));
            } else if file.starts_with(&format!(".{name}.old.")) {
                if self.target.exists() {
                    std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?;
                } else {
                    std::fs::rename(&p, &self.target).map_err(|e| Error::io(&p, e))?;
                    self.warnings.push(format!(
                        "{}: restored the previous outputs after an interrupted run",
                        self.target.display()
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        // Best effort: a staging folder left here is removed by the next open.
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}

/// The lock of folder `dir`: file `lock` beside it, held with an OS file
/// lock (released by the kernel when its holder dies, however it dies) and
/// holding the holder's PID for the messages.
#[derive(Debug)]
struct Lock {
    path: PathBuf,
    file: std::fs::File,
}

impl Lock {
    fn take(path: &Path, dir: &Path, warnings: &mut Vec<String>) -> Result<Lock> {
        use std::io::{Read, Seek, Write};
        let io = |e| Error::io(path, e);
        // A few tries: a lock file removed by its holder between our open and
        // our lock is an inode no other run will see, so it is opened again.
        for _ in 0..8 {
            let mut file = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(path)
                .map_err(io)?;
            let mut text = String::new();
            if let Err(std::fs::TryLockError::WouldBlock) = file.try_lock() {
                let _ = file.read_to_string(&mut text);
                let holder = text.trim();
                let holder = if holder.is_empty() { "unknown" } else { holder };
                return Err(Error::output(
                    dir,
                    format!(
                        "another run (PID {holder}) is writing this folder: wait for it to end, or choose another folder (lock {})",
                        path.display()
                    ),
                ));
            }
            if !same_file(&file, path) {
                continue;
            }
            file.read_to_string(&mut text).map_err(io)?;
            let stale = text.trim();
            if !stale.is_empty() {
                warnings.push(format!(
                    "{}: took over the lock of PID {stale}, which is no longer running",
                    dir.display()
                ));
            }
            file.set_len(0).map_err(io)?;
            file.rewind().map_err(io)?;
            file.write_all(std::process::id().to_string().as_bytes())
                .and_then(|()| file.sync_all())
                .map_err(io)?;
            return Ok(Lock {
                path: path.to_path_buf(),
                file,
            });
        }
        Err(Error::output(
            dir,
            "its lock keeps changing hands: try again",
        ))
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        // Removed while still held, so no other run takes a lock on the
        // removed file (`same_file` makes a waiting run open it again).
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// Whether open `file` is still the file at `path`.
#[cfg(unix)]
fn same_file(file: &std::fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &std::fs::File, path: &Path) -> bool {
    path.is_file()
}

/// Whether process `pid` runs (Linux `/proc`; elsewhere every PID is taken
/// to run, so nothing it may still be writing is removed).
fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// Removes files in `dir` named `<prefix><pid><suffix>` whose process no
/// longer runs: temporaries left by an interrupted write.
pub(crate) fn remove_stray(dir: &Path, prefix: &str, suffix: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name();
        let file = file.to_string_lossy();
        let pid = file
            .strip_prefix(prefix)
            .and_then(|r| r.strip_suffix(suffix))
            .and_then(|p| p.parse::<u32>().ok());
        if pid.is_some_and(|p| !process_alive(p)) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Every file under `dir`, relative to `rel`'s root.
fn list_files(dir: &Path, rel: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let e = e.map_err(|e| Error::io(dir, e))?;
        let r = rel.join(e.file_name());
        if e.path().is_dir() {
            out.extend(list_files(&e.path(), &r)?);
        } else {
            out.push(r);
        }
    }
    out.sort();
    Ok(out)
}

/// Refuses folder `dir` (named `given` in the error) if it holds, at any
/// depth, a member that is not a regular file or a folder.
fn check_members(dir: &Path, given: &Path) -> Result<()> {
    for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let e = e.map_err(|e| Error::io(dir, e))?;
        let kind = e.file_type().map_err(|err| Error::io(&e.path(), err))?;
        let named = given.join(e.file_name());
        if kind.is_dir() {
            check_members(&e.path(), &named)?;
        } else if !kind.is_file() {
            return Err(special_member(&named, kind));
        }
    }
    Ok(())
}

/// The refusal of output-folder member `named`, of file type `kind`.
fn special_member(named: &Path, kind: std::fs::FileType) -> Error {
    Error::output(
        named,
        format!(
            "is a {} inside an output folder, which holds only files and folders: raygait would replace it by a regular file, so nothing was written; move it out, or choose another output folder",
            kind_name(kind)
        ),
    )
}

#[cfg(unix)]
fn kind_name(kind: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_symlink() {
        "symlink"
    } else if kind.is_fifo() {
        "FIFO"
    } else if kind.is_socket() {
        "socket"
    } else if kind.is_char_device() {
        "character device"
    } else if kind.is_block_device() {
        "block device"
    } else {
        "special file"
    }
}

#[cfg(not(unix))]
fn kind_name(kind: std::fs::FileType) -> &'static str {
    if kind.is_symlink() {
        "symlink"
    } else {
        "special file"
    }
}

/// Links (or copies) into `to` every entry of `from` that `to` lacks;
/// `given` names `from` in the errors. Refuses (before changing `from`) a
/// member of `from` that is not a regular file or folder, and a member
/// that is a file in one and a folder in the other.
fn carry_over(from: &Path, to: &Path, given: &Path) -> Result<()> {
    for e in std::fs::read_dir(from).map_err(|e| Error::io(from, e))? {
        let e = e.map_err(|e| Error::io(from, e))?;
        let (src, dst) = (e.path(), to.join(e.file_name()));
        let named = given.join(e.file_name());
        let kind = e.file_type().map_err(|e| Error::io(&src, e))?;
        let staged = std::fs::symlink_metadata(&dst).ok().map(|m| m.is_dir());
        if kind.is_dir() {
            match staged {
                Some(false) => {
                    return Err(Error::output(
                        &named,
                        "is a folder where the new outputs have a file: nothing was written; move it out, or choose another output folder",
                    ))
                }
                Some(true) => {}
                None => std::fs::create_dir(&dst).map_err(|e| Error::io(&dst, e))?,
            }
            carry_over(&src, &dst, &named)?;
        } else if !kind.is_file() {
            return Err(special_member(&named, kind));
        } else if staged == Some(true) {
            return Err(Error::output(
                &named,
                "is a file where the new outputs have a folder: nothing was written; move it out, or choose another output folder",
            ));
        } else if staged.is_none() && std::fs::hard_link(&src, &dst).is_err() {
            std::fs::copy(&src, &dst).map_err(|e| Error::io(&src, e))?;
        }
    }
    Ok(())
}

/// Refuses an output folder `dir` named in the problem file `problem` that
/// is empty, or is the problem's own folder or one that holds it: a run
/// would write its set among (or over) the problem's own inputs.
pub(crate) fn check_problem_output(problem: &Path, dir: &Path) -> Result<()> {
    let refuse = |why: &str| {
        Err(Error::input(
            problem,
            None,
            crate::error::InputError::other(Some("output_dir".into()), why.to_string()),
        ))
    };
    if dir.as_os_str().is_empty() {
        return refuse("is empty: name a folder for the results, such as \"out/NAME\"");
    }
    let folder = problem.parent().filter(|p| !p.as_os_str().is_empty());
    let here = std::fs::canonicalize(folder.unwrap_or(Path::new(".")));
    let there = std::fs::canonicalize(dir);
    if let (Ok(here), Ok(there)) = (here, there) {
        if here.starts_with(&there) {
            return refuse(
                "is the problem's own folder, or holds it: name a folder of its own for the results, such as \"out/NAME\"",
            );
        }
    }
    Ok(())
}
