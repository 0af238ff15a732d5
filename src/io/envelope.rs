//! The envelope file formats.
//!
//! - The envelope file (`envelope.json`, or a shard's
//!   `envelope.shard-I-of-N.json`): pretty JSON of [`Envelope`], tagged with
//!   [`FORMAT`] and [`VERSION`]; [`Envelope::read`] and [`Envelope::parse`]
//!   check it whole ([`Envelope::validate`]); [`merge`] joins shard files.
//! - The grid as CSV ([`Envelope::to_csv`]).
//! - The checkpoint (text): a header line
//!   `raygait-envelope-checkpoint 1 <fingerprint> <cells> <shard>` and one
//!   line per finished cell (the cell as compact JSON), each line followed
//!   by a tab and the FNV-1a 64 checksum of the text before it, in hex. A
//!   last line without its newline (a write cut short) is dropped and
//!   recomputed; any other damaged line, and a record whose cell the run
//!   could not have made ([`Study::check_cell`]), makes the checkpoint
//!   refused at its line before any cell is computed.
//!   [`read_checkpoint`] reads it and [`Checkpoint`] appends to it.

use crate::analysis::envelope::{Cell, CellLimit, Envelope, EnvelopeConfig, Shard, Study};
use crate::error::{CellFault, Error, InputError, Result};
use crate::io::skeleton::read_skeleton;
use crate::io::table::{Cell as Field, Table};
use crate::io::{fnv1a64, write_atomic};
use crate::model::regions::{Limits, RegionSet};
use crate::model::skeleton::SkeletonOptions;
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The identifier of envelope files.
pub const FORMAT: &str = "raygait-envelope";
/// The envelope file version this build writes and reads.
pub const VERSION: u32 = 1;
const CHECKPOINT_MAGIC: &str = "raygait-envelope-checkpoint";

fn env_error(file: &Path, line: Option<usize>, what: String) -> Error {
    Error::input(
        file,
        line,
        InputError::Envelope {
            item: None,
            reason: what,
        },
    )
}

/// An envelope fault in one part of the file: a key or a cell.
fn part_error(file: &Path, item: String, reason: impl Into<String>) -> Error {
    Error::input(
        file,
        None,
        InputError::Envelope {
            item: Some(item),
            reason: reason.into(),
        },
    )
}

/// Cell `cell`, at place `n` of the file, cannot be right.
fn bad_cell(file: &Path, n: usize, cell: &Cell, fault: CellFault) -> Error {
    Error::input(
        file,
        None,
        InputError::BadCell {
            index: Some(n),
            k: cell.k,
            fault: Box::new(fault),
        },
    )
}

impl EnvelopeConfig {
    /// The fingerprint: FNV-1a 64 (hex) of the config with paths blanked.
    pub fn fingerprint(&self) -> String {
        let mut c = self.clone();
        c.skeleton.clear();
        c.regions.clear();
        let text = serde_json::to_string(&c).unwrap_or_default();
        format!("{:016x}", fnv1a64(text.as_bytes()))
    }
}

impl Envelope {
    /// The envelope of `config` holding `cells` (in increasing k): whole,
    /// or `shard`'s slice. Its format, version and fingerprint are set
    /// here, the one place an envelope is assembled.
    pub fn new(config: EnvelopeConfig, shard: Option<Shard>, cells: Vec<Cell>) -> Envelope {
        Envelope {
            format: FORMAT.into(),
            version: VERSION,
            fingerprint: config.fingerprint(),
            config,
            shard,
            cells,
        }
    }

    /// The envelope as pretty JSON text (what `envelope.json` holds).
    pub fn to_json(&self) -> Result<String> {
        let mut s = serde_json::to_string_pretty(self)
            .map_err(|e| Error::setting("envelope", e.to_string()))?;
        s.push('\n');
        Ok(s)
    }

    /// Reads and checks an envelope file.
    pub fn read(path: &Path) -> Result<Envelope> {
        Envelope::parse(&crate::io::read_text(path)?, path)
    }

    /// Parses and checks envelope JSON text (a leading byte-order mark is
    /// skipped); `file` labels errors.
    pub fn parse(text: &str, file: &Path) -> Result<Envelope> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        if text.trim().is_empty() {
            return Err(env_error(
                file,
                None,
                "the file is empty: expected an envelope written by `raygait envelope`".into(),
            ));
        }
        let probe: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            env_error(
                file,
                Some(e.line()),
                format!(
                    "not valid JSON: {e}: is this an envelope.json written by `raygait envelope`?"
                ),
            )
        })?;
        if probe.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
            return Err(env_error(
                file,
                None,
                format!("`format` is not \"{FORMAT}\": this is not an envelope file"),
            ));
        }
        if probe.get("version").and_then(|v| v.as_u64()) != Some(VERSION as u64) {
            return Err(env_error(
                file,
                None,
                format!(
                    "`version` is {}, this raygait reads version {VERSION}: recompute the envelope",
                    probe
                        .get("version")
                        .map_or("missing".into(), |v| v.to_string())
                ),
            ));
        }
        let env: Envelope = serde_json::from_str(text)
            .map_err(|e| env_error(file, Some(e.line()), format!("{e}")))?;
        env.validate(file)?;
        Ok(env)
    }

    /// Checks the axes, the fingerprint, and that the cells are exactly
    /// those of the envelope (or its shard), in order, each one that
    /// [`Cell::check`] accepts.
    pub fn validate(&self, file: &Path) -> Result<()> {
        let c = &self.config;
        for (name, a) in [("x", &c.x), ("y", &c.y)] {
            a.validate()
                .map_err(|e| part_error(file, format!("config.{name}"), e.to_string()))?;
        }
        if c.x.param == c.y.param {
            return Err(env_error(
                file,
                None,
                "both axes sweep the same input".into(),
            ));
        }
        if c.fingerprint() != self.fingerprint {
            return Err(env_error(
                file,
                None,
                "the fingerprint does not match the config: the file was edited or damaged; recompute it".into(),
            ));
        }
        if c.objective.is_hydro() && c.flow.is_none() {
            return Err(env_error(
                file,
                None,
                format!("the objective `{}` needs `config.flow`", c.objective),
            ));
        }
        if let Some(s) = self.shard {
            if s.index == 0 || s.index > s.count {
                return Err(env_error(
                    file,
                    None,
                    format!("shard {}/{} is not a valid slice", s.index, s.count),
                ));
            }
        }
        let mut expect = (0..c.cells()).filter(|&k| self.shard.is_none_or(|s| s.owns(k)));
        for (n, cell) in self.cells.iter().enumerate() {
            let want = expect.next();
            if want != Some(cell.k) {
                return Err(env_error(
                    file,
                    None,
                    format!(
                        "cells[{n}] is cell {}, expected {}: cells must be all of the grid's {} (or the shard's), in order",
                        cell.k,
                        want.map_or("none".into(), |w| w.to_string()),
                        c.cells()
                    ),
                ));
            }
            cell.check(c)
                .map_err(|fault| bad_cell(file, n, cell, fault))?;
        }
        if let Some(k) = expect.next() {
            return Err(env_error(
                file,
                None,
                format!(
                    "cell {k} is missing: the file holds {} cells",
                    self.cells.len()
                ),
            ));
        }
        Ok(())
    }

    /// Checks every cell's binding link and region against the skeleton
    /// and region file the envelope was computed from
    /// ([`Cell::check_binding`]), when they are at hand: each path of the
    /// config as written (from the working folder) or beside `file`, with
    /// the checksum the config records. When they are not, nothing is
    /// refused and the answer is a note saying why the links were not
    /// checked.
    pub fn check_bindings(&self, file: &Path) -> Result<Option<String>> {
        let c = &self.config;
        let beside = file.parent().unwrap_or(Path::new(""));
        let find = |named: &str, checksum: &str| -> Option<PathBuf> {
            [PathBuf::from(named), beside.join(named)]
                .into_iter()
                .find(|p| {
                    p.is_file()
                        && crate::io::read(p)
                            .is_ok_and(|b| format!("{:016x}", fnv1a64(&b)) == checksum)
                })
        };
        let skipped = |why: String| {
            Ok(Some(format!(
                "the binding links of {} were not checked against their skeleton: {why}",
                crate::error::clip(&file.display().to_string())
            )))
        };
        let (Some(skel_path), Some(regions_path)) = (
            find(&c.skeleton, &c.skeleton_checksum),
            find(&c.regions, &c.regions_checksum),
        ) else {
            return skipped(format!(
                "{} and {} with the recorded checksums are not at hand",
                crate::error::clip(&c.skeleton),
                crate::error::clip(&c.regions)
            ));
        };
        let loaded = read_skeleton(&skel_path, SkeletonOptions::default()).and_then(|(skel, _)| {
            let set = RegionSet::read(&regions_path)?;
            Ok((Limits::new(&skel, &set, c.level)?, skel))
        });
        let Ok((limits, skel)) = loaded else {
            return skipped(format!(
                "{} does not read with the default options",
                crate::error::clip(&c.skeleton)
            ));
        };
        for (n, cell) in self.cells.iter().enumerate() {
            cell.check_binding(&skel, &limits)
                .map_err(|fault| bad_cell(file, n, cell, fault))?;
        }
        Ok(None)
    }

    /// The grid as CSV: `X,Y,theta_max_deg,amplitude_mm,amplitude_per_chord,
    /// max_amplitude_mm,theta_at_max_amplitude_deg,limit,binding_region,
    /// binding_radial,binding_joint,status` (X, Y named after the axes; an
    /// empty field where a cell has no value). An envelope of a hydro
    /// objective adds its best value (named by [`Objective::key`], e.g.
    /// `thrust_n`) and `theta_at_best_deg`.
    ///
    /// [`Objective::key`]: crate::analysis::maxamp::Objective::key
    pub fn to_csv(&self) -> String {
        let c = &self.config;
        let hydro = c.objective.is_hydro();
        let mut header = vec![
            c.x.param.name(),
            c.y.param.name(),
            "theta_max_deg",
            "amplitude_mm",
            "amplitude_per_chord",
            "max_amplitude_mm",
            "theta_at_max_amplitude_deg",
            "limit",
            "binding_region",
            "binding_radial",
            "binding_joint",
            "status",
        ];
        if hydro {
            header.extend([c.objective.key(), "theta_at_best_deg"]);
        }
        let mut table = Table::new(&[], header);
        for cell in &self.cells {
            let limit = match cell.limit {
                Some(CellLimit::Strain) => "strain",
                Some(CellLimit::Bound) => "bound",
                Some(CellLimit::Infeasible) => "infeasible",
                None => "",
            };
            let mut row: Vec<Field> = vec![
                cell.x.into(),
                cell.y.into(),
                cell.theta_max_deg.into(),
                cell.amplitude_mm.into(),
                cell.amplitude_mm.map(|a| a / c.chord_mm).into(),
                cell.max_amplitude_mm.into(),
                cell.theta_at_max_amplitude_deg.into(),
                limit.into(),
                cell.binding_region.as_deref().into(),
                cell.binding_link.map(|l| l.radial).into(),
                cell.binding_link.map(|l| l.joint).into(),
                cell.status.name().into(),
            ];
            if hydro {
                row.extend([Field::from(cell.best_value), cell.theta_at_best_deg.into()]);
            }
            table.row(&row);
        }
        table.finish()
    }
}

/// File names of a run's outputs in its folder.
pub(crate) fn checkpoint_name(shard: Option<Shard>) -> String {
    match shard {
        None => "envelope.ckpt".into(),
        Some(s) => format!("envelope.shard-{}-of-{}.ckpt", s.index, s.count),
    }
}

/// Name of a shard's envelope file.
pub fn shard_file_name(s: Shard) -> String {
    format!("envelope.shard-{}-of-{}.json", s.index, s.count)
}

fn checked_line(text: &str) -> String {
    format!("{text}\t{:016x}\n", fnv1a64(text.as_bytes()))
}

fn checkpoint_header(fingerprint: &str, cells: usize, shard: Option<Shard>) -> String {
    let s = shard.map_or("whole".into(), |s| format!("{}/{}", s.index, s.count));
    format!("{CHECKPOINT_MAGIC} 1 {fingerprint} {cells} {s}")
}

/// What a checkpoint holds.
#[derive(Debug)]
pub struct Resumed {
    /// Finished cells by k.
    pub cells: BTreeMap<usize, Cell>,
    /// A last record cut short (dropped; it will be recomputed).
    pub torn_tail: bool,
    /// Whether the file has a complete header line.
    pub has_header: bool,
}

/// Reads the checkpoint of `study` (or of its `shard`), refusing it when it
/// belongs to other inputs, a record is damaged, or a record's cell is not
/// one the study could have made ([`Study::check_cell`]: values, grid,
/// links, regions), at the record's line. A missing file is an empty
/// checkpoint.
pub fn read_checkpoint(path: &Path, study: &Study, shard: Option<Shard>) -> Result<Resumed> {
    let (fingerprint, cells) = (&study.config.fingerprint(), study.config.cells());
    let bytes = match std::fs::metadata(path) {
        Ok(_) => crate::io::read(path)?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Ok(Resumed {
                cells: BTreeMap::new(),
                torn_tail: false,
                has_header: false,
            })
        }
        Err(e) => return Err(Error::io(path, e)),
    };
    let fault = |line: Option<usize>, cell: Option<usize>, reason: String| {
        Error::input(path, line, InputError::Checkpoint { cell, reason })
    };
    let bad = |line: usize, reason: String| fault(Some(line), None, reason);
    let text = std::str::from_utf8(&bytes).map_err(|_| {
        fault(
            None,
            None,
            "not text: the checkpoint is damaged; delete it to start over".into(),
        )
    })?;
    let torn_tail = !text.is_empty() && !text.ends_with('\n');
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let mut out = BTreeMap::new();
    let want = checkpoint_header(fingerprint, cells, shard);
    for (n, line) in complete.lines().enumerate() {
        let lineno = n + 1;
        let (body, sum) = line.rsplit_once('\t').ok_or_else(|| {
            bad(
                lineno,
                "record has no checksum: the checkpoint is damaged; delete it to start over".into(),
            )
        })?;
        if sum != format!("{:016x}", fnv1a64(body.as_bytes())) {
            return Err(bad(
                lineno,
                "checksum mismatch: the checkpoint is damaged; delete it to start over".into(),
            ));
        }
        if n == 0 {
            if !body.starts_with(CHECKPOINT_MAGIC) {
                return Err(bad(lineno, "not an envelope checkpoint".into()));
            }
            if body != want {
                return Err(bad(
                    lineno,
                    format!(
                        "made by another run (`{body}`, this run is `{want}`): the inputs, settings or shard differ; rerun with the same arguments, or delete the checkpoint to start over"
                    ),
                ));
            }
            continue;
        }
        let cell: Cell = serde_json::from_str(body)
            .map_err(|e| bad(lineno, format!("record is not a cell: {e}")))?;
        if cell.k >= cells || shard.is_some_and(|s| !s.owns(cell.k)) {
            return Err(fault(
                Some(lineno),
                Some(cell.k),
                "is not part of this run".into(),
            ));
        }
        study.check_cell(&cell).map_err(|fault| {
            let (index, k) = (None, cell.k);
            Error::input(
                path,
                Some(lineno),
                InputError::BadCell {
                    index,
                    k,
                    fault: Box::new(fault),
                },
            )
        })?;
        if out.get(&cell.k).is_some_and(|c| *c != cell) {
            return Err(fault(
                Some(lineno),
                Some(cell.k),
                "is recorded twice with different values".into(),
            ));
        }
        out.insert(cell.k, cell);
    }
    Ok(Resumed {
        cells: out,
        torn_tail,
        has_header: !complete.is_empty(),
    })
}

/// Joins shard files into the whole envelope. Refuses files of different
/// runs, missing or repeated shards, and files that are whole envelopes.
pub fn merge(paths: &[PathBuf]) -> Result<Envelope> {
    let first = paths
        .first()
        .ok_or_else(|| Error::setting("merge", "name the shard files to join"))?;
    let mut parts = Vec::new();
    for p in paths {
        let env = Envelope::read(p)?;
        let Some(s) = env.shard else {
            return Err(env_error(
                p,
                None,
                "is a whole envelope, not a shard".into(),
            ));
        };
        parts.push((p.clone(), s, env));
    }
    let (fingerprint, config, count) = (
        parts[0].2.fingerprint.clone(),
        parts[0].2.config.clone(),
        parts[0].1.count,
    );
    let mut seen = vec![None; count];
    for (p, s, env) in &parts {
        if env.fingerprint != fingerprint {
            return Err(env_error(
                p,
                None,
                format!(
                    "comes from another run than {} (fingerprints {} and {fingerprint})",
                    first.display(),
                    env.fingerprint
                ),
            ));
        }
        if s.count != count {
            return Err(env_error(
                p,
                None,
                format!(
                    "is shard {}/{} but {} is one of {count}",
                    s.index,
                    s.count,
                    first.display()
                ),
            ));
        }
        if let Some(q) = seen[s.index - 1].replace(p.clone()) {
            return Err(env_error(
                p,
                None,
                format!("shard {}/{count} is also in {}", s.index, q.display()),
            ));
        }
    }
    if let Some(i) = seen.iter().position(Option::is_none) {
        return Err(Error::setting(
            "merge",
            format!(
                "shard {}/{count} is missing: run it (--shard {}/{count}) and name its file",
                i + 1,
                i + 1
            ),
        ));
    }
    let mut cells: Vec<Cell> = parts.into_iter().flat_map(|(_, _, e)| e.cells).collect();
    cells.sort_by_key(|c| c.k);
    let env = Envelope::new(config, None, cells);
    env.validate(first)?;
    Ok(env)
}

/// A checkpoint open for appending finished cells, from any thread.
#[derive(Debug)]
pub struct Checkpoint {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl Checkpoint {
    /// Opens the checkpoint at `path` for appending. When it has no header
    /// or ends in a torn record it is first rewritten whole (header and the
    /// `resumed` cells), so new records start on a fresh line.
    pub fn open(
        path: &Path,
        resumed: &Resumed,
        fingerprint: &str,
        cells: usize,
        shard: Option<Shard>,
    ) -> Result<Checkpoint> {
        if resumed.torn_tail || !resumed.has_header {
            let mut text = checked_line(&checkpoint_header(fingerprint, cells, shard));
            for cell in resumed.cells.values() {
                text.push_str(&checked_line(&cell_json(cell)?));
            }
            write_atomic(path, text.as_bytes())?;
        }
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        Ok(Checkpoint {
            path: path.to_path_buf(),
            file: Mutex::new(file),
        })
    }

    /// Appends one finished cell as a checked record.
    pub(crate) fn append(&self, cell: &Cell) -> Result<()> {
        let line = checked_line(&cell_json(cell)?);
        let mut f = self
            .file
            .lock()
            .map_err(|_| Error::setting("checkpoint", "a writer thread failed"))?;
        // One write per record: a stop between cells leaves whole records.
        f.write_all(line.as_bytes())
            .map_err(|e| Error::io(&self.path, e))?;
        f.flush().map_err(|e| Error::io(&self.path, e))
    }

    /// Flushes the records to disk.
    pub fn sync(&self) -> Result<()> {
        if let Ok(f) = self.file.lock() {
            f.sync_all().map_err(|e| Error::io(&self.path, e))?;
        }
        Ok(())
    }
}

fn cell_json(cell: &Cell) -> Result<String> {
    serde_json::to_string(cell).map_err(|e| Error::setting("cell", e.to_string()))
}
