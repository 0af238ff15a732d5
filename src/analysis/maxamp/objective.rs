//! What a `maxamp` search maximizes: the target's peak-to-peak amplitude
//! (the paper's question), or a swimming measure of the first-order
//! hydrodynamic estimate ([`crate::analysis::hydro`], issue 17 section 3):
//! mean thrust T, Froude efficiency eta = T*U/P, or thrust per unit input
//! power T/P. Every strain limit stays a constraint; only the objective
//! changes.
//!
//! The search sees an objective through [`Goal`]: its value and its exact
//! gradient with respect to the free gait unknowns (the amplitude's from
//! the model's derivatives at the active samples, Danskin; the hydro
//! measures' from the estimate's forward-mode gradients, with
//! d(T/P) = (dT*P - T*dP)/P^2). At fixed U and f, T/P = eta/U: the two
//! have the same maximizer and differ only in the unit reported.
//!
//! With theta_max free, the one-dimensional solve first finds the feasible
//! interval of theta_max ([`super::largest_theta`]); a hydro measure is then
//! maximized over that interval by a scan of `scan_step_deg` and a
//! golden-section refinement around the best scan point, every candidate
//! checked against the limits. Linear theory makes T grow with amplitude
//! squared and leaves eta and T/P nearly independent of theta_max, so for
//! those two the interval is nearly flat and theta_max is settled by the
//! higher-order terms the kinematics adds.

use super::{GaitSpace, MaxAmpSettings, Model, Param};
use crate::analysis::hydro::{
    estimate, FlowConditions, HydroEstimate, HydroSettings, HydroWorkspace,
};
use crate::error::{Error, Result};
use crate::model::gait::{Gait, N_PARAMS};
use crate::model::kinematics::{evaluate, Workspace};
use crate::solvers::bracket::{self, golden_max};
use serde::{Deserialize, Serialize};

/// The quantity a search maximizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Objective {
    /// Peak-to-peak amplitude at the target (mm).
    #[default]
    Amplitude,
    /// Mean thrust of the fin (N).
    Thrust,
    /// Froude efficiency T*U/P.
    Efficiency,
    /// Mean thrust per mean input power (N/W).
    ThrustPerPower,
}

impl Objective {
    /// All four, in the order `--help` lists them.
    pub const ALL: [Objective; 4] = [
        Objective::Amplitude,
        Objective::Thrust,
        Objective::Efficiency,
        Objective::ThrustPerPower,
    ];

    /// The name on the command line, in files and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Amplitude => "amplitude",
            Objective::Thrust => "thrust",
            Objective::Efficiency => "efficiency",
            Objective::ThrustPerPower => "thrust-per-power",
        }
    }

    /// Parses one of the four names.
    pub fn parse(s: &str) -> Result<Objective> {
        let s = s.trim();
        Objective::ALL
            .into_iter()
            .find(|o| o.name() == s)
            .ok_or_else(|| {
                Error::setting(
                    "objective",
                    format!("`{s}`: use amplitude, thrust, efficiency or thrust-per-power"),
                )
            })
    }

    /// The value's unit, as reports print it (`""` for a ratio).
    pub fn unit(self) -> &'static str {
        match self {
            Objective::Amplitude => "mm",
            Objective::Thrust => "N",
            Objective::Efficiency => "",
            Objective::ThrustPerPower => "N/W",
        }
    }

    /// What the value is, with its unit, for axis and colour-bar labels.
    pub fn label(self) -> &'static str {
        match self {
            Objective::Amplitude => "peak-to-peak amplitude (mm)",
            Objective::Thrust => "mean thrust (N)",
            Objective::Efficiency => "Froude efficiency",
            Objective::ThrustPerPower => "thrust per input power (N/W)",
        }
    }

    /// Whether the objective needs the flow (speed, frequency, density).
    pub(crate) fn is_hydro(self) -> bool {
        self != Objective::Amplitude
    }

    /// Whether it is the amplitude (the default, which files leave out).
    pub(crate) fn is_amplitude(&self) -> bool {
        *self == Objective::Amplitude
    }

    /// The value's key in CSV headers and JSON, with its unit:
    /// `amplitude_mm`, `thrust_n`, `efficiency`, `thrust_per_power_n_per_w`.
    pub fn key(self) -> &'static str {
        match self {
            Objective::Amplitude => "amplitude_mm",
            Objective::Thrust => "thrust_n",
            Objective::Efficiency => "efficiency",
            Objective::ThrustPerPower => "thrust_per_power_n_per_w",
        }
    }

    /// The objective's value in a hydro estimate; `None` where it is
    /// undefined (no positive thrust or no input power) or `self` is the amplitude.
    pub(crate) fn of_estimate(self, est: &HydroEstimate) -> Option<f64> {
        match self {
            Objective::Amplitude => None,
            Objective::Thrust => Some(est.thrust_n),
            Objective::Efficiency => est.efficiency,
            Objective::ThrustPerPower => (est.power_w > 0.0).then(|| est.thrust_n / est.power_w),
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl From<Objective> for String {
    fn from(o: Objective) -> String {
        o.name().to_string()
    }
}

impl TryFrom<String> for Objective {
    type Error = String;
    fn try_from(s: String) -> std::result::Result<Objective, String> {
        Objective::parse(&s).map_err(|e| e.to_string())
    }
}

/// The estimate's scratch and flow of a hydro objective, with its thrust
/// floor (N) and the thrust and its gradient at the last
/// [`Goal::value_gradient`].
struct Hydro {
    flow: FlowConditions,
    plain: HydroWorkspace,
    grad: HydroWorkspace,
    floor: Option<f64>,
    last_thrust: Option<(f64, [f64; N_PARAMS])>,
}

/// An objective bound to a model: the one interface the search uses.
pub struct Goal<'a> {
    objective: Objective,
    model: &'a Model<'a>,
    hydro: Option<Hydro>,
    scale: f64,
}

impl<'a> Goal<'a> {
    /// The amplitude at the model's target (the default).
    pub fn amplitude(model: &'a Model<'a>) -> Goal<'a> {
        Goal {
            objective: Objective::Amplitude,
            model,
            hydro: None,
            scale: model.skel.chord(),
        }
    }

    /// `objective` on `model`; a hydro objective needs `flow` and samples
    /// `steps` phases per cycle (the strips and harmonics are the estimate's
    /// defaults). Errors: a hydro objective without flow, or a bad flow.
    pub fn new(
        model: &'a Model<'a>,
        objective: Objective,
        flow: Option<FlowConditions>,
        steps: usize,
    ) -> Result<Goal<'a>> {
        if !objective.is_hydro() {
            return Ok(Goal::amplitude(model));
        }
        let flow = flow.ok_or_else(|| {
            Error::setting(
                "objective",
                format!("`{objective}` needs the flow: speed (m/s) and frequency (Hz)"),
            )
        })?;
        flow.validate()?;
        let settings = HydroSettings {
            steps,
            ..HydroSettings::default()
        };
        let plain = HydroWorkspace::new(model.skel, settings)?;
        let grad = HydroWorkspace::new(
            model.skel,
            HydroSettings {
                gradient: true,
                ..settings
            },
        )?;
        Ok(Goal {
            objective,
            model,
            hydro: Some(Hydro {
                flow,
                plain,
                grad,
                floor: None,
                last_thrust: None,
            }),
            scale: 1.0,
        })
    }

    /// The objective restricted to gaits whose mean thrust is at least
    /// `floor_n` (N): the epsilon-constraint of a Pareto front
    /// ([`super::pareto_front`]). Point checks ([`Goal::value`]) see no
    /// value below the floor, so the 1-D solve and the compass search keep
    /// to it; the SQP sees one more constraint, 1 - T/floor <= 0
    /// ([`Goal::floor_row`]). Refuses the amplitude and a floor that is not
    /// a positive number.
    pub fn with_thrust_floor(mut self, floor_n: f64) -> Result<Goal<'a>> {
        let Some(h) = &mut self.hydro else {
            return Err(Error::setting(
                "thrust floor",
                "needs a hydro objective, not the amplitude",
            ));
        };
        if !(floor_n.is_finite() && floor_n > 0.0) {
            return Err(Error::setting(
                "thrust floor",
                format!("{floor_n} N: must be a positive number"),
            ));
        }
        h.floor = Some(floor_n);
        Ok(self)
    }

    /// Whether a thrust floor is set.
    pub(crate) fn has_floor(&self) -> bool {
        self.hydro.as_ref().is_some_and(|h| h.floor.is_some())
    }

    /// The floor's constraint at the point of the last
    /// [`Goal::value_gradient`]: c = 1 - T/floor (<= 0 when met) and its
    /// gradient with respect to the free unknowns `free` of `space`.
    /// `None` without a floor or before a gradient.
    pub fn floor_row(&self, space: &GaitSpace, free: &[Param]) -> Option<(f64, Vec<f64>)> {
        let h = self.hydro.as_ref()?;
        let (floor, (t, g)) = (h.floor?, h.last_thrust?);
        let d = free.iter().map(|&p| -space.chain(p, &g) / floor).collect();
        Some((1.0 - t / floor, d))
    }

    /// The model the objective is bound to.
    pub fn model(&self) -> &'a Model<'a> {
        self.model
    }

    /// The objective.
    pub fn objective(&self) -> Objective {
        self.objective
    }

    /// The flow of a hydro objective.
    pub fn flow(&self) -> Option<FlowConditions> {
        self.hydro.as_ref().map(|h| h.flow)
    }

    /// The magnitude the search divides the value by (the chord for the
    /// amplitude, so that it sees amplitude/chord as it always has).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Sets the scale of a hydro objective from a typical value (its
    /// magnitude, when positive and finite); the amplitude keeps the chord.
    pub(super) fn set_scale(&mut self, typical: f64) {
        if self.hydro.is_some() && typical.is_finite() && typical.abs() > 0.0 {
            self.scale = typical.abs();
        }
    }

    /// The value at `gait`. `ws` holds the model's kinematics evaluated at
    /// `gait` (the amplitude reads it). `None` where the objective is
    /// undefined (no positive thrust or no input power), not finite, or the thrust is under the
    /// floor ([`Goal::with_thrust_floor`]).
    pub fn value(&mut self, ws: &Workspace, gait: &Gait) -> Result<Option<f64>> {
        let v = match &mut self.hydro {
            None => Some(self.model.amplitude(ws).0),
            Some(h) => {
                let est = estimate(self.model.skel, &mut h.plain, gait, &h.flow)?;
                let floor_met = h.floor.is_none_or(|f| est.thrust_n >= f);
                self.objective.of_estimate(&est).filter(|_| floor_met)
            }
        };
        Ok(v.filter(|v| v.is_finite()))
    }

    /// The value and its gradient with respect to the five gait inputs
    /// (theta_max rad, Nc, Ns, delta rad, phase cycles). `ws` holds the
    /// kinematics at `gait` with derivatives.
    pub fn value_gradient(
        &mut self,
        ws: &Workspace,
        gait: &Gait,
    ) -> Result<Option<(f64, [f64; N_PARAMS])>> {
        let Some(h) = &mut self.hydro else {
            let (amp, khi, klo) = self.model.amplitude(ws);
            return Ok(Some((amp, self.model.amplitude_gradient(ws, khi, klo))));
        };
        let est = estimate(self.model.skel, &mut h.grad, gait, &h.flow)?;
        let Some(g) = est.gradient else {
            return Err(Error::setting("objective", "the estimate gave no gradient"));
        };
        let (t, p) = (est.thrust_n, est.power_w);
        h.last_thrust = Some((t, g.thrust_n));
        let out = match self.objective {
            Objective::Amplitude | Objective::Thrust => Some((t, g.thrust_n)),
            Objective::Efficiency => est.efficiency.zip(g.efficiency),
            Objective::ThrustPerPower => (p > 0.0).then(|| {
                let d = std::array::from_fn(|i| (g.thrust_n[i] * p - t * g.power_w[i]) / (p * p));
                (t / p, d)
            }),
        };
        Ok(out.filter(|(v, d)| v.is_finite() && d.iter().all(|x| x.is_finite())))
    }

    /// The value at the point `x` of `space` (library units) and its
    /// gradient with respect to the free unknowns `free`, in that order
    /// (delta's share included when it is tied to theta_max). `ws` holds
    /// the kinematics at `space.gait(x)` with derivatives.
    pub fn free_gradient(
        &mut self,
        ws: &Workspace,
        space: &GaitSpace,
        free: &[Param],
        x: &[f64; 4],
    ) -> Result<Option<(f64, Vec<f64>)>> {
        let gait = space.gait(x);
        Ok(self
            .value_gradient(ws, &gait)?
            .map(|(v, g)| (v, free.iter().map(|&p| space.chain(p, &g)).collect())))
    }
}

/// The hydro estimate at a search's answer, as reports give it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HydroSummary {
    /// Swimming speed U (m/s).
    pub speed_m_s: f64,
    /// Fin-beat frequency f (Hz).
    pub frequency_hz: f64,
    /// Fluid density (kg/m^3).
    pub density_kg_m3: f64,
    /// Mean thrust of the fin (N).
    pub thrust_n: f64,
    /// Mean input power (W).
    pub power_w: f64,
    /// Froude efficiency; `null` without positive thrust or input power.
    pub efficiency: Option<f64>,
    /// Strouhal number f*A/U, A the tip's peak-to-peak height.
    pub strouhal: f64,
}

impl Goal<'_> {
    /// The hydro estimate at `gait` of a hydro objective; `None` for the
    /// amplitude.
    pub fn summary(&mut self, gait: &Gait) -> Result<Option<HydroSummary>> {
        let Some(h) = &mut self.hydro else {
            return Ok(None);
        };
        let est = estimate(self.model.skel, &mut h.plain, gait, &h.flow)?;
        Ok(Some(HydroSummary {
            speed_m_s: h.flow.speed,
            frequency_hz: h.flow.frequency,
            density_kg_m3: h.flow.density,
            thrust_n: est.thrust_n,
            power_w: est.power_w,
            efficiency: est.efficiency,
            strouhal: est.strouhal,
        }))
    }
}

/// One point of the interval search: theta_max, its objective value
/// (-inf where infeasible or undefined).
#[derive(Debug, Clone, Copy)]
struct Point {
    t: f64,
    v: f64,
}

impl bracket::Probe for Point {
    fn at(&self) -> f64 {
        self.t
    }
    fn value(&self) -> f64 {
        self.v
    }
}

/// The best feasible value of a hydro `goal` for theta_max in [lo, end]
/// (rad) at the other inputs of `x`, with the theta_max giving it and the
/// model evaluations used; `end` is the feasible end found by
/// [`super::largest_theta`]. The value is -inf when no point is feasible
/// and defined. `ws` is a plain workspace of the model's skeleton. This is
/// the step of [`super::maximize_goal`] with theta_max free that an
/// envelope cell of a hydro objective repeats.
pub fn best_on_interval(
    goal: &mut Goal,
    ws: &mut Workspace,
    space: &GaitSpace,
    x: &[f64; 4],
    (lo, end): (f64, f64),
    s: &MaxAmpSettings,
) -> Result<(f64, f64, usize)> {
    let model = goal.model;
    let mut evaluations = 0;
    let mut probe = |t: f64| -> Result<Option<Point>> {
        let mut xt = *x;
        xt[0] = t;
        let gait = space.gait(&xt);
        evaluations += 1;
        evaluate(model.skel, ws, &gait)?;
        let feasible = model.worst_link(ws).1 <= 1.0;
        let v = if feasible {
            goal.value(ws, &gait)?
        } else {
            None
        };
        Ok(Some(Point {
            t,
            v: v.unwrap_or(f64::NEG_INFINITY),
        }))
    };
    let step = s.scan_step_deg.to_radians();
    let count = ((end - lo) / step).ceil().max(0.0) as usize;
    let mut scan = Vec::with_capacity(count + 1);
    for i in 0..=count {
        let t = (lo + i as f64 * step).min(end);
        if let Some(p) = probe(t)? {
            scan.push(p);
        }
    }
    let ib = (0..scan.len())
        .max_by(|&i, &j| scan[i].v.total_cmp(&scan[j].v))
        .ok_or_else(|| Error::setting("theta_max bounds", "an empty interval"))?;
    let mut best = scan[ib];
    if best.v.is_finite() && scan.len() > 1 {
        let a = scan[ib.saturating_sub(1)].t;
        let b = scan[(ib + 1).min(scan.len() - 1)].t;
        let tol = s.theta_tol_deg.to_radians();
        if let Some(p) = golden_max(&mut probe, |p: &Point| p.v, a, b, tol)? {
            if p.v > best.v {
                best = p;
            }
        }
    }
    Ok((best.t, best.v, evaluations))
}
