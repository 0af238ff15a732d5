//! The track file formats (see `crate::model::track` for the track itself).
//!
//! Two layouts are read:
//!
//! - Tidy CSV, header `t,station,z` (or `t,station,z,likelihood`), `#`
//!   comment lines, one row per sample. Empty or NaN z marks a sample as
//!   missing; it is masked, not fatal. Rows of one station must be in time
//!   order.
//! - DeepLabCut CSV (`analyze_videos` output): 3 header rows (scorer,
//!   bodyparts, coords) or 4 (scorer, individuals, bodyparts, coords), then
//!   one row per frame: the frame index and x, y, likelihood per body part.
//!   [`DlcOptions`] maps body parts to stations and gives the frame rate,
//!   the scale and the vertical axis. t = frame / fps. Image y usually
//!   points down, so the default is z up = -image y:
//!   z = sign * (c - c0) / px_per_mm with c the chosen image coordinate
//!   (`vertical` = `-y`, `y`, `-x` or `x`; the sign is the prefix), and c0
//!   the rest plane: a reference body part's coordinate in the same frame
//!   (`reference`) or a fixed coordinate (`zero_px`). A sample whose
//!   likelihood (or its reference's) is below the cutoff, or whose value is
//!   empty or NaN, is masked.
//!
//! Both parsers hand their rows to the model's one validation
//! (`crate::model::track::assemble`). A synthetic track
//! ([`crate::synth::track`]) is written in either layout ([`tidy_csv`],
//! [`dlc_csv`]).

use crate::error::{toml_error, Error, InputError, Result};
use crate::io::skeleton::parse_finite;
use crate::io::table::{Cell, Table};
use crate::model::track::{
    assemble, DlcConfig, DlcOptions, Raw, RestPlane, Track, DLC_COORDS, TIDY_HEADER,
};
use crate::synth::track::{DlcSynth, SynthTrack, DLC_SCORER};
use std::path::Path;

fn csv_reader(text: &str) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes())
}

/// All records with their 1-based lines.
fn records(text: &str, file: &Path) -> Result<Vec<(usize, csv::StringRecord)>> {
    let mut out = Vec::new();
    for record in csv_reader(text).records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            Error::input(
                file,
                line,
                InputError::UnreadableRow {
                    reason: e.to_string(),
                },
            )
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        out.push((line, record));
    }
    Ok(out)
}

/// A value that may be missing: empty or NaN is `None`; infinite or text
/// is an error naming `column`.
fn maybe_number(s: &str, column: &str) -> std::result::Result<Option<f64>, InputError> {
    if s.is_empty() {
        return Ok(None);
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_nan() => Ok(None),
        _ => parse_finite(s, column).map(Some),
    }
}

fn station_value(s: &str) -> std::result::Result<f64, InputError> {
    station_in_range(parse_finite(s, "station")?)
}

/// A chord station: a fraction in [0, 1] (-0 read as 0).
fn station_in_range(c: f64) -> std::result::Result<f64, InputError> {
    let c = c + 0.0;
    if !(0.0..=1.0).contains(&c) {
        return Err(InputError::StationOutOfRange { value: c });
    }
    Ok(c)
}

/// A likelihood: in [0, 1].
fn likelihood_in_range(p: f64) -> std::result::Result<f64, InputError> {
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(InputError::OutOfRange {
            item: "likelihood".into(),
            value: p.to_string(),
            reason: "a likelihood is in [0, 1]".into(),
        })
    }
}

/// A tidy track of columns in memory (t in s, station a chord fraction, z
/// in mm, likelihood optional), checked as [`parse_tidy`] checks a file's
/// rows: NaN z or likelihood is a missing sample; an infinite value, a
/// station outside [0, 1] or a likelihood outside [0, 1] is refused at its
/// row (1-based, as `line` of `source`). No text is made in between.
pub fn tidy_from_columns(
    t: &[f64],
    station: &[f64],
    z: &[f64],
    likelihood: Option<&[f64]>,
    source: &Path,
) -> Result<Track> {
    let n = t.len();
    let lengths = [
        Some(station.len()),
        Some(z.len()),
        likelihood.map(<[f64]>::len),
    ];
    if let Some(bad) = lengths.into_iter().flatten().find(|&m| m != n) {
        return Err(Error::setting(
            "track",
            format!("the columns differ in length: t has {n} values, another {bad}"),
        ));
    }
    if n == 0 {
        return Err(Error::input(
            source,
            None,
            InputError::Empty {
                expected: TIDY_HEADER.into(),
            },
        ));
    }
    let finite = |v: f64, column: &str| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(InputError::NonFinite {
                column: column.into(),
                value: v.to_string(),
            })
        }
    };
    let maybe = |v: f64, column: &str| {
        if v.is_nan() {
            Ok(None)
        } else {
            finite(v, column).map(Some)
        }
    };
    let mut raw = Vec::with_capacity(n);
    for i in 0..n {
        let at = |what| Error::input(source, Some(i + 1), what);
        let c = station_in_range(finite(station[i], "station").map_err(at)?).map_err(at)?;
        let mut zi = maybe(z[i], "z").map_err(at)?;
        let mut p = 1.0;
        if let Some(l) = likelihood {
            match maybe(l[i], "likelihood").map_err(at)? {
                Some(v) => p = likelihood_in_range(v).map_err(at)?,
                None => zi = None,
            }
        }
        raw.push(Raw {
            t: finite(t[i], "t").map_err(at)?,
            station: c,
            z: zi,
            likelihood: p,
            line: i + 1,
            label: c.to_string(),
        });
    }
    assemble(raw, source, likelihood.is_some(), Vec::new())
}

/// Parses a tidy track (`t,station,z[,likelihood]`); `file` labels errors.
pub fn parse_tidy(text: &str, file: &Path) -> Result<Track> {
    let rows = records(text, file)?;
    let Some(((hline, header), body)) = rows.split_first() else {
        return Err(Error::input(
            file,
            None,
            InputError::Empty {
                expected: TIDY_HEADER.into(),
            },
        ));
    };
    let has_likelihood = header.iter().eq(["t", "station", "z", "likelihood"]);
    if !has_likelihood && header.iter().ne(["t", "station", "z"]) {
        let found: Vec<&str> = header.iter().collect();
        return Err(Error::input(
            file,
            Some(*hline),
            InputError::BadHeader {
                expected: format!("{TIDY_HEADER} (optionally ,likelihood)"),
                found: found.join(",").chars().take(80).collect(),
            },
        ));
    }
    if body.is_empty() {
        return Err(Error::input(
            file,
            None,
            InputError::Empty {
                expected: TIDY_HEADER.into(),
            },
        ));
    }
    let mut raw = Vec::with_capacity(body.len());
    for (line, rec) in body {
        let at = |what| Error::input(file, Some(*line), what);
        if rec.len() != header.len() {
            return Err(at(InputError::FieldCount {
                expected: header.len(),
                found: rec.len(),
            }));
        }
        let t = parse_finite(&rec[0], "t").map_err(at)?;
        let station = station_value(&rec[1]).map_err(at)?;
        let mut z = maybe_number(&rec[2], "z").map_err(at)?;
        let mut likelihood = 1.0;
        if has_likelihood {
            match maybe_number(&rec[3], "likelihood").map_err(at)? {
                Some(p) => likelihood = likelihood_in_range(p).map_err(at)?,
                None => z = None,
            }
        }
        raw.push(Raw {
            t,
            station,
            z,
            likelihood,
            line: *line,
            label: station.to_string(),
        });
    }
    assemble(raw, file, has_likelihood, Vec::new())
}

impl DlcConfig {
    /// Reads a sidecar TOML file.
    pub fn read(path: &Path) -> Result<DlcConfig> {
        let text = crate::io::read_text(path)?;
        let text = text.as_str();
        toml::from_str(text).map_err(|e| toml_error(text, path, &e))
    }
}

const DLC_ROWS_3: [&str; 3] = ["scorer", "bodyparts", "coords"];
const DLC_ROWS_4: [&str; 4] = ["scorer", "individuals", "bodyparts", "coords"];

/// Whether the text looks like a DeepLabCut CSV (first row starts `scorer`).
pub(crate) fn looks_like_dlc(text: &str) -> bool {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .is_some_and(|l| l.split(',').next().is_some_and(|f| f.trim() == "scorer"))
}

/// Parses a DeepLabCut CSV with `opts`; `file` labels errors.
pub fn parse_dlc(text: &str, file: &Path, opts: &DlcOptions) -> Result<Track> {
    let rows = records(text, file)?;
    let h = dlc_header(&rows, file)?;
    let individual = dlc_individual(&h, &rows, file, opts)?;
    let map = dlc_map(&h, &individual, file, opts)?;
    let raw = dlc_frames(&rows[h.depth..], &h, &map, file, opts)?;
    if raw.is_empty() {
        return Err(Error::input(
            file,
            None,
            InputError::Empty {
                expected: "a DeepLabCut header and at least one frame".into(),
            },
        ));
    }
    assemble(raw, file, true, map.warnings)
}

/// A checked DeepLabCut header.
struct DlcHeader {
    /// Header rows: 3, or 4 with `individuals`.
    depth: usize,
    /// Columns of every row: the frame index and 3 per body part.
    width: usize,
    /// (individual, body part) of each x, y, likelihood triplet; the
    /// individual is empty in a 3-row header.
    columns: Vec<(String, String)>,
    /// Line of the `bodyparts` row.
    bodyparts_line: usize,
}

/// The triplets a track reads.
struct DlcMap {
    /// Triplet of the rest-plane reference body part, if any.
    reference: Option<usize>,
    /// (triplet, body part, station) of each mapped station.
    stations: Vec<(usize, String, f64)>,
    /// Body parts not read.
    warnings: Vec<String>,
}

/// Checks a DeepLabCut header (3 rows, or 4 with `individuals`) and reads
/// the (individual, body part) of each x, y, likelihood triplet.
fn dlc_header(rows: &[(usize, csv::StringRecord)], file: &Path) -> Result<DlcHeader> {
    let is_frame = |r: &csv::StringRecord| r.get(0).is_some_and(|f| f.parse::<u64>().is_ok());
    let depth = rows.iter().take_while(|(_, r)| !is_frame(r)).count();
    let names: Vec<&str> = rows[..depth].iter().map(|(_, r)| &r[0]).collect();
    if depth != 3 && depth != 4 {
        return Err(Error::input(
            file,
            rows.get(depth.min(rows.len().saturating_sub(1)))
                .map(|r| r.0),
            InputError::DlcHeaderDepth { found: depth },
        ));
    }
    let expected: &[&str] = if depth == 3 { &DLC_ROWS_3 } else { &DLC_ROWS_4 };
    if names != expected {
        let bad = names
            .iter()
            .zip(expected)
            .position(|(a, b)| a != b)
            .unwrap_or(0);
        return Err(Error::input(
            file,
            Some(rows[bad].0),
            InputError::BadHeader {
                expected: expected.join(" / "),
                found: names.join(" / "),
            },
        ));
    }
    let width = rows[0].1.len();
    for (line, r) in &rows[..depth] {
        if r.len() != width {
            return Err(Error::input(
                file,
                Some(*line),
                InputError::FieldCount {
                    expected: width,
                    found: r.len(),
                },
            ));
        }
    }
    if width < 4 || !(width - 1).is_multiple_of(3) {
        return Err(Error::input(
            file,
            Some(rows[depth - 1].0),
            InputError::other(None, format!(
                "DeepLabCut header has {width} columns: expected the frame index and x, y, likelihood per body part (1 + 3k columns)"
            )),
        ));
    }
    let (cline, coords) = &rows[depth - 1];
    for c in 1..width {
        let want = DLC_COORDS[(c - 1) % 3];
        if &coords[c] != want {
            return Err(Error::input(
                file,
                Some(*cline),
                InputError::DlcCoords {
                    column: c + 1,
                    found: coords[c].to_string(),
                    expected: want.into(),
                },
            ));
        }
    }
    let (bline, parts_row) = &rows[depth - 2];
    let triplets = (width - 1) / 3;
    let individual_of = |k: usize| {
        if depth == 4 {
            rows[1].1[1 + 3 * k].to_string()
        } else {
            String::new()
        }
    };
    let mut columns: Vec<(String, String)> = Vec::with_capacity(triplets);
    for k in 0..triplets {
        let part = &parts_row[1 + 3 * k];
        if parts_row[2 + 3 * k] != *part || parts_row[3 + 3 * k] != *part {
            return Err(Error::input(
                file,
                Some(*bline),
                InputError::other(None, format!(
                    "DeepLabCut columns {}-{} name different body parts: each body part needs its x, y, likelihood together",
                    2 + 3 * k,
                    4 + 3 * k
                )),
            ));
        }
        columns.push((individual_of(k), part.to_string()));
    }
    Ok(DlcHeader {
        depth,
        width,
        columns,
        bodyparts_line: *bline,
    })
}

/// The individual whose body parts are read: the one chosen in `opts`, or
/// the only one a 4-row header tracks (besides `single`); empty for a
/// 3-row header.
fn dlc_individual(
    h: &DlcHeader,
    rows: &[(usize, csv::StringRecord)],
    file: &Path,
    opts: &DlcOptions,
) -> Result<String> {
    Ok(if h.depth == 4 {
        let mut all: Vec<&str> = h.columns.iter().map(|c| c.0.as_str()).collect();
        all.dedup();
        let animals: Vec<&str> = all.iter().copied().filter(|&i| i != "single").collect();
        match &opts.individual {
            Some(i) if all.contains(&i.as_str()) => i.clone(),
            Some(i) => {
                return Err(Error::input(
                    file,
                    Some(rows[1].0),
                    InputError::DlcIndividual {
                        asked: Some(i.clone()),
                        available: all.iter().map(|s| s.to_string()).collect(),
                    },
                ))
            }
            None if animals.len() == 1 => animals[0].to_string(),
            None => {
                return Err(Error::input(
                    file,
                    Some(rows[1].0),
                    InputError::DlcIndividual {
                        asked: None,
                        available: animals.iter().map(|s| s.to_string()).collect(),
                    },
                ))
            }
        }
    } else if let Some(i) = &opts.individual {
        return Err(Error::input(
            file,
            Some(rows[0].0),
            InputError::other(
                Some("individual".into()),
                format!(
                    "`{}` was asked for, but this is a single-animal file (3 header rows, no `individuals` row): remove `individual`",
                    crate::error::clip(i)
                ),
            ),
        ));
    } else {
        String::new()
    })
}

/// Which triplet each station, and the rest-plane reference, reads; warns
/// of the individual's body parts that nothing reads.
fn dlc_map(h: &DlcHeader, individual: &str, file: &Path, opts: &DlcOptions) -> Result<DlcMap> {
    let find = |part: &str| {
        h.columns
            .iter()
            .position(|c| c.0 == individual && c.1 == part)
            .or_else(|| {
                h.columns
                    .iter()
                    .position(|c| h.depth == 4 && c.0 == "single" && c.1 == part)
            })
    };
    let available = || {
        let mut v: Vec<&str> = h
            .columns
            .iter()
            .filter(|c| c.0 == individual || c.0 == "single")
            .map(|c| c.1.as_str())
            .collect();
        v.dedup();
        v.join(", ")
    };
    let missing = |part: &str| {
        Error::input(
            file,
            Some(h.bodyparts_line),
            InputError::DlcMissingBodypart {
                bodypart: part.into(),
                available: available(),
            },
        )
    };
    let reference = match &opts.rest {
        RestPlane::Reference(p) if opts.stations.contains_key(p) => {
            return Err(Error::setting(
                "reference",
                format!(
                    "`{}` is also a station: the rest plane must be a body part that does not flap (a point on the body), else that station reads 0 in every frame",
                    crate::error::clip(p)
                ),
            ))
        }
        RestPlane::Reference(p) => Some(find(p).ok_or_else(|| missing(p))?),
        RestPlane::Fixed(_) => None,
    };
    let mut mapped = Vec::with_capacity(opts.stations.len());
    for (part, &c) in &opts.stations {
        mapped.push((find(part).ok_or_else(|| missing(part))?, part.clone(), c));
    }
    let mut warnings = Vec::new();
    for (k, (ind, part)) in h.columns.iter().enumerate() {
        let used = mapped.iter().any(|m| m.0 == k) || reference == Some(k);
        if (ind == individual || ind == "single") && !used {
            warnings.push(format!(
                "{}: body part `{part}` is not in the station map; it is not used",
                file.display()
            ));
        }
    }
    Ok(DlcMap {
        reference,
        stations: mapped,
        warnings,
    })
}

/// The samples of every frame: each station's height (mm, from the rest
/// plane, up positive) and likelihood, `None` where missing or below the
/// likelihood cutoff.
fn dlc_frames(
    frames: &[(usize, csv::StringRecord)],
    h: &DlcHeader,
    map: &DlcMap,
    file: &Path,
    opts: &DlcOptions,
) -> Result<Vec<Raw>> {
    let (use_y, sign) = opts.vertical.axis();
    let coord = if use_y { 1 } else { 0 };
    let axis = if use_y { "y" } else { "x" };
    let mut raw = Vec::new();
    let mut previous: Option<u64> = None;
    for (line, rec) in frames {
        let at = |what| Error::input(file, Some(*line), what);
        if rec.len() != h.width {
            return Err(at(InputError::FieldCount {
                expected: h.width,
                found: rec.len(),
            }));
        }
        let frame = rec[0].parse::<u64>().map_err(|_| {
            at(InputError::NotIndex {
                column: "frame".into(),
                value: rec[0].chars().take(40).collect(),
                min: 0,
            })
        })?;
        if let Some(p) = previous.filter(|&p| frame <= p) {
            return Err(at(InputError::FrameOrder { frame, previous: p }));
        }
        previous = Some(frame);
        // (coordinate, likelihood) of body part `k`; the coordinate is
        // `None` when missing or below the cutoff.
        let read = |k: usize, part: &str| -> Result<(Option<f64>, f64)> {
            let v = maybe_number(&rec[1 + 3 * k + coord], &format!("{part}.{axis}")).map_err(at)?;
            let p = maybe_number(&rec[3 + 3 * k], &format!("{part}.likelihood")).map_err(at)?;
            Ok(match (v, p) {
                (Some(v), Some(p)) if p >= opts.likelihood_cutoff => (Some(v), p.clamp(0.0, 1.0)),
                (_, p) => (None, p.unwrap_or(0.0).clamp(0.0, 1.0)),
            })
        };
        let rest = match (&opts.rest, map.reference) {
            (RestPlane::Reference(p), Some(k)) => read(k, p)?.0,
            (RestPlane::Fixed(z), _) => Some(*z),
            (RestPlane::Reference(_), None) => None,
        };
        let t = frame as f64 / opts.fps;
        for (k, part, c) in &map.stations {
            let (v, likelihood) = read(*k, part)?;
            let z = match (v, rest) {
                (Some(v), Some(c0)) => Some(sign * (v - c0) / opts.px_per_mm),
                _ => None,
            };
            raw.push(Raw {
                t,
                station: *c,
                z,
                likelihood,
                line: *line,
                label: format!("{c} (body part `{part}`)"),
            });
        }
    }
    Ok(raw)
}

/// Reads a track file: DeepLabCut when it starts with a `scorer` row
/// (then `dlc` must be given), tidy otherwise.
pub fn read_track(path: &Path, dlc: Option<&DlcOptions>) -> Result<Track> {
    let text = track_text(path)?;
    match (looks_like_dlc(&text), dlc) {
        (true, Some(o)) => parse_dlc(&text, path, o),
        (true, None) => Err(missing_dlc(&text, path, &DlcConfig::default())),
        (false, Some(_)) => Err(not_dlc(path)),
        (false, None) => parse_tidy(&text, path),
    }
}

/// [`read_track`] with the DeepLabCut options as given (unchecked): every
/// missing one is named in one error, with a sidecar to fill in that lists
/// the file's body parts.
pub fn read_track_with(path: &Path, dlc: Option<&DlcConfig>) -> Result<Track> {
    parse_track_with(&track_text(path)?, path, dlc)
}

/// [`read_track_with`] of text already read; `file` labels errors.
pub fn parse_track_with(text: &str, file: &Path, dlc: Option<&DlcConfig>) -> Result<Track> {
    match (looks_like_dlc(text), dlc) {
        (true, cfg) => {
            let cfg = cfg.cloned().unwrap_or_default();
            if !cfg.missing().is_empty() {
                return Err(missing_dlc(text, file, &cfg));
            }
            parse_dlc(text, file, &cfg.resolve()?)
        }
        (false, Some(_)) => Err(not_dlc(file)),
        (false, None) => parse_tidy(text, file),
    }
}

/// The text of a track file; an HDF5 file is refused with the two ways in.
fn track_text(path: &Path) -> Result<String> {
    let bytes = crate::io::read(path)?;
    if bytes.starts_with(HDF5_SIGNATURE) {
        return Err(Error::input(path, None, InputError::Hdf5));
    }
    crate::io::text_of(path, bytes)
}

/// The error of a DeepLabCut file read without all its settings.
fn missing_dlc(text: &str, file: &Path, cfg: &DlcConfig) -> Error {
    match dlc_body_parts(text, file) {
        Ok(parts) => Error::input(
            file,
            None,
            InputError::other(None, cfg.missing_message(&parts)),
        ),
        Err(e) => e,
    }
}

/// The error of DeepLabCut options given for a tidy track.
fn not_dlc(file: &Path) -> Error {
    Error::input(
        file,
        Some(1),
        InputError::other(
            None,
            "DeepLabCut options were given but the file has no `scorer` header row: a tidy track needs no --dlc-* options",
        ),
    )
}

/// The body parts of a DeepLabCut CSV's header, in file order, each once.
pub fn dlc_body_parts(text: &str, file: &Path) -> Result<Vec<String>> {
    let rows = records(text, file)?;
    let h = dlc_header(&rows, file)?;
    let mut parts: Vec<String> = Vec::new();
    for (_, part) in &h.columns {
        if !parts.contains(part) {
            parts.push(part.clone());
        }
    }
    Ok(parts)
}

/// The first bytes of an HDF5 file (the HDF5 format specification, "Format
/// Signature"), as pandas and PyTables write DeepLabCut's .h5 output.
const HDF5_SIGNATURE: &[u8] = b"\x89HDF\r\n\x1a\n";

/// A synthetic track as tidy CSV, `comments` as leading `#` lines. z is
/// written to 0.1 micrometre.
pub fn tidy_csv(track: &SynthTrack, comments: &[String]) -> String {
    let mut table = Table::new(comments, TIDY_HEADER.split(','));
    let n = track.stations.len();
    for (k, &t) in track.times.iter().enumerate() {
        for (i, &c) in track.stations.iter().enumerate() {
            table.row(&[t.into(), c.into(), Cell::Fixed(track.z_mm[k * n + i], 4)]);
        }
    }
    table.finish()
}

/// A synthetic track as a DeepLabCut CSV (image y down, z up = -y),
/// `comments` as leading `#` lines, and the sidecar config that reads it
/// back. Body parts are `edge1..edgeN` in station order; x is chord-wise
/// (`chord_mm` long).
pub fn dlc_csv(
    track: &SynthTrack,
    comments: &[String],
    chord_mm: f64,
    d: &DlcSynth,
) -> (String, DlcConfig) {
    let dlc = track.to_dlc(chord_mm, d);
    let mut scorer = vec!["scorer"];
    let mut parts = vec!["bodyparts"];
    let mut coords = vec!["coords"];
    for p in &dlc.parts {
        for c in DLC_COORDS {
            scorer.push(DLC_SCORER);
            parts.push(p);
            coords.push(c);
        }
    }
    let mut table = Table::new(comments, scorer);
    table.text_row(parts);
    table.text_row(coords);
    let mut row = Vec::with_capacity(1 + 3 * dlc.parts.len());
    for (k, frame) in dlc.frames.iter().enumerate() {
        row.clear();
        row.push(Cell::from(k));
        for &[x, y, p] in frame {
            row.extend([Cell::Fixed(x, 3), Cell::Fixed(y, 3), Cell::Fixed(p, 4)]);
        }
        table.row(&row);
    }
    (table.finish(), dlc.config)
}
