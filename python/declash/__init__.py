"""declash: find and repair self-collisions in motion data, from Python.

The same engine as the ``declash`` command, on numpy arrays you already hold or on declash files:

    >>> import declash
    >>> skel = declash.Skeleton.preset("smpl24")
    >>> result = declash.check(skel, rotations)          # rotations: [N, J, 4], xyzw
    >>> result.colliding.sum(), result.pairs[0]["name"]
    >>> fixed = declash.repair(skel, rotations, clips=[120, 300])
    >>> fixed.rotations                                   # a new array; the input is never modified

Parameters are the command line's, by the same names and with the same defaults (``rho=0.04``,
``lambda_=1.0`` for ``--lambda``, ``method="separate"``, ``steps=120``, ``threads=None`` for all cores, ...),
checked by the same code, so a result is bit-identical to what the CLI writes for the same input.

Errors are exceptions carrying the CLI's exit code (``exit_code``): :class:`UsageError` (64),
:class:`DataError` (65), :class:`IOError` (66, 73, 74), :class:`InternalError` (70).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np

from . import _declash
from ._declash import (  # noqa: F401  (re-exported)
    STATUS_NAMES,
    DataError,
    Error,
    InternalError,
    IOError,
    Skeleton,
    UsageError,
)

__all__ = [
    "Skeleton", "check", "repair", "check_file", "repair_file", "open", "CheckResult", "RepairResult",
    "DeclashFile", "STATUS_NAMES", "Error", "UsageError", "DataError", "IOError", "InternalError",
]
__version__ = getattr(_declash, "__version__", "0")

Clips = Optional[Sequence[Union[int, tuple]]]


@dataclass
class CheckResult:
    """What detection found, one entry per frame (numpy arrays of length N)."""

    status: np.ndarray               #: uint8 status code per frame; names in STATUS_NAMES
    energy_before: np.ndarray        #: float32, m^2: sphere + lambda * capsule penetration energy
    penetration_before: np.ndarray   #: float32, m: deepest single penetration (0 when clean)
    pairs: list                      #: one dict per tested pair: name, kind, a, b, frames_before (, frames_after)
    summary: dict = field(repr=False)  #: the CLI's JSON summary (``--json``), as a dict

    @property
    def colliding(self) -> np.ndarray:
        """bool per frame: E > 0 before any repair."""
        return self.energy_before > 0

    def status_names(self) -> list:
        """The status of every frame as text ("clean", "invalid", ...)."""
        return [STATUS_NAMES[s] for s in self.status]


@dataclass
class RepairResult(CheckResult):
    """A repair: the repaired rotations (a new array, the input's dtype and quat_order) and per-frame stats."""

    rotations: np.ndarray = None        #: [N, J, 4] repaired quaternions
    energy_after: np.ndarray = None     #: float32, m^2
    penetration_after: np.ndarray = None  #: float32, m
    steps: np.ndarray = None            #: int32 gradient steps taken
    rotation_change: np.ndarray = None  #: float32, radians: largest joint rotation change of the frame

    @property
    def colliding_after(self) -> np.ndarray:
        """bool per frame: E > 0 in the pose returned."""
        return self.energy_after > 0


def _result(raw: dict, cls):
    raw = dict(raw)
    raw["summary"] = json.loads(raw.pop("summary_json"))
    return cls(**raw)


def check(skeleton: Skeleton, rotations: np.ndarray, root_translation: Optional[np.ndarray] = None,
          clips: Clips = None, quat_order: str = "xyzw", fps: float = 30.0, **params: Any) -> CheckResult:
    """Detect self-collisions in ``rotations`` ([N, J, 4] local quaternions, float32 or float64, any strides).

    clips: None (all frames one clip), a list of frame counts, or (name, frame count) pairs summing to N.
    quat_order: "xyzw" (scipy, PyTorch3D's default is wxyz: say so) or "wxyz".
    params: the CLI's model flags (rho, lambda_, exclude_depth, exclude_rest_overlaps, quat_tolerance,
    renormalize) and threads, batch_frames, shard_frames, log_level. The GIL is released while it runs;
    Ctrl-C interrupts it (KeyboardInterrupt).
    """
    return _result(_declash._check(skeleton, rotations, root_translation, clips, quat_order, fps, **params), CheckResult)


def repair(skeleton: Skeleton, rotations: np.ndarray, root_translation: Optional[np.ndarray] = None,
           clips: Clips = None, quat_order: str = "xyzw", fps: float = 30.0, method: str = "separate",
           **params: Any) -> RepairResult:
    """Repair the colliding frames of ``rotations``; returns new rotations and per-frame statistics.

    The input is never modified. Frames that do not collide come back bit-identical (float64 too).
    method: "separate" (the CLI's default) or "seed". params: as :func:`check`, plus the repair flags
    (step_size, steps, tolerance, margin, prior_weight, falloff_frames). The root is never moved.
    """
    raw = _declash._repair(skeleton, rotations, root_translation, clips, quat_order, fps, method=method, **params)
    return _result(raw, RepairResult)


def _path_or_none(path: Optional[str]) -> Optional[str]:
    return None if path is None else os.fspath(path)


def check_file(path: str, frames_out: Optional[str] = None, force: bool = False,
               progress: Optional[Callable[[int, int], None]] = None, report: Optional[str] = None,
               **params: Any) -> dict:
    """``declash check path [--frames-out F] [--report PAGE]``: returns the JSON summary as a dict.

    progress(done, total) is called after each shard, with the GIL held; raising from it cancels the run.
    report: also write the HTML report there (needs frames_out), the page ``declash report`` would make.
    """
    return json.loads(_declash._check_file(os.fspath(path), _path_or_none(frames_out), _path_or_none(report), force,
                                          progress, **params))


def repair_file(input: str, output: str, force: bool = False,
                progress: Optional[Callable[[int, int], None]] = None, method: str = "separate",
                report: Optional[str] = None, **params: Any) -> dict:
    """``declash repair input -o output [--report PAGE]``: the same bytes as the CLI; returns the JSON summary.

    An existing output needs force=True (declash.IOError otherwise); an output that is the input is a
    UsageError. The output appears under its name only when complete. report: also write the HTML report
    of the repair there, the page ``declash report output --original input`` would make.
    """
    return json.loads(_declash._repair_file(os.fspath(input), os.fspath(output), _path_or_none(report), force, progress,
                                           method=method, **params))


class DeclashFile:
    """A declash.motion file opened for reading; use :func:`open`. Datasets are read when asked for."""

    def __init__(self, path: str):
        self._file = _declash._File(os.fspath(path))

    path = property(lambda self: self._file.path)
    skeleton = property(lambda self: self._file.skeleton, doc="The file's Skeleton.")
    num_frames = property(lambda self: self._file.num_frames)
    clips = property(lambda self: self._file.clips, doc="[{name, start, length, fps}] in file order.")
    quat_order = property(lambda self: self._file.quat_order, doc="The order the file stores.")
    has_frames = property(lambda self: self._file.has_frames, doc="False for a check --frames-out statistics file.")
    provenance = property(lambda self: self._file.provenance, doc="/provenance attributes (empty if none).")

    def frames(self, start: int = 0, stop: Optional[int] = None, quat_order: str = "xyzw"):
        """(rotations [n, J, 4] float32, root_translation [n, 3] float32) for frames [start, stop)."""
        return self._file.frames(start, stop, quat_order)

    def clip_frames(self, name: str, quat_order: str = "xyzw"):
        """frames() of one clip, by name."""
        for c in self.clips:
            if c["name"] == name:
                return self.frames(c["start"], c["start"] + c["length"], quat_order)
        raise UsageError(f"{self.path}: no clip named {name!r}")

    def dataset(self, name: str) -> np.ndarray:
        """Any numeric dataset, whole, e.g. "/stats/frames/status" or "/stats/clips/colliding_before"."""
        return self._file.dataset(name)

    def list(self, group: str = "/") -> list:
        """Names directly under a group, e.g. list("/stats")."""
        return self._file.list(group)

    @property
    def stats(self) -> dict:
        """Every dataset under /stats as a lazily read mapping {"/stats/frames/status": loader, ...}."""
        out = {}

        def walk(group):
            for name in self.list(group):
                full = f"{group.rstrip('/')}/{name}"
                try:
                    out[full] = _Lazy(self, full)
                    self.list(full)
                    del out[full]
                    walk(full)
                except DataError:
                    pass
        if "stats" in self.list("/"):
            walk("/stats")
        return out

    def close(self) -> None:
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self) -> str:
        return f"<declash file {self.path!r}: {self.num_frames} frames, {len(self.clips)} clips>"


class _Lazy:
    """A dataset read on first call."""

    def __init__(self, file: DeclashFile, name: str):
        self._file, self.name = file, name

    def __call__(self) -> np.ndarray:
        return self._file.dataset(self.name)

    def __repr__(self) -> str:
        return f"<lazy {self.name}>"


def open(path: str) -> DeclashFile:  # noqa: A001  (as builtins.open / h5py.File)
    """Open a declash file for reading; the file is checked in a child process first, so a corrupt or
    hostile file raises declash.DataError rather than crashing the interpreter."""
    return DeclashFile(path)
