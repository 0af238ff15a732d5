//! Why an envelope cell cannot be right.

use std::fmt;

/// Why an envelope cell cannot be right (see [`InputError::BadCell`](super::InputError::BadCell)).
#[derive(Debug, Clone, PartialEq)]
pub enum CellFault {
    /// Its x, y are not the grid's values at its k.
    OffGrid {
        /// x found.
        x: f64,
        /// y found.
        y: f64,
    },
    /// Values are given although the status is not `solved`, or missing
    /// although it is.
    ValuesVsStatus {
        /// The status.
        status: String,
    },
    /// A value is negative or not finite.
    BadValue {
        /// The key.
        key: String,
        /// The value.
        value: f64,
    },
    /// A theta_max outside the envelope's bounds of theta_max (or, for
    /// the theta_max of a best value, above the cell's largest theta_max).
    OutOfBounds {
        /// The key.
        key: String,
        /// The value (deg).
        value: f64,
        /// Lower bound (deg).
        lo: f64,
        /// Upper bound (deg).
        hi: f64,
    },
    /// The amplitude at theta_max above the cell's largest amplitude over
    /// [lower bound, theta_max], or an amplitude no skeleton could make
    /// ([`crate::model::limits::MAX_AMPLITUDE_MM`]).
    Amplitude {
        /// The key.
        key: String,
        /// The value (mm).
        value: f64,
        /// The most it may be (mm).
        most: f64,
    },
    /// The limit does not go with the status (`strain` and `bound` with
    /// `solved`, `infeasible` with `infeasible`, none otherwise).
    LimitVsStatus {
        /// The limit (`none` when absent).
        limit: String,
        /// The status.
        status: String,
    },
    /// A binding link and region must be given exactly when the limit is
    /// `strain` or `infeasible`.
    LinkVsLimit {
        /// The limit (`none` when absent).
        limit: String,
    },
    /// The binding link is not a link of the skeleton.
    NoSuchLink {
        /// Radial r.
        radial: usize,
        /// Joint s.
        joint: usize,
    },
    /// The binding region is not the region of the binding link.
    WrongRegion {
        /// The region named.
        found: String,
        /// The link's region.
        expected: String,
    },
    /// A binding region whose name no region may have (control
    /// characters, or longer than a name may be).
    RegionName {
        /// The name, escaped and clipped.
        name: String,
    },
    /// A best value of a hydro objective where it does not belong.
    Best {
        /// Why not.
        why: String,
    },
}

impl fmt::Display for CellFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CellFault::OffGrid { x, y } => write!(f, "x, y = {x}, {y} are not on the grid"),
            CellFault::ValuesVsStatus { status } => write!(
                f,
                "values must be given exactly when the status is solved (it is `{status}`)"
            ),
            CellFault::BadValue { key, value } => {
                write!(f, "`{key}` = {value} is negative or not finite")
            }
            CellFault::OutOfBounds { key, value, lo, hi } => {
                write!(f, "`{key}` = {value} deg is outside [{lo}, {hi}] deg")
            }
            CellFault::Amplitude { key, value, most } => write!(
                f,
                "`{key}` = {value:?} mm is above {most:?} mm, the most it can be (the largest amplitude of the cell, or of any skeleton)"
            ),
            CellFault::LimitVsStatus { limit, status } => write!(
                f,
                "limit `{limit}` does not go with status `{status}` (strain or bound go with solved, infeasible with infeasible, none with the others)"
            ),
            CellFault::LinkVsLimit { limit } => write!(
                f,
                "a binding link and region are given exactly when the limit is strain or infeasible (it is `{limit}`)"
            ),
            CellFault::NoSuchLink { radial, joint } => write!(
                f,
                "binding link radial {radial}, joint {joint} is not a link of the skeleton"
            ),
            CellFault::WrongRegion { found, expected } => write!(
                f,
                "binding region `{found}` is not the region of its link (`{expected}`)"
            ),
            CellFault::RegionName { name } => write!(
                f,
                "binding region `{name}` is not a region name (1 to 80 printable characters)"
            ),
            CellFault::Best { why } => write!(f, "{why}"),
        }
    }
}
