//! Residuals, Jacobian and strain constraints of the fit.
//!
//! Unknowns x = (theta_max [rad], Nc, Ns, delta [rad], phase [cycles],
//! T [s]). Sample i (frame time t_i, station c_i, displacement z_i) has
//! model phase tau_i = t_i / T and residual r_i = (z(c_i, tau_i; x) - z_i) / C,
//! C the chord. The gait derivatives are the model's exact ones
//! (`Stations::z_gradient`); since the model phase is 2*pi*(tau + phase),
//! dz/dT = dz/dphase * d(tau)/dT = dz/dphase * (-t / T^2).

use super::NX;
use crate::error::{Error, Result};
use crate::model::gait::Gait;
use crate::model::kinematics::{evaluate, EvalOptions, Stations, Workspace};
use crate::model::regions::Limits;
use crate::model::skeleton::Skeleton;
use crate::model::track::Track;
use nalgebra::Point3;
use std::path::Path;

/// The gait of unknowns `x`.
pub fn gait_of(x: &[f64; NX]) -> Gait {
    Gait {
        theta_max: x[0],
        nc: x[1],
        ns: x[2],
        delta: x[3],
        phase: x[4],
    }
}

/// The gait whose uniform samples give the strain check: `x`'s with phase
/// 0, so the check is the same for every phase offset.
pub(crate) fn strain_gait(x: &[f64; NX]) -> Gait {
    Gait {
        phase: 0.0,
        ..gait_of(x)
    }
}

/// A copy of `skel` that computes the same margin z for the radials the
/// stations read, at a fraction of the cost.
///
/// The margin z of radial r is the sum over its segments of
/// L_rs sin(theta_rs) (eq. 6), and theta_rs depends only on r, s, R, S and
/// the gait: no other radial enters. So the radials the stations
/// interpolate between are kept whole, as is the longest radial (it fixes
/// S), and every other radial keeps only its first segment (it still
/// fixes the numbering r and R). Their margin z is then bit-identical to
/// the full skeleton's; a test checks it. `stations` are chord fractions
/// in [0, 1], as for `Stations::new`.
pub fn margin_skeleton(skel: &Skeleton, stations: &[f64]) -> Result<Skeleton> {
    let r_n = skel.radials();
    let mut margin: Vec<(f64, usize)> = (1..=r_n)
        .map(|r| (skel.rest_joint(r, skel.segments(r)).y, r))
        .collect();
    margin.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut keep = vec![false; r_n + 1];
    for &c in stations {
        let y = skel.y_min() + c * skel.chord();
        // The same bracket as `Stations::new`: the first margin joint at or
        // beyond y and the one before it.
        let i = margin.partition_point(|m| m.0 < y).min(r_n - 1);
        keep[margin[i].1] = true;
        keep[margin[i.saturating_sub(1)].1] = true;
    }
    let longest = (1..=r_n)
        .max_by_key(|&r| (skel.segments(r), std::cmp::Reverse(r)))
        .unwrap_or(1);
    keep[longest] = true;
    let chains: Vec<Vec<Point3<f64>>> = (1..=r_n)
        .map(|r| {
            let joints = skel.radial_joints(r);
            if keep[r] {
                joints.to_vec()
            } else {
                joints[..2].to_vec()
            }
        })
        .collect();
    Skeleton::from_chains(&chains, Path::new("<margin skeleton>"))
}

/// The residual function of the fit: data, weights, and a workspace at
/// the track's sample phases. Unknowns `x` are (theta_max (rad), Nc, Ns,
/// delta (rad), phase (cycles), T (s)).
#[derive(Clone)]
pub struct TrackModel {
    pub(crate) margin: Skeleton,
    pub(crate) stations: Stations,
    pub(crate) chord: f64,
    pub(crate) times: Vec<f64>,
    pub(crate) frame: Vec<usize>,
    pub(crate) station: Vec<usize>,
    /// Data z / C.
    pub(crate) data: Vec<f64>,
    /// Sample weights (likelihood, or 1).
    pub(crate) weight: Vec<f64>,
    /// Scratch for the sample phases t/T of the current period.
    phases: Vec<f64>,
    ws: Option<(f64, Workspace)>,
}

impl TrackModel {
    /// The residuals of `track` on `skel`; sample weights are the
    /// likelihoods when `likelihood_weights`, else 1.
    pub fn new(skel: &Skeleton, track: &Track, likelihood_weights: bool) -> Result<Self> {
        let margin = margin_skeleton(skel, &track.stations)?;
        let stations = Stations::new(skel, &track.stations)?;
        let chord = skel.chord();
        Ok(TrackModel {
            margin,
            stations,
            chord,
            times: track.times.clone(),
            frame: track.samples.iter().map(|s| s.frame).collect(),
            station: track.samples.iter().map(|s| s.station).collect(),
            data: track.samples.iter().map(|s| s.z_mm / chord).collect(),
            weight: track
                .samples
                .iter()
                .map(|s| {
                    if likelihood_weights {
                        s.likelihood
                    } else {
                        1.0
                    }
                })
                .collect(),
            phases: Vec::with_capacity(track.times.len()),
            ws: None,
        })
    }

    /// Number of samples (residuals).
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// Whether there are no samples (never, for a validated track).
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Residuals `r` (length [`TrackModel::len`], units of the chord) and,
    /// when asked, the Jacobian `jac` (len x 6, row-major) at `x`, T > 0.
    /// Resamples the workspace ([`Workspace::set_phases`]) when T changed.
    pub fn eval(&mut self, x: &[f64; NX], r: &mut [f64], jac: Option<&mut [f64]>) -> Result<()> {
        let period = x[5];
        if self.ws.as_ref().is_none_or(|(p, _)| *p != period) {
            self.phases.clear();
            self.phases.extend(self.times.iter().map(|t| t / period));
            match &mut self.ws {
                Some((p, ws)) => {
                    ws.set_phases(&self.phases)?;
                    *p = period;
                }
                None => {
                    let opts = EvalOptions {
                        derivatives: true,
                        record: false,
                    };
                    let ws = Workspace::with_phases(&self.margin, &self.phases, opts)?;
                    self.ws = Some((period, ws));
                }
            }
        }
        let (_, ws) = self
            .ws
            .as_mut()
            .ok_or_else(|| Error::setting("workspace", "no workspace for the track"))?;
        evaluate(&self.margin, ws, &gait_of(x))?;
        let inv_c = 1.0 / self.chord;
        for (i, ri) in r.iter_mut().enumerate().take(self.data.len()) {
            let (k, s) = (self.frame[i], self.station[i]);
            *ri = self.stations.z(ws, k, s) * inv_c - self.data[i];
        }
        if let Some(jac) = jac {
            let t_over = -1.0 / (period * period);
            for i in 0..self.data.len() {
                let (k, s) = (self.frame[i], self.station[i]);
                let g = self.stations.z_gradient(ws, k, s);
                let row = &mut jac[i * NX..(i + 1) * NX];
                for p in 0..5 {
                    row[p] = g[p] * inv_c;
                }
                row[5] = g[4] * inv_c * self.times[k] * t_over;
            }
        }
        Ok(())
    }

    /// Model z / C at every station and sample phase t/T in `phases` (the
    /// gait's phase offset, from `x`, is added), station-major, on a fresh
    /// workspace.
    pub(crate) fn curve(&self, x: &[f64; NX], phases: &[f64]) -> Result<Vec<Vec<f64>>> {
        let mut ws = Workspace::with_phases(&self.margin, phases, EvalOptions::default())?;
        evaluate(&self.margin, &mut ws, &gait_of(x))?;
        Ok((0..self.stations.fractions().len())
            .map(|i| {
                (0..phases.len())
                    .map(|k| self.stations.z(&ws, k, i) / self.chord)
                    .collect()
            })
            .collect())
    }
}

/// The strain side: every link's peak strain over a uniform cycle and its
/// gradient, against its limit.
pub(crate) struct StrainModel<'a> {
    pub(crate) skel: &'a Skeleton,
    pub(crate) limits: &'a Limits,
    pub(crate) ws: Workspace,
    /// One-sample workspaces at uniform sample j, built when first needed.
    single: Vec<Option<Workspace>>,
}

/// Links within this fraction of their limit also get constraints at the
/// samples beside their peak sample.
const NEAR: f64 = 0.02;

/// At most this many neighbouring samples are evaluated per point.
const MAX_NEIGHBOURS: usize = 8;

impl<'a> StrainModel<'a> {
    pub(crate) fn new(skel: &'a Skeleton, limits: &'a Limits, samples: usize) -> Result<Self> {
        let opts = EvalOptions {
            derivatives: true,
            record: false,
        };
        Ok(StrainModel {
            skel,
            limits,
            ws: Workspace::uniform(skel, samples, opts)?,
            single: vec![None; samples],
        })
    }

    pub(crate) fn links(&self) -> usize {
        self.limits.link.len()
    }

    /// Peak strains into `eps` and their gradients into `grad` (links x NX).
    ///
    /// The peak over a whole cycle depends on neither the phase offset nor
    /// the period, so the cycle is sampled from its origin (the gait with
    /// phase 0, see `strain_gait`) and those two gradient entries are
    /// zero: a sampled peak that moved with the phase would let the solver
    /// dodge a peak between samples.
    pub(crate) fn eval(&mut self, x: &[f64; NX], eps: &mut [f64], grad: &mut [f64]) -> Result<()> {
        evaluate(self.skel, &mut self.ws, &strain_gait(x))?;
        for l in 0..self.links() {
            eps[l] = self.ws.peak_strain(l);
            let g = self.ws.peak_strain_gradient(l);
            let row = &mut grad[l * NX..(l + 1) * NX];
            row[..4].copy_from_slice(&g[..4]);
            row[4] = 0.0;
            row[5] = 0.0;
        }
        Ok(())
    }

    /// The strain and gradient of each link within [`NEAR`] of its limit
    /// (by `eps`, the peaks at `x`) at the two uniform samples beside its
    /// peak sample, into `out` as (link, strain, gradient).
    ///
    /// The sampled peak is the largest of smooth per-sample strains; near
    /// a limit its sample can move to a neighbour within one step, and a
    /// constraint linearized at the old sample alone would then mislead
    /// the step. The neighbours' own linearizations close that gap.
    pub(crate) fn neighbours(
        &mut self,
        x: &[f64; NX],
        eps: &[f64],
        out: &mut Vec<(usize, f64, [f64; NX])>,
    ) -> Result<()> {
        out.clear();
        let n = self.single.len();
        let mut near: Vec<(f64, usize)> = (0..self.links())
            .map(|l| (eps[l] / self.limits.link[l], l))
            .filter(|&(share, _)| share >= 1.0 - NEAR)
            .collect();
        near.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut samples: Vec<usize> = Vec::new();
        let mut wanted: Vec<(usize, usize)> = Vec::new();
        for &(_, l) in &near {
            let k = self.ws.peak_sample(l);
            for j in [(k + n - 1) % n, (k + 1) % n] {
                if !samples.contains(&j) {
                    if samples.len() == MAX_NEIGHBOURS {
                        continue;
                    }
                    samples.push(j);
                }
                wanted.push((l, j));
            }
        }
        let gait = strain_gait(x);
        for &j in &samples {
            if self.single[j].is_none() {
                let opts = EvalOptions {
                    derivatives: true,
                    record: false,
                };
                let phase = [j as f64 / n as f64];
                self.single[j] = Some(Workspace::with_phases(self.skel, &phase, opts)?);
            }
            let Some(ws) = self.single[j].as_mut() else {
                continue;
            };
            evaluate(self.skel, ws, &gait)?;
            for &(l, _) in wanted.iter().filter(|w| w.1 == j) {
                let g = ws.peak_strain_gradient(l);
                out.push((l, ws.peak_strain(l), [g[0], g[1], g[2], g[3], 0.0, 0.0]));
            }
        }
        Ok(())
    }
}
