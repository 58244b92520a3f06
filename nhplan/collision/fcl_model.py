"""The FCL adapter: the only module of nhplan that imports python-fcl.

FCL is a 3-D library, so the planar problem is lifted into 3-D like this:

* every obstacle polygon is triangulated exactly (constrained Delaunay, holes respected) and all
  triangles of all obstacles go into **one** ``BVHModel`` lying in the plane ``z = 0`` (the
  degenerate, zero-height slab: a flat triangle soup is all FCL needs, because the query body
  below spans the plane);
* every vehicle body is an FCL ``Box`` of its (margin-inflated) rectangle, ``2 m`` tall and
  centred on ``z = 0``.  A box meets a triangle of the soup exactly when the planar rectangle
  meets the planar triangle, so a box lying wholly *inside* an obstacle is still reported (its
  volume crosses the triangles' plane), which a closed 3-D mesh would miss;
* for distances the body is also a two-triangle ``BVHModel`` in the plane: FCL's box-to-mesh
  distance (GJK on box vs triangle) is off by up to 0.3 m on python-fcl 0.7, while mesh-to-mesh
  distance uses exact triangle-triangle distances (measured: error below 1e-14 m).

Queries call ``fcl.collide`` / ``fcl.distance`` on the two objects directly, with no broadphase
manager and no Python callback.  The objects are mutated per query, so one model must not be
shared between threads.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from nhplan.errors import InputError

__all__ = ["FclObstacleModel", "polygon_parts", "triangulate"]

#: Half the height of the query boxes (m); any positive value works.
_BOX_HALF_HEIGHT = 1.0


def polygon_parts(geoms: Iterable[BaseGeometry]) -> list[shapely.Polygon]:
    """Flatten obstacle geometries into non-empty polygons.

    Raises
    ------
    InputError
        For geometries without area (points, lines): they cannot be obstacles for a footprint
        check that is meant to agree with area intersection.

    Examples
    --------
    >>> import shapely
    >>> two = shapely.box(0, 0, 1, 1) | shapely.box(2, 0, 3, 1)
    >>> parts = polygon_parts([two, shapely.Polygon()])
    >>> [p.bounds for p in parts]
    [(0.0, 0.0, 1.0, 1.0), (2.0, 0.0, 3.0, 1.0)]
    >>> polygon_parts([shapely.Point(0, 0)])
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'obstacles': obstacles must be polygons, got a Point
    """
    out: list[shapely.Polygon] = []
    stack = list(geoms)
    while stack:
        g = stack.pop()
        if g is None or g.is_empty:
            continue
        if isinstance(g, shapely.Polygon):
            out.append(g)
        elif isinstance(g, (shapely.MultiPolygon, shapely.GeometryCollection)):
            stack.extend(g.geoms)
        else:
            raise InputError(
                f"obstacles must be polygons, got a {g.geom_type}", field="obstacles"
            )
    out.reverse()
    return out


def triangulate(polygons: Sequence[shapely.Polygon]) -> NDArray[np.float64]:
    """Triangles ``(T, 3, 2)`` whose union is exactly the union of ``polygons``.

    Uses shapely's constrained Delaunay triangulation, which keeps every polygon edge and
    respects holes; the triangle vertices are the polygon vertices, so no coordinate moves.

    Examples
    --------
    >>> import shapely
    >>> triangles = triangulate([shapely.box(0, 0, 2, 1)])
    >>> triangles.shape, shapely.union_all(shapely.polygons(triangles)).area
    ((2, 3, 2), 2.0)
    """
    if len(polygons) == 0:
        return np.zeros((0, 3, 2))
    arr = np.empty(len(polygons), dtype=object)
    arr[:] = list(polygons)
    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(arr))
    if len(tris) == 0:
        return np.zeros((0, 3, 2))
    coords = shapely.get_coordinates(shapely.get_exterior_ring(tris))
    return coords.reshape(-1, 4, 2)[:, :3, :].copy()


class FclObstacleModel:
    """One FCL triangle model of all obstacles plus one query box per vehicle body.

    Parameters
    ----------
    triangles
        ``(T, 3, 2)`` obstacle triangles (see :func:`triangulate`), in the checker's local
        frame (coordinates near the origin: keep them small for FCL's precision).
    half_sizes
        ``(half_length, half_width)`` of each body's rectangle (already inflated by any margin).

    Examples
    --------

    A 2 m x 1 m obstacle and one 1 m x 0.5 m body:

    >>> import shapely
    >>> model = FclObstacleModel(triangulate([shapely.box(0, 0, 2, 1)]), [(0.5, 0.25)])
    >>> model.n_triangles
    2
    """

    def __init__(
        self, triangles: NDArray[np.float64], half_sizes: Sequence[tuple[float, float]]
    ) -> None:
        import fcl  # the only fcl import of nhplan

        self._fcl = fcl
        tri = np.asarray(triangles, dtype=float).reshape(-1, 3, 2)
        self.n_triangles = int(tri.shape[0])
        self._obstacle = None
        if self.n_triangles:
            verts = np.zeros((3 * self.n_triangles, 3))
            verts[:, :2] = tri.reshape(-1, 2)
            faces = np.arange(3 * self.n_triangles, dtype=np.int64).reshape(-1, 3)
            mesh = fcl.BVHModel()
            mesh.beginModel(len(verts), len(faces))
            mesh.addSubModel(verts, faces)
            mesh.endModel()
            self._obstacle = fcl.CollisionObject(mesh, fcl.Transform())
        self._boxes = []
        self._flat = []
        for hx, hy in half_sizes:
            box = fcl.Box(2.0 * hx, 2.0 * hy, 2.0 * _BOX_HALF_HEIGHT)
            self._boxes.append(fcl.CollisionObject(box, fcl.Transform()))
            rect = np.array([[-hx, -hy, 0.0], [hx, -hy, 0.0], [hx, hy, 0.0], [-hx, hy, 0.0]])
            flat = fcl.BVHModel()
            flat.beginModel(4, 2)
            flat.addSubModel(rect, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64))
            flat.endModel()
            self._flat.append(fcl.CollisionObject(flat, fcl.Transform()))
        self._request = fcl.CollisionRequest()
        self._dist_request = fcl.DistanceRequest()
        self._quat = np.array([1.0, 0.0, 0.0, 0.0])
        self._trans = np.zeros(3)

    def with_bodies(self, half_sizes: Sequence[tuple[float, float]]) -> FclObstacleModel:
        """A model of the same obstacles (their FCL objects shared, not rebuilt) for other
        bodies, e.g. the footprint inflated by another margin.

        Examples
        --------
        >>> import shapely
        >>> model = FclObstacleModel(triangulate([shapely.box(0, 0, 2, 1)]), [(0.5, 0.25)])
        >>> wide = model.with_bodies([(0.5, 0.35)])
        >>> model.collides(0, 1.0, 1.3, 0.0), wide.collides(0, 1.0, 1.3, 0.0)
        (False, True)
        """
        other = FclObstacleModel(np.zeros((0, 3, 2)), half_sizes)
        other.n_triangles = self.n_triangles
        other._obstacle = self._obstacle
        return other

    def _place(self, obj: object, x: float, y: float, yaw: float) -> None:
        q, t = self._quat, self._trans
        q[0] = math.cos(0.5 * yaw)
        q[3] = math.sin(0.5 * yaw)
        t[0] = x
        t[1] = y
        obj.setQuatRotation(q)  # type: ignore[attr-defined]
        obj.setTranslation(t)  # type: ignore[attr-defined]

    def collides(self, body: int, x: float, y: float, yaw: float) -> bool:
        """Whether body ``body``'s rectangle centred at ``(x, y)`` with heading ``yaw`` meets
        any obstacle (touching counts as meeting, up to FCL's floating-point tolerance).

        Examples
        --------
        >>> import shapely
        >>> model = FclObstacleModel(triangulate([shapely.box(0, 0, 2, 1)]), [(0.5, 0.25)])
        >>> model.collides(0, 1.0, 1.2, 0.0), model.collides(0, 1.0, 1.3, 0.0)
        (True, False)
        """
        if self._obstacle is None:
            return False
        obj = self._boxes[body]
        self._place(obj, x, y, yaw)
        return bool(
            self._fcl.collide(obj, self._obstacle, self._request, self._fcl.CollisionResult())
        )

    def distance(self, body: int, x: float, y: float, yaw: float) -> float:
        """Distance (m) from the body rectangle to the nearest obstacle; ``0.0`` when they
        meet (FCL gives no penetration depth for meshes) and ``inf`` without obstacles.

        Examples
        --------
        >>> import shapely
        >>> model = FclObstacleModel(triangulate([shapely.box(0, 0, 2, 1)]), [(0.5, 0.25)])
        >>> model.distance(0, 1.0, 2.25, 0.0), model.distance(0, 1.0, 0.5, 0.0)
        (1.0, 0.0)
        """
        if self._obstacle is None:
            return math.inf
        if self.collides(body, x, y, yaw):
            return 0.0
        obj = self._flat[body]
        self._place(obj, x, y, yaw)
        d = float(
            self._fcl.distance(
                obj, self._obstacle, self._dist_request, self._fcl.DistanceResult()
            )
        )
        return max(d, 0.0)
