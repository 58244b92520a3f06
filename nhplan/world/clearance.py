"""What a vehicle footprint at a pose collides with, and by how much (for error messages).

:func:`footprint_conflicts` is an independent shapely computation (it shares nothing with the
FCL collision checker): it names the obstacles (by index) or occupancy-map cells a footprint
overlaps and the bounds it crosses, with the overlap's area and depth, so that an invalid
start or goal can be explained and drawn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from nhplan.geometry import Pose, rectangle_corners
from nhplan.vehicles import Car, VehicleModel
from nhplan.world.model import World

__all__ = ["Conflict", "describe_conflicts", "footprint", "footprint_conflicts"]


@dataclass(frozen=True, eq=False)
class Conflict:
    """One thing a footprint collides with.

    Attributes
    ----------
    kind
        ``"obstacle"`` (a vector obstacle), ``"cells"`` (occupied cells of an occupancy map) or
        ``"bounds"`` (the footprint reaches outside the world's bounds).
    what
        A short text naming it: ``"obstacle 3"``, ``"14 blocked map cells (occupied or
        unknown) in x 2..4 m, y 0..1.5 m"``, ``"the bounds (xmin 0)"``.
    area
        Area of the overlap (m²): the part inside the obstacle or cells, or outside the bounds.
    depth
        How far (m) the footprint reaches into the obstacle or beyond the bound: roughly how far
        the vehicle must move to clear it.
    overlap
        The overlapping region, a shapely geometry (for drawing).

    Examples
    --------
    >>> import shapely
    >>> c = Conflict("obstacle", "obstacle 3", 0.5, 0.25, shapely.box(0, 0, 1, 0.5))
    >>> str(c)
    'obstacle 3 (overlap 0.5 m², 0.25 m deep)'
    """

    kind: str
    what: str
    area: float
    depth: float
    overlap: BaseGeometry

    def __str__(self) -> str:
        return f"{self.what} (overlap {self.area:.2g} m², {self.depth:.2g} m deep)"


def footprint(vehicle: Car | VehicleModel, pose: Pose) -> BaseGeometry:
    """The union of the vehicle's body rectangles at ``pose`` (trailers in line).

    Examples
    --------
    >>> from nhplan import vehicle
    >>> round(footprint(vehicle("car"), Pose(0, 0)).area, 2)
    8.1
    """
    from nhplan.vehicles.car import pose_states

    poses = np.asarray(vehicle.body_poses(pose_states(vehicle, pose.as_array())), dtype=float)
    rects = [
        shapely.Polygon(rectangle_corners(poses[:, b], body.rectangle)[0])
        for b, body in enumerate(vehicle.bodies)
    ]
    return shapely.union_all(rects)


def _depth(overlap: BaseGeometry, inner: BaseGeometry, outer: BaseGeometry) -> float:
    """How deep ``overlap`` (= inner ∩ outer) reaches: the largest distance of its vertices from
    either boundary, whichever is larger per vertex (a car corner inside an obstacle, or an
    obstacle corner inside the car)."""
    pts = shapely.points(shapely.get_coordinates(overlap))
    if len(pts) == 0:
        return 0.0
    d_in = shapely.distance(pts, inner.boundary)
    d_out = shapely.distance(pts, outer.boundary)
    return float(np.max(np.maximum(d_in, d_out)))


def footprint_conflicts(
    world: World, vehicle: Car | VehicleModel, pose: Pose
) -> list[Conflict]:
    """Everything the vehicle's footprint at ``pose`` collides with (empty when it is free).

    Obstacles of a vector world are named by their index in ``world.obstacles`` (the order of
    the map file); an occupancy map reports the occupied cells it covers as one conflict.

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> for c in footprint_conflicts(world, vehicle("car"), Pose(6, 0.5)):
    ...     print(c)
    obstacle 0 (overlap 0.91 m², 0.65 m deep)
    the bounds (ymin 0) (overlap 1.8 m², 0.4 m deep)
    >>> footprint_conflicts(world, vehicle("car"), Pose(4, 6))
    []
    """
    fp = footprint(vehicle, pose)
    out: list[Conflict] = []
    if world.grid is not None:
        out.extend(_cell_conflicts(world, fp))
    else:
        obstacles = list(world.obstacles)
        if obstacles:
            tree = shapely.STRtree(obstacles)
            for i in sorted(int(j) for j in tree.query(fp, predicate="intersects")):
                ov = shapely.intersection(fp, obstacles[i])
                if ov.area <= 0:
                    continue
                out.append(Conflict("obstacle", f"obstacle {i}", float(ov.area),
                                    _depth(ov, fp, obstacles[i]), ov))
    b = world.bounds
    box = shapely.box(b.xmin, b.ymin, b.xmax, b.ymax)
    outside = shapely.difference(fp, box)
    if outside.area > 0:
        xmin, ymin, xmax, ymax = fp.bounds
        sides = [
            (name, reach)
            for name, reach in (
                (f"xmin {b.xmin:g}", b.xmin - xmin),
                (f"ymin {b.ymin:g}", b.ymin - ymin),
                (f"xmax {b.xmax:g}", xmax - b.xmax),
                (f"ymax {b.ymax:g}", ymax - b.ymax),
            )
            if reach > 0
        ]
        out.append(Conflict(
            "bounds",
            f"the bounds ({', '.join(n for n, _ in sides)})",
            float(outside.area),
            float(max(r for _, r in sides)),
            outside,
        ))
    return out


def _cell_conflicts(world: World, fp: BaseGeometry) -> list[Conflict]:
    g = world.grid
    assert g is not None
    res, (ox, oy) = g.resolution, g.origin
    rows, cols = g.shape
    xmin, ymin, xmax, ymax = fp.bounds
    c0, c1 = max(int(np.floor((xmin - ox) / res)), 0), min(int(np.ceil((xmax - ox) / res)), cols)
    r0, r1 = max(int(np.floor((ymin - oy) / res)), 0), min(int(np.ceil((ymax - oy) / res)), rows)
    if c1 <= c0 or r1 <= r0:
        return []
    rr, cc = np.nonzero(g.occupied[r0:r1, c0:c1])
    if len(rr) == 0:
        return []
    rr, cc = rr + r0, cc + c0
    boxes = shapely.box(ox + cc * res, oy + rr * res, ox + (cc + 1) * res, oy + (rr + 1) * res)
    hit = shapely.area(shapely.intersection(boxes, fp)) > 0
    if not np.any(hit):
        return []
    cells = shapely.union_all(boxes[hit])
    ov = shapely.intersection(fp, cells)
    cx0, cy0, cx1, cy1 = cells.bounds
    what = (f"{int(hit.sum())} blocked map cell{'s' if hit.sum() != 1 else ''} "
            f"(occupied or unknown) in x {cx0:.4g}..{cx1:.4g} m, y {cy0:.4g}..{cy1:.4g} m")
    return [Conflict("cells", what, float(ov.area), _depth(ov, fp, cells), ov)]


def describe_conflicts(conflicts: list[Conflict]) -> str:
    """One phrase for a list of conflicts: ``"collides with obstacle 0 (...) and ..."``.

    Examples
    --------
    >>> describe_conflicts([])
    "collides with nothing (it is closer to an obstacle than the planner's safety margin)"
    """
    if not conflicts:
        return ("collides with nothing (it is closer to an obstacle than the planner's "
                "safety margin)")
    parts = [str(c) for c in conflicts[:5]]
    if len(conflicts) > 5:
        parts.append(f"{len(conflicts) - 5} more")
    return "collides with " + "; ".join(parts)
