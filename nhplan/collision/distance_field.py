"""A conservative clearance field: a raster of distance bounds that decides most checks.

The plane is cut into square cells of side ``h``.  For every cell centre ``c`` the field stores
bounds ``lo(c) <= d(c) <= hi(c)`` on ``d(c)``, the Euclidean distance from ``c`` to the
obstacles (0 inside them):

* cells whose centre lies inside an obstacle: ``lo = hi = 0``;
* cells whose centre is within ``reach`` of an obstacle boundary: ``lo = hi = d(c)``, computed
  exactly (point-to-segment distances over every boundary segment within ``reach``);
* all other cells: ``lo = reach`` (every segment within ``reach`` was examined and none was
  nearer) and ``hi`` = the nearest examined segment, or ``inf``.

Any point ``p`` of a cell is within ``h / sqrt(2)`` of its centre, so
``lo(c) - h / sqrt(2) <= distance(p, obstacles) <= hi(c) + h / sqrt(2)``: a disc of radius
``r`` around ``p`` is surely free when the left side exceeds ``r`` and surely meets an obstacle
when the right side is at most ``r``.

Compared with a distance transform of a rasterised obstacle mask (where the bound loses
``h / sqrt(2)`` at the query point *and* at the obstacle's cell), exact centre distances lose
only the first, and the collision side needs no cell wholly inside an obstacle.  Values are
stored as float32 rounded outward.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray

__all__ = [
    "ClearanceField",
    "build_clearance_field",
    "field_rows",
    "grid_distances",
    "rows_from_distances",
]

_SQRT2 = math.sqrt(2.0)
_PAIRS_PER_CHUNK = 2_000_000  # (cell, segment) pairs evaluated per numpy batch
_BLOCK_CELLS = 40_000  # blocks up to this many cells take every (cell, nearby segment) pair
#: Widening (m) of the exact centre distances for their float32 evaluation (offsets of at
#: most a few metres: float32 error well below 1e-6 m).
_FLOAT_SLACK = 1e-6


@dataclass(frozen=True, eq=False)
class ClearanceField:
    """Distance bounds on a raster, in the checker's local frame.

    Attributes
    ----------
    origin
        Lower-left corner of cell ``(row 0, col 0)``.
    cell
        Cell side ``h`` (m).
    rows, cols
        Raster size.
    reach
        Centre distances below this are exact.
    table
        ``float32[rows * cols + 1, 2]``: bounds ``(lo, hi)`` on the distance from each cell
        centre to the obstacles, row-major from the lowest row; the last row is a sentinel
        ``(-inf, inf)`` for points off the raster.

    Examples
    --------
    >>> import numpy as np, shapely
    >>> box = shapely.box(0, 0, 1, 1)
    >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
    >>> field.rows, field.cols, field.table.shape, field.table.dtype
    (40, 40, (1601, 2), dtype('float32'))
    """

    origin: tuple[float, float]
    cell: float
    rows: int
    cols: int
    reach: float
    table: NDArray[np.float32]

    @property
    def sentinel(self) -> int:
        """Index of the table's last row, ``(-inf, inf)``, used for points off the raster.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> box = shapely.box(0, 0, 1, 1)
        >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
        >>> field.sentinel, field.table[field.sentinel].tolist()
        (1600, [-inf, inf])
        """
        return self.rows * self.cols

    @property
    def half_diagonal(self) -> float:
        """The farthest a point of a cell can be from its centre.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> box = shapely.box(0, 0, 1, 1)
        >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
        >>> round(field.half_diagonal, 6)
        0.070711
        """
        return self.cell / _SQRT2

    def cell_index(self, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.intp]:
        """Flat cell index of each point (the sentinel for points off the raster).

        Examples
        --------
        >>> import numpy as np, shapely
        >>> box = shapely.box(0, 0, 1, 1)
        >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
        >>> field.cell_index(np.array([-1.95, -1.85, 5.0]), np.array([-1.95, -1.75, 0.0]))
        array([   0,  81, 1600])
        """
        inv = 1.0 / self.cell
        j = np.floor((x - self.origin[0]) * inv)
        i = np.floor((y - self.origin[1]) * inv)
        inside = (j >= 0) & (j < self.cols) & (i >= 0) & (i < self.rows)
        flat = np.where(inside, i * self.cols + j, self.sentinel)
        return flat.astype(np.intp)

    def lookup(
        self, x: NDArray[np.float64], y: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(lower, upper)`` bounds on the distance from points ``x, y`` to the obstacles.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> box = shapely.box(0, 0, 1, 1)
        >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)

        Inside the box both bounds are about a half-diagonal from 0; 0.5 m beside it they
        bracket 0.5:

        >>> lower, upper = field.lookup(np.array([0.5, 1.5]), np.array([0.5, 0.5]))
        >>> lower.round(4), upper.round(4)
        (array([-0.0707,  0.4793]), array([0.0707, 0.6207]))
        """
        rows = self.table[self.cell_index(np.asarray(x), np.asarray(y))].astype(np.float64)
        return rows[..., 0] - self.half_diagonal, rows[..., 1] + self.half_diagonal

    def lower_grid(self) -> NDArray[np.float32]:
        """The centre lower bounds as a ``(rows, cols)`` image (row 0 = lowest y).

        Examples
        --------
        >>> import numpy as np, shapely
        >>> box = shapely.box(0, 0, 1, 1)
        >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
        >>> image = field.lower_grid()
        >>> image.shape, float(image[25, 25]), float(image[0, 0])
        ((40, 40), 0.0, 1.0)
        """
        return self.table[:-1, 0].reshape(self.rows, self.cols)


def _ring_segments(polygons: Sequence[shapely.Polygon], max_length: float) -> NDArray[np.float64]:
    """All boundary segments ``(S, 2, 2)`` of the polygons (exteriors and holes), long ones
    cut into pieces of at most ``max_length`` (the distance to a segment is the least distance
    to its pieces)."""
    rings = []
    for poly in polygons:
        rings.append(poly.exterior)
        rings.extend(poly.interiors)
    if not rings:
        return np.zeros((0, 2, 2))
    coords, index = shapely.get_coordinates(np.array(rings, dtype=object), return_index=True)
    same = index[1:] == index[:-1]
    a, b = coords[:-1][same], coords[1:][same]
    pieces = np.maximum(np.ceil(np.hypot(*(b - a).T) / max_length).astype(np.int64), 1)
    seg = np.repeat(np.arange(len(a)), pieces)
    k = np.arange(int(pieces.sum())) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    t0 = (k / pieces[seg])[:, None]
    t1 = ((k + 1) / pieces[seg])[:, None]
    d = (b - a)[seg]
    start = a[seg] + t0 * d
    end = np.where(t1 >= 1.0, b[seg], a[seg] + t1 * d)
    return np.stack([start, end], axis=1)


def _centre_distances(
    segments: NDArray[np.float64],
    ox: float,
    oy: float,
    h: float,
    rows: int,
    cols: int,
    reach: float,
) -> NDArray[np.float64]:
    """Least distance from each cell centre to the segments that come within ``reach`` of it
    (``inf`` where none does, or only farther than ``reach``); exact (to ~1e-7 m, see
    ``_FLOAT_SLACK``) for every centre closer than ``reach`` to a segment.

    Every segment gets the same square window of cell centres around it (segments are short,
    see :func:`_ring_segments`), so the (segment, cell) pairs are plain broadcasts.  Offsets
    are taken relative to the segment start in float64, then computed in float32.
    """
    best = np.full(rows * cols, np.inf, dtype=np.float32)
    if len(segments) == 0:
        return best.astype(np.float64)
    a, b = segments[:, 0, :], segments[:, 1, :]
    lo = np.minimum(a, b) - reach
    span = float(np.max(np.maximum(a, b) - lo)) + reach
    width = math.ceil(span / h) + 2
    # first centre column/row of each window (centre j sits at ox + (j + 0.5) h)
    j0 = np.floor((lo[:, 0] - ox) / h - 0.5).astype(np.int64)
    i0 = np.floor((lo[:, 1] - oy) / h - 0.5).astype(np.int64)
    steps = np.arange(width)
    step_h = (steps * h).astype(np.float32)
    per_chunk = max(1, _PAIRS_PER_CHUNK // (width * width))
    for first in range(0, len(segments), per_chunk):
        sl = slice(first, first + per_chunk)
        # centre offsets from the segment start, (P, width) each
        qx = ((ox + (j0[sl] + 0.5) * h - a[sl, 0]).astype(np.float32))[:, None] + step_h
        qy = ((oy + (i0[sl] + 0.5) * h - a[sl, 1]).astype(np.float32))[:, None] + step_h
        d = (b[sl] - a[sl]).astype(np.float32)
        dx, dy = d[:, 0, None, None], d[:, 1, None, None]
        dd = dx * dx + dy * dy
        X, Y = qx[:, None, :], qy[:, :, None]  # (P, 1, W) and (P, W, 1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(dd > 0, (X * dx + Y * dy) / dd, np.float32(0.0))
        np.clip(t, 0.0, 1.0, out=t)
        ex = X - t * dx
        ey = Y - t * dy
        dist = np.sqrt(ex * ex + ey * ey)
        jj = j0[sl, None] + steps  # (P, W)
        ii = i0[sl, None] + steps
        ok = ((jj >= 0) & (jj < cols))[:, None, :] & ((ii >= 0) & (ii < rows))[:, :, None]
        ok &= dist < reach
        flat = ii[:, :, None] * cols + jj[:, None, :]
        np.minimum.at(best, flat[ok], dist[ok])
    return best.astype(np.float64)


def _block_distances(
    segments: NDArray[np.float64],
    ox: float,
    oy: float,
    h: float,
    rows: int,
    cols: int,
    reach: float,
) -> NDArray[np.float64]:
    """What :func:`_centre_distances` computes, for a small block of cells: every (cell,
    segment) pair of the segments whose envelope comes within ``reach`` of the block, in
    float64 (cost: cells x nearby segments, where the windows of long segments cost the
    square of their length in cells whether or not the block needs them)."""
    best = np.full(rows * cols, np.inf)
    if len(segments) == 0:
        return best
    x1, y1 = ox + cols * h, oy + rows * h
    lo = np.minimum(segments[:, 0], segments[:, 1])
    hi = np.maximum(segments[:, 0], segments[:, 1])
    keep = ((hi[:, 0] >= ox - reach) & (lo[:, 0] <= x1 + reach)
            & (hi[:, 1] >= oy - reach) & (lo[:, 1] <= y1 + reach))
    seg = segments[keep]
    if len(seg) == 0:
        return best
    xs = ox + (np.arange(cols, dtype=np.float64) + 0.5) * h
    ys = oy + (np.arange(rows, dtype=np.float64) + 0.5) * h
    X, Y = np.meshgrid(xs, ys)
    px, py = X.ravel()[:, None], Y.ravel()[:, None]
    per = max(1, _PAIRS_PER_CHUNK // max(1, rows * cols))
    for first in range(0, len(seg), per):
        a, b = seg[first : first + per, 0], seg[first : first + per, 1]
        dx, dy = (b[:, 0] - a[:, 0])[None, :], (b[:, 1] - a[:, 1])[None, :]
        qx, qy = px - a[None, :, 0], py - a[None, :, 1]
        dd = dx * dx + dy * dy
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(dd > 0, (qx * dx + qy * dy) / dd, 0.0)
        np.clip(t, 0.0, 1.0, out=t)
        ex, ey = qx - t * dx, qy - t * dy
        np.minimum(best, np.sqrt(np.min(ex * ex + ey * ey, axis=1)), out=best)
    return best


def _inside_centres(
    polygons: Sequence[shapely.Polygon], ox: float, oy: float, h: float, rows: int, cols: int
) -> NDArray[np.bool_]:
    """Cells whose centre lies in the interior of some polygon."""
    inside = np.zeros((rows, cols), dtype=bool)
    for poly in polygons:
        minx, miny, maxx, maxy = poly.bounds
        j0 = max(math.floor((minx - ox) / h) - 1, 0)
        j1 = min(math.floor((maxx - ox) / h) + 2, cols)
        i0 = max(math.floor((miny - oy) / h) - 1, 0)
        i1 = min(math.floor((maxy - oy) / h) + 2, rows)
        if j0 >= j1 or i0 >= i1:
            continue
        xs = ox + (np.arange(j0, j1) + 0.5) * h
        ys = oy + (np.arange(i0, i1) + 0.5) * h
        shapely.prepare(poly)
        inside[i0:i1, j0:j1] |= shapely.contains_xy(poly, xs[None, :], ys[:, None])
    return inside


def _round_out(values: NDArray[np.float64], direction: float) -> NDArray[np.float32]:
    """Convert to float32, rounding toward ``direction`` (-inf or +inf)."""
    out = values.astype(np.float32)
    bad = (out < values) if direction > 0 else (out > values)
    out[bad] = np.nextafter(out[bad], np.float32(direction))
    return out


def rows_from_distances(
    near: NDArray[np.float64], inside: NDArray[np.bool_], reach: float
) -> NDArray[np.float32]:
    """Table rows ``(N, 2)`` (float32 ``lo, hi``, rounded outward) from centre distances.

    ``near`` is exact below ``reach`` (larger values, ``inf`` included, are upper bounds or
    "not examined"); ``inside`` marks centres inside an obstacle.

    Examples
    --------
    >>> rows = rows_from_distances(np.array([0.5, 3.0, np.inf]), np.zeros(3, dtype=bool), 1.0)
    >>> rows[:, 0].tolist(), rows[1:, 1].round(3).tolist()
    ([0.4999989867210388, 1.0, 1.0], [3.0, inf])
    """
    lo = np.where(near < reach, np.maximum(near - _FLOAT_SLACK, 0.0), reach)
    hi = near + _FLOAT_SLACK
    lo[inside] = 0.0
    hi[inside] = 0.0
    out = np.empty((len(near), 2), dtype=np.float32)
    out[:, 0] = _round_out(lo, -np.inf)
    out[:, 1] = _round_out(hi, np.inf)
    return out


def field_rows(
    polygons: Sequence[shapely.Polygon],
    origin: tuple[float, float],
    cell: float,
    shape: tuple[int, int],
    reach: float,
) -> NDArray[np.float32]:
    """The table rows ``(rows * cols, 2)`` of a block of cells (no sentinel): what
    :func:`build_clearance_field` computes, for any block (the polygons need only include
    those within ``reach`` of it; the parts of several obstacles may overlap or touch).

    Examples
    --------
    >>> import shapely
    >>> field_rows([shapely.box(0, 0, 1, 1)], (1.0, 0.0), 0.5, (1, 2), reach=1.0).round(5)
    array([[0.25, 0.25],
           [0.75, 0.75]], dtype=float32)
    """
    rows, cols = int(shape[0]), int(shape[1])
    ox, oy = float(origin[0]), float(origin[1])
    h, reach = float(cell), float(reach)
    inside = _inside_centres(polygons, ox, oy, h, rows, cols).ravel()
    if rows * cols <= _BLOCK_CELLS:  # a tile: every cell against the segments near it
        segments = _ring_segments(polygons, max(reach, 4.0 * h))
        near = _block_distances(segments, ox, oy, h, rows, cols, reach)
    else:
        segments = _ring_segments(polygons, max(2.0 * reach, 4.0 * h))
        near = _centre_distances(segments, ox, oy, h, rows, cols, reach)
    return rows_from_distances(near, inside, reach)


def grid_distances(
    occupied: NDArray[np.bool_],
    gx: float,
    gy: float,
    res: float,
    xs: NDArray[np.float64],
    ys: NDArray[np.float64],
    reach: float,
) -> NDArray[np.float64]:
    """Exact distances ``(len(ys), len(xs))`` from the points ``(xs[j], ys[i])`` to the union
    of the occupied cells (closed squares) of a grid with lower-left corner ``(gx, gy)``.

    ``ys`` must be ascending.  Exact below ``reach``; larger values are true distances to some
    cell or ``inf`` (cells farther than ``reach`` in x or y are not examined).  Separable: per
    grid row, the nearest occupied cell left and right of each point (running maxima/minima
    of column indices), then ``min over rows of dx**2 + dy**2``, so the cost is (points x rows
    within reach), with no polygon at all.  Cells off the grid are free.

    Examples
    --------
    >>> occ = np.array([[False, False, False], [False, True, False]])
    >>> xs = np.array([0.5, 1.5, 3.5])
    >>> d = grid_distances(occ, 0.0, 0.0, 1.0, xs, np.array([0.5]), 5.0)
    >>> d.round(4).tolist()
    [[0.7071, 0.5, 1.5811]]
    """
    xs = np.asarray(xs, dtype=float)
    ys = np.asarray(ys, dtype=float)
    out = np.full((len(ys), len(xs)), np.inf)
    if len(xs) == 0 or len(ys) == 0:
        return out
    rows, cols = occupied.shape
    i0 = math.floor((float(ys.min()) - reach - gy) / res) - 1
    i1 = math.floor((float(ys.max()) + reach - gy) / res) + 2
    j0 = math.floor((float(xs.min()) - reach - gx) / res) - 1
    j1 = math.floor((float(xs.max()) + reach - gx) / res) + 2
    sub = np.zeros((i1 - i0, j1 - j0), dtype=bool)  # padded with free cells off the grid
    a0, a1 = max(i0, 0), min(i1, rows)
    b0, b1 = max(j0, 0), min(j1, cols)
    if a0 < a1 and b0 < b1:
        sub[a0 - i0 : a1 - i0, b0 - j0 : b1 - j0] = occupied[a0:a1, b0:b1]
    keep = np.flatnonzero(sub.any(axis=1))
    if len(keep) == 0:
        return out
    sub = sub[keep]
    width = sub.shape[1]
    idx = np.arange(width)
    left = np.maximum.accumulate(np.where(sub, idx, -1), axis=1)
    right = np.minimum.accumulate(np.where(sub, idx, width)[:, ::-1], axis=1)[:, ::-1]
    jq = np.clip(np.floor((xs - gx) / res).astype(np.int64) - j0, 0, width - 1)
    L, R = left[:, jq], right[:, jq]  # (rows kept, points)
    with np.errstate(invalid="ignore"):
        d_left = np.where(L >= 0, xs - (gx + (j0 + L + 1) * res), np.inf)
        d_right = np.where(width > R, (gx + (j0 + R) * res) - xs, np.inf)
    dx = np.where(sub[:, jq], 0.0, np.maximum(np.minimum(d_left, d_right), 0.0))
    dx2 = dx * dx
    cy = gy + (i0 + keep + 0.5) * res
    dy = np.maximum(np.abs(ys[:, None] - cy[None, :]) - 0.5 * res, 0.0)  # (ys, rows kept)
    dy2 = dy * dy
    # rows of points within reach of grid row r in y (ys ascending): a slice each
    first = np.searchsorted(ys, cy - 0.5 * res - reach, side="left")
    last = np.searchsorted(ys, cy + 0.5 * res + reach, side="right")
    for r in range(len(keep)):
        a, b = int(first[r]), int(last[r])
        if a < b:
            np.minimum(out[a:b], dy2[a:b, r, None] + dx2[r][None, :], out=out[a:b])
    return np.sqrt(out)


def build_clearance_field(
    polygons: Sequence[shapely.Polygon],
    origin: tuple[float, float],
    cell: float,
    shape: tuple[int, int],
    reach: float,
) -> ClearanceField:
    """Build the distance bounds of ``polygons`` on a raster (every cell, now).

    Parameters
    ----------
    polygons
        Obstacle polygons in the local frame (best: the parts of their union, so that shared
        edges of touching obstacles are not boundaries).
    origin
        Lower-left corner of the raster.
    cell
        Cell side ``h`` (m), > 0.
    shape
        ``(rows, cols)``.
    reach
        Distance (m) up to which centre distances are computed exactly; beyond it the field
        only knows "at least ``reach``".  Cost grows with ``reach`` times the boundary length.

    Examples
    --------
    >>> import numpy as np, shapely

    A 4 m x 4 m raster of 0.1 m cells around a unit box, exact up to 1 m from it:

    >>> box = shapely.box(0, 0, 1, 1)
    >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
    >>> lower, upper = field.lookup(np.array([-1.0]), np.array([0.5]))
    >>> float(lower[0]) <= 1.0 <= float(upper[0])
    True
    """
    rows, cols = int(shape[0]), int(shape[1])
    table = np.empty((rows * cols + 1, 2), dtype=np.float32)
    table[:-1] = field_rows(polygons, origin, cell, (rows, cols), reach)
    table[-1] = (-np.inf, np.inf)
    return ClearanceField((float(origin[0]), float(origin[1])), float(cell), rows, cols,
                          float(reach), table)
