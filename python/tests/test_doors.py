"""The Python door agrees with the CLI: hydro's to_dict() equals
``raygait hydro --json`` on a skeleton that is not shipped, the signature
defaults are the request's own, and dir(raygait) lists the public names."""

import inspect
import json

import pytest

import raygait as rg
from conftest import cli, cli_json

GAIT = dict(theta_max_deg=1.45, nc=0.2, ns=0.2, delta_deg=0.5, phase=0.0)
GAIT_ARGS = ["--theta-max", "1.45", "--nc", "0.2", "--ns", "0.2", "--delta", "0.5"]


@pytest.fixture
def unshipped(tmp_path):
    """A synthetic skeleton that no file of the checkout holds."""
    path = tmp_path / "fin.csv"
    done = cli("skeleton", "synth", "--preset", "cownose", "--radials", "24",
               "--span", "240", "--irjp-alpha", "12", "--out", str(path))
    assert done.returncode == 0, done.stderr
    return path


def test_hydro_to_dict_equals_the_cli_json(unshipped):
    skel = rg.Skeleton.from_csv(unshipped)
    a = rg.hydro(skel, rg.Gait(**GAIT), speed_m_s=0.6, frequency_hz=1.3, strips=12)
    j = cli_json("hydro", "--skeleton", str(unshipped), *GAIT_ARGS, "--speed", "0.6",
                 "--frequency", "1.3", "--strips", "12", "--json")
    assert a.to_dict() == j
    assert a["thrust_n"] == j["thrust_n"]


def test_hydro_takes_a_gait_file_and_a_mapping(unshipped, tmp_path):
    skel = rg.Skeleton.from_csv(unshipped)
    gait_file = tmp_path / "gait.json"
    gait_file.write_text(json.dumps(GAIT))
    by_file = rg.hydro(skel, gait_file, speed_m_s=0.6, frequency_hz=1.3)
    by_map = rg.hydro(skel, GAIT, speed_m_s=0.6, frequency_hz=1.3)
    assert by_file.to_dict() == by_map.to_dict()


def test_hydro_refuses_a_bad_flow(unshipped):
    skel = rg.Skeleton.from_csv(unshipped)
    with pytest.raises(rg.Error, match="speed"):
        rg.hydro(skel, rg.Gait(**GAIT), speed_m_s=-1.0, frequency_hz=1.3)


def test_python_defaults_are_the_request_defaults():
    defaults = json.loads(rg._raygait.request_defaults("hydro"))
    sig = inspect.signature(rg.hydro).parameters
    for name in ("strips", "steps", "harmonics", "gradient"):
        assert sig[name].default == defaults[name], name
    assert sig["density_kg_m3"].default is None and defaults["density"] is None


def test_dir_lists_the_public_names_only():
    names = dir(rg)
    assert names == sorted(rg.__all__) or set(names) == set(rg.__all__)
    for private in ("Any", "Callable", "Mapping", "json", "os"):
        assert private not in names
    assert "hydro" in rg.__all__ and "Answer" in rg.__all__
