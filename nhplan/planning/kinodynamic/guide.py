"""A corridor for SST to follow: the obstacle-aware 2D shortest path from the start to the goal.

Hybrid A*'s distance field (:func:`~nhplan.planning.hybrid.heuristics.distance_field`: Dijkstra
distances from the goal over rear-axle positions, blocking only cells no pose of the car can
occupy) is descended from the start cell to the goal cell.  The cell centres along the way,
thinned to about one per metre with the heading of the way ahead, are the *guide*.  SST draws
a fraction of its targets near the guide points just ahead of the farthest one its tree has
reached (:meth:`Guide.advance`), so the tree grows along the corridors towards the goal
instead of filling every dead end of a maze.  The guide only shapes where targets are drawn:
every motion is still integrated and checked, and uniform targets keep the search complete.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from nhplan.planning.backend import CheckerSource
from nhplan.planning.problem import Problem

__all__ = ["Guide", "build_guide"]

FloatArray = NDArray[np.float64]

#: Cells of the field at most (coarser cells on larger maps, as Hybrid A* does).
_MAX_CELLS = 250_000
#: Neighbour steps of the descent (8-connected).
_STEPS = ((0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


class Guide:
    """Guide poses ``(P, 3)`` from the start towards the goal and the tree's progress along them.

    Parameters
    ----------
    points
        Poses along the corridor, about ``spacing`` metres apart, the last one the goal's.
    near
        A tree state within this distance (m) of a guide point has reached it.
    ahead
        Targets are drawn among the guide points up to this many ahead of the farthest
        reached.

    Examples
    --------
    >>> g = Guide(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]]),
    ...           near=0.5, ahead=1)
    >>> g.reached, g.advance(np.array([[1.2, 0.1, 0.0]])), g.reached
    (0, None, 1)
    >>> t = g.sample(np.random.default_rng(0), 100, spread=0.1)
    >>> bool(np.all((t[:, 0] > 0.5) & (t[:, 0] < 2.5)))
    True
    """

    def __init__(self, points: FloatArray, near: float = 1.5, ahead: int = 8) -> None:
        self.points = np.asarray(points, dtype=float)
        self.near = float(near)
        self.ahead = int(ahead)
        self.reached = 0

    def advance(self, states: FloatArray) -> None:
        """Move the progress to the farthest guide point (in the window ahead) near a state.

        Examples
        --------
        >>> g = Guide(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]), near=0.3)
        >>> g.advance(np.array([[2.1, 0.0, 0.0], [5.0, 5.0, 0.0]])), g.reached
        (None, 2)
        """
        if len(states) == 0:
            return
        hi = min(len(self.points), self.reached + 4 * self.ahead + 1)
        window = self.points[self.reached:hi, :2]
        d = np.hypot(window[None, :, 0] - states[:, None, 0],
                     window[None, :, 1] - states[:, None, 1])
        hit = np.flatnonzero((d <= self.near).any(axis=0))
        if hit.size:
            self.reached = max(self.reached, self.reached + int(hit[-1]))

    def sample(self, rng: np.random.Generator, count: int, spread: float = 0.7) -> FloatArray:
        """``count`` poses near the guide points ahead of the progress (``(count, 3)``).

        Examples
        --------
        >>> g = Guide(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]), ahead=1)
        >>> g.sample(np.random.default_rng(0), 4, spread=0.1).shape
        (4, 3)
        """
        hi = min(len(self.points), self.reached + self.ahead + 1)
        idx = rng.integers(self.reached, hi, size=count)
        out = self.points[idx].copy()
        out[:, :2] += rng.normal(0.0, spread, size=(count, 2))
        out[:, 2] = np.mod(out[:, 2] + rng.normal(0.0, 0.3, size=count) + math.pi,
                           2 * math.pi) - math.pi
        return out


def build_guide(problem: Problem, checkers: CheckerSource, spacing: float = 1.0,
                resolution: float = 0.25) -> Guide | None:
    """The guide of ``problem`` (local frame), or None when the field finds no way.

    The clearance raster is kept by ``checkers.memo`` under the key Hybrid A* uses, so either
    planner reuses the other's.

    Examples
    --------
    >>> import nhplan
    >>> world = nhplan.load_world("maps/maze.yaml")
    >>> p = nhplan.Planner(world)
    >>> problem = Problem.create(world, world.vehicle, world.start, world.goal)
    >>> g = build_guide(problem, p)
    >>> g is not None and len(g.points) > 20
    True
    """
    from nhplan.planning.hybrid.heuristics import clearance_raster, distance_field

    world = problem.world
    area = world.bounds.width * world.bounds.height
    res = max(resolution, math.sqrt(area / _MAX_CELLS))
    raster = checkers.memo(("hybrid-clearance", res), lambda: clearance_raster(world, res))
    goal = problem.goal.pose
    rect = problem.vehicle.bodies[0].rectangle
    field = distance_field(world, (goal.x, goal.y), rect.inradius(), res, raster)
    dist = field.dist
    rows, cols = dist.shape
    b = world.bounds
    i = min(max(int((problem.start.y - b.ymin) // res), 0), rows - 1)
    j = min(max(int((problem.start.x - b.xmin) // res), 0), cols - 1)
    if not math.isfinite(dist[i, j]):
        return None
    cells = [(i, j)]
    for _ in range(rows * cols):
        if dist[i, j] == 0.0:
            break
        nxt = min(((i + di, j + dj) for di, dj in _STEPS
                   if 0 <= i + di < rows and 0 <= j + dj < cols),
                  key=lambda c: dist[c])
        if not dist[nxt] < dist[i, j]:
            break
        i, j = nxt
        cells.append(nxt)
    xy = np.array([[b.xmin + (c + 0.5) * res, b.ymin + (r + 0.5) * res] for r, c in cells])
    xy = np.vstack([[problem.start.x, problem.start.y], xy, [goal.x, goal.y]])
    seg = np.hypot(*np.diff(xy, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    keep = np.unique(np.searchsorted(s, np.arange(0.0, s[-1], spacing)))
    pts = xy[keep]
    nxt_pts = np.vstack([pts[1:], [[goal.x, goal.y]]])
    yaw = np.arctan2(nxt_pts[:, 1] - pts[:, 1], nxt_pts[:, 0] - pts[:, 0])
    poses = np.column_stack([pts, yaw])
    poses = np.vstack([poses, [goal.x, goal.y, goal.yaw]])
    return Guide(poses)
