"""Naive metrics that ignore the vehicle's motion constraints: SO(2), SE(2) and SO(3).

Useful as cheap heuristics and as the baselines the lecture notes compare the Dubins and
Reeds-Shepp metrics against.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from nhplan.errors import InputError

__all__ = ["se2_distance", "so2_distance", "so3_distance"]


def _finite(x: ArrayLike, name: str) -> np.ndarray:
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError("must be numeric", field=name) from None
    if not np.all(np.isfinite(arr)):
        raise InputError("must be finite (no NaN or inf)", field=name)
    return arr


def _out(v: np.ndarray) -> Any:
    return float(v) if v.ndim == 0 else v


def so2_distance(a: ArrayLike, b: ArrayLike) -> Any:
    """Angular distance ``min(|a - b|, 2 pi - |a - b|)`` (radians, in ``[0, pi]``), broadcast.

    >>> round(so2_distance(3.0, -3.0), 12)
    0.28318530718
    """
    d = np.mod(np.abs(_finite(a, "a") - _finite(b, "b")), 2.0 * math.pi)
    return _out(np.minimum(d, 2.0 * math.pi - d))


def se2_distance(
    a: ArrayLike, b: ArrayLike, weights: ArrayLike = (1.0, 1.0, 1.0, 1.0)
) -> Any:
    """Weighted Euclidean distance on ``(x, y, cos yaw, sin yaw)`` of poses ``(..., 3)``.

    ``sqrt(wx dx^2 + wy dy^2 + wc dcos^2 + ws dsin^2)``; ``weights`` is ``(wx, wy, wc, ws)``
    (non-negative) or one number for all four.  Broadcasts over leading dimensions.

    >>> se2_distance((0, 0, 0), (3, 4, 0))
    5.0
    """
    pa = _finite(a, "a")
    pb = _finite(b, "b")
    for name, p in (("a", pa), ("b", pb)):
        if p.shape[-1:] != (3,):
            raise InputError(f"must have shape (..., 3), got {p.shape}", field=name)
    w = _finite(weights, "weights")
    w = np.broadcast_to(w, (4,)) if w.ndim == 0 else w
    if w.shape != (4,) or np.any(w < 0.0):
        raise InputError("must be 4 non-negative numbers (wx, wy, wc, ws)", field="weights")
    d2 = (
        w[0] * (pa[..., 0] - pb[..., 0]) ** 2
        + w[1] * (pa[..., 1] - pb[..., 1]) ** 2
        + w[2] * (np.cos(pa[..., 2]) - np.cos(pb[..., 2])) ** 2
        + w[3] * (np.sin(pa[..., 2]) - np.sin(pb[..., 2])) ** 2
    )
    return _out(np.sqrt(d2))


def so3_distance(q1: ArrayLike, q2: ArrayLike, *, tol: float = 1e-6) -> Any:
    """Distance ``min(|q1 - q2|, |q1 + q2|)`` of unit quaternions ``(..., 4)``, broadcast.

    ``q`` and ``-q`` are the same rotation, hence the minimum.  Quaternions whose norm differs
    from 1 by more than ``tol`` raise :class:`InputError`.

    >>> so3_distance((1, 0, 0, 0), (-1, 0, 0, 0))
    0.0
    """
    a = _finite(q1, "q1")
    b = _finite(q2, "q2")
    for name, q in (("q1", a), ("q2", b)):
        if q.shape[-1:] != (4,):
            raise InputError(f"must have shape (..., 4), got {q.shape}", field=name)
        if np.any(np.abs(np.linalg.norm(q, axis=-1) - 1.0) > tol):
            raise InputError("must be unit quaternions", field=name)
    return _out(np.minimum(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1)))
