//! The tensile record formats and their readers, and the writer of the
//! shipped synthetic set.
//!
//! # Record (one CSV per sample)
//! `#` lines before the column header may carry the sample's descriptors as
//! `# key: value` (`gauge_length_mm`, `species`, `fin`, `site`; `region` is
//! read as `site`); other `#` lines are free text. The first other line is
//! the column header. It must name a time, a load and an extensometer
//! displacement column, each optionally with a unit as `name (unit)`,
//! `name [unit]` or `name_unit` (a suffix of up to three letters is read as
//! a unit): time in s (default), ms or min; load in N (default), kN or mN;
//! displacement in mm (default), um or m; any other unit is refused. A column whose
//! name holds `time` is the time; `load` or `force` the load; `extensometer`,
//! `extension`, `displacement` or `elongation` the displacement, unless it
//! also says `crosshead` (grip displacement includes slippage, which the
//! extensometer excludes). Other columns are ignored. Time must increase
//! strictly from row to row.
//!
//! ```text
//! # gauge_length_mm: 42.0
//! # species: cownose
//! # fin: F1
//! # site: P1
//! time_s,load_N,displacement_mm
//! 0.0,0.0213,0.0101
//! ```
//!
//! # Sidecar (`samples.toml`)
//! The descriptors may instead come from a TOML file, one `[[sample]]` per
//! record, `file` relative to the sidecar's folder. raygait reads the
//! `samples.toml` in the folder of the records (whether the folder or the
//! records are named) and any `.toml` named among the tests. A value given
//! in both places must agree; an entry naming a missing file is refused.
//!
//! ```toml
//! [[sample]]
//! file = "atlantic_F1_R1.csv"
//! gauge_length_mm = 20.3
//! species = "atlantic"
//! fin = "F1"
//! site = "1"
//! ```
//!
//! # Sites (`SITES.toml`, one per species)
//! Where each site lies on the fin, in the region-file coordinates
//! u = x/span, v = (y - y_min)/chord (see [`crate::model::regions`]). `species`
//! matches the samples' species; `description` (optional) becomes the
//! region file's `species` text.
//!
//! ```toml
//! species = "cownose"
//! description = "cownose ray (Rhinoptera bonasus)"
//! [[site]]
//! name = "P1"
//! polygon = [[0, 0], [0.45, 0], [0.45, 0.25], [0, 0.25]]
//! ```

use crate::analysis::tensile::{LimitsReport, Sample, Sites, MAX_STRAIN, MIN_ROWS};
use crate::error::{toml_error, Error, InputError, Location, Result};
use crate::io::read_text;
use crate::io::skeleton::parse_finite;
use crate::io::table::{Cell, Table};
use crate::model::regions::{Region, RegionSet};
use crate::synth::tensile::{generate, SynthContents, REGION_FILES};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use crate::model::regions::{RECORD_HEADER, SIDECAR_NAME};

/// The descriptor keys, in the order [`Descriptors`] stores them.
const KEYS: [&str; 4] = ["gauge_length_mm", "species", "fin", "site"];

/// A sample's descriptors as given, each with where it was given.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Descriptors {
    values: [Option<(String, Location)>; 4],
}

impl Descriptors {
    fn set(&mut self, key: &str, value: String, at: Location) -> Result<()> {
        let Some(k) = KEYS.iter().position(|&q| q == key) else {
            return Ok(());
        };
        if let Some((old, old_at)) = &self.values[k] {
            if *old != value {
                return Err(Error::input(
                    &at.file,
                    at.line,
                    InputError::other(
                        None,
                        format!(
                            "`{key}` is given twice, `{old}` ({old_at}) and `{value}`: keep one"
                        ),
                    ),
                ));
            }
        }
        self.values[k] = Some((value, at));
        Ok(())
    }

    /// Reads one `# key: value` comment (the text after `#`); other comments
    /// are free text.
    fn take_comment(&mut self, comment: &str, at: Location) -> Result<()> {
        let Some((key, value)) = comment.split_once(':') else {
            return Ok(());
        };
        let key = key.trim().to_ascii_lowercase();
        let key = if key == "region" { "site".into() } else { key };
        if KEYS.contains(&key.as_str()) {
            self.set(&key, value.trim().to_string(), at)?;
        }
        Ok(())
    }

    /// Combines the record's own descriptors with its sidecar entry,
    /// refusing disagreement.
    fn merge(mut self, sidecar: Option<&Descriptors>) -> Result<Descriptors> {
        let Some(side) = sidecar else {
            return Ok(self);
        };
        for (k, key) in KEYS.iter().enumerate() {
            match (&self.values[k], &side.values[k]) {
                (Some((h, h_at)), Some((s, s_at))) => {
                    let same = if k == 0 {
                        h.parse::<f64>().ok() == s.parse::<f64>().ok() && h.parse::<f64>().is_ok()
                    } else {
                        h == s
                    };
                    if !same {
                        return Err(Error::input(
                            &s_at.file,
                            s_at.line,
                            InputError::MetadataConflict {
                                key: key.to_string(),
                                header: h.clone(),
                                header_line: h_at.line.unwrap_or(0),
                                sidecar: s.clone(),
                            },
                        ));
                    }
                }
                (None, Some(v)) => self.values[k] = Some(v.clone()),
                _ => {}
            }
        }
        Ok(self)
    }

    fn take(&self, k: usize, file: &Path) -> Result<(String, Location)> {
        match &self.values[k] {
            Some(v) if !v.0.is_empty() => Ok(v.clone()),
            Some((_, at)) => Err(Error::input(
                &at.file,
                at.line,
                InputError::OutOfRange {
                    item: KEYS[k].into(),
                    value: "\"\"".into(),
                    reason: "must not be empty".into(),
                },
            )),
            None => Err(Error::input(
                file,
                None,
                InputError::MissingMetadata {
                    key: KEYS[k].into(),
                },
            )),
        }
    }
}

/// The three columns a record needs, with their unit scales.
struct Columns {
    count: usize,
    index: [usize; 3],
    scale: [f64; 3],
    names: [String; 3],
}

const ROLES: [&str; 3] = ["time", "load", "displacement"];

/// Units accepted per role: (unit, factor to s / N / mm).
const UNITS: [&[(&str, f64)]; 3] = [
    &[("s", 1.0), ("sec", 1.0), ("ms", 1e-3), ("min", 60.0)],
    &[("n", 1.0), ("kn", 1e3), ("mn", 1e-3)],
    &[
        ("mm", 1.0),
        ("um", 1e-3),
        ("\u{b5}m", 1e-3),
        ("\u{3bc}m", 1e-3),
        ("m", 1e3),
    ],
];

/// Splits a header cell into its name and unit (both lowercase).
fn split_unit(cell: &str) -> (String, Option<String>) {
    let c = cell.trim().to_lowercase();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if let (Some(a), Some(b)) = (c.find(open), c.rfind(close)) {
            if a < b {
                return (c[..a].trim().to_string(), Some(c[a + 1..b].trim().into()));
            }
        }
    }
    // An alphabetic suffix is taken as a unit even when unknown, so
    // `load_lbf` and `displacement_inches` are refused rather than read as
    // newtons and millimetres; a suffix that changes the column's role
    // (`displacement_crosshead`) is part of the name.
    if let Some((name, unit)) = c.rsplit_once(['_', ' ']) {
        let known = UNITS.iter().flat_map(|u| u.iter()).any(|(u, _)| *u == unit);
        let unit_like = !unit.is_empty()
            && unit.chars().all(char::is_alphabetic)
            && role_of(unit).is_none()
            && role_of(name).is_some()
            && role_of(&c) == role_of(name);
        if known || unit_like {
            return (name.trim().to_string(), Some(unit.to_string()));
        }
    }
    (c, None)
}

fn role_of(name: &str) -> Option<usize> {
    if name.contains("time") || name == "t" {
        Some(0)
    } else if name.contains("load") || name.contains("force") {
        Some(1)
    } else if ["extensometer", "extension", "displacement", "elongation"]
        .iter()
        .any(|w| name.contains(w))
        && !name.contains("crosshead")
        && !name.contains("cross-head")
    {
        Some(2)
    } else {
        None
    }
}

impl Columns {
    fn parse(cells: &[String], file: &Path, line: usize) -> Result<Columns> {
        let at = |what| Error::input(file, Some(line), what);
        let mut index = [0; 3];
        let mut scale = [1.0; 3];
        let mut names: [String; 3] = Default::default();
        for role in 0..3 {
            let hits: Vec<(usize, String, Option<String>)> = cells
                .iter()
                .enumerate()
                .filter_map(|(i, c)| {
                    let (name, unit) = split_unit(c);
                    (role_of(&name) == Some(role)).then_some((i, name, unit))
                })
                .collect();
            let (i, _, unit) = match hits.as_slice() {
                [] => {
                    return Err(at(InputError::MissingColumn {
                        column: ROLES[role].into(),
                        header: cells.join(",").chars().take(80).collect(),
                    }))
                }
                [one] => one.clone(),
                many => {
                    return Err(at(InputError::AmbiguousColumn {
                        column: ROLES[role].into(),
                        candidates: many
                            .iter()
                            .map(|h| format!("`{}`", cells[h.0]))
                            .collect::<Vec<_>>()
                            .join(", "),
                    }))
                }
            };
            if let Some(u) = unit {
                match UNITS[role].iter().find(|(name, _)| *name == u) {
                    Some((_, f)) => scale[role] = *f,
                    None => {
                        return Err(at(InputError::UnknownUnit {
                            column: cells[i].clone(),
                            unit: u,
                            allowed: ["s, ms, min", "N, kN, mN", "mm, um, m"][role].into(),
                        }))
                    }
                }
            }
            index[role] = i;
            names[role] = cells[i].clone();
        }
        Ok(Columns {
            count: cells.len(),
            index,
            scale,
            names,
        })
    }
}

/// Splits a CSV line into trimmed cells, dropping surrounding double quotes.
fn cells(line: &str) -> Vec<String> {
    line.split(',')
        .map(|c| {
            let c = c.trim();
            c.strip_prefix('"')
                .and_then(|c| c.strip_suffix('"'))
                .unwrap_or(c)
                .trim()
                .to_string()
        })
        .collect()
}

/// Reads one record; `sidecar` is its entry in a sidecar file, if any.
pub fn read_record(path: &Path, sidecar: Option<&Descriptors>) -> Result<Sample> {
    parse_record(&crate::io::read(path)?, path, sidecar)
}

/// Parses one record's bytes; `path` labels errors and the sample.
pub fn parse_record(bytes: &[u8], path: &Path, sidecar: Option<&Descriptors>) -> Result<Sample> {
    let text =
        std::str::from_utf8(bytes).map_err(|_| Error::input(path, None, InputError::NotText))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut own = Descriptors::default();
    let mut columns: Option<Columns> = None;
    let (mut time, mut load, mut disp, mut lines) = (vec![], vec![], vec![], vec![]);
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let t = raw.trim();
        if t.is_empty() {
            continue;
        }
        if let Some(comment) = t.strip_prefix('#') {
            if columns.is_none() {
                own.take_comment(comment, Location::new(path, Some(line)))?;
            }
            continue;
        }
        let row = cells(t);
        let Some(cols) = &columns else {
            columns = Some(Columns::parse(&row, path, line)?);
            continue;
        };
        let at = |what| Error::input(path, Some(line), what);
        if row.len() != cols.count {
            return Err(at(InputError::FieldCount {
                expected: cols.count,
                found: row.len(),
            }));
        }
        let mut v = [0.0; 3];
        for role in 0..3 {
            v[role] = parse_finite(&row[cols.index[role]], &cols.names[role]).map_err(at)?
                * cols.scale[role];
        }
        if let (Some(&prev), Some(&prev_line)) = (time.last(), lines.last()) {
            if v[0] <= prev {
                return Err(at(InputError::TimeNotIncreasing {
                    time: v[0],
                    previous: prev,
                    previous_line: prev_line,
                }));
            }
        }
        time.push(v[0]);
        load.push(v[1]);
        disp.push(v[2]);
        lines.push(line);
    }
    if columns.is_none() {
        return Err(Error::input(
            path,
            None,
            InputError::Empty {
                expected: RECORD_HEADER.into(),
            },
        ));
    }
    if time.len() < MIN_ROWS {
        return Err(Error::input(
            path,
            lines.last().copied(),
            InputError::TooFewRows {
                rows: time.len(),
                min: MIN_ROWS,
            },
        ));
    }
    let d = own.merge(sidecar)?;
    let (g_text, g_at) = d.take(0, path)?;
    let gauge = g_text.parse::<f64>().ok().filter(|g| g.is_finite());
    let range = crate::model::limits::GAUGE_LENGTH_MM;
    let gauge = match gauge {
        Some(g) if g >= range[0] && g <= range[1] => g,
        _ => {
            let reason = match gauge {
                Some(g) if g > 0.0 => format!(
                    "the gauge length of {}: {} (a length in µm or m typed as mm?)",
                    path.display(),
                    crate::model::limits::range_reason(g, range, "mm")
                ),
                _ => format!(
                    "the gauge length of {} must be a positive number of mm",
                    path.display()
                ),
            };
            return Err(Error::input(
                &g_at.file,
                g_at.line,
                InputError::OutOfRange {
                    item: "gauge_length_mm".into(),
                    value: g_text,
                    reason,
                },
            ));
        }
    };
    check_displacement(&disp, &lines, gauge, path)?;
    Ok(Sample {
        file: path.to_path_buf(),
        gauge_length_mm: gauge,
        species: d.take(1, path)?.0,
        fin: d.take(2, path)?.0,
        site: d.take(3, path)?.0,
        time_s: time,
        load_n: load,
        displacement_mm: disp,
        lines,
    })
}

/// Refuses a record whose extensometer never reads above its first row (a
/// reversed or stuck extensometer), at that row, and one whose strain
/// passes [`MAX_STRAIN`] (a gauge length too small), at the row that does.
fn check_displacement(disp: &[f64], lines: &[usize], gauge: f64, path: &Path) -> Result<()> {
    let d0 = disp[0];
    let largest = disp.iter().copied().fold(d0, f64::max);
    if largest <= d0 {
        let what = InputError::DisplacementNeverRises { first: d0, largest };
        return Err(Error::input(path, Some(lines[0]), what));
    }
    let far = |i: &usize| (disp[*i] - d0).abs();
    let worst = (0..disp.len())
        .max_by(|a, b| far(a).total_cmp(&far(b)))
        .unwrap_or(0);
    let strain = (disp[worst] - d0) / gauge;
    if strain.is_nan() || strain.abs() > MAX_STRAIN {
        let what = InputError::StrainTooLarge {
            strain,
            displacement: disp[worst] - d0,
            gauge,
            max: MAX_STRAIN,
        };
        return Err(Error::input(path, Some(lines[worst]), what));
    }
    Ok(())
}

/// Text in TOML that may be written as a string or a whole number.
#[derive(Deserialize)]
#[serde(untagged)]
enum Label {
    Text(String),
    Number(i64),
}

impl Label {
    fn text(&self) -> String {
        match self {
            Label::Text(s) => s.trim().to_string(),
            Label::Number(n) => n.to_string(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SidecarToml {
    #[serde(rename = "sample", default)]
    samples: Vec<SidecarEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SidecarEntry {
    file: toml::Spanned<String>,
    #[serde(default)]
    gauge_length_mm: Option<toml::Spanned<f64>>,
    #[serde(default)]
    species: Option<toml::Spanned<Label>>,
    #[serde(default)]
    fin: Option<toml::Spanned<Label>>,
    #[serde(default)]
    site: Option<toml::Spanned<Label>>,
}

fn line_at(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, file: &Path) -> Result<T> {
    toml::from_str(text).map_err(|e| toml_error(text, file, &e))
}

/// A file's identity for matching sidecar entries to records.
fn identity(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Reads a sidecar: the descriptors of each record it names, keyed by the
/// record's canonical path. Refuses entries naming missing files or the
/// same file twice.
pub(crate) fn read_sidecar(path: &Path) -> Result<BTreeMap<PathBuf, Descriptors>> {
    let text = read_text(path)?;
    let parsed: SidecarToml = parse_toml(&text, path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out = BTreeMap::new();
    let mut first_line: BTreeMap<PathBuf, usize> = BTreeMap::new();
    for e in parsed.samples {
        let line = line_at(&text, e.file.span().start);
        let at = |l: usize| Location::new(path, Some(l));
        let target = dir.join(e.file.get_ref());
        if !target.is_file() {
            return Err(Error::input(
                path,
                Some(line),
                InputError::missing_file("file", &target),
            ));
        }
        let id = identity(&target);
        if let Some(first) = first_line.get(&id) {
            return Err(Error::input(
                path,
                Some(line),
                InputError::other(
                    None,
                    format!(
                    "`{}` has a second [[sample]] entry (the first is on line {first}): keep one",
                    e.file.get_ref()
                ),
                ),
            ));
        }
        first_line.insert(id.clone(), line);
        let mut d = Descriptors::default();
        if let Some(g) = &e.gauge_length_mm {
            d.set(
                KEYS[0],
                g.get_ref().to_string(),
                at(line_at(&text, g.span().start)),
            )?;
        }
        for (k, v) in [(1, &e.species), (2, &e.fin), (3, &e.site)] {
            if let Some(v) = v {
                d.set(
                    KEYS[k],
                    v.get_ref().text(),
                    at(line_at(&text, v.span().start)),
                )?;
            }
        }
        out.insert(id, d);
    }
    Ok(out)
}

fn is_ext(p: &Path, ext: &str) -> bool {
    p.extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case(ext))
}

/// Reads the tensile records named by `paths`: a folder stands for every
/// `.csv` in it plus its `samples.toml`; a `.csv` file is a record (its
/// folder's `samples.toml` is read too, if there is one); a `.toml` file is
/// a sidecar. Records come back sorted by path.
pub fn load_tests(paths: &[PathBuf]) -> Result<Vec<Sample>> {
    let mut records: BTreeMap<PathBuf, PathBuf> = BTreeMap::new();
    let mut sidecars: Vec<PathBuf> = Vec::new();
    fn add_sidecar(p: PathBuf, list: &mut Vec<PathBuf>) {
        if !list.iter().any(|q| identity(q) == identity(&p)) {
            list.push(p);
        }
    }
    for p in paths {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(|e| Error::io(p, e))?;
            for entry in entries {
                let f = entry.map_err(|e| Error::io(p, e))?.path();
                if f.is_file() && is_ext(&f, "csv") {
                    records.insert(f.clone(), f);
                }
            }
            let side = p.join(SIDECAR_NAME);
            if side.is_file() {
                add_sidecar(side, &mut sidecars);
            }
        } else if is_ext(p, "toml") {
            add_sidecar(p.clone(), &mut sidecars);
        } else {
            if !p.is_file() {
                return Err(Error::io(
                    p,
                    std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder"),
                ));
            }
            records.insert(p.clone(), p.clone());
            let side = p
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."))
                .join(SIDECAR_NAME);
            if side.is_file() {
                add_sidecar(side, &mut sidecars);
            }
        }
    }
    if records.is_empty() {
        return Err(Error::setting(
            "tests",
            "no .csv tensile records in the folders and files given",
        ));
    }
    let mut entries: BTreeMap<PathBuf, Descriptors> = BTreeMap::new();
    for s in &sidecars {
        for (id, d) in read_sidecar(s)? {
            if entries.contains_key(&id) {
                return Err(Error::input(
                    s,
                    None,
                    InputError::other(
                        None,
                        format!(
                            "`{}` is described by two sidecars: keep one entry",
                            id.display()
                        ),
                    ),
                ));
            }
            entries.insert(id, d);
        }
    }
    records
        .values()
        .map(|p| read_record(p, entries.get(&identity(p))))
        .collect()
}

/// Reads and validates a sites file (polygons as [`RegionSet::validate`]
/// checks them).
pub fn read_sites(path: &Path) -> Result<Sites> {
    parse_sites(&read_text(path)?, path)
}

/// Parses and validates sites TOML text; `path` labels errors.
pub fn parse_sites(text: &str, path: &Path) -> Result<Sites> {
    let mut sites: Sites = parse_toml(text, path)?;
    sites.source = path.to_path_buf();
    if sites.species.trim().is_empty() {
        return Err(Error::input(
            path,
            None,
            InputError::OutOfRange {
                item: "species".into(),
                value: "\"\"".into(),
                reason: "name the species the samples give".into(),
            },
        ));
    }
    let probe = RegionSet {
        species: String::new(),
        regions: sites
            .sites
            .iter()
            .map(|s| Region {
                name: s.name.clone(),
                polygon: s.polygon.clone(),
                distribution: Default::default(),
                mean: 1.0,
                sd: 0.0,
                n: 1,
            })
            .collect(),
        source: path.to_path_buf(),
    };
    probe.validate()?;
    Ok(sites)
}

impl LimitsReport {
    /// Per-sample results as CSV.
    pub fn samples_csv(&self) -> String {
        let mut table = Table::new(
            &[],
            "file,species,fin,site,gauge_length_mm,rows,peak_load_n,peak_strain,failure_strain,failure_line,failure_time_s".split(','),
        );
        for s in &self.samples {
            table.row(&[
                (&s.file).into(),
                (&s.species).into(),
                (&s.fin).into(),
                (&s.site).into(),
                s.gauge_length_mm.into(),
                s.rows.into(),
                s.peak_load_n.into(),
                s.peak_strain.into(),
                s.failure_strain.into(),
                s.failure_line.into(),
                s.failure_time_s.into(),
            ]);
        }
        table.finish()
    }
}

/// Writes the synthetic tensile set under `out` (each file atomically),
/// drawn to the shipped region files; returns the paths written.
pub fn write_synth_set(out: &Path) -> Result<Vec<PathBuf>> {
    let [cownose, atlantic] =
        REGION_FILES.map(|(file, text)| RegionSet::parse(text, Path::new(file)));
    let mut written = Vec::new();
    for f in generate([&cownose?, &atlantic?])? {
        let p = out.join(&f.path);
        let text = match f.contents {
            SynthContents::Record { comments, rows } => record_csv(&comments, &rows),
            SynthContents::Toml(text) => text,
        };
        crate::io::write_atomic(&p, text.as_bytes())?;
        written.push(p);
    }
    Ok(written)
}

/// A synthetic tensile record: `comments` as leading `#` lines, then
/// [`RECORD_HEADER`] and the rows (time to 0.1 s, load and displacement to
/// 0.1 mN and 0.1 um).
fn record_csv(comments: &[String], rows: &[[f64; 3]]) -> String {
    let mut table = Table::new(comments, RECORD_HEADER.split(','));
    for &[t, load, disp] in rows {
        table.row(&[
            Cell::Fixed(t, 1),
            Cell::Fixed(load, 4),
            Cell::Fixed(disp, 4),
        ]);
    }
    table.finish()
}
