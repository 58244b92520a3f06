"""A conservative clearance field: a raster of distance bounds that decides most checks.

The plane is cut into square cells of side ``h``.  Two masks are rasterised from the obstacle
polygons:

* ``over`` - every cell whose centre is inside an obstacle or whose open interior is crossed by
  an obstacle boundary.  Every obstacle point lies in a closed ``over`` cell (if a cell holds an
  obstacle point but its centre is outside, the segment between them crosses the boundary inside
  the open cell; a boundary point on a cell edge is a limit of interior points of a neighbour).
* ``under`` - every cell whose centre is inside an obstacle and whose open interior meets no
  boundary: the whole closed cell is then inside that obstacle.

A Euclidean distance transform of each mask (in cells) then gives, for any point ``p`` of a cell
``c`` (``|p - centre(c)| <= h / sqrt(2)``):

* ``lower(c) = h * (edt_over(c) - sqrt(2))  <=  distance(p, obstacles)`` (the point and the
  nearest obstacle point are each within ``h / sqrt(2)`` of their cell centres);
* ``upper(c) = h * edt_under(c) + h / sqrt(2)  >=  distance(p, a point inside an obstacle)``
  (and ``0`` inside ``under`` cells).

So a disc of radius ``r`` centred at ``p`` is surely free when ``lower > r`` and surely meets an
obstacle when ``upper < r``.  Boundary crossings are decided in floating point against cells
shrunk by ``1e-7 h``, so the bounds hold up to that sliver (well below a micrometre).
Boundaries that lie exactly on cell lines (occupancy grids rasterised at an aligned cell size)
therefore mark no extra cells, and such grids are represented without loss.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray

__all__ = ["ClearanceField", "build_clearance_field"]

_SQRT2 = math.sqrt(2.0)
_SHRINK = 1e-7  # cells are shrunk by this fraction of h for the boundary-crossing test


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
    table
        ``float32[rows * cols + 1, 2]``: column 0 the lower bound on the distance from any point
        of the cell to the obstacles, column 1 the upper bound on the distance to a point inside
        an obstacle.  The last row is a sentinel ``(-inf, inf)`` for points off the raster.
        Both are rounded outward when stored as float32.
    """

    origin: tuple[float, float]
    cell: float
    rows: int
    cols: int
    table: NDArray[np.float32]

    @property
    def sentinel(self) -> int:
        return self.rows * self.cols

    def cell_index(self, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.intp]:
        """Flat cell index of each point (the sentinel for points off the raster)."""
        inv = 1.0 / self.cell
        j = np.floor((x - self.origin[0]) * inv)
        i = np.floor((y - self.origin[1]) * inv)
        inside = (j >= 0) & (j < self.cols) & (i >= 0) & (i < self.rows)
        flat = np.where(inside, i * self.cols + j, self.sentinel)
        return flat.astype(np.intp)

    def lookup(
        self, x: NDArray[np.float64], y: NDArray[np.float64]
    ) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        """``(lower, upper)`` distance bounds at points ``x, y`` (any matching shapes)."""
        rows = self.table[self.cell_index(np.asarray(x), np.asarray(y))]
        return rows[..., 0], rows[..., 1]

    def lower_grid(self) -> NDArray[np.float32]:
        """The lower bounds as a ``(rows, cols)`` image (row 0 = lowest y)."""
        return self.table[:-1, 0].reshape(self.rows, self.cols)


def _ring_segments(polygons: Sequence[shapely.Polygon]) -> NDArray[np.float64]:
    """All boundary segments ``(S, 2, 2)`` of the polygons (exteriors and holes)."""
    rings = []
    for poly in polygons:
        rings.append(poly.exterior)
        rings.extend(poly.interiors)
    if not rings:
        return np.zeros((0, 2, 2))
    coords, index = shapely.get_coordinates(np.array(rings, dtype=object), return_index=True)
    same = index[1:] == index[:-1]
    return np.stack([coords[:-1][same], coords[1:][same]], axis=1)


def _crossed_cells(
    segments: NDArray[np.float64], ox: float, oy: float, h: float, rows: int, cols: int
) -> NDArray[np.intp]:
    """Flat indices of raster cells whose (shrunk) interior a segment passes through."""
    if len(segments) == 0:
        return np.zeros(0, dtype=np.intp)
    a, b = segments[:, 0, :], segments[:, 1, :]
    length = np.hypot(*(b - a).T)
    n = np.maximum(np.ceil(length / (0.5 * h)).astype(np.int64), 1) + 1  # samples <= h/2 apart
    seg = np.repeat(np.arange(len(segments)), n)
    start = np.cumsum(n) - n
    t = (np.arange(int(n.sum())) - np.repeat(start, n)) / np.repeat(n - 1, n)
    p = a[seg] + t[:, None] * (b - a)[seg]
    cj = np.floor((p[:, 0] - ox) / h).astype(np.int64)
    ci = np.floor((p[:, 1] - oy) / h).astype(np.int64)
    # Candidate (cell, segment) pairs: the 3x3 neighbourhood of every sample's cell holds every
    # cell the segment passes through (a passing point is within h/4 of a sample).
    di, dj = np.meshgrid(np.arange(-1, 2), np.arange(-1, 2), indexing="ij")
    ci = (ci[:, None] + di.ravel()[None, :]).ravel()
    cj = (cj[:, None] + dj.ravel()[None, :]).ravel()
    seg = np.repeat(seg, 9)
    ok = (ci >= 0) & (ci < rows) & (cj >= 0) & (cj < cols)
    key = np.unique((ci[ok] * cols + cj[ok]) * len(segments) + seg[ok])
    cell, seg = np.divmod(key, len(segments))
    ci, cj = np.divmod(cell, cols)
    # Exact-in-floating-point Liang-Barsky clip of the segment against the shrunk cell.
    eps = _SHRINK * h
    lo = np.stack([ox + cj * h + eps, oy + ci * h + eps], axis=1)
    hi = np.stack([ox + (cj + 1) * h - eps, oy + (ci + 1) * h - eps], axis=1)
    pa, d = a[seg], (b - a)[seg]
    t0 = np.zeros(len(seg))
    t1 = np.ones(len(seg))
    hit = np.ones(len(seg), dtype=bool)
    for k in range(2):
        flat = d[:, k] == 0.0
        hit &= ~flat | ((pa[:, k] >= lo[:, k]) & (pa[:, k] <= hi[:, k]))
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (lo[:, k] - pa[:, k]) / d[:, k]
            tb = (hi[:, k] - pa[:, k]) / d[:, k]
        t0 = np.where(flat, t0, np.maximum(t0, np.minimum(ta, tb)))
        t1 = np.where(flat, t1, np.minimum(t1, np.maximum(ta, tb)))
    hit &= t0 <= t1
    return np.unique(cell[hit]).astype(np.intp)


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


def build_clearance_field(
    polygons: Sequence[shapely.Polygon],
    origin: tuple[float, float],
    cell: float,
    shape: tuple[int, int],
) -> ClearanceField:
    """Rasterise ``polygons`` and build the distance bounds.

    Parameters
    ----------
    polygons
        Obstacle polygons in the local frame (best: the parts of their union, so that a cell
        covered by two touching obstacles counts as inside).
    origin
        Lower-left corner of the raster.
    cell
        Cell side ``h`` (m), > 0.
    shape
        ``(rows, cols)``.
    """
    from scipy.ndimage import distance_transform_edt  # scipy is slow to import: only here

    rows, cols = int(shape[0]), int(shape[1])
    ox, oy = float(origin[0]), float(origin[1])
    h = float(cell)
    inside = _inside_centres(polygons, ox, oy, h, rows, cols)
    flat_crossed = np.zeros(rows * cols, dtype=bool)
    flat_crossed[_crossed_cells(_ring_segments(polygons), ox, oy, h, rows, cols)] = True
    crossed = flat_crossed.reshape(rows, cols)
    over = inside | crossed
    under = inside & ~crossed
    table = np.empty((rows * cols + 1, 2), dtype=np.float32)
    if over.any():
        lower = h * (distance_transform_edt(~over) - _SQRT2)
        table[:-1, 0] = _round_out(lower.ravel(), -np.inf)
    else:
        table[:-1, 0] = np.inf
    if under.any():
        upper = h * distance_transform_edt(~under) + h / _SQRT2
        upper[under] = 0.0
        table[:-1, 1] = _round_out(upper.ravel(), np.inf)
    else:
        table[:-1, 1] = np.inf
    table[-1] = (-np.inf, np.inf)
    return ClearanceField((ox, oy), h, rows, cols, table)
