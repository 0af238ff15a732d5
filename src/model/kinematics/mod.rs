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
//! The factors that do not depend on s come out of the chain sums, so a
//! chain carries four sums per coordinate, of dP/dtheta times s*u, s*v,
//! s*s*v and s; Nc and phase share the s*v sum.
//!
//! Layout: cell (r, s) of the skeleton is at index (r-1)*S + (s-1). The
//! kernel walks one radial at a time and, for W samples side by side (one
//! vector register per quantity), runs the chain along s in registers; the
//! link to the previous radial reads that radial's positions, which it left
//! in a stash. The derivative chain needs each link's peak sample, known
//! only once all samples are seen, so it is a second pass that keeps its
//! sums in registers too and takes out one lane at each link's peak.

use crate::error::{Error, Result};
use crate::model::gait::{Gait, N_PARAMS};
use crate::model::limits;
use crate::model::skeleton::Skeleton;
use std::array;
use std::f64::consts::TAU;

/// Sample counts are padded to a multiple of the widest vector (AVX-512,
/// 8 doubles), so every kernel width divides the padded count.
const PAD: usize = 8;

/// What a link end keeps from the derivative pass: its position and its
/// chain's 3 x 4 derivative sums at the link's peak sample.
const EXT: usize = 15;

/// Which chain sum each gait input's derivative is a multiple of.
const SUM_OF: [usize; N_PARAMS] = [0, 1, 2, 3, 1];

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
/// Built once per (skeleton, options); [`evaluate`] then allocates
/// nothing, and [`Workspace::set_phases`] changes the sampling in place
/// (allocating only to grow beyond any sample count it had). Each thread
/// of a sweep owns its workspace.
#[derive(Debug, Clone)]
pub struct Workspace {
    radials: usize,
    rows: usize,
    opts: EvalOptions,
    phases: Vec<f64>,
    link_cell: Vec<usize>,
    grid: Grid,
    ang: Angles,
    /// First pass: the previous radial's positions, per block and row.
    stash: Vec<f64>,
    /// First pass: per row and lane, the largest squared link length so
    /// far and the first sample reaching it.
    lane_peak: Vec<f64>,
    lane_at: Vec<f64>,
    /// Derivative pass: per link, its end on radial r then on r + 1.
    ext: Vec<f64>,
    peak: Vec<f64>,
    /// Peak sample of the link in cell i at `rows + i`; the leading `rows`
    /// entries and every cell without a link hold `usize::MAX`, so radial r
    /// finds the peak samples of its links on both sides at `r*rows` and
    /// `(r+1)*rows` without special cases.
    peak_at: Vec<usize>,
    /// Per radial (and per gait input), over the padded samples.
    margin_z: Vec<f64>,
    dmargin: Vec<f64>,
    /// Per link.
    dpeak: Vec<f64>,
    /// First pass to derivative pass: sin and cos of every row's theta at
    /// every sample, for two radials (empty without derivatives).
    trig: Vec<f64>,
    rec_pos: Vec<[f64; 3]>,
    rec_strain: Vec<f64>,
}

/// The skeleton and the sampling, as the kernel reads them.
#[derive(Debug, Clone)]
struct Grid {
    /// The sample phases padded to a multiple of [`PAD`] by repeating the
    /// last one: a repeat never wins the first-sample argmax, and its
    /// outputs land in padding that no accessor reads.
    tau: Vec<f64>,
    segs: Vec<usize>,
    /// Index of the first link from each radial to the next.
    link0: Vec<usize>,
    x0: Vec<f64>,
    y0: Vec<f64>,
    kr: Vec<f64>,
    s1: Vec<f64>,
    len: Vec<f64>,
    lsb: Vec<f64>,
    lcb: Vec<f64>,
    inv_rest: Vec<f64>,
    inv_rest2: Vec<f64>,
}

/// One gait's angles: per row, per cell and per sample.
#[derive(Debug, Clone)]
struct Angles {
    amp: Vec<f64>,
    shift: Vec<f64>,
    sa: Vec<f64>,
    ca: Vec<f64>,
    asa: Vec<f64>,
    aca: Vec<f64>,
    sw: Vec<f64>,
    cw: Vec<f64>,
}

impl Workspace {
    /// A workspace sampling `n` phases k/n, k = 0..n, of one cycle.
    ///
    /// Refused for `n` = 0, `n` above [`limits::MAX_STEPS`], or a workspace
    /// whose arrays would not fit in memory ([`limits::check_memory`]).
    pub fn uniform(skel: &Skeleton, n: usize, opts: EvalOptions) -> Result<Workspace> {
        if n == 0 {
            return Err(Error::setting("steps", "at least one sample per cycle"));
        }
        limits::check_count("steps", n, limits::MAX_STEPS)?;
        limits::check_memory("steps", Workspace::bytes(skel, n, opts))?;
        let phases: Vec<f64> = (0..n).map(|k| k as f64 / n as f64).collect();
        Workspace::with_phases(skel, &phases, opts)
    }

    /// A workspace sampling the given phases (cycles, any finite values);
    /// refused as [`Workspace::uniform`] is.
    pub fn with_phases(skel: &Skeleton, phases: &[f64], opts: EvalOptions) -> Result<Workspace> {
        check_phases(phases)?;
        limits::check_memory("phases", Workspace::bytes(skel, phases.len(), opts))?;
        let (r_n, s_n) = (skel.radials(), skel.max_segments());
        let cells = r_n * s_n;
        let mut len = vec![0.0; cells];
        let mut lsb = vec![0.0; cells];
        let mut lcb = vec![0.0; cells];
        let mut inv_rest = vec![0.0; cells];
        for r in 1..=r_n {
            for s in 1..=skel.segments(r) {
                let (l, b) = skel.segment(r, s);
                let i = (r - 1) * s_n + (s - 1);
                len[i] = l;
                lsb[i] = l * b.sin();
                lcb[i] = l * b.cos();
            }
        }
        let link_cell: Vec<usize> = skel
            .links()
            .iter()
            .map(|l| (l.radial - 1) * s_n + (l.joint - 1))
            .collect();
        for (l, &i) in skel.links().iter().zip(&link_cell) {
            inv_rest[i] = 1.0 / l.rest_length;
        }
        let inv_rest2 = inv_rest.iter().map(|v| v * v).collect();
        let segs: Vec<usize> = (1..=r_n).map(|r| skel.segments(r)).collect();
        let link0 = (0..r_n)
            .map(|r| link_cell.partition_point(|&i| i < r * s_n))
            .collect();
        let grid = Grid {
            tau: Vec::new(),
            link0,
            segs,
            x0: (1..=r_n).map(|r| skel.rest_joint(r, 0).x).collect(),
            y0: (1..=r_n).map(|r| skel.rest_joint(r, 0).y).collect(),
            kr: (1..=r_n).map(|r| TAU * r as f64 / r_n as f64).collect(),
            s1: (1..=s_n).map(|s| s as f64).collect(),
            len,
            lsb,
            lcb,
            inv_rest,
            inv_rest2,
        };
        let ang = Angles {
            amp: vec![0.0; s_n],
            shift: vec![0.0; s_n],
            sa: vec![0.0; cells],
            ca: vec![0.0; cells],
            asa: vec![0.0; cells],
            aca: vec![0.0; cells],
            sw: Vec::new(),
            cw: Vec::new(),
        };
        let d = opts.derivatives;
        let links = link_cell.len();
        let mut ws = Workspace {
            radials: r_n,
            rows: s_n,
            opts,
            phases: Vec::new(),
            link_cell,
            grid,
            ang,
            stash: Vec::new(),
            lane_peak: vec![0.0; s_n * PAD],
            lane_at: vec![0.0; s_n * PAD],
            ext: vec![0.0; if d { links * 2 * EXT } else { 0 }],
            peak: vec![0.0; cells],
            peak_at: vec![usize::MAX; cells + s_n],
            margin_z: Vec::new(),
            dmargin: Vec::new(),
            dpeak: vec![0.0; if d { links * N_PARAMS } else { 0 }],
            trig: Vec::new(),
            rec_pos: Vec::new(),
            rec_strain: Vec::new(),
        };
        ws.resize(phases);
        Ok(ws)
    }

    /// Samples `phases` (cycles, any finite values) from now on, keeping
    /// the skeleton's arrays and the capacity of the per-sample ones: a
    /// fit whose period moves, or a sweep whose sample count changes,
    /// allocates only when the count grows beyond any it had. Refused as
    /// [`Workspace::with_phases`] is; the memory is checked only when the
    /// arrays must grow.
    pub fn set_phases(&mut self, phases: &[f64]) -> Result<()> {
        check_phases(phases)?;
        if phases.len() > self.phases.capacity() {
            let bytes = sample_bytes(self.radials, self.rows, phases.len(), self.opts);
            limits::check_memory("phases", bytes)?;
        }
        self.resize(phases);
        Ok(())
    }

    /// Sizes the per-sample arrays for `phases` (checked) and copies them.
    fn resize(&mut self, phases: &[f64]) {
        let (n, np) = (phases.len(), padded(phases.len()));
        let (r_n, s_n) = (self.radials, self.rows);
        self.phases.clear();
        self.phases.extend_from_slice(phases);
        self.grid.tau.clear();
        self.grid.tau.extend((0..np).map(|k| phases[k.min(n - 1)]));
        self.ang.sw.resize(np, 0.0);
        self.ang.cw.resize(np, 0.0);
        self.stash.resize(np * s_n * 3, 0.0);
        self.margin_z.resize(r_n * np, 0.0);
        let d = self.opts.derivatives;
        self.dmargin
            .resize(if d { r_n * N_PARAMS * np } else { 0 }, 0.0);
        self.trig.resize(if d { 2 * 2 * np * s_n } else { 0 }, 0.0);
        let rec = self.opts.record;
        self.rec_pos
            .resize(if rec { n * (s_n + 1) * r_n } else { 0 }, [0.0; 3]);
        self.rec_strain
            .resize(if rec { n * r_n * s_n } else { 0 }, 0.0);
    }

    /// The bytes the arrays of a workspace of `n` samples on `skel` take
    /// (the sizes [`Workspace::with_phases`] allocates; u128, so no count
    /// can wrap it).
    pub fn bytes(skel: &Skeleton, n: usize, opts: EvalOptions) -> u128 {
        let (r, s) = (skel.radials() as u128, skel.max_segments() as u128);
        let links = skel.links().len() as u128;
        let d = u128::from(opts.derivatives);
        let per_cell = 12 * r * s + 4 * s + 2 * links + 3 * r;
        let derivative = d * links * (2 * EXT as u128 + N_PARAMS as u128);
        8 * (per_cell + derivative) + sample_bytes(skel.radials(), skel.max_segments(), n, opts)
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
        self.margin_z[(r - 1) * self.grid.tau.len() + k]
    }

    /// d(margin z)/d(theta_max, Nc, Ns, delta, phase) of radial `r` at
    /// sample `k` (mm per rad, per wave, per cycle). Needs `derivatives`:
    /// this is the unchecked accessor of hot loops; it panics without that
    /// option or out of range, where [`Workspace::derivatives`] gives an
    /// error instead.
    pub fn margin_z_gradient(&self, k: usize, r: usize) -> [f64; N_PARAMS] {
        let np = self.grid.tau.len();
        array::from_fn(|p| self.dmargin[((r - 1) * N_PARAMS + p) * np + k])
    }

    /// Peak (largest over samples) strain of link `l` (index into
    /// `Skeleton::links`), as a fraction; positive is tension.
    pub fn peak_strain(&self, l: usize) -> f64 {
        self.peak[self.link_cell[l]]
    }

    /// Sample at which link `l` reaches its peak strain.
    pub fn peak_sample(&self, l: usize) -> usize {
        self.peak_at[self.rows + self.link_cell[l]]
    }

    /// Gradient of link `l`'s peak strain: the strain gradient at its peak
    /// sample (Danskin). Needs `derivatives` (unchecked; see
    /// [`Workspace::derivatives`] for the checked form).
    pub fn peak_strain_gradient(&self, l: usize) -> [f64; N_PARAMS] {
        let mut g = [0.0; N_PARAMS];
        g.copy_from_slice(&self.dpeak[l * N_PARAMS..(l + 1) * N_PARAMS]);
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
    /// Needs `record`; joint `j` must be at most n_r (unchecked; see
    /// [`Workspace::recording`] for the checked form).
    pub fn position(&self, k: usize, r: usize, j: usize) -> [f64; 3] {
        self.rec_pos[(k * (self.rows + 1) + j) * self.radials + r - 1]
    }

    /// Strain of link `l` at sample `k`. Needs `record` (unchecked; see
    /// [`Workspace::recording`] for the checked form).
    pub fn strain(&self, k: usize, l: usize) -> f64 {
        self.rec_strain[k * self.rows * self.radials + self.link_cell[l]]
    }

    /// The recorded joint positions and link strains, or an error when the
    /// workspace was built without `record`. The accessors of the view
    /// check their indices too, so nothing in it panics.
    pub fn recording(&self) -> Result<Recording<'_>> {
        if !self.opts.record {
            return Err(Error::setting(
                "record",
                "this workspace keeps no positions or strains per sample: build it with EvalOptions { record: true, .. }",
            ));
        }
        Ok(Recording { ws: self })
    }

    /// The derivatives of margin z and of peak strains, or an error when
    /// the workspace was built without `derivatives`.
    pub fn derivatives(&self) -> Result<Derivatives<'_>> {
        if !self.opts.derivatives {
            return Err(Error::setting(
                "derivatives",
                "this workspace computes no derivatives: build it with EvalOptions { derivatives: true, .. }",
            ));
        }
        Ok(Derivatives { ws: self })
    }

    fn check_sample(&self, k: usize) -> Result<()> {
        match k < self.samples() {
            true => Ok(()),
            false => Err(Error::setting(
                "sample",
                format!(
                    "sample {k} does not exist: the workspace has {} (0-based)",
                    self.samples()
                ),
            )),
        }
    }

    fn check_radial(&self, r: usize) -> Result<()> {
        match (1..=self.radials).contains(&r) {
            true => Ok(()),
            false => Err(Error::setting(
                "radial",
                format!(
                    "radial {r} does not exist: the skeleton has 1..={}",
                    self.radials
                ),
            )),
        }
    }

    fn check_link(&self, l: usize) -> Result<()> {
        match l < self.link_cell.len() {
            true => Ok(()),
            false => Err(Error::setting(
                "link",
                format!(
                    "link {l} does not exist: the skeleton has {} (0-based)",
                    self.link_cell.len()
                ),
            )),
        }
    }
}

/// Refuses an empty sampling, a non-finite phase, or more than
/// [`limits::MAX_STEPS`] samples.
fn check_phases(phases: &[f64]) -> Result<()> {
    if phases.is_empty() || phases.iter().any(|p| !p.is_finite()) {
        return Err(Error::setting(
            "phases",
            "need at least one sample and every phase finite",
        ));
    }
    limits::check_count("phases", phases.len(), limits::MAX_STEPS)
}

/// The bytes of the per-sample arrays of a workspace of `n` samples on
/// `radials` x `rows` cells.
fn sample_bytes(radials: usize, rows: usize, n: usize, opts: EvalOptions) -> u128 {
    let (r, s) = (radials as u128, rows as u128);
    let (n, np) = (n as u128, padded(n) as u128);
    let (d, rec) = (u128::from(opts.derivatives), u128::from(opts.record));
    let per_sample = n + 3 * np + np * s * 3 + r * np * (1 + d * N_PARAMS as u128) + d * 4 * np * s;
    let record = rec * n * ((s + 1) * r * 3 + r * s);
    8 * (per_sample + record)
}

/// `n` samples padded to a multiple of [`PAD`].
fn padded(n: usize) -> usize {
    n.div_ceil(PAD) * PAD
}

/// Checked access to a workspace's per-sample record (see
/// [`Workspace::recording`]).
#[derive(Debug, Clone, Copy)]
pub struct Recording<'a> {
    ws: &'a Workspace,
}

impl Recording<'_> {
    /// Position (mm) of joint `j` (0..=n_r) of radial `r` (1-based) at
    /// sample `k`. A joint beyond the radial's margin is an error.
    pub fn position(&self, skel: &Skeleton, k: usize, r: usize, j: usize) -> Result<[f64; 3]> {
        self.ws.check_sample(k)?;
        self.ws.check_radial(r)?;
        if r > skel.radials() || j > skel.segments(r) {
            return Err(Error::setting(
                "joint",
                format!(
                    "radial {r} has joints 0..={}, not {j}",
                    skel.segments(r.min(skel.radials()))
                ),
            ));
        }
        Ok(self.ws.position(k, r, j))
    }

    /// Strain of link `l` (index into `Skeleton::links`) at sample `k`.
    pub fn strain(&self, k: usize, l: usize) -> Result<f64> {
        self.ws.check_sample(k)?;
        self.ws.check_link(l)?;
        Ok(self.ws.strain(k, l))
    }
}

/// Checked access to a workspace's derivatives (see
/// [`Workspace::derivatives`]).
#[derive(Debug, Clone, Copy)]
pub struct Derivatives<'a> {
    ws: &'a Workspace,
}

impl Derivatives<'_> {
    /// d(margin z)/d(theta_max, Nc, Ns, delta, phase) of radial `r` at
    /// sample `k` (mm per rad, per wave, per cycle).
    pub fn margin_z(&self, k: usize, r: usize) -> Result<[f64; N_PARAMS]> {
        self.ws.check_sample(k)?;
        self.ws.check_radial(r)?;
        Ok(self.ws.margin_z_gradient(k, r))
    }

    /// Gradient of link `l`'s peak strain (per rad, per wave, per cycle).
    pub fn peak_strain(&self, l: usize) -> Result<[f64; N_PARAMS]> {
        self.ws.check_link(l)?;
        Ok(self.ws.peak_strain_gradient(l))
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
    run(ws, gait);
    ws.check_finite(skel, gait)
}

/// 0 when every value is finite, NaN otherwise: `v * 0` is 0 for finite v
/// and NaN for NaN or an infinity, so the sum cannot overflow, and eight
/// accumulators let it vectorize.
fn non_finite_sum(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = v.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += x * 0.0;
        }
    }
    tail.iter().map(|x| x * 0.0).sum::<f64>() + acc.iter().sum::<f64>()
}

impl Workspace {
    /// The model layer's one guard against non-finite results: refuses an
    /// evaluation whose margin z, peak strains, derivatives or record hold
    /// a NaN or an infinity, naming the first such item and the gait.
    fn check_finite(&self, skel: &Skeleton, gait: &Gait) -> Result<()> {
        let rec_pos = self.rec_pos.as_flattened();
        let sums = [
            non_finite_sum(&self.margin_z),
            non_finite_sum(&self.peak),
            non_finite_sum(&self.dmargin),
            non_finite_sum(&self.dpeak),
            non_finite_sum(rec_pos),
            non_finite_sum(&self.rec_strain),
        ];
        if sums.iter().all(|s| *s == 0.0) {
            return Ok(());
        }
        let bad_link = (0..skel.links().len()).find(|&l| !self.peak_strain(l).is_finite());
        let at = match bad_link {
            Some(l) => {
                let k = &skel.links()[l];
                format!(
                    "the peak strain of link {}-{} (joint {})",
                    k.radial,
                    k.radial + 1,
                    k.joint
                )
            }
            None => "the joint positions or derivatives".to_string(),
        };
        Err(Error::NonFinite {
            at,
            gait: gait.describe(),
        })
    }
}

mod kernel;
use kernel::run;
pub use kernel::SimdPath;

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
