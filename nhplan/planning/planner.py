"""The reusable :class:`Planner` that vehicle software keeps, and on which :func:`plan` builds.

A planner holds one world and one vehicle.  It moves the world once to a local frame whose
origin is the lower-left corner of the bounds (so UTM-sized coordinates plan like ones near the
origin),
and keeps the collision checkers it built, one per footprint margin, so that many queries pay
for the collision model once.  Each :meth:`Planner.plan` call resolves the planner and its
settings (refusing what the planner does not honour), checks the start and goal, lets the
backend plan (in a forked child for OMPL, see :mod:`nhplan.planning.isolation`), moves the path
back, and has :func:`nhplan.verify` judge it.  The caller owns the object: there is no
module-level cache.  A planner is not thread-safe (its checkers are not); use one per thread.
"""

from __future__ import annotations

import sys
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Hashable
from dataclasses import replace
from typing import TYPE_CHECKING, Any, TypeVar, cast

import numpy as np

from nhplan.errors import InputError
from nhplan.planning.backend import Backend, Outcome
from nhplan.planning.isolation import run_isolated
from nhplan.planning.problem import (
    GoalRegion,
    PlannerConfig,
    PoseLike,
    Problem,
    as_vehicle,
    goal_state,
    kinodynamic_goal,
    reserved_vehicle,
    start_state,
)
from nhplan.planning.registry import PlannerSpec, check_config, resolve
from nhplan.planning.result import Result, Status
from nhplan.trajectory import Trajectory
from nhplan.vehicles import VehicleModel
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover - FCL is imported only when a checker is built
    from nhplan.collision import CollisionChecker

__all__ = ["Planner", "vehicle_kind"]

T = TypeVar("T")

#: Smallest check step (m) the start/goal clearance logic shrinks to.
_MIN_RESOLUTION = 1e-3
#: Seconds of ``time_limit`` always kept for what follows the backend (moving the path back,
#: building the result, a child's exit), plus :data:`AFTER_FACTOR` times the longest recent
#: post-backend time of this planner (verification; before the first, :data:`FIRST_AFTER`,
#: or :data:`FIRST_AFTER_TRAILERS` for a car with trailers, whose bodies the verifier places
#: and checks densely: 0.09-0.14 s on the shipped trailer maps, against 0.01-0.02 s for a car).
RESERVE = 0.03
AFTER_FACTOR = 1.5
FIRST_AFTER = 0.02
FIRST_AFTER_TRAILERS = 0.08
#: Per call, the kept post-backend time shrinks by this factor (a long path's verification
#: does not reserve for ever).
DECAY = 0.8
#: Least share of ``time_limit`` the backend gets after the set-up of the call.
MIN_SHARE = 0.25
#: Collision checkers a planner keeps (one per footprint margin; least recently used go).
MAX_CHECKERS = 6
#: Query-independent set-up values a planner keeps (:meth:`Planner.memo`; least recently
#: used go): Hybrid A*'s clearance rasters of large maps are one per query window.
MAX_MEMO = 8


def vehicle_kind(vehicle: VehicleModel) -> str:
    """``"car"`` (one body), ``"rigid"`` (several rigid bodies) or ``"articulated"``.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> vehicle_kind(vehicle("car"))
    'car'
    """
    if tuple(vehicle.state_names) != ("x", "y", "yaw"):
        return "articulated"
    return "car" if len(vehicle.bodies) == 1 else "rigid"


class Planner:
    """Plans many queries in one world for one vehicle, reusing its collision model.

    Parameters
    ----------
    world
        Bounds and obstacles; its start, goal and vehicle are the defaults.
    vehicle
        A vehicle model or a preset name (default: the world's).
    config
        A :class:`PlannerConfig`; ``settings`` override its fields by name.

    Examples
    --------
    >>> import nhplan
    >>> world = nhplan.load_world("maps/open_field.yaml")
    >>> planner = nhplan.Planner(world, planner="rrtconnect", seed=1, time_limit=5)
    >>> result = planner.plan()
    >>> result.status.value, result.feasible
    ('exact', True)
    >>> planner.plan(goal=(10.0, 10.0, 0.0), seed=2).solved
    True
    """

    def __init__(
        self,
        world: World,
        vehicle: VehicleModel | str | None = None,
        config: PlannerConfig | None = None,
        **settings: Any,
    ) -> None:
        if not isinstance(world, World):
            raise InputError(f"expected a World, got {type(world).__name__}", field="world")
        self.world = world
        self.vehicle = as_vehicle(vehicle, world)
        self.config = (config or PlannerConfig()).with_changes(**settings)
        resolve(self.config.planner, self.config.metric)  # refuse a bad name now
        # The local frame's origin is the lower-left corner of the bounds: map coordinates that
        # lie on a lattice relative to that corner stay exactly on it (grids line up the same
        # way for a world and the same world moved far away).
        cx, cy = world.bounds.xmin, world.bounds.ymin
        self._offset = (float(cx), float(cy))
        self._local = world.translated(-cx, -cy)
        self._checkers: OrderedDict[float, CollisionChecker] = OrderedDict()
        self._memo: OrderedDict[Hashable, object] = OrderedDict()
        articulated = vehicle_kind(self.vehicle) == "articulated"
        self._after = FIRST_AFTER_TRAILERS if articulated else FIRST_AFTER

    # --- CheckerSource ---------------------------------------------------------------------
    def checker(self, margin: float) -> CollisionChecker:
        """The collision checker of the local world with the footprint inflated by ``margin``.

        Built on first use and kept by this planner (the :data:`MAX_CHECKERS` most recently
        used margins; they share one obstacle index and clearance field: when a wider margin
        needs a field that reaches farther, the narrower checkers are rebuilt on it, so the
        planner keeps one field, not one per widening).

        Examples
        --------
        >>> import nhplan
        >>> planner = nhplan.Planner(nhplan.load_world("maps/open_field.yaml"))
        >>> planner.checker(0.1) is planner.checker(0.1), planner.checker(0.1).margin
        (True, 0.1)
        """
        key = round(float(margin), 12)
        hit = self._checkers.get(key)
        if hit is None:
            if self._checkers:  # share the obstacle model; the widest field serves all below
                widest = self._checkers[max(self._checkers)]
                hit = widest.with_margin(key)
                if hit.field is not widest.field:  # a wider margin needed a new field:
                    for k in self._checkers:  # move the narrower ones to it (one field kept)
                        self._checkers[k] = hit.with_margin(k)
            else:
                hit = self._new_checker(key)
            self._checkers[key] = hit
            while len(self._checkers) > MAX_CHECKERS:
                self._checkers.popitem(last=False)
        else:
            self._checkers.move_to_end(key)
        return hit

    def _new_checker(self, margin: float, *, separation: bool = True) -> CollisionChecker:
        """The first checker of this planner (the others share its obstacle model and its
        options); a subclass may turn the separating-axis stage off (the baseline of
        ``benchmarks/collision.py``)."""
        from nhplan.collision import CollisionChecker

        return CollisionChecker(self._local, self.vehicle, margin=margin, separation=separation)

    def memo(self, key: Hashable, build: Callable[[], T]) -> T:
        """``build()`` once per ``key``, then the value kept by this planner (set-up that does
        not depend on the query, such as Hybrid A*'s clearance raster); the :data:`MAX_MEMO`
        most recently used keys are kept.

        Examples
        --------
        >>> import nhplan
        >>> planner = nhplan.Planner(nhplan.load_world("maps/open_field.yaml"))
        >>> planner.memo("answer", lambda: 42), planner.memo("answer", lambda: 0)
        (42, 42)
        """
        if key in self._memo:
            self._memo.move_to_end(key)
        else:
            self._memo[key] = build()
            while len(self._memo) > MAX_MEMO:
                self._memo.popitem(last=False)
        return cast(T, self._memo[key])

    # --- planning ----------------------------------------------------------------------------
    def resolved(self, **changes: Any) -> tuple[PlannerSpec, PlannerConfig]:
        """The planner spec and the configuration a call with ``changes`` would run.

        Examples
        --------
        >>> import nhplan
        >>> p = nhplan.Planner(nhplan.load_world("maps/open_field.yaml"))
        >>> spec, cfg = p.resolved(metric="dubins")
        >>> spec.name, cfg.metric
        ('rrtstar', 'dubins')
        """
        config = self.config.with_changes(**changes) if changes else self.config
        kind = vehicle_kind(self.vehicle)
        spec, metric = resolve(config.planner, config.metric, vehicle_kind=kind,
                               workers=config.workers)
        if spec.family != "portfolio" and config.workers is not None and _is_auto(
                config.planner):
            # auto resolved to one planner (one worker, a trailer, or a metric without a
            # portfolio): that planner alone uses one of the cores it was given
            config = replace(config, workers=None)
        check_config(spec, config)
        if kind not in spec.vehicles:
            raise InputError(
                f"{spec.name} does not plan for {kind} vehicles (it takes "
                f"{', '.join(spec.vehicles)})",
                field="vehicle",
            )
        return spec, replace(config, planner=spec.name, metric=metric)

    def warm_up(self, **changes: Any) -> float:
        """Load (or compile) the kernels a call with ``changes`` runs; return the seconds.

        :meth:`plan` does it before its clock starts; software that starts a planner in a
        fresh process and wants its first plan's wall time predictable calls it first
        (``nhplan plan`` does, so its default wall-clock budget counts the loading).

        Examples
        --------
        >>> import nhplan
        >>> planner = nhplan.Planner(nhplan.load_world("maps/open_field.yaml"), workers=1)
        >>> seconds = planner.warm_up()
        >>> planner.warm_up() < 0.01
        True
        """
        spec, config = self.resolved(**changes)
        start = time.perf_counter()
        _warm_up(spec, config.metric or "reeds_shepp", vehicle_kind(self.vehicle))
        return time.perf_counter() - start

    def plan(
        self,
        start: PoseLike | None = None,
        goal: PoseLike | GoalRegion | None = None,
        *,
        goal_tolerance: tuple[float, float] | None = None,
        **changes: Any,
    ) -> Result:
        """Plan from ``start`` to ``goal``; settings given by name apply to this call only.

        Parameters
        ----------
        start, goal
            Rear-axle poses (default: the world's); ``goal`` may be a :class:`GoalRegion`.
        goal_tolerance
            ``(position m, heading rad)`` around a goal pose.
        changes
            Any :class:`PlannerConfig` field, e.g. ``seed=3`` or ``time_limit=0.5``.

        Returns
        -------
        Result
            Not finding a path is a status, never an exception.

        Examples
        --------
        >>> import nhplan
        >>> planner = nhplan.Planner(nhplan.load_world("maps/bay_parking.yaml"), time_limit=5)
        >>> r = planner.plan(seed=1, workers=1)
        >>> r.status.value, r.planner, r.feasible
        ('exact', 'hybrid-astar', True)
        >>> planner.plan(start=(1000.0, 0.0, 0.0)).status.value
        'invalid_start'
        """
        t_call = time.perf_counter()
        self._check_thread()
        spec, config = self.resolved(**changes)
        # a steering reserve: the backends plan for the vehicle with less steering, the
        # verifier (in _result) judges the path against the real one
        planned = reserved_vehicle(self.vehicle, config.steer_reserve)
        problem = Problem.create(self.world, planned, start, goal,
                                 goal_tolerance=goal_tolerance)
        if spec.kind == "kinodynamic":  # integrated controls reach a region, not a pose
            problem = kinodynamic_goal(problem, goal_tolerance)
        local = self._to_local(problem)
        backend: Backend = spec.load()
        t_resolved = time.perf_counter()
        _warm_up(spec, config.metric or "reeds_shepp", vehicle_kind(self.vehicle))
        t_ready = time.perf_counter()
        # time_limit bounds the whole call after the one-time kernel load of the process
        # (set-up, start/goal checks, planning, polish, verification): the backend stops early
        # enough for what follows it (verification, twice for a portfolio's candidates), but
        # gets at least MIN_SHARE of the limit
        reserve = RESERVE + AFTER_FACTOR * self._after
        warm = t_ready - t_call - (t_resolved - t_call)
        deadline = max(t_call + warm + config.time_limit - reserve,
                       t_ready + MIN_SHARE * config.time_limit)
        config, invalid = self._clear_ends(backend, local, config)
        if invalid is None and spec.isolated:
            # samplers roam the map: one FCL model, shared (not for a portfolio: its first
            # member starts in this process at once and checks only the regions it visits; the
            # forked samplers build region models in their own processes)
            self._whole_models(backend, local, config)
        ends_time = time.perf_counter() - t_ready
        if invalid is not None:
            outcome = invalid
        else:
            def work() -> Outcome:
                return backend.solve(local, self, config, deadline)

            outcome = run_isolated(work, deadline) if spec.isolated else work()
        outcome.stats["ends_check_time"] = ends_time
        outcome.stats["time_reserve"] = reserve
        outcome.stats["warmup_time"] = warm
        if config.steer_reserve:
            outcome.stats["steer_reserve"] = config.steer_reserve
            outcome.stats["planned_max_steer"] = float(getattr(planned, "max_steer", 0.0))
        requested = str(changes.get("planner", self.config.planner))
        return self._result(outcome, problem, spec, config, t_call, requested)

    def _check_thread(self) -> None:
        me = threading.get_ident()
        # one atomic step (dict.setdefault holds the GIL throughout): two threads calling at
        # once cannot both see no owner and both go on
        if self.__dict__.setdefault("_owner", me) != me:
            raise InputError(
                "a Planner is not thread-safe: create one per thread", field="planner"
            )

    def _to_local(self, problem: Problem) -> Problem:
        cx, cy = self._offset
        return problem.translated(-cx, -cy, world=self._local)

    def _clear_ends(
        self, backend: Backend, local: Problem, config: PlannerConfig
    ) -> tuple[PlannerConfig, Outcome | None]:
        """Check start and goal: invalid ones end the call; ones closer to an obstacle than the
        backend's check margin shrink its check step (and so the margin) until they clear."""
        ends = np.array([start_state(local), goal_state(local)])
        required = config.margin or 0.0
        margins_of = getattr(backend, "margins", None)
        if margins_of is not None and self._ends_clear(margins_of(local.vehicle, config), ends):
            return config, None  # clear by the check margin, so clear by the required one
        ok = np.asarray(self.checker(required).is_valid(ends), dtype=bool)
        if not ok.all():
            status = Status.INVALID_START if not ok[0] else Status.INVALID_GOAL
            which = "start" if not ok[0] else "goal"
            extra = f" with the {required:g} m margin" if required else ""
            message = f"the {which} pose collides or leaves the bounds{extra}"
            return config, Outcome(status.value, Trajectory.empty(), 0.0, {"error": message})
        if margins_of is None:
            return config, None
        while True:  # free, but within the check margin: halve the step until it clears
            step = config.resolution or float(_module_of(backend).DEFAULT_RESOLUTION)
            if step / 2 < _MIN_RESOLUTION:
                message = (
                    "start or goal lies within 1 mm of an obstacle: no motion from it can be "
                    "proven free"
                )
                outcome = Outcome(Status.NO_SOLUTION.value, Trajectory.empty(), 0.0,
                                  {"error": message, "stopped_by": "planner"})
                return config, outcome
            config = replace(config, resolution=step / 2)
            if self._ends_clear(margins_of(local.vehicle, config), ends):
                return config, None

    def _whole_models(self, backend: Backend, local: Problem, config: PlannerConfig) -> None:
        """Give the checkers of a forking backend one FCL model of every obstacle, built here so
        that every child inherits it (a child's own builds die with it)."""
        margins_of = getattr(backend, "margins", None)
        if margins_of is None:
            return
        for m in margins_of(local.vehicle, config):
            model = getattr(self.checker(m), "model", None)
            use_whole = getattr(model, "use_whole", None)
            if use_whole is not None:
                use_whole()

    def _ends_clear(self, margins: tuple[float, ...], ends: np.ndarray) -> bool:
        """Build the checkers of ``margins`` here (so a forked child inherits them), widest
        first so the narrower ones share its clearance field; whether ``ends`` clear the first
        (the margin start and goal must clear)."""
        for m in sorted(margins, reverse=True):
            self.checker(m)
        return bool(np.asarray(self.checker(margins[0]).is_valid(ends), dtype=bool).all())

    def _result(
        self,
        outcome: Outcome,
        problem: Problem,
        spec: PlannerSpec,
        config: PlannerConfig,
        t_call: float,
        requested: str,
    ) -> Result:
        from nhplan.verify import verify

        cx, cy = self._offset
        traj = outcome.trajectory
        status = Status(outcome.status)
        if len(traj):
            traj = traj.shifted(cx, cy)
            traj.states[0, :3] = problem.start.as_array()
            if status is Status.EXACT and problem.goal.is_pose:
                traj.states[-1, :3] = problem.goal.pose.as_array()
        elif status is Status.EXACT:
            status = Status.NO_SOLUTION  # defensive: an exact status needs states
        tree = None
        if outcome.tree is not None:
            tree = np.asarray(outcome.tree, dtype=float).copy()
            tree[..., 0] += cx
            tree[..., 1] += cy
        stats = dict(outcome.stats)
        for name in ("setup_time", "search_time", "first_solution_time", "polish_time"):
            stats.setdefault(name, None)
        stats.setdefault("stopped_by", "planner")
        stats.setdefault("checker_calls", 0)
        verification = None
        t_verify = time.perf_counter()
        if len(traj):
            g = problem.goal
            verification = verify(
                traj.states, traj.directions, self.world, self.vehicle, problem.start,  # real car
                g.pose, goal_tolerance=(g.position_tolerance, g.heading_tolerance),
                goal_polygon=g.polygon, goal_heading_interval=g.heading_interval,
                margin=config.margin or 0.0,
            )
        now = time.perf_counter()
        stats["verify_time"] = now - t_verify
        # what followed the backend (a portfolio verifies its candidates too): the next
        # call's reserve, so the wall time stays within the limit
        after = now - t_verify + float(stats.get("pick_time") or 0.0)
        self._after = max(after, DECAY * self._after)
        stats["wall_time"] = now - t_call
        return Result(
            status=status,
            trajectory=traj,
            planning_time=float(outcome.planning_time),
            planner=spec.name,
            metric=config.metric or "reeds_shepp",
            seed=config.seed,
            world=self.world,
            vehicle=self.vehicle,
            start=problem.start,
            goal=problem.goal.pose,
            goal_region=problem.goal,
            stats=stats,
            verification=verification,
            tree=tree,
            requested=requested,
        )


def _is_auto(name: str) -> bool:
    return isinstance(name, str) and name.strip().lower() == "auto"


def _module_of(backend: Backend) -> Any:
    return sys.modules[type(backend).__module__]


def _warm_up(spec: PlannerSpec, metric: str, kind: str) -> None:
    """Compile/load the kernels the planner runs once in this process (forked children inherit
    them): Hybrid A* only its own (:mod:`nhplan.planning.hybrid.warmup`), any other planner
    the checker's separating-axis kernels and every kernel of its metric (a portfolio for a
    car with trailers runs Hybrid A* only)."""
    if spec.family == "hybrid-astar" or (spec.family == "portfolio" and kind == "articulated"):
        from nhplan.planning.hybrid.warmup import warm_up as warm_hybrid  # its members' kernels

        warm_hybrid(articulated=kind == "articulated")
    else:
        from nhplan.collision.separation import warm_up as warm_separation

        warm_separation()  # the checker's own stage (a few ms once loaded)
        if metric != "se2":
            from nhplan.metrics.warmup import warm_up

            warm_up((metric,))
