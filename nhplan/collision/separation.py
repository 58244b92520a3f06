"""Exact separating-axis proofs for body rectangles against the obstacle triangles (compiled).

A checker's disc covers (:mod:`nhplan.collision.prefilter`, and the compiled raster screen of
:mod:`nhplan.dynamics.screen` that repeats them) leave undecided the bodies within about a
raster cell of an obstacle, where the clearance field's bounds cannot tell; FCL decides those,
at some 5-15 us of Python and FCL per body.  This module decides most of them in compiled
code, with the same geometry FCL is given: the obstacle triangles whose union is the obstacles
(:meth:`nhplan.collision.regions.ObstacleIndex.triangles`, also handed out by
:meth:`nhplan.collision.screen.RasterScreen.triangles`) and the body's inflated rectangle.
:class:`nhplan.CollisionChecker` runs it before FCL in ``is_valid`` (:func:`separate_bodies`)
and ``is_state_valid``, and :class:`nhplan.dynamics.screen.ScreenedChecker` in its kernel.

For a rectangle and a triangle (both convex) the separating-axis theorem is exact with five
axes: the rectangle's two axes and the triangle's three edge normals.  Along each unit axis
the *gap* is the distance between the two projection intervals (negative when they overlap).

* some axis has ``gap > SEPARATION`` against every triangle near the rectangle: the body is
  **free**, at least ``SEPARATION`` metres from every obstacle (distance between convex sets
  is at least their separation along any unit axis);
* some triangle has ``gap < -SEPARATION`` along all five axes: the body **collides**, and
  overlaps that triangle by more than ``SEPARATION`` along every direction that could separate
  them (the penetration depth of two convex polygons is their smallest overlap over exactly
  these axes);
* otherwise (within ``SEPARATION`` of touching, in either sense) the body stays undecided and
  goes to FCL as before.

``SEPARATION`` (1 mm) is orders of magnitude above FCL's floating-point tolerance, so FCL's
answer about any body decided here is the same (``tests/test_dynamics_screen.py`` and
``tests/test_collision_separation.py`` compare both on many random poses next to the
obstacles).  The triangles are bucketed once per checker into a grid over the bounds
(:func:`triangle_grid`); a rectangle tests the triangles of the grid cells its axis-aligned
box meets, each once.  Worlds of more than :data:`MAX_PARTS` obstacle parts get no grid (their
bodies all go to FCL, whose models are built per region).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["MAX_PARTS", "SEPARATION", "TriangleGrid", "no_grid", "rectangle_verdict",
           "separate_bodies", "triangle_grid", "warm_up"]

FloatArray = NDArray[np.float64]

#: Metres a rectangle must be proven apart from (or into) the obstacles before the compiled
#: test decides it; anything closer to touching is left to FCL.
SEPARATION = 1e-3
#: Obstacle parts beyond which no triangle grid is built (huge maps: every triangle of them
#: would be made at once, where FCL's models are built only for the regions a query visits).
MAX_PARTS = 50_000
#: Most grid cells along one side (the cell side grows on very large worlds).
MAX_GRID_SIDE = 512
#: Verdicts (the same codes as :mod:`nhplan.dynamics.screen`).
_FREE, _DOUBT, _INVALID = 1, 0, -1


@dataclass(frozen=True, eq=False)
class TriangleGrid:
    """Obstacle triangles bucketed by grid cell, as the compiled test reads them.

    Attributes
    ----------
    tri
        ``(T, 16)``: each triangle's vertices ``(x0, y0, x1, y1, x2, y2)``, its three unit
        edge normals ``(nx, ny)`` and its axis-aligned box ``(xmin, ymin, xmax, ymax)``.
    geo
        ``[x0, y0, 1 / side, cols, rows]`` of the grid (local frame).
    start
        ``int[cols * rows + 1]``: cell ``i * cols + j`` holds ``ids[start[c]:start[c + 1]]``.
    ids
        Triangle indices, cell by cell.

    A grid with ``cols == 0`` (:func:`no_grid`) decides nothing: every body goes to FCL.

    Examples
    --------
    >>> g = triangle_grid(np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]]), (-2, -2, 2, 2), 1.0)
    >>> g.tri.shape, g.geo.tolist(), int(g.start[-1])
    ((1, 16), [-2.0, -2.0, 1.0, 4.0, 4.0], 4)
    """

    tri: FloatArray
    geo: FloatArray
    start: NDArray[np.int64]
    ids: NDArray[np.int64]

    @property
    def size(self) -> int:
        """The number of triangles.

        Examples
        --------
        >>> triangle_grid(np.zeros((0, 3, 2)), (0, 0, 1, 1), 1.0).size
        0
        """
        return int(self.tri.shape[0])


def triangle_grid(triangles: FloatArray, bounds: tuple[float, float, float, float],
                  side: float) -> TriangleGrid:
    """Bucket ``triangles`` ``(T, 3, 2)`` into a grid of cells about ``side`` metres over
    ``bounds`` ``(xmin, ymin, xmax, ymax)`` (every cell a triangle's box meets lists it).

    Degenerate triangles (zero area) are dropped: they contain no point another triangle of
    the same obstacle does not.  The cell side grows when the grid would exceed
    :data:`MAX_GRID_SIDE` cells along a side.

    Examples
    --------
    >>> tris = np.array([[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]], [[5, 5], [6, 5], [5, 6]]])
    >>> g = triangle_grid(tris, (0.0, 0.0, 8.0, 8.0), 2.0)
    >>> g.geo.tolist(), g.ids[g.start[0]:g.start[1]].tolist()
    ([0.0, 0.0, 0.5, 4.0, 4.0], [0])
    """
    t = np.asarray(triangles, dtype=float).reshape(-1, 3, 2)
    x0, y0, x1, y1 = (float(v) for v in bounds)
    side = max(float(side), (x1 - x0) / MAX_GRID_SIDE, (y1 - y0) / MAX_GRID_SIDE, 1e-9)
    cols = max(1, math.ceil((x1 - x0) / side))
    rows = max(1, math.ceil((y1 - y0) / side))
    e = np.roll(t, -1, axis=1) - t  # edge k runs from vertex k to vertex k + 1
    area2 = e[:, 0, 0] * e[:, 1, 1] - e[:, 0, 1] * e[:, 1, 0]
    length = np.hypot(e[..., 0], e[..., 1])
    keep = (np.abs(area2) > 1e-12) & np.all(length > 0, axis=1)
    t, e, length = t[keep], e[keep], length[keep]
    normals = np.stack([e[..., 1], -e[..., 0]], axis=-1) / length[..., None]
    lo, hi = t.min(axis=1), t.max(axis=1)
    tri = np.concatenate([t.reshape(-1, 6), normals.reshape(-1, 6), lo, hi], axis=1)
    j0 = np.clip(np.floor((lo[:, 0] - x0) / side), 0, cols - 1).astype(np.int64)
    j1 = np.clip(np.floor((hi[:, 0] - x0) / side), 0, cols - 1).astype(np.int64)
    i0 = np.clip(np.floor((lo[:, 1] - y0) / side), 0, rows - 1).astype(np.int64)
    i1 = np.clip(np.floor((hi[:, 1] - y0) / side), 0, rows - 1).astype(np.int64)
    # every cell of each triangle's box: n[k] cells for triangle k, row by row
    w = j1 - j0 + 1
    n = (i1 - i0 + 1) * w
    owner = np.repeat(np.arange(len(tri), dtype=np.int64), n)
    offs = np.arange(int(n.sum()), dtype=np.int64) - np.repeat(np.cumsum(n) - n, n)
    ww = np.repeat(w, n)
    cell = (np.repeat(i0, n) + offs // ww) * cols + np.repeat(j0, n) + offs % ww
    order = np.argsort(cell, kind="stable")
    start = np.zeros(cols * rows + 1, dtype=np.int64)
    np.cumsum(np.bincount(cell, minlength=cols * rows), out=start[1:])
    geo = np.array([x0, y0, 1.0 / side, float(cols), float(rows)])
    return TriangleGrid(np.ascontiguousarray(tri), geo, start, owner[order])


def no_grid() -> TriangleGrid:
    """A grid that decides nothing (for a checker whose triangles are not at hand).

    Examples
    --------
    >>> no_grid().geo.tolist()
    [0.0, 0.0, 1.0, 0.0, 0.0]
    """
    return TriangleGrid(np.zeros((0, 16)), np.array([0.0, 0.0, 1.0, 0.0, 0.0]),
                        np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64))


@numba.njit(cache=True, nogil=True, inline="always")
def _span(tri: FloatArray, t: int, ux: float, uy: float) -> tuple[float, float]:
    """The interval ``(lo, hi)`` of triangle ``t``'s projection on the axis ``(ux, uy)``."""
    d0 = tri[t, 0] * ux + tri[t, 1] * uy
    d1 = tri[t, 2] * ux + tri[t, 3] * uy
    d2 = tri[t, 4] * ux + tri[t, 5] * uy
    return min(d0, d1, d2), max(d0, d1, d2)


@numba.njit(cache=True, nogil=True)
def rectangle_verdict(X: float, Y: float, c: float, s: float, hx: float, hy: float,
                      tri: FloatArray, geo: FloatArray, start: NDArray[np.int64],
                      ids: NDArray[np.int64], seen: NDArray[np.int64], eps: float) -> int:
    """FREE (1), INVALID (-1) or DOUBT (0) for the rectangle centred at ``(X, Y)`` with axes
    ``(c, s)``, ``(-s, c)`` and half sizes ``hx, hy`` (see the module documentation).

    ``seen`` is scratch ``int[T + 1]`` (zeros at first; ``seen[T]`` counts the calls) so each
    triangle is tested once per call.

    Examples
    --------
    A unit square (two triangles) and a 1 m x 1 m body beside it, flush with it, into it:

    >>> g = triangle_grid(np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
    ...                             [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]]]), (-3, -3, 3, 3), 1.0)
    >>> seen = np.zeros(g.size + 1, dtype=np.int64)
    >>> [rectangle_verdict(x, 0.5, 1.0, 0.0, 0.5, 0.5, g.tri, g.geo, g.start, g.ids, seen,
    ...                    SEPARATION) for x in (-0.6, -0.5, -0.2)]
    [1, 0, -1]
    """
    n_tri = tri.shape[0]
    if geo[3] < 1.0:  # no grid: nothing decided here
        return _DOUBT
    if n_tri == 0:
        return _FREE
    seen[n_tri] += 1
    stamp = seen[n_tri]
    ac, as_ = abs(c), abs(s)
    ex = ac * hx + as_ * hy
    ey = as_ * hx + ac * hy
    gx, gy, inv = geo[0], geo[1], geo[2]
    cols, rows = int(geo[3]), int(geo[4])
    j0 = min(max(math.floor((X - ex - gx) * inv), 0), cols - 1)
    j1 = min(max(math.floor((X + ex - gx) * inv), 0), cols - 1)
    i0 = min(max(math.floor((Y - ey - gy) * inv), 0), rows - 1)
    i1 = min(max(math.floor((Y + ey - gy) * inv), 0), rows - 1)
    verdict = _FREE
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            cell = i * cols + j
            for q in range(start[cell], start[cell + 1]):
                t = ids[q]
                if seen[t] == stamp:
                    continue
                seen[t] = stamp
                # the boxes first: an axis-aligned gap is a separating axis too
                if (tri[t, 12] - (X + ex) > eps or (X - ex) - tri[t, 14] > eps
                        or tri[t, 13] - (Y + ey) > eps or (Y - ey) - tri[t, 15] > eps):
                    continue
                best = -math.inf
                # the rectangle's axes: its projection is centre +- half size
                for a in range(2):
                    ux, uy, half = (c, s, hx) if a == 0 else (-s, c, hy)
                    p = X * ux + Y * uy
                    lo, hi = _span(tri, t, ux, uy)
                    best = max(best, lo - (p + half), (p - half) - hi)
                if best > eps:
                    continue
                # the triangle's edge normals
                for k in range(3):
                    nx, ny = tri[t, 6 + 2 * k], tri[t, 7 + 2 * k]
                    p = X * nx + Y * ny
                    half = hx * abs(nx * c + ny * s) + hy * abs(-nx * s + ny * c)
                    lo, hi = _span(tri, t, nx, ny)
                    best = max(best, lo - (p + half), (p - half) - hi)
                if best > eps:
                    continue
                if best < -eps:
                    return _INVALID
                verdict = _DOUBT
    return verdict


@numba.njit(cache=True, nogil=True)
def separate_bodies(x: FloatArray, y: FloatArray, c: FloatArray, s: FloatArray,
                    half: FloatArray, doubt: NDArray[np.bool_], tri: FloatArray,
                    geo: FloatArray, start: NDArray[np.int64], ids: NDArray[np.int64],
                    seen: NDArray[np.int64], eps: float,
                    verdict: NDArray[np.int8]) -> None:
    """:func:`rectangle_verdict` for the ``doubt`` bodies of ``m`` states, in place.

    ``x, y, c, s`` ``(m, n_bodies)`` are the body rectangles' centres and axes, ``half``
    ``(n_bodies, 2)`` their half sizes.  ``verdict[i]`` becomes INVALID (-1) when some body of
    state ``i`` is proven to collide (its later bodies are not tested), else FREE (1) when
    every doubt body is proven free, else DOUBT (0); each body proven free is cleared from
    ``doubt``, so what is left true there is what FCL must decide.

    Examples
    --------
    A unit square (two triangles); 1 m x 1 m bodies beside it, flush with it, into it:

    >>> g = triangle_grid(np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
    ...                             [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]]]), (-3, -3, 3, 3), 1.0)
    >>> x = np.array([[-0.6], [-0.5], [-0.2]])
    >>> one, zero = np.ones((3, 1)), np.zeros((3, 1))
    >>> doubt, verdict = np.ones((3, 1), dtype=bool), np.zeros(3, dtype=np.int8)
    >>> separate_bodies(x, one * 0.5, one, zero, np.array([[0.5, 0.5]]), doubt, g.tri,
    ...                 g.geo, g.start, g.ids, np.zeros(g.size + 1, dtype=np.int64),
    ...                 SEPARATION, verdict)
    >>> verdict.tolist(), doubt[:, 0].tolist()
    ([1, 0, -1], [False, True, True])
    """
    for i in range(x.shape[0]):
        v = _FREE
        for k in range(x.shape[1]):
            if not doubt[i, k]:
                continue
            r = rectangle_verdict(x[i, k], y[i, k], c[i, k], s[i, k], half[k, 0], half[k, 1],
                                  tri, geo, start, ids, seen, eps)
            if r == _INVALID:
                v = _INVALID
                break
            if r == _FREE:
                doubt[i, k] = False
            else:
                v = _DOUBT
        verdict[i] = v


#: What :func:`warm_up` has loaded in this process (planners call it before every plan).
_DONE: set[str] = set()


def warm_up() -> float:
    """Load (or compile, once, printing a line on stderr) the two kernels the checker calls,
    with the argument types it calls them with; return the seconds it took (0 after the first
    time in a process).

    Planners call it before their clock (:mod:`nhplan.planning.hybrid.warmup`, ``make warm``).

    Examples
    --------
    >>> seconds = warm_up()
    >>> warm_up() < 0.01
    True
    """
    from nhplan.metrics._jit import is_cached

    if "kernels" in _DONE:
        return 0.0
    start = time.perf_counter()
    if not (is_cached(rectangle_verdict) and is_cached(separate_bodies)):
        print("nhplan: compiling the separating-axis kernels once (a few seconds) ...",
              file=sys.stderr, flush=True)
    g = triangle_grid(np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]]), (-2.0, -2.0, 2.0, 2.0),
                      1.0)
    seen = np.zeros(g.size + 1, dtype=np.int64)
    rectangle_verdict(0.5, 0.5, 1.0, 0.0, 0.5, 0.5, g.tri, g.geo, g.start, g.ids, seen,
                      SEPARATION)
    one = np.ones((1, 1))
    separate_bodies(one, one, one, one * 0.0, np.ones((1, 2)), np.ones((1, 1), dtype=bool),
                    g.tri, g.geo, g.start, g.ids, seen, SEPARATION, np.zeros(1, dtype=np.int8))
    _DONE.add("kernels")
    return time.perf_counter() - start
