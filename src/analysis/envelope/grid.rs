//! The grid of an envelope: its axes and the shard of the cells one job
//! of an array computes.

use crate::analysis::maxamp::Param;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// One grid axis: `n` evenly spaced values of a gait input from `from` to
/// `to` (edge units: degrees for delta).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The input (nc, ns or delta).
    pub param: Param,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (>= 1; 1 only when from = to).
    pub n: usize,
}

/// Largest number of values on one axis.
pub const MAX_AXIS: usize = 10_000;

impl Axis {
    /// Parses `NAME:FROM:TO:N`, e.g. `nc:0:2:41`; `flag` labels errors.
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
        let axis = Axis { param, from, to, n };
        axis.validate().map_err(|e| match e {
            Error::Setting { reason, .. } => bad(reason),
            e => e,
        })?;
        Ok(axis)
    }

    /// Refuses theta_max as an axis, non-finite ends, N = 0 or above
    /// [`MAX_AXIS`], from >= to with N > 1, and from != to with N = 1.
    pub fn validate(&self) -> Result<()> {
        let bad = |why: &str| Err(Error::setting("axis", why.to_string()));
        if self.param == Param::ThetaMax {
            return bad("theta_max is what each cell solves for: sweep nc, ns or delta");
        }
        if !(self.from.is_finite() && self.to.is_finite()) {
            return bad("FROM and TO must be finite numbers");
        }
        if self.n == 0 || self.n > MAX_AXIS {
            return bad("N must be between 1 and 10000");
        }
        if self.n == 1 && self.from != self.to {
            return bad("one value (N = 1) needs FROM = TO");
        }
        if self.n > 1 && self.from >= self.to {
            return bad("FROM must be less than TO");
        }
        if self.param == Param::Delta && (self.from.abs() > 90.0 || self.to.abs() > 90.0) {
            return bad("delta beyond 90 degrees is outside the model");
        }
        Ok(())
    }

    /// Value `i` (0-based, < n), edge units.
    pub fn value(&self, i: usize) -> f64 {
        if self.n == 1 {
            self.from
        } else if i + 1 == self.n {
            self.to
        } else {
            self.from + (self.to - self.from) * i as f64 / (self.n - 1) as f64
        }
    }

    /// `NAME:FROM:TO:N`.
    pub fn spec(&self) -> String {
        format!("{}:{}:{}:{}", self.param.name(), self.from, self.to, self.n)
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
