//! Python bindings of raygait: the module `raygait._raygait`, wrapped by
//! the pure-Python package `raygait` (python/raygait/).
//!
//! Thin by design: every class holds a library value and every function
//! calls the library's public API (`raygait::...`) once. Angles are degrees
//! here as on the command line; radians stay inside the library. Results
//! that the command line prints as JSON are built from the same library
//! reports, so `to_dict()` equals the CLI's `--json` object.

mod ask;
mod design;
mod fin;
mod sweep;
mod track;

use pyo3::prelude::*;

pyo3::create_exception!(
    raygait,
    Error,
    pyo3::exceptions::PyValueError,
    "An error raised by raygait: bad input, bad settings or an unreadable file. \
     The message is the one the command line prints after `error: `."
);

/// The library error as a Python `raygait.Error`, with the message the CLI
/// prints: the error and its sources, joined by `: ` (anyhow's `{:#}`).
pub(crate) fn to_py_err(e: raygait::Error) -> PyErr {
    let mut message = e.to_string();
    let mut source = std::error::Error::source(&e);
    while let Some(s) = source {
        message.push_str(&format!(": {s}"));
        source = s.source();
    }
    Error::new_err(message)
}

/// Shorthand: a library result as a Python result.
pub(crate) fn lib<T>(r: raygait::Result<T>) -> PyResult<T> {
    r.map_err(to_py_err)
}

/// A serializable library report as plain Python objects (dicts, lists,
/// floats), through the same JSON the command line prints.
pub(crate) fn to_python<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| Error::new_err(format!("could not encode the result: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The first exception a Python callback raised while Rust ran without the
/// GIL, kept to be raised when the call returns.
#[derive(Default)]
pub(crate) struct Raised(std::sync::Mutex<Option<PyErr>>);

impl Raised {
    /// Keeps `e` unless an earlier exception is kept.
    pub(crate) fn keep(&self, e: PyErr) {
        if let Ok(mut first) = self.0.lock() {
            first.get_or_insert(e);
        }
    }

    /// Whether an exception is kept.
    pub(crate) fn is_kept(&self) -> bool {
        self.0.lock().is_ok_and(|first| first.is_some())
    }

    /// The kept exception, if any.
    pub(crate) fn take(&self) -> Option<PyErr> {
        self.0.lock().ok().and_then(|mut first| first.take())
    }
}

#[pymodule]
fn _raygait(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    ask::register(m)?;
    fin::register(m)?;
    track::register(m)?;
    sweep::register(m)?;
    design::register(m)?;
    Ok(())
}
