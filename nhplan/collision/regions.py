"""Obstacles indexed by region, so that a checker's set-up grows with the region it is asked about.

A large map (a SLAM occupancy grid of a million cells, thousands of merged cell boxes) is mostly
never visited by one query.  :class:`ObstacleIndex` keeps the obstacle parts in the checker's
local frame with a shapely ``STRtree`` (built in milliseconds) and computes the expensive parts
only where they are needed:

* triangles (for FCL) per obstacle part, on first use; convex quadrilaterals (every box of an
  occupancy map) are cut along a diagonal without shapely's triangulation;
* clearance-field values (see :mod:`nhplan.collision.distance_field`) for any block of raster
  cells, from the parts within ``reach`` of the block; occupancy worlds whose obstacles are
  exactly their grid's cells use :func:`~nhplan.collision.distance_field.grid_distances`
  instead (exact point-to-cell distances, separable, no polygon work at all).

:class:`TiledField` is a :class:`~nhplan.collision.distance_field.ClearanceField` whose table
is filled tile by tile, the first time a body centre falls in a tile (its 3 x 3 neighbourhood,
since a tile is at least as wide as the farthest cell a body's covers read from the body
centre), so its memory pages too are taken only where queries went.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from nhplan.collision.distance_field import (
    ClearanceField,
    field_rows,
    grid_distances,
    rows_from_distances,
)
from nhplan.world import World

__all__ = ["ObstacleIndex", "TiledField", "TiledModel", "grid_cells"]

#: The smallest tile side (m): smaller tiles waste less but cost more bookkeeping per build.
MIN_TILE = 4.0
#: Body lookups of an unfilled tile before it is filled: until then FCL decides those bodies.
#: Filling a tile costs about as much as this many FCL queries (0.6 ms a tile on the shipped
#: maps and on a 1140 x 1036-cell SLAM map, against 8-30 us a query), so a tile is filled once
#: leaving it to FCL has cost what filling it would: a uniform sampler that visits each part of
#: a large map a few times does not pay for filling the whole field, and a search that keeps
#: coming back (Hybrid A* asks about dozens of poses per expansion) fills what it uses at once.
#: Counting calls instead (24 of them) left 60 % of a first Hybrid A* search's states to FCL.
HOT = 48
#: Smallest side (m) of the regions that get their own FCL model.
MIN_FCL_TILE = 16.0


class ObstacleIndex:
    """Obstacle parts of one world in a checker's local frame, queried by region.

    Parameters
    ----------
    parts
        Obstacle polygons (local frame).
    grid
        ``(occupied, x0, y0, resolution)`` of an occupancy grid whose blocked cells are exactly
        the union of ``parts`` (local frame), or ``None``.

    Examples
    --------
    >>> import shapely
    >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1), shapely.box(5, 5, 6, 7)])
    >>> index.near((4.0, 4.0, 8.0, 8.0)).tolist()
    [1]
    >>> index.triangles([1]).shape
    (2, 3, 2)
    """

    def __init__(
        self,
        parts: Sequence[shapely.Polygon],
        grid: tuple[NDArray[np.bool_], float, float, float] | None = None,
    ) -> None:
        self.parts = np.empty(len(parts), dtype=object)
        self.parts[:] = list(parts)
        self.tree = shapely.STRtree(self.parts)
        self.grid = grid
        self._triangles: dict[int, NDArray[np.float64]] = {}
        self._everything: Any = None

    def __len__(self) -> int:
        return len(self.parts)

    def near(self, box: tuple[float, float, float, float]) -> NDArray[np.intp]:
        """Indices (sorted) of the parts whose envelope meets the axis-aligned ``box``.

        Examples
        --------
        >>> import shapely
        >>> ObstacleIndex([shapely.box(0, 0, 1, 1)]).near((2.0, 2.0, 3.0, 3.0)).tolist()
        []
        """
        if len(self.parts) == 0:
            return np.zeros(0, dtype=np.intp)
        hits = self.tree.query(shapely.box(*box))
        return np.sort(np.asarray(hits, dtype=np.intp))

    def triangles(self, indices: Sequence[int] | NDArray[np.intp]) -> NDArray[np.float64]:
        """Triangles ``(T, 3, 2)`` whose union is exactly the union of the given parts.

        Examples
        --------
        >>> import shapely
        >>> ObstacleIndex([shapely.box(0, 0, 2, 1)]).triangles([0]).tolist()[0]
        [[2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
        """
        todo = [int(i) for i in indices if int(i) not in self._triangles]
        if todo:
            self._triangulate(todo)
        got = [self._triangles[int(i)] for i in indices]
        return np.concatenate(got) if got else np.zeros((0, 3, 2))

    def _triangulate(self, todo: list[int]) -> None:
        from nhplan.collision.fcl_model import triangulate

        polys = self.parts[todo]
        n_coords = shapely.get_num_coordinates(polys)
        simple = (n_coords == 5) & (shapely.get_num_interior_rings(polys) == 0)
        quads = [todo[k] for k in np.flatnonzero(simple)]
        if quads:
            ring = shapely.get_coordinates(shapely.get_exterior_ring(self.parts[quads]))
            ring = ring.reshape(-1, 5, 2)[:, :4, :]
            edge = np.roll(ring, -1, axis=1) - ring
            nxt = np.roll(edge, -1, axis=1)
            cross = edge[..., 0] * nxt[..., 1] - edge[..., 1] * nxt[..., 0]
            convex = np.all(cross > 0, axis=1) | np.all(cross < 0, axis=1)
            pairs = np.stack([ring[:, [0, 1, 2]], ring[:, [0, 2, 3]]], axis=1)  # (Q, 2, 3, 2)
            for k in np.flatnonzero(convex).tolist():
                self._triangles[quads[k]] = pairs[k]
        rest = [i for i in todo if i not in self._triangles]
        for i in rest:
            self._triangles[i] = triangulate([self.parts[i]])

    def whole_model(self, half_sizes: Sequence[tuple[float, float]]) -> Any:
        """An FCL model of every part for bodies of ``half_sizes`` (the triangles' FCL object is
        built once per index and shared by every margin).

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1), shapely.box(5, 5, 6, 7)])
        >>> index.whole_model([(0.5, 0.5)]).n_triangles
        4
        """
        from nhplan.collision.fcl_model import FclObstacleModel

        if self._everything is None:
            tris = self.triangles(np.arange(len(self.parts)))
            self._everything = FclObstacleModel(tris, [])
        return self._everything.with_bodies(half_sizes)

    def field_rows(
        self, origin: tuple[float, float], cell: float, shape: tuple[int, int], reach: float
    ) -> NDArray[np.float32]:
        """Clearance-field rows ``(rows * cols, 2)`` of the block of cells of side ``cell``
        whose lower-left corner is ``origin`` (see :func:`~nhplan.collision.distance_field.
        build_clearance_field`), from the parts within ``reach`` of the block only.

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
        >>> index.field_rows((1.0, 0.0), 0.5, (1, 2), reach=1.0).round(5)
        array([[0.25, 0.25],
               [0.75, 0.75]], dtype=float32)
        """
        rows, cols = int(shape[0]), int(shape[1])
        ox, oy = float(origin[0]), float(origin[1])
        if self.grid is not None:
            occupied, gx, gy, res = self.grid
            xs = ox + (np.arange(cols, dtype=np.float64) + 0.5) * cell
            ys = oy + (np.arange(rows, dtype=np.float64) + 0.5) * cell
            d = grid_distances(occupied, gx, gy, res, xs, ys, reach)
            return rows_from_distances(d.ravel(), d.ravel() == 0.0, reach)
        box = (ox - reach, oy - reach, ox + cols * cell + reach, oy + rows * cell + reach)
        polys = list(self.parts[self.near(box)])
        return field_rows(polys, (ox, oy), cell, (rows, cols), reach)

    def distance(self, polygon: shapely.Polygon) -> float:
        """Exact (shapely) distance from ``polygon`` to the nearest part (``inf`` if none).

        Examples
        --------
        >>> import shapely
        >>> ObstacleIndex([shapely.box(0, 0, 1, 1)]).distance(shapely.box(3, 0, 4, 1))
        2.0
        """
        if len(self.parts) == 0:
            return math.inf
        _, dist = self.tree.query_nearest(polygon, return_distance=True)
        return float(np.min(dist)) if len(dist) else math.inf


class TiledField:
    """A clearance field over a raster, filled lazily by square tiles of cells.

    Parameters
    ----------
    index
        Where the values come from.
    origin, cell, shape, reach
        The raster (as for :func:`~nhplan.collision.distance_field.build_clearance_field`).
    halo
        The farthest a looked-up cell can be from the centre of the body that looks it up (m);
        tiles are at least this wide.

    Examples
    --------
    >>> import numpy as np, shapely
    >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
    >>> tiled = TiledField(index, (-10.0, -10.0), 0.1, (200, 200), reach=1.0, halo=1.0)
    >>> tiled.tiles, int(tiled.computed.sum())
    ((5, 5), 0)
    >>> tiled.ensure(np.array([0.5]), np.array([0.5]))
    >>> upper = tiled.field.lookup(np.array([1.5]), np.array([0.5]))[1]
    >>> int(tiled.computed.sum()), float(upper[0]) < 0.65
    (9, True)
    """

    def __init__(
        self,
        index: ObstacleIndex,
        origin: tuple[float, float],
        cell: float,
        shape: tuple[int, int],
        reach: float,
        halo: float,
    ) -> None:
        rows, cols = int(shape[0]), int(shape[1])
        # zeros: memory pages are only taken by the tiles filled; an unfilled cell would read
        # "touching", which never proves a body free (and :meth:`ensure` fills every cell a
        # lookup reads before it reads it)
        table = np.zeros((rows * cols + 1, 2), dtype=np.float32)
        table[-1] = (-np.inf, np.inf)
        self.field = ClearanceField((float(origin[0]), float(origin[1])), float(cell), rows,
                                    cols, float(reach), table)
        self.index = index
        self.halo = float(halo)
        self.n = max(1, math.ceil(max(halo, MIN_TILE) / cell))  # cells per tile side
        self.side = self.n * cell
        self.tiles = (math.ceil(rows / self.n), math.ceil(cols / self.n))
        self.computed = np.zeros(self.tiles, dtype=bool)
        self.ready = np.zeros(self.tiles[0] * self.tiles[1], dtype=bool)
        self.misses = np.zeros(self.tiles[0] * self.tiles[1], dtype=np.int64)
        self._ready_list: list[bool] = [False] * len(self.ready)
        self.build_time = 0.0
        if len(index) == 0:  # nothing to compute: every cell is at least ``reach`` away
            table[:-1] = (reach, np.inf)
            self.computed[:] = True
            self.ready[:] = True
            self._ready_list = [True] * len(self.ready)

    def tile_of(self, X: float, Y: float) -> int:
        """Flat tile index of the tile holding local point ``(X, Y)`` (clipped to the raster).

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
        >>> t = TiledField(index, (0.0, 0.0), 1.0, (10, 10), 1.0, halo=1.0)
        >>> t.tile_of(5.0, 1.0), t.tile_of(-3.0, 99.0)
        (1, 6)
        """
        f = self.field
        ti = min(max(int((Y - f.origin[1]) / self.side), 0), self.tiles[0] - 1)
        tj = min(max(int((X - f.origin[0]) / self.side), 0), self.tiles[1] - 1)
        return ti * self.tiles[1] + tj

    def is_ready(self, X: float, Y: float) -> bool:
        """Whether the cells around a body centred at ``(X, Y)`` are filled (scalar path).

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
        >>> t = TiledField(index, (0.0, 0.0), 1.0, (10, 10), 1.0, halo=1.0)
        >>> t.is_ready(1.0, 1.0)
        False
        """
        return self._ready_list[self.tile_of(X, Y)]

    def cold(self, X: NDArray[np.float64], Y: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Which bodies centred at ``X, Y`` (any shape) must not use the field: their tile is
        not filled.  Each body centre counts one lookup of its tile, and a tile looked up
        :data:`HOT` times is filled (then its bodies, from this call on, use the field).

        Examples
        --------
        >>> import numpy as np, shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
        >>> t = TiledField(index, (0.0, 0.0), 1.0, (10, 10), 1.0, halo=1.0)
        >>> t.cold(np.array([1.0]), np.array([1.0])).tolist()
        [True]
        >>> [bool(t.cold(np.ones(2), np.ones(2)).any()) for _ in range(HOT // 2)][-2:]
        [True, False]
        >>> t.is_ready(1.0, 1.0)
        True
        """
        if X.size == 0:
            return np.zeros(X.shape, dtype=bool)
        flat = self._tiles_of(X, Y)
        ok = self.ready.take(flat)
        if ok.all():
            return ~ok
        miss, looked = np.unique(flat[~ok], return_counts=True)
        self.misses[miss] += looked
        hot = miss[self.misses.take(miss) >= HOT]
        if hot.size:
            for t in hot.tolist():
                self._make_ready(int(t))
            ok = self.ready.take(flat)
        return ~ok

    def warm_one(self, X: float, Y: float) -> bool:
        """The scalar :meth:`cold`: counts one lookup of an unfilled tile and whether the
        tile is filled now.

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
        >>> t = TiledField(index, (0.0, 0.0), 1.0, (10, 10), 1.0, halo=1.0)
        >>> [t.warm_one(1.0, 1.0) for _ in range(HOT)][-2:]
        [False, True]
        """
        t = self.tile_of(X, Y)
        if self._ready_list[t]:
            return True
        self.misses[t] += 1
        if self.misses[t] >= HOT:
            self._make_ready(t)
        return self._ready_list[t]

    def _tiles_of(self, X: NDArray[np.float64], Y: NDArray[np.float64]) -> NDArray[np.intp]:
        f = self.field
        ti = ((Y - f.origin[1]) * (1.0 / self.side)).astype(np.intp)
        tj = ((X - f.origin[0]) * (1.0 / self.side)).astype(np.intp)
        np.clip(ti, 0, self.tiles[0] - 1, out=ti)
        np.clip(tj, 0, self.tiles[1] - 1, out=tj)
        return ti * self.tiles[1] + tj

    def ensure(self, X: NDArray[np.float64], Y: NDArray[np.float64]) -> None:
        """Fill the tiles that bodies centred at ``X, Y`` (local frame, any shape) can look up.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
        >>> t = TiledField(index, (0.0, 0.0), 1.0, (10, 10), 1.0, halo=1.0)
        >>> t.ensure(np.array([1.0]), np.array([1.0])); t.is_ready(1.0, 1.0)
        True
        """
        if X.size == 0:
            return
        flat = self._tiles_of(X, Y)
        if self.ready.take(flat).all():
            return
        for t in np.unique(flat[~self.ready.take(flat)]).tolist():
            self._make_ready(int(t))

    def ensure_all(self) -> None:
        """Fill every tile (what an eager build did).

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
        >>> t = TiledField(index, (0.0, 0.0), 1.0, (10, 10), 1.0, halo=1.0)
        >>> t.ensure_all(); bool(t.computed.all())
        True
        """
        for t in range(len(self.ready)):
            self._make_ready(t)

    def _make_ready(self, t: int) -> None:
        import time

        t0 = time.perf_counter()
        tr, tc = self.tiles
        ti, tj = divmod(t, tc)
        for i in range(max(ti - 1, 0), min(ti + 2, tr)):
            for j in range(max(tj - 1, 0), min(tj + 2, tc)):
                if not self.computed[i, j]:
                    self._compute(i, j)
        self.ready[t] = True
        self._ready_list[t] = True
        self.build_time += time.perf_counter() - t0

    def _compute(self, i: int, j: int) -> None:
        f = self.field
        r0, c0 = i * self.n, j * self.n
        r1, c1 = min(r0 + self.n, f.rows), min(c0 + self.n, f.cols)
        origin = (f.origin[0] + c0 * f.cell, f.origin[1] + r0 * f.cell)
        block = self.index.field_rows(origin, f.cell, (r1 - r0, c1 - c0), f.reach)
        view = f.table[:-1].reshape(f.rows, f.cols, 2)
        view[r0:r1, c0:c1] = block.reshape(r1 - r0, c1 - c0, 2)
        self.computed[i, j] = True

    def stats(self) -> dict[str, Any]:
        """Tiles filled and seconds spent filling them.

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 1, 1)])
        >>> t = TiledField(index, (0.0, 0.0), 1.0, (10, 10), 1.0, halo=1.0)
        >>> t.stats()["tiles_total"]
        9
        """
        return {
            "tiles_total": int(self.computed.size),
            "tiles_filled": int(self.computed.sum()),
            "fill_time": self.build_time,
        }


class TiledModel:
    """FCL models of the triangles near each tile, built on first use (same answers as one
    model of every triangle: a body centred in a tile lies within ``halo`` of it, and every
    triangle whose envelope comes that near is in the tile's model).

    Distances below ``reach`` are FCL's (every triangle within ``reach`` of the body is in the
    model); larger ones, rare, are shapely's exact distance to the nearest obstacle part.

    Examples
    --------
    >>> import shapely
    >>> index = ObstacleIndex([shapely.box(0, 0, 2, 1)])
    >>> model = TiledModel(index, (-10.0, -10.0), 5.0, (4, 4), [(0.5, 0.25)], reach=1.0)
    >>> model.collides(0, 1.0, 1.2, 0.0), model.collides(0, 1.0, 1.3, 0.0)
    (True, False)
    >>> model.distance(0, 1.0, 2.25, 0.0), model.distance(0, 1.0, 5.25, 0.0), model.n_models
    (1.0, 4.0, 2)

    Once the tile models hold as many obstacle parts as the world has, one model of them all
    replaces them (a query that roams the whole map pays for it at most about twice).
    """

    def __init__(
        self,
        index: ObstacleIndex,
        origin: tuple[float, float],
        side: float,
        tiles: tuple[int, int],
        half_sizes: Sequence[tuple[float, float]],
        reach: float,
    ) -> None:
        self.index = index
        self._origin = (float(origin[0]), float(origin[1]))
        self._side = float(side)
        self._tiles = (int(tiles[0]), int(tiles[1]))
        self._half = [(float(hx), float(hy)) for hx, hy in half_sizes]
        self._halo = max((math.hypot(hx, hy) for hx, hy in self._half), default=0.0)
        self._reach = float(reach)
        self._models: dict[int, Any] = {}
        self._parts_in_models = 0
        self._global: Any = None
        self.build_time = 0.0

    @property
    def n_triangles(self) -> int:
        """Triangles of every obstacle (what one model of them all holds; triangulates them).

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 2, 1)])
        >>> TiledModel(index, (-10.0, -10.0), 5.0, (4, 4), [(0.5, 0.25)], reach=1.0).n_triangles
        2
        """
        return len(self.index.triangles(np.arange(len(self.index))))

    @property
    def n_models(self) -> int:
        """Tile models built so far.

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 2, 1)])
        >>> model = TiledModel(index, (-10.0, -10.0), 5.0, (4, 4), [(0.5, 0.25)], reach=1.0)
        >>> model.n_models, model.collides(0, 1.0, 3.0, 0.0), model.n_models
        (0, False, 1)
        """
        return len(self._models)

    def _model(self, x: float, y: float) -> Any:
        if self._global is not None:
            return self._global
        ti = min(max(int((y - self._origin[1]) / self._side), 0), self._tiles[0] - 1)
        tj = min(max(int((x - self._origin[0]) / self._side), 0), self._tiles[1] - 1)
        key = ti * self._tiles[1] + tj
        model = self._models.get(key)
        if model is None:
            import time

            from nhplan.collision.fcl_model import FclObstacleModel

            t0 = time.perf_counter()
            grow = self._halo + self._reach + 1e-6
            x0 = self._origin[0] + tj * self._side - grow
            y0 = self._origin[1] + ti * self._side - grow
            box = (x0, y0, x0 + self._side + 2 * grow, y0 + self._side + 2 * grow)
            near = self.index.near(box)
            self._parts_in_models += len(near)
            if self._parts_in_models > len(self.index) and len(self._models) > 1:
                self.use_whole()
                self.build_time += time.perf_counter() - t0
                return self._global
            model = FclObstacleModel(self.index.triangles(near), self._half)
            self._models[key] = model
            self.build_time += time.perf_counter() - t0
        return model

    def use_whole(self) -> None:
        """Use one model of every obstacle from now on (for callers that sample the whole
        world, such as OMPL's planners: built before they fork, it is built once).

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 2, 1)])
        >>> model = TiledModel(index, (-10.0, -10.0), 5.0, (4, 4), [(0.5, 0.25)], reach=1.0)
        >>> model.use_whole(); model.n_models, model.collides(0, 1.0, 1.2, 0.0)
        (0, True)
        """
        if self._global is None:
            self._global = self.index.whole_model(self._half)
            self._models.clear()

    def collides(self, body: int, x: float, y: float, yaw: float) -> bool:
        """Whether the body rectangle centred at ``(x, y)`` with heading ``yaw`` meets an
        obstacle (see :meth:`FclObstacleModel.collides`).

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 2, 1)])
        >>> model = TiledModel(index, (-10.0, -10.0), 5.0, (4, 4), [(0.5, 0.25)], reach=1.0)
        >>> model.collides(0, 1.0, 1.2, 0.0), model.collides(0, 1.0, 1.3, 0.0)
        (True, False)
        """
        return bool(self._model(x, y).collides(body, x, y, yaw))

    def distance(self, body: int, x: float, y: float, yaw: float) -> float:
        """Distance (m) from the body rectangle to the nearest obstacle, ``0.0`` when they
        meet, ``inf`` without obstacles.

        Examples
        --------
        >>> import shapely
        >>> index = ObstacleIndex([shapely.box(0, 0, 2, 1)])
        >>> model = TiledModel(index, (-10.0, -10.0), 5.0, (4, 4), [(0.5, 0.25)], reach=1.0)
        >>> model.distance(0, 1.0, 0.5, 0.0), model.distance(0, 1.0, 2.25, 0.0)
        (0.0, 1.0)
        """
        d = float(self._model(x, y).distance(body, x, y, yaw))
        if d < self._reach:
            return d
        if len(self.index) == 0:
            return math.inf
        hx, hy = self._half[body]
        c, s = math.cos(yaw), math.sin(yaw)
        corners = [(x + c * u - s * v, y + s * u + c * v)
                   for u, v in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))]
        return self.index.distance(shapely.Polygon(corners))


def grid_cells(
    world: World, ref: tuple[float, float] = (0.0, 0.0)
) -> tuple[NDArray[np.bool_], float, float, float] | None:
    """``(occupied, x0, y0, resolution)`` of the world's occupancy grid, its corner moved by
    ``-ref``, when the obstacles are exactly the grid's merged cell boxes
    (:attr:`~nhplan.World.obstacles_are_grid`); else ``None``.  Exact distances then come
    from the cells (the field's 1e-6 m widening covers the rounding of moving either).

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan.world import World, Bounds, OccupancyGrid
    >>> from nhplan.world.io.cells import grid_to_boxes
    >>> grid = OccupancyGrid(np.array([[True, False], [False, False]]), 0.5, (1.0, 2.0))
    >>> world = World(Bounds(1, 2, 2, 3), grid_to_boxes(grid), grid=grid)
    >>> grid_cells(world)[1:]
    (1.0, 2.0, 0.5)
    >>> grid_cells(World(Bounds(1, 2, 2, 3), (), grid=grid)) is None
    True
    """
    g = world.grid
    if g is None or not world.obstacles_are_grid:
        return None
    return (np.asarray(g.occupied, dtype=bool), float(g.origin[0] - ref[0]),
            float(g.origin[1] - ref[1]), float(g.resolution))
