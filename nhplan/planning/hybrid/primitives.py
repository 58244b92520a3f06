"""Motion primitives of the kinematic car as exact circular arcs and straight lines.

A primitive is a motion of signed arc length ``s`` (negative = reverse) at constant curvature
``kappa`` (``|kappa| <= 1/r_min``; positive turns left).  Its poses relative to the pose it starts
from do not depend on that pose, so they are computed once (:func:`arc_offsets`) and placed at many
parents with one vectorized rigid transform (:func:`place`).  Dense sampling for the output path
uses the same closed form, so a returned path lies exactly on the curves that were checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import wrap_angle

__all__ = ["Primitive", "arc_offsets", "arc_poses", "make_primitives", "place"]

FloatArray = NDArray[np.float64]


def arc_offsets(kappa: float, s: FloatArray) -> FloatArray:
    """Poses ``(N, 3)`` reached from ``(0, 0, 0)`` after signed arc lengths ``s`` at ``kappa``.

    Exact: ``x = sin(kappa s)/kappa``, ``y = (1 - cos(kappa s))/kappa`` (the limit ``x = s``,
    ``y = 0`` for a straight line).  Yaw is not wrapped (it is a relative angle).

    Examples
    --------
    A quarter circle of radius 2 (``pi`` m of arc) ends 2 m ahead and 2 m left, turned 90 degrees:

    >>> arc_offsets(0.5, np.array([math.pi])).round(6).tolist()
    [[2.0, 2.0, 1.570796]]
    >>> arc_offsets(0.0, np.array([1.0, -1.0])).tolist()
    [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
    """
    s = np.asarray(s, dtype=float)
    if abs(kappa) < 1e-12:
        return np.stack([s, np.zeros_like(s), np.zeros_like(s)], axis=-1)
    th = kappa * s
    return np.stack([np.sin(th) / kappa, (1.0 - np.cos(th)) / kappa, th], axis=-1)


def place(parents: FloatArray, offsets: FloatArray) -> FloatArray:
    """Compose parent poses ``(P, 3)`` with relative offsets ``(M, 3)`` -> ``(P, M, 3)``.

    Yaw is wrapped to ``[-pi, pi)``.

    Examples
    --------
    One metre ahead of a pose facing north is one metre north of it:

    >>> place(np.array([[1.0, 2.0, math.pi / 2]]), np.array([[1.0, 0.0, 0.0]])).round(6).tolist()
    [[[1.0, 3.0, 1.570796]]]
    """
    p = np.asarray(parents, dtype=float).reshape(-1, 3)
    c = np.cos(p[:, 2])[:, None]
    sn = np.sin(p[:, 2])[:, None]
    ox, oy, oth = offsets[None, :, 0], offsets[None, :, 1], offsets[None, :, 2]
    x = p[:, 0:1] + c * ox - sn * oy
    y = p[:, 1:2] + sn * ox + c * oy
    th = wrap_angle(p[:, 2:3] + oth)
    return np.stack([x, y, np.broadcast_to(th, x.shape)], axis=-1)


def arc_poses(q0: FloatArray, kappa: float, length: float, step: float) -> FloatArray:
    """Poses along the arc from ``q0`` of signed ``length``, spaced at most ``step`` apart
    (first = ``q0``, last = the exact end).

    Examples
    --------
    >>> arc_poses(np.zeros(3), 0.0, -1.0, 0.3)[:, 0].tolist()
    [0.0, -0.25, -0.5, -0.75, -1.0]
    """
    n = max(1, math.ceil(abs(length) / step - 1e-9))
    s = np.linspace(0.0, length, n + 1)
    return place(np.asarray(q0, dtype=float), arc_offsets(kappa, s))[0]


@dataclass(frozen=True)
class Primitive:
    """One motion primitive and its pre-computed check offsets.

    Attributes
    ----------
    kappa
        Curvature (1/m), positive = left.
    length
        Signed arc length (m); negative = reverse.
    steer
        Index of the steering level (used for the steering-change cost).
    check_offsets
        ``(K, 3)`` relative poses at spacing <= the check step, excluding the start pose and
        including the exact end pose (the last row).

    Examples
    --------
    >>> left_back = make_primitives(4.0, 1.0, 0.25, n_steer=3)[5]
    >>> left_back.kappa, left_back.length, left_back.steer, left_back.check_offsets.shape
    (0.25, -1.0, 1, (4, 3))
    """

    kappa: float
    length: float
    steer: int
    check_offsets: FloatArray

    @property
    def gear(self) -> int:
        """+1 for a forward primitive, -1 for a reverse one.

        Examples
        --------
        >>> [p.gear for p in make_primitives(4.0, 1.0, 0.25, n_steer=3)]
        [1, 1, 1, -1, -1, -1]
        """
        return 1 if self.length > 0 else -1


def make_primitives(
    r_min: float,
    length: float,
    check_step: float,
    n_steer: int = 5,
    straight_length: float | None = None,
) -> tuple[Primitive, ...]:
    """Forward and reverse primitives over ``n_steer`` curvature levels (odd, >= 3).

    The levels are evenly spread in curvature from ``-1/r_min`` to ``+1/r_min``; ``steer`` is the
    signed level index (``-(n_steer // 2) .. n_steer // 2``).  ``straight_length`` (default
    ``length``) is the length of the straight ones: a straight move must leave its start cell,
    which a turning move does through its yaw change.

    Examples
    --------
    >>> prims = make_primitives(r_min=4.0, length=1.0, check_step=0.25, n_steer=3)
    >>> [(p.kappa, p.length) for p in prims]
    [(-0.25, 1.0), (0.0, 1.0), (0.25, 1.0), (-0.25, -1.0), (0.0, -1.0), (0.25, -1.0)]
    """
    if n_steer < 3 or n_steer % 2 == 0:
        raise ValueError("n_steer must be odd and >= 3")
    half = n_steer // 2
    prims = []
    for gear in (1, -1):
        for k in range(-half, half + 1):
            kappa = k / half / r_min
            L = length if k != 0 or straight_length is None else max(length, straight_length)
            n = max(1, math.ceil(L / check_step - 1e-9))
            s = np.linspace(0.0, gear * L, n + 1)[1:]
            prims.append(Primitive(kappa, gear * L, k, arc_offsets(kappa, s)))
    return tuple(prims)
