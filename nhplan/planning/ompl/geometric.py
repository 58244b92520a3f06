"""OMPL's geometric planners behind nhplan's backend contract (the only module importing ompl).

It receives a problem already moved to a local frame near the origin, builds the state space,
the batch motion validator and the planner, runs it under a termination condition that combines
the deadline with a deterministic work budget, and returns plain data (no OMPL object survives
:meth:`OmplGeometric.solve`).

Work budget.  A wall-clock limit stops anytime planners after a machine-dependent amount of
work, so a seeded run of an anytime planner (RRT*, Informed RRT*, BIT*, AORRTC) stops by a work
budget counted in motion checks: ``improve_checks`` more motion checks after the first exact
solution (default :data:`SEEDED_IMPROVE_CHECKS`), or ``max_checks`` in total.  The condition is
polled once per planner iteration, so a budget can be overrun by one iteration's checks - the
same overrun on every machine.  Seeded runs that end by the budget (``stats["stopped_by"] ==
"budget"``) or by the planner itself (RRT, RRT-Connect, KPIECE, FMT*, PRM at their first or only
solution) repeat exactly; a run that hits the time limit first (``"time"``) is valid but only as
reproducible as the machine's speed.  PRM and PRM* run several threads inside OMPL and cannot
take a Python termination condition (it deadlocks against the GIL): they stop by the wall clock
only, and their seeded runs are not guaranteed to repeat.

Statuses.  ``exact`` and ``approximate`` as OMPL reports them; without a path, ``timeout`` when
the time limit stopped the planner and ``no_solution`` when it stopped by itself (FMT*'s one
batch) or by ``max_checks``.
"""

from __future__ import annotations

import itertools
import math
import time
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from nhplan.collision.margin import motion_margin, rigid_corners
from nhplan.errors import InputError
from nhplan.planning.backend import CheckerSource, Outcome, ValidityChecker
from nhplan.planning.problem import PlannerConfig, Problem
from nhplan.planning.steering import Steering
from nhplan.trajectory import Trajectory
from nhplan.vehicles import VehicleModel

__all__ = ["BACKEND", "DEFAULT_RESOLUTION", "SEEDED_IMPROVE_CHECKS", "OmplGeometric", "seed_rng"]

#: Motion checks an anytime planner may spend improving after its first exact solution, in a
#: seeded run that gives neither ``improve_checks`` nor ``max_checks``.
SEEDED_IMPROVE_CHECKS = 3000
#: Default spacing (m) of the footprint checks along every motion.
DEFAULT_RESOLUTION = 0.05

_PLANNERS: dict[str, Any] = {
    "rrt": og.RRT,
    "rrtconnect": og.RRTConnect,
    "rrtstar": og.RRTstar,
    "informed_rrtstar": og.InformedRRTstar,
    "prm": og.PRM,
    "prmstar": og.PRMstar,
    "bitstar": og.BITstar,
    "fmt": og.FMT,
    "kpiece": og.KPIECE1,
    "aorrtc": og.AORRTC,
}
_ANYTIME = frozenset({"rrtstar", "informed_rrtstar", "prmstar", "bitstar", "aorrtc"})

#: Planners that run several threads inside solve (see the termination condition in solve()).
_THREADED = frozenset({"prm", "prmstar"})


class _Counters:
    """Work done by the checker during planning (the deterministic budget counts motions)."""

    def __init__(self) -> None:
        self.motions = 0
        self.states = 0  # single-state validity calls
        self.checker_calls = 0
        self.checked_states = 0
        self.checker_time = 0.0


def seed_rng(seed: int) -> bool:
    """Seed OMPL's global RNG with a non-negative ``seed``; True if it took effect.

    OMPL takes only positive seeds, so ``seed`` maps to ``seed + 1``.  Seeding works only
    before the first planner or sampler of the process exists (OMPL then ignores it).

    Examples
    --------
    In a fresh process, as each forked planning child is (so this example does not touch the
    RNG of the process running it):

    >>> import time
    >>> from nhplan.planning.backend import Outcome
    >>> from nhplan.planning.isolation import run_isolated
    >>> from nhplan.trajectory import Trajectory
    >>> def child() -> Outcome:
    ...     return Outcome("exact", Trajectory.empty(), 0.0, {"seeded": seed_rng(0)})
    >>> run_isolated(child, time.perf_counter() + 10).stats["seeded"]
    True
    """
    wanted = int(seed) + 1
    ou.RNG.setSeed(wanted)
    return int(ou.RNG.getSeed()) == wanted


def _make_space(problem: Problem, metric: str) -> ob.StateSpace:
    radius = float(problem.vehicle.min_turning_radius)
    if metric == "reeds_shepp":
        space = ob.ReedsSheppStateSpace(radius)
    elif metric == "dubins":
        space = ob.DubinsStateSpace(radius, False)
    else:
        space = ob.SE2StateSpace()
    b = problem.world.bounds
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, b.xmin)
    bounds.setHigh(0, b.xmax)
    bounds.setLow(1, b.ymin)
    bounds.setHigh(1, b.ymax)
    space.setBounds(bounds)
    return space


def _xyz(s: Any) -> np.ndarray:
    return np.array([s.getX(), s.getY(), s.getYaw()])


def _make_state(space: ob.StateSpace, q: tuple[float, float, float]) -> Any:
    s = space.allocState()
    s.setX(float(q[0]))
    s.setY(float(q[1]))
    s.setYaw(float(q[2]))
    return s


class _BatchMotionValidator(ob.MotionValidator):
    """Checks a motion by sampling the exact curve and testing all poses in one batch call."""

    def __init__(
        self, si: Any, steering: Steering, checker: ValidityChecker, step: float, c: _Counters
    ) -> None:
        super().__init__(si)
        self._steering = steering
        self._checker = checker
        self._step = step
        self._c = c

    def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802 - OMPL's name
        self._c.motions += 1
        return self.valid(_xyz(s1), _xyz(s2))

    def valid(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        """Whether the exact curve ``q0 -> q1`` is free at every sampled pose (q0 excluded)."""
        c = self._c
        piece = self._steering.sample(q0, q1, self._step)
        if piece is None:
            return False
        poses = piece.states[1:]  # q0 is a tree state, already valid
        if len(poses) == 0:
            return True  # q1 == q0
        t0 = time.perf_counter()
        if len(poses) > 24:
            # coarse pass first: most rejected motions are rejected cheaply
            coarse = poses[::8]
            c.checker_calls += 1
            c.checked_states += len(coarse)
            if not bool(np.all(self._checker.is_valid(coarse))):
                c.checker_time += time.perf_counter() - t0
                return False
            mask = np.ones(len(poses), dtype=bool)
            mask[::8] = False
            poses = poses[mask]
        c.checker_calls += 1
        c.checked_states += len(poses)
        ok = bool(np.all(self._checker.is_valid(poses)))
        c.checker_time += time.perf_counter() - t0
        return ok


def _make_planner(name: str, options: dict[str, Any], si: Any) -> Any:
    cls = _PLANNERS[name]
    for key in options:  # on the class: an AORRTC destroyed before its set-up segfaults
        setter = "set" + "".join(part.capitalize() for part in key.split("_"))
        if not hasattr(cls, setter):
            known = sorted(
                "_".join(p.lower() for p in _split_camel(a[3:]))
                for a in dir(cls)
                if a.startswith("set") and len(a) > 3 and a[3].isupper()
            )
            raise InputError(
                f"{name} has no option '{key}' (known: {', '.join(known)})",
                field=f"planner_options.{key}",
            )
    planner = cls(si)
    for key, value in options.items():
        setter = "set" + "".join(part.capitalize() for part in key.split("_"))
        try:
            getattr(planner, setter)(value)
        except (TypeError, ValueError) as err:
            raise InputError(f"{name}: {err}", field=f"planner_options.{key}") from None
    return planner


def _split_camel(text: str) -> list[str]:
    parts: list[str] = []
    for ch in text:
        if ch.isupper() or not parts:
            parts.append(ch)
        else:
            parts[-1] += ch
    return parts


def _planner_size(planner: Any, si: Any, record_tree: bool) -> tuple[int, int, np.ndarray | None]:
    pd = ob.PlannerData(si)
    planner.getPlannerData(pd)
    nv, ne = int(pd.numVertices()), int(pd.numEdges())
    tree = None
    if record_tree:
        xy = np.empty((nv, 2))
        for i in range(nv):
            st = pd.getVertex(i).getState()
            xy[i] = (st.getX(), st.getY())
        edges = []
        for i in range(nv):
            for j in pd.getEdges(i):
                edges.append((xy[i], xy[int(j)]))
        tree = np.array(edges, dtype=float).reshape(-1, 2, 2)
    del pd
    return nv, ne, tree


class OmplGeometric:
    """The OMPL geometric planners (RRT, RRT-Connect, RRT*, BIT*, ...) as one backend.

    Examples
    --------
    >>> from nhplan.planning import SPECS
    >>> isinstance(SPECS["rrtconnect"].load(), OmplGeometric), SPECS["rrtconnect"].isolated
    (True, True)
    """

    def margins(self, vehicle: VehicleModel, config: PlannerConfig) -> tuple[float, ...]:
        """The footprint margin of its checks: the required clearance plus the motion margin
        that makes checks every ``resolution`` metres cover the swept area (plus 1 mm).

        Examples
        --------
        >>> from nhplan import PlannerConfig, vehicle
        >>> from nhplan.collision import motion_margin
        >>> car, config = vehicle("car"), PlannerConfig(resolution=0.1, margin=0.2)
        >>> (m,) = OmplGeometric().margins(car, config)
        >>> round(m - 0.2 - motion_margin(car, 0.1), 12)
        0.001
        """
        resolution = config.resolution or DEFAULT_RESOLUTION
        return ((config.margin or 0.0) + motion_margin(vehicle, resolution) + 1e-3,)

    def solve(
        self,
        problem: Problem,
        checkers: CheckerSource,
        config: PlannerConfig,
        deadline: float,
    ) -> Outcome:
        """Plan ``problem`` (local frame) with the OMPL planner ``config.planner``.

        Examples
        --------
        Called through a :class:`nhplan.Planner`, which runs it in a forked child (so this
        process never builds an OMPL planner):

        >>> import nhplan
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> planner = nhplan.Planner(world, "car", planner="rrtconnect", seed=1, simplify=False)
        >>> result = planner.plan((3, 5, 0), (12, 5, 0))
        >>> result.status.value, result.feasible, result.stats["isolated"]
        ('exact', True, True)
        """
        t_begin = time.perf_counter()
        if config.verbose:
            ou.setLogLevel(ou.LOG_INFO)
        else:
            ou.noOutputHandler()  # this process is discarded after planning: nothing to restore
        seed_applied = seed_rng(config.seed) if config.seed is not None else False
        checker = checkers.checker(self.margins(problem.vehicle, config)[0])
        name = config.planner
        metric = config.metric or "reeds_shepp"
        resolution = config.resolution or DEFAULT_RESOLUTION
        simplify = True if config.simplify is None else config.simplify
        improve_checks = config.improve_checks
        if (config.seed is not None and name in _ANYTIME and improve_checks is None
                and config.max_checks is None):
            improve_checks = SEEDED_IMPROVE_CHECKS
        c = _Counters()
        reach = float(np.max(np.hypot(*rigid_corners(problem.vehicle).T)))
        steering = Steering(metric, float(problem.vehicle.min_turning_radius or 1.0), reach)
        space = _make_space(problem, metric)
        ss = og.SimpleSetup(space)
        si = ss.getSpaceInformation()

        single = getattr(checker, "is_state_valid", None)

        def state_valid(s: Any) -> bool:
            c.states += 1
            t0 = time.perf_counter()
            q = _xyz(s)
            ok = bool(single(q)) if single is not None else bool(checker.is_valid(q[None, :])[0])
            c.checker_calls += 1
            c.checked_states += 1
            c.checker_time += time.perf_counter() - t0
            return ok

        ss.setStateValidityChecker(state_valid)
        validator = _BatchMotionValidator(si, steering, checker, resolution, c)
        if (config.motion_validation or "batch") == "batch":
            si.setMotionValidator(validator)
        else:
            # The baseline: OMPL's discrete motion validator calling the Python state checker
            # once per pose along OMPL's own interpolation (benchmarks measure batching by it).
            si.setStateValidityCheckingResolution(resolution / space.getMaximumExtent())
        start = _make_state(space, tuple(problem.start.as_array()))
        goal = _make_state(space, tuple(problem.goal.pose.as_array()))
        ss.setStartAndGoalStates(start, goal)
        planner = _make_planner(name, dict(config.planner_options), si)
        ss.setPlanner(planner)
        ss.setup()
        pdef = ss.getProblemDefinition()

        # RRT*, Informed RRT* and BIT* add their solution to the problem only when solve ends
        # (the intermediate-solution callback is not bindable): their best cost tells when one
        # exists.
        best = getattr(planner, "bestCost", None)
        t_start = time.perf_counter()
        setup_time = t_start - t_begin
        first: dict[str, float] = {}
        stopped = ["planner"]
        polls = [0]

        def terminate() -> bool:
            polls[0] += 1
            now = time.perf_counter()
            if "time" not in first and (
                pdef.hasExactSolution() or (best is not None and math.isfinite(best().value()))
            ):
                first["time"] = now - t_begin
                first["motions"] = c.motions
            if now >= deadline:
                stopped[0] = "time"
                return True
            if config.max_checks is not None and c.motions >= config.max_checks:
                stopped[0] = "budget"
                return True
            if (
                improve_checks is not None
                and "time" in first
                and c.motions - first["motions"] >= improve_checks
            ):
                stopped[0] = "budget"
                return True
            return False

        if name in _THREADED:
            # PRM/PRM* grow the roadmap in one thread while another looks for a solution; a
            # Python condition evaluated from those threads (or from OMPL's periodic checker
            # thread) can deadlock against the GIL.  They stop by the wall clock only (PRM also
            # at its first solution), with a condition that never calls back into Python.
            ptc = ob.timedPlannerTerminationCondition(max(0.0, deadline - time.perf_counter()))
        else:
            ptc = ob.PlannerTerminationCondition(terminate)
        status = ss.solve(ptc)
        t_searched = time.perf_counter()
        if name in _THREADED:
            stopped[0] = "time" if t_searched >= deadline else "planner"
        exact = status == ob.PlannerStatus.EXACT_SOLUTION
        approx = status == ob.PlannerStatus.APPROXIMATE_SOLUTION
        if exact and "time" not in first:
            first["time"] = t_searched - t_begin
            first["motions"] = c.motions
        plan_motions = c.motions
        nv, ne, tree = _planner_size(planner, si, config.record_tree)

        traj = Trajectory.empty()
        first_length = math.nan
        waypoints = 0
        simplified = False
        t_polish = time.perf_counter()
        if exact or approx:
            path = ss.getSolutionPath()
            first_length = float(path.length())
            pts = [_xyz(path.getState(i)) for i in range(path.getStateCount())]
            remaining = deadline - time.perf_counter()
            if simplify and exact and remaining > 0:
                simplifier = og.PathSimplifier(si)
                # simplifyMax(path) is simplify(path, a condition that never fires): a fixed
                # amount of work (deterministic).  The same passes stopped by the deadline do the
                # same work whenever it is met, and keep time_limit a bound on the whole call.
                polish_ptc = ob.timedPlannerTerminationCondition(remaining)
                simplifier.simplify(path, polish_ptc, False)  # not one pass past the deadline
                del simplifier, polish_ptc
                if time.perf_counter() >= deadline:
                    stopped[0] = "time"
                short = [_xyz(path.getState(i)) for i in range(path.getStateCount())]
                # OMPL's simplifier can keep a motion the validator rejected (it only warns that
                # the path "may touch an invalid region"): re-check every motion, else keep the
                # raw path.
                if all(validator.valid(a, b) for a, b in itertools.pairwise(short)):
                    pts, simplified = short, True
            del path
            waypoints = len(pts)
            pieces: list[Trajectory] = []
            step = min(0.05, resolution)
            for a, b in itertools.pairwise(pts):
                piece = steering.sample(a, b, step)
                if piece is None:  # cannot happen for a validated motion; leave a visible gap
                    piece = Trajectory.of(np.vstack([a, b]))
                pieces.append(piece)
            traj = Trajectory.join(pieces) if pieces else Trajectory.of(np.array(pts[:1]))
        t_end = time.perf_counter()
        planning_time = t_end - t_begin
        if exact:
            status_value = "exact"
        elif approx:
            status_value = "approximate"
        else:
            status_value = "timeout" if stopped[0] == "time" else "no_solution"
        stats = {
            "setup_time": setup_time,
            "search_time": t_searched - t_start,
            "first_solution_time": first.get("time"),
            "polish_time": t_end - t_polish,
            "first_solution_length": first_length if math.isfinite(first_length) else None,
            "stopped_by": stopped[0],
            "iterations": polls[0],
            "tree_vertices": nv,
            "tree_edges": ne,
            "waypoints": waypoints,
            "motion_checks": plan_motions,
            "first_solution_motions": first.get("motions"),
            "motion_validation": config.motion_validation or "batch",
            "state_checks": c.states,
            "checker_calls": c.checker_calls,
            "checked_states": c.checked_states,
            "checker_time": c.checker_time,
            "checked_states_per_s": c.checked_states / c.checker_time if c.checker_time else 0.0,
            "simplified": simplified,
            "ompl_seed": int(ou.RNG.getSeed()),
            "seed_applied": bool(seed_applied),
            "margin": checker.margin,
            "resolution": resolution,
        }
        # Drop every OMPL reference before returning (nanobind reports leaks at exit otherwise;
        # an inline run collects the cycles afterwards, a forked child never shuts down).
        del ptc, terminate, planner, validator, start, goal, si, ss, space
        pdef = None  # the closure above held it
        return Outcome(status_value, traj, planning_time, stats, tree)


#: The backend object the registry names.
BACKEND = OmplGeometric()
