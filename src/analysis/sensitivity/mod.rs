//! Sensitivity of the fin to its inter-radial joint pattern (IRJP).
//!
//! Russo et al. (2015, sections 4.3 and 5) show that the IRJP shapes fin
//! flexion and cross-brace strain. This module measures that influence.
//!
//! **Local, exact part.** A joint slide (`irjp`) changes the lengths L and
//! angles beta of the two segments meeting at the joint and the rest length
//! and area of the links there; the elevation angles theta_rs of eq. 3 do
//! not depend on the geometry. With the recorded segment vectors
//! w_i = P_i - P_i-1 = L_i (cos theta sin beta, cos theta cos beta, sin theta),
//!
//!   dw_i = dL_i w_i / L_i + dbeta_i (w_i.y, -w_i.x, 0),
//!
//! and a slide of joint j by dsigma along its path tangent t gives
//! dL_j = v_j.t/L_j, dbeta_j = (v_j.y t.x - v_j.x t.y)/L_j^2 for the rest
//! segment v_j, with the opposite sign for segment j+1. Joints s >= j move
//! by the sum of those dw; the strain eps = |D|/l0 - 1 of a link
//! (eq. 7) then has d eps = D.dD/(|D| l0) - |D| dl0/l0^2. Peak strains are
//! differentiated at their peak sample (Danskin), as `kinematics` does for
//! the gait inputs. These derivatives are exact (no step) wherever the
//! peak sample and the worst link of a region do not switch; at a joint
//! where the path bends they are one-sided ([`Side`](crate::geometry::irjp::Side)).
//!
//! Derivatives with respect to the pattern parameters (alpha, spacing f
//! about a pivot, `irjp::Pattern`) at the identity are these joint
//! derivatives times the exact joint rates of [`pattern_rates`](crate::geometry::irjp::pattern_rates) (chain
//! rule). The exceed-area fraction is piecewise smooth: its derivative holds
//! the set of links over their limits fixed, and the report states the
//! parameter interval over which that set stays fixed (to first order).
//!
//! **Local, by differences.** The largest feasible amplitude comes from an
//! injected [`AmplitudeOracle`]; its derivative is a central difference of
//! the oracle on the rebuilt skeleton (`fd_step_alpha`, `fd_step_spacing`).
//!
//! **Trailing edge at mid-span** ([`MidspanTrailingEdge`]): the margin
//! point of the trailing half (radials from the tip radial to radial R) at
//! x = span/2, its z interpolated linearly in rest x between the two margin
//! joints that bracket it.
//!
//! **Global.** [`FinModel`] turns a point of gait and IRJP factors into one
//! output for `sobol` (Sobol indices, Morris effects).

mod local;
pub mod sobol;

pub use local::{
    joint_map, local_sensitivity, AmplitudeDerivatives, Derivatives, EdgeDerivatives, EdgeMotion,
    ExceedDerivatives, JointGradient, LocalReport, LocalSettings, MapObjective,
    MidspanTrailingEdge, PeakDerivatives, SlideEntry, SlideJacobian,
};

use crate::analysis::amplitude::AmplitudeOracle;
use crate::analysis::sensitivity::sobol::Factor;
use crate::error::{Error, Result};
use crate::geometry::irjp::{apply_pattern, IrjpOptions, Pattern};
use crate::model::gait::Gait;
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::regions::{Limits, RegionSet, Verdict};
use crate::model::skeleton::Skeleton;
use crate::synth::skeleton::SynthParams;
use serde::Serialize;
use std::path::PathBuf;

/// The single output a [`FinModel`] returns.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum Output {
    /// Largest peak strain over the fin (fraction).
    #[default]
    #[serde(alias = "peak-strain")]
    #[value(alias = "peak_strain")]
    PeakStrain,
    /// Area fraction of the fin over its limit (needs regions).
    #[serde(alias = "exceed-area")]
    #[value(alias = "exceed_area")]
    ExceedArea,
    /// Peak-to-peak z at the mid-span trailing edge (mm).
    #[serde(alias = "edge-displacement")]
    #[value(alias = "edge_displacement")]
    EdgeDisplacement,
    /// Largest feasible amplitude (mm; needs regions and an oracle; IRJP
    /// factors only, since the oracle chooses the gait).
    Amplitude,
}

/// What the skeleton of a [`FinModel`] starts from.
#[derive(Debug, Clone, PartialEq)]
pub enum Base {
    /// A given skeleton and its file: `alpha` and `spacing` move its joints
    /// along their radials (`irjp::Pattern`; small changes only, the
    /// topology is kept).
    Skeleton(Box<Skeleton>, PathBuf),
    /// Generator inputs: `alpha` is added to `irjp_alpha_deg`, `spacing`
    /// multiplies `segment_length`, `irjp_gamma` replaces `irjp_gamma`; the
    /// skeleton is regenerated (joints and segments may appear or vanish).
    Synth(Box<SynthParams>),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Gait(usize),
    Alpha,
    Spacing,
    SynthGamma,
}

/// Factor names a [`FinModel`] knows, with their units.
pub const FACTOR_NAMES: &str = "gait: theta_max (deg), nc, ns, delta (deg), phase (cycles); \
IRJP: alpha (deg, rotation of the joint lines), spacing (factor on the joint-line spacing); \
generator (--preset) only: irjp_gamma";

/// The inputs of a [`FinModel`] besides its factors.
#[derive(Debug, Clone, PartialEq)]
pub struct FinSpec {
    /// The skeleton the factors change.
    pub base: Base,
    /// Every gait input that is not a factor.
    pub gait: Gait,
    /// The output.
    pub output: Output,
    /// Region file and level k (for the outputs that need limits).
    pub regions: Option<(RegionSet, f64)>,
    /// Samples per cycle.
    pub samples: usize,
    /// Pattern pivot (normalized); `None`: `irjp::default_pivot`.
    pub pivot: Option<[f64; 2]>,
}

/// Gait and IRJP factors mapped to one output of the fin model.
pub struct FinModel<'a> {
    spec: FinSpec,
    kinds: Vec<Kind>,
    irjp: IrjpOptions,
    oracle: Option<&'a dyn AmplitudeOracle>,
}

impl<'a> FinModel<'a> {
    /// A model of `spec.output` over `factors` (names in [`FACTOR_NAMES`]),
    /// every other input as in `spec`. Refuses unknown names, factors that
    /// do not fit the base, duplicates, and outputs that need regions or an
    /// oracle without them.
    pub fn new(
        spec: FinSpec,
        factors: &[Factor],
        oracle: Option<&'a dyn AmplitudeOracle>,
    ) -> Result<FinModel<'a>> {
        let synth = matches!(spec.base, Base::Synth(_));
        let mut kinds = Vec::new();
        for f in factors {
            let k = match f.name.as_str() {
                "theta_max" => Kind::Gait(0),
                "nc" => Kind::Gait(1),
                "ns" => Kind::Gait(2),
                "delta" => Kind::Gait(3),
                "phase" => Kind::Gait(4),
                "alpha" => Kind::Alpha,
                "spacing" => Kind::Spacing,
                "irjp_gamma" if synth => Kind::SynthGamma,
                other => {
                    return Err(Error::setting(
                        "range",
                        format!(
                            "`{other}` is not a factor {}: known factors are {FACTOR_NAMES}",
                            if synth {
                                "of a generated skeleton"
                            } else {
                                "of a skeleton file"
                            }
                        ),
                    ))
                }
            };
            if kinds.contains(&k) {
                return Err(Error::setting(
                    "range",
                    format!("`{}` is given twice", f.name),
                ));
            }
            kinds.push(k);
        }
        let needs_regions = matches!(spec.output, Output::ExceedArea | Output::Amplitude);
        if needs_regions && spec.regions.is_none() {
            return Err(Error::setting(
                "output",
                "this output needs a region file (--regions)",
            ));
        }
        if spec.output == Output::Amplitude {
            if oracle.is_none() {
                return Err(Error::setting(
                    "output",
                    "the amplitude output needs an amplitude oracle",
                ));
            }
            if kinds.iter().any(|k| matches!(k, Kind::Gait(_))) {
                return Err(Error::setting(
                    "range",
                    "the amplitude output chooses the gait itself: vary only IRJP factors",
                ));
            }
        }
        if spec.samples == 0 {
            return Err(Error::setting("steps", "at least one sample per cycle"));
        }
        crate::model::limits::check_count("steps", spec.samples, crate::model::limits::MAX_STEPS)?;
        Ok(FinModel {
            spec,
            kinds,
            irjp: IrjpOptions::default(),
            oracle,
        })
    }

    /// The skeleton and gait at factor values `x` (units of [`FACTOR_NAMES`]).
    pub fn inputs(&self, x: &[f64]) -> Result<(Skeleton, Gait)> {
        if x.len() != self.kinds.len() {
            return Err(Error::setting(
                "point",
                format!("{} values for {} factors", x.len(), self.kinds.len()),
            ));
        }
        let mut g = self.spec.gait.to_array();
        let mut pattern = Pattern {
            alpha: 0.0,
            spacing: 1.0,
            pivot: self.spec.pivot,
        };
        for (k, &v) in self.kinds.iter().zip(x) {
            match k {
                Kind::Gait(i) => {
                    g[*i] = if *i == 0 || *i == 3 {
                        v.to_radians()
                    } else {
                        v
                    }
                }
                Kind::Alpha => pattern.alpha = v.to_radians(),
                Kind::Spacing => pattern.spacing = v,
                _ => {}
            }
        }
        let gait = Gait::from_array(g);
        gait.validate()?;
        let skel = match &self.spec.base {
            Base::Synth(p0) => {
                let mut p = (**p0).clone();
                for (k, &v) in self.kinds.iter().zip(x) {
                    match k {
                        Kind::Alpha => p.irjp_alpha_deg += v,
                        Kind::Spacing => p.segment_length *= v,
                        Kind::SynthGamma => p.irjp_gamma = v,
                        _ => {}
                    }
                }
                crate::synth::skeleton::generate(&p)?
            }
            Base::Skeleton(s, src) => {
                if pattern.alpha == 0.0 && pattern.spacing == 1.0 {
                    (**s).clone()
                } else {
                    apply_pattern(s, &pattern, &self.irjp, src)?
                }
            }
        };
        Ok((skel, gait))
    }

    /// The output at factor values `x`.
    pub fn eval(&self, x: &[f64]) -> Result<f64> {
        let (skel, gait) = self.inputs(x)?;
        let limits = match &self.spec.regions {
            Some((set, level)) => Some(Limits::new(&skel, set, *level)?),
            None => None,
        };
        if let (Output::Amplitude, Some(oracle), Some(lim)) =
            (self.spec.output, self.oracle, &limits)
        {
            return oracle.max_amplitude(&skel, lim);
        }
        let mut ws = Workspace::uniform(&skel, self.spec.samples, EvalOptions::default())?;
        evaluate(&skel, &mut ws, &gait)?;
        match (self.spec.output, &self.spec.regions, &limits) {
            (Output::PeakStrain, _, _) => Ok(ws.max_peak_strain()),
            (Output::EdgeDisplacement, _, _) => {
                Ok(MidspanTrailingEdge::new(&skel)?.motion(&ws).peak_to_peak_mm)
            }
            (Output::ExceedArea, Some(_), Some(lim)) => {
                Ok(Verdict::new(&skel, &ws, lim).exceed_area_fraction)
            }
            _ => Err(Error::setting(
                "output",
                "this output needs a region file (--regions) and, for the amplitude, an oracle",
            )),
        }
    }
}
