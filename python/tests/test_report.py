"""rg.report: the same page and answer as `raygait report` (issue 26)."""

import pytest
import raygait as rg

from conftest import COWNOSE, COWNOSE_REGIONS, cli_error, cli_json

TABLE1 = {"theta_max_deg": 1.45, "nc": 0.2, "ns": 0.2, "delta_deg": 0.5, "phase": 0.0}
FLAGS = ["--theta-max", "1.45", "--nc", "0.2", "--ns", "0.2", "--delta", "0.5"]


def _without_path(answer: dict) -> dict:
    return {k: v for k, v in answer.items() if k != "report"}


def test_report_of_a_gait_equals_the_cli_json(tmp_path):
    skel = rg.Skeleton.from_csv(COWNOSE)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    got = rg.report(skel, regions, gait=rg.Gait(**TABLE1), out=tmp_path / "py",
                    speed_m_s=1.0, frequency_hz=1.0)
    want = cli_json("report", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS, *FLAGS,
                    "--speed", "1.0", "--frequency", "1.0", "--out", str(tmp_path / "cli"),
                    "--json")
    assert _without_path(got.to_dict()) == _without_path(want)
    page = (tmp_path / "py" / "report.html").read_text()
    assert got["verdict_line"] in page
    assert got["report"] == str(tmp_path / "py" / "report.html")
    assert f"wrote {tmp_path / 'py' / 'report.html'}" in got.notes


def test_report_of_a_track_in_memory_equals_the_cli_on_its_file(tmp_path):
    skel = rg.Skeleton.from_csv(COWNOSE)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    track = rg.read_track("data/tracks/cownose.csv")
    got = rg.report(skel, regions, track=track, out=tmp_path / "py")
    want = cli_json("report", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS, "--track",
                    "data/tracks/cownose.csv", "--out", str(tmp_path / "cli"), "--json")
    assert _without_path(got.to_dict()) == _without_path(want)
    assert "held in memory" in (tmp_path / "py" / "report.html").read_text()


def test_report_refuses_a_gait_given_twice_and_no_gait(tmp_path):
    skel = rg.Skeleton.from_csv(COWNOSE)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    with pytest.raises(rg.Error, match="give the gait once"):
        rg.report(skel, regions, track="data/tracks/cownose.csv", gait=TABLE1, out=tmp_path)
    with pytest.raises(rg.Error, match="give the gait"):
        rg.report(skel, regions, out=tmp_path)
    with pytest.raises(rg.Error, match="confidence"):
        rg.report(skel, regions, gait=TABLE1, out=tmp_path, confidence=1.0)
    assert list(tmp_path.iterdir()) == []


def test_report_cli_refuses_a_track_with_a_gait_as_usage():
    message = cli_error("report", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS,
                        "--track", "data/tracks/cownose.csv", *FLAGS, "--out", "/nonexistent")
    assert "cannot be used with" in message
