"""The one-call entry point :func:`plan`, built on :class:`~nhplan.planning.planner.Planner`.

``plan()`` builds a :class:`~nhplan.Planner` for one query and drops it: the collision model
is built on every call.  Vehicle software that plans repeatedly in one world keeps a
:class:`~nhplan.Planner` instead (``benchmarks/replanning.py`` measures the difference).
"""

from __future__ import annotations

from typing import Any

from nhplan.planning.problem import GoalRegion, PlannerConfig, PoseLike
from nhplan.planning.registry import DEFAULT_PLANNER
from nhplan.planning.result import Result
from nhplan.vehicles import VehicleModel
from nhplan.world import World

__all__ = ["plan"]


def plan(
    world: World,
    vehicle: VehicleModel | str | None = None,
    start: PoseLike | None = None,
    goal: PoseLike | GoalRegion | None = None,
    *,
    planner: str = DEFAULT_PLANNER,
    metric: str | None = None,
    time_limit: float = 2.0,
    seed: int | None = None,
    resolution: float | None = None,
    margin: float | None = None,
    steer_reserve: float | None = None,
    simplify: bool | None = None,
    max_checks: int | None = None,
    improve_checks: int | None = None,
    record_tree: bool = False,
    verbose: bool = False,
    planner_options: dict[str, Any] | None = None,
    motion_validation: str | None = None,
    goal_tolerance: tuple[float, float] | None = None,
    dynamics: str | None = None,
    integrator: str | None = None,
    propagation_step: float | None = None,
    control_duration: tuple[int, int] | None = None,
    control_samples: int | None = None,
    tree_metric: str | None = None,
    workers: int | None = None,
) -> Result:
    """Plan a path for ``vehicle`` from ``start`` to ``goal`` in ``world``.

    Every setting left at ``None`` takes the planner's own default; a setting the planner does
    not honour raises :class:`~nhplan.errors.InputError` (see ``nhplan planners``).

    Parameters
    ----------
    world
        Bounds and obstacles; its ``start``, ``goal`` and ``vehicle`` are the defaults.
    vehicle
        A vehicle model (:class:`~nhplan.vehicles.Car` or any
        :class:`~nhplan.vehicles.VehicleModel`) or a preset name.
    start, goal
        Poses ``(x, y, yaw)`` of the rear-axle centre; ``goal`` may be a
        :class:`~nhplan.GoalRegion`.
    planner
        A name from :data:`nhplan.planning.PLANNERS`; ``"auto"`` (the default) picks the
        measured best for the metric, and ``Result.planner`` names the one that ran.
    metric
        ``"reeds_shepp"`` (default), ``"dubins"`` or ``"se2"``.
    time_limit
        Wall-clock limit (s) of the planner's work on the query (``Result.planning_time``).
    seed
        Any non-negative integer; the same seed and inputs give identical states.
    resolution
        Spacing (m) of the footprint checks along every motion (OMPL: 0.05; Hybrid A*: its
        fine step, 0.02).
    margin
        Clearance (m) to keep from obstacles, on top of the margin that makes discrete checks
        cover the swept area; the verifier checks it.
    steer_reserve
        Fraction of the steering limit (0 to 0.5) kept back for a tracking controller: the
        planner plans for the vehicle with ``max_steer * (1 - steer_reserve)``; the verifier
        judges against the real vehicle.  Plan paths meant to be driven with it (and a
        ``margin``): ``nhplan.tracking`` needs steering authority to correct errors.
    simplify
        Shorten an exact path (OMPL's simplifier re-checked; Hybrid A*'s RS shortcuts).
    max_checks, improve_checks
        Work budgets in motion checks (OMPL planners; ``improve_checks`` for anytime ones).
    record_tree
        Return the planner's tree/roadmap edges in ``Result.tree``.
    verbose
        Show the planner's progress log.
    planner_options
        Planner-specific settings, e.g. ``{"range": 2.0}`` for OMPL planners or
        ``{"max_expansions": 5000}`` for Hybrid A*.
    motion_validation
        ``"batch"`` (default) or ``"per_state"`` (OMPL planners; the slow baseline).
    workers
        Planners ``auto`` (for ``reeds_shepp``) and ``portfolio`` run at once, one process each
        (default: the cores available, at most 4; with 1, ``auto`` is Hybrid A* alone).
    goal_tolerance
        ``(position m, heading rad)`` around the goal pose (kinodynamic planners default to
        0.5 m / 0.2 rad).
    dynamics, integrator, propagation_step, control_duration, control_samples, tree_metric
        Kinodynamic planners (``control-*``): see :class:`~nhplan.PlannerConfig`.

    Returns
    -------
    Result
        ``status`` says how planning ended; invalid start/goal is a status, not an exception.

    Raises
    ------
    InputError
        Unknown planner or metric, a setting the planner does not honour, missing
        start/goal/vehicle, bad numbers.

    Examples
    --------
    >>> import nhplan
    >>> world = nhplan.load_world("maps/parallel_parking.yaml")
    >>> r = nhplan.plan(world, seed=1, time_limit=5.0, workers=2)
    >>> r.status.value, r.planner, r.stats["returned_member"] in ("hybrid-astar", "aorrtc")
    ('exact', 'portfolio', True)
    """
    from nhplan.planning.planner import Planner

    config = PlannerConfig(
        planner=planner,
        metric=metric,
        time_limit=time_limit,
        seed=seed,
        resolution=resolution,
        margin=margin,
        steer_reserve=steer_reserve,
        simplify=simplify,
        max_checks=max_checks,
        improve_checks=improve_checks,
        motion_validation=motion_validation,
        record_tree=record_tree,
        verbose=verbose,
        planner_options=planner_options or {},
        dynamics=dynamics,
        integrator=integrator,
        propagation_step=propagation_step,
        control_duration=control_duration,
        control_samples=control_samples,
        tree_metric=tree_metric,
        workers=workers,
    )
    return Planner(world, vehicle, config).plan(start, goal, goal_tolerance=goal_tolerance)
