"""The Python door agrees with the CLI for the envelope and the Pareto front,
on a skeleton that is not shipped: envelope's to_dict() equals
``raygait envelope --json`` (what its envelope.json holds), Envelope.load
reads that file back, pareto's to_dict() equals ``raygait hydro pareto
--json``, and the signature defaults are the requests' own."""

import inspect
import json

import pytest

import raygait as rg
from conftest import COWNOSE_REGIONS, cli, cli_json

FLOW_ARGS = ["--speed", "0.6", "--frequency", "1.3"]


@pytest.fixture
def unshipped(tmp_path):
    """A synthetic skeleton that no file of the checkout holds."""
    path = tmp_path / "fin.csv"
    done = cli("skeleton", "synth", "--preset", "cownose", "--radials", "24",
               "--span", "240", "--irjp-alpha", "12", "--out", str(path))
    assert done.returncode == 0, done.stderr
    return path


def test_envelope_to_dict_equals_the_cli_json_and_its_file(unshipped, tmp_path):
    skel, regions = rg.Skeleton.from_csv(unshipped), rg.Regions.from_toml(COWNOSE_REGIONS)
    env = rg.envelope(skel, regions, x=("nc", 0, 1, 3), y=("delta_deg", 0, 1, 2),
                      fix={"ns": 0.2}, objective="thrust", speed_m_s=0.6,
                      frequency_hz=1.3, steps=32)
    out = tmp_path / "env"
    j = cli_json("envelope", "--skeleton", str(unshipped), "--regions", COWNOSE_REGIONS,
                 "--x", "nc:0:1:3", "--y", "delta:0:1:2", "--fix", "ns=0.2",
                 "--objective", "thrust", *FLOW_ARGS, "--steps", "32",
                 "--out", str(out), "--json")
    assert env.to_dict() == j
    assert j["config"]["objective"] == "thrust"
    loaded = rg.Envelope.load(out / "envelope.json")
    assert loaded.to_dict() == j
    assert loaded.query(nc=0.5, delta_deg=0.5) == env.query(nc=0.5, delta_deg=0.5)


def test_envelope_keeps_a_gait_s_inputs_as_the_cli_does(unshipped, tmp_path):
    skel, regions = rg.Skeleton.from_csv(unshipped), rg.Regions.from_toml(COWNOSE_REGIONS)
    gait = rg.Gait(theta_max_deg=1.2, nc=0.4, ns=0.2, delta_deg=0.3, phase=0.25)
    gait_file = tmp_path / "gait.json"
    gait_file.write_text(json.dumps(gait.to_dict()))
    env = rg.envelope(skel, regions, x=("nc", 0, 1, 2), y=("ns", 0, 0.5, 2), gait=gait,
                      steps=32)
    j = cli_json("envelope", "--skeleton", str(unshipped), "--regions", COWNOSE_REGIONS,
                 "--x", "nc:0:1:2", "--y", "ns:0:0.5:2", "--gait", str(gait_file),
                 "--steps", "32", "--out", str(tmp_path / "env"), "--json")
    assert env.to_dict() == j
    assert j["config"]["delta_ratio"] == 0.3 / 1.2
    assert j["config"]["fixed"]["phase"] == 0.25


def test_envelope_query_takes_a_value_demand(unshipped):
    skel, regions = rg.Skeleton.from_csv(unshipped), rg.Regions.from_toml(COWNOSE_REGIONS)
    env = rg.envelope(skel, regions, x=("nc", 0, 1, 3), y=("ns", 0, 1, 3),
                      fix={"delta_deg": 0.5}, steps=32)
    by_value = env.query(value=20.0)
    assert by_value == env.query(amplitude_mm=20.0)
    with pytest.raises(rg.Error, match="one demand"):
        env.query(value=20.0, amplitude_mm=20.0)


def test_pareto_to_dict_equals_the_cli_json(unshipped, tmp_path):
    skel, regions = rg.Skeleton.from_csv(unshipped), rg.Regions.from_toml(COWNOSE_REGIONS)
    front = rg.pareto(skel, regions, speed_m_s=0.6, frequency_hz=1.3, fix={"delta_deg": 0},
                      bounds={"nc": (0, 1)}, points=3, steps=32)
    done = cli("hydro", "pareto", "--skeleton", str(unshipped), "--regions",
               COWNOSE_REGIONS, *FLOW_ARGS, "--fix", "delta=0", "--bounds", "nc=0:1",
               "--points", "3", "--steps", "32", "--out", str(tmp_path / "front"), "--json")
    assert done.returncode == 0, done.stderr
    j = json.loads(done.stdout)
    assert front.to_dict() == j
    assert front["table1"] is None
    # The run's warnings are the CLI's (Python writes no file: no `wrote`).
    assert front.notes == [l for l in done.stderr.splitlines() if l.startswith("warning: ")]


def test_python_defaults_are_the_envelope_and_pareto_request_defaults():
    defaults = json.loads(rg._raygait.request_defaults("envelope"))
    sig = inspect.signature(rg.envelope).parameters
    for name in ("delta_ratio", "level", "target", "objective", "species",
                 "contour_theta_max", "steps", "scan_step", "theta_tol", "threads"):
        assert sig[name].default == defaults[name], name
    for axis in ("x", "y"):
        name, lo, hi, n = sig[axis].default
        assert {"param": name, "from": lo, "to": hi, "n": n} == defaults[axis], axis
    assert sig["density_kg_m3"].default is None and defaults["density"] is None
    assert sig["gait"].default is None and defaults["gait"] is None
    defaults = json.loads(rg._raygait.request_defaults("pareto"))
    sig = inspect.signature(rg.pareto).parameters
    for name in ("delta_ratio", "level", "points", "steps"):
        assert sig[name].default == defaults[name], name
    assert defaults["fix"] == {} and defaults["bounds"] == {} and defaults["free"] == []


def test_envelope_and_pareto_are_public():
    assert {"envelope", "pareto", "Envelope"} <= set(rg.__all__)
