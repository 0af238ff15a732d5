//! `raygait.design`: the joint pattern of a synthetic skeleton that
//! maximizes the maxamp objective within the limits, answered by the
//! library's request (`raygait::request::design`) from the same keys the
//! command line and problem files read.

use crate::fin::Regions;
use crate::lib;
use pyo3::prelude::*;
use raygait::request::design::DesignRequest;
use raygait::request::{self, Place};

/// Answers the design request given as JSON (the keys of `raygait
/// design`); `regions` in memory stands in for its region file. Returns
/// the answer's JSON (`raygait design --json`) and the run's notes.
#[pyfunction]
#[pyo3(signature = (request, regions=None))]
fn design(
    py: Python<'_>,
    request: &str,
    regions: Option<PyRef<'_, Regions>>,
) -> PyResult<(String, Vec<String>)> {
    let r: DesignRequest = lib(request::from_json(request))?;
    let mut at = Place::cwd();
    if let Some(set) = regions {
        at = at.with_regions(set.inner.clone());
    }
    lib(py.detach(move || {
        let outcome = request::answer(&r, &at, &raygait::solvers::progress::quiet)?;
        Ok((request::to_json(&outcome.answer)?, outcome.notes))
    }))
}

/// The default design request as JSON: every key with its default (`null`
/// where the command line has none).
#[pyfunction]
fn design_defaults() -> PyResult<String> {
    lib(request::to_json(&DesignRequest::default()))
}

/// Adds `design` and `design_defaults` to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(design_defaults, m)?)
}
