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
mod report;
mod sweep;
mod track;

use pyo3::prelude::*;

pyo3::create_exception!(
    raygait,
    Error,
    pyo3::exceptions::PyException,
    "The base of every error raised by raygait: bad input, bad settings or an \
     unreadable file. The message is the one the command line prints after \
     `error: `. Each error is also of a built-in class: `InvalidError` a \
     `ValueError`, `FileError` an `OSError`, `FileMissingError` a \
     `FileNotFoundError`."
);

/// The classes of raygait's errors beside `Error`: (name, raygait base,
/// built-in base, doc). Made at import as `class name(raygait base,
/// built-in base)`, so `except ValueError` and `except raygait.Error` both
/// catch a bad value.
const ERROR_CLASSES: [(&str, &str, &str, &str); 3] = [
    (
        "InvalidError",
        "Error",
        "ValueError",
        "A bad value, setting or input file (a ValueError): the work could not start.",
    ),
    (
        "FileError",
        "Error",
        "OSError",
        "A file that could not be read or written (an OSError); errno and filename are set.",
    ),
    (
        "FileMissingError",
        "FileError",
        "FileNotFoundError",
        "A file that does not exist (a FileNotFoundError).",
    ),
];

/// Adds the classes of [`ERROR_CLASSES`] to the module.
fn add_error_classes(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    let builtins = py.import("builtins")?;
    for (name, ours, theirs, doc) in ERROR_CLASSES {
        let bases = (m.getattr(ours)?, builtins.getattr(theirs)?);
        let body = pyo3::types::PyDict::new(py);
        body.set_item("__doc__", doc)?;
        body.set_item("__module__", "raygait")?;
        if theirs == "OSError" {
            // The message is the CLI's, not OSError's "[Errno N] ...", even
            // with errno and filename set.
            body.set_item(
                "__str__",
                builtins.getattr("BaseException")?.getattr("__str__")?,
            )?;
        }
        let class = builtins.getattr("type")?.call1((name, bases, body))?;
        m.add(name, class)?;
    }
    Ok(())
}

/// A Python exception of raygait's class `name` (see [`ERROR_CLASSES`]).
fn raise<'py>(py: Python<'py>, name: &str, message: String) -> PyResult<Bound<'py, PyAny>> {
    py.import("raygait._raygait")?
        .getattr(name)?
        .call1((message,))
}

/// A bad value as a Python `raygait.InvalidError` (a `ValueError`).
pub(crate) fn invalid(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| match raise(py, "InvalidError", message) {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    })
}

/// The library error as a Python exception of raygait's classes, with the
/// message the CLI prints: the error and its sources, joined by `: `
/// (anyhow's `{:#}`). A file that could not be read is a `FileError` (an
/// `OSError`, errno and filename set; `FileMissingError` when it does not
/// exist), and so is a folder given for a file; anything else an
/// `InvalidError`.
pub(crate) fn to_py_err(e: raygait::Error) -> PyErr {
    let mut message = e.to_string();
    let mut source = std::error::Error::source(&e);
    while let Some(s) = source {
        message.push_str(&format!(": {s}"));
        source = s.source();
    }
    let os = match &e {
        raygait::Error::Io { path, os } => Some((path, os)),
        _ => None,
    };
    let folder = e.input_error() == Some(&raygait::InputError::NotAFile);
    let name = match os {
        Some((_, os)) if os.kind() == std::io::ErrorKind::NotFound => "FileMissingError",
        Some(_) => "FileError",
        None if folder => "FileError",
        None => "InvalidError",
    };
    Python::attach(|py| {
        let exc = raise(py, name, message)?;
        if let Some((path, os)) = os {
            exc.setattr("errno", os.raw_os_error())?;
            exc.setattr("strerror", os.to_string())?;
            exc.setattr("filename", path.display().to_string())?;
        }
        Ok::<_, PyErr>(PyErr::from_value(exc))
    })
    .unwrap_or_else(|e| e)
}

/// A count given from Python: a negative one is an `InvalidError` (a
/// ValueError), not an OverflowError.
pub(crate) fn count(name: &str, n: i64) -> PyResult<usize> {
    usize::try_from(n).map_err(|_| invalid(format!("{name}: {n} is negative: give a count >= 0")))
}

/// `obj` (any array-like) as a C-contiguous float64 numpy array.
pub(crate) fn float_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    obj.py()
        .import("numpy")?
        .call_method1("ascontiguousarray", (obj, "float64"))
}

/// `obj` shown by the pure-Python `raygait._show` module: `how` is
/// `text` (the repr) or `html` (Jupyter's `_repr_html_`: a table and an
/// inline SVG).
pub(crate) fn shown(obj: &Bound<'_, PyAny>, how: &str) -> PyResult<String> {
    obj.py()
        .import("raygait._show")?
        .call_method1(how, (obj,))?
        .extract()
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
        .map_err(|e| invalid(format!("could not encode the result: {e}")))?;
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
    add_error_classes(m)?;
    ask::register(m)?;
    fin::register(m)?;
    track::register(m)?;
    sweep::register(m)?;
    report::register(m)?;
    design::register(m)?;
    Ok(())
}
