//! The io layer: every file format (one module per format family), the one
//! reader, the one CSV table writer and the one atomic writer.
//!
//! May use: every layer beneath it (`crate::analysis`, `crate::synth`,
//! `crate::geometry`, `crate::model`, `crate::solvers`, `crate::error`).
//!
//! File output is whole or absent, and never destroys what it replaces:
//!
//! - a regular file (or a new path) is replaced atomically: the bytes go to
//!   a temporary file in the target's folder, are flushed to disk, and the
//!   temporary is renamed over the target. A run killed mid-write leaves the
//!   previous file intact and at most a stray `.*.tmp` file, which the next
//!   write of the same name removes;
//! - a symlink is followed, and its target is replaced atomically (the link
//!   stays a link);
//! - anything else (a character device, a FIFO, `/dev/stdout`) is written in
//!   place, never replaced;
//! - every write error (ENOSPC, EIO) is an [`Error::Io`].
//!
//! A command that writes several files into one folder stages them with an
//! [`OutputSet`], so the folder holds either the old set or the new one.

pub mod design;
pub mod envelope;
pub mod gait;
pub mod outputs;
pub mod regions;
pub mod report;
pub mod rigidity;
pub mod skeleton;
pub(crate) mod table;
pub mod tensile;
pub mod track;
pub mod vtk;

pub use outputs::OutputSet;

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path`, creating the parent folder if needed: a regular
/// file is replaced atomically, a symlink's target is replaced atomically,
/// and a device or FIFO is written in place (see the module docs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    // `metadata` follows links the way the kernel does, including the
    // `/proc/self/fd` links behind `/dev/stdout` that name no real path.
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(Error::output(
            path,
            "is a folder, not a file: name a file inside it",
        )),
        Ok(m) if !m.is_file() => write_in_place(path, bytes),
        Ok(_) => {
            let real = std::fs::canonicalize(path).map_err(|e| Error::io(path, e))?;
            replace_atomically(&real, bytes)
        }
        Err(_) => replace_atomically(&follow_symlinks(path)?, bytes),
    }
}

/// A file made in memory: where it goes and its bytes.
pub type FileBytes = (PathBuf, Vec<u8>);

/// Writes several files, each as [`write_atomic`] does, after checking
/// that none of their paths is a folder or lies under a file: a set that
/// cannot be written whole is refused before any of it is written. (Files
/// in one folder are better staged with an [`OutputSet`], which also
/// survives a failure between two writes.)
pub fn write_set(files: &[FileBytes]) -> Result<()> {
    for (path, _) in files {
        if std::fs::metadata(path).is_ok_and(|m| m.is_dir()) {
            return Err(Error::output(
                path,
                "is a folder, not a file: name a file inside it",
            ));
        }
        if let Some(file) = path
            .ancestors()
            .skip(1)
            .find(|a| !a.as_os_str().is_empty() && std::fs::metadata(a).is_ok_and(|m| !m.is_dir()))
        {
            return Err(Error::output(
                file,
                "is a file, not a folder: remove it or choose another output folder",
            ));
        }
    }
    for (path, bytes) in files {
        write_atomic(path, bytes)?;
    }
    Ok(())
}

/// The path a new file written to `path` lands on: `path` itself, or the
/// end of its chain of (dangling) symlinks.
fn follow_symlinks(path: &Path) -> Result<PathBuf> {
    let mut p = path.to_path_buf();
    // A bound on the chain, as the kernel's own (40), so a loop is an error.
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p).map_err(|e| Error::io(&p, e))?;
                p = match p.parent() {
                    Some(d) if to.is_relative() => d.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(Error::output(path, "is a loop of symlinks"))
}

fn write_in_place(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    f.write_all(bytes)
        .and_then(|()| f.flush())
        .map_err(|e| Error::io(path, e))
}

fn replace_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    create_folder(&dir)?;
    let name = path.file_name().ok_or_else(|| {
        Error::setting(
            "output",
            format!("`{}` is not a file path", crate::error::shown_path(path)),
        )
    })?;
    let name = name.to_string_lossy();
    outputs::remove_stray(&dir, &format!(".{name}."), ".tmp");
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Creates folder `dir` and its parents; a file in the way is named in one
/// clear error (not "File exists").
pub(crate) fn create_folder(dir: &Path) -> Result<()> {
    if let Some(file) = dir
        .ancestors()
        .find(|a| !a.as_os_str().is_empty() && std::fs::metadata(a).is_ok_and(|m| !m.is_dir()))
    {
        return Err(Error::output(
            file,
            "is a file, not a folder: remove it or choose another output folder",
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// Reads a whole file, naming it in the error; a file over
/// [`crate::model::limits::MAX_INPUT_BYTES`] (or a stream that never ends)
/// is refused before it fills memory.
pub fn read(path: &Path) -> Result<Vec<u8>> {
    crate::model::limits::read_file(path)
}

/// Reads a whole file as UTF-8 text, naming it in the error; a leading
/// UTF-8 byte-order mark (as spreadsheet exports write) is dropped.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    text_of(path, read(path)?)
}

/// The bytes read from `path` as UTF-8 text, a leading byte-order mark
/// dropped.
pub(crate) fn text_of(path: &Path, mut bytes: Vec<u8>) -> Result<String> {
    if bytes.starts_with(BOM) {
        bytes.drain(..BOM.len());
    }
    String::from_utf8(bytes)
        .map_err(|_| Error::input(path, None, crate::error::InputError::NotText))
}

/// The UTF-8 byte-order mark.
pub const BOM: &[u8] = b"\xEF\xBB\xBF";

/// FNV-1a 64-bit hash of `bytes`: a checksum for records and a fingerprint
/// of inputs (not cryptographic).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}
