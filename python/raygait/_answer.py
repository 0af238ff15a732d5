"""The answer of a question asked as a library request, and the helpers
that build a request's keys from Python objects (a gait, paths, counts)."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Sequence, Union

from ._raygait import Fit, Gait, InvalidError, Regions, Skeleton, Track
from . import _raygait

PathLike = Union[str, "os.PathLike[str]"]


def _count(name: str, value: int) -> int:
    """A count the request takes, refused here when negative (not an
    OverflowError deep in the bindings)."""
    n = int(value)
    if n < 0:
        raise InvalidError(f"{name}: {n} is negative: give a count >= 0")
    return n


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


def _gait_keys(gait: Union[Fit, Gait, Mapping[str, float], PathLike]) -> dict:
    """The request's gait keys of a Fit (held in memory, see
    :func:`_held_fit`), a Gait, a mapping of the gait keys, or a gait
    file's path (a ``fit --json`` output)."""
    if isinstance(gait, Fit):
        return {"gait": "<Fit>"}
    if isinstance(gait, Gait):
        return {"gait": gait.to_dict()}
    if isinstance(gait, Mapping):
        return {"gait": dict(gait)}
    return {"gait": os.fspath(gait)}


def _held_fit(gait: Any) -> Optional[str]:
    """A Fit's report as JSON, which stands in for its gait file (the gait
    with its covariance); None for any other gait."""
    return json.dumps(gait.to_dict()) if isinstance(gait, Fit) else None


def _ask(kind: str, request: dict, skel: Optional[Skeleton] = None,
         regions: Optional[Regions] = None, track: Optional[Track] = None,
         fit: Optional[str] = None) -> Answer:
    text, notes = _raygait.answer(kind, json.dumps(request), skel, regions, track, fit)
    return Answer(kind, json.loads(text), notes)


def _paths(paths: Union[PathLike, Sequence[PathLike]]) -> list:
    """One path or several, as the request's list of paths."""
    if isinstance(paths, (str, os.PathLike)):
        return [os.fspath(paths)]
    return [os.fspath(p) for p in paths]


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)
