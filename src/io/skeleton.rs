//! The joint-table CSV (`radial,joint,x,y,z`, mm): read, parsed and built
//! into a [`Skeleton`], and written from one. The skeleton's invariants are
//! the model's ([`Skeleton::from_rows`]); this module only turns bytes into
//! rows and rows into bytes.

use crate::error::{Error, InputError, Result};
use crate::io::table::{Cell, Table};
use crate::model::limits;
use crate::model::skeleton::{JointRow, Skeleton, SkeletonOptions, JOINT_HEADER};
use nalgebra::Point3;
use std::path::Path;

/// Reads a joint table from `path` (see [`parse_joint_table`]).
pub fn read_joint_table(path: &Path) -> Result<Vec<JointRow>> {
    let bytes = crate::model::limits::read_file(path)?;
    parse_joint_table(&bytes, path)
}

/// Reads and builds a skeleton from a joint-table file.
pub fn read_skeleton(path: &Path, opts: SkeletonOptions) -> Result<(Skeleton, Vec<String>)> {
    let rows = read_joint_table(path)?;
    Skeleton::from_rows(&rows, path, opts)
}

/// The joint table of `skel`'s (flattened) rest pose, as CSV text with
/// `comments` as leading `#` lines. Values are written in Rust's shortest
/// round-trip form, so reading the text back gives the same skeleton bit
/// for bit.
pub fn skeleton_csv(skel: &Skeleton, comments: &[String]) -> String {
    let mut table = Table::new(comments, JOINT_HEADER.split(','));
    for r in 1..=skel.radials() {
        for (j, p) in skel.radial_joints(r).iter().enumerate() {
            table.row(&[r.into(), j.into(), p.x.into(), p.y.into(), Cell::Int(0)]);
        }
    }
    table.finish()
}

/// How the lines of a reconstruction's provenance block start: the one
/// contract between its writer (`kind = "calibrate"`,
/// [`crate::studies::calibrate`]) and [`provenance`].
pub(crate) const PROVENANCE: [&str; 3] = ["RECONSTRUCTED by ", "calibrated on: ", "held out: "];

/// The provenance of a reconstructed skeleton: the `# RECONSTRUCTED by ...`,
/// `# calibrated on: ...` and `# held out: ...` lines of its leading comment
/// block, without the `# `; empty for any other joint table.
pub fn provenance(path: &Path) -> Result<Vec<String>> {
    let bytes = crate::model::limits::read_file(path)?;
    let text = String::from_utf8_lossy(&bytes);
    Ok(text
        .lines()
        .map_while(|l| l.strip_prefix('#'))
        .map(str::trim)
        .filter(|l| PROVENANCE.iter().any(|p| l.starts_with(p)))
        .map(String::from)
        .collect())
}

/// Parses joint-table CSV bytes: header `radial,joint,x,y,z`, `#` comments,
/// rows in any order. `file` labels errors.
pub fn parse_joint_table(bytes: &[u8], file: &Path) -> Result<Vec<JointRow>> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let text =
        std::str::from_utf8(bytes).map_err(|_| Error::input(file, None, InputError::NotText))?;
    let columns = ["radial", "joint", "x", "y", "z"];
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut rows = Vec::new();
    let mut header_seen = false;
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            Error::input(
                file,
                line,
                InputError::UnreadableRow {
                    reason: crate::error::clip(&e.to_string()),
                },
            )
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let at = |what| Error::input(file, Some(line), what);
        if !header_seen {
            if record.iter().ne(columns) {
                let found: Vec<&str> = record.iter().collect();
                return Err(at(InputError::BadHeader {
                    expected: JOINT_HEADER.into(),
                    found: found.join(",").chars().take(80).collect(),
                }));
            }
            header_seen = true;
            continue;
        }
        if record.len() != columns.len() {
            return Err(at(InputError::FieldCount {
                expected: columns.len(),
                found: record.len(),
            }));
        }
        let radial = parse_index(&record[0], "radial", 1).map_err(at)?;
        let joint = parse_index(&record[1], "joint", 0).map_err(at)?;
        let mut xyz = [0.0; 3];
        for k in 0..3 {
            xyz[k] = parse_finite(&record[2 + k], columns[2 + k]).map_err(at)?;
        }
        if rows.len() == limits::MAX_JOINTS {
            return Err(at(InputError::TooMany {
                item: "joints".into(),
                max: limits::MAX_JOINTS,
            }));
        }
        rows.push(JointRow {
            radial,
            joint,
            position: Point3::new(xyz[0], xyz[1], xyz[2]),
            line,
        });
    }
    if rows.is_empty() {
        return Err(Error::input(
            file,
            None,
            InputError::Empty {
                expected: JOINT_HEADER.into(),
            },
        ));
    }
    Ok(rows)
}

/// Parses a finite f64 field of column `column`.
pub(crate) fn parse_finite(s: &str, column: &str) -> std::result::Result<f64, InputError> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(InputError::NonFinite {
            column: column.into(),
            value: crate::error::clip(s),
        }),
        Err(_) => Err(InputError::NotNumeric {
            column: column.into(),
            value: s.chars().take(40).collect(),
        }),
    }
}

fn parse_index(s: &str, column: &str, min: u32) -> std::result::Result<u32, InputError> {
    match s.parse::<u32>() {
        Ok(v) if v >= min => Ok(v),
        _ => Err(InputError::NotIndex {
            column: column.into(),
            value: s.chars().take(40).collect(),
            min,
        }),
    }
}
