//! The grid of an envelope: its axes and the shard of the cells one job
//! of an array computes.

use crate::analysis::maxamp::Param;
use crate::error::{Error, Result};
use crate::model::units::{Deg, Quantity};
use serde::{Deserialize, Serialize};

/// One grid axis: `n` evenly spaced values of a gait input from `lo` to
/// `hi`, each end with its unit ([`Quantity`]): an angle (delta) as
/// [`Deg`] or [`Rad`](crate::model::units::Rad), Nc and Ns as plain
/// numbers. Made by [`Axis::new`] in code, or read from the text form
/// `NAME:FROM:TO:N` ([`Axis::parse`]) or the table form `{ param, from, to,
/// n }`, which hold degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "AxisTable", into = "AxisTable")]
pub struct Axis {
    /// The input (nc, ns or delta).
    pub param: Param,
    lo: Quantity,
    hi: Quantity,
    /// Number of values (>= 1; 1 only when lo = hi).
    pub n: usize,
}

/// The table form of an [`Axis`], in edge units (degrees for delta), as
/// problem files, JSON and envelope files hold it.
#[derive(Serialize, Deserialize)]
#[serde(rename = "Axis", deny_unknown_fields)]
struct AxisTable {
    param: Param,
    from: f64,
    to: f64,
    n: usize,
}

impl From<AxisTable> for Axis {
    fn from(t: AxisTable) -> Axis {
        let end = |v: f64| match t.param.is_angle() {
            true => Quantity::from(Deg(v)),
            false => Quantity::from(v),
        };
        Axis {
            param: t.param,
            lo: end(t.from),
            hi: end(t.to),
            n: t.n,
        }
    }
}

impl From<Axis> for AxisTable {
    fn from(a: Axis) -> AxisTable {
        AxisTable {
            param: a.param,
            from: a.lo.user(),
            to: a.hi.user(),
            n: a.n,
        }
    }
}

/// Largest number of values on one axis.
pub const MAX_AXIS: usize = 10_000;

/// The default X axis: Nc from 0 to 2, 41 values.
pub const DEFAULT_X: Axis = Axis {
    param: Param::Nc,
    lo: Quantity::Number(0.0),
    hi: Quantity::Number(2.0),
    n: 41,
};

/// The default Y axis: Ns from 0 to 1, 21 values.
pub const DEFAULT_Y: Axis = Axis {
    param: Param::Ns,
    lo: Quantity::Number(0.0),
    hi: Quantity::Number(1.0),
    n: 21,
};

impl Axis {
    /// The axis of `n` values of `param` from `lo` to `hi`, checked
    /// ([`Axis::validate`]): delta's ends as [`Deg`] or
    /// [`Rad`](crate::model::units::Rad), Nc's and Ns's plain numbers.
    ///
    /// ```
    /// use raygait::analysis::envelope::Axis;
    /// use raygait::analysis::maxamp::Param;
    /// use raygait::model::units::{Deg, Rad};
    /// let deg = Axis::new(Param::Delta, Deg(-2.0), Deg(2.0), 5)?;
    /// assert_eq!(deg.spec(), "delta:-2:2:5");
    /// assert_eq!(deg.value(4).internal(), 2f64.to_radians());
    /// let rad = Axis::new(Param::Delta, Rad(-0.1), Rad(0.1), 3)?;
    /// assert_eq!(rad.value(1).internal(), 0.0);
    /// assert!(Axis::new(Param::Delta, -2.0, 2.0, 5).is_err());
    /// assert!(Axis::new(Param::Nc, Deg(0.0), Deg(1.0), 5).is_err());
    /// assert_eq!(Axis::new(Param::Nc, 0.0, 2.0, 41)?.spec(), "nc:0:2:41");
    /// # Ok::<(), raygait::Error>(())
    /// ```
    pub fn new<Q: Into<Quantity>>(param: Param, lo: Q, hi: Q, n: usize) -> Result<Axis> {
        let (lo, hi) = (lo.into(), hi.into());
        if lo.is_angle() != param.is_angle() {
            let why = if param.is_angle() {
                "is an angle: give its ends as Deg(..) or Rad(..), not plain numbers"
            } else {
                "is a plain number (a wave count): give its ends without Deg or Rad"
            };
            return Err(Error::setting("axis", format!("{} {why}", param.name())));
        }
        let axis = Axis { param, lo, hi, n };
        axis.validate()?;
        Ok(axis)
    }

    /// Parses `NAME:FROM:TO:N`, e.g. `nc:0:2:41` (degrees for delta);
    /// `flag` labels errors.
    pub fn parse(spec: &str, flag: &str) -> Result<Axis> {
        let bad = |why: String| Error::setting(flag, format!("`{spec}`: {why}"));
        let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
        if parts.len() != 4 {
            return Err(bad(
                "write NAME:FROM:TO:N, e.g. nc:0:2:41 (N values from FROM to TO)".into(),
            ));
        }
        let param = Param::from_name(parts[0]).ok_or_else(|| {
            bad(format!(
                "`{}` is not a gait input: use nc, ns or delta",
                parts[0]
            ))
        })?;
        let num = |s: &str, what: &str| -> Result<f64> {
            s.parse::<f64>()
                .map_err(|_| bad(format!("{what} `{s}` is not a number")))
        };
        let from = num(parts[1], "FROM")?;
        let to = num(parts[2], "TO")?;
        let n: usize = parts[3]
            .parse()
            .map_err(|_| bad(format!("N `{}` is not a whole number", parts[3])))?;
        let axis = Axis::from(AxisTable { param, from, to, n });
        axis.validate().map_err(|e| match e {
            Error::Setting { reason, .. } => bad(reason),
            e => e,
        })?;
        Ok(axis)
    }

    /// The axis, checked as [`Axis::parse`] checks its text; `flag` labels
    /// errors.
    pub fn checked(self, flag: &str) -> Result<Axis> {
        Axis::parse(&self.spec(), flag).map(|_| self)
    }

    /// Refuses theta_max as an axis, non-finite ends, N = 0 or above
    /// [`MAX_AXIS`], lo >= hi with N > 1, and lo != hi with N = 1.
    pub fn validate(&self) -> Result<()> {
        let bad = |why: &str| Err(Error::setting("axis", why.to_string()));
        if self.param == Param::ThetaMax {
            return bad("theta_max is what each cell solves for: sweep nc, ns or delta");
        }
        let (lo, hi) = (self.lo.user(), self.hi.user());
        if !(lo.is_finite() && hi.is_finite()) {
            return bad("FROM and TO must be finite numbers");
        }
        if self.n == 0 || self.n > MAX_AXIS {
            return bad("N must be between 1 and 10000");
        }
        if self.n == 1 && lo != hi {
            return bad("one value (N = 1) needs FROM = TO");
        }
        if self.n > 1 && lo >= hi {
            return bad("FROM must be less than TO");
        }
        if self.param == Param::Delta && (lo.abs() > 90.0 || hi.abs() > 90.0) {
            return bad("delta beyond 90 degrees is outside the model");
        }
        Ok(())
    }

    /// The first value.
    pub fn lo(&self) -> Quantity {
        self.lo
    }

    /// The last value.
    pub fn hi(&self) -> Quantity {
        self.hi
    }

    /// Value `i` (0-based, < n), in the unit of the ends.
    pub fn value(&self, i: usize) -> Quantity {
        let (a, b) = (self.lo.amount(), self.hi.amount());
        self.lo.with(if self.n == 1 {
            a
        } else if i + 1 == self.n {
            b
        } else {
            a + (b - a) * i as f64 / (self.n - 1) as f64
        })
    }

    /// `NAME:FROM:TO:N`, degrees for delta.
    pub fn spec(&self) -> String {
        format!(
            "{}:{}:{}:{}",
            self.param.name(),
            self.lo.user(),
            self.hi.user(),
            self.n
        )
    }
}

/// The text form, `NAME:FROM:TO:N` ([`Axis::spec`]).
impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.spec())
    }
}

/// A slice of the cells for one job of an array: cells k with
/// k mod count = index - 1 (index 1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// 1..=count.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` with 1 <= I <= N.
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || {
            Error::setting(
                "--shard",
                format!("`{s}`: write I/N with 1 <= I <= N, e.g. 3/8 (with SLURM: --shard $SLURM_ARRAY_TASK_ID/N and --array=1-N)"),
            )
        };
        let (a, b) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = a.trim().parse().map_err(|_| bad())?;
        let count: usize = b.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether cell `k` belongs to this shard.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::units::Rad;

    #[test]
    fn an_axis_in_radians_is_written_in_degrees_and_its_cells_are_the_same_gaits() {
        let pi = std::f64::consts::PI;
        // delta from -2 to 2 deg, 5 values: -2, -1, 0, 1, 2 deg.
        let deg = Axis::new(Param::Delta, Deg(-2.0), Deg(2.0), 5).expect("valid");
        let rad = Axis::new(Param::Delta, Rad(-pi / 90.0), Rad(pi / 90.0), 5).expect("valid");
        for i in 0..5 {
            let want = (i as f64 - 2.0) * pi / 180.0;
            assert!((deg.value(i).internal() - want).abs() < 1e-16, "{i}");
            assert!((rad.value(i).internal() - want).abs() < 1e-16, "{i}");
            assert!(
                (rad.value(i).user() - (i as f64 - 2.0)).abs() < 1e-13,
                "{i}"
            );
        }
        // The table and text forms hold degrees.
        let table = serde_json::to_value(deg).expect("json");
        assert_eq!(
            table,
            serde_json::json!({"param": "delta", "from": -2.0, "to": 2.0, "n": 5})
        );
        let back: Axis = serde_json::from_value(table).expect("read");
        assert_eq!(back, deg);
        assert_eq!(Axis::parse("delta:-2:2:5", "x").expect("text"), deg);
        assert_eq!(DEFAULT_X, Axis::parse("nc:0:2:41", "x").expect("text"));
        assert_eq!(DEFAULT_Y.spec(), "ns:0:1:21");
    }
}
