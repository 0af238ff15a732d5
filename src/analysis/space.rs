//! The gait space a study searches: which gait inputs (Russo et al. 2015,
//! eq. 1: theta_max, Nc, Ns, delta) are free and within which bounds, which
//! are fixed, and whether delta follows theta_max in a fixed ratio.
//!
//! [`GaitSpace`] is the library form (radians inside), built in code with
//! its typed builder or from a file's [`SpaceSpec`] (degrees). `maxamp`,
//! `envelope` and the studies share it.

use crate::error::{Error, Result};
use crate::model::gait::{Gait, N_PARAMS};
use crate::model::units::Quantity;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A gait input that can be free, fixed or swept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Param {
    /// theta_max (rad inside, degrees at the edges).
    ThetaMax,
    /// Nc.
    Nc,
    /// Ns.
    Ns,
    /// delta (rad inside, degrees at the edges).
    Delta,
}

impl Param {
    /// All four, in gait order.
    pub const ALL: [Param; 4] = [Param::ThetaMax, Param::Nc, Param::Ns, Param::Delta];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Param::ThetaMax => "theta_max",
            Param::Nc => "nc",
            Param::Ns => "ns",
            Param::Delta => "delta",
        }
    }

    /// The input named `s`: `theta_max`, `nc`, `ns`, `delta`, or the JSON
    /// spellings `theta_max_deg` and `delta_deg` (and `theta-max`) as equal
    /// aliases.
    pub(crate) fn from_name(s: &str) -> Option<Param> {
        match s.trim() {
            "theta_max" | "theta-max" | "theta_max_deg" => Some(Param::ThetaMax),
            "nc" => Some(Param::Nc),
            "ns" => Some(Param::Ns),
            "delta" | "delta_deg" => Some(Param::Delta),
            _ => None,
        }
    }

    /// Index in [`Gait::to_array`] (and in a [`GaitSpace`]'s arrays).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the input is an angle (degrees at the edges).
    pub(crate) fn is_angle(self) -> bool {
        matches!(self, Param::ThetaMax | Param::Delta)
    }

    /// A value in edge units (degrees for angles) to library units (rad).
    pub(crate) fn to_internal(self, v: f64) -> f64 {
        if self.is_angle() {
            v.to_radians()
        } else {
            v
        }
    }

    /// A value in library units to edge units.
    pub(crate) fn to_user(self, v: f64) -> f64 {
        if self.is_angle() {
            v.to_degrees()
        } else {
            v
        }
    }
}

const PARAM_LIST: &str = "theta_max, nc, ns, delta";

/// The free inputs, their bounds, and the values of the fixed ones.
///
/// Arrays are indexed by [`Param::index`], in library units (radians for
/// angles). Defaults: theta_max, Nc and Ns free within
/// [`DEFAULT_BOUNDS`]; delta fixed at 0 (within its default bounds when
/// freed); phase 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitSpace {
    /// Lower bounds.
    pub lo: [f64; 4],
    /// Upper bounds.
    pub hi: [f64; 4],
    /// Which inputs are free.
    pub free: [bool; 4],
    /// Values of the fixed inputs (ignored for free ones, and for delta when
    /// `delta_ratio` is set).
    pub value: [f64; 4],
    /// When set, delta = ratio * theta_max (delta is then neither free nor
    /// fixed): a fixed up:down flap ratio (theta + delta)/(theta - delta).
    pub delta_ratio: Option<f64>,
    /// Phase offset (cycles).
    pub phase: f64,
}

/// The default bounds of every study that searches gaits (`fit`, `maxamp`,
/// `envelope`), in edge units (degrees for angles), in [`Param`] order:
/// theta_max 0..10 deg, Nc 0..2.5, Ns -1..1, delta -10..10 deg. A negative
/// Ns (a span-wise wave running toward the root) and a negative delta (a
/// downward-biased flap) are gaits a fin can make, so neither is excluded.
pub const DEFAULT_BOUNDS: [[f64; 2]; 4] = [[0.0, 10.0], [0.0, 2.5], [-1.0, 1.0], [-10.0, 10.0]];

impl Default for GaitSpace {
    fn default() -> Self {
        let b = DEFAULT_BOUNDS;
        GaitSpace {
            lo: Param::ALL.map(|p| p.to_internal(b[p.index()][0])),
            hi: Param::ALL.map(|p| p.to_internal(b[p.index()][1])),
            free: [true, true, true, false],
            value: [0.0; 4],
            delta_ratio: None,
            phase: 0.0,
        }
    }
}

/// How a study's inputs are set, as written in files (degrees for angles).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpaceSpec {
    /// Fixed inputs: name -> value (`theta_max`, `nc`, `ns`, `delta`, `phase`).
    pub fix: BTreeMap<String, f64>,
    /// Bounds of free inputs: name -> [lower, upper].
    pub bounds: BTreeMap<String, [f64; 2]>,
    /// Inputs to free beyond the defaults (e.g. `["delta"]`).
    pub free: Vec<String>,
    /// delta = ratio * theta_max.
    pub delta_ratio: Option<f64>,
}

impl SpaceSpec {
    /// The space these settings describe, validated.
    pub fn space(&self) -> Result<GaitSpace> {
        let mut sp = GaitSpace::default();
        let param = |item: &str, name: &str| {
            Param::from_name(name).ok_or_else(|| {
                Error::setting(
                    item,
                    format!("`{name}` is not a gait input: use one of {PARAM_LIST}"),
                )
            })
        };
        for name in &self.free {
            let p = param("free", name)?;
            sp.free[p.index()] = true;
        }
        for (name, &[a, b]) in &self.bounds {
            let p = param("bounds", name)?;
            sp.lo[p.index()] = p.to_internal(a);
            sp.hi[p.index()] = p.to_internal(b);
        }
        for (name, &v) in &self.fix {
            if name == "phase" {
                sp.phase = v;
                continue;
            }
            let p = param("fix", name)?;
            if self.free.iter().any(|f| f == name) {
                return Err(Error::setting(
                    "fix",
                    format!("`{name}` is both fixed and freed: choose one"),
                ));
            }
            sp.free[p.index()] = false;
            sp.value[p.index()] = p.to_internal(v);
        }
        sp.delta_ratio = self.delta_ratio;
        if sp.delta_ratio.is_some() {
            if self.free.iter().any(|f| f == "delta") || self.fix.contains_key("delta") {
                return Err(Error::setting(
                    "delta_ratio",
                    "ties delta to theta_max: do not also fix or free delta",
                ));
            }
            sp.free[Param::Delta.index()] = false;
        }
        sp.validate()?;
        Ok(sp)
    }
}

impl GaitSpace {
    /// Refuses non-finite or inverted bounds, theta_max bounds outside
    /// [0, 90] deg, |delta| over 90 deg, and non-finite fixed values.
    pub fn validate(&self) -> Result<()> {
        let right = std::f64::consts::FRAC_PI_2;
        for p in Param::ALL {
            let i = p.index();
            let (lo, hi) = (p.to_user(self.lo[i]), p.to_user(self.hi[i]));
            let item = format!("bounds.{}", p.name());
            if !(lo.is_finite() && hi.is_finite()) || lo > hi {
                return Err(Error::setting(
                    item,
                    format!("[{lo}, {hi}]: bounds must be finite with lower <= upper"),
                ));
            }
            let v = self.value[i];
            if !v.is_finite() {
                return Err(Error::setting(
                    format!("fix.{}", p.name()),
                    "must be a finite number",
                ));
            }
            if p.is_angle() {
                let (a, b) = if self.free[i] {
                    (self.lo[i], self.hi[i])
                } else {
                    (v, v)
                };
                if a.abs() > right || b.abs() > right {
                    return Err(Error::setting(
                        p.name(),
                        "per-joint angles beyond 90 degrees are outside the model",
                    ));
                }
            }
        }
        let t = Param::ThetaMax.index();
        let (tlo, thi) = if self.free[t] {
            (self.lo[t], self.hi[t])
        } else {
            (self.value[t], self.value[t])
        };
        if tlo < 0.0 {
            return Err(Error::setting(
                "theta_max",
                "must be >= 0 (a negative amplitude is a half-cycle phase shift)",
            ));
        }
        if let Some(rho) = self.delta_ratio {
            if !rho.is_finite() || (rho * thi).abs() > right {
                return Err(Error::setting(
                    "delta_ratio",
                    format!("{rho}: delta = ratio*theta_max must stay within 90 degrees"),
                ));
            }
        }
        if !self.phase.is_finite() {
            return Err(Error::setting("phase", "must be a finite number"));
        }
        Ok(())
    }

    /// The free inputs (those with lower < upper), in gait order.
    pub fn free_params(&self) -> Vec<Param> {
        Param::ALL
            .into_iter()
            .filter(|p| {
                let i = p.index();
                self.free[i]
                    && self.lo[i] < self.hi[i]
                    && !(*p == Param::Delta && self.delta_ratio.is_some())
            })
            .collect()
    }

    /// The starting point: fixed values, free inputs at their lower bounds.
    pub fn base(&self) -> [f64; 4] {
        std::array::from_fn(|i| {
            if self.free[i] {
                self.lo[i]
            } else {
                self.value[i]
            }
        })
    }

    /// The gait at `x` (library units), applying the delta ratio.
    pub fn gait(&self, x: &[f64; 4]) -> Gait {
        let delta = match self.delta_ratio {
            Some(rho) => rho * x[0],
            None => x[3],
        };
        Gait {
            theta_max: x[0],
            nc: x[1],
            ns: x[2],
            delta,
            phase: self.phase,
        }
    }

    /// d(gait inputs)/d(x_p): unit vector, plus rho on delta for theta_max
    /// when the ratio is set.
    pub(crate) fn chain(&self, p: Param, g: &[f64; N_PARAMS]) -> f64 {
        let mut v = g[p.index()];
        if let (Param::ThetaMax, Some(rho)) = (p, self.delta_ratio) {
            v += rho * g[3];
        }
        v
    }
}

impl GaitSpace {
    /// A builder from the default space (see the type's doc), to be
    /// narrowed with [`GaitSpaceBuilder::fix`], [`GaitSpaceBuilder::free`],
    /// [`GaitSpaceBuilder::delta_ratio`] and [`GaitSpaceBuilder::phase`],
    /// then checked by [`GaitSpaceBuilder::build`]. Angles are given as
    /// [`Deg`](crate::model::units::Deg) or [`Rad`](crate::model::units::Rad), Nc and Ns as plain numbers.
    ///
    /// ```
    /// use raygait::analysis::space::{GaitSpace, Param};
    /// use raygait::model::units::{Deg, Rad};
    /// let space = GaitSpace::builder()
    ///     .fix(Param::Nc, 0.2)
    ///     .fix(Param::Ns, 0.2)
    ///     .free(Param::ThetaMax, Deg(0.0)..=Deg(5.0))
    ///     .delta_ratio(0.5 / 1.45)
    ///     .build()?;
    /// assert_eq!(space.free_params(), vec![Param::ThetaMax]);
    /// assert!((space.hi[0] - 5f64.to_radians()).abs() < 1e-15);
    /// let free = |lo, hi| GaitSpace::builder().free(Param::ThetaMax, Deg(lo)..=Deg(hi)).build();
    /// assert!(free(5.0, 1.0).is_err());
    /// // An angle given as a plain number, or Nc as an angle, is refused.
    /// assert!(GaitSpace::builder().fix(Param::Delta, 0.5).build().is_err());
    /// assert!(GaitSpace::builder().fix(Param::Nc, Rad(0.2)).build().is_err());
    /// # Ok::<(), raygait::error::Error>(())
    /// ```
    pub fn builder() -> GaitSpaceBuilder {
        GaitSpaceBuilder {
            space: GaitSpace::default(),
            fault: None,
        }
    }
}

/// A [`GaitSpace`] being set up in code (see [`GaitSpace::builder`]). It
/// keeps the first value given in the wrong kind of unit, which
/// [`GaitSpaceBuilder::build`] refuses.
#[derive(Debug, Clone)]
pub struct GaitSpaceBuilder {
    space: GaitSpace,
    fault: Option<(String, String)>,
}

impl GaitSpaceBuilder {
    /// `q` in library units, if its kind is `p`'s (an angle for theta_max
    /// and delta, a plain number for Nc and Ns); else the fault is kept
    /// under `item` and 0 returned.
    fn internal(&mut self, item: &str, p: Param, q: Quantity) -> f64 {
        if q.is_angle() == p.is_angle() {
            return q.internal();
        }
        let reason = if p.is_angle() {
            "is an angle: give it as Deg(..) or Rad(..), not a plain number"
        } else {
            "is a plain number (a wave count), not an angle: give it without Deg or Rad"
        };
        self.fault
            .get_or_insert_with(|| (format!("{item}.{}", p.name()), reason.to_string()));
        0.0
    }

    /// Holds `p` at `value`: [`Deg`](crate::model::units::Deg) or [`Rad`](crate::model::units::Rad) for theta_max and delta, a
    /// plain number for Nc and Ns.
    pub fn fix(mut self, p: Param, value: impl Into<Quantity>) -> GaitSpaceBuilder {
        let v = self.internal("fix", p, value.into());
        self.space.free[p.index()] = false;
        self.space.value[p.index()] = v;
        self
    }

    /// Frees `p` over `range` (units as [`GaitSpaceBuilder::fix`]).
    pub fn free<Q: Into<Quantity>>(
        mut self,
        p: Param,
        range: std::ops::RangeInclusive<Q>,
    ) -> GaitSpaceBuilder {
        let (lo, hi) = range.into_inner();
        let i = p.index();
        self.space.free[i] = true;
        self.space.lo[i] = self.internal("free", p, lo.into());
        self.space.hi[i] = self.internal("free", p, hi.into());
        self
    }

    /// Ties delta to theta_max: delta = `ratio` * theta_max (delta is then
    /// neither free nor fixed).
    pub fn delta_ratio(mut self, ratio: f64) -> GaitSpaceBuilder {
        self.space.delta_ratio = Some(ratio);
        self.space.free[Param::Delta.index()] = false;
        self
    }

    /// Sets the phase offset (cycles).
    pub fn phase(mut self, cycles: f64) -> GaitSpaceBuilder {
        self.space.phase = cycles;
        self
    }

    /// The space, once every value had its input's kind of unit and
    /// [`GaitSpace::validate`] accepts it.
    pub fn build(self) -> Result<GaitSpace> {
        if let Some((item, reason)) = self.fault {
            return Err(Error::setting(item, reason));
        }
        self.space.validate()?;
        Ok(self.space)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::units::{Deg, Rad};

    #[test]
    fn delta_in_degrees_or_radians_gives_the_same_space() {
        let with = |delta: Quantity| {
            GaitSpace::builder()
                .fix(Param::Delta, delta)
                .build()
                .expect("a valid space")
        };
        let (deg, rad) = (with(Deg(0.5).into()), with(Rad(0.5f64.to_radians()).into()));
        assert_eq!(deg, rad);
        // Hand-checked: 0.5 deg = pi/360 rad, the rest the default space.
        assert!((deg.value[3] - std::f64::consts::PI / 360.0).abs() < 1e-18);
        assert_eq!(deg.free, [true, true, true, false]);
        assert_eq!((deg.lo[1], deg.hi[1]), (0.0, 2.5));
        assert_eq!(deg.hi[0], 10f64.to_radians());
        // The same space as the file form, degrees.
        let spec = SpaceSpec {
            fix: [("delta".to_string(), 0.5)].into(),
            ..SpaceSpec::default()
        };
        assert_eq!(spec.space().expect("valid"), deg);
    }

    #[test]
    fn a_value_of_the_wrong_kind_is_refused_at_build_naming_the_input() {
        let e = GaitSpace::builder()
            .fix(Param::ThetaMax, 1.0)
            .build()
            .expect_err("theta_max as a plain number");
        let text = e.to_string();
        assert!(
            text.contains("fix.theta_max") && text.contains("Deg"),
            "{text}"
        );
        let e = GaitSpace::builder()
            .free(Param::Nc, Deg(0.0)..=Deg(1.0))
            .build()
            .expect_err("nc as an angle");
        assert!(e.to_string().contains("free.nc"), "{e}");
        // The first fault is the one named.
        let e = GaitSpace::builder()
            .fix(Param::Delta, 0.5)
            .fix(Param::Ns, Rad(0.1))
            .build()
            .expect_err("two faults");
        assert!(e.to_string().contains("fix.delta"), "{e}");
    }
}
