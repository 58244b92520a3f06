"""Footprint collision checking: bounds, a conservative clearance prefilter, then FCL.

A state is valid when every body of the vehicle, its rectangle grown by ``margin`` metres on
every side (sharp corners, so it contains the rounded Minkowski inflation), meets no obstacle
(touching counts as meeting) and lies wholly inside ``world.bounds`` (a corner on the boundary
is inside).  A vehicle with a ``configuration_valid(states)`` method (an articulated vehicle:
jackknife limits and self-collision, :mod:`nhplan.vehicles.articulation`) must pass it too; that
is asked first, on the unmargined bodies.  Batches are decided in four stages, none of which
changes an answer:

1. bounds: the rectangle's axis-aligned extent against the bounds, vectorized;
2. the prefilter (:mod:`nhplan.collision.prefilter`): the rectangle is covered by lattices of
   discs (:mod:`nhplan.collision.cover`: a few along the long axis, then - only where the
   next stage is off - finer ones for the bodies still undecided, since that stage decides
   them for less); when every disc is farther than its radius from every obstacle
   the body is free, and when a disc inside the body reaches an obstacle it collides - both
   proven from bounds on exact cell-centre obstacle distances
   (:mod:`nhplan.collision.distance_field`);
3. the separating-axis stage (:mod:`nhplan.collision.separation`, compiled): the body
   rectangles the covers leave open (and those in tiles of the field not filled yet) against
   the very triangles the FCL model is built from, decided only when proven more than
   ``SEPARATION`` (1 mm) apart or into one; its triangle grid is built at the first batch of
   more than a few states, or the first scalar query, and not at all above ``MAX_PARTS``
   obstacle parts or without the prefilter;
4. FCL (:mod:`nhplan.collision.fcl_model`) for the bodies still undecided only.

All geometry is shifted by the centre of the bounds before it reaches the raster or FCL, so a
world far from the origin (UTM-like coordinates) gets the same answers as the same world near it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from dataclasses import field as _field
from typing import TYPE_CHECKING, Any, Protocol, cast, runtime_checkable

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from nhplan.collision.cover import BodyShape, body_shape
from nhplan.collision.distance_field import ClearanceField
from nhplan.collision.prefilter import Prefilter
from nhplan.collision.regions import (
    MIN_FCL_TILE,
    ObstacleIndex,
    TiledField,
    TiledModel,
    grid_cells,
)
from nhplan.collision.screen import RasterScreen
from nhplan.collision.stats import CheckerStats
from nhplan.errors import InputError
from nhplan.geometry import Pose
from nhplan.vehicles import Car, VehicleModel
from nhplan.world import World

if TYPE_CHECKING:
    from nhplan.collision.separation import TriangleGrid

__all__ = ["CollisionChecker"]

#: What the query methods accept: arrays ``(N, n_state)`` or one state, or nhplan Poses.
StatesLike = ArrayLike | Pose | Sequence[Pose]


@runtime_checkable
class ConfigurationLimited(Protocol):
    """A vehicle whose states can be invalid by themselves (jackknife, self-collision)."""

    def configuration_valid(self, states: ArrayLike) -> NDArray[np.bool_]:
        """``bool[N]``: the states the vehicle itself allows."""
        ...


#: Upper limit on raster cells of the prefilter (8 bytes per cell, taken only where tiles are
#: filled): 8 MB per field.
MAX_CELLS = 1_000_000
#: Smallest default cell (m): finer rasters (a thin bull bar, a small robot) cost more to fill
#: than the FCL queries they save, and a fill happens inside a planning call.
MIN_CELL = 0.05
#: Batches up to this size go through the scalar path (measured break-even on 2 cores).
_SCALAR_BATCH = 8
#: FCL distances are exact up to this far from a body (m); beyond it shapely's are used.
_DISTANCE_REACH = 0.5


@dataclass
class _Shared:
    """What checkers of one world share whatever their margin: the obstacles indexed by
    region, the widest clearance field built so far (filled tile by tile), and the
    separating-axis stage's triangle grids by cell side (m), each with its scratch array."""

    index: ObstacleIndex
    field: TiledField | None
    grids: dict[float, tuple[TriangleGrid, NDArray[np.int64]]] = _field(default_factory=dict)


class _Separation:
    """A checker's separating-axis stage: its triangle grid, scratch, body half sizes and the
    compiled functions (imported with numba only when the stage is first needed)."""

    def __init__(self, grid: TriangleGrid, seen: NDArray[np.int64],
                 half: NDArray[np.float64]) -> None:
        from nhplan.collision.separation import SEPARATION, rectangle_verdict, separate_bodies

        self.grid = grid
        self.seen = seen
        self.half = half
        self.half_list: list[tuple[float, float]] = [(float(a), float(b)) for a, b in half]
        self.eps = SEPARATION
        self.batch = separate_bodies
        self.one = rectangle_verdict


class CollisionChecker:
    """Checks vehicle states against a world's obstacles and bounds.

    Parameters
    ----------
    world
        The world; its obstacles must be polygons (occupancy worlds give merged cell boxes).
    vehicle
        Any :class:`~nhplan.vehicles.VehicleModel`; defaults to ``world.vehicle``.
    margin
        Metres added on every side of every body rectangle (>= 0).  Planners that check
        motions at discrete points use it to make the continuous motion safe.
    cell_size
        Prefilter raster cell (m); by default 1/24 of the narrowest inflated body, at least
        :data:`MIN_CELL`, never so small that the raster exceeds :data:`MAX_CELLS`.  Occupancy
        worlds use the grid resolution divided by an integer, aligned with the grid.
    n_discs
        Discs of the first (coarsest) cover of each body (default
        ``ceil(1.5 * length / width)``).
    prefilter
        ``False`` sends every in-bounds state to FCL (for measurements and tests).
    separation
        Run the exact separating-axis stage (:mod:`nhplan.collision.separation`) on the bodies
        the prefilter leaves open before FCL; ``False`` sends them all to FCL (for
        measurements and tests).  Off without the prefilter.
    shared
        Obstacle parts of another checker of the same world (see :meth:`with_margin`).

    Notes
    -----
    Not thread-safe (FCL objects are moved per query); pickling rebuilds the checker.
    Throughput: about 2.5-3.4 M states/s in batches of 10^5 on the 100-obstacle benchmark
    world, ~0.3 M/s in batches of 100 (numpy call overhead), ~60-75 k/s through
    :meth:`is_state_valid`; on Hybrid A*'s own batches near obstacles (median 85-400 states)
    0.8-1.0 M/s, 1.9-2.9 times the rate without the separating-axis stage, and 61-129 k/s
    one by one, 2.9-6 times (see ``benchmarks/collision.py``).

    Examples
    --------
    >>> from nhplan import World, Bounds, vehicle
    >>> import shapely
    >>> w = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> cc = CollisionChecker(w, vehicle("car"))
    >>> cc.is_valid([[2.0, 5.0, 0.0], [8.0, 2.0, 0.0], [-1.0, 5.0, 0.0]]).tolist()
    [True, False, False]
    """

    def __init__(
        self,
        world: World,
        vehicle: VehicleModel | None = None,
        *,
        margin: float = 0.0,
        cell_size: float | None = None,
        n_discs: int | None = None,
        prefilter: bool = True,
        separation: bool = True,
        shared: _Shared | None = None,
    ) -> None:
        from nhplan.collision.fcl_model import polygon_parts

        if vehicle is None:
            if world.vehicle is None:
                raise InputError("no vehicle given and the world names none", field="vehicle")
            vehicle = cast(VehicleModel, world.vehicle)
        try:
            margin = float(margin)
        except (TypeError, ValueError):
            raise InputError(f"must be a number, got {margin!r}", field="margin") from None
        if not (math.isfinite(margin) and margin >= 0.0):
            raise InputError(f"must be finite and >= 0, got {margin}", field="margin")
        if n_discs is not None and (int(n_discs) != n_discs or n_discs < 1):
            raise InputError(f"must be a positive integer, got {n_discs!r}", field="n_discs")
        self.world = world
        self.vehicle: VehicleModel = vehicle
        # a Car's only body sits at the state itself (the scalar path skips body_poses)
        self._plain_car = type(vehicle) is Car
        self._configuration = (
            vehicle.configuration_valid if isinstance(vehicle, ConfigurationLimited) else None
        )
        # the articulated vehicle's plain-Python per-state paths, if it has them
        self._configuration_one = (
            getattr(vehicle, "configuration_valid_one", None) if self._configuration else None
        )
        if self._configuration is not None and self._configuration_one is None:
            conf = self._configuration
            self._configuration_one = lambda state: bool(conf(self._states(state))[0])
        self._poses_one = getattr(vehicle, "poses_one", None)
        self.margin = margin
        self.stats = CheckerStats()
        self._n_state = len(vehicle.state_names)
        self._n_discs = n_discs
        self._use_prefilter = bool(prefilter)
        self._use_separation = bool(separation)
        # the separating-axis stage, built at its first use (None once known to be off)
        self._sat: _Separation | None = None
        self._sat_known = not (self._use_prefilter and self._use_separation)
        b = world.bounds
        self._ref = (0.5 * (b.xmin + b.xmax), 0.5 * (b.ymin + b.ymax))
        rx, ry = self._ref
        self._lbounds = (b.xmin - rx, b.ymin - ry, b.xmax - rx, b.ymax - ry)

        self.cell_size = self._choose_cell(cell_size)
        self._bodies: tuple[BodyShape, ...] = tuple(
            body_shape(b.rectangle, margin, self.cell_size, n_discs) for b in vehicle.bodies
        )
        if shared is None:
            local = polygon_parts(
                shapely.transform(np.array(world.obstacles, dtype=object), lambda c: c - (rx, ry))
            )
            shared = _Shared(ObstacleIndex(local, grid_cells(world, self._ref)), None)
        self._shared = shared
        origin, h, shape = self._raster_frame()
        # the farthest a looked-up cell is from its body's centre: a disc centre lies in the
        # inflated rectangle, and the tight test reads the cells around it
        halo = max(math.hypot(g.hx, g.hy) for g in self._bodies) + 2.0 * h
        self._tiled: TiledField | None = None
        self.prefilter: Prefilter | None = None
        if self._use_prefilter:
            reach = max(g.covers[0].radius for g in self._bodies) + self.cell_size
            tiled = shared.field
            if (tiled is None or tiled.field.reach < reach or tiled.field.cell != h
                    or tiled.side < halo):
                tiled = TiledField(shared.index, origin, h, shape, reach=reach, halo=halo)
                shared.field = tiled
            self._tiled = tiled
            self.prefilter = Prefilter(tiled.field, self._bodies)
        side = max(halo, MIN_FCL_TILE, 4.0 * self._tiled.side if self._tiled is not None else 0.0)
        tiles = (math.ceil(shape[0] * h / side), math.ceil(shape[1] * h / side))
        self.model = TiledModel(shared.index, origin, side, tiles,
                                [(g.hx, g.hy) for g in self._bodies], _DISTANCE_REACH)

    def with_margin(self, margin: float) -> CollisionChecker:
        """The same checker with another footprint margin, sharing the obstacle model.

        The triangulated obstacles are reused, and so is the prefilter's clearance field when it
        reaches far enough (a field built for a larger margin serves every smaller one), so a
        planner that needs checkers at several margins builds the expensive parts once.

        Examples
        --------
        >>> import shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> w = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> wide = CollisionChecker(w, vehicle("car"), margin=0.3)
        >>> tight = wide.with_margin(0.0)
        >>> tight.field is wide.field, tight.is_valid([[5.2, 2.0, 0.0]]).tolist()
        (True, [True])
        >>> wide.is_valid([[5.2, 2.0, 0.0]]).tolist()
        [False]
        """
        return CollisionChecker(
            self.world, self.vehicle, margin=margin, cell_size=self.cell_size,
            n_discs=self._n_discs, prefilter=self._use_prefilter,
            separation=self._use_separation, shared=self._shared,
        )

    def prepare(self) -> CollisionChecker:
        """Fill the whole clearance field now (it is otherwise filled tile by tile, where
        queries keep coming back; see :mod:`nhplan.collision.regions`), for callers that will
        check states all over the world.  Returns the checker.

        Examples
        --------
        >>> import shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> w = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> cc = CollisionChecker(w, vehicle("car")).prepare()
        >>> cc.is_valid([[2.0, 5.0, 0.0], [8.0, 2.0, 0.0]]).tolist(), cc.stats.fcl_states
        ([True, False], 0)
        """
        if self._tiled is not None:
            self._tiled.ensure_all()
        return self

    @property
    def field(self) -> ClearanceField | None:
        """The prefilter's clearance field (``None`` with ``prefilter=False``).

        Examples
        --------
        >>> import shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> cc = CollisionChecker(world, vehicle("car"))
        >>> cc.field.cell == cc.cell_size
        True
        >>> CollisionChecker(world, vehicle("car"), prefilter=False).field is None
        True
        """
        return None if self.prefilter is None else self.prefilter.field

    def raster_screen(self) -> RasterScreen | None:
        """The bounds, inflated bodies and clearance field this checker decides most states
        with, for compiled fast paths (``None`` with ``prefilter=False``).

        A read-only view; see :mod:`nhplan.collision.screen` for the rules a user of it keeps
        so that its answers stay this checker's.

        Examples
        --------
        >>> import shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> CollisionChecker(world, vehicle("car")).raster_screen().field.cell > 0
        True
        """
        if self.prefilter is None:
            return None
        # a compiled path reads the table directly: every tile must hold its values (an
        # unfilled cell reads "touching", which a direct reader would take as a collision)
        self.prepare()
        return RasterScreen(self.prefilter.field, self._bodies, self._ref, self._lbounds,
                            self.vehicle, self.model, self.stats)

    # --- construction helpers ------------------------------------------------------------
    def _separation(self) -> _Separation | None:
        """The separating-axis stage, built on first use; ``None`` when it is off (no
        prefilter, ``separation=False``, no bodies, more than ``MAX_PARTS`` obstacle parts)."""
        if self._sat_known:
            return self._sat
        from nhplan.collision.separation import MAX_PARTS, triangle_grid

        self._sat_known = True
        index = self._shared.index
        if not self._bodies or len(index) > MAX_PARTS:
            return None
        half = np.array([[g.hx, g.hy] for g in self._bodies], dtype=float)
        # cells about the largest body's half length plus half width across (as the screen)
        side = float(np.max(half.sum(axis=1)))
        # a grid of cells within a factor 2 of that serves as well (another margin's)
        got = next((v for k, v in self._shared.grids.items() if 0.5 * side <= k <= 2 * side),
                   None)
        if got is None:
            grid = triangle_grid(index.triangles(np.arange(len(index))), self._lbounds, side)
            got = (grid, np.zeros(grid.size + 1, dtype=np.int64))
            self._shared.grids[side] = got
        self._sat = _Separation(got[0], got[1], half)
        return self._sat

    def _choose_cell(self, cell_size: float | None) -> float:
        x0, y0, x1, y1 = self._lbounds
        floor_h = math.sqrt((x1 - x0) * (y1 - y0) / MAX_CELLS)
        if cell_size is not None:
            h = float(cell_size)
            if not (math.isfinite(h) and h > 0):
                raise InputError(f"must be > 0, got {cell_size!r}", field="cell_size")
        else:
            narrow = min(
                min(b.rectangle.length, b.rectangle.width) for b in self.vehicle.bodies
            )
            h = max((narrow + 2.0 * self.margin) / 24.0, MIN_CELL)
        limited = floor_h > h
        h = max(h, floor_h)
        grid = self.world.grid
        if grid is not None:  # a whole fraction of the grid cell: finer, unless that is too many
            k = grid.resolution / h
            h = grid.resolution / max(1, math.floor(k + 1e-9) if limited else math.ceil(k - 1e-9))
        return h

    def _raster_frame(self) -> tuple[tuple[float, float], float, tuple[int, int]]:
        h = self.cell_size
        x0, y0, x1, y1 = self._lbounds
        pad = 2
        if self.world.grid is not None:  # align cell lines with the grid's
            gx = self.world.grid.origin[0] - self._ref[0]
            gy = self.world.grid.origin[1] - self._ref[1]
            ox = gx + (math.floor((x0 - gx) / h) - pad) * h
            oy = gy + (math.floor((y0 - gy) / h) - pad) * h
        else:
            ox, oy = x0 - pad * h, y0 - pad * h
        cols = math.ceil((x1 - ox) / h) + pad
        rows = math.ceil((y1 - oy) / h) + pad
        return (ox, oy), h, (rows, cols)

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            _rebuild,
            (self.world, self.vehicle, self.margin, self.cell_size, self._n_discs,
             self._use_prefilter, self._use_separation),
        )

    # --- inputs --------------------------------------------------------------------------
    def _states(self, states: StatesLike) -> NDArray[np.float64]:
        if isinstance(states, Pose):
            states = states.as_array()
        elif isinstance(states, (list, tuple)) and any(isinstance(p, Pose) for p in states):
            states = [p.as_array() if isinstance(p, Pose) else p for p in states]
        try:
            arr = np.asarray(states, dtype=float)
        except (TypeError, ValueError):
            raise InputError("states must be numbers", field="states") from None
        if arr.ndim == 1:
            arr = arr.reshape(1, -1)
        if arr.ndim != 2 or arr.shape[1] != self._n_state:
            raise InputError(
                f"expected shape (N, {self._n_state}) for state names "
                f"{self.vehicle.state_names}, got {arr.shape}",
                field="states",
            )
        if not np.all(np.isfinite(arr)):
            raise InputError("contains NaN or infinite values", field="states")
        return arr

    def _placed(self, states: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Local rectangle centres ``X, Y``, headings and their cosines and sines, each
        ``(N, n_bodies)``."""
        poses = np.asarray(self.vehicle.body_poses(states), dtype=float)
        poses = poses.reshape(len(states), len(self._bodies), 3)
        yaw = poses[..., 2]
        c, s = np.cos(yaw), np.sin(yaw)
        cx = np.array([g.cx for g in self._bodies])
        cy = np.array([g.cy for g in self._bodies])
        x = poses[..., 0] - self._ref[0] + c * cx - s * cy
        y = poses[..., 1] - self._ref[1] + s * cx + c * cy
        return x, y, yaw, c, s

    # --- queries -------------------------------------------------------------------------
    def is_valid(self, states: StatesLike) -> NDArray[np.bool_]:
        """Validity of each state.

        Parameters
        ----------
        states
            ``(N, len(vehicle.state_names))`` or a single state.

        Returns
        -------
        ndarray
            ``bool[N]``.

        Raises
        ------
        InputError
            Wrong shape or non-finite values.

        Examples
        --------
        >>> import shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> cc = CollisionChecker(world, vehicle("car"))

        Free; through the obstacle; sticking out of the left edge of the bounds:

        >>> cc.is_valid([[2.0, 5.0, 0.0], [8.0, 2.0, 0.0], [0.5, 5.0, 0.0]])
        array([ True, False, False])
        """
        arr = self._states(states)
        n = len(arr)
        if n <= _SCALAR_BATCH:  # numpy's per-call overhead exceeds the scalar path's cost
            return np.array([self.is_state_valid(row) for row in arr], dtype=bool)
        x, y, yaw, c, s = self._placed(arr)
        outside = self._outside(x, y, c, s)
        st = self.stats
        if self._configuration is not None:
            bad = ~np.asarray(self._configuration(arr), dtype=bool) & ~outside
            st.configuration_rejected += int(np.count_nonzero(bad))
        else:
            bad = np.zeros(n, dtype=bool)
        st.bounds_rejected += int(np.count_nonzero(outside))
        outside |= bad  # neither is checked further
        hit = np.zeros(n, dtype=bool)
        doubt = np.ones((n, len(self._bodies)), dtype=bool)
        pre = self.prefilter
        usable = ~outside
        if self._tiled is not None:  # bodies in unfilled tiles go to FCL (see regions.HOT)
            usable[usable] = ~self._tiled.cold(x[usable], y[usable]).any(axis=1)
        if pre is not None:
            # with the compiled stage, the finer covers cost more than the bodies they decide
            # (measured on Hybrid A*'s batches, benchmarks/collision.py): the first cover only
            covers = 1 if self._separation() is not None else None
            for k, g in enumerate(self._bodies):
                sel = np.flatnonzero(usable & ~hit)
                for level, cov in enumerate(g.covers[:covers]):
                    if sel.size == 0:
                        break
                    body_free, body_hit = pre.decide(
                        cov, x[sel, k], y[sel, k], c[sel, k], s[sel, k],
                        tight=level == len(g.covers) - 1,
                    )
                    hit[sel[body_hit]] = True
                    doubt[sel[body_free], k] = False
                    sel = sel[~body_free & ~body_hit]
        free = ~np.any(doubt, axis=1)
        hit &= ~outside
        free &= ~outside
        valid = free.copy()
        need = np.flatnonzero(~outside & ~hit & ~free)
        st.states_checked += n
        st.prefilter_collision += int(np.count_nonzero(hit))
        st.prefilter_free += int(np.count_nonzero(free))
        if need.size:
            dbt = doubt[need]
            sat = self._separation()
            if sat is not None:
                verdict = np.empty(need.size, dtype=np.int8)
                tg = sat.grid
                sat.batch(x[need], y[need], c[need], s[need], sat.half, dbt, tg.tri, tg.geo,
                          tg.start, tg.ids, sat.seen, sat.eps, verdict)
                proven = verdict > 0
                st.separation_free += int(np.count_nonzero(proven))
                st.separation_hit += int(np.count_nonzero(verdict < 0))
                valid[need[proven]] = True
                left = verdict == 0
                need, dbt = need[left], dbt[left]
        if need.size:
            st.fcl_states += int(need.size)
            valid[need] = self._fcl_valid(x[need], y[need], yaw[need], dbt)
        return valid

    def _outside(
        self,
        x: NDArray[np.float64],
        y: NDArray[np.float64],
        c: NDArray[np.float64],
        s: NDArray[np.float64],
    ) -> NDArray[np.bool_]:
        """States ``(N,)`` with some body rectangle not wholly inside the bounds."""
        bx0, by0, bx1, by1 = self._lbounds
        out = np.zeros(x.shape[0], dtype=bool)
        for k, g in enumerate(self._bodies):
            ac, as_ = np.abs(c[:, k]), np.abs(s[:, k])
            ex = ac * g.hx + as_ * g.hy
            ey = as_ * g.hx + ac * g.hy
            X, Y = x[:, k], y[:, k]
            out |= (X - ex < bx0) | (X + ex > bx1) | (Y - ey < by0) | (Y + ey > by1)
        return out

    def _fcl_valid(
        self,
        x: NDArray[np.float64],
        y: NDArray[np.float64],
        yaw: NDArray[np.float64],
        doubt: NDArray[np.bool_],
    ) -> NDArray[np.bool_]:
        """FCL decision for in-bounds states, querying only their ``doubt`` bodies."""
        model = self.model
        xs, ys, yaws, dbt = x.tolist(), y.tolist(), yaw.tolist(), doubt.tolist()
        res = np.ones(len(xs), dtype=bool)
        queries = 0
        for i in range(len(xs)):
            xi, yi, ai, di = xs[i], ys[i], yaws[i], dbt[i]
            for k in range(len(di)):
                if di[k]:
                    queries += 1
                    if model.collides(k, xi[k], yi[k], ai[k]):
                        res[i] = False
                        break
        self.stats.fcl_queries += queries
        return res

    def is_state_valid(self, state: StatesLike) -> bool:
        """Validity of one state, as a plain ``bool`` (a fast path for per-state callbacks).

        Same answer as ``is_valid(state)[0]``.  The first cover of the prefilter runs in plain
        Python (a few microseconds); the few bodies it leaves open go to the compiled
        separating-axis stage (about 1 us), or where that is off to the finer covers in numpy,
        and what is still open to FCL.

        Examples
        --------
        >>> import shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> cc = CollisionChecker(world, vehicle("car"))
        >>> cc.is_state_valid((2.0, 5.0, 0.0)), cc.is_state_valid((8.0, 2.0, 0.0))
        (True, False)
        """
        poses_l = self._scalar_poses(state)
        bx0, by0, bx1, by1 = self._lbounds
        rx, ry = self._ref
        st = self.stats
        st.states_checked += 1
        placed = []
        doubtful = []
        for g, (px, py, yaw) in zip(self._bodies, poses_l, strict=True):
            c, s = math.cos(yaw), math.sin(yaw)
            X = px - rx + c * g.cx - s * g.cy
            Y = py - ry + s * g.cx + c * g.cy
            ac, as_ = abs(c), abs(s)
            ex = ac * g.hx + as_ * g.hy
            ey = as_ * g.hx + ac * g.hy
            if X - ex < bx0 or X + ex > bx1 or Y - ey < by0 or Y + ey > by1:
                st.bounds_rejected += 1
                return False
            placed.append((X, Y, yaw, c, s))
        if self._configuration_one is not None and not self._configuration_one(state):
            st.configuration_rejected += 1
            return False
        pre = self.prefilter
        if pre is None:
            doubtful = list(range(len(self._bodies)))
        else:
            tiled = self._tiled
            exact = self._separation() is not None
            for k, (g, (X, Y, _yaw, c, s)) in enumerate(zip(self._bodies, placed, strict=True)):
                if tiled is not None and not tiled.is_ready(X, Y) and not tiled.warm_one(X, Y):
                    doubtful.append(k)  # its tile is not filled: FCL decides
                    continue
                verdict = pre.first_cover_one(k, X, Y, c, s)
                if verdict < 0:
                    st.prefilter_collision += 1
                    return False
                if verdict > 0:
                    continue
                if exact:  # the compiled stage (~1 us) before the finer covers (~50 us here)
                    doubtful.append(k)
                    continue
                body_free = False
                for level, cov in enumerate(g.covers[1:], start=1):
                    surely_free, surely_hit = pre.decide(
                        cov, np.array([X]), np.array([Y]), np.array([c]), np.array([s]),
                        tight=level == len(g.covers) - 1,
                    )
                    if surely_hit[0]:
                        st.prefilter_collision += 1
                        return False
                    if surely_free[0]:
                        body_free = True
                        break
                if not body_free:
                    doubtful.append(k)
            if not doubtful:
                st.prefilter_free += 1
                return True
        sat = self._separation()
        if sat is not None:
            tg = sat.grid
            left = []
            for k in doubtful:
                X, Y, _yaw, c, s = placed[k]
                hx, hy = sat.half_list[k]
                verdict = sat.one(X, Y, c, s, hx, hy, tg.tri, tg.geo, tg.start, tg.ids,
                                  sat.seen, sat.eps)
                if verdict < 0:
                    st.separation_hit += 1
                    return False
                if verdict == 0:
                    left.append(k)
            if not left:
                st.separation_free += 1
                return True
            doubtful = left
        st.fcl_states += 1
        for k in doubtful:
            X, Y, yaw, _c, _s = placed[k]
            st.fcl_queries += 1
            if self.model.collides(k, X, Y, yaw):
                return False
        return True

    def _scalar_poses(self, state: StatesLike) -> list[list[float]]:
        """Body poses of one state as Python lists (a plain car skips numpy)."""
        if self._plain_car:
            try:
                x, y, yaw = (float(v) for v in state)  # type: ignore[union-attr, arg-type]
            except (TypeError, ValueError):
                pass
            else:
                if math.isfinite(x) and math.isfinite(y) and math.isfinite(yaw):
                    return [[x, y, yaw]]
        if self._poses_one is not None:
            arr = self._states(state)[0]  # shape and finiteness checks
            fast: list[list[float]] = self._poses_one(arr.tolist())
            return fast
        poses = np.asarray(self.vehicle.body_poses(self._states(state)), dtype=float)
        out: list[list[float]] = poses.reshape(len(self._bodies), 3).tolist()
        return out

    def clearance(self, states: StatesLike) -> NDArray[np.float64]:
        """Distance (m) from the inflated footprint(s) to the nearest obstacle or bounds edge.

        Positive for valid states.  A state whose body leaves the bounds gets minus the largest
        distance a corner sticks out; a state whose body meets an obstacle (inside the bounds)
        gets ``0.0``, since FCL gives no penetration depth for triangle meshes.  Obstacle
        distances are FCL's exact triangle-to-triangle distances.

        Returns
        -------
        ndarray
            ``float[N]``; ``inf`` in a world without obstacles is replaced by the distance to
            the bounds, so the result is always finite.

        Examples
        --------
        >>> import shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> cc = CollisionChecker(world, vehicle("car"))

        The car (rear bumper 0.85 m behind the rear axle) at x = 2, 5, 8 and 0.5:

        >>> cc.clearance([[2.0, 5.0, 0.0], [5.0, 2.0, 0.0], [8.0, 2.0, 0.0], [0.5, 5.0, 0.0]])
        array([ 1.15,  0.35,  0.  , -0.35])
        """
        arr = self._states(states)
        n = len(arr)
        x, y, yaw, c, s = self._placed(arr)
        bx0, by0, bx1, by1 = self._lbounds
        result = np.full(n, np.inf)
        hit = np.zeros((n, len(self._bodies)), dtype=bool)
        warm: NDArray[np.bool_] = np.ones(n, dtype=bool)
        if self._tiled is not None:
            warm = ~np.any(self._tiled.cold(x, y), axis=1)
        for k, g in enumerate(self._bodies):
            ac, as_ = np.abs(c[:, k]), np.abs(s[:, k])
            ex = ac * g.hx + as_ * g.hy
            ey = as_ * g.hx + ac * g.hy
            X, Y = x[:, k], y[:, k]
            edge = np.minimum.reduce([X - ex - bx0, bx1 - X - ex, Y - ey - by0, by1 - Y - ey])
            result = np.minimum(result, edge)
            if self.prefilter is not None:
                hit[:, k] = self.prefilter.decide(g.covers[-1], X, Y, c[:, k], s[:, k])[1] & warm
        self.stats.clearance_queries += n
        xs, ys, yaws = x.tolist(), y.tolist(), yaw.tolist()
        res = result.tolist()
        hits = hit.tolist()
        for i in range(n):
            if res[i] <= 0.0:
                continue  # outside the bounds: already the (negative) bounds figure
            best = res[i]
            for k in range(len(self._bodies)):
                d = 0.0 if hits[i][k] else self.model.distance(k, xs[i][k], ys[i][k], yaws[i][k])
                best = min(best, d)
                if best <= 0.0:
                    break
            res[i] = best
        return np.asarray(res, dtype=float)

    def footprints(self, states: StatesLike, *, inflated: bool = True) -> NDArray[np.object_]:
        """Shapely polygons ``(N, n_bodies)`` of the body rectangles in world coordinates.

        ``inflated=True`` (default) gives the rectangles grown by ``margin``, as checked.

        Examples
        --------
        >>> import shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> cc = CollisionChecker(world, vehicle("car"), margin=0.1)
        >>> cc.footprints([[2.0, 5.0, 0.0]])[0, 0].bounds
        (1.05, 4.0, 5.75, 6.0)
        >>> cc.footprints([[2.0, 5.0, 0.0]], inflated=False)[0, 0].bounds
        (1.15, 4.1, 5.65, 5.9)
        """
        arr = self._states(states)
        poses = np.asarray(self.vehicle.body_poses(arr), dtype=float)
        poses = poses.reshape(len(arr), len(self._bodies), 3)
        grow = self.margin if inflated else 0.0
        out = np.empty((len(arr), len(self._bodies)), dtype=object)
        for k, body in enumerate(self.vehicle.bodies):
            r = body.rectangle
            local = np.array(
                [
                    [r.xmin - grow, r.ymin - grow],
                    [r.xmax + grow, r.ymin - grow],
                    [r.xmax + grow, r.ymax + grow],
                    [r.xmin - grow, r.ymax + grow],
                ]
            )
            p = poses[:, k, :]
            cs, sn = np.cos(p[:, 2])[:, None], np.sin(p[:, 2])[:, None]
            wx = p[:, 0:1] + cs * local[None, :, 0] - sn * local[None, :, 1]
            wy = p[:, 1:2] + sn * local[None, :, 0] + cs * local[None, :, 1]
            out[:, k] = shapely.polygons(np.stack([wx, wy], axis=-1))
        return out


def _rebuild(
    world: World,
    vehicle: VehicleModel,
    margin: float,
    cell_size: float,
    n_discs: int | None,
    prefilter: bool,
    separation: bool = True,
) -> CollisionChecker:
    return CollisionChecker(
        world, vehicle, margin=margin, cell_size=cell_size, n_discs=n_discs, prefilter=prefilter,
        separation=separation,
    )

