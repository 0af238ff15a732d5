"""The figure of python/examples/video_to_headroom.py (issue 26, item 4),
checked from its decoded PNG: nothing clipped at the edges, the fit's 95%
band drawn, the legend below the panels rather than over the data."""

import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

matplotlib = pytest.importorskip("matplotlib")
import matplotlib.image  # noqa: E402


def test_example_figure_keeps_its_labels_inside_shows_the_band_and_a_legend_below(tmp_path):
    out = tmp_path / "fig.png"
    done = subprocess.run([sys.executable, "python/examples/video_to_headroom.py", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, "MPLCONFIGDIR": str(tmp_path / "mpl")})
    assert done.returncode == 0, done.stderr
    img = matplotlib.image.imread(out)[..., :3]
    h, w, _ = img.shape
    ink = (img < 0.9).any(axis=2)
    rows = np.where(ink.any(axis=1))[0]
    cols = np.where(ink.any(axis=0))[0]
    assert rows[0] > 2 and cols[0] > 2, "a label touches the top or left edge"
    assert rows[-1] < h - 3 and cols[-1] < w - 3, "a label touches the bottom or right edge"
    # The band: C1 (#ff7f0e) at alpha 0.3 over white.
    orange = np.array([0xff, 0x7f, 0x0e]) / 255
    band = np.abs(img - (0.3 * orange + 0.7)).max(axis=2) < 0.04
    assert band.sum() > 300, band.sum()
    # The fitted model's red (C3, #d62728) in the legend row below every
    # panel, where no data is drawn.
    red = np.abs(img - np.array([0xd6, 0x27, 0x28]) / 255).max(axis=2) < 0.08
    assert red[int(0.93 * h):].sum() > 20, "the legend sits below the panels"
