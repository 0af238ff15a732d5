"""The NumPy/SciPy peers of issue 28, measured back to back with criterion.

    python scripts/peer_bench.py [--skip-criterion]

Run from the repository root with numpy and scipy installed. It times, on
the shipped cownose skeleton (data/skeletons/cownose.csv):

- simulate + strain, 100 samples per cycle, as vectorized NumPy (every
  joint of every radial at every sample as one array, peak strain per
  link), against criterion's `simulate+strain cownose 100 samples`;
- one fit of a 6-station x 100-frame track (2 cycles, period given, noise
  2% of the peak-to-peak), the same 5 x 3 grid over (Nc, Ns) with 8 phase
  shifts and linear (theta_max, delta) as raygait's screen, then SciPy
  `least_squares` (TRF, analytic Jacobian) from the 3 best grid points,
  against criterion's `fit cownose 6x100, period given`.

Then it runs those criterion benches (`cargo bench`), reads their medians
from target/criterion, and prints each ratio. A measurement, not a test:
it asserts nothing. The peer's track is made by its own model (same
gait, size and noise level as the bench's), so both fit the same problem.
"""

import argparse
import json
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

TAU = 2.0 * np.pi
STATIONS = [0.0833, 0.25, 0.4167, 0.5833, 0.75, 0.9167]


class Fin:
    """Segments (R x S, zero-length padding), roots and links of a skeleton CSV."""

    def __init__(self, path):
        rows = [l for l in Path(path).read_text().splitlines() if l and not l.startswith("#")]
        data = np.array([[float(v) for v in l.split(",")] for l in rows[1:]])
        self.R = int(data[:, 0].max())
        joints = [data[data[:, 0] == r + 1][:, 2:4] for r in range(self.R)]
        self.n = np.array([len(j) - 1 for j in joints])
        self.S = int(self.n.max())
        self.L = np.zeros((self.R, self.S))
        self.B = np.zeros((self.R, self.S))
        for r, j in enumerate(joints):
            d = np.diff(j, axis=0)
            self.L[r, : len(d)] = np.hypot(d[:, 0], d[:, 1])
            self.B[r, : len(d)] = np.arctan2(d[:, 0], d[:, 1])
        self.sb = np.sin(self.B)[:, :, None]
        self.cb = np.cos(self.B)[:, :, None]
        self.root = np.array([j[0] for j in joints])
        self.joints = joints
        m = np.minimum(self.n[:-1], self.n[1:])
        self.link = np.arange(self.S)[None, :] < m[:, None]
        rest = [np.hypot(*(joints[r][1 : m[r] + 1] - joints[r + 1][1 : m[r] + 1]).T) for r in range(self.R - 1)]
        self.rest = np.zeros((self.R - 1, self.S))
        for r, v in enumerate(rest):
            self.rest[r, : len(v)] = v
        self.rest[~self.link] = 1.0
        ys = np.concatenate([j[:, 1] for j in joints])
        self.y_min, self.chord = ys.min(), ys.max() - ys.min()

    def angles(self, g, tau):
        """theta (R x S x N) and the factors of its derivatives."""
        tm, nc, ns, delta, phase = g
        s = np.arange(1, self.S + 1)[None, :, None]
        r = np.arange(1, self.R + 1)[:, None, None]
        arg = r * TAU * nc / self.R + s * TAU * ns / self.S - TAU * (tau + phase)[None, None, :]
        return s * tm * np.sin(arg) + s * delta, s, r, arg

    def simulate(self, g, tau):
        """Joint positions (3 arrays, R x S x N) and each link's peak strain
        (the peak of the squared length first, one square root a link)."""
        theta, *_ = self.angles(g, tau)
        lct = self.L[:, :, None] * np.cos(theta)
        x = self.root[:, 0, None, None] + np.cumsum(lct * self.sb, axis=1)
        y = self.root[:, 1, None, None] + np.cumsum(lct * self.cb, axis=1)
        z = np.cumsum(self.L[:, :, None] * np.sin(theta), axis=1)
        d2 = (x[:-1] - x[1:]) ** 2 + (y[:-1] - y[1:]) ** 2 + (z[:-1] - z[1:]) ** 2
        peak = np.sqrt(d2.max(axis=-1)) / self.rest - 1.0
        return (x, y, z), np.where(self.link, peak, -np.inf)


class Margin:
    """Margin z / C at the stations and its analytic Jacobian."""

    def __init__(self, fin):
        self.fin = fin
        tips = sorted((fin.joints[r][-1, 1], r) for r in range(fin.R))
        self.w = []
        for c in STATIONS:
            y = fin.y_min + c * fin.chord
            i = next((k for k, t in enumerate(tips) if t[0] >= y), None)
            if i is None or i == 0:
                k = tips[-1 if i is None else 0][1]
                self.w.append((k, k, 0.0))
            else:
                (ya, ra), (yb, rb) = tips[i - 1], tips[i]
                self.w.append((ra, rb, (y - ya) / (yb - ya) if yb > ya else 0.0))

    def z(self, x, t, jac=False):
        tm, nc, ns, delta, phase, period = x
        f = self.fin
        tau = t / period
        theta, s, r, arg = f.angles((tm, nc, ns, delta, phase), tau)
        L = f.L[:, :, None]
        zr = (L * np.sin(theta)).sum(axis=1)
        out = np.array([(1 - w) * zr[a] + w * zr[b] for a, b, w in self.w]) / f.chord
        if not jac:
            return out
        lc = L * np.cos(theta)
        u, v = np.sin(arg), np.cos(arg)
        parts = [
            s * u,
            s * tm * v * TAU * r / f.R,
            s * tm * v * TAU * s / f.S,
            s * np.ones_like(u),
            -TAU * s * tm * v,
            s * tm * v * TAU * t[None, None, :] / period**2,
        ]
        dz = np.stack([(lc * q).sum(axis=1) for q in parts], axis=-1)
        dj = np.array([(1 - w) * dz[a] + w * dz[b] for a, b, w in self.w]) / f.chord
        return out, dj


def fit(margin, t, data, period):
    """Screen (5 x 3 x 8, linear theta and delta) then TRF from the best 3."""
    grid = np.arange(16) / 16
    theta0, delta0 = np.radians(2.0), 0.0
    found = []
    for nc in np.linspace(0.0, 2.0, 5):
        for ns in np.linspace(0.0, 1.0, 3):
            x = np.array([theta0, nc, ns, delta0, 0.0, 1.0])
            z0, dj = margin.z(x, grid, jac=True)
            for j in range(8):
                ph = j / 8
                k = np.floor(((t / period + ph) % 1.0) * 16).astype(int) % 16
                a = np.stack([dj[:, k, 0].ravel(), dj[:, k, 3].ravel()], axis=1)
                b = (data - z0[:, k]).ravel()
                step, *_ = np.linalg.lstsq(a, b, rcond=None)
                cost = np.sum((a @ step - b) ** 2)
                found.append((cost, [theta0 + step[0], nc, ns, delta0 + step[1], -ph]))
    found.sort(key=lambda c: c[0])
    lo = [0.0, 0.0, 0.0, -np.radians(10.0), -2.0]
    hi = [np.radians(10.0), 2.0, 1.0, np.radians(10.0), 2.0]

    def res(y):
        return (margin.z(np.append(y, period), t) - data).ravel()

    def jac(y):
        return margin.z(np.append(y, period), t, jac=True)[1][..., :5].reshape(-1, 5)

    best = None
    for _, x0 in found[:3]:
        x0 = np.clip(x0, lo, hi)
        sol = least_squares(res, x0, jac=jac, bounds=(lo, hi), method="trf")
        if best is None or sol.cost < best.cost:
            best = sol
    return best


def timed(f, repeat):
    f()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def criterion(bench, name):
    """Median (s) of criterion bench `name` of benches/`bench`.rs, run now."""
    subprocess.run(["cargo", "bench", "--bench", bench, "--", "--exact", name], check=True)
    est = Path("target/criterion") / name.replace("/", "_") / "new" / "estimates.json"
    return json.loads(est.read_text())["median"]["point_estimate"] * 1e-9


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--skip-criterion", action="store_true", help="time the peers only")
    a = ap.parse_args()
    fin = Fin("data/skeletons/cownose.csv")
    gait = (np.radians(1.45), 0.2, 0.2, np.radians(0.5), 0.0)
    tau = np.arange(100) / 100
    kin = timed(lambda: fin.simulate(gait, tau), 50)
    print(f"NumPy simulate + strain, cownose, 100 samples: median {kin * 1e3:.2f} ms")
    margin = Margin(fin)
    t = np.arange(100) * 2.0 / 100
    clean = margin.z(np.array([*gait[:4], 0.3, 1.0]), t)
    rng = np.random.default_rng(7)
    data = clean + rng.normal(0.0, 0.02 * np.ptp(clean), clean.shape)
    sol = fit(margin, t, data, 1.0)
    print(f"SciPy fit: theta_max {np.degrees(sol.x[0]):.3f} deg, Nc {sol.x[1]:.3f}, Ns {sol.x[2]:.3f}")
    peer_fit = timed(lambda: fit(margin, t, data, 1.0), 5)
    print(f"SciPy fit, 6 x 100, period given: median {peer_fit:.3f} s")
    if a.skip_criterion:
        return
    rust_kin = criterion("kinematics", "simulate+strain cownose 100 samples")
    rust_fit = criterion("fit", "fit cownose 6x100, period given")
    print(f"kernel: raygait {rust_kin * 1e6:.1f} us, NumPy {kin * 1e3:.2f} ms: {kin / rust_kin:.0f}x")
    print(f"fit: raygait {rust_fit * 1e3:.2f} ms, SciPy {peer_fit:.3f} s: {peer_fit / rust_fit:.0f}x")


if __name__ == "__main__":
    main()
