"""What every kinodynamic backend shares: the model, the step, the goal test and the output.

A kinodynamic planner integrates sampled constant controls with a model of
:mod:`nhplan.dynamics` (``dynamics="kinematic"``: state ``x, y, yaw``, controls ``v, steer``;
``"second_order"``: state ``x, y, yaw, v, steer``, controls ``accel, steer_rate``).  Every
control is held for a whole number of propagation steps ``dt`` (``control_duration``), except
the curves a planner steers exactly (a Reeds-Shepp shot to the goal), whose last step is
shortened.

Safety between steps: the checker's footprint is inflated by
:func:`~nhplan.collision.margin.motion_margin` for the longest step the car can drive,
``max_speed * dt`` (at most ``resolution``, 0.05 m by default), so every state a planner
accepts is free together with the motion that led to it.

Output: the tree's edges ``(control, duration)`` are integrated once more from the start with
the declared integrator, one integrator step per output motion (sub-steps of ``dt`` where
``dt`` would move the car more than 0.05 m), so that re-integrating the result's
``controls`` over its ``times`` reproduces its states.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.collision.margin import motion_margin
from nhplan.dynamics import KinematicCar, SecondOrderCar, get_integrator
from nhplan.dynamics.base import DynamicsModel
from nhplan.dynamics.integrators import exact_step, wrap_yaw
from nhplan.dynamics.trailers import KinematicCarWithTrailers
from nhplan.errors import InputError
from nhplan.geometry import wrap_angle
from nhplan.planning.backend import CheckerSource, ValidityChecker
from nhplan.planning.problem import PlannerConfig, Problem
from nhplan.trajectory import Trajectory, motion_gears, motion_lengths
from nhplan.vehicles import VehicleModel

__all__ = [
    "DEFAULT_RESOLUTION",
    "MODEL_OPTIONS",
    "Edge",
    "KinoSetup",
    "build_setup",
    "kinodynamic_margins",
    "make_model",
    "sample_controls",
    "trajectory_of",
    "within_limits",
]

#: Longest step (m) the car may drive between two checks by default.
DEFAULT_RESOLUTION = 0.05
#: Default ``control_duration`` in propagation steps.
DEFAULT_DURATION = (4, 40)
#: Largest spacing (m) of the output states.
OUTPUT_SPACING = 0.05
#: Default speed (m/s) below which the second-order car counts as stopped at the goal.
DEFAULT_GOAL_SPEED = 0.25
#: Default rate limits of the second-order car.
DEFAULT_MAX_ACCEL = 1.5
DEFAULT_MAX_STEER_RATE = 1.0
#: ``planner_options`` every kinodynamic planner knows (they shape the model and goal).
MODEL_OPTIONS = frozenset({"v_max", "max_accel", "max_steer_rate", "goal_speed"})

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Edge:
    """One constant control held for ``duration`` seconds, integrated in steps of ``dt``.

    Examples
    --------
    Drive straight at 1 m/s for 2 s (kinematic car: controls ``v, steer``):

    >>> e = Edge(np.array([1.0, 0.0]), 2.0)
    >>> e.control.tolist(), e.duration
    ([1.0, 0.0], 2.0)
    """

    control: FloatArray
    duration: float


def _option(config: PlannerConfig, name: str, default: float) -> float:
    value = config.planner_options.get(name, default)
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise InputError(f"must be a number, got {value!r}",
                         field=f"planner_options.{name}") from None
    if not (math.isfinite(f) and f > 0):
        raise InputError(f"must be > 0, got {value!r}", field=f"planner_options.{name}")
    return f


def make_model(vehicle: VehicleModel, config: PlannerConfig) -> DynamicsModel:
    """The dynamics model ``config`` asks for, for ``vehicle`` (a one-body car).

    ``metric == "dubins"`` drives forward only; otherwise the car may also reverse.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> make_model(vehicle("car"), PlannerConfig(dynamics="second_order")).state_names
    ('x', 'y', 'yaw', 'v', 'steer')
    """
    from nhplan.vehicles import Car, CarWithTrailers

    if isinstance(vehicle, CarWithTrailers):  # the articulated state (dynamics/trailers.py)
        if (config.dynamics or "kinematic") != "kinematic":
            raise InputError("cars with trailers plan with the kinematic model only",
                             field="dynamics")
        return KinematicCarWithTrailers.for_vehicle(
            vehicle, v_max=_option(config, "v_max", vehicle.tractor.max_speed),
            reverse=config.metric != "dubins")
    if not isinstance(vehicle, Car):
        raise InputError("kinodynamic planners need a car model (wheelbase, steering limit)",
                         field="vehicle")
    reverse = config.metric != "dubins"
    v_max = _option(config, "v_max", vehicle.max_speed)
    if (config.dynamics or "kinematic") == "kinematic":
        return KinematicCar.for_car(vehicle, v_max=v_max, reverse=reverse)
    return SecondOrderCar.for_car(
        vehicle,
        max_accel=_option(config, "max_accel", DEFAULT_MAX_ACCEL),
        max_steer_rate=_option(config, "max_steer_rate", DEFAULT_MAX_STEER_RATE),
        v_max=v_max,
        reverse=reverse,
    )


def _step_and_length(model: DynamicsModel, config: PlannerConfig) -> tuple[float, float]:
    """``(dt, longest step in metres)`` for ``config``."""
    if config.propagation_step is not None:
        dt = float(config.propagation_step)
        return dt, model.max_speed * dt
    step = config.resolution or DEFAULT_RESOLUTION
    return step / model.max_speed, step  # the planners never let v pass its limit in a step


def kinodynamic_margins(vehicle: VehicleModel, config: PlannerConfig) -> tuple[float, ...]:
    """The footprint margin of a kinodynamic planner's checks (the backend's ``margins``).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> m = kinodynamic_margins(vehicle("car"), PlannerConfig())
    >>> 0 < m[0] < 0.1
    True
    """
    model = make_model(vehicle, config)
    _, length = _step_and_length(model, config)
    return ((config.margin or 0.0) + motion_margin(vehicle, length) + 1e-3,)


@dataclass
class KinoSetup:
    """The resolved kinodynamic problem a backend plans (local frame).

    Attributes
    ----------
    model, method, dt
        The dynamics model, the integrator name and the propagation step (s).
    duration
        ``(min, max)`` steps a sampled control is held.
    samples
        Controls tried per extension.
    tree_metric
        ``"se2"``, ``"dubins"`` or ``"reeds_shepp"``.
    start
        The start state ``(n,)`` (the second-order car starts stopped, wheels straight).
    checker, step_length
        The inflated checker and the longest step (m) it was inflated for.
    goal_speed
        Largest ``|v|`` at the goal (second-order car; ``inf`` for the kinematic car).

    Examples
    --------
    :func:`build_setup` makes one from a problem and a checker source:

    >>> import nhplan
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
    >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
    ...                    goal_tolerance=(0.5, 0.2))
    >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
    >>> ks.dynamics, ks.method, ks.tree_metric, ks.duration, ks.samples
    ('kinematic', 'rk4', 'se2', (4, 40), 4)
    >>> ks.start.tolist(), ks.step_length, bool(ks.model.max_speed * ks.dt <= ks.step_length)
    ([2.0, 5.0, 0.0], 0.05, True)
    """

    model: DynamicsModel
    dynamics: str
    method: str
    dt: float
    duration: tuple[int, int]
    samples: int
    tree_metric: str
    start: FloatArray
    goal_pose: FloatArray
    position_tolerance: float
    heading_tolerance: float
    goal_speed: float
    checker: ValidityChecker
    step_length: float
    bounds: tuple[float, float, float, float]
    #: A car with trailers: the trailers' goal headings and their tolerance (rad).
    goal_trailers: FloatArray | None = None
    trailer_tolerance: float = 0.0
    #: A car with trailers: each trailer's jackknife limit (for sampling targets).
    hitch_limits: FloatArray | None = None

    def in_goal(self, states: FloatArray) -> NDArray[np.bool_]:
        """Which states ``(K, n)`` lie in the goal region (and are stopped, second order).

        Examples
        --------
        >>> import nhplan
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> ks.in_goal(np.array([[8.2, 5.0, 0.0], [8.0, 5.0, 1.0], [9.0, 5.0, 0.0]])).tolist()
        [True, False, False]
        """
        s = np.atleast_2d(states)
        g = self.goal_pose
        ok = np.hypot(s[:, 0] - g[0], s[:, 1] - g[1]) <= self.position_tolerance
        ok &= np.abs(wrap_angle(s[:, 2] - g[2])) <= self.heading_tolerance
        if self.goal_trailers is not None:
            off = np.abs(wrap_angle(s[:, 3:] - self.goal_trailers[None]))
            ok &= np.all(off <= self.trailer_tolerance, axis=1)
        elif s.shape[1] > 3:
            ok &= np.abs(s[:, 3]) <= self.goal_speed
        return np.asarray(ok, dtype=bool)

    def info(self, edges: list[Edge]) -> dict[str, Any]:
        """The JSON block describing the dynamics and the control segments of a path.

        Examples
        --------
        >>> import nhplan
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> info = ks.info([Edge(np.array([1.0, 0.0]), 2.0)])
        >>> info["dynamics"], info["model"]["name"], info["control_names"]
        ('kinematic', 'KinematicCar', ['v', 'steer'])
        >>> info["control_segments"], info["goal_speed"]
        ([[1.0, 0.0, 2.0]], None)
        """
        return {
            "dynamics": self.dynamics,
            "integrator": self.method,
            "propagation_step": self.dt,
            "model": {"name": type(self.model).__name__, **dataclasses.asdict(self.model)},  # type: ignore[call-overload]
            "dynamic_state_names": list(self.model.state_names),
            "control_names": list(self.model.control_names),
            "control_segments": [[*map(float, e.control), float(e.duration)] for e in edges],
            "goal_speed": None if math.isinf(self.goal_speed) else self.goal_speed,
        }


def build_setup(problem: Problem, checkers: CheckerSource, config: PlannerConfig,
                default_samples: int) -> KinoSetup:
    """Resolve the kinodynamic settings of ``config`` for ``problem`` (local frame).

    Examples
    --------
    Any :class:`~nhplan.planning.backend.CheckerSource` will do; a :class:`nhplan.Planner` is
    one:

    >>> import nhplan
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
    >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
    ...                    goal_tolerance=(0.5, 0.2))
    >>> config = PlannerConfig(dynamics="second_order")
    >>> ks = build_setup(p, nhplan.Planner(world, "car"), config, default_samples=4)
    >>> ks.model.state_names, ks.start.tolist(), ks.goal_speed
    (('x', 'y', 'yaw', 'v', 'steer'), [2.0, 5.0, 0.0, 0.0, 0.0], 0.25)
    >>> ks.position_tolerance, ks.heading_tolerance, ks.bounds
    (0.5, 0.2, (0.0, 0.0, 20.0, 10.0))
    """
    model = make_model(problem.vehicle, config)
    dynamics = config.dynamics or "kinematic"
    method = config.integrator or "rk4"
    if method == "exact" and dynamics != "kinematic":
        raise InputError("'exact' integrates the kinematic car only", field="integrator")
    get_integrator(method)
    dt, length = _step_and_length(model, config)
    checker: ValidityChecker = checkers.checker(kinodynamic_margins(problem.vehicle, config)[0])
    from nhplan.dynamics.screen import screened  # numba: loaded by planning, not by import

    fast = screened(checker, len(problem.vehicle.state_names))
    if fast is not None:  # the checker's own answers, most of them from compiled code
        checker = fast
    start = np.zeros(len(model.state_names))
    start[:3] = problem.start.as_array()
    g = problem.goal
    trailers: dict[str, Any] = {}
    if isinstance(model, KinematicCarWithTrailers):  # a car with trailers: the whole config
        from nhplan.planning.problem import goal_state, start_state

        start = start_state(problem)
        trailers = {"goal_trailers": goal_state(problem)[3:],
                    "trailer_tolerance": g.trailer_tolerance,
                    "hitch_limits": np.array([t.max_hitch_angle
                                              for t in model.vehicle.trailers])}
    if g.polygon is not None or g.heading_interval is not None:
        raise InputError("kinodynamic planners take a goal pose with tolerances",
                         field="goal_region")
    goal_speed = _option(config, "goal_speed", DEFAULT_GOAL_SPEED) if dynamics != "kinematic" \
        else math.inf
    b = problem.world.bounds
    return KinoSetup(
        model=model, dynamics=dynamics, method=method, dt=dt,
        duration=config.control_duration or DEFAULT_DURATION,
        samples=config.control_samples or default_samples,
        tree_metric=config.tree_metric or "se2",
        start=start, goal_pose=g.pose.as_array(),
        position_tolerance=g.position_tolerance, heading_tolerance=g.heading_tolerance,
        goal_speed=goal_speed, checker=checker, step_length=length,
        bounds=(b.xmin, b.ymin, b.xmax, b.ymax), **trailers,
    )


def sample_controls(model: DynamicsModel, rng: np.random.Generator, count: int) -> FloatArray:
    """``count`` random controls within the model's bounds.

    The kinematic car drives at 25-100 % of its top speed (either way when it may reverse):
    the path does not depend on the speed, only its timing does, and near-standstill controls
    would only add steps too short to carry their turning measurably.

    Examples
    --------
    >>> from nhplan.dynamics import KinematicCar
    >>> u = sample_controls(KinematicCar(2.0, 0.5, -2.0, 2.0), np.random.default_rng(0), 100)
    >>> bool(np.all(np.abs(u[:, 0]) >= 0.5))
    True
    """
    u = rng.uniform(model.low, model.high, size=(count, len(model.low)))
    if isinstance(model, KinematicCar):
        speed = rng.uniform(0.25, 1.0, count)
        forward = np.ones(count, dtype=bool) if model.v_min >= 0 else rng.random(count) < 0.5
        u[:, 0] = np.where(forward, speed * model.v_max, -speed * -model.v_min)
    return u


def within_limits(model: DynamicsModel, x: FloatArray, u: FloatArray, steps: NDArray[np.int64],
                  dt: float) -> tuple[FloatArray, NDArray[np.int64]]:
    """Controls and step counts that never drive ``v`` or ``steer`` into their limits.

    The models saturate states after each step but not within it, so a step that crosses a
    limit would overshoot it (a curvature above ``1 / r_min`` for a moment).  Each row is cut
    to the whole steps that stay within the limits; a rate that cannot run one such step is
    set to 0 (hold).  The kinematic car has no state limits: ``(u, steps)`` unchanged.

    Examples
    --------
    >>> from nhplan.dynamics import SecondOrderCar
    >>> car = SecondOrderCar(2.0, 0.5, 0.0, 2.0, max_accel=1.0, max_steer_rate=1.0)
    >>> u, n = within_limits(car, np.array([[0, 0, 0, 1.0, 0.45]]), np.array([[1.0, 1.0]]),
    ...                      np.array([100]), 0.1)
    >>> u.tolist(), n.tolist()
    ([[1.0, 0.0]], [10])
    """
    if x.shape[1] <= model.n_config:  # no rate states (kinematic car, trailers)
        return u, steps
    u = u.copy()
    steps = steps.copy()
    lo, hi = model.state_low, model.state_high
    for j, col in enumerate((3, 4)):
        rate = u[:, j]
        room = np.where(rate > 0, hi[col] - x[:, col],
                        np.where(rate < 0, x[:, col] - lo[col], np.inf))
        with np.errstate(divide="ignore", invalid="ignore"):
            n = np.floor(room / (np.abs(rate) * dt))
        n = np.where(np.isfinite(n), n, np.iinfo(np.int64).max // 2)
        hold = n < 1
        u[hold, j] = 0.0
        steps = np.where(hold, steps, np.minimum(steps, n)).astype(np.int64)
    return u, steps


def trajectory_of(setup: KinoSetup, edges: list[Edge]) -> tuple[Trajectory, FloatArray]:
    """Integrate ``edges`` from the start: the output path and its full dynamic states.

    Each edge is cut into steps of at most ``dt`` (and at most :data:`OUTPUT_SPACING` metres);
    the last step of an edge is shortened so it ends at the edge's duration.  Every output
    motion is one step of the integrator with one control, so the result's ``controls`` and
    ``times`` reproduce its states (the steps run in the compiled chunk kernels of
    :mod:`nhplan.dynamics` where the model has one: the numpy step's formulas, equal to ~1e-12).

    Returns
    -------
    (Trajectory, ndarray)
        The configuration path (``x, y, yaw``, with ``times`` and per-motion ``controls``) and
        the full states ``(N, n)``.

    Examples
    --------
    Two seconds straight at 1 m/s, one motion per step ``dt`` (0.025 s: the car's top speed
    of 2 m/s drives 0.05 m in it):

    >>> import nhplan
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
    >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
    ...                    goal_tolerance=(0.5, 0.2))
    >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
    >>> traj, full = trajectory_of(ks, [Edge(np.array([1.0, 0.0]), 2.0)])
    >>> len(traj.states), round(traj.length, 9), full.shape
    (81, 2.0, (81, 3))
    >>> np.round(traj.states[-1], 9).tolist(), round(float(traj.times[-1]), 9)
    ([4.0, 5.0, 0.0], 2.0)
    """
    model = setup.model
    step = get_integrator(setup.method)
    kernel = None
    if step is not exact_step:
        from nhplan.dynamics._kernels import chunk_kernel  # numba, loaded by planning

        kernel = chunk_kernel(model, step)
    sub = max(1, math.ceil(setup.step_length / OUTPUT_SPACING - 1e-9))
    h = setup.dt / sub
    x = setup.start.copy()
    states = [x[None, :].copy()]
    times = [np.zeros(1)]
    controls = []
    t = 0.0
    for e in edges:
        n = max(1, math.ceil(e.duration / h - 1e-9))
        hk = np.minimum(h, e.duration - np.arange(n) * h)
        if kernel is not None:  # the numpy step's formulas, compiled (equal to ~1e-12)
            block = wrap_yaw(model, kernel(x[None, :], e.control[None, :],
                                           np.array([e.duration]), h, n)[:, 0, :])
        else:
            block = np.empty((n, len(x)))
            for k in range(n):
                x = wrap_yaw(model, model.saturate(
                    step(model, x[None, :], e.control[None, :], float(hk[k]))))[0]
                block[k] = x
        x = block[-1].copy()
        states.append(block)
        times.append(t + np.cumsum(hk))
        t = float(times[-1][-1])
        controls.append(np.broadcast_to(e.control, (n, len(e.control))))
    full = np.concatenate(states)
    cfg = full[:, : model.n_config].copy()
    m = len(model.control_names)
    traj = Trajectory(
        cfg,
        motion_gears(cfg) if len(cfg) > 1 else np.zeros(0, np.int8),
        float(np.sum(motion_lengths(cfg))) if len(cfg) > 1 else 0.0,
        np.concatenate(times),
        np.concatenate(controls).reshape(-1, m) if controls else np.zeros((0, m)),
    )
    return traj, full
