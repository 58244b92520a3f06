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
from nhplan.vehicles import Car

__all__ = ["Bounds", "OccupancyGrid", "World"]


@dataclass(frozen=True, slots=True)
class Bounds:
    """An axis-aligned box ``[xmin, xmax] x [ymin, ymax]`` in metres."""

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
        return self.xmax - self.xmin

    @property
    def height(self) -> float:
        return self.ymax - self.ymin

    @property
    def center(self) -> tuple[float, float]:
        return (0.5 * (self.xmin + self.xmax), 0.5 * (self.ymin + self.ymax))

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Whether each point ``(N, 2)`` (or pose ``(N, 3)``) lies inside the closed box."""
        p = np.asarray(points, dtype=float).reshape(-1, np.shape(points)[-1])
        return (
            (p[:, 0] >= self.xmin)
            & (p[:, 0] <= self.xmax)
            & (p[:, 1] >= self.ymin)
            & (p[:, 1] <= self.ymax)
        )

    def as_list(self) -> list[float]:
        return [self.xmin, self.ymin, self.xmax, self.ymax]

    def translated(self, dx: float, dy: float) -> Bounds:
        return Bounds(self.xmin + dx, self.ymin + dy, self.xmax + dx, self.ymax + dy)


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A boolean occupancy grid.

    ``occupied[i, j]`` is the cell whose lower-left corner is
    ``(origin[0] + j * resolution, origin[1] + i * resolution)``: row 0 is the *lowest* y
    (image files are flipped on reading so that this holds).  Unknown cells count as occupied.
    """

    occupied: NDArray[np.bool_]
    resolution: float
    origin: tuple[float, float]

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.occupied.shape[0]), int(self.occupied.shape[1]))

    @property
    def extent(self) -> Bounds:
        rows, cols = self.shape
        ox, oy = self.origin
        return Bounds(ox, oy, ox + cols * self.resolution, oy + rows * self.resolution)

    def translated(self, dx: float, dy: float) -> OccupancyGrid:
        return OccupancyGrid(
            self.occupied, self.resolution, (self.origin[0] + dx, self.origin[1] + dy)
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
    """

    bounds: Bounds
    obstacles: tuple[BaseGeometry, ...] = ()
    start: Pose | None = None
    goal: Pose | None = None
    vehicle: Car | None = None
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
        """All obstacles as one (prepared) geometry."""
        union = shapely.union_all(list(self.obstacles)) if self.obstacles else shapely.Polygon()
        shapely.prepare(union)
        return union

    def with_problem(self, start: Pose | None = None, goal: Pose | None = None) -> World:
        """A copy with other start and/or goal poses."""
        return replace(
            self,
            start=start if start is not None else self.start,
            goal=goal if goal is not None else self.goal,
        )

    def translated(self, dx: float, dy: float) -> World:
        """The same world moved by ``(dx, dy)`` (obstacles, bounds, grid, start and goal)."""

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
