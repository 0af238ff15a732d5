"""Type stubs of the Rust extension raygait._raygait (re-exported by raygait)."""

from typing import Any, Callable, Dict, List, Optional, Tuple, final

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]

__all__ = [
    "Error",
    "InvalidError",
    "FileError",
    "FileMissingError",
    "Skeleton",
    "Gait",
    "Regions",
    "Simulation",
    "simulate",
    "Verdict",
    "verdict",
    "Track",
    "Fit",
    "fit",
    "MaxAmp",
    "maxamp",
    "Envelope",
    "envelope",
    "answer",
    "request_defaults",
    "report",
    "design",
    "design_defaults",
]

class Error(Exception):
    """The base of every error raised by raygait. The message is the one the
    command line prints after ``error: ``."""

class InvalidError(Error, ValueError):
    """A bad value, setting or input file (a ValueError)."""

class FileError(Error, OSError):
    """A file that could not be read or written (an OSError)."""

class FileMissingError(FileError, FileNotFoundError):
    """A file that does not exist (a FileNotFoundError)."""

@final
class Skeleton:
    """A validated fin skeleton (rest pose), built once and never changed."""

    @staticmethod
    def from_csv(path: str, max_rest_z: Optional[float] = None) -> Skeleton:
        """Reads a joint table CSV (``radial,joint,x,y,z``, mm)."""
    @staticmethod
    def from_arrays(joints: npt.ArrayLike, max_rest_z: Optional[float] = None) -> Skeleton:
        """A skeleton of an (n, 5) array of rows radial, joint, x, y, z (mm)."""
    @staticmethod
    def synth(name: str) -> Skeleton:
        """A synthetic skeleton: ``cownose`` or ``atlantic`` (first wave), ``reconstructed_cownose`` or ``reconstructed_atlantic`` (the shipped files)."""
    @property
    def radials(self) -> int:
        """Number of radials R."""
    @property
    def max_segments(self) -> int:
        """Segments S of the longest radial."""
    @property
    def chord_mm(self) -> float:
        """Chord length (mm)."""
    @property
    def span_mm(self) -> float:
        """Span, midline to fin tip (mm)."""
    @property
    def n_links(self) -> int:
        """Number of cross-brace links."""
    @property
    def warnings(self) -> List[str]:
        """What reading the file flattened or noted."""
    @property
    def source(self) -> str:
        """The file it was read from, as given (``<synthetic skeleton>``)."""
    @property
    def joints(self) -> _F64:
        """Rest joints (n_joints, 5): radial, joint, x, y, z (mm)."""

@final
class Gait:
    """The gait inputs: theta_max and delta in degrees, phase in cycles."""

    theta_max_deg: float
    nc: float
    ns: float
    delta_deg: float
    phase: float
    def __new__(
        cls, theta_max_deg: float, nc: float, ns: float, delta_deg: float, phase: float = 0.0
    ) -> Gait: ...
    def to_dict(self) -> Dict[str, float]:
        """The gait as a dict of the constructor's keys."""

@final
class Regions:
    """Regional failure-strain limits (a region file)."""

    @staticmethod
    def from_toml(path: str) -> Regions:
        """Reads a region TOML file."""
    @property
    def names(self) -> List[str]:
        """Region names, in file order."""
    @property
    def species(self) -> str:
        """The file's ``species`` text."""

@final
class Simulation:
    """One gait simulated over a cycle."""

    positions: Optional[_F64]
    """Joint positions (steps, n_joints, 3), rows as Skeleton.joints; None
    with positions=False."""
    strain: Optional[_F64]
    """Link strain (steps, n_links), fractions; None with positions=False."""
    peak_strain: _F64
    """Peak strain per link (n_links,)."""
    links: _I64
    """(n_links, 2), int64: radial r and joint s of link (r,s)-(r+1,s)."""
    skeleton: Skeleton
    """The skeleton simulated."""
    @property
    def margin_amplitude_mm(self) -> float:
        """Largest peak-to-peak margin displacement (mm)."""
    @property
    def up_down_ratio(self) -> Optional[float]:
        """Up:down flap ratio; None when the margin never goes down."""
    def to_dict(self) -> Dict[str, Any]:
        """The summary, as ``raygait simulate --json`` prints it."""
    def _repr_html_(self) -> str: ...

def simulate(skel: Skeleton, gait: Gait, steps: int = 100, positions: bool = True) -> Simulation:
    """Simulates one gait cycle at ``steps`` samples. ``positions=False``
    skips recording joint positions and per-sample strain (the fast path:
    peak strains and the summary only)."""

@final
class Verdict:
    """A feasibility verdict of one gait under regional limits."""

    @property
    def feasible(self) -> bool: ...
    @property
    def exceed_area_fraction(self) -> float: ...
    @property
    def regions(self) -> List[Dict[str, Any]]:
        """Per region: the dicts of the CLI's ``regions`` list."""
    @property
    def level(self) -> float:
        """The level k of the limits."""
    def to_dict(self) -> Dict[str, Any]:
        """The verdict keys of ``raygait simulate --regions ... --json``."""
    def _repr_html_(self) -> str: ...

def verdict(
    skel: Skeleton, gait: Gait, regions: Regions, level: float = 0.0, steps: int = 100
) -> Verdict:
    """Judges a gait against the regional limits mean - level*SD."""

@final
class Track:
    """A validated fin-edge track: margin displacement (mm) at chord
    stations over time (s)."""

    @staticmethod
    def from_csv(path: str) -> Track:
        """Reads a tidy track CSV (``t,station,z[,likelihood]``)."""
    @staticmethod
    def from_arrays(
        t: npt.ArrayLike,
        station: npt.ArrayLike,
        z: npt.ArrayLike,
        likelihood: Optional[npt.ArrayLike] = None,
        source: str = "<arrays>",
    ) -> Track:
        """A track of columns in memory (no text in between)."""
    @staticmethod
    def from_tidy_text(text: str, source: str = "<DataFrame>") -> Track: ...
    @staticmethod
    def from_deeplabcut_text(
        text: str, source: str, config: Optional[str], options_json: str
    ) -> Track: ...
    @staticmethod
    def from_deeplabcut_csv(path: str, config: Optional[str], options_json: str) -> Track: ...
    @property
    def stations(self) -> List[float]: ...
    @property
    def labels(self) -> List[str]: ...
    @property
    def masked(self) -> List[int]: ...
    @property
    def warnings(self) -> List[str]: ...
    def columns(self) -> Dict[str, _F64]:
        """Usable samples: ``t``, ``station``, ``z``, ``likelihood`` arrays."""
    def __len__(self) -> int: ...

@final
class Fit:
    """A fitted gait."""

    @property
    def gait(self) -> Gait: ...
    @property
    def period_s(self) -> float: ...
    @property
    def nrmse(self) -> float:
        """RMS error over the track's peak-to-peak displacement."""
    @property
    def ci95(self) -> Dict[str, Optional[List[float]]]:
        """95% intervals per unknown; None when fixed or not identified."""
    @property
    def status(self) -> str:
        """``converged``, ``max_iterations``, ``stalled``, ``infeasible``..."""
    @property
    def feasible(self) -> Optional[bool]: ...
    @property
    def success(self) -> bool:
        """``status == "converged"``."""
    @property
    def message(self) -> str:
        """How the fit ended, in words, then its warnings."""
    @property
    def nit(self) -> int:
        """Solver iterations of the returned run."""
    @property
    def warnings(self) -> List[str]: ...
    @property
    def skeleton(self) -> Skeleton: ...
    @property
    def track(self) -> Track: ...
    def to_dict(self) -> Dict[str, Any]:
        """The report, as ``raygait fit --json`` prints it."""
    def _repr_html_(self) -> str: ...
    def curves(self, skel: Skeleton, track: Track, points: int = 200) -> Dict[str, Any]:
        """Model and data over one cycle (z / chord), for a figure: keys
        stations, cycle, model, unconstrained, data, band (per station the
        95% range of the model over the gait's uncertainty as (low, high)
        pairs, or None) and band_source."""

def fit(
    request: str,
    skel: Skeleton,
    track: Track,
    regions: Optional[Regions] = None,
    progress: Optional[Callable[[str, int, float], Any]] = None,
) -> Fit:
    """Called by :func:`raygait.fit`, which documents the request's keys."""

@final
class MaxAmp:
    """The largest feasible flap amplitude and the gait that gives it."""

    @property
    def gait(self) -> Gait: ...
    @property
    def amplitude_mm(self) -> float: ...
    @property
    def binding_region(self) -> Optional[str]: ...
    @property
    def status(self) -> str: ...
    @property
    def success(self) -> bool:
        """``status == "solved"``."""
    @property
    def message(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]:
        """The answer, as ``raygait maxamp --json`` prints it."""
    def _repr_html_(self) -> str: ...

def maxamp(
    request: str, skel: Skeleton, regions: Regions, fit: Optional[str] = None
) -> MaxAmp:
    """Called by :func:`raygait.maxamp`, which documents the request's keys."""

@final
class Envelope:
    """The largest feasible theta_max over a grid of two gait inputs."""

    @property
    def theta_max_deg(self) -> _F64:
        """(ny, nx), NaN where infeasible."""
    @property
    def amplitude_mm(self) -> _F64:
        """(ny, nx), NaN where infeasible."""
    @property
    def x(self) -> Tuple[str, _F64]: ...
    @property
    def y(self) -> Tuple[str, _F64]: ...
    def query(self, **kwargs: float) -> Dict[str, Any]:
        """``raygait envelope query --json``: a point by the axes' names,
        optionally with ``theta_max_deg=``, ``amplitude_mm=`` or ``value=``."""
    @staticmethod
    def load(path: str) -> "Envelope":
        """Reads an envelope file (``envelope.json``)."""
    @property
    def notes(self) -> List[str]:
        """The sweep's report lines (``warning: ...``, ``wrote PATH``)."""
    def to_dict(self) -> Dict[str, Any]:
        """The envelope file's object."""
    def save(self, path: str) -> None:
        """Writes the envelope file."""
    def _repr_html_(self) -> str: ...

def envelope(
    request: str,
    skel: Skeleton,
    regions: Regions,
    fit: Optional[str] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Envelope:
    """Called by :func:`raygait.envelope`, which documents the request's keys."""

def answer(
    kind: str,
    request: str,
    skeleton: Optional[Skeleton] = None,
    regions: Optional[Regions] = None,
    track: Optional[Track] = None,
    fit: Optional[str] = None,
) -> Tuple[str, List[str]]:
    """Answers the request of ``kind`` (``simulate``, ``hydro``, ``fit``,
    ``maxamp``, ``limits``, ``rigidity``, ``irjp``, ``sensitivity``,
    ``sobol``, ``morris``) given as JSON: the answer's JSON (the command's
    ``--json``) and the run's notes. Called by :func:`raygait.hydro`,
    :func:`raygait.limits`, :func:`raygait.rigidity`, :func:`raygait.irjp`,
    :func:`raygait.sensitivity_local`, :func:`raygait.sobol` and
    :func:`raygait.morris`."""
def report(
    request: str,
    skel: Skeleton,
    regions: Regions,
    track: Optional[Track] = None,
    fit: Optional[str] = None,
) -> Tuple[str, List[str]]:
    """Called by :func:`raygait.report`, which documents the request's keys:
    the answer's JSON (``report --json``) and the run's notes."""
def request_defaults(kind: str) -> str:
    """The default request of ``kind`` as JSON (the signatures' defaults)."""
def design(request: str, regions: Optional[Regions] = None) -> Tuple[str, List[str]]:
    """Answers the design request given as JSON; called by :func:`raygait.design`."""
def design_defaults() -> str:
    """The default design request as JSON (the signature's defaults)."""
