"""The Python door agrees with the CLI on the sensitivity studies:
sensitivity_local, sobol and morris give to_dict() equal to
``raygait sensitivity local|sobol|morris --json`` on a skeleton that is not
shipped, a gait left out is Table 1's cownose gait as on the command line,
and the signature defaults are the requests' own."""

import inspect
import json

import pytest

import raygait as rg
from conftest import COWNOSE_REGIONS, cli, cli_json


@pytest.fixture
def unshipped(tmp_path):
    """A synthetic skeleton that no file of the checkout holds."""
    path = tmp_path / "fin.csv"
    done = cli("skeleton", "synth", "--preset", "cownose", "--radials", "16",
               "--span", "220", "--irjp-alpha", "14", "--out", str(path))
    assert done.returncode == 0, done.stderr
    return path


def test_sensitivity_local_to_dict_equals_the_cli_json(unshipped):
    skel = rg.Skeleton.from_csv(unshipped)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    a = rg.sensitivity_local(skel, regions=regions, level=1, steps=24,
                             pivot=(0.2, 0.5), objective="mean")
    j = cli_json("sensitivity", "local", "--skeleton", str(unshipped),
                 "--regions", COWNOSE_REGIONS, "--level", "1", "--steps", "24",
                 "--pivot", "0.2,0.5", "--objective", "mean", "--json")
    assert a.to_dict() == j
    assert "max_amplitude" in j


def test_sensitivity_local_takes_the_gait_as_inputs_or_a_gait(unshipped):
    skel = rg.Skeleton.from_csv(unshipped)
    by_inputs = rg.sensitivity_local(skel, theta_max_deg=1.2, delta_deg=0.7, steps=24)
    by_gait = rg.sensitivity_local(
        skel, rg.Gait(theta_max_deg=1.2, nc=0.2, ns=0.2, delta_deg=0.7), steps=24)
    j = cli_json("sensitivity", "local", "--skeleton", str(unshipped),
                 "--theta-max", "1.2", "--delta", "0.7", "--steps", "24", "--json")
    assert by_inputs.to_dict() == j
    assert by_gait.to_dict() == j


def test_sobol_to_dict_equals_the_cli_json(unshipped):
    skel = rg.Skeleton.from_csv(unshipped)
    a = rg.sobol(skel, range={"theta_max": (1, 2), "nc": (0, 1)}, ns=0.3,
                 samples=8, bootstrap=20, confidence=0.9, seed=3, steps=24)
    j = cli_json("sensitivity", "sobol", "--skeleton", str(unshipped),
                 "--range", "theta_max=1:2,nc=0:1", "--ns", "0.3", "--samples", "8",
                 "--bootstrap", "20", "--confidence", "0.9", "--seed", "3",
                 "--steps", "24", "--json")
    assert a.to_dict() == j
    assert a["evaluations"] == 8 * (2 + 2)


def test_morris_to_dict_equals_the_cli_json(unshipped):
    skel = rg.Skeleton.from_csv(unshipped)
    a = rg.morris(skel, range="nc=0:1,alpha=-1:1", output="edge_displacement",
                  trajectories=3, levels=6, seed=2, steps=24)
    j = cli_json("sensitivity", "morris", "--skeleton", str(unshipped),
                 "--range", "nc=0:1,alpha=-1:1", "--output", "edge-displacement",
                 "--trajectories", "3", "--levels", "6", "--seed", "2",
                 "--steps", "24", "--json")
    assert a.to_dict() == j
    assert j["output_unit"] == "mm"


def test_a_global_study_takes_a_skeleton_or_a_preset_not_both(unshipped):
    skel = rg.Skeleton.from_csv(unshipped)
    with pytest.raises(rg.Error, match="exactly one"):
        rg.morris(skel, preset="cownose", range="nc=0:1", trajectories=2)


@pytest.mark.parametrize("kind,function", [
    ("sensitivity", rg.sensitivity_local),
    ("sobol", rg.sobol),
    ("morris", rg.morris),
])
def test_python_defaults_are_the_sensitivity_request_defaults(kind, function):
    defaults = json.loads(rg._raygait.request_defaults(kind))
    sig = inspect.signature(function).parameters
    gait_inputs = {"theta_max_deg": "theta_max", "nc": "nc", "ns": "ns",
                   "delta_deg": "delta", "phase": "phase"}
    checked = 0
    for name, p in sig.items():
        if p.default is inspect.Parameter.empty or name in ("skel", "gait", "regions"):
            continue
        key = gait_inputs.get(name, name)
        assert key in defaults, name
        assert p.default == defaults[key], name
        checked += 1
    assert checked >= 9
