//! Fin-edge tracks and the gait fit: `Track` (tidy or DeepLabCut), `fit`
//! (the library's `model::track` and `analysis::fit`).

use crate::fin::{Gait, Regions, Skeleton};
use crate::{lib, to_python, Raised};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use raygait::analysis::fit::{FitCurves, FitOutcome, FitProgress, FitStatus, FitStep};
use raygait::io::track::{
    parse_tidy, parse_track_with, read_track, read_track_with, tidy_from_columns,
};
use raygait::model::track::DlcConfig;
use raygait::request::fit::FitRequest;
use raygait::request::{Place, Request};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A validated fin-edge track: vertical margin displacement (mm) at chord
/// stations over time (s).
#[pyclass(module = "raygait", frozen)]
pub struct Track {
    pub(crate) inner: raygait::model::track::Track,
}

#[pymethods]
impl Track {
    /// Reads a tidy track CSV (`t,station,z[,likelihood]`).
    #[staticmethod]
    fn from_csv(path: PathBuf) -> PyResult<Track> {
        Ok(Track {
            inner: lib(read_track(&path, None))?,
        })
    }

    /// Parses tidy track text; `source` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, source="<DataFrame>"))]
    fn from_tidy_text(text: &str, source: &str) -> PyResult<Track> {
        Ok(Track {
            inner: lib(parse_tidy(text, Path::new(source)))?,
        })
    }

    /// A track of columns in memory: `t` (s), `station` (chord fractions),
    /// `z` (mm) and optionally `likelihood`, each a 1-D array-like of one
    /// length (read as float64, no text in between); NaN z or likelihood is
    /// a missing sample. `source` names it in errors, rows counted from 1.
    #[staticmethod]
    #[pyo3(signature = (t, station, z, likelihood=None, source="<arrays>"))]
    fn from_arrays(
        t: &Bound<'_, PyAny>,
        station: &Bound<'_, PyAny>,
        z: &Bound<'_, PyAny>,
        likelihood: Option<&Bound<'_, PyAny>>,
        source: &str,
    ) -> PyResult<Track> {
        let col = |a: &Bound<'_, PyAny>| -> PyResult<Vec<f64>> {
            let a: PyReadonlyArray1<f64> = crate::float_array(a)?.extract()?;
            Ok(a.as_slice()?.to_vec())
        };
        let (t, station, z) = (col(t)?, col(station)?, col(z)?);
        let likelihood = likelihood.map(col).transpose()?;
        Ok(Track {
            inner: lib(tidy_from_columns(
                &t,
                &station,
                &z,
                likelihood.as_deref(),
                Path::new(source),
            ))?,
        })
    }

    /// Parses DeepLabCut CSV text; `source` names it in errors. Options:
    /// see [`dlc_options`].
    #[staticmethod]
    #[pyo3(signature = (text, source, config, options_json))]
    fn from_deeplabcut_text(
        text: &str,
        source: &str,
        config: Option<PathBuf>,
        options_json: &str,
    ) -> PyResult<Track> {
        let opts = dlc_options(config, options_json)?;
        Ok(Track {
            inner: lib(parse_track_with(text, Path::new(source), Some(&opts)))?,
        })
    }

    /// Reads a DeepLabCut CSV file. Options: see [`dlc_options`].
    #[staticmethod]
    #[pyo3(signature = (path, config, options_json))]
    fn from_deeplabcut_csv(
        path: PathBuf,
        config: Option<PathBuf>,
        options_json: &str,
    ) -> PyResult<Track> {
        let opts = dlc_options(config, options_json)?;
        Ok(Track {
            inner: lib(read_track_with(&path, Some(&opts)))?,
        })
    }

    /// Chord stations (fractions), ascending.
    #[getter]
    fn stations(&self) -> Vec<f64> {
        self.inner.stations.clone()
    }

    /// Station labels (the station, or the DeepLabCut body part).
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.inner.labels.clone()
    }

    /// Masked samples per station.
    #[getter]
    fn masked(&self) -> Vec<usize> {
        self.inner.masked.clone()
    }

    /// Notes from reading (unused body parts, ...).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    /// Usable samples as columns `t` (s), `station`, `z` (mm) and
    /// `likelihood`, each a float64 array, ordered by time then station.
    fn columns<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<BTreeMap<&'static str, Bound<'py, PyArray1<f64>>>> {
        let tr = &self.inner;
        let col = |f: &dyn Fn(&raygait::model::track::Sample) -> f64| {
            tr.samples
                .iter()
                .map(f)
                .collect::<Vec<f64>>()
                .into_pyarray(py)
        };
        Ok(BTreeMap::from([
            ("t", col(&|s| tr.times[s.frame])),
            ("station", col(&|s| tr.stations[s.station])),
            ("z", col(&|s| s.z_mm)),
            ("likelihood", col(&|s| s.likelihood)),
        ]))
    }

    fn __len__(&self) -> usize {
        self.inner.samples.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Track({} stations, {} samples, {} masked, {:.4} s)",
            self.inner.stations.len(),
            self.inner.samples.len(),
            self.inner.masked_total(),
            self.inner.duration()
        )
    }
}

/// DeepLabCut options: those of the sidecar `config` (a TOML path)
/// overridden by `options_json` (a JSON object with the sidecar's keys),
/// unchecked: the reader names every missing one at once.
fn dlc_options(config: Option<PathBuf>, options_json: &str) -> PyResult<DlcConfig> {
    let over: DlcConfig = serde_json::from_str(options_json)
        .map_err(|e| crate::invalid(format!("DeepLabCut options: {e}")))?;
    let base = match config {
        Some(p) => lib(DlcConfig::read(&p))?,
        None => DlcConfig::default(),
    };
    Ok(base.overridden_by(over))
}

/// A fitted gait.
#[pyclass(module = "raygait", frozen)]
pub struct Fit {
    outcome: FitOutcome,
    /// The skeleton and track it was fitted to, for `_repr_html_`'s figure.
    skel: Py<Skeleton>,
    track: Py<Track>,
}

#[pymethods]
impl Fit {
    /// The fitted gait.
    #[getter]
    fn gait(&self) -> Gait {
        Gait::of(&self.outcome.gait)
    }

    /// The fitted (or given) period (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.outcome.period_s
    }

    /// RMS error over the track's peak-to-peak displacement.
    #[getter]
    fn nrmse(&self) -> f64 {
        self.outcome.report.fit.nrmse
    }

    /// 95% intervals per unknown (file units); None when fixed or not
    /// identified.
    #[getter]
    fn ci95<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.outcome.report.fit.ci95)
    }

    /// How the solve ended: `converged`, `max_iterations`, ...
    #[getter]
    fn status(&self) -> &'static str {
        self.outcome.report.fit.status.name()
    }

    /// Within the limits (None without regions).
    #[getter]
    fn feasible(&self) -> Option<bool> {
        self.outcome.report.fit.feasible
    }

    /// Whether the fit converged and explains the data
    /// (`status == "converged"`), as SciPy's `OptimizeResult.success`.
    #[getter]
    fn success(&self) -> bool {
        self.outcome.report.fit.status == FitStatus::Converged
    }

    /// How the fit ended, in words, then the fit's warnings (one a line).
    #[getter]
    fn message(&self) -> String {
        let fit = &self.outcome.report.fit;
        let head = match fit.status {
            FitStatus::Converged => "converged: a stationary point that explains the data",
            FitStatus::PoorFit => "poor fit: the solver converged but the residual is far above the data's noise, or the period sits on a bound",
            FitStatus::MaxIterations => "the iteration limit came first (raise max_iters)",
            FitStatus::Stalled => "the run ended without converging",
            FitStatus::NumericalError => "the step QP failed repeatedly",
            FitStatus::Infeasible => "no gait within the strain limits was found",
        };
        std::iter::once(head.to_string())
            .chain(self.outcome.report.warnings.iter().cloned())
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// Solver iterations of the returned run (SciPy's `nit`).
    #[getter]
    fn nit(&self) -> u64 {
        self.outcome.report.fit.iterations
    }

    /// The fit's warnings (poorly identified unknowns, bounds reached...).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.outcome.report.warnings.clone()
    }

    /// The skeleton it was fitted to.
    #[getter]
    fn skeleton(&self, py: Python<'_>) -> Py<Skeleton> {
        self.skel.clone_ref(py)
    }

    /// The track it was fitted to.
    #[getter]
    fn track(&self, py: Python<'_>) -> Py<Track> {
        self.track.clone_ref(py)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "text")
    }

    /// A table of the numbers and an inline SVG, for Jupyter.
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "html")
    }

    /// The report, as `raygait fit --json` prints it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.outcome.report)
    }

    /// Model and data over one cycle, for a figure (as `raygait fit --plot`
    /// draws it): a dict with `stations`, `cycle` (n cycle fractions, about
    /// `points`), `model` (per station, n values of z / chord),
    /// `unconstrained` (the same, or None) and `data` (per station, a list
    /// of (cycle fraction, z / chord) pairs).
    #[pyo3(signature = (skel, track, points=200))]
    fn curves<'py>(
        &self,
        py: Python<'py>,
        skel: PyRef<'_, Skeleton>,
        track: PyRef<'_, Track>,
        points: i64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let points = crate::count("points", points)?;
        let c = lib(FitCurves::new(
            &skel.inner,
            &track.inner,
            &self.outcome,
            points,
        ))?;
        let d = pyo3::types::PyDict::new(py);
        d.set_item("stations", c.stations)?;
        d.set_item("cycle", c.cycle)?;
        d.set_item("model", c.model)?;
        d.set_item("unconstrained", c.unconstrained)?;
        d.set_item("data", c.data)?;
        d.set_item("band", c.band)?;
        d.set_item("band_source", c.band_source)?;
        Ok(d.into_any())
    }
}

/// Fits a gait to a track; called by `raygait.fit`, which documents it.
/// `request` is the fit request as JSON (the keys of `raygait fit`); the
/// skeleton, track and regions in memory stand in for its files.
#[pyfunction]
#[pyo3(signature = (request, skel, track, regions=None, progress=None))]
fn fit(
    py: Python<'_>,
    request: &str,
    skel: PyRef<'_, Skeleton>,
    track: PyRef<'_, Track>,
    regions: Option<PyRef<'_, Regions>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Fit> {
    let r: FitRequest = lib(raygait::request::from_json(request))?;
    let raised: Arc<Raised> = Arc::default();
    let hook: Option<FitProgress> = progress.map(|cb| {
        let raised = raised.clone();
        let hook: FitProgress = Arc::new(move |step: &FitStep<'_>| {
            Python::attach(|py| {
                if let Err(e) = cb.call1(py, (step.label, step.iter, step.merit)) {
                    raised.keep(e);
                }
            })
        });
        hook
    });
    let mut at = Place::cwd()
        .with_skeleton(skel.inner.clone())
        .with_track(track.inner.clone());
    if let Some(r) = &regions {
        at = at.with_regions(r.inner.clone());
    }
    let outcome = py.detach(|| {
        r.validate()?;
        r.run_with(&at, hook)
    });
    if let Some(e) = raised.take() {
        return Err(e);
    }
    Ok(Fit {
        outcome: lib(outcome)?.answer.outcome,
        skel: skel.into(),
        track: track.into(),
    })
}

/// Adds this file's classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Track>()?;
    m.add_class::<Fit>()?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    Ok(())
}
