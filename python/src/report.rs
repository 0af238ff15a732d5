//! `report`: one gait on one fin as a self-contained HTML page, from the
//! same request `raygait report` reads. The skeleton, regions and track in
//! memory stand in for the request's files, and `fit`, a fit's JSON report,
//! for its gait file; the answer comes back as the JSON `report --json`
//! prints, with the run's notes.

use crate::fin::{Regions, Skeleton};
use crate::lib;
use crate::track::Track;
use pyo3::prelude::*;
use raygait::io::gait::parse_gait;
use raygait::request::report::ReportRequest;
use raygait::request::{self, Place};

/// Writes the report the request `request` (JSON, the keys of `raygait
/// report`) asks for; returns the answer's JSON and the notes.
#[pyfunction]
#[pyo3(signature = (request, skel, regions, track=None, fit=None))]
fn report(
    py: Python<'_>,
    request: &str,
    skel: PyRef<'_, Skeleton>,
    regions: PyRef<'_, Regions>,
    track: Option<PyRef<'_, Track>>,
    fit: Option<&str>,
) -> PyResult<(String, Vec<String>)> {
    let r: ReportRequest = lib(request::from_json(request))?;
    let mut at = Place::cwd()
        .with_skeleton(skel.inner.clone())
        .with_regions(regions.inner.clone());
    if let Some(t) = track {
        at = at.with_track(t.inner.clone());
    }
    if let Some(text) = fit {
        at = at.with_gait(lib(parse_gait(text, std::path::Path::new("<Fit>")))?);
    }
    let outcome = lib(py.detach(|| request::answer(&r, &at, &raygait::solvers::progress::quiet)))?;
    Ok((lib(request::to_json(&outcome.answer))?, outcome.notes))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(report, m)?)
}
