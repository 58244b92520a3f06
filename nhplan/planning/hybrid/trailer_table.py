"""An obstacle-aware cost-to-go table of a trailer's axle pose, for the articulated heuristic.

A trailer's axle moves along the trailer's heading and turns with radius at least ``R``
(:func:`nhplan.planning.hybrid.articulated_solver.trailer_radii`): it is a Reeds-Shepp car of
radius ``R`` whose body is the trailer's rectangle.  The RS distance alone ignores obstacles
(it lets a semi-trailer pivot in front of a dock as in the open); the 2D field ignores the
heading (it lets the trailer enter the dock nose first).  This table has both: the shortest way from
the trailer's goal axle pose over ``(x, y, yaw)`` cells, moves being arcs of that car (radius
``R``, straight, forward and reverse) of ``1.5`` cells, on cells where the trailer is not
certainly in collision (every move costs the same, so a breadth-first search, compiled in
:mod:`nhplan.planning.hybrid._table_kernel`, finds it).

A cell is certainly in collision when a disc inside the trailer's rectangle (radius half its
width, centred on its centre line) reaches an obstacle, judged from the clearance raster with
the raster's rounding taken off (as the 2D field does).  Moves snap to cell centres, so the
table is a lower bound only up to that rounding (about a cell per move); it is used, like the
whole heuristic, with a weight.  Cells the table cannot reach return ``nan``: the caller leaves
the term out there instead of pruning (a snapped lattice can miss a narrow way that exists).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import Rectangle
from nhplan.planning.hybrid._table_kernel import blocked_cells, hop_distances, move_targets

__all__ = ["TrailerTable", "trailer_table"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class TrailerTable:
    """Cost (m of the axle's path) from each ``(x, y, yaw)`` cell to the goal axle pose.

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan import Bounds, World
    >>> from nhplan.geometry import Rectangle
    >>> from nhplan.planning.hybrid.heuristics import clearance_raster
    >>> world = World(Bounds(0, 0, 40, 20))
    >>> t = trailer_table(clearance_raster(world, 0.25), 0.25, (0.0, 0.0), np.array([20, 10, 0]),
    ...                   4.6, Rectangle(-1.0, -1.5, 9.0, 1.5))
    >>> t.lookup(np.array([[14.0, 10.0, 0.0], [20.0, 10.0, np.pi]])).round(1).tolist()
    [4.5, 15.0]
    """

    dist: FloatArray  # (ny, nx, nt)
    origin: tuple[float, float]
    resolution: float
    yaw_bins: int

    def lookup(self, poses: FloatArray) -> FloatArray:
        """Table cost at axle poses ``(N, 3)`` (``nan`` outside or unreachable).

        Examples
        --------
        >>> t = TrailerTable(np.zeros((1, 1, 4)), (0.0, 0.0), 1.0, 4)
        >>> t.lookup(np.array([[0.5, 0.5, 0.0], [5.0, 0.5, 0.0]])).tolist()
        [0.0, nan]
        """
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        ny, nx, nt = self.dist.shape
        j = np.floor((p[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        i = np.floor((p[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        t = np.round((p[:, 2] % (2 * math.pi)) / (2 * math.pi) * nt).astype(np.int64) % nt
        inside = (i >= 0) & (i < ny) & (j >= 0) & (j < nx)
        out = np.full(len(p), np.nan)
        out[inside] = self.dist[i[inside], j[inside], t[inside]]
        out[~np.isfinite(out)] = np.nan
        return out


def _discs(rect: Rectangle) -> tuple[FloatArray, float, float]:
    """Centres along the trailer's centre line, their line's offset and the disc radius."""
    r = 0.5 * (rect.ymax - rect.ymin)
    yc = 0.5 * (rect.ymax + rect.ymin)
    lo, hi = rect.xmin + r, rect.xmax - r
    xs = np.linspace(lo, hi, max(2, math.ceil((hi - lo) / (0.5 * r)) + 1)) if hi > lo \
        else np.array([0.5 * (rect.xmin + rect.xmax)])
    return np.asarray(xs, dtype=float), float(yc), float(r)


def trailer_table(
    raster: FloatArray,
    raster_res: float,
    origin: tuple[float, float],
    goal: FloatArray,
    radius: float,
    rect: Rectangle,
    *,
    resolution: float = 1.0,
    yaw_bins: int = 36,
) -> TrailerTable:
    """Shortest ways (module notes) from the axle pose ``goal`` over the raster's extent.

    Parameters
    ----------
    raster, raster_res, origin
        :func:`~nhplan.planning.hybrid.heuristics.clearance_raster` of the world, its cell
        size and the world's lower-left corner.
    goal
        Goal axle pose ``(3,)``.
    radius
        The axle's smallest turning radius (m).
    rect
        The trailer's rectangle in its axle frame.
    resolution, yaw_bins
        Table cells.

    Examples
    --------
    See :class:`TrailerTable`.
    """
    rows, cols = raster.shape
    nx = max(1, math.ceil(cols * raster_res / resolution))
    ny = max(1, math.ceil(rows * raster_res / resolution))
    nt = int(yaw_bins)
    ox, oy = float(origin[0]), float(origin[1])
    discs, yc, r = _discs(rect)
    raster = np.ascontiguousarray(raster, dtype=float)
    blocked = blocked_cells(raster, float(raster_res), ox, oy, ny, nx, nt, float(resolution),
                            discs, yc, r - raster_res / math.sqrt(2.0))
    gi = min(max(int((goal[1] - oy) // resolution), 0), ny - 1)
    gj = min(max(int((goal[0] - ox) // resolution), 0), nx - 1)
    gt = round((goal[2] % (2 * math.pi)) / (2 * math.pi) * nt) % nt
    blocked[gi, gj, gt] = False
    kappa = 1.0 / radius if radius > 0 else 0.0
    step = 1.5 * resolution
    targets = move_targets(blocked, ox, oy, float(resolution), np.array([kappa, 0.0, -kappa]),
                           step)
    dist = hop_distances(targets, (gi * nx + gj) * nt + gt, step)
    return TrailerTable(dist.reshape(ny, nx, nt), origin, resolution, nt)
