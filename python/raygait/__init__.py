"""raygait: gait feasibility of batoid (ray) pectoral fins.

The kinematic model of Russo, Blemker, Fish & Bart-Smith (2015),
Bioinspir. Biomim. 10 046002, from Python: a skeleton of radials (chains of
rigid cartilage segments), a gait of four inputs (theta_max, Nc, Ns, delta),
the strain of the cross-bracing between radials, and its verdict under
regional failure limits. Angles are degrees here, as in files and on the
command line; phase is in cycles; lengths are millimetres.

The work runs in Rust (the ``raygait`` crate) without the GIL; every error is a
:class:`raygait.Error` with the message the command line prints, and also of
the built-in class Python code expects: :class:`raygait.InvalidError` is a
``ValueError``, :class:`raygait.FileError` an ``OSError`` and
:class:`raygait.FileMissingError` a ``FileNotFoundError``. Fits that do not
converge warn with :class:`raygait.ConvergenceWarning`.
"""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple, Union

from ._raygait import (
    Envelope,
    Error,
    FileError,
    FileMissingError,
    Fit,
    Gait,
    InvalidError,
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
from ._answer import (
    Answer,
    PathLike,
    _ask,
    _count,
    _gait_keys,
    _held_fit,
    _path,
    _paths,
)
from ._design import design
from ._synth import skeleton_synth, track_synth
from ._tracks import (
    ConvergenceWarning,
    read_deeplabcut,
    read_track,
    track_dataframe,
    warn_unless_converged,
)

__all__ = [
    "Answer",
    "ConvergenceWarning",
    "Envelope",
    "Error",
    "FileError",
    "FileMissingError",
    "Fit",
    "Gait",
    "InvalidError",
    "MaxAmp",
    "Regions",
    "Simulation",
    "Skeleton",
    "Track",
    "Verdict",
    "design",
    "envelope",
    "feasible_probability",
    "fit",
    "fit_many",
    "hydro",
    "irjp",
    "limits",
    "maxamp",
    "morris",
    "pareto",
    "read_deeplabcut",
    "read_track",
    "report",
    "rigidity",
    "sensitivity_local",
    "simulate",
    "skeleton_synth",
    "sobol",
    "track_dataframe",
    "track_synth",
    "verdict",
]

def _space_name(name: str) -> str:
    """The library's name of a gait input: ``delta_deg`` -> ``delta``."""
    return name[: -len("_deg")] if name.endswith("_deg") else name


def _space(d: Optional[Mapping[str, Any]]) -> Optional[dict]:
    return None if d is None else {_space_name(k): v for k, v in d.items()}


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
    result = _raygait.fit(json.dumps(request), skel, read_track(track), regions, progress)
    warn_unless_converged(result, "the fit")
    return result


#: The gait unknowns, in the order of a fit's report.
_UNKNOWNS = ("theta_max_deg", "nc", "ns", "delta_deg", "phase", "period_s")


def _batch_name(item: Any, i: int) -> str:
    """The row name of a batch item: a path's file name, else ``<item i>``."""
    if isinstance(item, (str, os.PathLike)):
        return os.path.basename(os.fspath(item))
    return f"<item {i}>"


def _batch_track(item: Any, dlc: Optional[Mapping[str, Any]]) -> Any:
    """A batch item as :func:`fit` takes it: a path is read (DeepLabCut
    when it is an .h5 or ``dlc`` options are given), anything else kept."""
    if isinstance(item, (str, os.PathLike)):
        path = os.fspath(item)
        if dlc is not None or path.lower().endswith((".h5", ".hdf5", ".hdf")):
            return read_deeplabcut(path, **dict(dlc or {}))
        return read_track(path)
    return item


def _batch_row(name: str, skel: Skeleton, track: Any, regions: Optional[Regions],
               fit_kwargs: Mapping[str, Any]) -> dict:
    """One batch row: the fit's inputs, intervals, status and nrmse, and
    with ``regions`` the probability of holding and the headroom."""
    import warnings

    row: dict = {"file": name}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConvergenceWarning)
        f = fit(skel, track, regions, **fit_kwargs)
    row["status"] = f.status
    row["error"] = None
    g = f.gait
    values = dict(g.to_dict(), period_s=f.period_s)
    for key in _UNKNOWNS:
        band = f.ci95.get(key)
        row[key] = values[key]
        row[f"{key}_lo"] = None if band is None else band[0]
        row[f"{key}_hi"] = None if band is None else band[1]
    row["nrmse"] = f.nrmse
    row["warnings"] = "; ".join(str(w.message) for w in caught) or None
    if regions is not None:
        row["feasible_probability"] = feasible_probability(skel, f, regions)["feasible_probability"]
        best = maxamp(skel, regions, gait=f)
        row["headroom_theta_max_deg"] = best.gait.theta_max_deg
        row["headroom_amplitude_mm"] = best.amplitude_mm
        row["headroom_status"] = best.status
    return row


def fit_many(
    items: Sequence[Any],
    skel: Skeleton,
    regions: Optional[Regions] = None,
    *,
    dlc: Optional[Mapping[str, Any]] = None,
    progress: bool = True,
    **fit_kwargs: Any,
):  # type: ignore[no-untyped-def]
    """Fits every video of a batch: a pandas DataFrame with one row per
    item, in order.

    ``items`` are track paths (a DeepLabCut .h5 or .csv with ``dlc``, the
    keywords of :func:`read_deeplabcut`, e.g. ``dict(config="video.toml")``;
    a tidy CSV without), :class:`Track` objects or DataFrames. The keyword
    arguments of :func:`fit` (``period_s=``, ``ci=``, ...) apply to each.
    Columns: ``file`` (the file's name, ``<item i>`` for one in memory),
    ``status``, ``error`` (None when it fitted, else the error's message:
    a failing video is a row, never the end of the batch), each unknown
    (``theta_max_deg``, ``nc``, ``ns``, ``delta_deg``, ``phase``,
    ``period_s``) with its 95% interval (``_lo``, ``_hi``), ``nrmse``,
    ``warnings`` (the :class:`ConvergenceWarning` messages, not raised
    here); with ``regions`` also ``feasible_probability`` and the headroom
    (``headroom_theta_max_deg``, ``headroom_amplitude_mm``,
    ``headroom_status``: :func:`maxamp` with the fitted gait).
    ``progress`` draws a bar on stderr.
    """
    import sys

    import pandas as pd

    rows = []
    n = len(items)
    for i, item in enumerate(items):
        name = _batch_name(item, i)
        try:
            rows.append(_batch_row(name, skel, _batch_track(item, dlc), regions, fit_kwargs))
        except Exception as e:  # a broken video is a row with its error
            rows.append({"file": name, "status": "error", "error": f"{type(e).__name__}: {e}"})
        if progress:
            done = int(30 * (i + 1) / max(n, 1))
            sys.stderr.write(f"\rfit_many [{'#' * done}{'.' * (30 - done)}] {i + 1}/{n} {name[:40]:40}")
            sys.stderr.flush()
    if progress and n:
        sys.stderr.write("\n")
    columns = ["file", "status", "error"]
    for key in _UNKNOWNS:
        columns += [key, f"{key}_lo", f"{key}_hi"]
    columns += ["nrmse", "warnings"]
    if regions is not None:
        columns += ["feasible_probability", "headroom_theta_max_deg",
                    "headroom_amplitude_mm", "headroom_status"]
    table = pd.DataFrame(rows, columns=columns)
    # None, not NaN, where a video fitted.
    table["error"] = pd.Series([r["error"] for r in rows], dtype=object)
    return table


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
    if gait is not None:
        request.update(_gait_keys(gait))
    return _raygait.maxamp(json.dumps(request), skel, regions, _held_fit(gait))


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
    out: Optional[PathLike] = None,
    shard: Optional[str] = None,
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
    flags do. ``threads`` = 0 uses every core. Without ``out`` the sweep
    runs in memory and writes nothing; ``out`` is a folder for the
    command's files (``envelope.json``, ``.csv``, ``.svg``, ``.png``),
    checkpointed as the command does, so a stopped sweep resumes there.
    ``shard="I/N"`` (with ``out``) computes one slice of the cells into
    ``envelope.shard-I-of-N.json``, which ``raygait envelope merge`` joins.
    ``progress(done, total)`` is called as each cell finishes; an exception
    it raises stops the sweep and is raised here. ``to_dict()`` is what the
    CLI's ``envelope.json`` holds (a shard's file, with ``shard``), and
    ``raygait envelope ... --json`` prints; ``notes`` the command's report
    lines (``wrote PATH``).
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
        "out": _path(out),
        "shard": shard,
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


def hydro(
    skel: Skeleton,
    gait: Union[Fit, Gait, Mapping[str, float], PathLike],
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
    return _ask("hydro", request, skel, fit=_held_fit(gait))


def report(
    skel: Skeleton,
    regions: Regions,
    *,
    out: PathLike,
    track: Union[Track, PathLike, Any, None] = None,
    gait: Union[Fit, Gait, Mapping[str, float], PathLike, None] = None,
    level: float = 0.0,
    speed_m_s: Optional[float] = None,
    frequency_hz: Optional[float] = None,
    density_kg_m3: Optional[float] = None,
    confidence: float = 0.9,
    steps: int = 100,
    color_by: str = "strain",
    title: Optional[str] = None,
) -> Answer:
    """One gait on one fin as a self-contained HTML page, as ``raygait
    report`` writes it: ``out/report.html`` with the fin moving in 3-D, the
    fit (with a ``track``: a :class:`Track`, a tidy CSV path or a
    DataFrame, whose gait is fitted), the verdict with the probability that
    every region holds, the headroom at ``level`` and at ``confidence``,
    the flow (with ``speed_m_s`` and ``frequency_hz``), the strain map and
    the provenance. Give a ``track`` or a ``gait`` (a :class:`Fit`, a
    :class:`Gait`, a mapping of the gait keys or a gait file).
    ``to_dict()`` equals ``raygait report ... --json``.
    """
    request = {
        "out": os.fspath(out),
        "level": float(level),
        "speed": None if speed_m_s is None else float(speed_m_s),
        "frequency": None if frequency_hz is None else float(frequency_hz),
        "density": None if density_kg_m3 is None else float(density_kg_m3),
        "confidence": float(confidence),
        "steps": _count("steps", steps),
        "color_by": color_by,
        "title": title,
    }
    held = None
    if track is not None:
        held = read_track(track)
        request["track"] = "<Track>"
    if gait is not None:
        request.update(_gait_keys(gait))
    text, notes = _raygait.report(json.dumps(request), skel, regions, held, _held_fit(gait))
    return Answer("report", json.loads(text), notes)


def feasible_probability(
    skel: Skeleton,
    gait: Union[Fit, Gait, Mapping[str, float], PathLike],
    regions: Regions,
    *,
    steps: int = 100,
) -> dict:
    """The probability that every link of ``skel`` holds under ``gait``,
    each region's failure strain under its law (normal, lognormal or
    Weibull) and, for a :class:`Fit`
    or a ``fit --json`` file, the gait uncertain too (its covariance): the
    ``feasibility`` object of ``raygait simulate --regions ... --json``
    (``feasible_probability``, its standard error, and per region the
    probability of holding and of failing first).
    """
    request = {**_gait_keys(gait), "steps": _count("steps", steps)}
    return _ask("simulate", request, skel, regions, fit=_held_fit(gait))["feasibility"]


def limits(
    tests: Union[PathLike, Sequence[PathLike]],
    sites: Union[PathLike, Sequence[PathLike]],
    *,
    out_file: PathLike = "regions.toml",
    plot_dir: Optional[PathLike] = None,
    no_plots: bool = False,
    samples_csv: Optional[PathLike] = None,
    output_dir: Optional[PathLike] = None,
    title: Optional[str] = None,
) -> Answer:
    """Tensile records to regional failure limits, as ``raygait limits``
    computes them (Russo et al. 2015, section 2): failure strains per
    sample, per-region mean/SD/n, Welch's t-test between species and one
    ANOVA per species. ``tests`` are folders of records (with their
    samples.toml) and/or record files; ``sites`` one SITES.toml per
    species. Writes the region file ``out_file`` (``_<species>`` added with
    several species), the figures (to ``plot_dir``, default the region
    file's folder; none with ``no_plots``) and ``samples_csv`` if named.
    ``to_dict()`` equals ``raygait limits ... --json``.
    """
    request = {
        "tests": _paths(tests),
        "sites": _paths(sites),
        "out_file": os.fspath(out_file),
        "plot_dir": _path(plot_dir),
        "no_plots": bool(no_plots),
        "samples_csv": _path(samples_csv),
        "output_dir": _path(output_dir),
        "title": title,
    }
    return _ask("limits", request)


def rigidity(
    flat: PathLike,
    deformed: PathLike,
    *,
    radial: Optional[int] = None,
    align: str = "root",
    tolerance: float = 2.0,
    segment_tolerance: float = 10.0,
    plot: Optional[PathLike] = None,
) -> Answer:
    """The rigid-segment / hinge-joint check of ``raygait rigidity``: the
    radial(s) digitized ``flat`` and ``deformed`` (joint tables, mm) are
    registered (``align`` = ``"root"`` or ``"yaw"``), the model's joints
    fitted to the deformed scan, and a radial passes when the largest
    model-CT difference is under ``tolerance`` percent of its length;
    ``segment_tolerance`` (percent of a segment's rest length) names the
    segments that stretch or leave their hinge plane. ``plot`` draws each
    radial's side view to BASE.svg/.png. ``to_dict()`` equals
    ``raygait rigidity ... --json``.
    """
    request = {
        "flat": os.fspath(flat),
        "deformed": os.fspath(deformed),
        "radial": None if radial is None else int(radial),
        "align": align,
        "tolerance": float(tolerance),
        "segment_tolerance": float(segment_tolerance),
        "plot": _path(plot),
    }
    return _ask("rigidity", request)


def irjp(
    skeleton: PathLike,
    *,
    out_file: PathLike,
    alpha_deg: float = 0.0,
    spacing: float = 1.0,
    pivot: Optional[Tuple[float, float]] = None,
    slide: Sequence[Tuple[int, int, float]] = (),
    min_segment_fraction: float = 0.1,
    max_rest_z: Optional[float] = None,
    allow_crossing_radials: bool = False,
) -> Answer:
    """A skeleton's inter-radial joint pattern changed, as ``raygait irjp``
    changes it, and the new joint table written to ``out_file``: the joint
    lines rotated by ``alpha_deg`` (degrees) and their spacing scaled by
    ``spacing`` about ``pivot`` (u, v; default mean root x, mid-chord),
    then each ``(radial, joint, mm)`` of ``slide`` moved along its radial.
    ``skeleton`` is the joint table's path (the new file keeps its header
    lines, which a :class:`Skeleton` in memory does not hold).
    ``to_dict()`` equals ``raygait irjp ... --json``.
    """
    request = {
        "skeleton": os.fspath(skeleton),
        "max_rest_z": None if max_rest_z is None else float(max_rest_z),
        "allow_crossing_radials": bool(allow_crossing_radials),
        "alpha": float(alpha_deg),
        "spacing": float(spacing),
        "pivot": None if pivot is None else [float(pivot[0]), float(pivot[1])],
        "slide": [[int(r), int(j), float(mm)] for r, j, mm in slide],
        "min_segment_fraction": float(min_segment_fraction),
        "out_file": os.fspath(out_file),
    }
    return _ask("irjp", request)


def _table1_gait_keys(gait, theta_max_deg, nc, ns, delta_deg, phase) -> dict:
    """The gait keys of a sensitivity study: ``gait`` (a :class:`Gait`, a
    mapping of the gait keys or a gait file) or the inputs given; what is
    left out is the cownose ray's Table 1 gait, as on the command line."""
    keys = {} if gait is None else _gait_keys(gait)
    for key, value in (("theta_max", theta_max_deg), ("nc", nc), ("ns", ns),
                       ("delta", delta_deg), ("phase", phase)):
        if value is not None:
            keys[key] = float(value)
    return keys


def _study_keys(level: float, steps: int, pivot, out, title) -> dict:
    """The keys every sensitivity study takes besides its gait."""
    return {
        "level": float(level),
        "steps": int(steps),
        "pivot": None if pivot is None else [float(pivot[0]), float(pivot[1])],
        "out": None if out is None else os.fspath(out),
        "title": title,
    }


def _range_text(ranges: Union[str, Mapping[str, Tuple[float, float]]]) -> str:
    """``--range`` text from itself or a mapping of factor name to (lo, hi)."""
    if isinstance(ranges, str):
        return ranges
    return ",".join(f"{name}={float(lo)!r}:{float(hi)!r}" for name, (lo, hi) in ranges.items())


def sensitivity_local(
    skel: Skeleton,
    gait: Union[Gait, Mapping[str, float], PathLike, None] = None,
    regions: Optional[Regions] = None,
    *,
    theta_max_deg: Optional[float] = None,
    nc: Optional[float] = None,
    ns: Optional[float] = None,
    delta_deg: Optional[float] = None,
    phase: Optional[float] = None,
    level: float = 0.0,
    steps: int = 100,
    pivot: Optional[Tuple[float, float]] = None,
    objective: str = "max",
    out: Optional[PathLike] = None,
    title: Optional[str] = None,
) -> Answer:
    """Local IRJP sensitivity, as ``raygait sensitivity local`` computes it:
    the derivatives of peak strain, the mid-span trailing edge and (with
    ``regions``, at ``level`` k) the exceed-area fraction and the largest
    feasible amplitude with respect to the joint-line angle and spacing,
    and the per-joint gradient map (``objective`` ``max`` or ``mean``).
    The gait is ``gait`` (a :class:`Gait`, a mapping of the gait keys or a
    gait file) or the inputs given; what is left out is the cownose ray's
    Table 1 gait. ``pivot`` is the pattern's (u, v); ``out`` a folder for
    local.json, joint_map.csv and joint_map.svg/png. ``to_dict()`` equals
    ``raygait sensitivity local ... --json``.
    """
    request = {
        **_table1_gait_keys(gait, theta_max_deg, nc, ns, delta_deg, phase),
        **_study_keys(level, steps, pivot, out, title),
        "objective": objective,
    }
    return _ask("sensitivity", request, skel, regions)


def sobol(
    skel: Optional[Skeleton] = None,
    gait: Union[Gait, Mapping[str, float], PathLike, None] = None,
    regions: Optional[Regions] = None,
    *,
    range: Union[str, Mapping[str, Tuple[float, float]]],
    preset: Optional[str] = None,
    output: str = "peak_strain",
    theta_max_deg: Optional[float] = None,
    nc: Optional[float] = None,
    ns: Optional[float] = None,
    delta_deg: Optional[float] = None,
    phase: Optional[float] = None,
    level: float = 0.0,
    steps: int = 100,
    pivot: Optional[Tuple[float, float]] = None,
    samples: int = 1024,
    bootstrap: int = 1000,
    confidence: float = 0.95,
    seed: int = 1,
    out: Optional[PathLike] = None,
    title: Optional[str] = None,
) -> Answer:
    """Sobol first-order and total indices, with bootstrap intervals, of
    one ``output`` (``peak_strain``, ``edge_displacement``, or with
    ``regions`` ``exceed_area`` and ``amplitude``) over the factors of
    ``range``: ``"theta_max=1:2,alpha=-10:10"`` or
    ``{"theta_max": (1, 2), "alpha": (-10, 10)}`` (angles in degrees). The fin is ``skel`` (``alpha`` and ``spacing`` move its
    joints) or a generator ``preset`` (regenerated at every point); the
    base gait is as in :func:`sensitivity_local`. ``out`` is a folder for
    sobol.json, sobol.csv and sobol.svg/png. ``to_dict()`` equals
    ``raygait sensitivity sobol ... --json``.
    """
    request = {
        "preset": preset,
        "range": _range_text(range),
        "output": output,
        **_table1_gait_keys(gait, theta_max_deg, nc, ns, delta_deg, phase),
        **_study_keys(level, steps, pivot, out, title),
        "samples": int(samples),
        "bootstrap": int(bootstrap),
        "confidence": float(confidence),
        "seed": int(seed),
    }
    return _ask("sobol", request, skel, regions)


def morris(
    skel: Optional[Skeleton] = None,
    gait: Union[Gait, Mapping[str, float], PathLike, None] = None,
    regions: Optional[Regions] = None,
    *,
    range: Union[str, Mapping[str, Tuple[float, float]]],
    preset: Optional[str] = None,
    output: str = "peak_strain",
    theta_max_deg: Optional[float] = None,
    nc: Optional[float] = None,
    ns: Optional[float] = None,
    delta_deg: Optional[float] = None,
    phase: Optional[float] = None,
    level: float = 0.0,
    steps: int = 100,
    pivot: Optional[Tuple[float, float]] = None,
    trajectories: int = 20,
    levels: int = 4,
    seed: int = 1,
    out: Optional[PathLike] = None,
    title: Optional[str] = None,
) -> Answer:
    """Morris elementary effects (mu*, mu, sigma, per factor range) of one
    ``output`` over the factors of ``range``, from ``trajectories``
    one-at-a-time paths on a grid of ``levels`` (even) levels; the fin,
    the gait and ``range`` as in :func:`sobol`. ``out`` is a folder for
    morris.json, morris.csv and morris.svg/png. ``to_dict()`` equals
    ``raygait sensitivity morris ... --json``.
    """
    request = {
        "preset": preset,
        "range": _range_text(range),
        "output": output,
        **_table1_gait_keys(gait, theta_max_deg, nc, ns, delta_deg, phase),
        **_study_keys(level, steps, pivot, out, title),
        "trajectories": int(trajectories),
        "levels": int(levels),
        "seed": int(seed),
    }
    return _ask("morris", request, skel, regions)


def __dir__():
    """The public names only (``dir(raygait)``), as ``__all__`` lists them."""
    return list(__all__)
