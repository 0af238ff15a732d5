"""The HTML reports in a real browser (issue 26): a report and an envelope
page made by the CLI are opened from file:// URLs in headless Chromium and
driven through its DevTools protocol (browser.py). Without Chromium the
tests skip, except in CI, where .ci/run installs it and its absence fails.
"""

from __future__ import annotations

import csv
import io
import json

import pytest

from browser import CANVAS_STATS, Browser, chromium, env_ci
from conftest import COWNOSE, COWNOSE_REGIONS, ROOT, cli, cli_json

if chromium() is None:
    if env_ci():
        pytest.fail("CI must have chromium: .ci/run installs it", pytrace=False)
    pytest.skip("chromium is not installed", allow_module_level=True)

TABLE1 = ["--theta-max", "1.45", "--nc", "0.2", "--ns", "0.2", "--delta", "0.5"]


@pytest.fixture(scope="module")
def browser():
    b = Browser()
    yield b
    b.close()


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """A report of the fitted cownose track, with flow conditions."""
    out = tmp_path_factory.mktemp("report")
    answer = cli_json("report", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS,
                      "--track", "data/tracks/cownose.csv", "--speed", "1.0",
                      "--frequency", "1.0", "--out", str(out), "--json")
    return out / "report.html", answer


@pytest.fixture(scope="module")
def opened(browser, report):
    path, answer = report
    browser.events.clear()
    url = browser.open(path)
    browser.pump(1.5)
    return url, answer


def test_report_cli_writes_one_file_and_says_where(tmp_path):
    done = cli("report", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS, *TABLE1,
               "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]
    assert f"wrote {tmp_path / 'report.html'}" in done.stderr
    assert str(tmp_path / "report.html") in done.stdout


def test_report_page_has_no_console_error_and_makes_no_request(browser, opened):
    url, _ = opened
    assert browser.console_errors() == []
    assert [u for u in browser.requests() if u != url] == []


def test_report_verdict_states_both_numbers(browser, opened):
    _, answer = opened
    text = browser.js("document.getElementById('verdict').textContent")
    line = browser.js("document.getElementById('verdict-line').textContent")
    assert line == answer["verdict_line"]
    assert ("NOT FEASIBLE" if not answer["feasible"] else "FEASIBLE") in line
    assert f"{answer['feasible_probability']:.4f}" in text
    assert f"probability every region holds {answer['feasible_probability']:.2f}" in line


def test_report_has_its_sections(browser, opened):
    _, answer = opened
    ids = browser.js("[...document.querySelectorAll('section')].map(s => s.id)")
    assert ids == ["fin", "verdict", "headroom", "fit", "flow", "strain", "provenance"]
    rows = browser.js("document.querySelectorAll('#intervals tbody tr').length")
    assert rows == 6
    flow = browser.js("document.getElementById('flow').textContent")
    for word in ("thrust", "power", "Froude efficiency", "Strouhal"):
        assert word in flow
    head = browser.js("document.getElementById('headroom').textContent")
    assert f"{answer['headroom']['at_level']['amplitude_mm']:.2f} mm" in head
    assert "P = 0.9" in head
    assert browser.js("document.querySelector('#fit svg') !== null")
    assert browser.js("document.querySelector('#strain svg') !== null")
    command = browser.js("document.getElementById('command').textContent")
    assert command.startswith("raygait report --skeleton data/skeletons/cownose.csv")


def test_report_canvas_is_webgl_and_not_blank(browser, opened):
    assert browser.js("document.getElementById('fin3d').tagName") == "CANVAS"
    assert browser.js("window.raygaitReport.player.renderer.getContext() instanceof WebGL2RenderingContext")
    version = (ROOT / "assets" / "three" / "VERSION").read_text().split()[1]
    assert browser.js("THREE.REVISION") == version.split(".")[1]
    stats = browser.js(CANVAS_STATS)
    assert stats["ink"] > 0.01, stats
    assert stats["colours"] > 8, stats


def test_report_plays_and_pauses(browser, opened):
    browser.js("window.raygaitReport.player.play()")
    a = browser.screenshot("#fin3d")
    browser.pump(1.0)
    b = browser.screenshot("#fin3d")
    assert a != b, "playing: two screenshots a second apart must differ"
    x, y = browser.center("#play")
    browser.mouse("mousePressed", x, y, button="left", clickCount=1)
    browser.mouse("mouseReleased", x, y, button="left", clickCount=1)
    browser.pump(0.3)
    assert browser.js("window.raygaitReport.player.state.playing") is False
    c = browser.screenshot("#fin3d")
    browser.pump(1.0)
    d = browser.screenshot("#fin3d")
    assert c == d, "paused: two screenshots a second apart must be equal"


def test_report_slider_moves_the_frame(browser, opened):
    browser.js("window.raygaitReport.player.pause()")
    before = browser.js(CANVAS_STATS)["hash"]
    browser.js("(() => { const s = document.getElementById('cycle'); s.value = '500';"
               " s.dispatchEvent(new Event('input')); })()")
    browser.pump(0.2)
    assert browser.js("window.raygaitReport.player.state.phase") == 0.5
    assert browser.js("document.getElementById('cycle-text').textContent") == "0.50"
    assert browser.js(CANVAS_STATS)["hash"] != before


def test_report_orbit_zoom_and_colour_modes_change_the_view(browser, opened):
    browser.js("window.raygaitReport.player.pause()")
    seen = {browser.js(CANVAS_STATS)["hash"]}
    x, y = browser.center("#fin3d")
    browser.mouse("mousePressed", x, y, button="left", clickCount=1)
    browser.mouse("mouseMoved", x + 80, y + 20, button="left")
    browser.mouse("mouseReleased", x + 80, y + 20, button="left", clickCount=1)
    seen.add(browser.js(CANVAS_STATS)["hash"])
    browser.mouse("mouseWheel", x, y, deltaX=0, deltaY=-400)
    browser.pump(0.2)
    seen.add(browser.js(CANVAS_STATS)["hash"])
    for mode in ("share", "probability"):
        browser.js(f"(() => {{ const s = document.getElementById('color-by'); s.value = '{mode}';"
                   " s.dispatchEvent(new Event('change')); })()")
        seen.add(browser.js(CANVAS_STATS)["hash"])
    assert len(seen) == 5, "orbit, zoom and each colour mode each change the picture"
    assert browser.js("document.getElementById('cb-name').textContent") == "failure probability"


def test_report_player_moves_the_fin_as_the_library_does(browser, tmp_path):
    """The page's kinematics (eqs. 4-7) against the library's positions and
    peak strain for the same gait."""
    out = tmp_path / "r"
    cli_json("report", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS, *TABLE1,
             "--phase", "0.1", "--out", str(out), "--json")
    positions = tmp_path / "positions.csv"
    sim = cli_json("simulate", "--skeleton", COWNOSE, *TABLE1, "--phase", "0.1", "--steps", "100",
                   "--positions-csv", str(positions), "--json")
    browser.open(out / "report.html")
    rows = list(csv.DictReader(io.StringIO(positions.read_text())))
    for step in (0, 37):
        joints = browser.js(f"window.raygaitReport.player.joints({step / 100})")
        for row in (r for r in rows if int(r["step"]) == step):
            got = joints[int(row["radial"]) - 1][int(row["joint"])]
            want = [float(row[k]) for k in "xyz"]
            assert max(abs(g - w) for g, w in zip(got, want)) < 1e-6, (row, got)
    peak = browser.js("Math.max(...Array.from({length: 100}, (_, k) =>"
                      " Math.max(...window.raygaitReport.player.strains(k / 100))))")
    assert abs(peak - sim["peak_strain"]) < 1e-9 * max(1.0, abs(sim["peak_strain"]))


@pytest.fixture(scope="module")
def envelope_page(tmp_path_factory):
    """A small cownose envelope and its page."""
    out = tmp_path_factory.mktemp("envelope")
    done = cli("envelope", "--skeleton", COWNOSE, "--regions", COWNOSE_REGIONS, "--x", "nc:0:1:5",
               "--y", "ns:0:0.5:3", "--delta-ratio", "0.3448", "--out", str(out / "sweep"))
    assert done.returncode == 0, done.stderr
    envelope = json.loads((out / "sweep" / "envelope.json").read_text())
    done = cli("envelope", "report", str(out / "sweep" / "envelope.json"), "--out", str(out / "page"))
    assert done.returncode == 0, done.stderr
    return out / "page" / "report.html", envelope


def test_envelope_page_hover_reads_a_cell_and_click_loads_its_gait(browser, envelope_page):
    path, envelope = envelope_page
    browser.events.clear()
    url = browser.open(path)
    browser.pump(1.0)
    assert browser.console_errors() == []
    assert [u for u in browser.requests() if u != url] == []
    assert browser.js(CANVAS_STATS)["ink"] > 0.01
    cells = [c for c in envelope["cells"] if c["theta_max_deg"] is not None]
    cell = min(cells, key=lambda c: c["amplitude_mm"])
    x, y = browser.center(f'#heatmap rect.cell[data-k="{cell["k"]}"]')
    browser.mouse("mouseMoved", x, y)
    browser.pump(0.2)
    hover = browser.js("document.getElementById('hover').textContent")
    assert f"largest feasible theta_max {cell['theta_max_deg']:.3f} deg" in hover
    assert f"nc {cell['x']:.3f}, ns {cell['y']:.3f}" in hover
    browser.js("window.raygaitReport.player.pause()")
    before = browser.js(CANVAS_STATS)["hash"]
    browser.mouse("mousePressed", x, y, button="left", clickCount=1)
    browser.mouse("mouseReleased", x, y, button="left", clickCount=1)
    browser.pump(0.3)
    gait = browser.js("window.raygaitReport.player.state.gait")
    assert gait["theta_max_deg"] == cell["theta_max_deg"]
    assert (gait["nc"], gait["ns"]) == (cell["x"], cell["y"])
    assert abs(gait["delta_deg"] - 0.3448 * cell["theta_max_deg"]) < 1e-12
    assert f"theta_max {cell['theta_max_deg']:.3f} deg" in browser.js(
        "document.getElementById('gait-text').textContent")
    browser.js("window.raygaitReport.player.setPhase(window.raygaitReport.player.state.phase)")
    assert browser.js(CANVAS_STATS)["hash"] != before
    assert browser.console_errors() == []
