#!/usr/bin/env python3
"""Reference maximum-likelihood fits of the failure-strain laws, computed with
SciPy and no raygait code, for the test `limits_fits_match_scipy_on_the_shipped_records`
(tests/it/tensile.rs), which compares `raygait limits --json` with the file this
writes.

Remake, from the repository root:
    python3 -m venv /tmp/venv-fits && /tmp/venv-fits/bin/pip install numpy scipy
    /tmp/venv-fits/bin/python scripts/distribution_fits.py > tests/reference/distribution_fits.csv
Made with: Python 3.11.7, NumPy 2.4.6, SciPy 1.17.1.

For each shipped tensile record (data/tensile/<species>/*.csv) the failure
strain is found as tests/reference/tensile_reference.py does: strain =
(d - d[0]) / gauge length, failure = the first row after the global load
peak with load <= 0.4 * peak, the strain interpolated linearly to exactly
0.4 * peak. Per region of each species, each law is fitted by SciPy:
- normal: stats.norm.fit(x) -> (mu, sigma);
- lognormal: stats.lognorm.fit(x, floc=0) -> (s, 0, scale), param_1 =
  ln(scale) (mu of ln x), param_2 = s (sigma of ln x);
- weibull: stats.weibull_min.fit(x, floc=0) -> (c, 0, scale), param_1 = c,
  param_2 = scale;
and log_likelihood = sum of the law's logpdf at x.
Columns: species,region,n,distribution,param_1,param_2,log_likelihood.
"""
import glob
import os
import tomllib

import numpy as np
from scipy import stats


def read_record(path, sidecar):
    meta = dict(sidecar.get(os.path.basename(path), {}))
    rows, header = [], None
    for line in open(path):
        t = line.strip()
        if not t:
            continue
        if t.startswith("#"):
            if header is None and ":" in t:
                k, v = t[1:].split(":", 1)
                meta[k.strip()] = v.strip()
            continue
        if header is None:
            header = t.split(",")
            assert header == ["time_s", "load_N", "displacement_mm"], header
            continue
        rows.append([float(x) for x in t.split(",")])
    return meta, np.array(rows)


def failure_strain(gauge, data):
    load = data[:, 1]
    strain = (data[:, 2] - data[0, 2]) / gauge
    ip = int(np.argmax(load))
    thr = 0.4 * load[ip]
    i = ip + 1 + int(np.nonzero(load[ip + 1:] <= thr)[0][0])
    a = (load[i - 1] - thr) / (load[i - 1] - load[i])
    return strain[i - 1] + a * (strain[i] - strain[i - 1])


print("species,region,n,distribution,param_1,param_2,log_likelihood")
for species in ("cownose", "atlantic"):
    folder = os.path.join("data", "tensile", species)
    with open(os.path.join(folder, "sites.toml"), "rb") as fh:
        order = [s["name"] for s in tomllib.load(fh)["site"]]
    sidecar = {}
    side = os.path.join(folder, "samples.toml")
    if os.path.exists(side):
        with open(side, "rb") as fh:
            for e in tomllib.load(fh)["sample"]:
                sidecar[e["file"]] = {k: str(v) for k, v in e.items() if k != "file"}
    regions = {s: [] for s in order}
    for path in sorted(glob.glob(os.path.join(folder, "*.csv"))):
        meta, data = read_record(path, sidecar)
        assert meta["species"] == species, path
        regions[meta["site"]].append(failure_strain(float(meta["gauge_length_mm"]), data))
    for site in order:
        x = np.array(regions[site])
        mu, sigma = stats.norm.fit(x)
        s, _, scale = stats.lognorm.fit(x, floc=0)
        c, _, wscale = stats.weibull_min.fit(x, floc=0)
        rows = [
            ("normal", mu, sigma, stats.norm.logpdf(x, mu, sigma).sum()),
            ("lognormal", np.log(scale), s, stats.lognorm.logpdf(x, s, 0, scale).sum()),
            ("weibull", c, wscale, stats.weibull_min.logpdf(x, c, 0, wscale).sum()),
        ]
        for name, p1, p2, ll in rows:
            print(f"{species},{site},{len(x)},{name},{float(p1)!r},{float(p2)!r},{float(ll)!r}")
