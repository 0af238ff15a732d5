//! A grid axis of a request: `n` evenly spaced values of one gait input
//! ([`Axis`]), typed in a problem file or JSON (`x = { param = "nc", from =
//! 0, to = 2, n = 41 }`) and read from `NAME:FROM:TO:N` text on the command
//! line (and in problem files written before the table form).

use crate::analysis::envelope::Axis;
use crate::error::Result;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A grid axis as a request holds it: typed, or text that does not read as
/// an axis, kept so that [`GridAxis::axis`] refuses it as input (exit 1)
/// with the reason, as a bad value of a problem file is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum GridAxis {
    /// The axis.
    Given(Axis),
    /// Text that is not `NAME:FROM:TO:N` with valid values.
    Malformed(String),
}

impl GridAxis {
    /// The axis of `NAME:FROM:TO:N` text (the default axes' form).
    pub fn text(spec: &str) -> GridAxis {
        match Axis::parse(spec, "axis") {
            Ok(a) => GridAxis::Given(a),
            Err(_) => GridAxis::Malformed(spec.to_string()),
        }
    }

    /// The command line's reading: never refused by clap (see [`GridAxis`]).
    pub(crate) fn lenient(s: &str) -> std::result::Result<GridAxis, std::convert::Infallible> {
        Ok(GridAxis::text(s))
    }

    /// The axis, checked; `flag` (`x` or `y`) labels errors.
    pub fn axis(&self, flag: &str) -> Result<Axis> {
        match self {
            GridAxis::Given(a) => a.checked(flag),
            GridAxis::Malformed(text) => Axis::parse(text, flag),
        }
    }
}

/// The text form: `NAME:FROM:TO:N`, or the text given.
impl std::fmt::Display for GridAxis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GridAxis::Given(a) => a.fmt(f),
            GridAxis::Malformed(text) => f.write_str(text),
        }
    }
}

impl Serialize for GridAxis {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            GridAxis::Given(a) => a.serialize(s),
            GridAxis::Malformed(text) => s.serialize_str(text),
        }
    }
}

/// Text is `NAME:FROM:TO:N`; a table is the [`Axis`] itself.
impl<'de> Deserialize<'de> for GridAxis {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Form {
            Text(String),
            Table(Axis),
        }
        Ok(match Form::deserialize(d)? {
            Form::Text(t) => GridAxis::text(&t),
            Form::Table(a) => GridAxis::Given(a),
        })
    }
}
