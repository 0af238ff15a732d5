"""Skeleton, Gait, simulate, Regions and verdict against the CLI."""

import csv

import numpy as np
import pytest

import raygait as rg
from conftest import COWNOSE, COWNOSE_REGIONS, ATLANTIC, cli, cli_error, cli_json

GAIT = dict(theta_max_deg=1.45, nc=0.2, ns=0.2, delta_deg=0.5, phase=0.0)
GAIT_ARGS = ["--theta-max", "1.45", "--nc", "0.2", "--ns", "0.2", "--delta", "0.5"]


def assert_array(a, shape):
    assert isinstance(a, np.ndarray)
    assert a.shape == shape
    assert a.dtype == np.float64
    assert a.flags["C_CONTIGUOUS"]


def read_csv_rows(path):
    with open(path, newline="") as f:
        rows = [r for r in f if not r.startswith("#")]
    return list(csv.DictReader(rows))


def test_skeleton_properties_match_the_cli_summary():
    skel = rg.Skeleton.from_csv(COWNOSE)
    j = cli_json("simulate", "--skeleton", COWNOSE, *GAIT_ARGS, "--json")
    assert skel.radials == j["radials"]
    assert skel.max_segments == j["max_segments"]
    assert skel.chord_mm == j["chord_mm"]
    assert skel.span_mm == j["span_mm"]
    assert skel.n_links == j["links"]


def test_joints_are_the_rows_of_the_file():
    skel = rg.Skeleton.from_csv(COWNOSE)
    rows = read_csv_rows(COWNOSE)
    want = sorted((int(r["radial"]), int(r["joint"]), float(r["x"]), float(r["y"])) for r in rows)
    assert_array(skel.joints, (len(rows), 5))
    got = [(int(a), int(b), x, y) for a, b, x, y in skel.joints[:, :4]]
    assert got == want
    assert np.all(skel.joints[:, 4] == 0.0)


def test_synth_skeletons_are_the_shipped_ones():
    for name, path in [
        ("reconstructed_cownose", COWNOSE),
        ("cownose", "data/skeletons/legacy_cownose.csv"),
    ]:
        shipped = rg.Skeleton.from_csv(path)
        made = rg.Skeleton.synth(name)
        assert made.radials == shipped.radials
        np.testing.assert_allclose(made.joints, shipped.joints, atol=1e-3)
    with pytest.raises(rg.Error, match="reconstructed_cownose"):
        rg.Skeleton.synth("manta")


def test_simulate_matches_cli_summary_and_tables(tmp_path):
    skel = rg.Skeleton.from_csv(COWNOSE)
    sim = rg.simulate(skel, rg.Gait(**GAIT), steps=40)
    links_csv, pos_csv = tmp_path / "links.csv", tmp_path / "pos.csv"
    j = cli_json(
        "simulate", "--skeleton", COWNOSE, *GAIT_ARGS, "--steps", "40", "--json",
        "--links-csv", str(links_csv), "--positions-csv", str(pos_csv),
    )
    assert sim.to_dict() == j
    assert sim.margin_amplitude_mm == j["margin_amplitude_mm"]
    assert sim.up_down_ratio == j["up_down_ratio"]
    assert sim.peak_strain.max() == j["peak_strain"]
    links = read_csv_rows(links_csv)
    assert sim.links.shape == (len(links), 2) and sim.links.dtype == np.int64
    assert_array(sim.peak_strain, (len(links),))
    np.testing.assert_array_equal(sim.links, [[int(r["radial"]), int(r["joint"])] for r in links])
    np.testing.assert_array_equal(sim.peak_strain, [float(r["peak_strain"]) for r in links])
    n_joints = skel.joints.shape[0]
    assert_array(sim.positions, (40, n_joints, 3))
    assert_array(sim.strain, (40, len(links)))
    index = {(int(r), int(jn)): i for i, (r, jn) in enumerate(skel.joints[:, :2])}
    pos = np.full((40, n_joints, 3), np.nan)
    for r in read_csv_rows(pos_csv):
        k, i = int(r["step"]), index[(int(r["radial"]), int(r["joint"]))]
        pos[k, i] = [float(r["x"]), float(r["y"]), float(r["z"])]
    np.testing.assert_array_equal(sim.positions, pos)


def test_strain_peaks_are_the_peak_strain():
    sim = rg.simulate(rg.Skeleton.from_csv(ATLANTIC), rg.Gait(2.2, 1.2, 0.0, 2.0), steps=50)
    np.testing.assert_array_equal(sim.strain.max(axis=0), sim.peak_strain)


def test_positions_false_keeps_peaks_and_drops_the_record():
    skel = rg.Skeleton.from_csv(COWNOSE)
    full = rg.simulate(skel, rg.Gait(**GAIT), steps=100)
    fast = rg.simulate(skel, rg.Gait(**GAIT), steps=100, positions=False)
    assert fast.positions is None and fast.strain is None
    np.testing.assert_array_equal(fast.peak_strain, full.peak_strain)
    assert fast.to_dict() == full.to_dict()


def test_verdict_matches_cli():
    skel = rg.Skeleton.from_csv(COWNOSE)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    for gait, args in [
        (rg.Gait(**GAIT), GAIT_ARGS),
        (rg.Gait(2.2, 1.2, 0.0, 2.0), ["--theta-max", "2.2", "--nc", "1.2", "--ns", "0", "--delta", "2"]),
    ]:
        v = rg.verdict(skel, gait, regions, level=1.0)
        j = cli_json("simulate", "--skeleton", COWNOSE, *args, "--regions", COWNOSE_REGIONS,
                     "--level", "1", "--json")
        assert v.feasible == j["feasible"]
        assert v.exceed_area_fraction == j["exceed_area_fraction"]
        assert v.regions == j["regions"]
        assert {k: j[k] for k in v.to_dict()} == v.to_dict()


def test_bad_skeleton_raises_the_cli_message():
    bad = "tests/data/bad/joint_gap.csv"
    with pytest.raises(rg.Error) as e:
        rg.Skeleton.from_csv(bad)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_error("simulate", "--skeleton", bad, *GAIT_ARGS)


def test_missing_files_raise_the_cli_message():
    with pytest.raises(rg.Error) as e:
        rg.Skeleton.from_csv("no/such.csv")
    assert str(e.value) == cli_error("simulate", "--skeleton", "no/such.csv", *GAIT_ARGS)
    with pytest.raises(rg.Error) as e:
        rg.Regions.from_toml("no/such.toml")
    assert str(e.value) == cli_error(
        "simulate", "--skeleton", COWNOSE, *GAIT_ARGS, "--regions", "no/such.toml"
    )


def test_bad_gait_and_steps_raise():
    skel = rg.Skeleton.from_csv(COWNOSE)
    with pytest.raises(rg.Error) as e:
        rg.simulate(skel, rg.Gait(float("nan"), 0.2, 0.2, 0.5))
    assert str(e.value) == cli_error(
        "simulate", "--skeleton", COWNOSE, "--theta-max", "NaN", "--nc", "0.2", "--ns", "0.2",
        "--delta", "0.5",
    )
    with pytest.raises(rg.Error):
        rg.simulate(skel, rg.Gait(**GAIT), steps=0)
    with pytest.raises(rg.Error):
        rg.Skeleton.synth("manta")
    with pytest.raises(TypeError):
        rg.simulate(skel, "not a gait")


def test_gait_round_trips_through_dict():
    g = rg.Gait(**GAIT)
    assert g.to_dict() == GAIT
    assert rg.Gait(**g.to_dict()) == g
