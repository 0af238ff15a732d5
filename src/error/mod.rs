//! Library errors.
//!
//! An [`Error`] means work could not start: a file could not be read, a file
//! was refused, or a setting is out of range. How a solve ended is never an
//! error; it is a status inside the solver's result (see `../shared/STYLE.md`).
//! Every input error names the file, the line (where there is one) and the
//! item at fault, and says what would fix it.

//!
//! The families live in their own files: [`Location`] (where), [`InputError`]
//! [`PolygonFault`] and [`CellFault`] (what is wrong with an input), and the text helpers
//! [`toml_error`] and [`clip`]. Every item is re-exported here, so
//! `raygait::error::InputError` and the like are the paths to use.

mod cell;
mod input;
mod location;
mod polygon;
mod text;

pub use cell::CellFault;
pub use input::InputError;
pub use location::Location;
pub use polygon::PolygonFault;
pub use text::{clip, printable, shown_path, toml_error, CLIP, PATH_CLIP};

use std::path::{Path, PathBuf};

/// The library's error. New kinds may be added: match with a `_` arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written. The OS error is part of the
    /// message and not also a `source()`: a chain printer (anyhow's `{:#}`,
    /// the Python bindings) would print it twice.
    #[error("{}: {os}", shown_path(path))]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        os: std::io::Error,
    },
    /// An output path cannot be written as asked (a file where a folder
    /// should be, a folder held by another run).
    #[error("{}: {reason}", shown_path(path))]
    Output {
        /// The output file or folder.
        path: PathBuf,
        /// What is wrong and what would fix it.
        reason: String,
    },
    /// An input file was refused.
    #[error("{at}: {what}")]
    Input {
        /// Where.
        at: Location,
        /// What.
        what: InputError,
    },
    /// The model gave a NaN or an infinity: the inputs are outside its
    /// domain. Never turned into a verdict.
    #[error("the model gave a non-finite value at {at} for the gait ({gait}): the skeleton or the gait is outside the model's domain")]
    NonFinite {
        /// The first non-finite item.
        at: String,
        /// The gait, in report units.
        gait: String,
    },
    /// A setting or argument is out of range (no file involved).
    #[error("invalid setting `{item}`: {reason}")]
    Setting {
        /// The setting.
        item: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// A figure could not be drawn (plotters or the shipped font failed).
    #[error("{}: the figure could not be drawn: {reason}", shown_path(path))]
    Plot {
        /// The figure file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

impl Error {
    /// An input error at `file`, `line`.
    pub fn input(file: &Path, line: Option<usize>, what: InputError) -> Self {
        Error::Input {
            at: Location::new(file, line),
            what,
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            os: source,
        }
    }

    /// An output at `path` that cannot be written as asked.
    pub fn output(path: &Path, reason: impl Into<String>) -> Self {
        Error::Output {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    /// A bad setting.
    pub fn setting(item: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Setting {
            item: item.into(),
            reason: reason.into(),
        }
    }

    /// A figure at `path` that could not be drawn.
    pub fn plot(path: &Path, reason: impl Into<String>) -> Self {
        Error::Plot {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    /// The input fault, if this is an input error.
    pub fn input_error(&self) -> Option<&InputError> {
        match self {
            Error::Input { what, .. } => Some(what),
            _ => None,
        }
    }
}

/// Result with the library's error.
pub type Result<T> = std::result::Result<T, Error>;
