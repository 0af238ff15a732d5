"""The Python door agrees with the CLI for ``skeleton synth`` and ``track
synth``, and for the envelope's output folder and shards: each to_dict()
equals the command's ``--json``, the files written are the command's byte
for byte, a shard written from Python merges with the CLI's shards into
the envelope of one unsharded run, and the signature defaults are the
requests' own."""

import inspect
import json

import pytest

import raygait as rg
from conftest import COWNOSE_REGIONS, cli, cli_json

GAIT = {"theta_max_deg": 1.3, "nc": 0.4, "ns": 0.2, "delta_deg": 0.3, "phase": 0.1}
GAIT_ARGS = ["--theta-max", "1.3", "--nc", "0.4", "--ns", "0.2", "--delta", "0.3",
             "--phase", "0.1"]
SYNTH_ARGS = ["--preset", "cownose", "--radials", "20", "--span", "230",
              "--irjp-alpha", "7.5", "--planform", "ellipse"]


def ok(*args: str) -> None:
    done = cli(*args)
    assert done.returncode == 0, done.stderr


def files(folder):
    """Every file of `folder`, by name, as bytes."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture
def unshipped(tmp_path):
    """A synthetic skeleton that no file of the checkout holds, made here."""
    path = tmp_path / "fin.csv"
    rg.skeleton_synth("cownose", out_file=path, radials=22, span=250, irjp_alpha_deg=-6)
    return path


def test_skeleton_synth_equals_the_cli_json_and_file(tmp_path):
    out = tmp_path / "made.csv"
    a = rg.skeleton_synth("cownose", out_file=out, radials=20, span=230,
                          irjp_alpha_deg=7.5, planform="ellipse")
    written = out.read_bytes()
    j = cli_json("skeleton", "synth", *SYNTH_ARGS, "--out-file", str(out), "--json")
    assert a.to_dict() == j
    assert out.read_bytes() == written
    assert a.skeleton.radials == 20 and isinstance(a.skeleton, rg.Skeleton)
    assert a["params"]["irjp_alpha_deg"] == 7.5 and a["params"]["planform"] == "ellipse"
    assert a.notes[0].startswith(f"wrote {out}: R = 20,")


def test_skeleton_synth_refuses_an_unknown_preset(tmp_path):
    with pytest.raises(rg.Error, match="`manta` is not a preset"):
        rg.skeleton_synth("manta", out_file=tmp_path / "x.csv")


def test_track_synth_equals_the_cli_json_and_file(unshipped, tmp_path):
    out = tmp_path / "edge.csv"
    skel = rg.Skeleton.from_csv(str(unshipped))
    a = rg.track_synth(skel, GAIT, period_s=0.5, stations=[0.2, 0.5, 0.8], frames=10,
                       cycles=2, noise=0.05, seed=7, out_file=out)
    written = out.read_bytes()
    j = cli_json("track", "synth", "--skeleton", str(unshipped), *GAIT_ARGS,
                 "--period", "0.5", "--stations", "0.2,0.5,0.8", "--frames", "10",
                 "--cycles", "2", "--noise", "0.05", "--seed", "7",
                 "--out-file", str(out), "--json")
    assert a.to_dict() == j
    assert out.read_bytes() == written
    # 10 frames over 2 cycles of 0.5 s: 10 fps, the last frame at 0.9 s.
    assert j["fps"] == 10.0
    assert len(a.track) == 30 and a.track.stations == [0.2, 0.5, 0.8]
    assert max(a.track.columns()["t"]) == pytest.approx(0.9)


def test_track_synth_without_a_file_and_in_the_dlc_layout(unshipped, tmp_path):
    skel = rg.Skeleton.from_csv(str(unshipped))
    a = rg.track_synth(skel, rg.Gait(**GAIT), frames=12)
    j = cli_json("track", "synth", "--skeleton", str(unshipped), *GAIT_ARGS,
                 "--frames", "12", "--json")
    assert a.to_dict() == j and a["out_file"] is None
    assert len(a.track) == 12 * 6
    # The skeleton's path, read by the request, makes the same track.
    assert rg.track_synth(unshipped, GAIT, frames=12).to_dict() == j

    out, side = tmp_path / "dlc.csv", tmp_path / "dlc.toml"
    a = rg.track_synth(skel, GAIT, frames=12, format="dlc", dropout=0.1,
                       dlc_config_out=side, out_file=out)
    written = {out.name: out.read_bytes(), side.name: side.read_bytes()}
    j = cli_json("track", "synth", "--skeleton", str(unshipped), *GAIT_ARGS,
                 "--frames", "12", "--format", "dlc", "--dropout", "0.1",
                 "--dlc-config-out", str(side), "--out-file", str(out), "--json")
    assert a.to_dict() == j
    assert {out.name: out.read_bytes(), side.name: side.read_bytes()} == written
    assert a.track.stations == j["stations"] and sum(a.track.masked) > 0


def test_track_synth_refuses_reading_options_for_a_skeleton_in_memory(unshipped):
    with pytest.raises(rg.Error, match="already read"):
        rg.track_synth(rg.Skeleton.from_csv(unshipped), GAIT, max_rest_z=1.0)


ENVELOPE = dict(x=("nc", 0, 1, 3), y=("ns", 0, 0.5, 2), fix={"delta_deg": 0.4}, steps=24)
ENVELOPE_ARGS = ["--x", "nc:0:1:3", "--y", "ns:0:0.5:2", "--fix", "delta=0.4",
                 "--steps", "24"]


def cli_envelope(skeleton, *args):
    return cli_json("envelope", "--skeleton", str(skeleton), "--regions", COWNOSE_REGIONS,
                    *ENVELOPE_ARGS, *args, "--json")


def test_envelope_out_writes_the_cli_files(unshipped, tmp_path):
    fin = rg.Skeleton.from_csv(str(unshipped)), rg.Regions.from_toml(COWNOSE_REGIONS)
    py, by_cli = tmp_path / "py", tmp_path / "cli"
    env = rg.envelope(*fin, **ENVELOPE, out=py)
    j = cli_envelope(unshipped, "--out", str(by_cli))
    assert env.to_dict() == j
    assert sorted(files(py)) == ["envelope.csv", "envelope.json", "envelope.png",
                                 "envelope.svg"]
    assert files(py) == files(by_cli)
    assert f"wrote {py / 'envelope.json'}" in env.notes


def test_a_python_shard_merges_with_the_cli_s_into_the_whole_envelope(unshipped, tmp_path):
    fin = rg.Skeleton.from_csv(str(unshipped)), rg.Regions.from_toml(COWNOSE_REGIONS)
    whole = cli_envelope(unshipped, "--out", str(tmp_path / "whole"))
    first = rg.envelope(*fin, **ENVELOPE, out=tmp_path / "s1", shard="1/2")
    j = cli_envelope(unshipped, "--out", str(tmp_path / "c1"), "--shard", "1/2")
    assert first.to_dict() == j
    assert files(tmp_path / "s1") == files(tmp_path / "c1")
    assert list(files(tmp_path / "s1")) == ["envelope.shard-1-of-2.json"]
    assert 0 < len(j["cells"]) < len(whole["cells"]) == 6
    cli_envelope(unshipped, "--out", str(tmp_path / "c2"), "--shard", "2/2")
    ok("envelope", "merge", str(tmp_path / "s1" / "envelope.shard-1-of-2.json"),
       str(tmp_path / "c2" / "envelope.shard-2-of-2.json"), "--out", str(tmp_path / "m"))
    assert files(tmp_path / "m") == files(tmp_path / "whole")


def test_an_envelope_stopped_by_its_callback_resumes_from_its_folder(unshipped, tmp_path):
    fin = rg.Skeleton.from_csv(str(unshipped)), rg.Regions.from_toml(COWNOSE_REGIONS)

    def stop(done, total):
        raise RuntimeError("enough")

    out = tmp_path / "env"
    with pytest.raises(RuntimeError, match="enough"):
        rg.envelope(*fin, **ENVELOPE, out=out, threads=1, progress=stop)
    assert not (out / "envelope.json").exists()
    seen = []
    env = rg.envelope(*fin, **ENVELOPE, out=out, progress=lambda d, t: seen.append((d, t)))
    # The cell done before the stop is resumed, not computed again.
    assert sorted(seen) == [(n, 6) for n in range(2, 7)]
    assert env.to_dict() == cli_envelope(unshipped, "--out", str(tmp_path / "cli"))


def test_a_shard_needs_an_output_folder(unshipped):
    fin = rg.Skeleton.from_csv(str(unshipped)), rg.Regions.from_toml(COWNOSE_REGIONS)
    with pytest.raises(rg.Error, match="name the output folder"):
        rg.envelope(*fin, **ENVELOPE, shard="1/2")


@pytest.mark.parametrize("kind, fn, renamed", [
    ("skeleton_synth", rg.skeleton_synth, {"irjp_alpha_deg": "irjp_alpha"}),
    ("track_synth", rg.track_synth, {"period_s": "period"}),
    ("envelope", rg.envelope, {}),
])
def test_python_defaults_are_the_request_defaults(kind, fn, renamed):
    defaults = json.loads(rg._raygait.request_defaults(kind))
    sig = inspect.signature(fn).parameters
    keyword = [n for n, p in sig.items() if p.default is not inspect.Parameter.empty]
    if kind == "envelope":
        keyword = ["out", "shard"]
    assert len(keyword) >= 2
    for name in keyword:
        assert sig[name].default == defaults[renamed.get(name, name)], name


def test_the_synth_questions_are_public():
    for name in ("skeleton_synth", "track_synth"):
        assert name in rg.__all__ and name in dir(rg)
