"""raygait: gait feasibility of batoid (ray) pectoral fins.

The kinematic model of Russo, Blemker, Fish & Bart-Smith (2015),
Bioinspir. Biomim. 10 046002, from Python: a skeleton of radials (chains of
rigid cartilage segments), a gait of four inputs (theta_max, Nc, Ns, delta),
the strain of the cross-bracing between radials, and its verdict under
regional failure limits. Angles are degrees here, as in files and on the
command line; phase is in cycles; lengths are millimetres.

The work runs in Rust (the ``raygait`` crate) without the GIL; every Rust
error is raised as :class:`raygait.Error` (a ``ValueError``) with the message
the command line prints.
"""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple, Union

from ._raygait import (
    Envelope,
    Error,
    Fit,
    Gait,
    MaxAmp,
    Regions,
    Simulation,
    Skeleton,
    Track,
    Verdict,
    simulate,
    verdict,
)
from . import _raygait

__all__ = [
    "Answer",
    "Envelope",
    "Error",
    "Fit",
    "Gait",
    "MaxAmp",
    "Regions",
    "Simulation",
    "Skeleton",
    "Track",
    "Verdict",
    "envelope",
    "fit",
    "hydro",
    "maxamp",
    "pareto",
    "read_deeplabcut",
    "read_track",
    "simulate",
    "track_dataframe",
    "verdict",
]

PathLike = Union[str, "os.PathLike[str]"]


def _space_name(name: str) -> str:
    """The library's name of a gait input: ``delta_deg`` -> ``delta``."""
    return name[: -len("_deg")] if name.endswith("_deg") else name


def _space(d: Optional[Mapping[str, Any]]) -> Optional[dict]:
    return None if d is None else {_space_name(k): v for k, v in d.items()}


def _is_dataframe(obj: Any) -> bool:
    return type(obj).__module__.startswith("pandas") and hasattr(obj, "to_csv")


def track_dataframe(track: Track):
    """The usable samples of ``track`` as a pandas DataFrame with columns
    ``t`` (s), ``station``, ``z`` (mm) and ``likelihood``."""
    import pandas as pd

    cols = track.columns()
    return pd.DataFrame({k: cols[k] for k in ("t", "station", "z", "likelihood")})


def read_track(track: Union[Track, PathLike, Any]) -> Track:
    """A :class:`Track` from a Track, a tidy CSV path, or a pandas DataFrame
    with columns ``t``, ``station``, ``z`` (and optionally ``likelihood``).
    NaN z marks a missing sample (masked, not fatal)."""
    if isinstance(track, Track):
        return track
    if _is_dataframe(track):
        cols = ["t", "station", "z"]
        missing = [c for c in cols if c not in track.columns]
        if missing:
            raise Error(
                f"a track DataFrame needs columns t, station, z (and optionally likelihood); "
                f"missing: {', '.join(missing)}"
            )
        if "likelihood" in track.columns:
            cols.append("likelihood")
        return Track.from_tidy_text(track[cols].to_csv(index=False), "<DataFrame>")
    return Track.from_csv(os.fspath(track))


def _dlc_text(df) -> str:
    """DeepLabCut CSV text of the DataFrame pandas gives for DLC output
    (``read_hdf``, or ``read_csv(header=[0, 1, 2], index_col=0)``)."""
    cols = df.columns
    if getattr(cols, "nlevels", 1) not in (3, 4):
        raise Error(
            "a DeepLabCut DataFrame has 3 column levels (scorer, bodyparts, coords) "
            "or 4 (scorer, individuals, bodyparts, coords)"
        )
    first = cols[0]
    if isinstance(first, tuple) and str(first[0]).lower() == "scorer":
        # read_csv(header=[0, 1, 2]) without index_col: the frame column.
        df = df.set_index(first)
    df = df.copy()
    df.index.name = None
    if cols.nlevels == 3:
        df.columns.names = ["scorer", "bodyparts", "coords"]
    else:
        df.columns.names = ["scorer", "individuals", "bodyparts", "coords"]
    return df.to_csv()


def read_deeplabcut(
    df_or_path: Union[PathLike, Any],
    stations: Optional[Mapping[str, float]] = None,
    px_per_mm: Optional[float] = None,
    fps: Optional[float] = None,
    reference: Optional[str] = None,
    *,
    zero_px: Optional[float] = None,
    vertical: Optional[str] = None,
    likelihood_cutoff: Optional[float] = None,
    individual: Optional[str] = None,
    config: Optional[PathLike] = None,
) -> Track:
    """Reads DeepLabCut output (``analyze_videos``) as a :class:`Track`.

    ``df_or_path`` is a DLC CSV path or the DataFrame ``pandas.read_hdf`` /
    ``pandas.read_csv(header=[0, 1, 2], index_col=0)`` gives. ``stations``
    maps body parts to chord stations (fractions in [0, 1]); ``px_per_mm``
    is the image scale and ``fps`` the frame rate (t = frame / fps). The rest
    plane is a ``reference`` body part's coordinate in each frame, or the
    fixed image coordinate ``zero_px``. ``vertical`` is the image axis that
    carries z up (``-y`` by default: image y points down). Samples with a
    likelihood under ``likelihood_cutoff`` (default 0.6) are masked.
    ``config`` is a sidecar TOML with the same keys (as ``raygait fit
    --dlc-config``); the arguments given here override it.
    """
    options = {
        "stations": dict(stations or {}),
        "px_per_mm": px_per_mm,
        "fps": fps,
        "reference": reference,
        "zero_px": zero_px,
        "vertical": vertical,
        "likelihood_cutoff": likelihood_cutoff,
        "individual": individual,
    }
    options = {k: v for k, v in options.items() if v is not None and v != {}}
    cfg = None if config is None else os.fspath(config)
    if _is_dataframe(df_or_path):
        return Track.from_deeplabcut_text(
            _dlc_text(df_or_path), "<DataFrame>", cfg, json.dumps(options)
        )
    return Track.from_deeplabcut_csv(os.fspath(df_or_path), cfg, json.dumps(options))


def fit(
    skel: Skeleton,
    track: Union[Track, PathLike, Any],
    regions: Optional[Regions] = None,
    period_s: Optional[float] = None,
    *,
    level: float = 0.0,
    fix: Optional[Mapping[str, float]] = None,
    bounds: Optional[Mapping[str, Tuple[float, float]]] = None,
    loss: str = "linear",
    loss_scale_mm: Optional[float] = None,
    likelihood_weights: bool = False,
    ci: str = "wald",
    boot: int = 200,
    seed: int = 1,
    starts: int = 3,
    max_iters: int = 100,
    progress: Optional[Callable[[str, int, float], Any]] = None,
) -> Fit:
    """Fits the gait inputs to a tracked fin edge, as ``raygait fit`` does.

    ``track`` is a :class:`Track`, a tidy CSV path, or a DataFrame with
    columns ``t``, ``station``, ``z``. With ``regions`` the fit stays within
    the limits at ``level`` k. ``period_s`` is fitted when None (the track
    must then span 1.5 cycles). ``fix`` / ``bounds`` hold unknowns fixed or
    bounded (names ``theta_max_deg``, ``nc``, ``ns``, ``delta_deg``,
    ``phase``, ``period_s``). ``ci`` is how the 95% intervals are made:
    ``wald``, ``profile`` or ``bootstrap`` (``boot`` replicates, resampled
    with ``seed``). ``progress(run, iteration, merit)`` is called with each
    solver step. ``to_dict()`` equals ``raygait fit ... --json``.
    """
    request = {
        "period": period_s,
        "level": float(level),
        "fix": {} if fix is None else {k: float(v) for k, v in fix.items()},
        "bounds": {} if bounds is None else {k: [float(v[0]), float(v[1])]
                                              for k, v in bounds.items()},
        "loss": loss,
        "loss_scale": loss_scale_mm,
        "likelihood_weights": bool(likelihood_weights),
        "ci": ci,
        "boot": _count("boot", boot),
        "seed": _count("seed", seed),
        "starts": _count("starts", starts),
        "max_iters": _count("max_iters", max_iters),
    }
    return _raygait.fit(json.dumps(request), skel, read_track(track), regions, progress)


def _count(name: str, value: int) -> int:
    """A count the request takes, refused here when negative (not an
    OverflowError deep in the bindings)."""
    n = int(value)
    if n < 0:
        raise Error(f"{name}: {n} is negative")
    return n


def maxamp(
    skel: Skeleton,
    regions: Regions,
    *,
    fix: Optional[Mapping[str, float]] = None,
    bounds: Optional[Mapping[str, Tuple[float, float]]] = None,
    free: Optional[Sequence[str]] = None,
    delta_ratio: Optional[float] = None,
    level: float = 0.0,
    target: str = "tip",
    objective: str = "amplitude",
    speed_m_s: Optional[float] = None,
    frequency_hz: Optional[float] = None,
    density_kg_m3: Optional[float] = None,
    gait: Union[Fit, Gait, Mapping[str, float], PathLike, None] = None,
    confidence: Optional[float] = None,
    steps: int = 100,
) -> MaxAmp:
    """The largest feasible flap, as ``raygait maxamp`` finds it.

    ``fix`` holds inputs at values (``theta_max_deg``, ``nc``, ``ns``,
    ``delta_deg``, ``phase``; the short names ``theta_max``, ``delta`` too),
    ``bounds`` bounds free ones, ``free`` frees more (e.g. ``["delta"]``),
    ``delta_ratio`` ties delta to theta_max. ``target`` is ``tip`` or
    ``station:C``. ``objective`` is ``amplitude``, or, in the flow
    ``speed_m_s`` / ``frequency_hz``, ``thrust``, ``efficiency`` or
    ``thrust-per-power``. ``gait`` (a :class:`Fit`, a :class:`Gait`, a
    mapping of the gait keys or a gait file) measures that gait's headroom:
    its Nc, Ns, phase and up:down ratio are kept and theta_max searched.
    ``confidence`` P is the largest amplitude that holds with probability at
    least P (with a :class:`Fit` or a ``fit --json`` file, its gait
    uncertain too). ``to_dict()`` equals ``raygait maxamp ... --json``.
    """
    request = {
        "fix": {} if fix is None else {k: float(v) for k, v in fix.items()},
        "bounds": {} if bounds is None else {k: [float(v[0]), float(v[1])]
                                              for k, v in bounds.items()},
        "free": [] if free is None else list(free),
        "delta_ratio": delta_ratio,
        "level": float(level),
        "target": target,
        "objective": objective,
        "speed": None if speed_m_s is None else float(speed_m_s),
        "frequency": None if frequency_hz is None else float(frequency_hz),
        "density": None if density_kg_m3 is None else float(density_kg_m3),
        "confidence": None if confidence is None else float(confidence),
        "steps": _count("steps", steps),
    }
    held = None
    if isinstance(gait, Fit):
        request["gait"] = "<Fit>"
        held = json.dumps(gait.to_dict())
    elif gait is not None:
        request.update(_gait_keys(gait))
    return _raygait.maxamp(json.dumps(request), skel, regions, held)


def _axis(a: Tuple[str, float, float, int]) -> dict:
    """The request's typed axis of ``(name, from, to, n)``."""
    return {"param": _space_name(a[0]), "from": float(a[1]), "to": float(a[2]), "n": int(a[3])}


def envelope(
    skel: Skeleton,
    regions: Regions,
    x: Tuple[str, float, float, int] = ("nc", 0.0, 2.0, 41),
    y: Tuple[str, float, float, int] = ("ns", 0.0, 1.0, 21),
    *,
    fix: Optional[Mapping[str, float]] = None,
    bounds: Optional[Mapping[str, Tuple[float, float]]] = None,
    delta_ratio: Optional[float] = None,
    level: float = 0.0,
    target: str = "tip",
    objective: str = "amplitude",
    speed_m_s: Optional[float] = None,
    frequency_hz: Optional[float] = None,
    density_kg_m3: Optional[float] = None,
    gait: Union[Fit, Gait, Mapping[str, float], PathLike, None] = None,
    species: Optional[str] = None,
    contour_theta_max: Optional[float] = None,
    steps: int = 100,
    scan_step: float = 0.25,
    theta_tol: float = 1e-4,
    threads: int = 0,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Envelope:
    """The largest feasible theta_max over a grid of two inputs, as
    ``raygait envelope`` sweeps it.

    ``x`` and ``y`` are ``(name, from, to, n)`` with name ``nc``, ``ns`` or
    ``delta_deg``. ``fix``, ``bounds`` (theta_max only) and ``delta_ratio``
    are as :func:`maxamp`'s; ``gait`` (a :class:`Fit`, a :class:`Gait`, a
    mapping of the gait keys or a gait file) keeps its inputs that are not
    axes, its phase and (unless delta is an axis) its up:down ratio in every
    cell. ``objective`` is ``amplitude``, or, in the flow ``speed_m_s`` /
    ``frequency_hz``, ``thrust``, ``efficiency`` or ``thrust-per-power``
    (each cell's best value within its limits). ``species`` marks a Table 1
    gait and ``contour_theta_max`` sets the figure's contour, as the CLI's
    flags do. ``threads`` = 0 uses every core. ``progress(done, total)`` is
    called as each cell finishes; an exception it raises stops the sweep and
    is raised here. ``to_dict()`` is what the CLI's ``envelope.json`` holds
    (and ``raygait envelope ... --json`` prints).
    """
    request = {
        "x": _axis(x),
        "y": _axis(y),
        "fix": {} if fix is None else {k: float(v) for k, v in fix.items()},
        "bounds": {} if bounds is None else {k: [float(v[0]), float(v[1])]
                                              for k, v in bounds.items()},
        "delta_ratio": delta_ratio,
        "level": float(level),
        "target": target,
        "objective": objective,
        "speed": None if speed_m_s is None else float(speed_m_s),
        "frequency": None if frequency_hz is None else float(frequency_hz),
        "density": None if density_kg_m3 is None else float(density_kg_m3),
        "species": species,
        "contour_theta_max": None if contour_theta_max is None else float(contour_theta_max),
        "steps": _count("steps", steps),
        "scan_step": float(scan_step),
        "theta_tol": float(theta_tol),
        "threads": _count("threads", threads),
    }
    held = None
    if isinstance(gait, Fit):
        request["gait"] = "<Fit>"
        held = json.dumps(gait.to_dict())
    elif gait is not None:
        request.update(_gait_keys(gait))
    return _raygait.envelope(json.dumps(request), skel, regions, held, progress)


def pareto(
    skel: Skeleton,
    regions: Regions,
    *,
    speed_m_s: float,
    frequency_hz: float,
    density_kg_m3: Optional[float] = None,
    fix: Optional[Mapping[str, float]] = None,
    bounds: Optional[Mapping[str, Tuple[float, float]]] = None,
    free: Optional[Sequence[str]] = None,
    delta_ratio: Optional[float] = None,
    level: float = 0.0,
    points: int = 9,
    steps: int = 100,
) -> "Answer":
    """The Pareto front of mean thrust against Froude efficiency over the
    gaits within every strain limit at swimming speed ``speed_m_s`` (m/s)
    and fin-beat frequency ``frequency_hz`` (Hz), as ``raygait hydro
    pareto`` finds it: ``points`` solves from the largest thrust to the best
    efficiency. ``fix``, ``bounds``, ``free`` and ``delta_ratio`` are as
    :func:`maxamp`'s. ``to_dict()`` equals ``raygait hydro pareto ...
    --json`` (what its ``pareto.json`` holds); no file is written.
    """
    request = {
        "speed": float(speed_m_s),
        "frequency": float(frequency_hz),
        "density": None if density_kg_m3 is None else float(density_kg_m3),
        "fix": {} if fix is None else {k: float(v) for k, v in fix.items()},
        "bounds": {} if bounds is None else {k: [float(v[0]), float(v[1])]
                                              for k, v in bounds.items()},
        "free": [] if free is None else list(free),
        "delta_ratio": delta_ratio,
        "level": float(level),
        "points": _count("points", points),
        "steps": _count("steps", steps),
    }
    return _ask("pareto", request, skel, regions)


class Answer:
    """The answer to one question, as the command prints it with ``--json``.

    ``to_dict()`` is that JSON object (equal to the CLI's ``--json``);
    keys are also read as items (``answer["thrust_n"]``). ``notes`` holds
    the run's report lines (``warning: ...``, ``wrote PATH``).
    """

    def __init__(self, kind: str, answer: dict, notes: Sequence[str]):
        self.kind = kind
        self._answer = answer
        self.notes = list(notes)

    def to_dict(self) -> dict:
        """The answer as plain Python objects (a fresh copy)."""
        return json.loads(json.dumps(self._answer))

    def __getitem__(self, key: str) -> Any:
        return self._answer[key]

    def keys(self):
        """The answer's keys, in the CLI's order."""
        return self._answer.keys()

    def __repr__(self) -> str:
        shown = ", ".join(f"{k}={v!r}" for k, v in list(self._answer.items())[:4]
                          if not isinstance(v, (dict, list)))
        return f"<raygait {self.kind} answer: {shown}>"


def _gait_keys(gait: Union[Gait, Mapping[str, float], PathLike]) -> dict:
    """The request's gait keys of a Gait, a mapping of the gait keys, or a
    gait file's path (a ``fit --json`` output)."""
    if isinstance(gait, Gait):
        return {"gait": gait.to_dict()}
    if isinstance(gait, Mapping):
        return {"gait": dict(gait)}
    return {"gait": os.fspath(gait)}


def _ask(kind: str, request: dict, skel: Optional[Skeleton] = None,
         regions: Optional[Regions] = None, track: Optional[Track] = None) -> Answer:
    text, notes = _raygait.answer(kind, json.dumps(request), skel, regions, track)
    return Answer(kind, json.loads(text), notes)


def hydro(
    skel: Skeleton,
    gait: Union[Gait, Mapping[str, float], PathLike],
    *,
    speed_m_s: float,
    frequency_hz: float,
    density_kg_m3: Optional[float] = None,
    strips: int = 20,
    steps: int = 100,
    harmonics: int = 3,
    gradient: bool = False,
) -> Answer:
    """First-order hydrodynamics of one gait, as ``raygait hydro`` estimates
    it: strip-theory thrust, power, Froude efficiency and Strouhal number at
    swimming speed ``speed_m_s`` (m/s) and fin-beat frequency
    ``frequency_hz`` (Hz), in a fluid of ``density_kg_m3`` (default sea
    water, 1025). ``gait`` is a :class:`Gait`, a mapping of the gait keys or
    a gait file (a ``fit --json`` output). ``to_dict()`` equals
    ``raygait hydro ... --json``.
    """
    request = {
        **_gait_keys(gait),
        "speed": float(speed_m_s),
        "frequency": float(frequency_hz),
        "density": None if density_kg_m3 is None else float(density_kg_m3),
        "strips": int(strips),
        "steps": int(steps),
        "harmonics": int(harmonics),
        "gradient": bool(gradient),
    }
    return _ask("hydro", request, skel)


def __dir__():
    """The public names only (``dir(raygait)``), as ``__all__`` lists them."""
    return list(__all__)
