"""The public entry point :func:`plan`.

Frames.  The problem is moved to a local frame whose origin is the centre of the bounds before
any coordinate reaches OMPL or FCL, and the path is moved back afterwards, so worlds with
UTM-like coordinates (1e6 m) plan exactly as well as the same world at the origin.

Determinism.  OMPL's global RNG can be seeded only before the first planner or sampler of a
process exists.  Every plan therefore runs in a child process forked from the caller (which
never imports ompl itself): the child seeds the RNG first, builds the planner over the collision
checker (built once in the caller and inherited through the fork), plans and sends back plain
arrays.  The child leaves through ``os._exit`` without OMPL destructors at interpreter shutdown,
so no nanobind "leaked" lines are printed either.  Unseeded children seed from OMPL's clock.

Work budget.  A wall-clock limit stops anytime planners after a machine-dependent amount of
work, so a seeded run of an anytime planner (RRT*, Informed RRT*, BIT*, AORRTC) stops by a work
budget counted in motion checks: ``improve_checks`` more motion checks after the first exact
solution (default :data:`SEEDED_IMPROVE_CHECKS`), or ``max_checks`` in total.  The condition is
polled once per planner iteration, so a budget can be overrun by one iteration's checks - the same
overrun on every machine.  Seeded runs that end by the budget (``stats["stopped_by"] ==
"budget"``) or by the planner itself (RRT, RRT-Connect, KPIECE, FMT*, PRM at their first or only
solution) repeat exactly; a run that hits ``time_limit`` first (``"time"``) is valid but only as
reproducible as the machine's speed.  PRM and PRM* run several threads inside OMPL and cannot
take a Python termination condition (it deadlocks against the GIL): they stop by the wall clock
only, and their seeded runs are not guaranteed to repeat (in our runs PRM's did).
"""

from __future__ import annotations

import ctypes
import math
import multiprocessing as mp
import os
import pickle
import signal
import sys
import traceback
from dataclasses import replace
from typing import Any, cast

import numpy as np

from nhplan.collision.margin import motion_margin
from nhplan.errors import InputError, PlannerError
from nhplan.geometry import Pose
from nhplan.planning.job import Job, Outcome
from nhplan.planning.registry import (
    ANYTIME_PLANNERS,
    AUTO_PLANNERS,
    DEFAULT_PLANNER,
    METRICS,
    PLANNERS,
)
from nhplan.planning.result import Result, Status
from nhplan.vehicles import Car
from nhplan.vehicles import vehicle as make_vehicle
from nhplan.verify import verify
from nhplan.world import World

__all__ = ["SEEDED_IMPROVE_CHECKS", "default_margin", "plan"]

#: Motion checks an anytime planner may spend improving after its first exact solution, in a
#: seeded run that gives neither ``improve_checks`` nor ``max_checks``.
SEEDED_IMPROVE_CHECKS = 3000


def default_margin(vehicle: Car, resolution: float) -> float:
    """The footprint inflation (m) that makes checks every ``resolution`` metres conservative.

    :func:`nhplan.collision.motion_margin` (the farthest any footprint point can be from a
    checked position between two checks along a curvature-bounded curve) plus 1 mm.
    """
    return motion_margin(vehicle, resolution) + 1e-3


def _warm_up(metric: str) -> None:
    """Compile/load the steering kernels once in this process, so forked children inherit them."""
    if metric == "se2":
        return
    from nhplan.metrics.warmup import warm_up

    warm_up((metric,))


def _pose(value: Any, name: str) -> Pose:
    try:
        return Pose.of(value)
    except InputError as err:
        raise InputError(err.message, field=name) from None


_CHECKERS: dict[tuple[Any, ...], tuple[World, Any]] = {}


def _checker(world: World, key: World, vehicle: Car, margin: float) -> Any:
    """A collision checker for the local ``world``, cached per caller world, vehicle and margin.

    Built in the calling process, so forked planning processes inherit it for free and repeated
    plans on one world (seeds, planners, benchmarks) build the FCL model once.
    """
    from nhplan.collision import CollisionChecker

    k = (id(key), vehicle, round(margin, 12))
    hit = _CHECKERS.get(k)
    if hit is not None and hit[0] is key:
        return hit[1]
    if len(_CHECKERS) >= 8:
        _CHECKERS.pop(next(iter(_CHECKERS)))
    checker = CollisionChecker(world, cast(Any, vehicle), margin=margin)
    _CHECKERS[k] = (key, checker)  # holding ``key`` keeps its id unique while cached
    return checker


def _checker_for(job: Job, key: World, auto_margin: bool) -> tuple[Job, Any, str | None]:
    """The collision checker for ``job``, or the invalid start/goal status.

    With the automatic margin, a start or goal closer to an obstacle than the margin (but not
    touching it) shrinks margin and resolution together, keeping the guarantee.
    """
    ends = np.array([job.start, job.goal], dtype=float)
    checker = _checker(job.world, key, job.vehicle, job.margin)
    ok = np.asarray(checker.is_valid(ends), dtype=bool)
    if ok.all():
        return job, checker, None
    exact = _checker(job.world, key, job.vehicle, 0.0)
    ok0 = np.asarray(exact.is_valid(ends), dtype=bool)
    if not ok0[0]:
        return job, None, Status.INVALID_START.value
    if not ok0[1]:
        return job, None, Status.INVALID_GOAL.value
    if not auto_margin:
        return job, None, (Status.INVALID_START if not ok[0] else Status.INVALID_GOAL).value
    while job.margin > 2e-3:
        job = replace(job, margin=job.margin / 2, resolution=job.resolution / 2)
        checker = _checker(job.world, key, job.vehicle, job.margin)
        if np.asarray(checker.is_valid(ends), dtype=bool).all():
            return job, checker, None
    return replace(job, margin=0.0, resolution=min(job.resolution, 0.005)), exact, None


def _die_with_parent(parent_pid: int) -> None:
    """Ask Linux to kill this process when its parent dies (a killed CLI leaves no planner)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


def _child(conn: Any, job: Job, checker: Any, parent_pid: int) -> None:
    _die_with_parent(parent_pid)
    try:
        from nhplan.planning import ompl_backend

        seeded = True
        if job.seed is not None:
            seeded = ompl_backend.seed_rng(job.seed)
        outcome = ompl_backend.run(job, checker)
        outcome.stats["seed_applied"] = bool(seeded and job.seed is not None)
        conn.send_bytes(pickle.dumps(("ok", outcome)))
    except BaseException as err:  # report every failure to the parent
        detail = (type(err).__name__, str(err), traceback.format_exc())
        conn.send_bytes(pickle.dumps(("error", detail)))
    finally:
        conn.close()


def _run_inline(job: Job, checker: Any) -> Outcome:
    """Plan in this process (a daemonic process may not fork children, e.g. a Pool worker).

    The seed takes effect only if this process has not created an OMPL RNG yet.
    """
    from nhplan.planning import ompl_backend

    seeded = ompl_backend.seed_rng(job.seed) if job.seed is not None else False
    outcome = ompl_backend.run(job, checker)
    outcome.stats["seed_applied"] = bool(seeded)
    outcome.stats["isolated"] = False
    return outcome


def _run_isolated(job: Job, checker: Any) -> Outcome:
    if mp.current_process().daemon:
        return _run_inline(job, checker)
    method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
    ctx: Any = mp.get_context(method)
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(send, job, checker, os.getpid()), daemon=True)
    proc.start()
    send.close()
    # A watchdog: the child stops itself at the time limit; never wait forever for it.
    deadline = job.time_limit * 2.0 + 60.0
    try:
        if not recv.poll(deadline):
            proc.kill()
            proc.join()
            raise PlannerError(f"the planning process did not finish within {deadline:.0f} s")
        data = recv.recv_bytes()
    except EOFError:
        proc.join()
        raise PlannerError(f"the planning process died (exit code {proc.exitcode})") from None
    finally:
        recv.close()
    proc.join()
    kind, payload = pickle.loads(data)
    if kind == "error":
        name, message, tb = payload
        if name == "InputError":
            raise InputError(message)
        raise PlannerError(f"planning failed: {name}: {message}\n{tb}")
    return payload


def plan(
    world: World,
    vehicle: Car | str | None = None,
    start: Any = None,
    goal: Any = None,
    *,
    planner: str = DEFAULT_PLANNER,
    metric: str = "reeds_shepp",
    time_limit: float = 2.0,
    seed: int | None = None,
    resolution: float = 0.05,
    margin: float | None = None,
    simplify: bool = True,
    max_checks: int | None = None,
    improve_checks: int | None = None,
    record_tree: bool = False,
    verbose: bool = False,
    planner_options: dict[str, Any] | None = None,
    motion_validation: str = "batch",
) -> Result:
    """Plan a path for ``vehicle`` from ``start`` to ``goal`` in ``world``.

    Parameters
    ----------
    world
        Bounds and obstacles; its ``start``, ``goal`` and ``vehicle`` are the defaults.
    vehicle
        A :class:`~nhplan.vehicles.Car` or a preset name.
    start, goal
        Poses ``(x, y, yaw)`` of the rear-axle centre.
    planner
        A name from :data:`nhplan.planning.PLANNERS`; ``"auto"`` (the default) picks the
        measured best for the metric (:data:`~nhplan.planning.registry.AUTO_PLANNERS`), and
        ``Result.planner`` names the one used.
    metric
        ``"reeds_shepp"``, ``"dubins"`` or ``"se2"`` (see :data:`nhplan.planning.METRICS`).
    time_limit
        Wall-clock limit (s) for the planner's search.
    seed
        Seed for OMPL's RNG; the same seed and inputs give identical states.
    resolution
        Spacing (m) of the footprint checks along every motion.
    margin
        Footprint inflation (m) in the planner's collision checks; default
        :func:`default_margin`, which makes the checks at ``resolution`` conservative for the
        whole swept area, so the verifier at any finer resolution finds no contact.
    simplify
        Post-process an exact path with OMPL's ``PathSimplifier`` (shortcuts along the exact
        curves; every motion of the result is checked again, else the raw path is kept).
    max_checks
        Work budget: stop after this many motion checks in total.
    improve_checks
        Work budget after the first exact solution (anytime planners); see the module notes
        for the default of a seeded run.
    record_tree
        Return the planner's tree/roadmap edges in ``Result.tree``.
    verbose
        Show OMPL's progress log.
    planner_options
        OMPL planner settings by snake_case name, e.g. ``{"range": 2.0, "goal_bias": 0.1}``.

    motion_validation
        ``"batch"`` (default): every motion is sampled along nhplan's exact curve and all its
        poses are checked in one call; ``"per_state"``: OMPL's discrete validator calls the
        checker once per pose (the slow baseline the benchmark compares against).

    Returns
    -------
    Result
        ``status`` says how planning ended; invalid start/goal is a status, not an exception.

    Raises
    ------
    InputError
        Unknown planner or metric, missing start/goal/vehicle, bad numbers.
    """
    if not isinstance(world, World):
        raise InputError(f"expected a World, got {type(world).__name__}", field="world")
    if planner not in PLANNERS:
        raise InputError(
            f"unknown planner '{planner}' (known: {', '.join(PLANNERS)})", field="planner"
        )
    if metric not in METRICS:
        raise InputError(f"unknown metric '{metric}' (known: {', '.join(METRICS)})", field="metric")
    if planner == "auto":
        planner = AUTO_PLANNERS[metric]
    if planner == "aorrtc" and metric == "dubins":
        raise InputError(
            "aorrtc needs a symmetric metric (OMPL's AORRTC finds no neighbours with dubins)",
            field="planner",
        )
    veh = vehicle if vehicle is not None else world.vehicle
    if veh is None:
        raise InputError("no vehicle given and the world names none", field="vehicle")
    veh = make_vehicle(veh) if not isinstance(veh, Car) else veh
    s = _pose(start, "start") if start is not None else world.start
    g = _pose(goal, "goal") if goal is not None else world.goal
    if s is None:
        raise InputError("no start given and the world has none", field="start")
    if g is None:
        raise InputError("no goal given and the world has none", field="goal")
    for name, value in (("time_limit", time_limit), ("resolution", resolution)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"must be a positive number, got {value!r}", field=name)
    if seed is not None and (
        isinstance(seed, bool)
        or not isinstance(seed, (int, np.integer))
        or not 0 < int(seed) < 2**63
    ):
        raise InputError(f"must be a positive integer, got {seed!r}", field="seed")
    for name, budget in (("max_checks", max_checks), ("improve_checks", improve_checks)):
        if budget is not None and (not isinstance(budget, (int, np.integer)) or budget < 0):
            raise InputError(f"must be a non-negative integer, got {budget!r}", field=name)
    if planner == "hybrid-astar":
        if metric != "reeds_shepp":
            raise InputError("hybrid-astar plans with reeds_shepp only", field="metric")
        from nhplan.planning.hybrid_astar import hybrid_astar_plan

        _warm_up(metric)  # compile time is not planning time
        return hybrid_astar_plan(
            world, veh, s, g, time_limit=float(time_limit), seed=seed, record_tree=record_tree
        )
    if motion_validation not in ("batch", "per_state"):
        raise InputError(
            f"must be 'batch' or 'per_state', got {motion_validation!r}", field="motion_validation"
        )
    m = default_margin(veh, float(resolution)) if margin is None else float(margin)
    if not (math.isfinite(m) and m >= 0):
        raise InputError(f"must be >= 0, got {margin!r}", field="margin")
    if (
        seed is not None
        and planner in ANYTIME_PLANNERS
        and improve_checks is None
        and (max_checks is None)
    ):
        improve_checks = SEEDED_IMPROVE_CHECKS

    cx, cy = world.bounds.center
    local = world.translated(-cx, -cy)
    ls = (s.x - cx, s.y - cy, s.yaw)
    lg = (g.x - cx, g.y - cy, g.yaw)
    job = Job(
        world=local,
        vehicle=veh,
        start=ls,
        goal=lg,
        planner=planner,
        metric=metric,
        time_limit=float(time_limit),
        seed=None if seed is None else int(seed),
        resolution=float(resolution),
        margin=m,
        simplify=bool(simplify),
        max_checks=None if max_checks is None else int(max_checks),
        improve_checks=None if improve_checks is None else int(improve_checks),
        record_tree=bool(record_tree),
        verbose=bool(verbose),
        planner_options=dict(planner_options or {}),
        motion_validation=motion_validation,
    )
    _warm_up(metric)
    job, checker, invalid = _checker_for(job, world, margin is None)
    if invalid is not None:
        outcome = Outcome(
            status=invalid,
            states=np.zeros((0, 3)),
            directions=np.zeros(0, dtype=np.int8),
            length=0.0,
            cusps=0,
            planning_time=0.0,
            stats={"margin": job.margin, "resolution": job.resolution},
        )
    else:
        outcome = _run_isolated(job, checker)
    return _result(outcome, world, veh, s, g, planner, metric, seed, (cx, cy))


def _result(
    outcome: Any,
    world: World,
    veh: Car,
    s: Pose,
    g: Pose,
    planner: str,
    metric: str,
    seed: int | None,
    offset: tuple[float, float],
) -> Result:
    states = np.asarray(outcome.states, dtype=float).reshape(-1, 3).copy()
    status = Status(outcome.status)
    if len(states):
        states[:, 0] += offset[0]
        states[:, 1] += offset[1]
        states[0] = s.as_array()
        if status is Status.EXACT:
            states[-1] = g.as_array()
    tree = None
    if outcome.tree is not None:
        tree = np.asarray(outcome.tree, dtype=float).copy()
        tree[..., 0] += offset[0]
        tree[..., 1] += offset[1]
    verification = None
    if len(states):
        verification = verify(states, outcome.directions, world, veh, s, g)
    return Result(
        status=status,
        states=states,
        directions=np.asarray(outcome.directions, dtype=np.int8),
        length=float(outcome.length),
        cusps=int(outcome.cusps),
        planning_time=float(outcome.planning_time),
        planner=planner,
        metric=metric,
        seed=None if seed is None else int(seed),
        world=world,
        vehicle=veh,
        start=s,
        goal=g,
        stats=dict(outcome.stats),
        verification=verification,
        tree=tree,
    )
