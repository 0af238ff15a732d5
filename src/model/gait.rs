//! Gait inputs of the kinematic model (Russo et al. 2015, eqs. 1-3).
//!
//! theta_rs(t) = s * theta_max * sin(r*Phi + s*Psi - omega*t) + s * delta,
//! Phi = 2*pi*Nc/R, Psi = 2*pi*Ns/S. One cycle is omega*t in [0, 2*pi); the
//! phase offset `phase` is in cycles, so sample phase tau (cycles) puts
//! omega*t = 2*pi*(tau + phase).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Number of gait inputs that carry derivatives: theta_max, Nc, Ns, delta, phase.
pub const N_PARAMS: usize = 5;

/// Names of the gait inputs, in derivative order.
pub const PARAM_NAMES: [&str; N_PARAMS] = ["theta_max", "nc", "ns", "delta", "phase"];

/// One gait. Angles in radians, phase in cycles.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gait {
    /// Amplitude of oscillation theta_max (rad).
    pub theta_max: f64,
    /// Chord-wise travelling wave number Nc.
    pub nc: f64,
    /// Span-wise travelling wave number Ns.
    pub ns: f64,
    /// Asymmetric shift delta (rad).
    pub delta: f64,
    /// Phase offset (cycles).
    pub phase: f64,
}

impl Gait {
    /// A gait from angles in degrees (the form files and the CLI use).
    pub fn from_degrees(theta_max_deg: f64, nc: f64, ns: f64, delta_deg: f64, phase: f64) -> Self {
        Gait {
            theta_max: theta_max_deg.to_radians(),
            nc,
            ns,
            delta: delta_deg.to_radians(),
            phase,
        }
    }

    /// The inputs as an array in derivative order.
    pub fn to_array(&self) -> [f64; N_PARAMS] {
        [self.theta_max, self.nc, self.ns, self.delta, self.phase]
    }

    /// A gait from an array in derivative order.
    pub fn from_array(p: [f64; N_PARAMS]) -> Self {
        Gait {
            theta_max: p[0],
            nc: p[1],
            ns: p[2],
            delta: p[3],
            phase: p[4],
        }
    }

    /// Refuses inputs outside the model's domain: non-finite values, angles
    /// beyond 90 degrees, |Nc| or |Ns| above [`MAX_WAVE_NUMBER`], |phase|
    /// above [`MAX_PHASE_CYCLES`]. (Nc and Ns act through sin(r*Phi +
    /// s*Psi), so far larger values only alias smaller ones and lose
    /// precision; a phase beyond a million cycles keeps no digits of the
    /// cycle at all.)
    pub fn validate(&self) -> Result<()> {
        for (name, v) in PARAM_NAMES.iter().zip(self.to_array()) {
            if !v.is_finite() {
                return Err(Error::setting(*name, format!("{v} is not a finite number")));
            }
        }
        let right = std::f64::consts::FRAC_PI_2;
        for (name, v) in [("theta_max", self.theta_max), ("delta", self.delta)] {
            if v.abs() > right {
                return Err(Error::setting(
                    name,
                    format!(
                        "{} deg: per-joint angles beyond 90 degrees are outside the model",
                        shown_degrees(v)
                    ),
                ));
            }
        }
        for (name, v) in [("nc", self.nc), ("ns", self.ns)] {
            if v.abs() > MAX_WAVE_NUMBER {
                return Err(Error::setting(
                    name,
                    format!("{v:e} is outside the model's domain |{name}| <= {MAX_WAVE_NUMBER} (a wave number that large only aliases a smaller one)"),
                ));
            }
        }
        if self.phase.abs() > MAX_PHASE_CYCLES {
            return Err(Error::setting(
                "phase",
                format!("{:e} cycles is outside the model's domain |phase| <= {MAX_PHASE_CYCLES:e}: give the phase within one cycle", self.phase),
            ));
        }
        Ok(())
    }

    /// The margin curl (rad): how far the last segment of a radial of `s`
    /// segments turns out of the plane at most, s*(|theta_max| + |delta|).
    /// Beyond 90 degrees the fin folds over itself and the model's answer
    /// is not physical.
    pub fn margin_curl(&self, s: usize) -> f64 {
        s as f64 * (self.theta_max.abs() + self.delta.abs())
    }

    /// A warning when the gait curls the margin of a radial of `s` segments
    /// past 90 degrees (see [`Gait::margin_curl`]), else `None`.
    pub fn domain_warning(&self, s: usize) -> Option<String> {
        let curl = self.margin_curl(s).to_degrees();
        (curl > 90.0).then(|| {
            format!(
                "the margin curls {curl:.0} deg out of the plane (S = {s} segments x (theta_max + |delta|)); past 90 deg the fin folds over itself and the model's shapes and strains are not physical"
            )
        })
    }

    /// The gait in the units of reports, for messages.
    pub fn describe(&self) -> String {
        format!(
            "theta_max {} deg, nc {}, ns {}, delta {} deg, phase {}",
            self.theta_max.to_degrees(),
            self.nc,
            self.ns,
            self.delta.to_degrees(),
            self.phase
        )
    }
}

/// Angle `rad` in degrees for a message: to 1e-9 deg (the digits of the
/// round trip through radians dropped), in exponent form when huge.
fn shown_degrees(rad: f64) -> String {
    let deg = rad.to_degrees();
    if deg.abs() < 1e6 {
        format!("{}", (deg * 1e9).round() / 1e9)
    } else {
        format!("{deg:e}")
    }
}

/// Largest |Nc| and |Ns| the model accepts.
pub const MAX_WAVE_NUMBER: f64 = 1000.0;

/// Largest |phase| (cycles) the model accepts.
pub const MAX_PHASE_CYCLES: f64 = 1e6;

/// A gait in the units of files and reports (degrees), with named fields:
/// the form a user writes one in.
///
/// ```
/// use raygait::model::gait::{Gait, GaitDeg};
/// let gait: Gait = GaitDeg { theta_max_deg: 1.45, nc: 0.2, ns: 0.2, delta_deg: 0.5, ..Default::default() }.into();
/// assert!((gait.theta_max.to_degrees() - 1.45).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitDeg {
    /// theta_max (deg); also read as `theta_max`.
    #[serde(alias = "theta_max")]
    pub theta_max_deg: f64,
    /// Nc.
    pub nc: f64,
    /// Ns.
    pub ns: f64,
    /// delta (deg); also read as `delta`.
    #[serde(alias = "delta")]
    pub delta_deg: f64,
    /// Phase offset (cycles).
    #[serde(default)]
    pub phase: f64,
}

impl GaitDeg {
    /// Refuses a gait outside the model's domain ([`Gait::validate`]): the
    /// one check of a gait given in degrees, by a file, a table or flags.
    pub fn validate(&self) -> Result<()> {
        Gait::from(*self).validate()
    }
}

impl From<GaitDeg> for Gait {
    fn from(g: GaitDeg) -> Gait {
        Gait::from_degrees(g.theta_max_deg, g.nc, g.ns, g.delta_deg, g.phase)
    }
}

impl From<Gait> for GaitDeg {
    fn from(g: Gait) -> GaitDeg {
        GaitDeg {
            theta_max_deg: g.theta_max.to_degrees(),
            nc: g.nc,
            ns: g.ns,
            delta_deg: g.delta.to_degrees(),
            phase: g.phase,
        }
    }
}

/// Table 1 of the paper: the cownose ray's inputs.
pub const COWNOSE_TABLE1: GaitDeg = GaitDeg {
    theta_max_deg: 1.45,
    nc: 0.2,
    ns: 0.2,
    delta_deg: 0.5,
    phase: 0.0,
};

/// Table 1 of the paper: the Atlantic stingray's inputs.
pub const ATLANTIC_TABLE1: GaitDeg = GaitDeg {
    theta_max_deg: 2.2,
    nc: 1.2,
    ns: 0.0,
    delta_deg: 2.0,
    phase: 0.0,
};
