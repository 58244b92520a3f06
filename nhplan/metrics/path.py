"""The steering path type shared by the Dubins and Reeds-Shepp metrics, and input checks.

A :class:`SteeringPath` is a sequence of circular arcs of the minimum turning radius (``L`` =
left, ``R`` = right) and straight lines (``S``), each driven forward or in reverse.  Poses along
it come from the closed-form arc/line formulas, never from numerical integration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.errors import InputError
from nhplan.metrics import _jit

__all__ = ["SteeringPath"]

FloatArray = NDArray[np.float64]
_TWO_PI = 2.0 * math.pi
_KIND_CODE = {"L": 1.0, "S": 0.0, "R": -1.0}


_path_kernel_mod: ModuleType | None = None


def _path_kernel() -> ModuleType:
    global _path_kernel_mod
    if _path_kernel_mod is None:
        from nhplan.metrics import _path_kernel as mod

        _path_kernel_mod = mod
    return _path_kernel_mod


def _wrap(a: float) -> float:
    w = (a + math.pi) % _TWO_PI - math.pi
    return w - _TWO_PI if w >= math.pi else w


@dataclass(frozen=True, eq=False)
class SteeringPath:
    """A shortest (or fixed-word) Dubins or Reeds-Shepp path between two poses.

    Attributes
    ----------
    q0, q1
        Start and goal poses ``(x, y, yaw)``, yaw wrapped to ``[-pi, pi)``.
    radius
        Turning radius of the arcs, metres.
    word
        Dubins: one of ``LSL RSR RSL LSR RLR LRL`` (always three letters, zero-length segments
        kept).  Reeds-Shepp: letters with gears, e.g. ``"L+R-L+"``, zero-length segments dropped
        (the empty string for coincident poses).
    kinds
        ``'L'``, ``'S'`` or ``'R'`` for each segment of ``segments``.
    segments
        Signed segment lengths in metres (negative = driven in reverse).
    length
        Total length, the sum of ``|segments|``, metres.

    Examples
    --------
    Paths come from :func:`~nhplan.metrics.dubins_path` and
    :func:`~nhplan.metrics.reeds_shepp_path`:

    >>> from nhplan.metrics import reeds_shepp_path
    >>> reeds_shepp_path((0, 0, 0), (-1, 0, 0), 1.0)
    SteeringPath(q0=(0.0, 0.0, 0.0), q1=(-1.0, 0.0, 0.0), radius=1.0, word='S-', kinds=('S',),
                 segments=(-1.0,), length=1.0)
    """

    q0: tuple[float, float, float]
    q1: tuple[float, float, float]
    radius: float
    word: str
    kinds: tuple[str, ...]
    segments: tuple[float, ...]
    length: float
    _starts: FloatArray = field(repr=False, default_factory=lambda: np.empty((0, 3)))
    _codes: FloatArray = field(repr=False, default_factory=lambda: np.empty(0))
    _segs: FloatArray = field(repr=False, default_factory=lambda: np.empty(0))
    _end: tuple[float, float, float] = field(repr=False, default=(0.0, 0.0, 0.0))

    @classmethod
    def build(
        cls,
        q0: tuple[float, float, float],
        q1: tuple[float, float, float],
        radius: float,
        word: str,
        kinds: tuple[str, ...],
        segments: tuple[float, ...],
    ) -> SteeringPath:
        """Assemble a path and precompute (closed form) the pose at the start of each segment.

        ``segments`` must take ``q0`` to ``q1``; this is not checked (the metrics call it with
        the segments they solved for).

        Examples
        --------
        >>> p = SteeringPath.build((0, 0, 0), (2, 0, 0), 1.0, "S+", ("S",), (2.0,))
        >>> p.length, p.end
        (2.0, (2.0, 0.0, 0.0))
        """
        codes = np.array([_KIND_CODE[k] for k in kinds], dtype=float)
        segs = np.array(segments, dtype=float)
        if "path_build" not in _jit.READY:
            _jit.need("path_build")
        starts, x, y, th = _path_kernel().starts(codes, segs, q0[0], q0[1], q0[2], radius)
        length = float(sum(abs(d) for d in segments))
        return cls(q0, q1, radius, word, kinds, segments, length, starts, codes, segs, (x, y, th))

    # ---- derived properties
    @property
    def gears(self) -> tuple[int, ...]:
        """+1 (forward) or -1 (reverse) for each segment (zero-length counts as forward).

        Examples
        --------
        >>> from nhplan.metrics import reeds_shepp_path
        >>> reeds_shepp_path((0, 0, 0), (1, 1, 0), 1.0).gears
        (-1, 1, 1, -1)
        """
        return tuple(-1 if d < 0.0 else 1 for d in self.segments)

    @property
    def cusps(self) -> tuple[float, ...]:
        """Arc lengths (metres from q0) where the gear changes, between non-empty segments.

        Examples
        --------
        >>> from nhplan.metrics import reeds_shepp_path
        >>> p = reeds_shepp_path((0, 0, 0), (1, 1, 0), 1.0)
        >>> p.word, [round(s, 6) for s in p.cusps]
        ('R-L+R+L-', [0.194601, 1.98593])
        """
        out: list[float] = []
        s = 0.0
        prev = 0
        for d in self.segments:
            if d != 0.0:
                g = -1 if d < 0.0 else 1
                if prev and g != prev:
                    out.append(s)
                prev = g
            s += abs(d)
        return tuple(out)

    @property
    def end(self) -> tuple[float, float, float]:
        """The pose the segments actually reach (closed form), yaw wrapped; equals ``q1``.

        Examples
        --------
        >>> from nhplan.metrics import reeds_shepp_path
        >>> p = reeds_shepp_path((0, 0, 0), (1, 1, 0), 1.0)
        >>> [round(v, 9) for v in p.end]
        [1.0, 1.0, 0.0]
        """
        x, y, th = self._end
        return x, y, _wrap(th)

    # ---- evaluation
    def interpolate(self, s: ArrayLike) -> FloatArray:
        """Poses ``(N, 3)`` at arc lengths ``s`` (metres from q0, in ``[0, length]``).

        A scalar ``s`` gives shape ``(3,)``.  At a segment boundary the later segment is used (the
        pose is the same).  Values outside ``[0, length]`` raise :class:`InputError`.

        Examples
        --------
        >>> from nhplan.metrics import reeds_shepp_path
        >>> p = reeds_shepp_path((0, 0, 0), (-1, 0, 0), 1.0)
        >>> p.interpolate(0.5)
        array([-0.5,  0. ,  0. ])
        >>> p.interpolate([0.0, 1.0])
        array([[ 0.,  0.,  0.],
               [-1.,  0.,  0.]])
        >>> p.interpolate(2.0)
        Traceback (most recent call last):
        ...
        nhplan.errors.InputError: field 's': arc lengths must lie in [0, 1.0]
        """
        arr = np.asarray(s, dtype=float)
        scalar = arr.ndim == 0
        flat = arr.reshape(-1)
        tol = 1e-9 * max(1.0, self.length)
        if not np.all(np.isfinite(flat)) or np.any(flat < -tol) or np.any(flat > self.length + tol):
            raise InputError(f"arc lengths must lie in [0, {self.length}]", field="s")
        if not self.segments:
            out = np.tile(np.asarray(self.q0, dtype=float), (flat.shape[0], 1))
            return out[0] if scalar else out
        starts, kinds, segs = self._starts, self._codes, self._segs
        bounds = np.concatenate(([0.0], np.cumsum(np.abs(segs))))
        flat = np.clip(flat, 0.0, self.length)
        idx = np.searchsorted(bounds, flat, side="right") - 1
        idx = np.clip(idx, 0, len(self.segments) - 1).astype(np.int64)
        ds = np.minimum(flat - bounds[idx], np.abs(segs)[idx])
        out = np.empty((flat.shape[0], 3))
        if "path_evaluate" not in _jit.READY:
            _jit.need("path_evaluate")
        _path_kernel().evaluate(starts, kinds, segs, self.radius, idx, ds, out)
        return out[0] if scalar else out

    def sample(self, step: float) -> tuple[FloatArray, NDArray[np.int8]]:
        """Poses along the path at most ``step`` metres apart, with the gear of each.

        Returns ``(poses (N, 3), gears (N,))``.  The first pose is ``q0``; the last is the
        closed-form end of the last segment (equal to ``q1`` within rounding, not copied from
        it).  Each non-empty segment is split into equal pieces no longer than ``step``.  Where
        two segments of the same gear meet, their shared pose appears once.  At a cusp (gear
        change) the cusp pose appears twice: first with the old gear, then with the new one, so
        the gear sequence is unambiguous: ``gears[i]`` is the gear of the segment pose ``i``
        belongs to.  A zero-length path gives the single pose ``q0`` with gear ``[+1]``.

        Examples
        --------
        >>> from nhplan.metrics import reeds_shepp_path
        >>> poses, gears = reeds_shepp_path((0, 0, 0), (-1, 0, 0), 1.0).sample(0.4)
        >>> poses[:, 0].round(6), gears
        (array([ 0.      , -0.333333, -0.666667, -1.      ]), array([-1, -1, -1, -1], dtype=int8))
        """
        try:
            step = float(step)
        except (TypeError, ValueError):
            raise InputError(f"must be a number, got {step!r}", field="step") from None
        if not (math.isfinite(step) and step > 0.0):
            raise InputError(f"must be a positive finite number, got {step}", field="step")
        if self.length == 0.0:
            return np.asarray(self.q0, dtype=float).reshape(1, 3), np.ones(1, dtype=np.int8)
        if "path_sample" not in _jit.READY:
            _jit.need("path_sample")
        poses, gears = _path_kernel().sample(
            self._starts, self._codes, self._segs, self.radius, step
        )
        return poses, gears

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready description (word, kinds, signed segments, length, cusps).

        Examples
        --------
        >>> from nhplan.metrics import reeds_shepp_path
        >>> reeds_shepp_path((0, 0, 0), (-1, 0, 0), 1.0).to_dict()
        {'q0': [0.0, 0.0, 0.0], 'q1': [-1.0, 0.0, 0.0], 'radius': 1.0, 'word': 'S-', 'kinds': ['S'],
         'segments': [-1.0], 'length': 1.0, 'cusps': []}
        """
        return {
            "q0": list(self.q0),
            "q1": list(self.q1),
            "radius": self.radius,
            "word": self.word,
            "kinds": list(self.kinds),
            "segments": list(self.segments),
            "length": self.length,
            "cusps": list(self.cusps),
        }


# ---- input checks shared by the metrics


def check_radius(radius: Any) -> float:
    """A finite positive turning radius, or :class:`InputError`."""
    try:
        r = float(radius)
    except (TypeError, ValueError):
        raise InputError(f"must be a number, got {radius!r}", field="radius") from None
    if not (math.isfinite(r) and r > 0.0):
        raise InputError(f"must be a positive finite number, got {r}", field="radius")
    return r


def check_pose(q: Any, name: str) -> tuple[float, float, float]:
    """One pose ``(x, y, yaw)`` as floats (yaw not yet wrapped), or :class:`InputError`."""
    try:
        a, b, c = q
        x, y, th = float(a), float(b), float(c)
    except (TypeError, ValueError):
        raise InputError(f"must be a pose (x, y, yaw), got {q!r}", field=name) from None
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(th)):
        raise InputError(f"must be finite, got {(x, y, th)}", field=name)
    return x, y, th


def single_pose(q: Any) -> bool:
    """Cheap test: is ``q`` one pose (a 3-tuple/list of numbers, a ``Pose`` or an array (3,))?"""
    if isinstance(q, tuple | list):
        return len(q) == 3 and isinstance(q[0], float | int | np.floating | np.integer)
    if isinstance(q, np.ndarray):
        return q.shape == (3,)
    return type(q).__name__ == "Pose"


def check_poses(q: Any, name: str) -> tuple[FloatArray, bool]:
    """Poses as a float array ``(N, 3)`` and whether a single pose ``(3,)`` was given."""
    try:
        arr = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise InputError("must be an array of poses (x, y, yaw)", field=name) from None
    single = arr.ndim == 1
    if single:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"must have shape (N, 3) or (3,), got {np.shape(q)}", field=name)
    if not np.all(np.isfinite(arr)):
        raise InputError("must be finite (no NaN or inf)", field=name)
    return arr, single


def pair_arrays(Q0: Any, Q1: Any) -> tuple[FloatArray, FloatArray, bool]:
    """Two pose arrays broadcast to a common ``(N, 3)``, C-contiguous; and whether both single."""
    a, s0 = check_poses(Q0, "q0")
    b, s1 = check_poses(Q1, "q1")
    if a.shape[0] != b.shape[0]:
        if a.shape[0] == 1:
            a = np.broadcast_to(a, b.shape)
        elif b.shape[0] == 1:
            b = np.broadcast_to(b, a.shape)
        else:
            raise InputError(
                f"cannot pair {a.shape[0]} start poses with {b.shape[0]} goal poses", field="q1"
            )
    return np.ascontiguousarray(a), np.ascontiguousarray(b), s0 and s1


def wrapped(q: tuple[float, float, float]) -> tuple[float, float, float]:
    """The pose with its yaw wrapped to ``[-pi, pi)``."""
    return q[0], q[1], _wrap(q[2])
