//! Forward kinematics, cross-brace strain and their exact derivatives.
//!
//! Model (Russo et al. 2015, eqs. 1-7; `MODEL.md`): for every sample phase
//! tau (cycles) and segment s of radial r,
//!
//!   theta_rs = s*theta_max*sin(a_rs - w) + s*delta,  a_rs = r*Phi + s*Psi,
//!   w = 2*pi*(tau + phase),
//!   P_rs = P_r,s-1 + L_rs*(cos(theta) sin(beta), cos(theta) cos(beta), sin(theta)),
//!   eps = |P_rs - P_r+1,s| / |U_rs(0) - U_r+1,s(0)| - 1.
//!
//! Derivatives are forward-mode and exact: with u = sin(a - w), v = cos(a - w),
//!
//!   dtheta/dtheta_max = s*u,   dtheta/dNc = s*theta_max*v*2*pi*r/R,
//!   dtheta/dNs = s*theta_max*v*2*pi*s/S,   dtheta/ddelta = s,
//!   dtheta/dphase = -2*pi*s*theta_max*v,
//!
//! chained through dP_rs/dtheta_rs' for s' <= s, and
//! deps = (d . dd) / (|d| * |U(0) difference|) for d = P_r+1,s - P_rs.
//!
//! Layout: the skeleton is laid on a segment-major grid, cell (s, r) at
//! index (s-1)*R + (r-1), padded with zero-length segments past each
//! radial's margin, so the inner loops run over radials without branches and
//! vectorize. A padded cell moves nothing, so after the last row every
//! radial's running position is its margin joint.

use crate::error::{Error, Result};
use crate::fastmath::sin_cos;
use crate::gait::{Gait, N_PARAMS};
use crate::skeleton::Skeleton;
use std::f64::consts::TAU;

/// What an evaluation computes besides positions' margin z and peak strains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EvalOptions {
    /// Derivatives of margin z and of each link's peak strain with respect
    /// to (theta_max, Nc, Ns, delta, phase).
    pub derivatives: bool,
    /// Keep every joint position and every link strain at every sample.
    pub record: bool,
}

/// Scratch and results of one gait evaluation on one skeleton.
///
/// Built once per (skeleton, sampling, options); [`evaluate`] then
/// allocates nothing. Each thread of a sweep owns its workspace.
#[derive(Debug, Clone)]
pub struct Workspace {
    radials: usize,
    rows: usize,
    opts: EvalOptions,
    phases: Vec<f64>,
    len: Vec<f64>,
    sinb: Vec<f64>,
    cosb: Vec<f64>,
    inv_rest: Vec<f64>,
    inv_rest2: Vec<f64>,
    x0: Vec<f64>,
    y0: Vec<f64>,
    kr: Vec<f64>,
    link_cell: Vec<usize>,
    sa: Vec<f64>,
    ca: Vec<f64>,
    sw: Vec<f64>,
    cw: Vec<f64>,
    cx: Vec<f64>,
    cy: Vec<f64>,
    cz: Vec<f64>,
    dpc: Vec<f64>,
    qbuf: Vec<f64>,
    margin_z: Vec<f64>,
    peak: Vec<f64>,
    peak_at: Vec<f64>,
    dmargin: Vec<f64>,
    dpeak: Vec<f64>,
    rec_pos: Vec<[f64; 3]>,
    rec_strain: Vec<f64>,
}

impl Workspace {
    /// A workspace sampling `n` phases k/n, k = 0..n, of one cycle.
    pub fn uniform(skel: &Skeleton, n: usize, opts: EvalOptions) -> Result<Workspace> {
        if n == 0 {
            return Err(Error::setting("steps", "at least one sample per cycle"));
        }
        let phases: Vec<f64> = (0..n).map(|k| k as f64 / n as f64).collect();
        Workspace::with_phases(skel, &phases, opts)
    }

    /// A workspace sampling the given phases (cycles, any finite values).
    pub fn with_phases(skel: &Skeleton, phases: &[f64], opts: EvalOptions) -> Result<Workspace> {
        if phases.is_empty() || phases.iter().any(|p| !p.is_finite()) {
            return Err(Error::setting(
                "phases",
                "need at least one sample and every phase finite",
            ));
        }
        let (r_n, s_n) = (skel.radials(), skel.max_segments());
        let cells = r_n * s_n;
        let mut len = vec![0.0; cells];
        let mut sinb = vec![0.0; cells];
        let mut cosb = vec![0.0; cells];
        let mut inv_rest = vec![0.0; cells];
        for r in 1..=r_n {
            for s in 1..=skel.segments(r) {
                let (l, b) = skel.segment(r, s);
                let i = (s - 1) * r_n + (r - 1);
                len[i] = l;
                sinb[i] = b.sin();
                cosb[i] = b.cos();
            }
        }
        let link_cell: Vec<usize> = skel
            .links()
            .iter()
            .map(|l| (l.joint - 1) * r_n + (l.radial - 1))
            .collect();
        for (l, &i) in skel.links().iter().zip(&link_cell) {
            inv_rest[i] = 1.0 / l.rest_length;
        }
        let inv_rest2 = inv_rest.iter().map(|v| v * v).collect();
        let n = phases.len();
        let x0 = (1..=r_n).map(|r| skel.rest_joint(r, 0).x).collect();
        let y0 = (1..=r_n).map(|r| skel.rest_joint(r, 0).y).collect();
        let kr = (1..=r_n).map(|r| TAU * r as f64 / r_n as f64).collect();
        let d = opts.derivatives;
        let rec = opts.record;
        Ok(Workspace {
            radials: r_n,
            rows: s_n,
            opts,
            phases: phases.to_vec(),
            len,
            sinb,
            cosb,
            inv_rest,
            inv_rest2,
            x0,
            y0,
            kr,
            link_cell,
            sa: vec![0.0; cells],
            ca: vec![0.0; cells],
            sw: vec![0.0; n],
            cw: vec![0.0; n],
            cx: vec![0.0; r_n * BLOCK],
            cy: vec![0.0; r_n * BLOCK],
            cz: vec![0.0; r_n * BLOCK],
            dpc: vec![0.0; if d { r_n * 3 * N_PARAMS * BLOCK } else { 0 }],
            qbuf: vec![0.0; BLOCK],
            margin_z: vec![0.0; n * r_n],
            peak: vec![0.0; cells],
            peak_at: vec![0.0; cells],
            dmargin: vec![0.0; if d { n * r_n * N_PARAMS } else { 0 }],
            dpeak: vec![0.0; if d { cells * N_PARAMS } else { 0 }],
            rec_pos: vec![[0.0; 3]; if rec { n * (s_n + 1) * r_n } else { 0 }],
            rec_strain: vec![0.0; if rec { n * cells } else { 0 }],
        })
    }

    /// Number of samples per evaluation.
    pub fn samples(&self) -> usize {
        self.phases.len()
    }

    /// Sample phases (cycles).
    pub fn phases(&self) -> &[f64] {
        &self.phases
    }

    /// The options this workspace was built with.
    pub fn options(&self) -> EvalOptions {
        self.opts
    }

    /// Margin z (mm) of radial `r` (1-based) at sample `k`.
    pub fn margin_z(&self, k: usize, r: usize) -> f64 {
        self.margin_z[k * self.radials + r - 1]
    }

    /// d(margin z)/d(theta_max, Nc, Ns, delta, phase) of radial `r` at
    /// sample `k` (mm per rad, per wave, per cycle). Needs `derivatives`.
    pub fn margin_z_gradient(&self, k: usize, r: usize) -> [f64; N_PARAMS] {
        let i = (k * self.radials + r - 1) * N_PARAMS;
        let mut g = [0.0; N_PARAMS];
        g.copy_from_slice(&self.dmargin[i..i + N_PARAMS]);
        g
    }

    /// Peak (largest over samples) strain of link `l` (index into
    /// `Skeleton::links`), as a fraction; positive is tension.
    pub fn peak_strain(&self, l: usize) -> f64 {
        self.peak[self.link_cell[l]]
    }

    /// Sample at which link `l` reaches its peak strain.
    pub fn peak_sample(&self, l: usize) -> usize {
        self.peak_at[self.link_cell[l]] as usize
    }

    /// Gradient of link `l`'s peak strain: the strain gradient at its peak
    /// sample (Danskin). Needs `derivatives`.
    pub fn peak_strain_gradient(&self, l: usize) -> [f64; N_PARAMS] {
        let i = self.link_cell[l] * N_PARAMS;
        let mut g = [0.0; N_PARAMS];
        g.copy_from_slice(&self.dpeak[i..i + N_PARAMS]);
        g
    }

    /// Largest peak strain over all links.
    pub fn max_peak_strain(&self) -> f64 {
        self.link_cell
            .iter()
            .map(|&i| self.peak[i])
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Position (mm) of joint `j` of radial `r` (1-based) at sample `k`.
    /// Needs `record`; joint `j` must be at most n_r.
    pub fn position(&self, k: usize, r: usize, j: usize) -> [f64; 3] {
        self.rec_pos[(k * (self.rows + 1) + j) * self.radials + r - 1]
    }

    /// Strain of link `l` at sample `k`. Needs `record`.
    pub fn strain(&self, k: usize, l: usize) -> f64 {
        self.rec_strain[k * self.rows * self.radials + self.link_cell[l]]
    }
}

/// Evaluates `gait` on `skel` at every sample of `ws`: margin z, every
/// link's peak strain, and what `ws`'s options ask for.
///
/// Preconditions: `ws` was built from `skel`; the gait is finite with
/// |theta_max|, |delta| <= 90 degrees. Allocates nothing.
pub fn evaluate(skel: &Skeleton, ws: &mut Workspace, gait: &Gait) -> Result<()> {
    if ws.radials != skel.radials()
        || ws.rows != skel.max_segments()
        || ws.link_cell.len() != skel.links().len()
    {
        return Err(Error::setting(
            "workspace",
            "was built for another skeleton",
        ));
    }
    gait.validate()?;
    let (r_n, s_n) = (ws.radials, ws.rows);
    let phi = TAU * gait.nc / r_n as f64;
    let psi = TAU * gait.ns / s_n as f64;
    for s0 in 0..s_n {
        for r0 in 0..r_n {
            let a = (r0 + 1) as f64 * phi + (s0 + 1) as f64 * psi;
            let (sa, ca) = sin_cos(a);
            ws.sa[s0 * r_n + r0] = sa;
            ws.ca[s0 * r_n + r0] = ca;
        }
    }
    for &i in &ws.link_cell {
        ws.peak[i] = f64::NEG_INFINITY;
    }
    run(ws, gait);
    for &i in &ws.link_cell {
        ws.peak[i] = ws.peak[i].sqrt() - 1.0;
    }
    Ok(())
}

fn run(ws: &mut Workspace, gait: &Gait) {
    #[cfg(target_arch = "x86_64")]
    {
        let fma = std::arch::is_x86_feature_detected!("fma");
        if fma
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
        {
            // SAFETY: the CPU supports AVX-512F/DQ and FMA, checked just above.
            unsafe { run_avx512(ws, gait) };
            return;
        }
        if fma && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            unsafe { run_avx2(ws, gait) };
            return;
        }
    }
    run_samples(ws, gait);
}

// The same code compiled with wider vectors and hardware FMA. `sin_cos`
// uses `mul_add`, which is exactly rounded on every path, so all paths give
// bit-identical results; only the speed differs.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2(ws: &mut Workspace, gait: &Gait) {
    run_samples(ws, gait);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,fma")]
unsafe fn run_avx512(ws: &mut Workspace, gait: &Gait) {
    run_samples(ws, gait);
}

/// Samples processed together: the running positions (and derivatives) of
/// every radial for one block stay in L1 cache, and the inner loops run over
/// samples, which are independent, so they vectorize without padding.
const BLOCK: usize = 64;

#[inline(always)]
fn run_samples(ws: &mut Workspace, gait: &Gait) {
    let n = ws.radials;
    let s_n = ws.rows;
    let m = ws.phases.len();
    let deriv = ws.opts.derivatives;
    let record = ws.opts.record;
    let th = gait.theta_max;
    for k in 0..m {
        let (sw, cw) = sin_cos(TAU * (ws.phases[k] + gait.phase));
        ws.sw[k] = sw;
        ws.cw[k] = cw;
    }
    const DP: usize = 3 * N_PARAMS * BLOCK;
    for c0 in (0..m).step_by(BLOCK) {
        let c = BLOCK.min(m - c0);
        let mut sw = [0.0; BLOCK];
        let mut cw = [0.0; BLOCK];
        sw[..c].copy_from_slice(&ws.sw[c0..c0 + c]);
        cw[..c].copy_from_slice(&ws.cw[c0..c0 + c]);
        for r in 0..n {
            ws.cx[r * BLOCK..(r + 1) * BLOCK].fill(ws.x0[r]);
            ws.cy[r * BLOCK..(r + 1) * BLOCK].fill(ws.y0[r]);
        }
        ws.cz.fill(0.0);
        ws.dpc.fill(0.0);
        if record {
            for kk in 0..c {
                let base = (c0 + kk) * (s_n + 1) * n;
                for r in 0..n {
                    ws.rec_pos[base + r] = [ws.x0[r], ws.y0[r], 0.0];
                }
            }
        }
        for s0 in 0..s_n {
            let s1 = (s0 + 1) as f64;
            let (amp, shift) = (s1 * th, s1 * gait.delta);
            let ks = TAU * s1 / s_n as f64;
            for r in 0..n {
                let i = s0 * n + r;
                let len = ws.len[i];
                if len > 0.0 {
                    let (sa, ca) = (ws.sa[i], ws.ca[i]);
                    let (lsb, lcb) = (len * ws.sinb[i], len * ws.cosb[i]);
                    let x = &mut ws.cx[r * BLOCK..r * BLOCK + c];
                    let y = &mut ws.cy[r * BLOCK..r * BLOCK + c];
                    let z = &mut ws.cz[r * BLOCK..r * BLOCK + c];
                    for kk in 0..c {
                        let u = sa * cw[kk] - ca * sw[kk];
                        let (st, ct) = sin_cos(amp * u + shift);
                        x[kk] += lsb * ct;
                        y[kk] += lcb * ct;
                        z[kk] += len * st;
                    }
                    if deriv {
                        let kr = ws.kr[r];
                        let d = &mut ws.dpc[r * DP..(r + 1) * DP];
                        for kk in 0..c {
                            let u = sa * cw[kk] - ca * sw[kk];
                            let v = ca * cw[kk] + sa * sw[kk];
                            let (st, ct) = sin_cos(amp * u + shift);
                            let av = amp * v;
                            let dth = [s1 * u, av * kr, av * ks, s1, -TAU * av];
                            let (gx, gy, gz) = (-lsb * st, -lcb * st, len * ct);
                            for (p, &dt) in dth.iter().enumerate() {
                                d[p * BLOCK + kk] += gx * dt;
                                d[(N_PARAMS + p) * BLOCK + kk] += gy * dt;
                                d[(2 * N_PARAMS + p) * BLOCK + kk] += gz * dt;
                            }
                        }
                    }
                }
                if r > 0 && ws.inv_rest2[i - 1] > 0.0 {
                    link_block(ws, i - 1, r - 1, c0, c);
                }
                if record {
                    for kk in 0..c {
                        let j = r * BLOCK + kk;
                        ws.rec_pos[((c0 + kk) * (s_n + 1) + s0 + 1) * n + r] =
                            [ws.cx[j], ws.cy[j], ws.cz[j]];
                    }
                }
            }
        }
        // Padded cells move nothing, so the running z is the margin joint's.
        for r in 0..n {
            for kk in 0..c {
                ws.margin_z[(c0 + kk) * n + r] = ws.cz[r * BLOCK + kk];
                if deriv {
                    for p in 0..N_PARAMS {
                        ws.dmargin[((c0 + kk) * n + r) * N_PARAMS + p] =
                            ws.dpc[r * DP + (2 * N_PARAMS + p) * BLOCK + kk];
                    }
                }
            }
        }
    }
}

/// Strain of the link in cell `i` (radial `ra` to `ra + 1`, 0-based) over
/// one block of samples: peak of the squared stretch, its sample, and (when
/// asked) the strain gradient there.
#[inline(always)]
fn link_block(ws: &mut Workspace, i: usize, ra: usize, c0: usize, c: usize) {
    let inv2 = ws.inv_rest2[i];
    let (a, b) = (ra * BLOCK, (ra + 1) * BLOCK);
    let (xa, xb) = (&ws.cx[a..a + c], &ws.cx[b..b + c]);
    let (ya, yb) = (&ws.cy[a..a + c], &ws.cy[b..b + c]);
    let (za, zb) = (&ws.cz[a..a + c], &ws.cz[b..b + c]);
    let qbuf = &mut ws.qbuf[..c];
    for kk in 0..c {
        let dx = xb[kk] - xa[kk];
        let dy = yb[kk] - ya[kk];
        let dz = zb[kk] - za[kk];
        // Squared stretch: monotone in strain, so the peak needs no root.
        qbuf[kk] = (dx * dx + dy * dy + dz * dz) * inv2;
    }
    // Lane-wise select instead of f64::max (whose NaN rule blocks
    // vectorization); the values are finite.
    let mut lanes = [f64::NEG_INFINITY; 8];
    for chunk in qbuf.chunks(8) {
        for (l, &q) in lanes.iter_mut().zip(chunk) {
            *l = if q > *l { q } else { *l };
        }
    }
    let best = lanes
        .iter()
        .fold(f64::NEG_INFINITY, |m, &q| if q > m { q } else { m });
    if ws.opts.record {
        let cells = ws.rows * ws.radials;
        for kk in 0..c {
            ws.rec_strain[(c0 + kk) * cells + i] = ws.qbuf[kk].sqrt() - 1.0;
        }
    }
    if best <= ws.peak[i] {
        return;
    }
    let kk = ws.qbuf[..c].iter().position(|&q| q == best).unwrap_or(0);
    ws.peak[i] = best;
    ws.peak_at[i] = (c0 + kk) as f64;
    if ws.opts.derivatives {
        const DP: usize = 3 * N_PARAMS * BLOCK;
        let dx = ws.cx[b + kk] - ws.cx[a + kk];
        let dy = ws.cy[b + kk] - ws.cy[a + kk];
        let dz = ws.cz[b + kk] - ws.cz[a + kk];
        let f = ws.inv_rest[i] / (dx * dx + dy * dy + dz * dz).sqrt();
        let (da, db) = (&ws.dpc[ra * DP..], &ws.dpc[(ra + 1) * DP..]);
        for p in 0..N_PARAMS {
            let at = |d: &[f64], comp: usize| d[(comp * N_PARAMS + p) * BLOCK + kk];
            ws.dpeak[i * N_PARAMS + p] = f
                * (dx * (at(db, 0) - at(da, 0))
                    + dy * (at(db, 1) - at(da, 1))
                    + dz * (at(db, 2) - at(da, 2)));
        }
    }
}

/// Interpolation of margin z at chord stations.
///
/// Station c in [0, 1] sits at rest y = y_min + c*C. The margin joints
/// (last joint of each radial) are ordered by rest y and interpolated
/// linearly; a station beyond the first or last margin joint takes that
/// joint's value.
#[derive(Debug, Clone, PartialEq)]
pub struct Stations {
    stations: Vec<f64>,
    /// Per station: (radial a, radial b, weight of b), radials 1-based.
    weights: Vec<(usize, usize, f64)>,
}

impl Stations {
    /// Stations at chord fractions `c` (each in [0, 1]).
    pub fn new(skel: &Skeleton, c: &[f64]) -> Result<Stations> {
        let mut margin: Vec<(f64, usize)> = (1..=skel.radials())
            .map(|r| (skel.rest_joint(r, skel.segments(r)).y, r))
            .collect();
        margin.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut weights = Vec::with_capacity(c.len());
        for &ci in c {
            if !(0.0..=1.0).contains(&ci) {
                return Err(Error::setting(
                    "station",
                    format!("{ci} is not a chord fraction in [0, 1]"),
                ));
            }
            let y = skel.y_min() + ci * skel.chord();
            let w = match margin.iter().position(|m| m.0 >= y) {
                None => {
                    let last = margin[margin.len() - 1].1;
                    (last, last, 0.0)
                }
                Some(0) => (margin[0].1, margin[0].1, 0.0),
                Some(i) => {
                    let (ya, ra) = margin[i - 1];
                    let (yb, rb) = margin[i];
                    let t = if yb > ya { (y - ya) / (yb - ya) } else { 0.0 };
                    (ra, rb, t)
                }
            };
            weights.push(w);
        }
        Ok(Stations {
            stations: c.to_vec(),
            weights,
        })
    }

    /// The chord fractions.
    pub fn fractions(&self) -> &[f64] {
        &self.stations
    }

    /// Margin z (mm) at station `i`, sample `k`.
    pub fn z(&self, ws: &Workspace, k: usize, i: usize) -> f64 {
        let (a, b, t) = self.weights[i];
        (1.0 - t) * ws.margin_z(k, a) + t * ws.margin_z(k, b)
    }

    /// Gradient of [`Stations::z`] with respect to the gait inputs.
    pub fn z_gradient(&self, ws: &Workspace, k: usize, i: usize) -> [f64; N_PARAMS] {
        let (a, b, t) = self.weights[i];
        let (ga, gb) = (ws.margin_z_gradient(k, a), ws.margin_z_gradient(k, b));
        std::array::from_fn(|p| (1.0 - t) * ga[p] + t * gb[p])
    }
}
