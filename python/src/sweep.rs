//! The largest feasible flap and its map over two gait inputs: `maxamp`
//! and `envelope`, built on the library's requests
//! (`raygait::request::maxamp`, `raygait::request::envelope`).

use crate::fin::{Gait, Regions, Skeleton};
use crate::{lib, to_python, Raised};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use raygait::analysis::envelope::{Axis, Envelope as LibEnvelope};
use raygait::io::gait::parse_gait;
use raygait::request::envelope::query::EnvelopeQueryRequest;
use raygait::request::envelope::EnvelopeRequest;
use raygait::request::maxamp::{MaxampAnswer, MaxampRequest};
use raygait::request::{Place, Request};
use raygait::solvers::progress::quiet;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// The largest feasible flap amplitude and the gait that gives it.
#[pyclass(module = "raygait", frozen)]
pub struct MaxAmp {
    answer: MaxampAnswer,
}

#[pymethods]
impl MaxAmp {
    /// The gait of the answer.
    #[getter]
    fn gait(&self) -> Gait {
        let r = &self.answer.report;
        Gait::new_deg(r.theta_max_deg, r.nc, r.ns, r.delta_deg, r.phase)
    }

    /// Peak-to-peak amplitude at the target (mm).
    #[getter]
    fn amplitude_mm(&self) -> f64 {
        self.answer.report.amplitude_mm
    }

    /// Region whose limit binds; None when no strain limit binds.
    #[getter]
    fn binding_region(&self) -> Option<String> {
        self.answer.report.binding_region.clone()
    }

    /// How the search ended: `solved`, `max_iterations`, `infeasible`,
    /// `numerical_error`.
    #[getter]
    fn status(&self) -> &'static str {
        self.answer.report.status.name()
    }

    /// The answer, as `raygait maxamp --json` prints it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.answer)
    }

    /// Whether the search found the maximum (`status == "solved"`).
    #[getter]
    fn success(&self) -> bool {
        self.answer.report.status == raygait::analysis::maxamp::Status::Solved
    }

    /// How the search ended, in words.
    #[getter]
    fn message(&self) -> &'static str {
        use raygait::analysis::maxamp::Status;
        match self.answer.report.status {
            Status::Solved => "the largest feasible amplitude was found to the tolerance",
            Status::MaxIterations => {
                "an iteration limit came first: the answer is the best feasible gait found"
            }
            Status::Infeasible => "no gait within the bounds satisfies the limits",
            Status::NumericalError => "the model gave a non-finite value or a QP solve failed",
        }
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "text")
    }

    /// A table of the numbers and an inline SVG, for Jupyter.
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "html")
    }
}

/// The largest feasible amplitude; called by `raygait.maxamp`, which
/// documents it. `request` is the maxamp request as JSON (the keys of
/// `raygait maxamp`); the skeleton and regions in memory stand in for its
/// files, and `fit`, a fit's JSON report, for its gait file.
#[pyfunction]
#[pyo3(signature = (request, skel, regions, fit=None))]
fn maxamp(
    py: Python<'_>,
    request: &str,
    skel: PyRef<'_, Skeleton>,
    regions: PyRef<'_, Regions>,
    fit: Option<&str>,
) -> PyResult<MaxAmp> {
    let r: MaxampRequest = lib(raygait::request::from_json(request))?;
    let mut at = Place::cwd()
        .with_skeleton(skel.inner.clone())
        .with_regions(regions.inner.clone());
    if let Some(text) = fit {
        at = at.with_gait(lib(parse_gait(text, std::path::Path::new("<Fit>")))?);
    }
    let outcome = lib(py.detach(|| raygait::request::answer(&r, &at, &quiet)))?;
    Ok(MaxAmp {
        answer: outcome.answer,
    })
}

/// A feasibility envelope: the largest feasible theta_max over a grid of
/// two gait inputs.
#[pyclass(module = "raygait", frozen)]
pub struct Envelope {
    inner: LibEnvelope,
    /// The sweep's report lines (`warning: ...`, `wrote PATH`).
    notes: Vec<String>,
}

/// A grid of cell values as a (ny, nx) float64 array, NaN where unsolved.
fn grid<'py>(
    py: Python<'py>,
    g: Vec<Vec<Option<f64>>>,
    nx: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat = g
        .into_iter()
        .flatten()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect();
    crate::fin::array2(py, flat, nx)
}

/// An axis as its input's name and its values.
fn axis<'py>(py: Python<'py>, a: &Axis) -> (&'static str, Bound<'py, PyArray1<f64>>) {
    let values: Vec<f64> = (0..a.n).map(|i| a.value(i).user()).collect();
    (a.param.name(), values.into_pyarray(py))
}

#[pymethods]
impl Envelope {
    /// Largest feasible theta_max (deg), (ny, nx); NaN where infeasible.
    #[getter]
    fn theta_max_deg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        grid(py, self.inner.theta_grid(), self.inner.config.x.n)
    }

    /// Largest amplitude at the target (mm), (ny, nx); NaN where infeasible.
    #[getter]
    fn amplitude_mm<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        grid(py, self.inner.amplitude_grid(), self.inner.config.x.n)
    }

    /// The x axis: its input's name and its values (nx,).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> (&'static str, Bound<'py, PyArray1<f64>>) {
        axis(py, &self.inner.config.x)
    }

    /// The y axis: its input's name and its values (ny,).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> (&'static str, Bound<'py, PyArray1<f64>>) {
        axis(py, &self.inner.config.y)
    }

    /// Queries the envelope as `raygait envelope query --json` does:
    /// `query(nc=0.6, ns=0.2)` interpolates at a point (names of the two
    /// axes; `delta_deg` for delta), adding `theta_max_deg=`,
    /// `amplitude_mm=` or `value=` judges that demand there; a demand alone
    /// gives the stretches of the grid that reach it. The keywords are the
    /// query request's (`raygait::request::envelope::query`).
    #[pyo3(signature = (**kwargs))]
    fn query<'py>(
        &self,
        py: Python<'py>,
        kwargs: Option<BTreeMap<String, f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut q = EnvelopeQueryRequest::default();
        for (key, v) in kwargs.unwrap_or_default() {
            let slot = match key.as_str() {
                "nc" => &mut q.nc,
                "ns" => &mut q.ns,
                "delta" | "delta_deg" => &mut q.delta,
                "theta_max" | "theta_max_deg" => &mut q.theta_max,
                "amplitude" | "amplitude_mm" => &mut q.amplitude,
                "value" => &mut q.value,
                _ => {
                    return Err(crate::invalid(format!(
                        "`{key}` is not an axis of this envelope or a demand: use nc, ns, delta_deg, theta_max_deg, amplitude_mm or value"
                    )))
                }
            };
            *slot = Some(v);
        }
        lib(q.validate_demand())?;
        to_python(py, &lib(q.ask(&self.inner, "this envelope"))?)
    }

    /// Reads an envelope file (`envelope.json`, a whole envelope or a
    /// shard's), checked as `raygait envelope query` reads it.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Envelope> {
        let inner = lib(LibEnvelope::read(&path))?;
        let notes = lib(inner.check_bindings(&path))?.into_iter();
        Ok(Envelope {
            inner,
            notes: notes.map(|n| format!("warning: {n}")).collect(),
        })
    }

    /// The sweep's report lines, as the command prints them on stderr
    /// (`warning: ...`, `wrote PATH`); empty for an envelope loaded.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    /// The envelope as its file (`envelope.json`) holds it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner)
    }

    /// Writes the envelope file (what `raygait envelope query` reads).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let text = lib(self.inner.to_json())?;
        lib(raygait::io::write_atomic(&path, text.as_bytes()))
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "text")
    }

    /// A table of the numbers and an inline SVG, for Jupyter.
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "html")
    }
}

/// Sweeps the envelope; called by `raygait.envelope`, which documents it.
/// `request` is the envelope request as JSON (the keys of `raygait
/// envelope`); the skeleton and regions in memory stand in for its files,
/// and `fit`, a fit's JSON report, for its gait file. With `out` it writes
/// the command's files (a shard's file with `shard`). `progress(done,
/// total)` is called as each cell finishes; an exception it raises stops
/// the sweep (a checkpoint in `out` keeps the cells done).
#[pyfunction]
#[pyo3(signature = (request, skel, regions, fit=None, progress=None))]
fn envelope(
    py: Python<'_>,
    request: &str,
    skel: PyRef<'_, Skeleton>,
    regions: PyRef<'_, Regions>,
    fit: Option<&str>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Envelope> {
    let mut r: EnvelopeRequest = lib(raygait::request::from_json(request))?;
    r.fin.skeleton = Some(skel.source.clone());
    r.limits.regions = Some(regions.source.clone());
    lib(r.validate())?;
    let mut at = Place::cwd()
        .with_skeleton(skel.inner.clone())
        .with_regions(regions.inner.clone())
        .with_checksums(skel.checksum, regions.checksum);
    if let Some(text) = fit {
        at = at.with_gait(lib(parse_gait(text, std::path::Path::new("<Fit>")))?);
    }
    let raised = Raised::default();
    // The counter's first report, before any cell, is not a finished cell.
    let started = AtomicBool::new(false);
    let report = |done: usize, total: usize| {
        let Some(cb) = &progress else { return };
        if !started.swap(true, Ordering::Relaxed) {
            return;
        }
        Python::attach(|py| {
            if let Err(e) = cb.call1(py, (done, total)) {
                raised.keep(e);
            }
        });
    };
    let go_on = || {
        if raised.is_kept() {
            return Err(raygait::Error::setting("progress", "the callback raised"));
        }
        Ok(())
    };
    let outcome = py.detach(|| r.run_until(&at, &report, &go_on));
    if let Some(e) = raised.take() {
        return Err(e);
    }
    let outcome = lib(outcome)?;
    Ok(Envelope {
        inner: outcome.answer.envelope,
        notes: outcome.notes,
    })
}

/// Adds this file's classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<MaxAmp>()?;
    m.add_class::<Envelope>()?;
    m.add_function(wrap_pyfunction!(maxamp, m)?)?;
    m.add_function(wrap_pyfunction!(envelope, m)?)?;
    Ok(())
}
