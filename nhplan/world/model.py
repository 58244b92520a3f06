"""The world a vehicle plans in: bounds, obstacles, and optionally start, goal and vehicle."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry.base import BaseGeometry

from nhplan.errors import InputError
from nhplan.geometry import Pose
from nhplan.vehicles import Vehicle

__all__ = ["Bounds", "OccupancyGrid", "World"]


@dataclass(frozen=True, slots=True)
class Bounds:
    """An axis-aligned box ``[xmin, xmax] x [ymin, ymax]`` in metres.

    Examples
    --------
    >>> Bounds(0, 0, 20, 10)
    Bounds(xmin=0.0, ymin=0.0, xmax=20.0, ymax=10.0)
    >>> Bounds(0, 0, -1, 10)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'bounds': bounds are inverted or empty
    (need xmin < xmax and ymin < ymax), got [0, 0, -1, 10]
    """

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    def __post_init__(self) -> None:
        vals = (self.xmin, self.ymin, self.xmax, self.ymax)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals):
            raise InputError(f"bounds must be finite numbers, got {list(vals)}", field="bounds")
        if not (self.xmax > self.xmin and self.ymax > self.ymin):
            raise InputError(
                "bounds are inverted or empty (need xmin < xmax and ymin < ymax), "
                f"got {list(vals)}",
                field="bounds",
            )
        for name in ("xmin", "ymin", "xmax", "ymax"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def width(self) -> float:
        """Extent along x, ``xmax - xmin`` (m).

        Examples
        --------
        >>> b = Bounds(0, 0, 20, 10)
        >>> b.width
        20.0
        """
        return self.xmax - self.xmin

    @property
    def height(self) -> float:
        """Extent along y, ``ymax - ymin`` (m).

        Examples
        --------
        >>> b = Bounds(0, 0, 20, 10)
        >>> b.height
        10.0
        """
        return self.ymax - self.ymin

    @property
    def center(self) -> tuple[float, float]:
        """The box's centre ``(x, y)``.

        Examples
        --------
        >>> b = Bounds(0, 0, 20, 10)
        >>> b.center
        (10.0, 5.0)
        """
        return (0.5 * (self.xmin + self.xmax), 0.5 * (self.ymin + self.ymax))

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Whether each point ``(N, 2)`` (or pose ``(N, 3)``) lies inside the closed box.

        Examples
        --------
        >>> b = Bounds(0, 0, 20, 10)
        >>> b.contains([[0, 0], [20, 10.5]])
        array([ True, False])
        >>> b.contains([5, 5, 3.0])
        array([ True])
        """
        p = np.asarray(points, dtype=float).reshape(-1, np.shape(points)[-1])
        return (
            (p[:, 0] >= self.xmin)
            & (p[:, 0] <= self.xmax)
            & (p[:, 1] >= self.ymin)
            & (p[:, 1] <= self.ymax)
        )

    def as_list(self) -> list[float]:
        """``[xmin, ymin, xmax, ymax]``, as map files and JSON outputs write bounds.

        Examples
        --------
        >>> b = Bounds(0, 0, 20, 10)
        >>> b.as_list()
        [0.0, 0.0, 20.0, 10.0]
        """
        return [self.xmin, self.ymin, self.xmax, self.ymax]

    def translated(self, dx: float, dy: float) -> Bounds:
        """The same box moved by ``(dx, dy)``.

        Examples
        --------
        >>> b = Bounds(0, 0, 20, 10)
        >>> b.translated(-10, -5).as_list()
        [-10.0, -5.0, 10.0, 5.0]
        """
        return Bounds(self.xmin + dx, self.ymin + dy, self.xmax + dx, self.ymax + dy)


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A boolean occupancy grid.

    ``occupied[i, j]`` is the cell whose lower-left corner is
    ``(origin[0] + j * resolution, origin[1] + i * resolution)``: row 0 is the *lowest* y
    (image files are flipped on reading so that this holds).  Unknown cells count as occupied.

    Examples
    --------
    Two rows of three 0.5 m cells; the occupied one is in the lowest row, the middle column:

    >>> import numpy as np
    >>> cells = np.array([[False, True, False], [False, False, False]])
    >>> grid = OccupancyGrid(cells, 0.5, origin=(1.0, 2.0))
    >>> grid.shape, grid.extent.as_list()
    ((2, 3), [1.0, 2.0, 2.5, 3.0])
    """

    occupied: NDArray[np.bool_]
    resolution: float
    origin: tuple[float, float]
    #: Which cells are unknown rather than seen occupied (same shape, row 0 = lowest y), when
    #: the map says; they are in ``occupied`` too.  ``None``: the map does not distinguish.
    unknown: NDArray[np.bool_] | None = None

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, columns)`` of the grid.

        Examples
        --------
        >>> import numpy as np
        >>> cells = np.array([[False, True, False], [False, False, False]])
        >>> grid = OccupancyGrid(cells, 0.5, origin=(1.0, 2.0))
        >>> grid.shape
        (2, 3)
        """
        return (int(self.occupied.shape[0]), int(self.occupied.shape[1]))

    @property
    def extent(self) -> Bounds:
        """The box the cells cover, in metres.

        Examples
        --------
        >>> import numpy as np
        >>> cells = np.array([[False, True, False], [False, False, False]])
        >>> grid = OccupancyGrid(cells, 0.5, origin=(1.0, 2.0))
        >>> grid.extent
        Bounds(xmin=1.0, ymin=2.0, xmax=2.5, ymax=3.0)
        """
        rows, cols = self.shape
        ox, oy = self.origin
        return Bounds(ox, oy, ox + cols * self.resolution, oy + rows * self.resolution)

    def translated(self, dx: float, dy: float) -> OccupancyGrid:
        """The same cells with the origin moved by ``(dx, dy)``.

        Examples
        --------
        >>> import numpy as np
        >>> cells = np.array([[False, True, False], [False, False, False]])
        >>> grid = OccupancyGrid(cells, 0.5, origin=(1.0, 2.0))
        >>> grid.translated(-1.0, -2.0).origin
        (0.0, 0.0)
        """
        return OccupancyGrid(
            self.occupied, self.resolution, (self.origin[0] + dx, self.origin[1] + dy),
            self.unknown,
        )


@dataclass(frozen=True, eq=False)
class World:
    """Bounds and obstacles (immutable), plus what a map file may say about the problem.

    Parameters
    ----------
    bounds
        The box the whole vehicle must stay inside.
    obstacles
        Obstacles as shapely geometries (polygons; occupancy maps give merged cell polygons).
    start, goal
        Poses of the rear-axle centre, when the file gives them.
    vehicle
        The vehicle the file names, when it names one.
    grid
        The occupancy grid an image map was read from (``None`` for vector worlds). Obstacles
        then hold the same cells as merged polygons.
    source
        Path of the file the world was read from.
    format
        Name of the reader that produced the world (``"nhplan-yaml"``, ``"ros"``, ...).
    name
        A short label (the file stem by default).

    Examples
    --------
    >>> import shapely
    >>> World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),), start=Pose(2, 2))
    World(name='world', format='python', bounds=[0.0, 0.0, 20.0, 10.0], obstacles=<1>,
          start=Pose(x=2.0, y=2.0, yaw=0.0), goal=None, vehicle=None, grid=None, source=None)

    Map files give worlds too (see :func:`~nhplan.world.load_world`):

    >>> from nhplan.world import load_world
    >>> world = load_world("maps/parallel_parking.yaml")
    >>> world.format, world.vehicle.name, world.bounds.as_list()
    ('nhplan-yaml', ...)
    """

    bounds: Bounds
    obstacles: tuple[BaseGeometry, ...] = ()
    start: Pose | None = None
    goal: Pose | None = None
    vehicle: Vehicle | None = None
    grid: OccupancyGrid | None = None
    source: str | None = None
    format: str = "python"
    name: str = "world"
    metadata: dict[str, object] = field(default_factory=dict)

    def __repr__(self) -> str:
        # Occupancy maps hold thousands of obstacles: summarize instead of printing them all.
        grid = "None" if self.grid is None else f"<{self.grid.shape[0]}x{self.grid.shape[1]}>"
        car = None if self.vehicle is None else self.vehicle.name
        return (
            f"World(name={self.name!r}, format={self.format!r}, bounds={self.bounds.as_list()}, "
            f"obstacles=<{len(self.obstacles)}>, start={self.start}, goal={self.goal}, "
            f"vehicle={car!r}, grid={grid}, source={self.source!r})"
        )

    @cached_property
    def obstacle_union(self) -> BaseGeometry:
        """All obstacles as one (prepared) geometry.

        Examples
        --------
        >>> import shapely
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> world.obstacle_union.area
        8.0
        >>> world.obstacle_union.contains(shapely.Point(10, 1))
        True
        """
        union = shapely.union_all(list(self.obstacles)) if self.obstacles else shapely.Polygon()
        shapely.prepare(union)
        return union

    @cached_property
    def obstacles_are_grid(self) -> bool:
        """Whether the obstacles are exactly the grid's merged cell boxes (as the map readers
        make them), so that distances may be taken from the cells instead of the polygons.

        Examples
        --------
        >>> import shapely
        >>> World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)).obstacles_are_grid
        False
        """
        from nhplan.world.io.cells import grid_rectangles

        g = self.grid
        if g is None or not self.obstacles:
            return False
        rects = grid_rectangles(g.occupied)
        if len(rects) != len(self.obstacles):
            return False
        res = float(g.resolution)
        gx, gy = g.origin
        expect = np.column_stack([gx + rects[:, 1] * res, gy + rects[:, 0] * res,
                                  gx + rects[:, 3] * res, gy + rects[:, 2] * res])
        arr = np.empty(len(self.obstacles), dtype=object)
        arr[:] = list(self.obstacles)
        if not np.all(shapely.get_type_id(arr) == 3):  # polygons
            return False
        got = shapely.bounds(arr)
        tol = 1e-12 + 1e-13 * float(np.max(np.abs(expect)))  # rounding of moves, < 1e-6 m
        box_area = (got[:, 2] - got[:, 0]) * (got[:, 3] - got[:, 1])
        return bool(np.allclose(got, expect, rtol=0.0, atol=tol)
                    and np.allclose(shapely.area(arr), box_area, rtol=1e-9, atol=0.0))

    @cached_property
    def obstacle_tree(self) -> shapely.STRtree:
        """The obstacles in a shapely ``STRtree`` (milliseconds to build, where the union of a
        large occupancy map's boxes takes seconds), for queries near a region.

        Examples
        --------
        >>> import shapely
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> world.obstacle_tree.query(shapely.box(10, 1, 12, 2), predicate="intersects").tolist()
        [0]
        """
        return shapely.STRtree(list(self.obstacles))

    def with_problem(self, start: Pose | None = None, goal: Pose | None = None) -> World:
        """A copy with other start and/or goal poses (``None`` keeps the current one).

        Examples
        --------
        >>> import shapely
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> world = world.with_problem(Pose(2, 2), Pose(18, 2))
        >>> world.start, world.goal
        (Pose(x=2.0, y=2.0, yaw=0.0), Pose(x=18.0, y=2.0, yaw=0.0))
        >>> world.with_problem(goal=Pose(18, 8)).start
        Pose(x=2.0, y=2.0, yaw=0.0)
        """
        return replace(
            self,
            start=start if start is not None else self.start,
            goal=goal if goal is not None else self.goal,
        )

    def translated(self, dx: float, dy: float) -> World:
        """The same world moved by ``(dx, dy)`` (obstacles, bounds, grid, start and goal).

        Examples
        --------
        >>> import shapely
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> moved = world.with_problem(start=Pose(2, 2)).translated(-10, -5)
        >>> moved.bounds.as_list(), moved.obstacles[0].bounds, moved.start
        ([-10.0, -5.0, 10.0, 5.0], (-1.0, -5.0, 1.0, -1.0), Pose(x=-8.0, y=-3.0, yaw=0.0))
        """

        def move(p: Pose | None) -> Pose | None:
            return None if p is None else Pose(p.x + dx, p.y + dy, p.yaw)

        return replace(
            self,
            bounds=self.bounds.translated(dx, dy),
            obstacles=tuple(shapely.affinity.translate(o, dx, dy) for o in self.obstacles),
            start=move(self.start),
            goal=move(self.goal),
            grid=None if self.grid is None else self.grid.translated(dx, dy),
        )
