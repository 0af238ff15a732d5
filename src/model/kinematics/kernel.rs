//! The kernel: the chain of joint positions, strains and their derivative
//! sums, W samples side by side, with the CPU dispatch that picks W.

use super::{Angles, Grid, Workspace, EXT, SUM_OF};
use crate::model::fastmath::{sin_cos, sin_cos_small, SMALL};
use crate::model::gait::{Gait, N_PARAMS};
use std::array;
use std::f64::consts::TAU;
use std::ops::{Mul, Range, Sub};

/// The vector path `evaluate` takes on this CPU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimdPath {
    /// 8 lanes: AVX-512F/DQ and FMA.
    Avx512,
    /// 4 lanes: AVX2 and FMA.
    Avx2,
    /// 2 lanes, the baseline instruction set of the build.
    Portable,
}

impl SimdPath {
    /// The path of this CPU (detected at run time).
    pub fn detect() -> SimdPath {
        #[cfg(target_arch = "x86_64")]
        {
            let fma = std::arch::is_x86_feature_detected!("fma");
            if fma
                && std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
            {
                return SimdPath::Avx512;
            }
            if fma && std::arch::is_x86_feature_detected!("avx2") {
                return SimdPath::Avx2;
            }
        }
        SimdPath::Portable
    }

    /// Its name, as benches print it.
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Avx512 => "avx512f+fma, 8 lanes",
            SimdPath::Avx2 => "avx2+fma, 4 lanes",
            SimdPath::Portable => "portable, 2 lanes",
        }
    }
}

pub(super) fn run(ws: &mut Workspace, gait: &Gait) {
    match SimdPath::detect() {
        // SAFETY: detect() saw AVX-512F/DQ and FMA on this CPU.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => unsafe { run_avx512(ws, gait) },
        // SAFETY: detect() saw AVX2 and FMA on this CPU.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx2 => unsafe { run_avx2(ws, gait) },
        _ => run_lanes::<2>(ws, gait),
    }
}

// The same code compiled with wider vectors and hardware FMA. `sin_cos`
// uses `mul_add`, which is exactly rounded on every path, and every
// operation is lane-wise, so all paths and widths give bit-identical
// results; only the speed differs.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2(ws: &mut Workspace, gait: &Gait) {
    run_lanes::<4>(ws, gait);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,fma")]
unsafe fn run_avx512(ws: &mut Workspace, gait: &Gait) {
    run_lanes::<8>(ws, gait);
}

/// W samples side by side. Every operation is lane-wise on a fixed-size
/// array, which the compiler's straight-line (SLP) vectorizer turns into one
/// vector instruction, and no value depends on the lane it is computed in.
/// Values are passed and kept by value, never indexed by a runtime lane,
/// so that a chain's state stays in registers.
#[derive(Clone, Copy)]
struct V<const W: usize>([f64; W]);

impl<const W: usize> V<W> {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        V([v; W])
    }

    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        let mut a = [0.0; W];
        a.copy_from_slice(&s[..W]);
        V(a)
    }

    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        s[..W].copy_from_slice(&self.0);
    }

    /// self * a + b, rounded once.
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        V(array::from_fn(|l| self.0[l].mul_add(a.0[l], b.0[l])))
    }

    #[inline(always)]
    fn sin_cos<const SMALL_ARGS: bool>(self) -> (Self, Self) {
        let mut s = [0.0; W];
        let mut c = [0.0; W];
        for l in 0..W {
            (s[l], c[l]) = if SMALL_ARGS {
                sin_cos_small(self.0[l])
            } else {
                sin_cos(self.0[l])
            };
        }
        (V(s), V(c))
    }
}

impl<const W: usize> Sub for V<W> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V(array::from_fn(|l| self.0[l] - o.0[l]))
    }
}

impl<const W: usize> Mul for V<W> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        V(array::from_fn(|l| self.0[l] * o.0[l]))
    }
}

#[inline(always)]
fn run_lanes<const W: usize>(ws: &mut Workspace, gait: &Gait) {
    prepare(ws, gait);
    // Rows are numbered from 0 here: row s holds segment s + 1. A row's
    // angles are bounded by |amp| + |shift|, which grows with s, so the
    // rows below `small` never need the range reduction. Choosing per row,
    // never per sample, keeps every value independent of the sampling.
    let small = ws
        .ang
        .amp
        .iter()
        .zip(&ws.ang.shift)
        .take_while(|(a, s)| a.abs() + s.abs() < SMALL)
        .count();
    // The derivative pass of radial r - 1 needs the peaks of its links to
    // radial r, so it follows the first pass of radial r; it reads the
    // sines and cosines that pass kept (two radials' worth, in turn).
    let der = ws.opts.derivatives;
    for r in 0..ws.radials {
        if ws.opts.record {
            positions::<W, true>(ws, small, r);
        } else {
            positions::<W, false>(ws, small, r);
        }
        if der && r > 0 {
            derivatives::<W>(ws, gait, r - 1);
        }
    }
    if der {
        derivatives::<W>(ws, gait, ws.radials - 1);
        link_gradients(ws, gait);
    }
}

/// Where the first pass keeps sin and cos of theta of W samples of row
/// `s` from sample `k0` of radial `r`, for the derivative pass: in two
/// slots, radial r in slot r % 2, each block's rows side by side.
#[inline(always)]
fn trig_at<const W: usize>(rows: usize, np: usize, r: usize, k0: usize, s: usize) -> usize {
    ((r % 2) * np + k0) * rows * 2 + s * 2 * W
}

/// The gait's per-row, per-cell and per-sample angles.
#[inline(always)]
fn prepare(ws: &mut Workspace, gait: &Gait) {
    let (r_n, s_n) = (ws.radials, ws.rows);
    let (g, a) = (&ws.grid, &mut ws.ang);
    for ((amp, sh), &s1) in a.amp.iter_mut().zip(&mut a.shift).zip(&g.s1) {
        *amp = s1 * gait.theta_max;
        *sh = s1 * gait.delta;
    }
    let phi = TAU * gait.nc / r_n as f64;
    let psi = TAU * gait.ns / s_n as f64;
    for r in 0..r_n {
        let cells = r * s_n..(r + 1) * s_n;
        let rphi = (r + 1) as f64 * phi;
        let (sa, ca) = (&mut a.sa[cells.clone()], &mut a.ca[cells.clone()]);
        let (asa, aca) = (&mut a.asa[cells.clone()], &mut a.aca[cells]);
        for s in 0..s_n {
            let (sin, cos) = sin_cos(rphi + g.s1[s] * psi);
            sa[s] = sin;
            ca[s] = cos;
            asa[s] = a.amp[s] * sin;
            aca[s] = a.amp[s] * cos;
        }
    }
    for ((sw, cw), &t) in a.sw.iter_mut().zip(&mut a.cw).zip(&g.tau) {
        (*sw, *cw) = sin_cos(TAU * (t + gait.phase));
    }
}

/// One radial's per-row inputs, each sliced to its segments.
struct Cells<'a> {
    asa: &'a [f64],
    aca: &'a [f64],
    sa: &'a [f64],
    ca: &'a [f64],
    shift: &'a [f64],
    s1: &'a [f64],
    len: &'a [f64],
    lsb: &'a [f64],
    lcb: &'a [f64],
}

/// One row's inputs: theta = asa*cw - aca*sw + shift, where asa and aca
/// are sin and cos of the cell's a_rs, times the row's amplitude s*theta_max.
#[derive(Clone, Copy)]
struct Cell {
    asa: f64,
    aca: f64,
    sa: f64,
    ca: f64,
    shift: f64,
    s1: f64,
    len: f64,
    lsb: f64,
    lcb: f64,
}

impl<'a> Cells<'a> {
    fn of(g: &'a Grid, a: &'a Angles, rows: usize, r: usize) -> Cells<'a> {
        let n = g.segs[r];
        let c = r * rows..r * rows + n;
        Cells {
            asa: &a.asa[c.clone()],
            aca: &a.aca[c.clone()],
            sa: &a.sa[c.clone()],
            ca: &a.ca[c.clone()],
            shift: &a.shift[..n],
            s1: &g.s1[..n],
            len: &g.len[c.clone()],
            lsb: &g.lsb[c.clone()],
            lcb: &g.lcb[c],
        }
    }

    /// The rows in `range`, in order.
    #[inline(always)]
    fn iter(&self, range: Range<usize>) -> impl Iterator<Item = Cell> + '_ {
        let r = range;
        self.asa[r.clone()]
            .iter()
            .zip(&self.aca[r.clone()])
            .zip(&self.sa[r.clone()])
            .zip(&self.ca[r.clone()])
            .zip(&self.shift[r.clone()])
            .zip(&self.s1[r.clone()])
            .zip(&self.len[r.clone()])
            .zip(&self.lsb[r.clone()])
            .zip(&self.lcb[r])
            .map(
                |((((((((&asa, &aca), &sa), &ca), &shift), &s1), &len), &lsb), &lcb)| Cell {
                    asa,
                    aca,
                    sa,
                    ca,
                    shift,
                    s1,
                    len,
                    lsb,
                    lcb,
                },
            )
    }
}

impl Cell {
    /// Moves `p` along the segment at angle theta and returns sin and cos
    /// of theta.
    #[inline(always)]
    fn advance<const W: usize, const SMALL_ARGS: bool>(
        &self,
        cw: V<W>,
        sw: V<W>,
        p: &mut [V<W>; 3],
    ) -> (V<W>, V<W>) {
        let t = V::splat(self.asa).mul_add(cw, V::splat(self.shift));
        let t = V::splat(-self.aca).mul_add(sw, t);
        let (st, ct) = t.sin_cos::<SMALL_ARGS>();
        p[0] = V::splat(self.lsb).mul_add(ct, p[0]);
        p[1] = V::splat(self.lcb).mul_add(ct, p[1]);
        p[2] = V::splat(self.len).mul_add(st, p[2]);
        (st, ct)
    }
}

/// One block of W samples of one radial in the first pass.
struct Block<'a, const W: usize> {
    cw: V<W>,
    sw: V<W>,
    /// Sample indices of the lanes.
    k: V<W>,
    /// Positions of every row, left by the previous radial and replaced
    /// by this one's.
    stash: &'a mut [f64],
    /// Per row with a link to the previous radial: each lane's largest
    /// squared link length so far, and the first sample reaching it.
    lane_peak: &'a mut [f64],
    lane_at: &'a mut [f64],
    /// The links to the previous radial: first cell and 1/rest^2.
    left: usize,
    inv2: &'a [f64],
    /// sin and cos of theta per row (see [`trig_at`]), or empty when no
    /// derivative pass follows.
    trig: &'a mut [f64],
    rec: Recorder<'a>,
}

/// Where a recording pass writes.
struct Recorder<'a> {
    pos: &'a mut [[f64; 3]],
    strain: &'a mut [f64],
    radials: usize,
    rows: usize,
    r: usize,
    k0: usize,
    /// Lanes that hold real samples.
    live: usize,
}

impl Recorder<'_> {
    fn joint<const W: usize>(&mut self, j: usize, p: &[V<W>; 3]) {
        for l in 0..self.live {
            let k = self.k0 + l;
            self.pos[(k * (self.rows + 1) + j) * self.radials + self.r] =
                [p[0].0[l], p[1].0[l], p[2].0[l]];
        }
    }

    fn strain<const W: usize>(&mut self, cell: usize, inv2: f64, d2: V<W>) {
        let cells = self.rows * self.radials;
        for l in 0..self.live {
            self.strain[(self.k0 + l) * cells + cell] = (d2.0[l] * inv2).sqrt() - 1.0;
        }
    }
}

impl<const W: usize> Block<'_, W> {
    /// Rows `range`, which all have a link to the previous radial.
    #[inline(always)]
    fn linked_rows<const SMALL_ARGS: bool, const REC: bool>(
        &mut self,
        c: &Cells,
        range: Range<usize>,
        p: &mut [V<W>; 3],
    ) {
        let (lo, hi) = (range.start, range.end);
        let stash = self.stash[3 * W * lo..3 * W * hi].chunks_exact_mut(3 * W);
        let peak = self.lane_peak[W * lo..W * hi].chunks_exact_mut(W);
        let at = self.lane_at[W * lo..W * hi].chunks_exact_mut(W);
        let rows = c.iter(range).zip(stash).zip(peak.zip(at));
        for (s, ((cell, st), (pk, at))) in (lo..hi).zip(rows) {
            let trig = cell.advance::<W, SMALL_ARGS>(self.cw, self.sw, p);
            keep(self.trig, s, trig);
            let dx = p[0] - V::load(&st[..W]);
            let dy = p[1] - V::load(&st[W..2 * W]);
            let dz = p[2] - V::load(&st[2 * W..]);
            let d2 = dx.mul_add(dx, dy.mul_add(dy, dz * dz));
            let (old, first) = (V::<W>::load(pk), V::<W>::load(at));
            // Lane-wise select instead of f64::max, whose NaN rule blocks
            // vectorization; the values are finite. The first sample moves
            // by an addition, not a select: a select of the loaded value,
            // stored back, becomes a masked store (vmaskmovpd), which on
            // AMD Zen costs over ten times a plain one and took half of
            // the AVX2 kernel's time. Sample indices are small integers,
            // so first + (k - first) is k exactly. AVX-512's masked stores
            // are fast, so its 8 lanes keep the select they were measured
            // with.
            let k = self.k;
            V::<W>(array::from_fn(|l| {
                let up = d2.0[l] > old.0[l];
                if W == 8 {
                    if up {
                        k.0[l]
                    } else {
                        first.0[l]
                    }
                } else {
                    first.0[l] + if up { k.0[l] - first.0[l] } else { 0.0 }
                }
            }))
            .store(at);
            V::<W>(array::from_fn(|l| {
                if d2.0[l] > old.0[l] {
                    d2.0[l]
                } else {
                    old.0[l]
                }
            }))
            .store(pk);
            p[0].store(&mut st[..W]);
            p[1].store(&mut st[W..2 * W]);
            p[2].store(&mut st[2 * W..]);
            if REC {
                self.rec.strain(self.left + s, self.inv2[s], d2);
                self.rec.joint(s + 1, p);
            }
        }
    }

    /// Rows `range`, which have no link to the previous radial.
    #[inline(always)]
    fn free_rows<const SMALL_ARGS: bool, const REC: bool>(
        &mut self,
        c: &Cells,
        range: Range<usize>,
        p: &mut [V<W>; 3],
    ) {
        let (lo, hi) = (range.start, range.end);
        let stash = self.stash[3 * W * lo..3 * W * hi].chunks_exact_mut(3 * W);
        for (s, (cell, st)) in (lo..hi).zip(c.iter(range).zip(stash)) {
            let trig = cell.advance::<W, SMALL_ARGS>(self.cw, self.sw, p);
            keep(self.trig, s, trig);
            p[0].store(&mut st[..W]);
            p[1].store(&mut st[W..2 * W]);
            p[2].store(&mut st[2 * W..]);
            if REC {
                self.rec.joint(s + 1, p);
            }
        }
    }
}

/// Keeps row `s`'s sin and cos of theta in its block's `trig` (empty
/// when no derivative pass follows).
#[inline(always)]
fn keep<const W: usize>(trig: &mut [f64], s: usize, (st, ct): (V<W>, V<W>)) {
    if !trig.is_empty() {
        st.store(&mut trig[2 * W * s..]);
        ct.store(&mut trig[2 * W * s + W..]);
    }
}

/// Positions, margin z and link peaks of radial `r` (first pass).
#[inline(always)]
fn positions<const W: usize, const REC: bool>(ws: &mut Workspace, small: usize, r: usize) {
    let Workspace {
        radials: r_n,
        rows: s_n,
        ref grid,
        ref ang,
        ref mut stash,
        ref mut lane_peak,
        ref mut lane_at,
        ref mut peak,
        ref mut peak_at,
        ref mut margin_z,
        ref mut rec_pos,
        ref mut rec_strain,
        ref mut trig,
        ref phases,
        ..
    } = *ws;
    let np = grid.tau.len();
    let c = Cells::of(grid, ang, s_n, r);
    let n = grid.segs[r];
    // Links to the previous radial: rows 0..nl, cells left + s.
    let (nl, left) = if r > 0 {
        (n.min(grid.segs[r - 1]), (r - 1) * s_n)
    } else {
        (0, 0)
    };
    let inv2 = &grid.inv_rest2[left..left + nl];
    lane_peak[..nl * W].fill(f64::NEG_INFINITY);
    lane_at[..nl * W].fill(0.0);
    let (f1, f2) = (small.min(nl), small.clamp(nl, n));
    for k0 in (0..np).step_by(W) {
        let keep = if trig.is_empty() {
            0..0
        } else {
            let t0 = trig_at::<W>(s_n, np, r, k0, 0);
            t0..t0 + 2 * W * s_n
        };
        let mut b = Block::<W> {
            cw: V::load(&ang.cw[k0..]),
            sw: V::load(&ang.sw[k0..]),
            k: V(array::from_fn(|l| (k0 + l) as f64)),
            stash: &mut stash[k0 * s_n * 3..(k0 + W) * s_n * 3],
            lane_peak: &mut lane_peak[..nl * W],
            lane_at: &mut lane_at[..nl * W],
            left,
            inv2,
            trig: &mut trig[keep],
            rec: Recorder {
                pos: rec_pos,
                strain: rec_strain,
                radials: r_n,
                rows: s_n,
                r,
                k0,
                live: W.min(phases.len().saturating_sub(k0)),
            },
        };
        let mut p = [V::splat(grid.x0[r]), V::splat(grid.y0[r]), V::splat(0.0)];
        if REC {
            b.rec.joint(0, &p);
        }
        b.linked_rows::<true, REC>(&c, 0..f1, &mut p);
        b.linked_rows::<false, REC>(&c, f1..nl, &mut p);
        b.free_rows::<true, REC>(&c, nl..f2, &mut p);
        b.free_rows::<false, REC>(&c, f2..n, &mut p);
        p[2].store(&mut margin_z[r * np + k0..]);
    }
    for s in 0..nl {
        let (pk, at) = (&lane_peak[s * W..(s + 1) * W], &lane_at[s * W..(s + 1) * W]);
        let best = pk.iter().fold(f64::NEG_INFINITY, |m, &q| q.max(m));
        let first = (0..W)
            .filter(|&l| pk[l] == best)
            .fold(f64::INFINITY, |m, l| m.min(at[l]));
        peak[left + s] = (best * inv2[s]).sqrt() - 1.0;
        peak_at[s_n + left + s] = first as usize;
    }
}

/// One chain's state in the derivative pass: position and, per
/// coordinate, the sums of dP/dtheta times s*u, s*v, s*s*v and s.
struct Chain<const W: usize> {
    p: [V<W>; 3],
    d: [[V<W>; 4]; 3],
}

/// Where the derivative pass leaves the link ends of one block of one
/// radial: the peak samples of the links on either side, per row, and
/// the first of those links.
struct Ends<'a> {
    on_left: &'a [usize],
    on_right: &'a [usize],
    k0: usize,
    left0: usize,
    right0: usize,
    ext: &'a mut [f64],
}

impl<const W: usize> Chain<W> {
    /// Lane `l`'s values, in the order of a link end's record.
    #[inline(always)]
    fn lane(&self, l: usize, out: &mut [f64]) {
        // Indexing a copy, not the chain itself, lets the chain stay in
        // registers.
        let [x, y, z] = self.p.map(|v| v.0);
        let [dx, dy, dz] = self.d.map(|c| c.map(|v| v.0));
        let all = [
            x, y, z, dx[0], dx[1], dx[2], dx[3], dy[0], dy[1], dy[2], dy[3], dz[0], dz[1], dz[2],
            dz[3],
        ];
        for (o, v) in out[..EXT].iter_mut().zip(&all) {
            *o = v[l];
        }
    }

    /// Rows `range`, with sin and cos of theta from the first pass
    /// (`trig`, this block's, see [`trig_at`]).
    #[inline(always)]
    fn rows(
        &mut self,
        c: &Cells,
        range: Range<usize>,
        (cw, sw): (V<W>, V<W>),
        trig: &[f64],
        e: &mut Ends,
    ) {
        let sides = e.on_left[range.clone()]
            .iter()
            .zip(&e.on_right[range.clone()]);
        let kept = trig.chunks_exact(2 * W);
        for (s, ((cell, t), (&kl, &kr))) in range.clone().zip(c.iter(range).zip(kept).zip(sides)) {
            let (sa, ca) = (V::splat(cell.sa), V::splat(cell.ca));
            let u = V::splat(-cell.ca).mul_add(sw, sa * cw);
            let v = ca.mul_add(cw, sa * sw);
            let (st, ct) = (V::<W>::load(t), V::<W>::load(&t[W..]));
            self.p[0] = V::splat(cell.lsb).mul_add(ct, self.p[0]);
            self.p[1] = V::splat(cell.lcb).mul_add(ct, self.p[1]);
            self.p[2] = V::splat(cell.len).mul_add(st, self.p[2]);
            let s1 = V::splat(cell.s1);
            let (su, sv) = (s1 * u, s1 * v);
            let w = [su, sv, s1 * sv, s1];
            let g = [
                V::splat(-cell.lsb) * st,
                V::splat(-cell.lcb) * st,
                V::splat(cell.len) * ct,
            ];
            for (dc, gc) in self.d.iter_mut().zip(g) {
                for (dq, wq) in dc.iter_mut().zip(w) {
                    *dq = gc.mul_add(wq, *dq);
                }
            }
            // A link end is one sample per link, so a branch per row costs
            // less than carrying every lane out.
            let l = kl.wrapping_sub(e.k0);
            if l < W {
                let i = e.left0 + s;
                self.lane(l, &mut e.ext[(2 * i + 1) * EXT..(2 * i + 2) * EXT]);
            }
            let l = kr.wrapping_sub(e.k0);
            if l < W {
                let i = e.right0 + s;
                self.lane(l, &mut e.ext[2 * i * EXT..(2 * i + 1) * EXT]);
            }
        }
    }
}

/// The per-radial factors that turn chain sums into derivatives with
/// respect to (theta_max, Nc, Ns, delta, phase), of sum `SUM_OF[p]`.
fn factors(theta_max: f64, kr: f64, rows: usize) -> [f64; N_PARAMS] {
    [
        1.0,
        theta_max * kr,
        theta_max * TAU / rows as f64,
        1.0,
        -TAU * theta_max,
    ]
}

/// Derivatives of margin z of radial `r`, and each link end's state at
/// the link's peak sample (second pass).
#[inline(always)]
fn derivatives<const W: usize>(ws: &mut Workspace, gait: &Gait, r: usize) {
    let Workspace {
        rows: s_n,
        ref grid,
        ref ang,
        ref mut ext,
        ref peak_at,
        ref mut dmargin,
        ref trig,
        ..
    } = *ws;
    let np = grid.tau.len();
    let c = Cells::of(grid, ang, s_n, r);
    let n = grid.segs[r];
    let f = factors(gait.theta_max, grid.kr[r], s_n);
    for k0 in (0..np).step_by(W) {
        let (cw, sw) = (V::<W>::load(&ang.cw[k0..]), V::<W>::load(&ang.sw[k0..]));
        let mut ch = Chain {
            p: [V::splat(grid.x0[r]), V::splat(grid.y0[r]), V::splat(0.0)],
            d: [[V::splat(0.0); 4]; 3],
        };
        let mut e = Ends {
            on_left: &peak_at[r * s_n..r * s_n + n],
            on_right: &peak_at[(r + 1) * s_n..(r + 1) * s_n + n],
            k0,
            left0: if r > 0 { grid.link0[r - 1] } else { 0 },
            right0: grid.link0[r],
            ext,
        };
        let t0 = trig_at::<W>(s_n, np, r, k0, 0);
        ch.rows(&c, 0..n, (cw, sw), &trig[t0..t0 + 2 * W * n], &mut e);
        for p in 0..N_PARAMS {
            let dz = V::splat(f[p]) * ch.d[2][SUM_OF[p]];
            dz.store(&mut dmargin[(r * N_PARAMS + p) * np + k0..]);
        }
    }
}

/// Each link's peak-strain gradient from its two ends' states.
fn link_gradients(ws: &mut Workspace, gait: &Gait) {
    let s_n = ws.rows;
    let ends = ws.ext.chunks_exact(2 * EXT);
    let grads = ws.dpeak.chunks_exact_mut(N_PARAMS);
    for ((&i, ab), g) in ws.link_cell.iter().zip(ends).zip(grads) {
        let ra = i / s_n;
        let (a, b) = ab.split_at(EXT);
        let fa = factors(gait.theta_max, ws.grid.kr[ra], s_n);
        let fb = factors(gait.theta_max, ws.grid.kr[ra + 1], s_n);
        let d: [f64; 3] = array::from_fn(|c| b[c] - a[c]);
        let inv = ws.grid.inv_rest[i] / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        for p in 0..N_PARAMS {
            let q = 3 + SUM_OF[p];
            let dd = |c: usize| fb[p] * b[q + 4 * c] - fa[p] * a[q + 4 * c];
            g[p] = inv * (d[0] * dd(0) + d[1] * dd(1) + d[2] * dd(2));
        }
    }
}

#[cfg(test)]
mod tests;
