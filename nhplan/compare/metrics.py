"""Path quality metrics with Bench-MR's definitions, computed from the states alone.

* ``length``: the sum of the distances between consecutive positions.
* ``max_curvature``: the largest ``1 / R`` of the circle through three positions taken at
  least :data:`MIN_SPACING` (0.3 m) apart, as Bench-MR does to keep sampling noise out; with
  gears given, triples do not span a cusp (a turn-around is not a curve; Bench-MR, which has no
  gears, would count it as one).
* ``normalized_curvature``: the sum over those triples of ``k * (|p1 p2| + |p2 p3|)``.
* ``angle_over_length`` (AOL): the total turning of the direction of travel (a cusp turns it
  by pi), divided by the length.
* ``smoothness``: OMPL's ``PathGeometric::smoothness``: the sum over consecutive state triples
  of ``(2 (pi - angle) / (a + b))**2``, on the states as returned (at most 0.05 m apart).
* ``cusps``: gear changes along the path.

Clearance (the FCL distance of the footprint to the nearest obstacle) needs the world and is
measured by the runner through :meth:`nhplan.CollisionChecker.clearance`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["MIN_SPACING", "path_metrics"]

#: Bench-MR's minimum spacing (m) of the three points of a curvature estimate.
MIN_SPACING = 0.3


def _triples(xy: NDArray[np.float64]) -> list[tuple[int, int, int]]:
    """Indices of consecutive point triples at least MIN_SPACING apart (Bench-MR's walk)."""
    out: list[tuple[int, int, int]] = []
    n = len(xy)
    i = 0
    pts = xy.tolist()
    while i < n - 2:
        a = i
        j = a + 1
        while j < n and math.dist(pts[a], pts[j]) < MIN_SPACING:
            j += 1
        k = j + 1
        while k < n and math.dist(pts[j], pts[k]) < MIN_SPACING:
            k += 1
        if k >= n:
            break
        out.append((a, j, k))
        i = k
    return out


def _circle_curvature(p1: NDArray[np.float64], p2: NDArray[np.float64],
                      p3: NDArray[np.float64]) -> float:
    a = float(np.linalg.norm(p2 - p1))
    b = float(np.linalg.norm(p3 - p2))
    c = float(np.linalg.norm(p3 - p1))
    if a == 0.0 or b == 0.0:
        return 0.0
    if c == 0.0:
        return math.inf  # back and forth over the same points: undefined, Bench-MR skips it
    cross = abs((p2[0] - p1[0]) * (p3[1] - p1[1]) - (p2[1] - p1[1]) * (p3[0] - p1[0]))
    return float(2.0 * cross / (a * b * c))  # 1 / circumradius = 4 * area / (a b c)


def path_metrics(states: ArrayLike, directions: ArrayLike | None = None) -> dict[str, float]:
    """Length, curvature, AOL, smoothness and cusps of a path of ``(x, y, yaw, ...)`` states.

    Parameters
    ----------
    states
        ``(N, >=2)`` states; only ``x, y`` are used, except that cusps come from ``directions``.
    directions
        ``(N,)`` gear per state (+1/-1); ``None`` counts no cusps.

    Returns
    -------
    dict
        ``length``, ``max_curvature``, ``normalized_curvature``, ``angle_over_length``,
        ``smoothness`` and ``cusps`` (``nan`` for metrics of an empty path).

    Examples
    --------
    A quarter circle of radius 4 m, sampled every 0.05 m (the chords between samples turn by a
    little less than the tangent does, hence an AOL just under 1/4):

    >>> import numpy as np
    >>> t = np.linspace(0, np.pi / 2, 126)
    >>> m = path_metrics(np.column_stack([4 * np.sin(t), 4 - 4 * np.cos(t), t]))
    >>> round(m["length"], 2), round(m["max_curvature"], 3), round(m["angle_over_length"], 3)
    (6.28, 0.25, 0.248)
    >>> path_metrics(np.zeros((0, 3)))["length"]
    nan

    Driving 3 m forward and straight back again: no curvature, one cusp, AOL pi / 6 m:

    >>> xs = np.r_[np.linspace(0, 3, 61), np.linspace(3, 0, 61)[1:]]
    >>> gears = np.r_[np.ones(60), -np.ones(61)]
    >>> m = path_metrics(np.column_stack([xs, np.zeros(121), np.zeros(121)]), gears)
    >>> m["max_curvature"], m["cusps"], round(m["angle_over_length"], 4)
    (0.0, 1, 0.5236)
    """
    s = np.asarray(states, dtype=float)
    nan = float("nan")
    if s.ndim != 2 or len(s) < 2:
        return {"length": nan, "max_curvature": nan, "normalized_curvature": nan,
                "angle_over_length": nan, "smoothness": nan, "cusps": 0}
    xy = s[:, :2]
    steps = np.diff(xy, axis=0)
    seg = np.hypot(steps[:, 0], steps[:, 1])
    length = float(seg.sum())

    d = None if directions is None else np.asarray(directions).reshape(-1)
    stretches = [(0, len(xy) - 1)]
    if d is not None and len(d) == len(xy) and len(d) > 1:
        change = (np.flatnonzero(d[1:] != d[:-1]) + 1).tolist()
        stretches = list(zip([0, *change], [*change, len(xy) - 1], strict=True))
    triples = [(a + i, a + j, a + k) for a, b in stretches
               for i, j, k in _triples(xy[a : b + 1])]
    kmax = 0.0
    knorm = 0.0
    for a, b, c in triples:
        k = _circle_curvature(xy[a], xy[b], xy[c])
        if not math.isfinite(k):
            continue
        kmax = max(kmax, float(k))
        knorm += k * (float(np.linalg.norm(xy[b] - xy[a])) + float(np.linalg.norm(xy[c] - xy[b])))

    moving = seg > 1e-9
    heading = np.arctan2(steps[moving, 1], steps[moving, 0])
    turn = np.abs((np.diff(heading) + np.pi) % (2 * np.pi) - np.pi)
    aol = float(turn.sum()) / length if length > 0 else nan

    smooth = 0.0
    if len(xy) >= 3:
        a_ = seg[:-1]
        b_ = seg[1:]
        c_ = np.hypot(*(xy[2:] - xy[:-2]).T)
        ok = (a_ > 1e-9) & (b_ > 1e-9)
        cosv = np.where(ok, (a_**2 + b_**2 - c_**2) / np.where(ok, 2 * a_ * b_, 1.0), 1.0)
        inside = ok & (cosv > -1.0) & (cosv < 1.0)
        angle = np.pi - np.arccos(np.clip(cosv, -1.0, 1.0))
        kk = np.where(inside, 2.0 * angle / np.where(inside, a_ + b_, 1.0), 0.0)
        smooth = float(np.sum(kk * kk))

    cusps = 0
    if d is not None:
        cusps = int(np.count_nonzero(d[1:] != d[:-1])) if len(d) > 1 else 0
    return {"length": length, "max_curvature": kmax, "normalized_curvature": knorm,
            "angle_over_length": aol, "smoothness": smooth, "cusps": cusps}
