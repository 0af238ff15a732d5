//! A first-order hydrodynamic estimate of a gait: thrust, input power,
//! Froude efficiency and Strouhal number by strip theory on the model's own
//! kinematics. Beyond the paper (Russo et al. 2015 end by asking for "a
//! fluid mechanics model"); `docs/hydro.md` states the choices and limits.
//!
//! Model. The fin is cut into span-wise strips ([`strips`]), chord-wise
//! sections at fixed rest x. At every sample the joint heights come from
//! `model::kinematics::evaluate` (eqs. 4-6). Per strip, a least-squares line
//! through the chord points gives heave h(t) at mid-chord and pitch
//! alpha(t) = -dz/dy (y runs downstream, so nose up is positive). Each
//! signal's harmonics m = 1..M (discrete Fourier transform over the uniform
//! samples of one cycle) drive Garrick's (1936) rigid-section theory with
//! Theodorsen's C(k) at that strip's own reduced frequency
//! k_m = m*omega*b/U ([`garrick`], [`theodorsen`]). Mean thrust and power
//! are quadratic in the amplitudes; harmonics do not mix in a mean, and the
//! steady part (the camber from delta) gives no mean thrust on a flat
//! section in inviscid flow, so it is left out. Strip thrust and power are
//! per-span values times the strip width; the fin's totals are their sums
//! (one fin, the right one).
//!
//! Assumptions: small amplitude, inviscid, attached flow, planar wake, no
//! 3-D effects (no tip loss, no span-wise flow), each strip a rigid flat
//! plate: the chord-wise wave beyond a straight line (the undulators')
//! is dropped, and [`StripEstimate::heave_pitch_share`] says how much of
//! each strip's motion the line keeps. Not Wu's (1961) waving plate.
//!
//! Derivatives with respect to (theta_max, Nc, Ns, delta, phase) are exact
//! (forward mode): dz_rs/dp = sum over s' <= s of L cos(theta) dtheta/dp
//! with the model's dtheta/dp (`model::kinematics` header), then linear
//! maps to the harmonics and the quadratic forms' derivative
//! Re(du^H (K + K^H) u). The Strouhal gradient is the tip height's at the
//! samples of its peak and trough (Danskin).
//!
//! Units: the model is in millimetres; everything here is converted to SI
//! (m, s, kg) once, where amplitudes enter the forms.

pub mod garrick;
pub mod strips;
pub mod theodorsen;

use crate::error::{Error, Result};
use crate::model::gait::{Gait, N_PARAMS};
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::limits;
use crate::model::skeleton::{tip_radial, Skeleton};
use garrick::{mean, mean_derivative, Section};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};
use strips::Strips;

/// Sea water density (kg/m^3), the default fluid.
pub(crate) const SEA_WATER_DENSITY: f64 = 1025.0;

/// Millimetres per metre.
const MM: f64 = 1e3;

/// The flow a gait swims in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlowConditions {
    /// Swimming speed U (m/s), > 0.
    pub speed: f64,
    /// Fin-beat frequency f (Hz), > 0.
    pub frequency: f64,
    /// Fluid density (kg/m^3), > 0.
    pub density: f64,
}

impl FlowConditions {
    /// Speed (m/s) and frequency (Hz) in sea water.
    pub fn sea_water(speed: f64, frequency: f64) -> FlowConditions {
        FlowConditions {
            speed,
            frequency,
            density: SEA_WATER_DENSITY,
        }
    }

    /// Refuses values outside their physical ranges
    /// ([`limits::FLOW_SPEED_M_S`], [`limits::FLOW_FREQUENCY_HZ`],
    /// [`limits::FLOW_DENSITY_KG_M3`]), NaN and infinities included.
    pub fn validate(&self) -> Result<()> {
        limits::check_range("speed", self.speed, limits::FLOW_SPEED_M_S, "m/s")?;
        limits::check_range("frequency", self.frequency, limits::FLOW_FREQUENCY_HZ, "Hz")?;
        limits::check_range(
            "density",
            self.density,
            limits::FLOW_DENSITY_KG_M3,
            "kg/m^3",
        )
    }
}

/// How the estimate samples the fin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HydroSettings {
    /// Span-wise strips.
    pub strips: usize,
    /// Uniform samples per cycle.
    pub steps: usize,
    /// Harmonics of the motion kept, 1..=M; 2*M < steps.
    pub harmonics: usize,
    /// Compute the exact gradient with respect to the gait inputs.
    pub gradient: bool,
}

impl Default for HydroSettings {
    fn default() -> Self {
        HydroSettings {
            strips: 20,
            steps: 100,
            harmonics: 3,
            gradient: false,
        }
    }
}

/// One strip's share of the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StripEstimate {
    /// Rest x of the section (mm).
    pub x_mm: f64,
    /// Chord (mm).
    pub chord_mm: f64,
    /// Width (mm).
    pub width_mm: f64,
    /// Reduced frequency of the fundamental, omega*b/U.
    pub reduced_frequency: f64,
    /// Heave amplitude of the fundamental at mid-chord (mm).
    pub heave_amplitude_mm: f64,
    /// Pitch amplitude of the fundamental (deg).
    pub pitch_amplitude_deg: f64,
    /// Share of the strip's oscillating motion (sum of squares over chord
    /// points and samples) that heave plus pitch reproduce, in [0, 1].
    pub heave_pitch_share: f64,
    /// Mean thrust (N).
    pub thrust_n: f64,
    /// Mean input power (W).
    pub power_w: f64,
}

/// Exact gradients with respect to (theta_max rad, Nc, Ns, delta rad,
/// phase cycles), in `model::gait::PARAM_NAMES` order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HydroGradient {
    /// d thrust (N per unit input).
    pub thrust_n: [f64; N_PARAMS],
    /// d power (W per unit input).
    pub power_w: [f64; N_PARAMS],
    /// d efficiency; `None` where the efficiency is.
    pub efficiency: Option<[f64; N_PARAMS]>,
    /// d Strouhal number.
    pub strouhal: [f64; N_PARAMS],
}

/// The estimate for one gait.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HydroEstimate {
    /// Mean thrust of the fin (N).
    pub thrust_n: f64,
    /// Mean input power (W).
    pub power_w: f64,
    /// Froude efficiency thrust*U/power; `None` when the mean thrust or
    /// the power is not positive (a drag-producing gait, or no motion).
    pub efficiency: Option<f64>,
    /// St = f*A/U, A the tip's peak-to-peak height.
    pub strouhal: f64,
    /// Reduced frequency of the fin, pi*f*c/U with c the fin's chord.
    pub reduced_frequency: f64,
    /// The tip's peak-to-peak height A (mm).
    pub tip_amplitude_mm: f64,
    /// Per strip, root to tip.
    pub strips: Vec<StripEstimate>,
    /// With [`HydroSettings::gradient`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gradient: Option<HydroGradient>,
}

impl HydroEstimate {
    /// The summary a person reads.
    pub fn human(&self) -> String {
        let eff = self.efficiency.map_or_else(
            || "undefined (no positive thrust or no input power)".into(),
            |e| format!("{e:.3}"),
        );
        let mut s = format!(
            "mean thrust {:.4e} N, mean input power {:.4e} W, Froude efficiency {eff}\n\
             Strouhal number {:.3} (tip peak-to-peak {:.1} mm), reduced frequency {:.3}\n\
             strip      x mm  chord mm      k   heave mm  pitch deg  kept   thrust N",
            self.thrust_n,
            self.power_w,
            self.strouhal,
            self.tip_amplitude_mm,
            self.reduced_frequency
        );
        for (i, st) in self.strips.iter().enumerate() {
            s += &format!(
                "\n{:5} {:9.1} {:9.1} {:6.3} {:10.3} {:10.3} {:5.2} {:10.3e}",
                i + 1,
                st.x_mm,
                st.chord_mm,
                st.reduced_frequency,
                st.heave_amplitude_mm,
                st.pitch_amplitude_deg,
                st.heave_pitch_share,
                st.thrust_n
            );
        }
        s
    }
}

/// Scratch of the estimate on one skeleton: the strips, the kinematics
/// workspace and the transform table. Built once; each thread owns one.
#[derive(Debug, Clone)]
pub struct HydroWorkspace {
    settings: HydroSettings,
    strips: Strips,
    kin: Workspace,
    /// e^{-2 pi i m k / n} for m = 1..=M (rows), k = 0..n.
    dft: Vec<Complex<f64>>,
    /// Per strip, per sample: heave (mm) and slope; with gradients, per
    /// input too.
    heave: Vec<f64>,
    slope: Vec<f64>,
    /// One strip's chord-point heights (mm), per point and sample.
    z: Vec<f64>,
    dheave: Vec<[f64; N_PARAMS]>,
    dslope: Vec<[f64; N_PARAMS]>,
    dtip: Vec<[f64; N_PARAMS]>,
    chain: Vec<[f64; N_PARAMS]>,
}

impl HydroWorkspace {
    /// Strips and scratch for `skel` under `settings`.
    pub fn new(skel: &Skeleton, settings: HydroSettings) -> Result<HydroWorkspace> {
        let (n, m) = (settings.steps, settings.harmonics);
        if m == 0 {
            return Err(Error::setting(
                "harmonics",
                "0: the estimate needs at least the first harmonic",
            ));
        }
        if m >= n.div_ceil(2) {
            return Err(Error::setting(
                "steps",
                format!(
                    "{n} steps per cycle resolve fewer than {m} harmonics: give at least {} steps, or fewer harmonics",
                    2 * m + 1
                ),
            ));
        }
        let strips = Strips::new(skel, settings.strips)?;
        let opts = EvalOptions {
            derivatives: false,
            record: true,
        };
        let kin = Workspace::uniform(skel, n, opts)?;
        let dft = (1..=settings.harmonics)
            .flat_map(|m| {
                (0..n).map(move |k| Complex::from_polar(1.0, -TAU * (m * k) as f64 / n as f64))
            })
            .collect();
        let cells = strips.strips.len() * n;
        let g = if settings.gradient { cells } else { 0 };
        let chain_len = if settings.gradient {
            skel.max_segments() + 1
        } else {
            0
        };
        Ok(HydroWorkspace {
            settings,
            strips,
            kin,
            dft,
            heave: vec![0.0; cells],
            slope: vec![0.0; cells],
            z: vec![0.0; skel.radials() * n],
            dheave: vec![[0.0; N_PARAMS]; g],
            dslope: vec![[0.0; N_PARAMS]; g],
            dtip: vec![[0.0; N_PARAMS]; if settings.gradient { n } else { 0 }],
            chain: vec![[0.0; N_PARAMS]; chain_len],
        })
    }

    /// The settings this workspace was built with.
    pub fn settings(&self) -> HydroSettings {
        self.settings
    }

    /// The strips.
    pub fn strips(&self) -> &Strips {
        &self.strips
    }

    /// The kinematics of the last estimate (every joint at every sample).
    pub fn kinematics(&self) -> &Workspace {
        &self.kin
    }

    /// Complex amplitude of harmonic m (1-based) of `x` (one value per
    /// sample): x(t) ~ sum over m of Re[X_m e^{i m omega t}].
    fn harmonic(&self, m: usize, x: impl Iterator<Item = f64>) -> Complex<f64> {
        let n = self.settings.steps;
        let row = &self.dft[(m - 1) * n..m * n];
        let s: Complex<f64> = x.zip(row).map(|(v, e)| e * v).sum();
        s * (2.0 / n as f64)
    }
}

/// Estimates thrust, power, efficiency and Strouhal number of `gait` on
/// `skel` swimming in `flow`.
///
/// Preconditions: `ws` was built from `skel`. Errors: a gait or flow out of
/// range.
///
/// ```
/// use raygait::analysis::hydro::{estimate, FlowConditions, HydroSettings, HydroWorkspace};
/// use raygait::prelude::*;
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
/// let mut ws = HydroWorkspace::new(&skel, HydroSettings::default())?;
/// // 0.5 m/s at 1 Hz in sea water, the cownose gait of Table 1.
/// let flow = FlowConditions::sea_water(0.5, 1.0);
/// let e = estimate(&skel, &mut ws, &Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.0), &flow)?;
/// assert!(e.thrust_n > 0.0 && e.power_w > e.thrust_n * flow.speed);
/// let eta = e.efficiency.expect("a moving fin has an efficiency");
/// assert!(eta > 0.0 && eta < 1.0);
/// // St = f A / U with A the tip's peak-to-peak excursion (m).
/// assert!((e.strouhal - flow.frequency * e.tip_amplitude_mm * 1e-3 / flow.speed).abs() < 1e-12);
/// // A fin that does not move makes no thrust.
/// let still = estimate(&skel, &mut ws, &Gait::from_degrees(0.0, 0.2, 0.2, 0.0, 0.0), &flow)?;
/// assert!(still.thrust_n.abs() < 1e-15);
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn estimate(
    skel: &Skeleton,
    ws: &mut HydroWorkspace,
    gait: &Gait,
    flow: &FlowConditions,
) -> Result<HydroEstimate> {
    gait.validate()?;
    flow.validate()?;
    evaluate(skel, &mut ws.kin, gait)?;
    let n = ws.settings.steps;
    let tip = tip_radial(skel);
    if ws.settings.gradient {
        chain_gradients(skel, ws, gait, tip);
    }
    let mut strips = Vec::with_capacity(ws.strips.strips.len());
    let mut total = [0.0; 2];
    let mut dtotal = [[0.0; N_PARAMS]; 2];
    let omega = TAU * flow.frequency;
    for i in 0..ws.strips.strips.len() {
        let share = heave_and_pitch(ws, i);
        let strip = &ws.strips.strips[i];
        let b = 0.5 * strip.chord / MM;
        let dx = ws.strips.width / MM;
        let cells = i * n..(i + 1) * n;
        let mut out = [0.0; 2];
        let mut fundamental = [Complex::new(0.0, 0.0); 2];
        for m in 1..=ws.settings.harmonics {
            let section = Section {
                semichord: b,
                speed: flow.speed,
                omega: omega * m as f64,
                density: flow.density,
                pivot: 0.0,
            };
            let forms = section.forms();
            // Theodorsen's heave is down and in metres; pitch is -slope.
            let u = [
                ws.harmonic(m, ws.heave[cells.clone()].iter().map(|h| -h / MM)),
                ws.harmonic(m, ws.slope[cells.clone()].iter().map(|s| -s)),
            ];
            if m == 1 {
                fundamental = u;
            }
            out[0] += dx * mean(&forms.thrust, &u);
            out[1] += dx * mean(&forms.power, &u);
            if ws.settings.gradient {
                for p in 0..N_PARAMS {
                    let du = [
                        ws.harmonic(m, ws.dheave[cells.clone()].iter().map(|d| -d[p] / MM)),
                        ws.harmonic(m, ws.dslope[cells.clone()].iter().map(|d| -d[p])),
                    ];
                    dtotal[0][p] += dx * mean_derivative(&forms.thrust, &u, &du);
                    dtotal[1][p] += dx * mean_derivative(&forms.power, &u, &du);
                }
            }
        }
        total[0] += out[0];
        total[1] += out[1];
        strips.push(StripEstimate {
            x_mm: strip.x,
            chord_mm: strip.chord,
            width_mm: ws.strips.width,
            reduced_frequency: omega * b / flow.speed,
            heave_amplitude_mm: fundamental[0].norm() * MM,
            pitch_amplitude_deg: fundamental[1].norm().to_degrees(),
            heave_pitch_share: share,
            thrust_n: out[0],
            power_w: out[1],
        });
    }
    let (k_hi, k_lo) = peak_and_trough((0..n).map(|k| ws.kin.margin_z(k, tip)));
    let amp = ws.kin.margin_z(k_hi, tip) - ws.kin.margin_z(k_lo, tip);
    let st_per_mm = flow.frequency / (MM * flow.speed);
    let [thrust, power] = total;
    // Froude efficiency is useful power over input power: a gait whose mean
    // thrust is not positive does no useful work, and has none.
    let efficiency = (power > 0.0 && thrust > 0.0).then(|| thrust * flow.speed / power);
    let gradient = ws.settings.gradient.then(|| {
        let [dt, dp] = dtotal;
        HydroGradient {
            thrust_n: dt,
            power_w: dp,
            efficiency: efficiency.map(|_| {
                std::array::from_fn(|p| {
                    flow.speed * (dt[p] * power - thrust * dp[p]) / (power * power)
                })
            }),
            strouhal: std::array::from_fn(|p| st_per_mm * (ws.dtip[k_hi][p] - ws.dtip[k_lo][p])),
        }
    });
    let e = HydroEstimate {
        thrust_n: thrust,
        power_w: power,
        efficiency,
        strouhal: st_per_mm * amp,
        reduced_frequency: PI * flow.frequency * skel.chord() / (MM * flow.speed),
        tip_amplitude_mm: amp,
        strips,
        gradient,
    };
    if !e.is_finite() {
        return Err(Error::setting(
            "flow",
            format!(
                "speed {} m/s, frequency {} Hz and density {} kg/m^3 give a non-finite thrust or power on this fin: choose a flow nearer the fin's own",
                flow.speed, flow.frequency, flow.density
            ),
        ));
    }
    Ok(e)
}

impl HydroEstimate {
    /// Whether every number of the estimate is finite.
    fn is_finite(&self) -> bool {
        let strips = self.strips.iter().flat_map(|s| {
            [
                s.reduced_frequency,
                s.heave_amplitude_mm,
                s.thrust_n,
                s.power_w,
            ]
        });
        let gradient = self.gradient.iter().flat_map(|g| {
            g.thrust_n
                .iter()
                .chain(&g.power_w)
                .chain(&g.strouhal)
                .chain(g.efficiency.iter().flatten())
                .copied()
        });
        [
            self.thrust_n,
            self.power_w,
            self.strouhal,
            self.reduced_frequency,
            self.tip_amplitude_mm,
        ]
        .into_iter()
        .chain(self.efficiency)
        .chain(strips)
        .chain(gradient)
        .all(f64::is_finite)
    }
}

/// Samples of the first maximum and the first minimum.
fn peak_and_trough(z: impl Iterator<Item = f64>) -> (usize, usize) {
    let (mut hi, mut lo) = ((0, f64::NEG_INFINITY), (0, f64::INFINITY));
    for (k, v) in z.enumerate() {
        if v > hi.1 {
            hi = (k, v);
        }
        if v < lo.1 {
            lo = (k, v);
        }
    }
    (hi.0, lo.0)
}

/// Height (mm) of a chord point at sample `k`, from the recorded joints.
fn point_z(kin: &Workspace, k: usize, c: &strips::Crossing) -> f64 {
    let a = kin.position(k, c.radial, c.joint - 1)[2];
    let b = kin.position(k, c.radial, c.joint)[2];
    a + c.t * (b - a)
}

/// Fills strip `i`'s heave and slope per sample; returns the share of the
/// oscillating motion they reproduce.
fn heave_and_pitch(ws: &mut HydroWorkspace, i: usize) -> f64 {
    let n = ws.settings.steps;
    let strip = &ws.strips.strips[i];
    let y_mid = strip.y_mid();
    let (heave, slope) = (
        &mut ws.heave[i * n..(i + 1) * n],
        &mut ws.slope[i * n..(i + 1) * n],
    );
    heave.fill(0.0);
    slope.fill(0.0);
    for (c, z) in strip.points.iter().zip(ws.z.chunks_exact_mut(n)) {
        for (k, zk) in z.iter_mut().enumerate() {
            *zk = point_z(&ws.kin, k, c);
            heave[k] += c.w_heave * *zk;
            slope[k] += c.w_slope * *zk;
        }
    }
    let (mut total, mut residual) = (0.0, 0.0);
    for (c, z) in strip.points.iter().zip(ws.z.chunks_exact(n)) {
        let e = |k: usize| z[k] - heave[k] - slope[k] * (c.y - y_mid);
        let z_mean = z.iter().sum::<f64>() / n as f64;
        let e_mean = (0..n).map(e).sum::<f64>() / n as f64;
        for (k, zk) in z.iter().enumerate() {
            total += (zk - z_mean).powi(2);
            residual += (e(k) - e_mean).powi(2);
        }
    }
    if total > 0.0 {
        (1.0 - residual / total).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// Exact d(heave), d(slope) of every strip and d(tip height) at every
/// sample, by the joint chains dz_rs/dp = sum_{s' <= s} L cos(theta) dtheta/dp.
fn chain_gradients(skel: &Skeleton, ws: &mut HydroWorkspace, gait: &Gait, tip: usize) {
    let n = ws.settings.steps;
    let (r_n, s_n) = (skel.radials() as f64, skel.max_segments() as f64);
    let phi = TAU * gait.nc / r_n;
    let psi = TAU * gait.ns / s_n;
    ws.dheave.iter_mut().for_each(|d| *d = [0.0; N_PARAMS]);
    ws.dslope.iter_mut().for_each(|d| *d = [0.0; N_PARAMS]);
    for r in 1..=skel.radials() {
        let segs = skel.segments(r);
        for k in 0..n {
            let w = TAU * (ws.kin.phases()[k] + gait.phase);
            ws.chain[0] = [0.0; N_PARAMS];
            for s in 1..=segs {
                let sf = s as f64;
                let (u, v) = (r as f64 * phi + sf * psi - w).sin_cos();
                let theta = sf * gait.theta_max * u + sf * gait.delta;
                let lc = skel.segment(r, s).0 * theta.cos();
                let tv = sf * gait.theta_max * v * TAU;
                let dtheta = [sf * u, tv * r as f64 / r_n, tv * sf / s_n, sf, -tv];
                let prev = ws.chain[s - 1];
                ws.chain[s] = std::array::from_fn(|p| prev[p] + lc * dtheta[p]);
            }
            if r == tip {
                ws.dtip[k] = ws.chain[segs];
            }
            for (i, strip) in ws.strips.strips.iter().enumerate() {
                for c in strip.points.iter().filter(|c| c.radial == r) {
                    let (a, b) = (ws.chain[c.joint - 1], ws.chain[c.joint]);
                    for p in 0..N_PARAMS {
                        let dz = a[p] + c.t * (b[p] - a[p]);
                        ws.dheave[i * n + k][p] += c.w_heave * dz;
                        ws.dslope[i * n + k][p] += c.w_slope * dz;
                    }
                }
            }
        }
    }
}
