"""Designing the fin: ``raygait design`` as a request
(``raygait::request::design``)."""

from __future__ import annotations

import json
import os
from typing import Mapping, Optional, Sequence, Tuple, Union

from ._answer import Answer, PathLike, _count
from ._raygait import Regions
from . import _raygait


def design(
    preset: str,
    *,
    vary: Mapping[str, Tuple[float, float]],
    regions: Union[Regions, PathLike, None] = None,
    level: float = 0.0,
    uniform_limit: Optional[float] = None,
    fix: Optional[Mapping[str, float]] = None,
    bounds: Optional[Mapping[str, Tuple[float, float]]] = None,
    free: Optional[Sequence[str]] = None,
    delta_ratio: Optional[float] = None,
    target: str = "tip",
    objective: str = "amplitude",
    speed_m_s: Optional[float] = None,
    frequency_hz: Optional[float] = None,
    density_kg_m3: Optional[float] = None,
    planform: Optional[str] = None,
    span: Optional[float] = None,
    chord: Optional[float] = None,
    root_x: Optional[float] = None,
    tip_v: Optional[float] = None,
    steps: int = 100,
    grid: int = 7,
    starts: int = 3,
    max_iters: int = 150,
    tolerance_mm: float = 0.5,
    draws: int = 32,
    seed: int = 1,
    out: Optional[PathLike] = None,
    title: Optional[str] = None,
) -> Answer:
    """The joint pattern that lets the fin flap hardest (or push most)
    within its limits, as ``raygait design`` finds it: the ``preset``'s
    planform (or ``planform``, ``span``, ``chord``, ``root_x``, ``tip_v``)
    with the generator parameters of ``vary`` (``irjp_alpha`` in degrees,
    ``irjp_gamma``, ``irjp_pivot_v``, ``segment_length`` in mm,
    ``radials``; each ``(lower, upper)``) chosen to maximize ``objective``
    (``amplitude``, or in the flow ``speed_m_s`` / ``frequency_hz``
    ``thrust``, ``efficiency``, ``thrust-per-power``) at the best feasible
    gait of the gait space (``fix``, ``bounds``, ``free``,
    ``delta_ratio``, as :func:`raygait.maxamp`). The limits are
    ``regions`` (a :class:`Regions` or a region file) at ``level``, or one
    ``uniform_limit`` strain. ``grid``, ``starts`` and ``max_iters`` set
    the search; ``draws`` built fins with joints off by ``tolerance_mm``
    (SD) measure its robustness. ``out`` is a folder for the skeleton,
    report, history and figure. ``to_dict()`` equals ``raygait design ...
    --json``.
    """
    held = regions if isinstance(regions, Regions) else None
    request = {
        "preset": preset,
        "planform": planform,
        "span": None if span is None else float(span),
        "chord": None if chord is None else float(chord),
        "root_x": None if root_x is None else float(root_x),
        "tip_v": None if tip_v is None else float(tip_v),
        "vary": {k: [float(v[0]), float(v[1])] for k, v in vary.items()},
        "regions": (None if regions is None or isinstance(regions, Regions)
                    else os.fspath(regions)),
        "level": float(level),
        "uniform_limit": None if uniform_limit is None else float(uniform_limit),
        "target": target,
        "objective": objective,
        "speed": None if speed_m_s is None else float(speed_m_s),
        "frequency": None if frequency_hz is None else float(frequency_hz),
        "density": None if density_kg_m3 is None else float(density_kg_m3),
        "fix": {} if fix is None else {k: float(v) for k, v in fix.items()},
        "bounds": {} if bounds is None else {k: [float(v[0]), float(v[1])]
                                              for k, v in bounds.items()},
        "free": [] if free is None else list(free),
        "delta_ratio": None if delta_ratio is None else float(delta_ratio),
        "steps": _count("steps", steps),
        "grid": _count("grid", grid),
        "starts": _count("starts", starts),
        "max_iters": _count("max_iters", max_iters),
        "tolerance_mm": float(tolerance_mm),
        "draws": _count("draws", draws),
        "seed": _count("seed", seed),
        "out": None if out is None else os.fspath(out),
        "title": title,
    }
    text, notes = _raygait.design(json.dumps(request), held)
    return Answer("design", json.loads(text), notes)
