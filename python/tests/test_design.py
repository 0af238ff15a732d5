"""``raygait.design`` agrees with ``raygait design --json``, refuses what
the command refuses, and takes the request's defaults."""

import inspect
import json

import pytest

import raygait as rg
from conftest import COWNOSE_REGIONS, cli_error, cli_json

ARGS = ("--preset", "cownose", "--fix", "nc=0.2,ns=0.2", "--delta-ratio", "0.3448",
        "--vary", "irjp_alpha=0:30", "--grid", "4", "--draws", "3")


def test_design_to_dict_equals_the_cli_json(tmp_path):
    j = cli_json("design", *ARGS, "--regions", COWNOSE_REGIONS,
                 "--out", str(tmp_path / "cli"), "--json")
    kw = dict(vary={"irjp_alpha": (0, 30)}, fix={"nc": 0.2, "ns": 0.2},
              delta_ratio=0.3448, grid=4, draws=3)
    by_file = rg.design("cownose", regions=COWNOSE_REGIONS, out=tmp_path / "py", **kw)
    in_memory = rg.design("cownose", regions=rg.Regions.from_toml(COWNOSE_REGIONS),
                          out=tmp_path / "py", **kw)
    for a in (by_file, in_memory):
        d = a.to_dict()
        assert d["skeleton_file"] == str(tmp_path / "py" / "skeleton.csv")
        d["skeleton_file"] = j["skeleton_file"]
        assert d == j
    assert (tmp_path / "py" / "history.csv").is_file()


def test_design_refuses_bad_bounds_as_the_cli_does():
    message = cli_error("design", "--preset", "cownose", "--uniform-limit", "0.05",
                        "--vary", "irjp_alpha=30:-30")
    with pytest.raises(rg.Error) as e:
        rg.design("cownose", uniform_limit=0.05, vary={"irjp_alpha": (30, -30)})
    assert str(e.value) == message


def test_design_defaults_are_the_request_defaults():
    defaults = json.loads(rg._raygait.design_defaults())
    sig = inspect.signature(rg.design).parameters
    renamed = {"speed_m_s": "speed", "frequency_hz": "frequency", "density_kg_m3": "density"}
    for name, p in sig.items():
        if p.default is inspect.Parameter.empty or name in ("regions", "fix", "bounds", "free"):
            continue
        assert p.default == defaults[renamed.get(name, name)], name
    assert "design" in rg.__all__ and "design" in dir(rg)
