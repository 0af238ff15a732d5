"""The Python door agrees with the CLI: to_dict() of hydro, fit and maxamp
(and feasible_probability's object) equals the command's ``--json`` on a
skeleton that is not shipped, the signature defaults are the request's
own, and dir(raygait) lists the public names."""

import inspect
import json
import math

import pytest

import raygait as rg
from conftest import COWNOSE_REGIONS, cli, cli_json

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


def test_a_drag_producing_gait_has_no_efficiency_in_python(unshipped):
    # A wave running toward the body (Nc = -1) at 5 m/s makes drag: mean
    # thrust below zero, so the Froude efficiency is None, as the CLI's
    # JSON has null; at 0.5 m/s the same gait makes thrust, and the
    # efficiency is thrust * speed / power.
    skel = rg.Skeleton.from_csv(unshipped)
    gait = dict(GAIT, nc=-1.0)
    drag = rg.hydro(skel, gait, speed_m_s=5.0, frequency_hz=1.0).to_dict()
    assert drag["thrust_n"] < 0.0 < drag["power_w"]
    assert drag["efficiency"] is None
    args = ["--theta-max", "1.45", "--nc", "-1", "--ns", "0.2", "--delta", "0.5"]
    j = cli_json("hydro", "--skeleton", str(unshipped), *args, "--speed", "5",
                 "--frequency", "1", "--json")
    assert j["efficiency"] is None and j == drag
    slow = rg.hydro(skel, gait, speed_m_s=0.5, frequency_hz=1.0).to_dict()
    assert slow["thrust_n"] > 0.0
    assert slow["efficiency"] == pytest.approx(slow["thrust_n"] * 0.5 / slow["power_w"],
                                               rel=1e-14)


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


@pytest.fixture
def unshipped_track(unshipped, tmp_path):
    """A noisy synthetic track of a known gait on the unshipped skeleton."""
    path = tmp_path / "track.csv"
    done = cli("track", "synth", "--skeleton", str(unshipped), "--theta-max", "1.3",
               "--nc", "0.35", "--ns", "0.15", "--delta", "0.2", "--frames", "60",
               "--noise", "0.05", "--out-file", str(path))
    assert done.returncode == 0, done.stderr
    return path


def test_fit_to_dict_equals_the_cli_json(unshipped, unshipped_track):
    skel = rg.Skeleton.from_csv(unshipped)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    f = rg.fit(skel, str(unshipped_track), regions, period_s=1.0, fix={"phase": 0.0},
               starts=2, ci="profile")
    j = cli_json("fit", "--skeleton", str(unshipped), "--track", str(unshipped_track),
                 "--regions", COWNOSE_REGIONS, "--period", "1", "--fix", "phase=0",
                 "--starts", "2", "--ci", "profile", "--json")
    assert f.to_dict() == j
    assert abs(f.gait.nc - 0.35) < 0.05


def test_maxamp_to_dict_equals_the_cli_json(unshipped):
    skel = rg.Skeleton.from_csv(unshipped)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    best = rg.maxamp(skel, regions, fix={"nc": 0.3, "ns": 0.1}, delta_ratio=0.2,
                     level=0.5, target="station:0.5", steps=48)
    j = cli_json("maxamp", "--skeleton", str(unshipped), "--regions", COWNOSE_REGIONS,
                 "--fix", "nc=0.3,ns=0.1", "--delta-ratio", "0.2", "--level", "0.5",
                 "--target", "station:0.5", "--steps", "48", "--json")
    assert best.to_dict() == j
    assert best.status == "solved"


def test_maxamp_headroom_of_a_fit_equals_the_cli_on_its_json(unshipped, unshipped_track,
                                                               tmp_path):
    skel = rg.Skeleton.from_csv(unshipped)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    f = rg.fit(skel, str(unshipped_track), period_s=1.0, fix={"phase": 0.0}, starts=2)
    fit_file = tmp_path / "fit.json"
    fit_file.write_text(json.dumps(f.to_dict()))
    a = rg.maxamp(skel, regions, gait=f, confidence=0.9)
    j = cli_json("maxamp", "--skeleton", str(unshipped), "--regions", COWNOSE_REGIONS,
                 "--gait", str(fit_file), "--confidence", "0.9", "--json")
    assert a.to_dict() == j
    d = a.to_dict()
    assert d["headroom_percent"] == pytest.approx(
        100 * (d["amplitude_mm"] / d["given_amplitude_mm"] - 1), rel=1e-12)
    by_file = rg.maxamp(skel, regions, gait=fit_file, confidence=0.9)
    assert by_file.to_dict() == j


def test_fit_and_maxamp_defaults_are_the_request_defaults():
    fit = json.loads(rg._raygait.request_defaults("fit"))
    sig = inspect.signature(rg.fit).parameters
    for name in ("level", "loss", "likelihood_weights", "ci", "boot", "seed", "starts",
                 "max_iters"):
        assert sig[name].default == fit[name], name
    assert sig["loss_scale_mm"].default is None and fit["loss_scale"] is None
    assert sig["period_s"].default is None and fit["period"] is None
    best = json.loads(rg._raygait.request_defaults("maxamp"))
    sig = inspect.signature(rg.maxamp).parameters
    for name in ("level", "target", "objective", "delta_ratio", "confidence", "steps"):
        assert sig[name].default == best[name], name
    for py, key in (("speed_m_s", "speed"), ("frequency_hz", "frequency"),
                    ("density_kg_m3", "density"), ("gait", "gait")):
        assert sig[py].default is None and best[key] is None, py


def test_feasible_probability_of_a_fit_equals_the_cli_on_its_json(unshipped, unshipped_track,
                                                                  tmp_path):
    skel = rg.Skeleton.from_csv(unshipped)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    f = rg.fit(skel, str(unshipped_track), period_s=1.0, fix={"phase": 0.0}, starts=2)
    fit_file = tmp_path / "fit.json"
    fit_file.write_text(json.dumps(f.to_dict()))
    p = rg.feasible_probability(skel, f, regions, steps=64)
    j = cli_json("simulate", "--skeleton", str(unshipped), "--regions", COWNOSE_REGIONS,
                 "--gait", str(fit_file), "--steps", "64", "--json")
    assert p == j["feasibility"]
    assert 0.0 <= p["feasible_probability"] <= 1.0
    exact = rg.feasible_probability(skel, f.gait, regions, steps=64)
    # The fitted gait taken as exact: no gait dimension is sampled, and with
    # one Normal failure strain per region, independent across regions, the
    # fin holds when every region does.
    assert (exact["method"], exact["sampled_dimensions"]) == ("exact", 0)
    assert p["sampled_dimensions"] > 0
    assert exact["feasible_probability"] == pytest.approx(
        math.prod(r["holds_probability"] for r in exact["regions"]), rel=1e-9)


def test_hydro_of_a_fit_equals_the_hydro_of_its_file(unshipped, unshipped_track, tmp_path):
    skel = rg.Skeleton.from_csv(unshipped)
    f = rg.fit(skel, str(unshipped_track), period_s=1.0, fix={"phase": 0.0}, starts=2)
    fit_file = tmp_path / "fit.json"
    fit_file.write_text(json.dumps(f.to_dict()))
    by_fit = rg.hydro(skel, f, speed_m_s=0.6, frequency_hz=1.3)
    by_file = rg.hydro(skel, fit_file, speed_m_s=0.6, frequency_hz=1.3)
    assert by_fit.to_dict() == by_file.to_dict()
