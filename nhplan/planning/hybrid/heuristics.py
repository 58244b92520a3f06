"""Cost-to-go estimates for Hybrid A*: an obstacle-aware 2D distance field and the RS distance.

The 2D field is a Dijkstra distance from the target over a grid of the rear-axle position.  A cell
is blocked only when *no* pose of the car could have its rear axle there: the footprint rectangle
contains the disc of radius ``r_in`` (its in-radius about the rear axle, ``min(rear overhang,
half width, front part)``), so a rear axle closer than ``r_in`` to an obstacle (or to the bounds)
is always in collision.  Cells are judged at their centres, with the slack ``res/sqrt(2)`` taken
off so that any point of a free cell counts: every position a collision-free car can occupy lies in
a free cell, and a continuous path of such positions crosses 8-adjacent free cells, so the field
never blocks a reachable state (this is what a circular-car heuristic gets wrong in parking slots:
a disc of the car's half *length* blocks the goal itself).  Moves are 16-connected (including
knight moves), which overestimates Euclidean geodesics by at most 2.7 %; the lookup subtracts the
distances of the query point and of the target to their cell centres, so the field is admissible
up to that 2.7 %.

The combined heuristic is ``max(reeds_shepp_distance, field)``: the first knows the car's turning
limits and ignores obstacles, the second knows obstacles and ignores turning limits.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from nhplan.world import Bounds, World

__all__ = ["DistanceField", "Heuristic", "clearance_raster", "distance_field", "field_window"]

FloatArray = NDArray[np.float64]

# Neighbour offsets (di, dj) for one direction of each undirected edge, and for knight moves the
# two cells the straight segment crosses (they must be free too).
_MOVES: tuple[tuple[int, int, tuple[tuple[int, int], ...]], ...] = (
    (0, 1, ()),
    (1, 0, ()),
    (1, 1, ()),
    (1, -1, ()),
    (1, 2, ((0, 1), (1, 1))),
    (2, 1, ((1, 0), (1, 1))),
    (1, -2, ((0, -1), (1, -1))),
    (2, -1, ((1, 0), (1, -1))),
)


@dataclass(frozen=True, eq=False)
class DistanceField:
    """Shortest obstacle-avoiding 2D distances (m) from a target to every grid cell.

    ``dist[i, j]`` belongs to the cell centred at ``origin + ((j + .5) res, (i + .5) res)``;
    ``inf`` marks blocked or unreachable cells.

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World
    >>> world = World(Bounds(0, 0, 10, 4), (shapely.box(4, 0, 6, 3),))  # gap at the top
    >>> field = distance_field(world, target=(1.5, 1.5), clearance=0.5, resolution=1.0)
    >>> field.dist.shape, float(field.dist[1, 1]), float(field.dist[1, 4])  # target, wall
    ((4, 10), 0.0, inf)
    >>> round(float(field.dist[1, 8]), 3)  # behind the wall: around it through the gap
    8.301
    """

    dist: FloatArray
    free: NDArray[np.bool_]
    origin: tuple[float, float]
    resolution: float
    #: Distance (m) from each cell centre to the nearest obstacle or bound (``inf`` if none).
    clearance: FloatArray | None = None
    #: Distance (m) from the target to the centre of its cell (taken off every lookup).
    target_offset: float = 0.0
    #: ``(xmin, ymin, xmax, ymax)`` of the world when the grid covers only a window of it:
    #: positions there but off the grid are not blocked and get the lower bound 0.
    open_bounds: tuple[float, float, float, float] | None = None

    def _open(self, p: FloatArray) -> NDArray[np.bool_]:
        if self.open_bounds is None:
            return np.zeros(len(p), dtype=bool)
        x0, y0, x1, y1 = self.open_bounds
        return (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)

    def blocked(self, xy: FloatArray) -> NDArray[np.bool_]:
        """Positions ``(N, 2)`` that are certainly in collision: blocked cells, and positions
        off the grid (unless the grid is a window of :attr:`open_bounds` and they lie there).

        Examples
        --------
        >>> import shapely
        >>> from nhplan import Bounds, World
        >>> world = World(Bounds(0, 0, 10, 4), (shapely.box(4, 0, 6, 3),))  # gap at the top
        >>> field = distance_field(world, target=(1.5, 1.5), clearance=0.5, resolution=1.0)
        >>> field.blocked(np.array([[1.5, 1.5], [5.0, 1.5], [20.0, 0.0]])).tolist()
        [False, True, True]
        """
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        j = np.floor((p[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        i = np.floor((p[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        rows, cols = self.free.shape
        off = (i < 0) | (i >= rows) | (j < 0) | (j >= cols)
        out = off & ~self._open(p)
        ins = ~off
        out[ins] = ~self.free[i[ins], j[ins]]
        return out

    def cell_clearance(self, xy: FloatArray) -> FloatArray:
        """:attr:`clearance` of the cells holding points ``(N, 2)`` (0 outside the grid).

        Examples
        --------
        >>> import shapely
        >>> from nhplan import Bounds, World
        >>> world = World(Bounds(0, 0, 10, 4), (shapely.box(4, 0, 6, 3),))  # gap at the top
        >>> field = distance_field(world, target=(1.5, 1.5), clearance=0.5, resolution=1.0)
        >>> field.cell_clearance(np.array([[1.5, 1.5], [5.0, 1.5], [20.0, 0.0]])).tolist()
        [1.5, 0.0, 0.0]
        """
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        j = np.floor((p[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        i = np.floor((p[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        rows, cols = self.dist.shape
        inside = (i >= 0) & (i < rows) & (j >= 0) & (j < cols)
        out = np.zeros(len(p))
        if self.clearance is not None:
            out[inside] = self.clearance[i[inside], j[inside]]
        return out

    def lookup(self, xy: FloatArray) -> FloatArray:
        """Lower bound of the distance at points ``(N, 2)`` (``inf`` outside or unreachable).

        Examples
        --------
        >>> import shapely
        >>> from nhplan import Bounds, World
        >>> world = World(Bounds(0, 0, 10, 4), (shapely.box(4, 0, 6, 3),))  # gap at the top
        >>> field = distance_field(world, target=(1.5, 1.5), clearance=0.5, resolution=1.0)
        >>> pts = np.array([[1.5, 1.5], [8.5, 1.5], [5.0, 1.5], [20.0, 0.0]])
        >>> field.lookup(pts).round(3).tolist()
        [0.0, 8.301, inf, inf]
        """
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        res = self.resolution
        fj = (p[:, 0] - self.origin[0]) / res
        fi = (p[:, 1] - self.origin[1]) / res
        j = np.floor(fj).astype(np.int64)
        i = np.floor(fi).astype(np.int64)
        rows, cols = self.dist.shape
        inside = (i >= 0) & (i < rows) & (j >= 0) & (j < cols)
        out = np.where(self._open(p) & ~inside, 0.0, np.inf)
        ii, jj = i[inside], j[inside]
        off = np.hypot(fj[inside] - jj - 0.5, fi[inside] - ii - 0.5) * res
        out[inside] = np.maximum(self.dist[ii, jj] - off - self.target_offset, 0.0)
        return out


def field_window(
    world: World, start: FloatArray, goal: FloatArray, pad: float = 15.0
) -> Bounds:
    """The part of a large world a query's 2D field covers: the box around start and goal
    grown by ``max(pad, half their distance)`` (the whole bounds when that is most of them).

    Examples
    --------
    >>> from nhplan import Bounds, World
    >>> big = World(Bounds(0, 0, 200, 100))
    >>> field_window(big, np.array([10.0, 10.0]), np.array([30.0, 10.0])).as_list()
    [0.0, 0.0, 45.0, 25.0]
    >>> field_window(World(Bounds(0, 0, 20, 10)), np.zeros(2), np.ones(2)).as_list()
    [0.0, 0.0, 20.0, 10.0]
    """
    b = world.bounds
    grow = max(pad, 0.5 * math.hypot(goal[0] - start[0], goal[1] - start[1]))
    lo_x, hi_x = sorted((float(start[0]), float(goal[0])))
    lo_y, hi_y = sorted((float(start[1]), float(goal[1])))
    w = Bounds(max(b.xmin, lo_x - grow), max(b.ymin, lo_y - grow),
               min(b.xmax, hi_x + grow), min(b.ymax, hi_y + grow))
    if w.width * w.height > 0.5 * b.width * b.height:
        return b
    return w


def _cell_centres(world: World | Bounds, resolution: float) -> tuple[FloatArray, FloatArray]:
    """x and y of the cell centres of a grid of ``resolution`` over the bounds (a world's)."""
    b = world.bounds if isinstance(world, World) else world
    res = float(resolution)
    cols = max(1, math.ceil(b.width / res))
    rows = max(1, math.ceil(b.height / res))
    xs = b.xmin + (np.arange(cols, dtype=float) + 0.5) * res
    ys = b.ymin + (np.arange(rows, dtype=float) + 0.5) * res
    return np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)


def clearance_raster(
    world: World,
    resolution: float,
    window: Bounds | None = None,
    cells: tuple[NDArray[np.bool_], float, float, float] | None = None,
    cap: float = math.inf,
) -> FloatArray:
    """Distance (m) from every cell centre to the nearest obstacle or bound (0 inside one).

    Independent of the target, so a :class:`~nhplan.Planner` computes it once per world and
    cell size and every query's :func:`distance_field` reuses it.  ``window`` lays the cells
    over part of the bounds only; ``cells`` (:func:`nhplan.collision.regions.grid_cells`) takes
    the distances from the occupancy grid the obstacles are made of, exact below ``cap`` and
    ``cap`` above (no polygon union of a large map).

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World
    >>> world = World(Bounds(0, 0, 10, 4), (shapely.box(4, 0, 6, 3),))  # gap at the top
    >>> raster = clearance_raster(world, 1.0)
    >>> raster.shape, raster[1].tolist()
    ((4, 10), [0.5, 1.5, 1.5, 0.5, 0.0, 0.0, 0.5, 1.5, 1.5, 0.5])
    """
    b = world.bounds
    cx, cy = _cell_centres(window or b, resolution)
    X, Y = np.meshgrid(cx, cy)
    clear = np.minimum(np.minimum(X - b.xmin, b.xmax - X), np.minimum(Y - b.ymin, b.ymax - Y))
    if cells is not None:
        from nhplan.collision.distance_field import grid_distances

        occupied, gx, gy, res = cells
        d = np.minimum(grid_distances(occupied, gx, gy, res, cx, cy, cap), cap)
        return np.asarray(np.minimum(clear, d), dtype=float)
    union = world.obstacle_union
    if not union.is_empty:
        d = shapely.distance(shapely.points(X.ravel(), Y.ravel()), union).reshape(X.shape)
        inside = shapely.contains_xy(union, X, Y)
        clear = np.minimum(clear, np.where(inside, 0.0, d))
    return np.asarray(clear, dtype=float)


def distance_field(
    world: World,
    target: tuple[float, float],
    clearance: float,
    resolution: float,
    raster: FloatArray | None = None,
    window: Bounds | None = None,
) -> DistanceField:
    """Dijkstra distances from ``target`` (x, y) over rear-axle positions.

    Parameters
    ----------
    world
        Obstacles and bounds.
    target
        The point distances are measured from (the rear axle of the search's target pose).
    clearance
        Distance (m) below which a rear-axle position is certainly in collision (the footprint's
        in-radius about the rear axle); the grid blocks only cells whose every point is closer.
    resolution
        Cell size (m).
    raster
        :func:`clearance_raster` of ``world`` at ``resolution``, when the caller kept one.
    window
        Lay the grid over this part of the bounds only (:func:`field_window`); positions
        outside it are then open with lower bound 0, and so are free cells not reached inside
        it whose region touches the window's edge (the way may lead out and back).

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World
    >>> world = World(Bounds(0, 0, 10, 4), (shapely.box(4, 0, 6, 3),))  # gap at the top
    >>> raster = clearance_raster(world, 1.0)
    >>> field = distance_field(world, (1.5, 1.5), 0.5, 1.0, raster=raster)
    >>> field.dist[3].round(2).tolist()  # the top row, which the way round uses
    [2.24, 2.0, 2.24, 2.83, 3.65, 4.65, 5.65, 6.65, 7.65, 8.65]
    """
    b = window or world.bounds
    res = float(resolution)
    cx, cy = _cell_centres(b, res)
    rows, cols = len(cy), len(cx)
    slack = res / math.sqrt(2.0)
    need = clearance - slack
    clear = clearance_raster(world, res, window) if raster is None else raster
    free = clear > max(need, 0.0)
    ti = min(max(int((target[1] - b.ymin) // res), 0), rows - 1)
    tj = min(max(int((target[0] - b.xmin) // res), 0), cols - 1)
    free[ti, tj] = True

    idx = np.arange(rows * cols).reshape(rows, cols)
    src: list[NDArray[np.int64]] = []
    dst: list[NDArray[np.int64]] = []
    wts: list[FloatArray] = []
    for di, dj, via in _MOVES:
        i0, i1 = 0, rows - di
        j0, j1 = max(0, -dj), cols - max(0, dj)
        if i1 <= i0 or j1 <= j0:
            continue
        ok = free[i0:i1, j0:j1] & free[i0 + di : i1 + di, j0 + dj : j1 + dj]
        for vi, vj in via:
            ok &= free[i0 + vi : i1 + vi, j0 + vj : j1 + vj]
        a = idx[i0:i1, j0:j1][ok]
        src.append(a)
        dst.append(idx[i0 + di : i1 + di, j0 + dj : j1 + dj][ok])
        wts.append(np.full(len(a), math.hypot(di, dj) * res))
    s = np.concatenate(src) if src else np.zeros(0, np.int64)
    t = np.concatenate(dst) if dst else np.zeros(0, np.int64)
    w = np.concatenate(wts) if wts else np.zeros(0)
    graph = coo_matrix((w, (s, t)), shape=(rows * cols, rows * cols)).tocsr()
    dist = dijkstra(graph, directed=False, indices=int(idx[ti, tj]))
    toff = math.hypot(target[0] - cx[tj], target[1] - cy[ti])
    dist = np.asarray(dist, dtype=float).reshape(rows, cols)
    wb = world.bounds
    open_bounds = None
    if (b.xmin, b.ymin, b.xmax, b.ymax) != (wb.xmin, wb.ymin, wb.xmax, wb.ymax):
        open_bounds = (wb.xmin, wb.ymin, wb.xmax, wb.ymax)
        _open_unreached(dist, free, b, wb)
    return DistanceField(dist, free, (b.xmin, b.ymin), res, clear, toff, open_bounds)


def _open_unreached(
    dist: FloatArray, free: NDArray[np.bool_], window: Bounds, world: Bounds
) -> None:
    """Free cells Dijkstra did not reach inside the window, in a region that touches a window
    edge inside the world (the way may leave the window), get the lower bound 0."""
    from scipy.ndimage import label

    lost = free & ~np.isfinite(dist)
    if not lost.any():
        return
    labels, _ = label(free, structure=np.ones((3, 3), dtype=int))
    edge = np.zeros_like(free)
    if window.xmin > world.xmin:
        edge[:, 0] = True
    if window.xmax < world.xmax:
        edge[:, -1] = True
    if window.ymin > world.ymin:
        edge[0, :] = True
    if window.ymax < world.ymax:
        edge[-1, :] = True
    touching = np.unique(labels[edge & free])
    dist[lost & np.isin(labels, touching[touching > 0])] = 0.0


class Heuristic:
    """``h(q) = max(RS distance(q, target), 2D field(q))``, vectorized over states ``(N, 3)``.

    Parameters
    ----------
    field
        The obstacle-aware distance field from the target.
    target
        The target pose ``(3,)``.
    radius
        The car's minimum turning radius (for the RS distance).
    rs_distance
        A vectorized RS distance ``(Q0 (N, 3), Q1 (N, 3), radius) -> (N,)``
        (``nhplan.metrics.reeds_shepp_distance``).

    Examples
    --------
    The RS distance bounds nearby states; the field bounds those behind the wall:

    >>> import shapely
    >>> from nhplan import Bounds, World
    >>> world = World(Bounds(0, 0, 10, 4), (shapely.box(4, 0, 6, 3),))  # gap at the top
    >>> field = distance_field(world, target=(1.5, 1.5), clearance=0.5, resolution=1.0)
    >>> from nhplan.metrics import reeds_shepp_distance
    >>> h = Heuristic(field, np.array([1.5, 1.5, 0.0]), 4.0, reeds_shepp_distance)
    >>> h(np.array([[1.5, 1.5, 0.0], [3.5, 1.5, 0.0], [8.5, 1.5, 0.0]])).round(3).tolist()
    [0.0, 2.0, 8.301]
    """

    def __init__(
        self,
        field: DistanceField,
        target: FloatArray,
        radius: float,
        rs_distance: Callable[[FloatArray, FloatArray, float], FloatArray],
    ) -> None:
        self.field = field
        self.target = np.asarray(target, dtype=float).reshape(3)
        self.radius = float(radius)
        self._rs = rs_distance

    def __call__(self, states: FloatArray) -> FloatArray:
        q = np.asarray(states, dtype=float).reshape(-1, 3)
        d2 = self.field.lookup(q[:, :2])
        out = d2.copy()
        finite = np.isfinite(d2)
        if finite.any():
            qf = q[finite]
            rs = np.asarray(
                self._rs(qf, np.broadcast_to(self.target, qf.shape).copy(), self.radius),
                dtype=float,
            )
            out[finite] = np.maximum(rs, d2[finite])
        return out
