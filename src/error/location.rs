//! Where in an input an error sits.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where in an input an error sits.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file (or a label such as `<stdin>`).
    pub file: PathBuf,
    /// 1-based line, when the fault is on one line.
    pub line: Option<usize>,
}

impl Location {
    /// A location in `file`, optionally at a 1-based `line`.
    pub fn new(file: &Path, line: Option<usize>) -> Self {
        Location {
            file: file.to_path_buf(),
            line,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}", super::shown_path(&self.file), l),
            None => write!(f, "{}", super::shown_path(&self.file)),
        }
    }
}
