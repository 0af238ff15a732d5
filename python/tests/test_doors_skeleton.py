"""The Python door agrees with the CLI for limits, rigidity and irjp: each
to_dict() equals the command's ``--json`` on inputs synthesized here (not
shipped), and the signature defaults are the request's own."""

import inspect
import json

import pytest

import raygait as rg
from conftest import cli, cli_json


def ok(*args: str) -> None:
    done = cli(*args)
    assert done.returncode == 0, done.stderr


@pytest.fixture
def unshipped(tmp_path):
    """A synthetic skeleton that no file of the checkout holds."""
    path = tmp_path / "fin.csv"
    ok("skeleton", "synth", "--preset", "cownose", "--radials", "24",
       "--span", "240", "--irjp-alpha", "12", "--out", str(path))
    return path


def test_limits_to_dict_equals_the_cli_json(tmp_path):
    ok("limits", "synth", "--out", str(tmp_path / "tensile"))
    tests = [tmp_path / "tensile" / s for s in ("cownose", "atlantic")]
    sites = [t / "sites.toml" for t in tests]
    regions = tmp_path / "regions.toml"
    a = rg.limits(tests, sites, out_file=regions, no_plots=True)
    j = cli_json("limits", "--tests", *map(str, tests), "--sites", *map(str, sites),
                 "--out-file", str(regions), "--no-plots", "--json")
    assert a.to_dict() == j
    assert len(a["species"]) == 2
    assert (tmp_path / "regions_cownose.toml").is_file()
    assert any(n.startswith("wrote ") for n in a.notes)


def test_rigidity_to_dict_equals_the_cli_json(tmp_path):
    ok("rigidity", "synth", "--out", str(tmp_path))
    flat, deformed = tmp_path / "cownose_flat.csv", tmp_path / "cownose_deformed.csv"
    a = rg.rigidity(flat, deformed, radial=9, align="yaw", tolerance=1.5)
    j = cli_json("rigidity", "--flat", str(flat), "--deformed", str(deformed),
                 "--radial", "9", "--align", "yaw", "--tolerance", "1.5", "--json")
    assert a.to_dict() == j
    assert [r["radial"] for r in a["radials"]] == [9]


def test_irjp_to_dict_equals_the_cli_json(unshipped, tmp_path):
    out = tmp_path / "turned.csv"
    a = rg.irjp(unshipped, out_file=out, alpha_deg=-0.5, spacing=1.02,
                slide=[(12, 3, 0.3)])
    written = out.read_text()
    j = cli_json("irjp", "--skeleton", str(unshipped), "--alpha", "-0.5",
                 "--spacing", "1.02", "--slide", "12:3:0.3", "--out-file", str(out), "--json")
    assert a.to_dict() == j
    assert out.read_text() == written
    assert rg.Skeleton.from_csv(out).radials == 24 == a["radials"]


def test_irjp_refuses_a_bad_slide(unshipped, tmp_path):
    with pytest.raises(rg.Error, match="only joints"):
        rg.irjp(unshipped, out_file=tmp_path / "x.csv", slide=[(5, 0, 0.3)])


@pytest.mark.parametrize("kind, fn, renamed", [
    ("limits", rg.limits, {}),
    ("rigidity", rg.rigidity, {}),
    ("irjp", rg.irjp, {"alpha_deg": "alpha"}),
])
def test_python_defaults_are_the_request_defaults(kind, fn, renamed):
    defaults = json.loads(rg._raygait.request_defaults(kind))
    sig = inspect.signature(fn).parameters
    keyword = [n for n, p in sig.items() if p.default is not inspect.Parameter.empty]
    assert len(keyword) >= 5
    for name in keyword:
        got = sig[name].default
        if isinstance(got, tuple):
            got = list(got)
        assert got == defaults[renamed.get(name, name)], name


def test_the_new_questions_are_public():
    for name in ("limits", "rigidity", "irjp"):
        assert name in rg.__all__ and name in dir(rg)
