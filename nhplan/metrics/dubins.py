"""Dubins metric and steering: shortest forward-only paths of bounded curvature.

The six words ``LSL RSR RSL LSR RLR LRL`` are evaluated in closed form (Dubins 1957; formulas
after Shkel & Lumelsky 2001) by a compiled kernel, loaded on first use.
"""

from __future__ import annotations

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

__all__ = ["DUBINS_WORDS", "DubinsMetric", "dubins_distance", "dubins_path"]

#: The six Dubins words, in the kernel's order.
DUBINS_WORDS = ("LSL", "RSR", "RSL", "LSR", "RLR", "LRL")

_kernel_mod: ModuleType | None = None


def _main_thread() -> bool:
    # numba's default (workqueue) threading layer must not be entered from two threads at once
    return threading.current_thread() is threading.main_thread()


def _kernel() -> ModuleType:
    global _kernel_mod
    if _kernel_mod is None:
        from nhplan.metrics import _dubins_kernel

        _kernel_mod = _dubins_kernel
    return _kernel_mod


def dubins_path(
    q0: ArrayLike, q1: ArrayLike, radius: float, word: str | None = None
) -> SteeringPath | None:
    """The shortest Dubins path from ``q0`` to ``q1`` (or the one with ``word``).

    Parameters
    ----------
    q0, q1
        Poses ``(x, y, yaw)``; any yaw is accepted (it is wrapped).
    radius
        Minimum turning radius, metres (> 0).
    word
        ``None`` for the shortest path, else one of :data:`DUBINS_WORDS` (case-insensitive).

    Returns
    -------
    SteeringPath or None
        ``None`` only when the requested ``word`` cannot connect the poses.  The word always has
        three segments (a zero-length one is kept, so ``kinds`` is the word).

    Examples
    --------
    >>> import math
    >>> p = dubins_path((0, 0, 0), (4, 0, 0), 1.0)
    >>> p.word, p.segments, p.length
    ('LSL', (0.0, 4.0, 0.0), 4.0)
    >>> p = dubins_path((0, 0, 0), (4, 0, 0), 1.0, word="RLR")
    >>> p.word, round(p.length, 6)
    ('RLR', 6.283185)
    """
    a = wrapped(check_pose(q0, "q0"))
    b = wrapped(check_pose(q1, "q1"))
    r = check_radius(radius)
    group = "dubins_path" if word is None else "dubins_word"
    if group not in _jit.READY or "path_build" not in _jit.READY:
        _jit.need(group, "path_build")
    k = _kernel()
    if word is None:
        w, t, p, q = k.shortest(a[0], a[1], a[2], b[0], b[1], b[2], r)
    else:
        key = str(word).upper()
        if key not in DUBINS_WORDS:
            raise InputError(
                f"must be one of {', '.join(DUBINS_WORDS)}, got {word!r}", field="word"
            )
        w = DUBINS_WORDS.index(key)
        ok, t, p, q = k.fixed(w, a[0], a[1], a[2], b[0], b[1], b[2], r)
        if not ok:
            return None
    name = DUBINS_WORDS[w]
    return SteeringPath.build(a, b, r, name, tuple(name), (t * r, p * r, q * r))


def dubins_distance(
    Q0: ArrayLike, Q1: ArrayLike, radius: float, *, parallel: bool = False
) -> Any:
    """Shortest Dubins path lengths (metres) from poses ``Q0`` to poses ``Q1``.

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
        A float for two single poses, else an array ``(N,)``.  Not symmetric in general.

    Examples
    --------
    A car cannot drive straight back to a pose 1 m behind it, it must loop around:

    >>> import math
    >>> round(dubins_distance((0, 0, 0), (-1, 0, 0), 1.0), 6)
    7.283185
    >>> dubins_distance((0, 0, 0), [[4, 0, 0], [0, 2, math.pi]], 1.0)
    array([4.        , 3.14159265])
    """
    if single_pose(Q0) and single_pose(Q1):  # scalar fast path, no array machinery
        a0 = check_pose(Q0, "q0")
        b0 = check_pose(Q1, "q1")
        if "dubins_pair" not in _jit.READY:
            _jit.need("dubins_pair")
        return float(
            _kernel().pair_distance(a0[0], a0[1], a0[2], b0[0], b0[1], b0[2], check_radius(radius))
        )
    a, b, single = pair_arrays(Q0, Q1)
    r = check_radius(radius)
    out = np.empty(a.shape[0])
    k = _kernel()
    # coordinate columns, contiguous: the branch-free kernel then compiles to SIMD code
    ca = np.ascontiguousarray(a.T)
    cb = np.ascontiguousarray(b.T)
    use_all_cores = parallel and _main_thread()
    group = "dubins_parallel" if use_all_cores else "dubins_batch"
    if group not in _jit.READY:
        _jit.need(group)
    run = k.distances_v_parallel if use_all_cores else k.distances_v
    run(ca[0], ca[1], ca[2], cb[0], cb[1], cb[2], r, out)
    return float(out[0]) if single else out


@dataclass(frozen=True)
class DubinsMetric:
    """The Dubins distance and steering function for one turning radius (not symmetric).

    Examples
    --------
    >>> import math
    >>> m = DubinsMetric(1.0)
    >>> m
    DubinsMetric(radius=1.0, name='dubins', is_symmetric=False)
    >>> a, b = (0, 0, 0), (2, 1, math.pi / 2)
    >>> round(m.distance(a, b), 6), round(m.distance(b, a), 6)
    (2.570796, 5.712389)
    """

    radius: float
    name: str = "dubins"
    is_symmetric: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check_radius(self.radius))

    def distance(self, a: ArrayLike, b: ArrayLike) -> Any:
        """Length of the shortest path from ``a`` to ``b`` (see :func:`dubins_distance`).

        Examples
        --------
        >>> DubinsMetric(2.0).distance((0, 0, 0), (5, 0, 0))
        5.0
        """
        return dubins_distance(a, b, self.radius)

    def path(self, a: ArrayLike, b: ArrayLike) -> SteeringPath:
        """The shortest path from ``a`` to ``b``.

        Examples
        --------
        >>> import math
        >>> p = DubinsMetric(1.0).path((0, 0, 0), (0, 2, math.pi))
        >>> p.word, p.gears, round(p.length, 6)
        ('LSL', (1, 1, 1), 3.141593)
        """
        p = dubins_path(a, b, self.radius)
        assert p is not None  # the shortest path always exists
        return p
