//! Library errors.
//!
//! An [`Error`] means work could not start: a file could not be read, a file
//! was refused, or a setting is out of range. How a solve ended is never an
//! error; it is a status inside the solver's result (see `../shared/STYLE.md`).
//! Every input error names the file, the line (where there is one) and the
//! item at fault, and says what would fix it.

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
            Some(l) => write!(f, "{}:{}", self.file.display(), l),
            None => write!(f, "{}", self.file.display()),
        }
    }
}

/// What is wrong with an input file. Each variant is one class of fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// The file holds no data rows.
    #[error("the file is empty: it needs a header `{expected}` and at least one data row")]
    Empty {
        /// The header the file should start with.
        expected: String,
    },
    /// The file is not text.
    #[error("the file is not UTF-8 text (binary data?): export it as a plain CSV/TOML file")]
    NotText,
    /// The header line is missing or misspelled.
    #[error("header is `{found}`, expected `{expected}`: fix the header line")]
    BadHeader {
        /// The header wanted.
        expected: String,
        /// The header found.
        found: String,
    },
    /// A row has the wrong number of fields.
    #[error(
        "row has {found} fields, expected {expected}: remove stray columns or fill missing ones"
    )]
    FieldCount {
        /// Fields wanted.
        expected: usize,
        /// Fields found.
        found: usize,
    },
    /// A field is not a number.
    #[error("column `{column}`: `{value}` is not a number")]
    NotNumeric {
        /// Column name.
        column: String,
        /// Text found.
        value: String,
    },
    /// A field is NaN, infinite or overflows f64.
    #[error("column `{column}`: `{value}` is not a finite number")]
    NonFinite {
        /// Column name.
        column: String,
        /// Text found.
        value: String,
    },
    /// A field should be a non-negative integer index.
    #[error("column `{column}`: `{value}` is not a whole number >= {min}")]
    NotIndex {
        /// Column name.
        column: String,
        /// Text found.
        value: String,
        /// Smallest allowed value.
        min: u32,
    },
    /// The same (radial, joint) appears twice.
    #[error(
        "radial {radial}, joint {joint} appears twice (first on line {first_line}): delete one row"
    )]
    DuplicateJoint {
        /// Radial number.
        radial: u32,
        /// Joint number.
        joint: u32,
        /// Line of the first occurrence.
        first_line: usize,
    },
    /// A radial's joints are not numbered 0..n without gaps.
    #[error("radial {radial}: joint {missing} is missing (joints must be numbered 0, 1, 2, ... without gaps)")]
    JointGap {
        /// Radial number.
        radial: u32,
        /// First missing joint number.
        missing: u32,
    },
    /// Radials are not numbered 1..R without gaps.
    #[error("radial {missing} is missing: radials must be numbered 1..R from the leading edge without gaps")]
    RadialGap {
        /// First missing radial number.
        missing: u32,
    },
    /// A radial has fewer than two joints.
    #[error("radial {radial} has {joints} joint(s): a radial needs a root joint 0 and at least one more")]
    TooFewJoints {
        /// Radial number.
        radial: u32,
        /// Joints found.
        joints: usize,
    },
    /// Fewer than two radials.
    #[error("the skeleton has {radials} radial(s): cross-bracing needs at least two")]
    TooFewRadials {
        /// Radials found.
        radials: usize,
    },
    /// Two consecutive joints of a radial coincide in the plane.
    #[error("radial {radial}, segment {segment} (joints {a}-{b}) has zero length: joints coincide; remove the duplicate joint")]
    ZeroSegment {
        /// Radial number.
        radial: u32,
        /// Segment number (1-based).
        segment: u32,
        /// Inner joint.
        a: u32,
        /// Outer joint.
        b: u32,
    },
    /// A cross-brace link has zero rest length.
    #[error("cross-brace link radial {radial}-{next}, joint {joint} has zero rest length: the joints of neighbouring radials coincide")]
    ZeroLink {
        /// Radial number of the inner side.
        radial: u32,
        /// The next radial.
        next: u32,
        /// Joint number.
        joint: u32,
    },
    /// The rest pose is not flat.
    #[error("radial {radial}, joint {joint}: rest z = {z} mm exceeds the flatness tolerance {tol} mm; digitize the fin flat or raise the tolerance (--max-rest-z)")]
    NotFlat {
        /// Radial number.
        radial: u32,
        /// Joint number.
        joint: u32,
        /// Rest z found (mm).
        z: f64,
        /// Tolerance (mm).
        tol: f64,
    },
    /// A TOML document could not be parsed or has unknown/missing keys.
    #[error("{0}")]
    Toml(String),
    /// A value is outside its allowed range.
    #[error("`{item}` = {value}: {reason}")]
    OutOfRange {
        /// The key or item.
        item: String,
        /// The value found, as text.
        value: String,
        /// What is allowed.
        reason: String,
    },
    /// A file that an input points to does not exist or cannot be read.
    #[error("`{item}` points to `{target}`, which cannot be read: {reason}")]
    MissingFile {
        /// The key naming the file.
        item: String,
        /// The file it names.
        target: String,
        /// The I/O reason.
        reason: String,
    },
    /// A region file is inconsistent (polygons, limits, names).
    #[error("{0}")]
    Region(String),
    /// A track's chord station is not a fraction of the chord.
    #[error("column `station`: {value} is not a chord fraction in [0, 1] (0 = leading edge, 1 = trailing edge): give stations as fractions of the chord, not mm")]
    StationOutOfRange {
        /// The station found.
        value: f64,
    },
    /// Two samples of one station share a time.
    #[error(
        "station {station}: t = {t} s appears twice (first on line {first_line}): delete one row"
    )]
    DuplicateSample {
        /// Chord station.
        station: f64,
        /// Time (s).
        t: f64,
        /// Line of the first occurrence.
        first_line: usize,
    },
    /// A station's samples go back in time.
    #[error("station {station}: t = {t} s comes after t = {previous} s (line {previous_line}): rows of one station must be in time order (concatenated trials? split them into separate files)")]
    TimeOrder {
        /// Chord station.
        station: f64,
        /// Time found (s).
        t: f64,
        /// Time of the previous row of this station (s).
        previous: f64,
        /// Line of that row.
        previous_line: usize,
    },
    /// A station has no usable sample.
    #[error("station {station}: no usable sample (every z is empty, NaN or below the likelihood cutoff): drop the station or lower the cutoff")]
    NoUsableSamples {
        /// Chord station, or the body part and its station.
        station: String,
    },
    /// A DeepLabCut file's header has the wrong number of rows.
    #[error("DeepLabCut header has {found} row(s) before the first frame; expected 3 (scorer, bodyparts, coords) or 4 (scorer, individuals, bodyparts, coords)")]
    DlcHeaderDepth {
        /// Header rows found.
        found: usize,
    },
    /// A DeepLabCut file's `coords` row is not x, y, likelihood per body part.
    #[error("DeepLabCut column {column}: coords `{found}`, expected `{expected}` (each body part has x, y, likelihood in that order)")]
    DlcCoords {
        /// 1-based column.
        column: usize,
        /// The coordinate name found.
        found: String,
        /// The coordinate name expected.
        expected: String,
    },
    /// A body part named in the station map is not in the DeepLabCut file.
    #[error("body part `{bodypart}` (in the station map) is not in the file; it has: {available}")]
    DlcMissingBodypart {
        /// The body part.
        bodypart: String,
        /// The body parts the file has.
        available: String,
    },
    /// The DeepLabCut individual to use is not determined.
    #[error("{0}")]
    DlcIndividual(String),
    /// DeepLabCut frame indices repeat or go back.
    #[error("frame {frame} comes after frame {previous}: frame indices must increase")]
    FrameOrder {
        /// Frame index found.
        frame: u64,
        /// Previous frame index.
        previous: u64,
    },
    /// Anything else, stated in words.
    #[error("{0}")]
    Other(String),
}

/// The library's error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// An input file was refused.
    #[error("{at}: {what}")]
    Input {
        /// Where.
        at: Location,
        /// What.
        what: InputError,
    },
    /// A setting or argument is out of range (no file involved).
    #[error("invalid setting `{item}`: {reason}")]
    Setting {
        /// The setting.
        item: String,
        /// What is wrong and what is allowed.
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
            source,
        }
    }

    /// A bad setting.
    pub fn setting(item: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Setting {
            item: item.into(),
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
