"""Type stubs of the Rust extension raygait._raygait (re-exported by raygait)."""

from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]

class Error(ValueError):
    """An error raised by raygait: bad input, bad settings or an unreadable
    file. The message is the one the command line prints after ``error: ``."""

class Skeleton:
    """A validated fin skeleton (rest pose), built once and never changed."""

    @staticmethod
    def from_csv(path: str, max_rest_z: Optional[float] = None) -> Skeleton:
        """Reads a joint table CSV (``radial,joint,x,y,z``, mm)."""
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
    def joints(self) -> F64:
        """Rest joints (n_joints, 5): radial, joint, x, y, z (mm)."""

class Gait:
    """The gait inputs: theta_max and delta in degrees, phase in cycles."""

    theta_max_deg: float
    nc: float
    ns: float
    delta_deg: float
    phase: float
    def __init__(
        self, theta_max_deg: float, nc: float, ns: float, delta_deg: float, phase: float = 0.0
    ) -> None: ...
    def to_dict(self) -> Dict[str, float]:
        """The gait as a dict of the constructor's keys."""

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

class Simulation:
    """One gait simulated over a cycle."""

    positions: Optional[F64]
    """Joint positions (steps, n_joints, 3), rows as Skeleton.joints; None
    with positions=False."""
    strain: Optional[F64]
    """Link strain (steps, n_links), fractions; None with positions=False."""
    peak_strain: F64
    """Peak strain per link (n_links,)."""
    links: F64
    """(n_links, 2): radial r and joint s of link (r,s)-(r+1,s)."""
    @property
    def margin_amplitude_mm(self) -> float:
        """Largest peak-to-peak margin displacement (mm)."""
    @property
    def up_down_ratio(self) -> Optional[float]:
        """Up:down flap ratio; None when the margin never goes down."""
    def to_dict(self) -> Dict[str, Any]:
        """The summary, as ``raygait simulate --json`` prints it."""

def simulate(skel: Skeleton, gait: Gait, steps: int = 100, positions: bool = True) -> Simulation:
    """Simulates one gait cycle at ``steps`` samples. ``positions=False``
    skips recording joint positions and per-sample strain (the fast path:
    peak strains and the summary only)."""

class Verdict:
    """A feasibility verdict of one gait under regional limits."""

    @property
    def feasible(self) -> bool: ...
    @property
    def exceed_area_fraction(self) -> float: ...
    @property
    def regions(self) -> List[Dict[str, Any]]:
        """Per region: the dicts of the CLI's ``regions`` list."""
    def to_dict(self) -> Dict[str, Any]:
        """The verdict keys of ``raygait simulate --regions ... --json``."""

def verdict(
    skel: Skeleton, gait: Gait, regions: Regions, level: float = 0.0, steps: int = 100
) -> Verdict:
    """Judges a gait against the regional limits mean - level*SD."""

class Track:
    """A validated fin-edge track: margin displacement (mm) at chord
    stations over time (s)."""

    @staticmethod
    def from_csv(path: str) -> Track:
        """Reads a tidy track CSV (``t,station,z[,likelihood]``)."""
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
    def columns(self) -> Dict[str, F64]:
        """Usable samples: ``t``, ``station``, ``z``, ``likelihood`` arrays."""
    def __len__(self) -> int: ...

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
    def to_dict(self) -> Dict[str, Any]:
        """The report, as ``raygait fit --json`` prints it."""
    def curves(self, skel: Skeleton, track: Track, points: int = 200) -> Dict[str, Any]:
        """Model and data over one cycle (z / chord), for a figure: keys
        stations, cycle, model, unconstrained, data."""

def fit(
    request: str,
    skel: Skeleton,
    track: Track,
    regions: Optional[Regions] = None,
    progress: Optional[Callable[[str, int, float], Any]] = None,
) -> Fit:
    """Called by :func:`raygait.fit`, which documents the request's keys."""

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
    def to_dict(self) -> Dict[str, Any]:
        """The answer, as ``raygait maxamp --json`` prints it."""

def maxamp(
    request: str, skel: Skeleton, regions: Regions, fit: Optional[str] = None
) -> MaxAmp:
    """Called by :func:`raygait.maxamp`, which documents the request's keys."""

class Envelope:
    """The largest feasible theta_max over a grid of two gait inputs."""

    @property
    def theta_max_deg(self) -> F64:
        """(ny, nx), NaN where infeasible."""
    @property
    def amplitude_mm(self) -> F64:
        """(ny, nx), NaN where infeasible."""
    @property
    def x(self) -> Tuple[str, F64]: ...
    @property
    def y(self) -> Tuple[str, F64]: ...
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
def request_defaults(kind: str) -> str:
    """The default request of ``kind`` as JSON (the signatures' defaults)."""
def design(request: str, regions: Optional[Regions] = None) -> Tuple[str, List[str]]:
    """Answers the design request given as JSON; called by :func:`raygait.design`."""
def design_defaults() -> str:
    """The default design request as JSON (the signature's defaults)."""
