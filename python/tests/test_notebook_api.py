"""Issue 24: DeepLabCut's own files (.h5 written by pandas, a project's
config.yaml), every missing setting at once, batches, results that behave
like SciPy's, Python error types, and arrays in with no text between."""

import shutil
import tomllib
import warnings

import numpy as np
import pandas as pd
import pytest

import raygait as rg
from conftest import COWNOSE, COWNOSE_REGIONS, DLC, DLC_CONFIG

TIDY = "data/tracks/cownose.csv"


def dlc_frame():
    return pd.read_csv(DLC, header=[0, 1, 2], index_col=0, comment="#")


def sidecar():
    with open(DLC_CONFIG, "rb") as f:
        return tomllib.load(f)


def assert_same_track(a, b):
    assert a.stations == b.stations and a.masked == b.masked and a.labels == b.labels
    ca, cb = a.columns(), b.columns()
    for k in ("t", "station", "z", "likelihood"):
        np.testing.assert_array_equal(ca[k], cb[k])


@pytest.fixture
def h5(tmp_path):
    """The shipped DeepLabCut example as the .h5 DeepLabCut writes (pandas
    with PyTables, key ``df_with_missing``)."""
    pytest.importorskip("tables")
    path = tmp_path / "videoDLC_resnet50_finJan1shuffle1_100000.h5"
    dlc_frame().to_hdf(path, key="df_with_missing", mode="w")
    return path


def test_an_h5_written_by_pandas_gives_the_track_of_its_csv(h5, tmp_path):
    c = sidecar()
    kw = dict(stations=c["stations"], px_per_mm=c["px_per_mm"], fps=c["fps"],
              zero_px=c["zero_px"])
    from_csv = rg.read_deeplabcut(DLC, **kw)
    assert_same_track(rg.read_deeplabcut(h5, **kw), from_csv)
    assert_same_track(rg.read_deeplabcut(pd.read_hdf(h5), **kw), from_csv)
    filtered = tmp_path / "videoDLC_resnet50_finJan1shuffle1_100000_filtered.h5"
    shutil.copy(h5, filtered)
    assert_same_track(rg.read_deeplabcut(filtered, **kw), from_csv)


def test_the_cli_refuses_an_h5_naming_both_ways_in(h5):
    from conftest import cli_error

    msg = cli_error("fit", "--skeleton", COWNOSE, "--track", str(h5))
    assert 'pip install \\"raygait[dlc]\\"' in msg or 'raygait[dlc]' in msg
    assert "save_as_csv=True" in msg


def test_a_project_config_yaml_lends_its_pcutoff_and_checks_the_body_parts(tmp_path):
    c = sidecar()
    kw = dict(stations=c["stations"], px_per_mm=c["px_per_mm"], fps=c["fps"],
              zero_px=c["zero_px"])
    project = tmp_path / "config.yaml"
    parts = "\n".join(f"- {p}" for p in c["stations"])
    project.write_text(f"Task: fin\nbodyparts:\n{parts}\npcutoff: 0.97\n")
    by_project = rg.read_deeplabcut(DLC, config=project, **kw)
    by_cutoff = rg.read_deeplabcut(DLC, likelihood_cutoff=0.97, **kw)
    assert_same_track(by_project, by_cutoff)
    assert by_project.masked != rg.read_deeplabcut(DLC, **kw).masked
    project.write_text("bodyparts:\n- edge1\n- nose\npcutoff: 0.6\n")
    with pytest.raises(rg.InvalidError, match="edge2.*not in the project's bodyparts"):
        rg.read_deeplabcut(DLC, config=project, **kw)


def test_every_missing_deeplabcut_setting_is_named_at_once_with_a_sidecar():
    with pytest.raises(rg.InvalidError) as e:
        rg.read_deeplabcut(DLC, fps=30.0)
    msg = str(e.value)
    assert "needs px_per_mm, reference, stations:" in msg
    template = tomllib.loads(msg.split("A sidecar to fill in:\n", 1)[1])
    assert template["fps"] == 30.0
    assert sorted(template["stations"]) == sorted(sidecar()["stations"])


def test_fit_many_gives_a_row_per_video_and_a_broken_one_is_a_row_with_its_error(tmp_path):
    skel = rg.Skeleton.from_csv(COWNOSE)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    good = tmp_path / "a.csv"
    shutil.copy(DLC, good)
    broken = tmp_path / "b.csv"
    broken.write_text("scorer,S,S\nbodyparts,edge1\n")
    frame = dlc_frame()
    tracks = [good, broken, rg.read_deeplabcut(frame, config=DLC_CONFIG)]
    rows = rg.fit_many(tracks, skel, regions, dlc=dict(config=DLC_CONFIG), progress=False)
    assert len(rows) == 3
    for col in ("file", "status", "error", "theta_max_deg", "nc", "ns", "delta_deg", "phase",
                "nrmse", "feasible_probability", "headroom_theta_max_deg"):
        assert col in rows.columns
    assert list(rows["file"]) == ["a.csv", "b.csv", "<item 2>"]
    assert rows["error"][0] is None and rows["error"][2] is None
    assert "b.csv" in rows["error"][1] and rows["status"][1] == "error"
    one = rg.fit(skel, rg.read_deeplabcut(good, config=DLC_CONFIG), regions)
    assert rows["theta_max_deg"][0] == one.gait.theta_max_deg
    assert rows["nrmse"][0] == one.nrmse
    lo, hi = one.ci95["nc"]
    assert (rows["nc_lo"][0], rows["nc_hi"][0]) == (lo, hi)
    assert rows["theta_max_deg"][2] == rows["theta_max_deg"][0]
    best = rg.maxamp(skel, regions, gait=one)
    assert rows["headroom_theta_max_deg"][0] == best.gait.theta_max_deg


def test_a_fit_that_stops_early_warns_and_says_so():
    skel = rg.Skeleton.from_csv(COWNOSE)
    with pytest.warns(rg.ConvergenceWarning, match="max_iterations"):
        f = rg.fit(skel, TIDY, period_s=1.0, max_iters=1, starts=1)
    assert f.status == "max_iterations" and f.success is False
    assert f.message.startswith("the iteration limit came first")
    assert f.nit == f.to_dict()["iterations"]
    assert issubclass(rg.ConvergenceWarning, UserWarning)
    with warnings.catch_warnings():
        warnings.simplefilter("error", rg.ConvergenceWarning)
        ok = rg.fit(skel, TIDY, period_s=1.0)
    assert ok.success and ok.status == "converged" and ok.warnings == []


def test_reprs_show_the_numbers_and_jupyter_gets_a_table_and_an_svg():
    skel = rg.Skeleton.from_csv(COWNOSE)
    regions = rg.Regions.from_toml(COWNOSE_REGIONS)
    gait = rg.Gait(1.45, 0.2, 0.2, 0.5)
    f = rg.fit(skel, TIDY, period_s=1.0)
    assert f"theta_max {f.gait.theta_max_deg:.4g} deg" in repr(f)
    assert "converged" in repr(f) and " at 0x" not in repr(f)
    page = f._repr_html_()
    assert page.count("<svg") == 1 and "<table>" in page
    # One polyline per station, one dot per usable sample.
    assert page.count("<polyline") == len(f.track.stations)
    assert page.count("<circle") == len(f.track)
    sim = rg.simulate(skel, gait)
    assert f"{sim.margin_amplitude_mm:.4g} mm" in repr(sim)
    assert sim._repr_html_().count("<circle") == skel.n_links
    v = rg.verdict(skel, gait, regions)
    assert ("NOT feasible" in repr(v)) == (not v.feasible) and "level 0" in repr(v)
    assert v._repr_html_().count("<tr>") == len(v.regions)
    best = rg.maxamp(skel, regions, fix={"nc": 0.2, "ns": 0.2, "delta_deg": 0.5})
    assert best.success == (best.status == "solved") and best.message
    assert f"{best.amplitude_mm:.4g} mm" in repr(best)
    env = rg.envelope(skel, regions, x=("nc", 0, 1, 3), y=("ns", 0, 1, 2), threads=1)
    assert "3 x 2 cells" in repr(env) and env._repr_html_().count("<circle") == 6


def test_error_classes_are_raygait_errors_and_python_builtins(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        rg.Skeleton.from_csv(tmp_path / "nosuch.csv")
    assert isinstance(e.value, rg.Error) and isinstance(e.value, rg.FileMissingError)
    assert e.value.errno == 2 and e.value.filename.endswith("nosuch.csv")
    assert str(e.value).count("No such file or directory") == 1
    with pytest.raises(FileNotFoundError):
        rg.read_track(tmp_path / "nosuch.csv")
    pytest.importorskip("tables")
    with pytest.raises(rg.FileMissingError):
        rg.read_deeplabcut(tmp_path / "nosuch.h5", config=DLC_CONFIG)
    with pytest.raises(OSError) as e:
        rg.Regions.from_toml(tmp_path)
    assert isinstance(e.value, rg.Error)
    for bad in (float("nan"), float("inf"), 200.0):
        with pytest.raises(ValueError) as e:
            rg.Gait(theta_max_deg=bad, nc=0.2, ns=0.2, delta_deg=0.5)
        assert isinstance(e.value, rg.InvalidError) and isinstance(e.value, rg.Error)
    skel = rg.Skeleton.from_csv(COWNOSE)
    gait = rg.Gait(1.45, 0.2, 0.2, 0.5)
    for call in (lambda: rg.simulate(skel, gait, steps=-1),
                 lambda: rg.maxamp(skel, rg.Regions.from_toml(COWNOSE_REGIONS), steps=-1)):
        with pytest.raises(ValueError, match="negative"):
            call()


def test_a_skeleton_from_arrays_is_the_skeleton_of_its_file():
    skel = rg.Skeleton.from_csv(COWNOSE)
    again = rg.Skeleton.from_arrays(skel.joints)
    assert (again.radials, again.n_links, again.chord_mm) == (skel.radials, skel.n_links,
                                                             skel.chord_mm)
    gait = rg.Gait(1.45, 0.2, 0.2, 0.5)
    np.testing.assert_array_equal(rg.simulate(again, gait).peak_strain,
                                  rg.simulate(skel, gait).peak_strain)
    shuffled = skel.joints[::-1].copy()
    assert rg.Skeleton.from_arrays(shuffled.tolist()).n_links == skel.n_links
    with pytest.raises(rg.InvalidError, match="5"):
        rg.Skeleton.from_arrays(skel.joints[:, :4])
    half = skel.joints.copy()
    half[3, 1] = 1.5
    with pytest.raises(rg.InvalidError, match="row 4: joint 1.5"):
        rg.Skeleton.from_arrays(half)
    links = rg.simulate(skel, gait).links
    assert links.dtype == np.int64 and links.shape == (skel.n_links, 2)


def test_tracks_from_arrays_and_dataframes_are_the_track_of_the_file():
    from_file = rg.read_track(TIDY)
    df = pd.read_csv(TIDY, comment="#")
    assert_same_track(rg.read_track(df), from_file)
    cols = {k: df[k].to_numpy() for k in df.columns}
    assert_same_track(rg.read_track(cols), from_file)
    assert_same_track(rg.Track.from_arrays(cols["t"], cols["station"], cols["z"]), from_file)
    z = cols["z"].copy()
    z[4] = np.nan
    assert sum(rg.read_track(dict(cols, z=z)).masked) == sum(from_file.masked) + 1
    station = cols["station"].copy()
    station[6] = 1.5
    with pytest.raises(rg.InvalidError, match="<arrays>:7"):
        rg.read_track(dict(cols, station=station))
    with pytest.raises(rg.InvalidError, match="differ in length"):
        rg.Track.from_arrays(cols["t"], cols["station"][:-1], cols["z"])
    skel = rg.Skeleton.from_csv(COWNOSE)
    assert rg.fit(skel, cols, period_s=1.0).to_dict()["nrmse"] == \
        rg.fit(skel, TIDY, period_s=1.0).to_dict()["nrmse"]
