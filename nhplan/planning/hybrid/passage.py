"""How much of the way to the target runs through a passage barely wider than the car.

Hybrid A*'s coarse searches (0.4-0.5 m cells) cannot pass a long winding corridor only a little
wider than the car: the cells merge states a few centimetres and degrees apart, and which of
them fits decides the case.  The solver measures the corridor from the 2D distance field before
it searches (:func:`narrow_length`) and, when the way is mostly such a corridor, starts on the
fine corridor lattice instead of spending its time on searches that must fail.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import wrap_angle
from nhplan.planning.hybrid.heuristics import DistanceField, Heuristic

__all__ = [
    "CORRIDOR_LENGTH",
    "CORRIDOR_SLACK",
    "CorridorHeuristic",
    "geodesic_cells",
    "narrow_length",
    "way_directions",
]

FloatArray = NDArray[np.float64]

#: A passage is narrow when it is less than the car's width plus twice this (m) wide ...
CORRIDOR_SLACK = 0.5
#: ... and the way is a corridor when at least this much of it (m) is narrow (two car lengths;
#: the narrow part of TPCAP's ways, slot entries and gaps between parked cars, is at most 3 m).
CORRIDOR_LENGTH = 8.0

# The 16 moves of the field's graph (both directions of each undirected edge).
_STEPS = tuple((di, dj) for di in range(-2, 3) for dj in range(-2, 3)
               if (di, dj) != (0, 0) and math.gcd(abs(di), abs(dj)) == 1)


def geodesic_cells(field: DistanceField, xy: tuple[float, float]) -> list[tuple[int, int]]:
    """Cells ``(row, col)`` of the field's shortest 2D way from ``xy`` to its target.

    Steepest descent of :attr:`DistanceField.dist` over the field's 16 moves: each reached cell
    has a strictly nearer neighbour (its Dijkstra predecessor), so the walk ends at the target
    cell.  Empty when ``xy`` is off the grid or unreachable.

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World
    >>> from nhplan.planning.hybrid.heuristics import distance_field
    >>> world = World(Bounds(0, 0, 10, 4), (shapely.box(4, 0, 6, 3),))  # gap at the top
    >>> field = distance_field(world, target=(1.5, 1.5), clearance=0.5, resolution=1.0)
    >>> geodesic_cells(field, (8.5, 1.5))  # knight moves over the wall's top
    [(1, 8), (2, 6), (3, 4), (2, 2), (1, 1)]
    """
    dist = field.dist
    rows, cols = dist.shape
    j = math.floor((xy[0] - field.origin[0]) / field.resolution)
    i = math.floor((xy[1] - field.origin[1]) / field.resolution)
    if not (0 <= i < rows and 0 <= j < cols) or not math.isfinite(dist[i, j]):
        return []
    out = [(i, j)]
    while dist[i, j] > 0.0 and len(out) <= dist.size:
        best, nxt = dist[i, j], None
        for di, dj in _STEPS:
            a, b = i + di, j + dj
            if 0 <= a < rows and 0 <= b < cols and dist[a, b] < best:
                best, nxt = dist[a, b], (a, b)
        if nxt is None:
            break
        i, j = nxt
        out.append(nxt)
    return out


def narrow_length(field: DistanceField, xy: tuple[float, float], half_width: float,
                  slack: float) -> float:
    """Length (m) of the field's shortest 2D way from ``xy`` to the target that runs through a
    passage less than ``2 * (half_width + slack)`` wide.

    The width at a cell of the way is judged by the largest obstacle clearance of any cell
    within ``half_width + slack`` of it (the middle of a passage that narrow is that close);
    in the open that largest clearance is bigger, next to a lone wall too.

    Examples
    --------
    A corridor 2.6 m wide and 10 m long between two rooms; for a car 1.94 m wide and 0.4 m of
    slack a side the 10 m through it count, in an empty world nothing:

    >>> import shapely
    >>> from nhplan import Bounds, World
    >>> from nhplan.planning.hybrid.heuristics import distance_field
    >>> walls = (shapely.box(5, 0, 15, 3.7), shapely.box(5, 6.3, 15, 10))
    >>> world = World(Bounds(0, 0, 20, 10), walls)
    >>> field = distance_field(world, target=(2.0, 5.0), clearance=0.9, resolution=0.25)
    >>> round(narrow_length(field, (18.0, 5.0), 0.97, 0.4))
    10
    >>> empty = distance_field(World(Bounds(0, 0, 20, 10)), (2.0, 5.0), 0.9, 0.25)
    >>> narrow_length(empty, (18.0, 5.0), 0.97, 0.4)
    0.0
    """
    if field.clearance is None:
        return 0.0
    cells = geodesic_cells(field, xy)
    if len(cells) < 2:
        return 0.0
    reach = half_width + slack
    r = max(1, math.ceil(reach / field.resolution))
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    disc = np.hypot(yy, xx) * field.resolution <= reach
    clear = field.clearance
    rows, cols = clear.shape
    narrow = np.zeros(len(cells), dtype=bool)
    for k, (i, j) in enumerate(cells):
        i0, i1, j0, j1 = max(0, i - r), min(rows, i + r + 1), max(0, j - r), min(cols, j + r + 1)
        d = disc[i0 - i + r : i1 - i + r, j0 - j + r : j1 - j + r]
        narrow[k] = float(clear[i0:i1, j0:j1][d].max()) < reach
    idx = np.array(cells)
    steps = np.hypot(*np.diff(idx, axis=0).T) * field.resolution
    return float(np.sum(steps[narrow[1:] & narrow[:-1]]))


def way_directions(field: DistanceField) -> FloatArray:
    """Direction (rad) of the 2D field's way to the target at every cell: the descent of its
    distances (central differences, one-sided next to blocked cells; ``nan`` where neither).

    Examples
    --------
    >>> from nhplan import Bounds, World
    >>> from nhplan.planning.hybrid.heuristics import distance_field
    >>> field = distance_field(World(Bounds(0, 0, 10, 4)), (1.5, 1.5), 0.5, 1.0)
    >>> abs(round(float(np.degrees(way_directions(field)[1, 6]))))  # to the target: -x
    180
    """
    d = np.where(np.isfinite(field.dist), field.dist, np.nan)
    pad = np.pad(d, 1, constant_values=np.nan)
    c = pad[1:-1, 1:-1]

    def slope(lo: FloatArray, hi: FloatArray) -> FloatArray:
        both = (hi - lo) / 2.0
        return np.where(np.isfinite(both), both,
                        np.where(np.isfinite(hi - c), hi - c, c - lo))

    gx = slope(pad[1:-1, :-2], pad[1:-1, 2:])
    gy = slope(pad[:-2, 1:-1], pad[2:, 1:-1])
    out = np.arctan2(-gy, -gx)
    out[~(np.isfinite(gx) & np.isfinite(gy)) | ((gx == 0) & (gy == 0))] = np.nan
    return np.asarray(out, dtype=float)


class CorridorHeuristic(Heuristic):
    """:class:`~nhplan.planning.hybrid.heuristics.Heuristic` plus a heading term in narrow
    passages: ``cost * radius * e``, ``e`` the angle (either gear) between the car's heading
    and the field's way (:func:`way_directions`) at cells whose passage is less than
    ``2 * (half_width + slack)`` wide (as in :func:`narrow_length`), 0 elsewhere.

    A guide, not a bound: in a corridor a few decimetres wider than the car, states turned off
    the corridor's direction are the ones that end against a wall a little further on, and a
    fine lattice has thousands of them at every bend; the term takes them later.

    Examples
    --------
    A straight corridor 2.6 m wide: across it the heading costs, along it (either way) not:

    >>> import shapely
    >>> from nhplan import Bounds, World
    >>> from nhplan.metrics import reeds_shepp_distance
    >>> from nhplan.planning.hybrid.heuristics import distance_field
    >>> walls = (shapely.box(5, 0, 15, 3.7), shapely.box(5, 6.3, 15, 10))
    >>> world = World(Bounds(0, 0, 20, 10), walls)
    >>> field = distance_field(world, target=(2.0, 5.0), clearance=0.9, resolution=0.25)
    >>> target = np.array([2.0, 5.0, 0.0])
    >>> plain = Heuristic(field, target, 3.0, reeds_shepp_distance)
    >>> h = CorridorHeuristic(field, target, 3.0, reeds_shepp_distance, 0.97, 0.4, 1.0)
    >>> q = np.array([[10.0, 5.0, 0.0], [10.0, 5.0, np.pi], [10.0, 5.0, 0.2]])
    >>> (h(q) - plain(q)).round(2).tolist()
    [0.0, 0.0, 0.6]
    """

    def __init__(
        self,
        field: DistanceField,
        target: FloatArray,
        radius: float,
        rs_distance: Callable[[FloatArray, FloatArray, float], FloatArray],
        half_width: float,
        slack: float,
        cost: float,
    ) -> None:
        # imported here: scipy.ndimage costs 0.1-0.15 s to import, and only corridors need it
        from scipy.ndimage import maximum_filter

        super().__init__(field, target, radius, rs_distance)
        reach = half_width + slack
        r = max(1, math.ceil(reach / field.resolution))
        yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
        disc = np.hypot(yy, xx) * field.resolution <= reach
        clear = field.clearance if field.clearance is not None else np.full(field.dist.shape,
                                                                             np.inf)
        narrow = maximum_filter(clear, footprint=disc, mode="nearest") < reach
        self.directions = np.where(narrow, way_directions(field), np.nan)
        self.cost = float(cost)

    def __call__(self, states: FloatArray) -> FloatArray:
        q = np.asarray(states, dtype=float).reshape(-1, 3)
        h = super().__call__(q)
        f = self.field
        j = np.floor((q[:, 0] - f.origin[0]) / f.resolution).astype(np.int64)
        i = np.floor((q[:, 1] - f.origin[1]) / f.resolution).astype(np.int64)
        rows, cols = self.directions.shape
        inside = (i >= 0) & (i < rows) & (j >= 0) & (j < cols)
        phi = np.full(len(q), np.nan)
        phi[inside] = self.directions[i[inside], j[inside]]
        err = np.abs(wrap_angle(q[:, 2] - phi))
        err = np.minimum(err, math.pi - err)
        pen = np.where(np.isfinite(phi), self.cost * self.radius * err, 0.0)
        return np.asarray(h + pen, dtype=float)
