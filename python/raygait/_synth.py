"""The synthetic inputs: ``skeleton synth`` and ``track synth`` as
requests (``raygait::request::skeleton_synth``, ``track_synth``)."""

from __future__ import annotations

import os
from typing import Mapping, Optional, Sequence, Tuple, Union

from ._answer import Answer, PathLike, _ask, _count, _gait_keys, _held_fit, _path
from ._raygait import Fit, Gait, InvalidError, Skeleton, Track


def skeleton_synth(
    preset: str,
    *,
    out_file: PathLike,
    planform: Optional[str] = None,
    span: Optional[float] = None,
    chord: Optional[float] = None,
    root_x: Optional[float] = None,
    tip_v: Optional[float] = None,
    radials: Optional[int] = None,
    segment_length: Optional[float] = None,
    irjp_alpha_deg: Optional[float] = None,
    irjp_gamma: Optional[float] = None,
    irjp_pivot_v: Optional[float] = None,
) -> Answer:
    """A synthetic skeleton, as ``raygait skeleton synth`` generates it and
    writes its joint table to ``out_file``: the ``preset``'s parameters
    (``cownose``, ``atlantic``, ``reconstructed_cownose``,
    ``reconstructed_atlantic``) with the ones given here instead:
    ``planform`` (``rhomboid`` or ``ellipse``), ``span``, ``chord``,
    ``root_x`` and ``segment_length`` (mm), ``tip_v`` and ``irjp_pivot_v``
    (chord fractions), ``radials``, the joint-line angle ``irjp_alpha_deg``
    (degrees) and convergence ``irjp_gamma``. The answer's ``skeleton`` is
    the written table read back as a :class:`Skeleton`; ``to_dict()``
    equals ``raygait skeleton synth ... --json``.
    """
    request = {
        "preset": preset,
        "planform": planform,
        "span": None if span is None else float(span),
        "chord": None if chord is None else float(chord),
        "root_x": None if root_x is None else float(root_x),
        "tip_v": None if tip_v is None else float(tip_v),
        "radials": None if radials is None else _count("radials", radials),
        "segment_length": None if segment_length is None else float(segment_length),
        "irjp_alpha": None if irjp_alpha_deg is None else float(irjp_alpha_deg),
        "irjp_gamma": None if irjp_gamma is None else float(irjp_gamma),
        "irjp_pivot_v": None if irjp_pivot_v is None else float(irjp_pivot_v),
        "out_file": os.fspath(out_file),
    }
    answer = _ask("skeleton_synth", request)
    answer.skeleton = Skeleton.from_csv(answer["out_file"])
    return answer


def _fin_keys(skel: Union[Skeleton, PathLike], max_rest_z: Optional[float],
              allow_crossing_radials: bool) -> Tuple[dict, Optional[Skeleton]]:
    """The request's fin keys, and the skeleton in memory that stands in for
    its file: a :class:`Skeleton` (already read: the reading options are
    its own) or a joint table's path, read with the options given."""
    if isinstance(skel, Skeleton):
        if max_rest_z is not None or allow_crossing_radials:
            raise InvalidError(
                "max_rest_z, allow_crossing_radials: a Skeleton in memory is already read; "
                "give its path to read it with these options"
            )
        return {"skeleton": skel.source}, skel
    keys = {
        "skeleton": os.fspath(skel),
        "max_rest_z": None if max_rest_z is None else float(max_rest_z),
        "allow_crossing_radials": bool(allow_crossing_radials),
    }
    return keys, None


def track_synth(
    skel: Union[Skeleton, PathLike],
    gait: Union[Fit, Gait, Mapping[str, float], PathLike],
    *,
    period_s: float = 1.0,
    stations: Optional[Sequence[float]] = None,
    frames: int = 100,
    cycles: float = 1.0,
    noise: float = 0.0,
    seed: int = 1,
    format: str = "tidy",
    px_per_mm: float = 2.0,
    zero_px: float = 400.0,
    dropout: float = 0.0,
    dlc_config_out: Optional[PathLike] = None,
    out_file: Optional[PathLike] = None,
    max_rest_z: Optional[float] = None,
    allow_crossing_radials: bool = False,
) -> Answer:
    """A synthetic fin-edge track of one ``gait`` (a :class:`Fit`, a
    :class:`Gait`, a mapping of the gait keys or a gait file) on ``skel``
    (a :class:`Skeleton`, or a joint table's path read with ``max_rest_z``
    and ``allow_crossing_radials``), as ``raygait track synth`` makes it:
    ``frames`` frames over ``cycles`` cycles of period ``period_s`` (s) at
    the chord ``stations`` (default six bin midpoints), with Gaussian
    ``noise`` (SD as a fraction of the clean peak-to-peak) drawn from
    ``seed``. ``format`` is ``tidy`` or ``dlc`` (DeepLabCut's layout at
    ``px_per_mm`` and ``zero_px``, a ``dropout`` fraction of bad samples,
    and its sidecar TOML written to ``dlc_config_out``). The track is
    written to ``out_file``; without one, ``to_dict()["track_csv"]`` holds
    it. The answer's ``track`` is the track read back as a :class:`Track`
    (as :func:`read_track` gives it); ``to_dict()`` equals
    ``raygait track synth ... --json``.
    """
    fin, held = _fin_keys(skel, max_rest_z, allow_crossing_radials)
    request = {
        **fin,
        **_gait_keys(gait),
        "period": float(period_s),
        "stations": None if stations is None else [float(c) for c in stations],
        "frames": _count("frames", frames),
        "cycles": float(cycles),
        "noise": float(noise),
        "seed": _count("seed", seed),
        "format": format,
        "px_per_mm": float(px_per_mm),
        "zero_px": float(zero_px),
        "dropout": float(dropout),
        "dlc_config_out": _path(dlc_config_out),
        "out_file": _path(out_file),
    }
    answer = _ask("track_synth", request, held, fit=_held_fit(gait))
    answer.track = _made_track(answer.to_dict(), format)
    return answer


def _made_track(made: dict, layout: str) -> Track:
    """The track ``track synth`` made, read back from its file (or its text)
    in its layout (``dlc``: with the sidecar it wrote)."""
    text, path = made.get("track_csv"), made["out_file"]
    if layout != "dlc":
        return Track.from_csv(path) if text is None else Track.from_tidy_text(text, "<track synth>")
    config = made["dlc_config_out"]
    if text is None:
        return Track.from_deeplabcut_csv(path, config, "{}")
    return Track.from_deeplabcut_text(text, "<track synth>", config, "{}")
