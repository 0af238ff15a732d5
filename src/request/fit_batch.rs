//! A folder of tracks fitted one by one (`raygait fit --track-dir DIR
//! --out DIR`): one row per video, a video that cannot be read or fitted a
//! row with its error, never the end of the batch. The rows are the
//! columns `raygait.fit_many` gives in Python.

use super::fit::FitRequest;
use super::Place;
use crate::analysis::fit::UNKNOWN_NAMES;
use crate::error::{Error, Result};
use crate::io::table::{Cell, Table};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One video's fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchRow {
    /// The track file's name.
    pub file: String,
    /// How the fit ended (`converged`, ...), or `error`.
    pub status: String,
    /// Why the video gave no fit; None when it fitted.
    pub error: Option<String>,
    /// Each unknown's value and 95% interval, in the order of
    /// [`UNKNOWN_NAMES`] (file units); empty on an error.
    pub unknowns: Vec<BatchValue>,
    /// RMS error over the track's peak-to-peak displacement.
    pub nrmse: Option<f64>,
    /// P(every link holds), with the limits.
    pub feasible_probability: Option<f64>,
    /// The fit's warnings.
    pub warnings: Vec<String>,
}

/// A fitted unknown and its 95% interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BatchValue {
    /// The value.
    pub value: f64,
    /// The interval; None when fixed or not identified.
    pub ci95: Option<[f64; 2]>,
}

/// The track files of `dir`: its `.csv` files and the `.h5` files
/// DeepLabCut writes (which become rows with their error), sorted by name.
pub fn track_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if path.is_file() && matches!(ext.as_deref(), Some("csv" | "h5" | "hdf5")) {
            files.push(path);
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(Error::setting(
            "track_dir",
            format!("{}: no .csv or .h5 track in the folder", dir.display()),
        ));
    }
    Ok(files)
}

/// Fits `request` (validated: the settings are every video's) to each of
/// `files` in turn, its own track replaced, with no report folder and no
/// figure; `done(k)` hears of each finished video.
pub fn fit_batch(
    request: &FitRequest,
    files: &[PathBuf],
    at: &Place,
    done: &dyn Fn(usize),
) -> Vec<BatchRow> {
    files
        .iter()
        .enumerate()
        .map(|(k, file)| {
            let row = fit_one(request, file, at);
            done(k + 1);
            row
        })
        .collect()
}

/// One video's row.
fn fit_one(request: &FitRequest, file: &Path, at: &Place) -> BatchRow {
    let name = file.file_name().map_or_else(
        || file.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let mut r = request.clone();
    r.track = Some(file.to_path_buf());
    r.report.out = None;
    r.plot = None;
    match r.run_with(at, None) {
        Ok(outcome) => {
            let report = &outcome.answer.outcome.report;
            let fit = &report.fit;
            let values = [
                fit.theta_max_deg,
                fit.nc,
                fit.ns,
                fit.delta_deg,
                fit.phase,
                fit.period_s,
            ];
            let c = &fit.ci95;
            let bands = [
                c.theta_max_deg,
                c.nc,
                c.ns,
                c.delta_deg,
                c.phase,
                c.period_s,
            ];
            BatchRow {
                file: name,
                status: fit.status.name().to_string(),
                error: None,
                unknowns: values
                    .iter()
                    .zip(bands)
                    .map(|(&value, ci95)| BatchValue { value, ci95 })
                    .collect(),
                nrmse: Some(fit.nrmse),
                feasible_probability: report.feasibility.as_ref().map(|f| f.feasible_probability),
                warnings: report.warnings.clone(),
            }
        }
        Err(e) => BatchRow {
            file: name,
            status: "error".into(),
            error: Some(chain(&e)),
            unknowns: Vec::new(),
            nrmse: None,
            feasible_probability: None,
            warnings: Vec::new(),
        },
    }
}

/// The error and its sources, joined by `: ` as the command line prints.
fn chain(e: &Error) -> String {
    let mut message = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        message.push_str(&format!(": {s}"));
        source = s.source();
    }
    message
}

/// The rows as CSV: `file,status,error`, each unknown with `_lo` and `_hi`,
/// `nrmse`, `feasible_probability`, `warnings` (joined by `; `).
pub fn batch_csv(rows: &[BatchRow]) -> String {
    let mut header: Vec<String> = ["file", "status", "error"].map(String::from).to_vec();
    for name in UNKNOWN_NAMES {
        header.extend([name.to_string(), format!("{name}_lo"), format!("{name}_hi")]);
    }
    header.extend(["nrmse", "feasible_probability", "warnings"].map(String::from));
    let mut table = Table::new(&[], &header);
    let num = |v: Option<f64>| v.map_or(Cell::Empty, Cell::Num);
    for row in rows {
        let mut cells = vec![
            Cell::Text(&row.file),
            Cell::Text(&row.status),
            row.error.as_deref().map_or(Cell::Empty, Cell::Text),
        ];
        for k in 0..UNKNOWN_NAMES.len() {
            let v = row.unknowns.get(k);
            cells.push(num(v.map(|v| v.value)));
            cells.push(num(v.and_then(|v| v.ci95).map(|b| b[0])));
            cells.push(num(v.and_then(|v| v.ci95).map(|b| b[1])));
        }
        let warnings = row.warnings.join("; ");
        cells.extend([
            num(row.nrmse),
            num(row.feasible_probability),
            Cell::Text(&warnings),
        ]);
        table.row(&cells);
    }
    table.finish()
}

/// Writes `fits.csv` ([`batch_csv`]) and `fits.json` (the rows) into the
/// folder `out`, made if needed; returns the two paths.
pub fn write_batch(out: &Path, rows: &[BatchRow]) -> Result<[PathBuf; 2]> {
    crate::io::create_folder(out)?;
    let csv = out.join("fits.csv");
    let json = out.join("fits.json");
    crate::io::write_atomic(&csv, batch_csv(rows).as_bytes())?;
    let text = serde_json::to_string_pretty(rows)
        .map_err(|e| Error::setting("fits.json", format!("could not encode the rows: {e}")))?;
    crate::io::write_atomic(&json, format!("{text}\n").as_bytes())?;
    Ok([csv, json])
}
