#!/usr/bin/env python3
"""Reference values for raygait's tensile statistics, computed independently
of raygait (no Rust code involved): NumPy for the failure detection, SciPy
for the tests. The numbers it prints are pasted into tests/it/tensile.rs.

Run from the repository root:  python3 tests/reference/tensile_reference.py
Used: Python 3.11.7, NumPy 2.4.6, SciPy 1.17.1.

1. Welch's t-test and a one-way ANOVA on small hand-made samples.
2. The shipped synthetic set data/tensile/: each record parsed here (header
   `# key: value` lines or the folder's samples.toml), strain = (d - d[0]) /
   gauge length, failure = first row after the global load peak with
   load <= 0.4 * peak, strain interpolated linearly to exactly 0.4 * peak;
   then per-region mean/SD, Welch's t-test between species and the ANOVA
   across regions within each species.
"""
import glob
import os
import sys
import tomllib

import numpy as np
import scipy
from scipy import stats

print(f"# python {sys.version.split()[0]}, numpy {np.__version__}, scipy {scipy.__version__}")

# 1. Hand-made samples.
a = [0.081, 0.094, 0.102, 0.117, 0.088, 0.109]
b = [0.142, 0.171, 0.128, 0.199, 0.156]
w = stats.ttest_ind(a, b, equal_var=False)
print(f"hand welch: t = {float(w.statistic)!r}, df = {float(w.df)!r}, p = {float(w.pvalue)!r}")
groups = [[0.072, 0.065, 0.091, 0.080], [0.095, 0.088, 0.101], [0.112, 0.125, 0.104, 0.119, 0.108]]
f = stats.f_oneway(*groups)
print(f"hand anova: F = {float(f.statistic)!r}, p = {float(f.pvalue)!r}, df = ({len(groups) - 1}, {sum(map(len, groups)) - len(groups)})")


# 2. The shipped synthetic set.
def read_record(path, sidecar):
    meta = dict(sidecar.get(os.path.basename(path), {}))
    rows = []
    header = None
    for line in open(path):
        t = line.strip()
        if not t:
            continue
        if t.startswith("#"):
            if header is None and ":" in t:
                k, v = t[1:].split(":", 1)
                if k.strip() in ("gauge_length_mm", "species", "fin", "site"):
                    meta[k.strip()] = v.strip()
            continue
        if header is None:
            header = t.split(",")
            assert header == ["time_s", "load_N", "displacement_mm"], header
            continue
        rows.append([float(x) for x in t.split(",")])
    data = np.array(rows)
    return meta, data


def failure_strain(gauge, data):
    load = data[:, 1]
    strain = (data[:, 2] - data[0, 2]) / gauge
    ip = int(np.argmax(load))  # first maximum
    thr = 0.4 * load[ip]
    after = np.nonzero(load[ip + 1:] <= thr)[0]
    i = ip + 1 + int(after[0])
    a = (load[i - 1] - thr) / (load[i - 1] - load[i])
    return strain[i - 1] + a * (strain[i] - strain[i - 1])


by_species = {}
for species in ("cownose", "atlantic"):
    folder = os.path.join("data", "tensile", species)
    sidecar = {}
    side = os.path.join(folder, "samples.toml")
    if os.path.exists(side):
        with open(side, "rb") as fh:
            for e in tomllib.load(fh)["sample"]:
                sidecar[e["file"]] = {k: str(v) for k, v in e.items() if k != "file"}
    with open(os.path.join(folder, "sites.toml"), "rb") as fh:
        site_order = [s["name"] for s in tomllib.load(fh)["site"]]
    regions = {s: [] for s in site_order}
    for path in sorted(glob.glob(os.path.join(folder, "*.csv"))):
        meta, data = read_record(path, sidecar)
        assert meta["species"] == species
        regions[meta["site"]].append(failure_strain(float(meta["gauge_length_mm"]), data))
    by_species[species] = regions
    everything = [x for s in site_order for x in regions[s]]
    print(f"{species}: n = {len(everything)}, mean = {float(np.mean(everything))!r}, sd = {float(np.std(everything, ddof=1))!r}")
    for s in site_order:
        xs = regions[s]
        print(f"  region {s}: n = {len(xs)}, mean = {float(np.mean(xs))!r}, sd = {float(np.std(xs, ddof=1))!r}")
    f = stats.f_oneway(*[regions[s] for s in site_order])
    k, n = len(site_order), len(everything)
    print(f"  anova: F = {float(f.statistic)!r}, df = ({k - 1}, {n - k}), p = {float(f.pvalue)!r}")

c = [x for v in by_species["cownose"].values() for x in v]
t = [x for v in by_species["atlantic"].values() for x in v]
w = stats.ttest_ind(c, t, equal_var=False)
print(f"welch cownose vs atlantic: t = {float(w.statistic)!r}, df = {float(w.df)!r}, p = {float(w.pvalue)!r}")
