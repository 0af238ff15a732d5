#!/usr/bin/env python3
"""Remakes the report screenshots in docs/img/ (report.png,
report_fin3d.png, envelope_report.png): the README's tour gait as a report,
and a small cownose envelope page with a cell clicked, each opened from a
file:// URL in headless Chromium (python/tests/browser.py). Run from the
repository root after `cargo build --release`, with websocket-client
installed:

    python3 scripts/report_screenshots.py
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python" / "tests"))
from browser import Browser, write_png  # noqa: E402

BIN = ROOT / "target" / "release" / "raygait"
FIN = ["--skeleton", "data/skeletons/cownose.csv", "--regions", "data/regions/cownose.toml"]


def raygait(*args: str) -> None:
    subprocess.run([str(BIN), *args], cwd=ROOT, check=True, capture_output=True)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        raygait("report", *FIN, "--track", "data/tracks/cownose.csv", "--speed", "1.0",
                "--frequency", "1.0", "--out", str(tmp / "report"))
        raygait("envelope", *FIN, "--x", "nc:0:2:21", "--y", "ns:0:1:11", "--delta-ratio",
                "0.3448", "--out", str(tmp / "sweep"))
        raygait("envelope", "report", str(tmp / "sweep" / "envelope.json"), "--out",
                str(tmp / "page"))
        b = Browser(width=1200, height=900)
        try:
            b.open(tmp / "report" / "report.html")
            b.js("window.raygaitReport.player.setPhase(0.3)")
            b.pump(0.5)
            write_png(ROOT / "docs" / "img" / "report.png", b.screenshot("body"))
            write_png(ROOT / "docs" / "img" / "report_fin3d.png", b.screenshot("#viewer"))
            b.open(tmp / "page" / "report.html")
            env = json.loads((tmp / "sweep" / "envelope.json").read_text())
            cell = next(c for c in env["cells"] if c["x"] == 0.6 and c["y"] == 0.2)
            x, y = b.center(f'#heatmap rect.cell[data-k="{cell["k"]}"]')
            b.mouse("mouseMoved", x, y)
            b.mouse("mousePressed", x, y, button="left", clickCount=1)
            b.mouse("mouseReleased", x, y, button="left", clickCount=1)
            b.js("window.raygaitReport.player.setPhase(0.3)")
            b.pump(0.5)
            write_png(ROOT / "docs" / "img" / "envelope_report.png", b.screenshot("body"))
        finally:
            b.close()


if __name__ == "__main__":
    main()
