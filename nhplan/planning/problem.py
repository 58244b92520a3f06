"""What to plan (:class:`Problem`, :class:`GoalRegion`) and how (:class:`PlannerConfig`).

Every default is resolved here, once, for the library and the command line alike: the vehicle,
start and goal default to the world's, a goal pose becomes a :class:`GoalRegion` with zero
tolerance, and every setting of a :class:`PlannerConfig` left at ``None`` means "the planner's
own default" (see :mod:`nhplan.planning.registry` for what each planner honours).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from nhplan.errors import InputError
from nhplan.geometry import Pose, wrap_angle
from nhplan.vehicles import CarWithTrailers, VehicleModel
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from shapely.geometry.base import BaseGeometry

__all__ = [
    "DEFAULT_KINODYNAMIC_TOLERANCE",
    "DEFAULT_TRAILER_TOLERANCE",
    "GoalRegion",
    "PlannerConfig",
    "Problem",
    "as_vehicle",
    "goal_state",
    "kinodynamic_goal",
    "reserved_vehicle",
    "split_state",
    "start_state",
]

#: Heading tolerance (rad) of every trailer at the goal when none is given (about 5.7 degrees).
DEFAULT_TRAILER_TOLERANCE = 0.1

PoseLike = Pose | ArrayLike


def _pose(value: PoseLike, name: str) -> Pose:
    try:
        return value if isinstance(value, Pose) else Pose.of(value)
    except InputError as err:
        raise InputError(err.message, field=name) from None


def split_state(value: PoseLike, name: str) -> tuple[Pose, tuple[float, ...]]:
    """A pose and the trailer headings after it: ``(x, y, yaw[, yaw_1, ...])``.

    Examples
    --------
    >>> split_state((1, 2, 0.5, 0.25), "goal")
    (Pose(x=1.0, y=2.0, yaw=0.5), (0.25,))
    """
    if isinstance(value, Pose):
        return value, ()
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        arr = None
    if arr is None or len(arr) <= 3:
        return _pose(value, name), ()
    if not np.all(np.isfinite(arr)):
        raise InputError("must be finite numbers", field=name)
    return Pose.of(arr[:3]), tuple(float(v) for v in arr[3:])


def _tolerance(value: float, name: str) -> float:
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise InputError(f"must be a number, got {value!r}", field=name) from None
    if not (math.isfinite(f) and f >= 0):
        raise InputError(f"must be finite and >= 0, got {value!r}", field=name)
    return f


@dataclass(frozen=True)
class GoalRegion:
    """Where a path may end: a pose with tolerances, or a polygon and a heading interval.

    Geometric planners and Hybrid A* aim at :attr:`pose` itself (which lies in the region);
    kinodynamic planners stop anywhere inside it.

    Parameters
    ----------
    pose
        The representative goal pose (rear-axle centre).
    position_tolerance
        Largest distance (m) of the reference point from ``pose``; 0 means the pose itself.
        Ignored when ``polygon`` is given.
    heading_tolerance
        Largest heading difference (rad) from ``pose.yaw``. Ignored with ``heading_interval``.
    polygon
        Optional region for the reference point (as CommonRoad goal shapes give).
    heading_interval
        Optional ``(low, high)`` heading interval (rad), walked counter-clockwise from ``low``.
    trailer_headings
        A car with trailers: each trailer's goal heading; ``None`` means in line with the
        tractor (``pose.yaw``).  Ignored for rigid vehicles.
    trailer_tolerance
        Largest difference (rad) of each trailer's heading from its goal heading.

    Examples
    --------
    >>> g = GoalRegion(Pose(10, 5, 0), position_tolerance=0.5, heading_tolerance=0.1)
    >>> g.contains([[10.3, 5.0, 0.05], [10.0, 5.0, 0.5]]).tolist()
    [True, False]

    With a trailer, its heading (the fourth column) counts too:

    >>> g.contains([[10.0, 5.0, 0.0, 0.05], [10.0, 5.0, 0.0, 0.3]]).tolist()
    [True, False]
    """

    pose: Pose
    position_tolerance: float = 0.0
    heading_tolerance: float = 0.0
    polygon: BaseGeometry | None = None
    heading_interval: tuple[float, float] | None = None
    trailer_headings: tuple[float, ...] | None = None
    trailer_tolerance: float = DEFAULT_TRAILER_TOLERANCE

    def __post_init__(self) -> None:
        object.__setattr__(self, "pose", _pose(self.pose, "goal"))
        object.__setattr__(self, "trailer_tolerance",
                           _tolerance(self.trailer_tolerance, "goal_tolerance.trailer"))
        if self.trailer_headings is not None:
            heads = tuple(float(v) for v in self.trailer_headings)
            if not heads or not all(math.isfinite(v) for v in heads):
                raise InputError("must be one finite heading per trailer",
                                 field="goal.trailer_headings")
            object.__setattr__(self, "trailer_headings", heads)
        object.__setattr__(
            self, "position_tolerance",
            _tolerance(self.position_tolerance, "goal_tolerance.position"),
        )
        object.__setattr__(
            self, "heading_tolerance", _tolerance(self.heading_tolerance, "goal_tolerance.heading")
        )
        if self.polygon is not None and (self.polygon.is_empty or self.polygon.area <= 0):
            raise InputError("the goal polygon is empty", field="goal_region.polygon")
        if self.heading_interval is not None:
            lo, hi = (float(v) for v in self.heading_interval)
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise InputError("must be finite", field="goal_region.heading_interval")
            object.__setattr__(self, "heading_interval", (lo, hi))

    @property
    def is_pose(self) -> bool:
        """True when the region is the single pose (zero tolerances, no polygon or interval).

        Examples
        --------
        >>> GoalRegion(Pose(1, 2, 0)).is_pose, GoalRegion(Pose(1, 2, 0), 0.5).is_pose
        (True, False)
        """
        return (
            self.polygon is None
            and self.heading_interval is None
            and self.position_tolerance == 0.0
            and self.heading_tolerance == 0.0
        )

    def contains(self, states: ArrayLike) -> NDArray[np.bool_]:
        """Which states ``(N, >=3)`` end inside the region (1e-9 slack for rounding).

        Examples
        --------
        >>> GoalRegion(Pose(0, 0, 0)).contains([[0, 0, 0], [0.1, 0, 0]]).tolist()
        [True, False]
        """
        s = np.atleast_2d(np.asarray(states, dtype=float))
        eps = 1e-9
        if self.polygon is not None:
            inside = shapely.intersects_xy(self.polygon, s[:, 0], s[:, 1])
        else:
            d = np.hypot(s[:, 0] - self.pose.x, s[:, 1] - self.pose.y)
            inside = d <= self.position_tolerance + eps
        if self.heading_interval is not None:
            lo, hi = self.heading_interval
            width = (hi - lo) % (2 * math.pi)
            ok = (s[:, 2] - lo) % (2 * math.pi) <= width + eps
        else:
            ok = np.abs(wrap_angle(s[:, 2] - self.pose.yaw)) <= self.heading_tolerance + eps
        if s.shape[1] > 3:
            heads = np.asarray(self.trailer_headings if self.trailer_headings is not None
                               else [self.pose.yaw] * (s.shape[1] - 3), dtype=float)
            if len(heads) != s.shape[1] - 3:
                raise InputError(f"{len(heads)} trailer headings for {s.shape[1] - 3} trailers",
                                 field="goal.trailer_headings")
            off = np.abs(wrap_angle(s[:, 3:] - heads[None]))
            ok &= np.all(off <= self.trailer_tolerance + eps, axis=1)
        return np.asarray(inside & ok, dtype=bool)

    def to_dict(self) -> dict[str, Any]:
        """JSON form: the pose, tolerances, and the polygon's exterior and heading interval.

        Examples
        --------
        >>> GoalRegion(Pose(1, 2, 0), 0.5, 0.1).to_dict()["position"]
        0.5
        """
        out: dict[str, Any] = {
            "pose": [self.pose.x, self.pose.y, self.pose.yaw],
            "position": self.position_tolerance,
            "heading": self.heading_tolerance,
        }
        if self.polygon is not None:
            out["polygon"] = [list(map(float, c)) for c in self.polygon.exterior.coords]
        if self.heading_interval is not None:
            out["heading_interval"] = list(self.heading_interval)
        if self.trailer_headings is not None:
            out["trailer_headings"] = list(self.trailer_headings)
        if self.trailer_headings is not None or self.trailer_tolerance != DEFAULT_TRAILER_TOLERANCE:
            out["trailer"] = self.trailer_tolerance
        return out


def _world_region(world: World) -> GoalRegion | None:
    """The goal region a map file gives (CommonRoad: ``metadata["goal_region"]``, a polygon and
    a heading interval around ``world.goal``), or ``None``; not once the goal was replaced."""
    spec = world.metadata.get("goal_region")
    if world.goal is None or not isinstance(spec, dict) or spec.get("pose") != world.goal:
        return None
    interval = spec.get("heading_interval")
    return GoalRegion(
        world.goal,
        heading_tolerance=float(spec.get("heading_tolerance", 0.0)),
        polygon=spec.get("polygon"),
        heading_interval=None if interval is None else (float(interval[0]), float(interval[1])),
    )


def as_vehicle(value: VehicleModel | str | None, world: World | None = None) -> VehicleModel:
    """The vehicle model for ``value``: a model as it is, a preset name, or the world's vehicle.

    Examples
    --------
    >>> as_vehicle("car").name
    'car'
    """
    if value is None:
        if world is None or world.vehicle is None:
            raise InputError("no vehicle given and the world names none", field="vehicle")
        return world.vehicle
    if isinstance(value, str):
        from nhplan.vehicles import vehicle as preset

        return preset(value)
    if not isinstance(value, VehicleModel):
        raise InputError(
            f"expected a vehicle model or a preset name, got {type(value).__name__}",
            field="vehicle",
        )
    return value


@dataclass(frozen=True)
class Problem:
    """A planning query with every default resolved: world, vehicle, start and goal region.

    Build one with :meth:`create`, which takes what a user has (poses as tuples, ``None`` for
    the world's own start, goal and vehicle, an optional goal tolerance).

    Examples
    --------
    >>> import nhplan
    >>> world = nhplan.load_world("maps/open_field.yaml")
    >>> p = Problem.create(world, goal_tolerance=(0.5, 0.1))
    >>> p.vehicle.name, p.goal.position_tolerance
    ('car', 0.5)
    """

    world: World
    vehicle: VehicleModel
    start: Pose
    goal: GoalRegion
    #: A car with trailers: the trailers' start headings (empty: in line with the tractor).
    start_trailers: tuple[float, ...] = ()

    @classmethod
    def create(
        cls,
        world: World,
        vehicle: VehicleModel | str | None = None,
        start: PoseLike | None = None,
        goal: PoseLike | GoalRegion | None = None,
        *,
        goal_tolerance: tuple[float, float] | None = None,
    ) -> Problem:
        """Resolve defaults and check the inputs.

        Parameters
        ----------
        world
            Bounds and obstacles; its ``start``, ``goal`` and ``vehicle`` are the defaults.
        vehicle
            A vehicle model or a preset name.
        start, goal
            Poses ``(x, y, yaw)``, for a car with trailers optionally followed by the trailers'
            headings (``(x, y, yaw, yaw_1, ...)``; without them the trailers are in line);
            ``goal`` may be a :class:`GoalRegion`.
        goal_tolerance
            ``(position m, heading rad)`` around a goal pose.

        Examples
        --------
        >>> import nhplan
        >>> world = nhplan.load_world("maps/open_field.yaml")
        >>> p = Problem.create(world, "robot", start=(5, 5, 0), goal=(10, 5, 0))
        >>> p.vehicle.name, p.start, p.goal.pose.x
        ('robot', Pose(x=5.0, y=5.0, yaw=0.0), 10.0)
        >>> Problem.create(nhplan.World(nhplan.Bounds(0, 0, 10, 10)), "car")
        Traceback (most recent call last):
        ...
        nhplan.errors.InputError: field 'start': no start given and the world has none
        """
        if not isinstance(world, World):
            raise InputError(f"expected a World, got {type(world).__name__}", field="world")
        veh = as_vehicle(vehicle, world)
        k = len(veh.state_names) - 3
        trailers: tuple[float, ...] = ()
        s = world.start
        if start is not None:
            s, trailers = split_state(start, "start")
        if trailers and len(trailers) != k:
            raise InputError(f"gives {len(trailers)} trailer headings, the vehicle has {k} "
                             "trailers", field="start")
        if s is None:
            raise InputError("no start given and the world has none", field="start")
        if goal is None:
            goal = _world_region(world)
        if isinstance(goal, GoalRegion):
            region = goal
            if goal_tolerance is not None:
                region = replace(
                    region, position_tolerance=goal_tolerance[0],
                    heading_tolerance=goal_tolerance[1],
                )
        else:
            g, heads = split_state(goal, "goal") if goal is not None else (world.goal, ())
            if g is None:
                raise InputError("no goal given and the world has none", field="goal")
            if heads and len(heads) != k:
                raise InputError(f"gives {len(heads)} trailer headings, the vehicle has {k} "
                                 "trailers", field="goal")
            pos, head = goal_tolerance if goal_tolerance is not None else (0.0, 0.0)
            region = GoalRegion(g, pos, head, trailer_headings=heads or None)
        if region.trailer_headings is not None and len(region.trailer_headings) != k:
            raise InputError(f"gives {len(region.trailer_headings)} trailer headings, the "
                             f"vehicle has {k} trailers", field="goal")
        return cls(world, veh, s, region, trailers)

    def translated(self, dx: float, dy: float, world: World | None = None) -> Problem:
        """The same problem moved by ``(dx, dy)`` (to and from a local planning frame).

        ``world`` is the world already moved, when the caller keeps one (a
        :class:`~nhplan.Planner` moves its world once, not per query).

        Examples
        --------
        >>> import nhplan
        >>> p = Problem.create(nhplan.load_world("maps/open_field.yaml"))
        >>> round(p.translated(1.0, 0.0).start.x - p.start.x, 9)
        1.0
        """
        g = self.goal
        polygon = None
        if g.polygon is not None:
            shift = np.array([dx, dy])
            polygon = shapely.transform(g.polygon, lambda c: c + shift)
        goal = replace(g, pose=Pose(g.pose.x + dx, g.pose.y + dy, g.pose.yaw), polygon=polygon)
        start = Pose(self.start.x + dx, self.start.y + dy, self.start.yaw)
        moved = self.world.translated(dx, dy) if world is None else world
        return replace(self, world=moved, start=start, goal=goal)


def start_state(problem: Problem) -> NDArray[np.float64]:
    """The full start state: the pose, then the trailers' headings (in line if none given).

    Examples
    --------
    >>> import nhplan
    >>> p = Problem.create(nhplan.World(nhplan.Bounds(0, 0, 50, 20)), "car-trailer",
    ...                    (10, 5, 0.5), (30, 5, 0))
    >>> start_state(p).tolist()
    [10.0, 5.0, 0.5, 0.5]
    """
    pose = problem.start.as_array()
    k = len(problem.vehicle.state_names) - 3
    if k == 0:
        return pose
    if problem.start_trailers:
        return np.concatenate([pose, np.asarray(problem.start_trailers, dtype=float)])
    if not isinstance(problem.vehicle, CarWithTrailers):
        raise InputError("a vehicle with more than a pose must be a CarWithTrailers",
                         field="vehicle")
    return np.asarray(problem.vehicle.in_line(pose[None]), dtype=float)[0]


def goal_state(problem: Problem) -> NDArray[np.float64]:
    """The goal pose and the trailers' goal headings (in line if none given).

    Examples
    --------
    >>> import nhplan
    >>> p = Problem.create(nhplan.World(nhplan.Bounds(0, 0, 50, 20)), "car-trailer",
    ...                    (10, 5, 0), (30, 5, 0, 0.2))
    >>> goal_state(p).tolist()
    [30.0, 5.0, 0.0, 0.2]
    """
    g = problem.goal
    pose = g.pose.as_array()
    k = len(problem.vehicle.state_names) - 3
    if k == 0:
        return pose
    heads = g.trailer_headings if g.trailer_headings is not None else (g.pose.yaw,) * k
    return np.concatenate([pose, np.asarray(heads, dtype=float)])


#: Settings every planner accepts: they change how a query is run, or (``steer_reserve``) are
#: applied by :class:`~nhplan.Planner` to the vehicle before any backend sees it.
UNIVERSAL_SETTINGS = frozenset({"planner", "time_limit", "seed", "verbose", "record_tree",
                                "steer_reserve"})

#: Largest :attr:`PlannerConfig.steer_reserve` (a fraction of the steering limit).
MAX_STEER_RESERVE = 0.5
#: A path meant to be driven (``nhplan plan --for-tracking``, :meth:`PlannerConfig.for_tracking`)
#: keeps this clearance (m) and this fraction of the steering in reserve, so a tracking
#: controller has room and authority to correct errors.  Measured on the shipped maps
#: (``tests/test_tracking_maps.py``: 0.3 m / 5 degree start offset, 50 ms delay): at full
#: lock with no reserve 4 of 30 map x controller drives passed; with 15 % reserve every
#: controller kept off the obstacles with 0.2 m clearance, not with 0.1 or 0.15 m (the
#: nose swings out while the car returns to the path).
TRACKING_MARGIN = 0.2
TRACKING_STEER_RESERVE = 0.15


@dataclass(frozen=True)
class PlannerConfig:
    """How to plan: the planner and its settings; ``None`` means the planner's own default.

    Parameters
    ----------
    planner
        A name from :data:`nhplan.planning.PLANNERS` (``"auto"`` picks per metric).
    metric
        ``"reeds_shepp"``, ``"dubins"`` or ``"se2"``; ``None`` is ``"reeds_shepp"``.
    time_limit
        Wall-clock limit (s) of the planner's work on one query (see ``planning_time``).
    seed
        Any non-negative integer; the same seed and inputs give the same states.
    resolution
        Spacing (m) of collision checks along motions.
    margin
        Clearance (m) the path must keep from every obstacle, on top of the planner's own
        discretisation margin (which makes checks at ``resolution`` cover the swept area).
    steer_reserve
        Fraction of the steering limit kept in reserve for a tracking controller, in
        ``[0, 0.5]``: the planner plans for the vehicle with ``max_steer * (1 -
        steer_reserve)`` (a larger turning radius, :func:`reserved_vehicle`), while the
        verifier still judges the path against the real vehicle.  A path meant to be driven
        needs it: at full lock a car has no steering left to correct an error on the outside
        of a turn.  ``None`` or 0: plan at the vehicle's own limit.
    simplify
        Shorten an exact path afterwards (OMPL's simplifier, Hybrid A*'s RS shortcuts).
    max_checks, improve_checks
        Work budgets in motion checks (anytime OMPL planners).
    motion_validation
        ``"batch"`` or ``"per_state"`` (OMPL geometric planners).
    record_tree
        Return the search tree or roadmap for drawing.
    verbose
        Show the planner's progress on stderr.
    planner_options
        Planner-specific settings by name; unknown names raise :class:`InputError`.
    dynamics
        Kinodynamic planners: ``"kinematic"`` (state ``x, y, yaw``; controls speed and steering
        angle) or ``"second_order"`` (state ``x, y, yaw, v, steer``; controls acceleration and
        steering rate; starts and parks stopped).  Default ``"kinematic"``.
    integrator
        Kinodynamic planners: a name from :data:`nhplan.dynamics.INTEGRATORS` (default
        ``"rk4"``).
    propagation_step
        Kinodynamic planners: the integration step (s) > 0 (default: the step over which the
        car moves at most 0.05 m at full speed).
    control_duration
        Kinodynamic planners: ``(min, max)`` number of propagation steps a sampled control is
        held, integers with ``1 <= min <= max``.
    control_samples
        Kinodynamic planners: controls tried per extension, the one ending nearest the target
        is kept (control-based sampling); an integer >= 1.
    tree_metric
        Kinodynamic planners: the distance their tree uses to pick the node to extend:
        ``"se2"``, ``"dubins"`` or ``"reeds_shepp"``.
    workers
        Processes the ``portfolio`` planner runs at once; ``None``: the cores available, at
        most 4 (:func:`nhplan.planning.portfolio.default_workers`).

    Examples
    --------
    >>> PlannerConfig(planner="rrtconnect", seed=0).given()
    {'planner': 'rrtconnect', 'seed': 0}
    """

    planner: str = "auto"
    metric: str | None = None
    time_limit: float = 2.0
    seed: int | None = None
    resolution: float | None = None
    margin: float | None = None
    steer_reserve: float | None = None
    simplify: bool | None = None
    max_checks: int | None = None
    improve_checks: int | None = None
    motion_validation: str | None = None
    record_tree: bool = False
    verbose: bool = False
    planner_options: Mapping[str, Any] = field(default_factory=dict)
    dynamics: str | None = None
    integrator: str | None = None
    propagation_step: float | None = None
    control_duration: tuple[int, int] | None = None
    control_samples: int | None = None
    tree_metric: str | None = None
    workers: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.planner, str):
            raise InputError(f"must be a name, got {self.planner!r}", field="planner")
        for name in ("time_limit", "resolution"):
            value = getattr(self, name)
            if value is None and name == "resolution":
                continue
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or value <= 0
            ):
                raise InputError(f"must be a positive number, got {value!r}", field=name)
        if self.time_limit > 1e6:
            raise InputError(
                f"must be at most 1e6 s, got {self.time_limit!r}", field="time_limit"
            )
        if self.seed is not None and (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, (int, np.integer))
            or not 0 <= int(self.seed) < 2**63
        ):
            raise InputError(f"must be a non-negative integer, got {self.seed!r}", field="seed")
        if self.margin is not None:
            _tolerance(self.margin, "margin")
        if self.steer_reserve is not None:
            r = self.steer_reserve
            if (isinstance(r, bool) or not isinstance(r, (int, float)) or not math.isfinite(r)
                    or not 0 <= r <= MAX_STEER_RESERVE):
                raise InputError(f"must be a fraction in [0, {MAX_STEER_RESERVE:g}], got {r!r}",
                                 field="steer_reserve")
        for name in ("max_checks", "improve_checks"):
            budget = getattr(self, name)
            if budget is not None and (
                isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 0
            ):
                raise InputError(f"must be a non-negative integer, got {budget!r}", field=name)
        if self.workers is not None and (
            isinstance(self.workers, bool) or not isinstance(self.workers, (int, np.integer))
            or not 1 <= int(self.workers) <= 64
        ):
            raise InputError(f"must be an integer from 1 to 64, got {self.workers!r}",
                             field="workers")
        if self.motion_validation not in (None, "batch", "per_state"):
            raise InputError(
                f"must be 'batch' or 'per_state', got {self.motion_validation!r}",
                field="motion_validation",
            )
        if not isinstance(self.planner_options, Mapping):
            raise InputError("must be a mapping of option names to values",
                             field="planner_options")
        object.__setattr__(self, "planner_options", dict(self.planner_options))
        _check_kinodynamic(self)

    @classmethod
    def for_tracking(cls, **settings: Any) -> PlannerConfig:
        """A configuration for a path meant to be driven: ``margin`` :data:`TRACKING_MARGIN`
        and ``steer_reserve`` :data:`TRACKING_STEER_RESERVE` unless ``settings`` give them.

        Examples
        --------
        >>> c = PlannerConfig.for_tracking(seed=1)
        >>> c.margin, c.steer_reserve, c.seed
        (0.2, 0.15, 1)
        """
        return cls(**{"margin": TRACKING_MARGIN, "steer_reserve": TRACKING_STEER_RESERVE,
                      **settings})

    def given(self) -> dict[str, Any]:
        """The settings that differ from the defaults, by name (what a planner must honour).

        Examples
        --------
        >>> PlannerConfig(margin=0.2).given()
        {'margin': 0.2}
        """
        default = PlannerConfig()
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value != getattr(default, f.name):
                out[f.name] = value
        return out

    def with_changes(self, **changes: Any) -> PlannerConfig:
        """A copy with some settings changed; unknown names raise :class:`InputError`.

        Examples
        --------
        >>> PlannerConfig().with_changes(seed=3).seed
        3
        """
        known = {f.name for f in fields(self)}
        for name in changes:
            if name not in known:
                raise InputError(
                    f"unknown setting '{name}' (known: {', '.join(sorted(known))})", field=name
                )
        return replace(self, **changes)


def reserved_vehicle(vehicle: VehicleModel, steer_reserve: float | None) -> VehicleModel:
    """The vehicle a planner plans for when ``steer_reserve`` of the steering is kept back.

    The same bodies with the steering limit ``max_steer * (1 - steer_reserve)`` (so a larger
    turning radius); the vehicle itself for ``None`` or 0.  Cars, rigid vehicles and cars
    with trailers (whose tractor steers).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> car = vehicle("car")
    >>> planned = reserved_vehicle(car, 0.15)
    >>> round(planned.max_steer / car.max_steer, 6), planned.footprint == car.footprint
    (0.85, True)
    >>> reserved_vehicle(car, None) is car
    True
    """
    if not steer_reserve:
        return vehicle
    from nhplan.vehicles import Car, CarWithTrailers, RigidVehicle

    factor = 1.0 - float(steer_reserve)

    def derived(car: Car) -> Car:
        steer = car.max_steer * factor
        return replace(car, max_steer=steer, min_turning_radius=car.wheelbase / math.tan(steer))

    if isinstance(vehicle, Car):
        return derived(vehicle)
    if isinstance(vehicle, RigidVehicle):
        return replace(vehicle, car=derived(vehicle.car))
    if isinstance(vehicle, CarWithTrailers):  # the tractor steers; the trailers follow
        return replace(vehicle, tractor=derived(vehicle.tractor))
    raise InputError(f"steer_reserve needs a car, a car with trailers or a rigid vehicle, got "
                     f"{type(vehicle).__name__}", field="steer_reserve")


#: Names :attr:`PlannerConfig.dynamics` accepts.
DYNAMICS = ("kinematic", "second_order")
#: Names :attr:`PlannerConfig.tree_metric` accepts.
TREE_METRICS = ("se2", "dubins", "reeds_shepp")


def _check_kinodynamic(config: PlannerConfig) -> None:
    """Refuse bad kinodynamic settings with an error naming the field."""
    if config.dynamics is not None and config.dynamics not in DYNAMICS:
        raise InputError(f"unknown dynamics {config.dynamics!r} (known: {', '.join(DYNAMICS)})",
                         field="dynamics")
    if config.integrator is not None:
        from nhplan.dynamics import INTEGRATORS

        if config.integrator not in INTEGRATORS:
            raise InputError(
                f"unknown integrator {config.integrator!r} "
                f"(known: {', '.join(sorted(INTEGRATORS))})",
                field="integrator",
            )
        if config.integrator == "exact" and config.dynamics == "second_order":
            raise InputError("'exact' integrates the kinematic car only", field="integrator")
    step = config.propagation_step
    if step is not None and (
        isinstance(step, bool) or not isinstance(step, (int, float)) or not math.isfinite(step)
        or step <= 0
    ):
        raise InputError(f"must be a positive number of seconds, got {step!r}",
                         field="propagation_step")
    if config.control_duration is not None:
        try:
            lo, hi = config.control_duration
        except (TypeError, ValueError):
            raise InputError(f"must be (min, max) steps, got {config.control_duration!r}",
                             field="control_duration") from None
        if any(isinstance(v, bool) or not isinstance(v, (int, np.integer)) for v in (lo, hi)):
            raise InputError(f"must be whole numbers of steps, got {config.control_duration!r}",
                             field="control_duration")
        if lo < 1 or hi < lo:
            raise InputError(
                f"needs 1 <= min <= max steps, got ({lo}, {hi}) (empty or inverted range)",
                field="control_duration",
            )
        object.__setattr__(config, "control_duration", (int(lo), int(hi)))
    k = config.control_samples
    if k is not None and (isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1):
        raise InputError(f"must be an integer >= 1, got {k!r}", field="control_samples")
    if config.tree_metric is not None and config.tree_metric not in TREE_METRICS:
        raise InputError(
            f"unknown tree metric {config.tree_metric!r} (known: {', '.join(TREE_METRICS)})",
            field="tree_metric",
        )


#: ``(position m, heading rad)`` goal tolerance of kinodynamic planners when none is given.
DEFAULT_KINODYNAMIC_TOLERANCE = (0.5, 0.2)


def kinodynamic_goal(problem: Problem, goal_tolerance: tuple[float, float] | None) -> Problem:
    """``problem`` with the goal region a kinodynamic planner needs.

    Integrated controls reach a region, not a pose: without a tolerance (and without a goal
    polygon) the goal gets :data:`DEFAULT_KINODYNAMIC_TOLERANCE`; a given tolerance must be
    > 0 in position and heading.

    Examples
    --------
    >>> import nhplan
    >>> p = Problem.create(nhplan.load_world("maps/open_field.yaml"))
    >>> g = kinodynamic_goal(p, None).goal
    >>> g.position_tolerance, g.heading_tolerance
    (0.5, 0.2)
    """
    g = problem.goal
    if goal_tolerance is not None:
        pos, head = (float(v) for v in goal_tolerance)
        if not (pos > 0 and head > 0):
            raise InputError(
                f"kinodynamic planners need a goal tolerance > 0, got ({pos:g}, {head:g})",
                field="goal_tolerance",
            )
        return problem
    if g.is_pose:
        pos, head = DEFAULT_KINODYNAMIC_TOLERANCE
        return replace(problem, goal=replace(g, position_tolerance=pos, heading_tolerance=head))
    return problem
