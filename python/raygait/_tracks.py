"""Tracks in: a tidy CSV, columns in memory (arrays, a mapping or a pandas
DataFrame, with no text in between), and DeepLabCut's own files (.h5
through pandas and PyTables, .csv, a DataFrame, ``_filtered`` files alike),
with a DeepLabCut project's ``config.yaml``."""

from __future__ import annotations

import json
import os
import warnings
from typing import Any, List, Mapping, Optional, Union

from ._raygait import FileMissingError, InvalidError, Track
from ._answer import PathLike

#: The columns of a tidy track in memory.
TIDY_COLUMNS = ("t", "station", "z")


class ConvergenceWarning(UserWarning):
    """A fit or search that did not converge, or converged to a poor fit:
    its ``status`` and ``message`` say how it ended. Raised through
    :func:`warnings.warn`, so ``warnings.simplefilter("error",
    raygait.ConvergenceWarning)`` makes it an exception."""


def warn_unless_converged(result: Any, what: str) -> None:
    """Warns (:class:`ConvergenceWarning`) when ``result.success`` is false
    or the result carries warnings, naming ``what`` and its message."""
    notes = list(getattr(result, "warnings", []))
    if not result.success or notes:
        warnings.warn(f"{what} ended `{result.status}`: {result.message}",
                      ConvergenceWarning, stacklevel=3)


def _is_dataframe(obj: Any) -> bool:
    return type(obj).__module__.startswith("pandas") and hasattr(obj, "columns")


def track_dataframe(track: Track):  # type: ignore[no-untyped-def]
    """The usable samples of ``track`` as a pandas DataFrame with columns
    ``t`` (s), ``station``, ``z`` (mm) and ``likelihood``."""
    import pandas as pd

    cols = track.columns()
    return pd.DataFrame({k: cols[k] for k in ("t", "station", "z", "likelihood")})


def read_track(track: Union[Track, PathLike, Mapping[str, Any], Any]) -> Track:
    """A :class:`Track` from a Track, a tidy CSV path, or columns in memory:
    a pandas DataFrame or a mapping with ``t`` (s), ``station`` (chord
    fraction), ``z`` (mm) and optionally ``likelihood``, each an array-like
    (read as float64 arrays, no text in between). NaN z marks a missing
    sample (masked, not fatal)."""
    if isinstance(track, Track):
        return track
    if _is_dataframe(track) or isinstance(track, Mapping):
        keys = list(track.columns) if _is_dataframe(track) else list(track.keys())
        missing = [c for c in TIDY_COLUMNS if c not in keys]
        if missing:
            raise InvalidError(
                f"a track in memory needs columns t, station, z (and optionally likelihood); "
                f"missing: {', '.join(missing)}")
        source = "<DataFrame>" if _is_dataframe(track) else "<arrays>"
        likelihood = track["likelihood"] if "likelihood" in keys else None
        return Track.from_arrays(track["t"], track["station"], track["z"], likelihood, source)
    return Track.from_csv(os.fspath(track))


def _dlc_text(df: Any) -> str:
    """DeepLabCut CSV text of the DataFrame pandas gives for DLC output
    (``read_hdf``, or ``read_csv(header=[0, 1, 2], index_col=0)``): the
    DeepLabCut reader checks its header, masks and frames as for a file."""
    cols = df.columns
    if getattr(cols, "nlevels", 1) not in (3, 4):
        raise InvalidError(
            "a DeepLabCut DataFrame has 3 column levels (scorer, bodyparts, coords) "
            "or 4 (scorer, individuals, bodyparts, coords)")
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
    return str(df.to_csv())


def _read_hdf(path: str) -> Any:
    """DeepLabCut's .h5 through pandas; PyTables missing is named with the
    extra that brings it."""
    try:
        import pandas as pd
        import tables  # noqa: F401  (pandas.read_hdf needs it)
    except ImportError as e:
        raise ImportError(
            f"{path}: reading DeepLabCut's .h5 needs pandas and PyTables: "
            f"pip install \"raygait[dlc]\" (or have DeepLabCut write a CSV too: "
            f"analyze_videos(..., save_as_csv=True))") from e
    if not os.path.exists(path):
        missing = FileMissingError(f"{path}: No such file or directory (os error 2)")
        missing.errno, missing.filename = 2, path
        raise missing
    return pd.read_hdf(path)


def _project(path: str) -> dict:
    """The keys a DeepLabCut project's ``config.yaml`` lends a track: its
    body parts (``bodyparts``, or ``multianimalbodyparts`` and
    ``uniquebodyparts``) and its ``pcutoff``."""
    try:
        import yaml
    except ImportError as e:
        raise ImportError(f"{path}: reading a DeepLabCut config.yaml needs PyYAML: "
                          f"pip install \"raygait[dlc]\"") from e
    with open(path, encoding="utf-8") as f:
        cfg = yaml.safe_load(f) or {}
    if not isinstance(cfg, dict):
        raise InvalidError(f"{path}: not a DeepLabCut project config (no mapping at the top)")
    parts: List[str] = []
    for key in ("bodyparts", "multianimalbodyparts", "uniquebodyparts"):
        value = cfg.get(key)
        if isinstance(value, list):
            parts.extend(str(p) for p in value if str(p) not in parts)
    return {"bodyparts": parts, "pcutoff": cfg.get("pcutoff")}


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

    ``df_or_path`` is a DLC .h5 (read with ``pandas.read_hdf``: ``pip
    install "raygait[dlc]"``), a DLC .csv, or the DataFrame pandas gives for
    either; ``_filtered`` files are read the same way. ``stations`` maps
    body parts to chord stations (fractions in [0, 1]); ``px_per_mm`` is
    the image scale and ``fps`` the frame rate (t = frame / fps). The rest
    plane is a ``reference`` body part's coordinate in each frame, or the
    fixed image coordinate ``zero_px``. ``vertical`` is the image axis that
    carries z up (``-y`` by default: image y points down). Samples with a
    likelihood under ``likelihood_cutoff`` (default 0.6) are masked.
    ``config`` is a sidecar TOML with the same keys (as ``raygait fit
    --dlc-config``), or a DeepLabCut project's ``config.yaml``: its
    ``pcutoff`` is the cutoff unless one is given, and every station's body
    part must be one of its ``bodyparts``. The arguments given here override
    the config. Every missing setting is named in one error, with a sidecar
    to fill in. docs/guide-deeplabcut.md says how to measure each.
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
    sidecar = None
    if config is not None:
        cfg = os.fspath(config)
        if cfg.lower().endswith((".yaml", ".yml")):
            project = _project(cfg)
            if options["likelihood_cutoff"] is None and project["pcutoff"] is not None:
                options["likelihood_cutoff"] = float(project["pcutoff"])
            unknown = [p for p in options["stations"] if p not in project["bodyparts"]]
            if unknown and project["bodyparts"]:
                raise InvalidError(
                    f"{cfg}: body part(s) {', '.join(unknown)} are not in the project's "
                    f"bodyparts ({', '.join(project['bodyparts'])})")
        else:
            sidecar = cfg
    given = {k: v for k, v in options.items() if v is not None and v != {}}
    if not _is_dataframe(df_or_path):
        path = os.fspath(df_or_path)
        if not path.lower().endswith((".h5", ".hdf5", ".hdf")):
            return Track.from_deeplabcut_csv(path, sidecar, json.dumps(given))
        df_or_path = _read_hdf(path)
        source = path
    else:
        source = "<DataFrame>"
    return Track.from_deeplabcut_text(_dlc_text(df_or_path), source, sidecar, json.dumps(given))
