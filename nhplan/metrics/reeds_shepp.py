"""Reeds-Shepp metric and steering: shortest paths of bounded curvature, forward and reverse.

All 48 words of Reeds & Shepp's sufficient family (CSC, CCC, CCCC, CCSC, CCSCC with time-flip
and reflection) are evaluated in closed form by a compiled kernel, loaded on first use.  Words
are written with a gear after each letter, e.g. ``"L+R-L+"``; zero-length segments are dropped.
"""

from __future__ import annotations

import math
import re
import threading
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from nhplan.errors import InputError
from nhplan.metrics import _jit
from nhplan.metrics.path import (
    SteeringPath,
    check_pose,
    check_radius,
    pair_arrays,
    single_pose,
    wrapped,
)

__all__ = ["ReedsSheppMetric", "reeds_shepp_distance", "reeds_shepp_path"]

#: Segments shorter than this (in radius units) are rounding noise and are dropped.
ZERO_SEGMENT = 1e-11
_LETTER = {1: "L", 0: "S", -1: "R"}
_WORD_RE = re.compile(r"(?:[LSR][+-]?)+")

_kernel_mod: ModuleType | None = None


_simd_mod: ModuleType | None = None


def _simd() -> ModuleType:
    global _simd_mod
    if _simd_mod is None:
        from nhplan.metrics import _rs_simd

        _simd_mod = _rs_simd
    return _simd_mod


def _main_thread() -> bool:
    # numba's default (workqueue) threading layer must not be entered from two threads at once
    return threading.current_thread() is threading.main_thread()


def _kernel() -> ModuleType:
    global _kernel_mod
    if _kernel_mod is None:
        from nhplan.metrics import _rs_kernel

        _kernel_mod = _rs_kernel
    return _kernel_mod


_letters_py: list[list[int]] = []


def _segments(k: int, segs: Any, r: float) -> tuple[tuple[str, ...], tuple[float, ...], str]:
    if not _letters_py:
        _letters_py.extend(_kernel().LETTERS.tolist())
    kinds: list[str] = []
    lengths: list[float] = []
    word: list[str] = []
    for code, d in zip(_letters_py[k], segs, strict=False):
        if code == 2 or -ZERO_SEGMENT < d < ZERO_SEGMENT:
            continue
        letter = _LETTER[code]
        kinds.append(letter)
        lengths.append(float(d) * r)
        word.append(letter + ("-" if d < 0.0 else "+"))
    return tuple(kinds), tuple(lengths), "".join(word)


def _matches(request: str, k: int, segs: Any) -> bool:
    """Whether candidate ``k`` with segments ``segs`` has the requested word."""
    letters = [c for c in _kernel().LETTERS[k].tolist() if c != 2]
    full = [(_LETTER[c], float(d)) for c, d in zip(letters, segs, strict=False)]
    kept = [(kd, d) for kd, d in full if abs(d) >= ZERO_SEGMENT]
    tokens = re.findall(r"([LSR])([+-]?)", request)
    for cand in (kept, full):
        if len(cand) != len(tokens):
            continue
        good = True
        for (kd, d), (want_kind, want_gear) in zip(cand, tokens, strict=True):
            if kd != want_kind:
                good = False
                break
            if want_gear and abs(d) >= ZERO_SEGMENT and (d < 0.0) != (want_gear == "-"):
                good = False
                break
        if good:
            return True
    return False


def reeds_shepp_path(
    q0: ArrayLike, q1: ArrayLike, radius: float, word: str | None = None
) -> SteeringPath | None:
    """The shortest Reeds-Shepp path from ``q0`` to ``q1`` (or the shortest with ``word``).

    Parameters
    ----------
    q0, q1
        Poses ``(x, y, yaw)``; any yaw is accepted (it is wrapped).
    radius
        Minimum turning radius, metres (> 0).
    word
        ``None`` for the shortest path; else letters with optional gears, e.g. ``"L+R-L+"`` or
        ``"LRL"`` (any gears).  A word matches a candidate with or without its zero-length
        segments.

    Returns
    -------
    SteeringPath or None
        ``None`` only when no candidate has the requested ``word``.

    Examples
    --------
    Backing up 1 m is the shortest way to a pose 1 m behind:

    >>> p = reeds_shepp_path((0, 0, 0), (-1, 0, 0), 1.0)
    >>> p.word, round(p.length, 12)
    ('S-', 1.0)

    A sideways shift of 1 m needs gear changes (``cusps`` are metres from the start):

    >>> p = reeds_shepp_path((0, 0, 0), (1, 1, 0), 1.0)
    >>> p.word, [round(c, 6) for c in p.cusps]
    ('R-L+R+L-', [0.194601, 1.98593])
    >>> reeds_shepp_path((0, 0, 0), (2, 0, 0), 1.0, word="S-") is None
    True
    """
    a = wrapped(check_pose(q0, "q0"))
    b = wrapped(check_pose(q1, "q1"))
    r = check_radius(radius)
    group = "rs_path" if word is None else "rs_word"
    if group not in _jit.READY or "path_build" not in _jit.READY:
        _jit.need(group, "path_build")
    kern = _kernel()
    if word is None:
        k, *segs = kern.shortest(a[0], a[1], a[2], b[0], b[1], b[2], r)
    else:
        request = str(word).upper().replace(" ", "")
        if not _WORD_RE.fullmatch(request):
            raise InputError(
                f"must be letters L/S/R each with an optional +/-, got {word!r}", field="word"
            )
        all_segs, ok = kern.all_candidates(a[0], a[1], a[2], b[0], b[1], b[2], r)
        best = math.inf
        k = -1
        for c in np.flatnonzero(ok).tolist():
            if _matches(request, c, all_segs[c]):
                length = float(np.abs(all_segs[c]).sum())
                if length < best:
                    best, k = length, c
        if k < 0:
            return None
        segs = all_segs[k].tolist()
    kinds, lengths, name = _segments(k, segs, r)
    return SteeringPath.build(a, b, r, name, kinds, lengths)


def reeds_shepp_distance(
    Q0: ArrayLike, Q1: ArrayLike, radius: float, *, parallel: bool = False
) -> Any:
    """Shortest Reeds-Shepp path lengths (metres) from poses ``Q0`` to poses ``Q1``.

    Parameters
    ----------
    Q0, Q1
        Arrays ``(N, 3)`` of ``(x, y, yaw)``, or single poses ``(3,)``; one pose is paired with
        every row of the other.
    radius
        Minimum turning radius, metres.
    parallel
        Spread a batch over all CPU cores (numba threads; only from the main thread).  Off by
        default: the serial batch kernel is branch-free SIMD code and on a shared machine
        usually as fast.

    Returns
    -------
    float or ndarray
        A float for two single poses, else an array ``(N,)``.  Symmetric: d(a, b) = d(b, a).

    Examples
    --------
    >>> reeds_shepp_distance((0, 0, 0), (-1, 0, 0), 1.0)
    1.0
    >>> reeds_shepp_distance((0, 0, 0), [[-1, 0, 0], [4, 0, 0]], 1.0)
    array([1., 4.])
    """
    if single_pose(Q0) and single_pose(Q1):  # scalar fast path, no array machinery
        a0 = check_pose(Q0, "q0")
        b0 = check_pose(Q1, "q1")
        if "rs_pair" not in _jit.READY:
            _jit.need("rs_pair")
        return float(
            _kernel().pair_distance(a0[0], a0[1], a0[2], b0[0], b0[1], b0[2], check_radius(radius))
        )
    a, b, single = pair_arrays(Q0, Q1)
    r = check_radius(radius)
    out = np.empty(a.shape[0])
    use_all_cores = parallel and _main_thread()
    group = "rs_parallel" if use_all_cores else "rs_batch"
    if group not in _jit.READY:
        _jit.need(group)
    if use_all_cores:
        _kernel().distances_parallel(a, b, r, out)  # the scalar kernel with pruning, on all cores
    else:
        ca = np.ascontiguousarray(a.T)
        cb = np.ascontiguousarray(b.T)
        _simd().distances_v(ca[0], ca[1], ca[2], cb[0], cb[1], cb[2], r, out)
    return float(out[0]) if single else out


@dataclass(frozen=True)
class ReedsSheppMetric:
    """The Reeds-Shepp distance and steering function for one turning radius (symmetric).

    Examples
    --------
    >>> m = ReedsSheppMetric(1.0)
    >>> m
    ReedsSheppMetric(radius=1.0, name='reeds_shepp', is_symmetric=True)
    >>> m.distance((0, 0, 0), (1, 1, 0)) == m.distance((1, 1, 0), (0, 0, 0))
    True
    """

    radius: float
    name: str = "reeds_shepp"
    is_symmetric: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check_radius(self.radius))

    def distance(self, a: ArrayLike, b: ArrayLike) -> Any:
        """Length of the shortest path between ``a`` and ``b`` (:func:`reeds_shepp_distance`).

        Examples
        --------
        >>> ReedsSheppMetric(2.0).distance((0, 0, 0), (-3, 0, 0))
        3.0
        """
        return reeds_shepp_distance(a, b, self.radius)

    def path(self, a: ArrayLike, b: ArrayLike) -> SteeringPath:
        """The shortest path from ``a`` to ``b``.

        Examples
        --------
        >>> p = ReedsSheppMetric(1.0).path((0, 0, 0), (1, 1, 0))
        >>> p.word, p.gears
        ('R-L+R+L-', (-1, 1, 1, -1))
        """
        p = reeds_shepp_path(a, b, self.radius)
        assert p is not None  # the shortest path always exists
        return p
