"""maxamp and envelope against the CLI; the Dask example of docs/python.md."""

import json
import re

import numpy as np
import pytest

import raygait as rg
from conftest import ROOT, COWNOSE, COWNOSE_REGIONS, cli, cli_error, cli_json

AXES = dict(x=("nc", 0, 2, 5), y=("ns", 0, 1, 3))
AXES_ARGS = ["--x", "nc:0:2:5", "--y", "ns:0:1:3"]


@pytest.fixture(scope="module")
def fin():
    return rg.Skeleton.from_csv(COWNOSE), rg.Regions.from_toml(COWNOSE_REGIONS)


@pytest.fixture(scope="module")
def swept(fin, tmp_path_factory):
    """The same small envelope from Python and from the CLI (its file)."""
    out = tmp_path_factory.mktemp("envelope")
    done = cli("envelope", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS, *AXES_ARGS,
               "--fix", "delta=0.5", "--out", str(out))
    assert done.returncode == 0, done.stderr
    file = out / "envelope.json"
    env = rg.envelope(*fin, **AXES, fix={"delta_deg": 0.5})
    return env, file


def test_maxamp_matches_cli(fin):
    best = rg.maxamp(*fin, fix={"nc": 0.2, "ns": 0.2, "delta_deg": 0.5})
    want = cli_json("maxamp", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS,
                    "--fix", "nc=0.2,ns=0.2,delta=0.5", "--json")
    assert best.to_dict() == want
    assert best.amplitude_mm == want["amplitude_mm"]
    assert best.binding_region == want["binding_region"]
    assert best.status == want["status"]
    assert best.gait.theta_max_deg == want["theta_max_deg"]
    assert (best.gait.nc, best.gait.ns, best.gait.delta_deg) == (0.2, 0.2, want["delta_deg"])


def test_envelope_is_the_cli_envelope_file(swept):
    env, file = swept
    want = json.loads(file.read_text())
    assert env.to_dict() == want
    theta = env.theta_max_deg
    assert theta.shape == (3, 5) and theta.dtype == np.float64 and theta.flags["C_CONTIGUOUS"]
    assert env.amplitude_mm.shape == (3, 5)
    for cell in want["cells"]:
        j, i = divmod(cell["k"], 5)
        v = cell["theta_max_deg"]
        assert (np.isnan(theta[j, i]) if v is None else theta[j, i] == v)
    name, xs = env.x
    assert name == "nc"
    np.testing.assert_allclose(xs, [0, 0.5, 1, 1.5, 2])


def test_envelope_query_matches_cli(swept, tmp_path):
    env, file = swept
    assert env.query(nc=0.6, ns=0.2) == cli_json(
        "envelope", "query", str(file), "--nc", "0.6", "--ns", "0.2", "--json")
    assert env.query(nc=0.6, ns=0.2, theta_max_deg=1.0) == cli_json(
        "envelope", "query", str(file), "--nc", "0.6", "--ns", "0.2", "--theta-max", "1", "--json")
    assert env.query(amplitude_mm=20.0) == cli_json(
        "envelope", "query", str(file), "--amplitude", "20", "--json")
    saved = tmp_path / "saved.json"
    env.save(str(saved))
    assert json.loads(saved.read_text()) == json.loads(file.read_text())


def test_envelope_query_errors(swept):
    env, file = swept
    with pytest.raises(rg.Error) as e:
        env.query(nc=5.0, ns=0.2)
    assert str(e.value) == cli_error("envelope", "query", str(file), "--nc", "5", "--ns", "0.2")
    with pytest.raises(rg.Error, match="not an axis"):
        env.query(delta_deg=0.5, nc=0.2)
    with pytest.raises(rg.Error) as e:
        env.query(nc=0.2)
    assert str(e.value) == cli_error("envelope", "query", str(file), "--nc", "0.2")


def test_envelope_progress_runs_on_worker_threads_without_the_gil(fin):
    """The callback takes the GIL from the worker threads: this finishes
    only because the sweep released it."""
    seen = []
    env = rg.envelope(*fin, x=("nc", 0, 1, 3), y=("ns", 0, 1, 2), fix={"delta_deg": 0.5},
                      threads=2, progress=lambda done, total: seen.append((done, total)))
    assert sorted(seen) == [(n, 6) for n in range(1, 7)]
    assert env.theta_max_deg.shape == (2, 3)

    def stop(done, total):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        rg.envelope(*fin, x=("nc", 0, 1, 3), y=("ns", 0, 1, 2), threads=1, progress=stop)


def test_bad_spaces_raise_the_cli_message(fin):
    with pytest.raises(rg.Error) as e:
        rg.maxamp(*fin, fix={"amplitude": 1.0})
    assert str(e.value) == cli_error("maxamp", "--skeleton", COWNOSE, "--regions",
                                     COWNOSE_REGIONS, "--fix", "amplitude=1")
    with pytest.raises(rg.Error) as e:
        rg.envelope(*fin, x=("nc", 0, 1, 3), y=("nc", 0, 1, 2))
    assert str(e.value) == cli_error("envelope", "--skeleton", COWNOSE, "--regions",
                                     COWNOSE_REGIONS, "--x", "nc:0:1:3", "--y", "nc:0:1:2")
    with pytest.raises(rg.Error):
        rg.maxamp(*fin, target="fin tip")


def docs_example(marker):
    """The python code block after `marker` in docs/python.md."""
    text = (ROOT / "docs" / "python.md").read_text()
    m = re.search(re.escape(marker) + r".*?```python\n(.*?)```", text, re.S)
    assert m, f"docs/python.md has no example after {marker}"
    return m.group(1)


def test_dask_example_of_the_docs():
    pytest.importorskip("dask.bag")
    scope = {}
    exec(docs_example("<!-- example: dask -->"), scope)
    results = scope["results"]
    for path, best in results:
        skel = rg.Skeleton.from_csv(path)
        one = rg.maxamp(skel, rg.Regions.from_toml(COWNOSE_REGIONS),
                        fix={"nc": 0.2, "ns": 0.2, "delta_deg": 0.5})
        assert best == one.to_dict()
