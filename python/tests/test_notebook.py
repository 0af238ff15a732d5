"""python/examples/video_to_headroom.ipynb, executed by nbclient on a real
Jupyter kernel against an .h5 made here from the shipped DeepLabCut example
(pandas with PyTables), its outputs checked against the API called here."""

import re

import pandas as pd
import pytest

import raygait as rg
from conftest import COWNOSE, COWNOSE_REGIONS, DLC, DLC_CONFIG, ROOT

NOTEBOOK = ROOT / "python" / "examples" / "video_to_headroom.ipynb"


def test_the_notebook_runs_from_an_h5_to_the_headroom(tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("tables")
    pytest.importorskip("ipykernel")
    h5 = tmp_path / "video.h5"
    pd.read_csv(DLC, header=[0, 1, 2], index_col=0, comment="#").to_hdf(
        h5, key="df_with_missing", mode="w")
    monkeypatch.setenv("RAYGAIT_ROOT", str(ROOT))
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    htmls = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    # The fit (table and SVG), the verdict, the headroom and the report.
    assert sum("<svg" in h for h in htmls) >= 1
    assert len(htmls) == 4
    printed = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    skel = rg.Skeleton.from_csv(COWNOSE)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    fit = rg.fit(skel, rg.read_deeplabcut(DLC, config=DLC_CONFIG))
    best = rg.maxamp(skel, regions, gait=fit)
    got = re.search(r"fitted theta_max ([\d.]+) deg; headroom up to ([\d.]+) deg \((\w+)\)",
                    printed)
    assert got, printed
    assert float(got.group(1)) == pytest.approx(fit.gait.theta_max_deg, abs=1e-6)
    assert float(got.group(2)) == pytest.approx(best.gait.theta_max_deg, abs=1e-6)
    assert got.group(3) == best.status
    assert "video.h5" in htmls[-1]
