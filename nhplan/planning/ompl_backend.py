"""The OMPL backend: the only module in nhplan that imports ``ompl``.

It receives a problem already moved to a local frame near the origin (see
:mod:`nhplan.planning.api`), builds the state space, the batch motion validator and the planner,
runs it under a termination condition that combines the wall-clock limit with a deterministic work
budget, and returns plain arrays (no OMPL object survives :func:`run`).
"""

from __future__ import annotations

import gc
import itertools
import math
import time
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from nhplan.planning.job import Job, Outcome
from nhplan.planning.steering import Piece, Steering, join

__all__ = ["Job", "Outcome", "run", "seed_rng"]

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


#: Planners that run several threads inside solve (see the termination condition in run()).
_THREADED = frozenset({"prm", "prmstar"})


class _Counters:
    """Work done by the checker during planning (the deterministic budget counts motions)."""

    def __init__(self) -> None:
        self.motions = 0
        self.states = 0  # single-state validity calls
        self.checker_calls = 0
        self.checked_states = 0
        self.checker_time = 0.0


_USED = [False]  # whether this process has built a planner (then OMPL's RNG exists)


def seed_rng(seed: int) -> bool:
    """Seed OMPL's global RNG; True if it took effect (only before any planner was built)."""
    if _USED[0]:
        return False
    ou.RNG.setSeed(int(seed))
    return int(ou.RNG.getSeed()) == int(seed)


def _make_space(job: Job) -> ob.StateSpace:
    radius = float(job.vehicle.min_turning_radius)
    if job.metric == "reeds_shepp":
        space = ob.ReedsSheppStateSpace(radius)
    elif job.metric == "dubins":
        space = ob.DubinsStateSpace(radius, False)
    else:
        space = ob.SE2StateSpace()
    b = job.world.bounds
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

    def __init__(self, si: Any, steering: Steering, checker: Any, step: float, c: _Counters):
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
        poses = piece.poses[1:]  # q0 is a tree state, already valid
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


def _make_planner(job: Job, si: Any) -> Any:
    planner = _PLANNERS[job.planner](si)
    opts = dict(job.planner_options)
    for key, value in opts.items():
        setter = "set" + "".join(part.capitalize() for part in key.split("_"))
        if not hasattr(planner, setter):
            from nhplan.errors import InputError

            raise InputError(f"{job.planner} has no option '{key}'", field="planner_options")
        getattr(planner, setter)(value)
    return planner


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


def run(job: Job, checker: Any) -> Outcome:
    """Plan ``job`` (local frame) with ``checker`` (``is_valid(states) -> bool[N]``)."""
    if job.verbose:
        ou.setLogLevel(ou.LOG_INFO)
    else:
        ou.noOutputHandler()  # this process is discarded after planning: nothing to restore
    _USED[0] = True
    c = _Counters()
    reach = max(b.rectangle.circumradius() for b in job.vehicle.bodies)
    steering = Steering(job.metric, float(job.vehicle.min_turning_radius or 1.0), reach)
    space = _make_space(job)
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
    validator = _BatchMotionValidator(si, steering, checker, job.resolution, c)
    if job.motion_validation == "batch":
        si.setMotionValidator(validator)
    else:
        # The baseline: OMPL's discrete motion validator calling the Python state checker once
        # per pose along OMPL's own interpolation (used by benchmarks to measure batching).
        si.setStateValidityCheckingResolution(job.resolution / space.getMaximumExtent())
    start = _make_state(space, job.start)
    goal = _make_state(space, job.goal)
    ss.setStartAndGoalStates(start, goal)
    planner = _make_planner(job, si)
    ss.setPlanner(planner)
    ss.setup()
    pdef = ss.getProblemDefinition()

    anytime_budget = job.improve_checks
    # RRT*, Informed RRT* and BIT* add their solution to the problem only when solve ends (and
    # the intermediate-solution callback is not bindable): their best cost tells when one exists.
    best = getattr(planner, "bestCost", None)
    t_start = time.perf_counter()
    first: dict[str, float] = {}
    stopped = ["planner"]

    polls = [0]

    def terminate() -> bool:
        polls[0] += 1
        now = time.perf_counter() - t_start
        if "time" not in first and (
            pdef.hasExactSolution() or (best is not None and math.isfinite(best().value()))
        ):
            first["time"] = now
            first["motions"] = c.motions
        if now >= job.time_limit:
            stopped[0] = "time"
            return True
        if job.max_checks is not None and c.motions >= job.max_checks:
            stopped[0] = "budget"
            return True
        if (
            anytime_budget is not None
            and "time" in first
            and c.motions - first["motions"] >= anytime_budget
        ):
            stopped[0] = "budget"
            return True
        return False

    if job.planner in _THREADED:
        # PRM/PRM* grow the roadmap in one thread while another looks for a solution; a Python
        # condition evaluated from those threads (or from OMPL's periodic checker thread) can
        # deadlock against the GIL.  They stop by the wall clock only (PRM also at its first
        # solution), with a condition that never calls back into Python.
        ptc = ob.timedPlannerTerminationCondition(job.time_limit)
    else:
        ptc = ob.PlannerTerminationCondition(terminate)
    status = ss.solve(ptc)
    planning_time = time.perf_counter() - t_start
    if job.planner in _THREADED:
        stopped[0] = "time" if planning_time >= job.time_limit else "planner"
    exact = status == ob.PlannerStatus.EXACT_SOLUTION
    approx = status == ob.PlannerStatus.APPROXIMATE_SOLUTION
    if exact and "time" not in first:
        first["time"] = planning_time
        first["motions"] = c.motions
    plan_motions = c.motions
    nv, ne, tree = _planner_size(planner, si, job.record_tree)

    states = np.zeros((0, 3))
    directions = np.zeros(0, dtype=np.int8)
    length, cusps = 0.0, 0
    simplify_time = 0.0
    first_length = float("nan")
    waypoints = 0
    simplified = False
    if exact or approx:
        path = ss.getSolutionPath()
        first_length = float(path.length())
        pts = [_xyz(path.getState(i)) for i in range(path.getStateCount())]
        if job.simplify and exact:
            t0 = time.perf_counter()
            simplifier = og.PathSimplifier(si)
            simplifier.simplifyMax(path)
            del simplifier
            short = [_xyz(path.getState(i)) for i in range(path.getStateCount())]
            # OMPL's simplifier can keep a motion the validator rejected (it only warns that the
            # path "may touch an invalid region"): re-check every motion, else keep the raw path.
            if all(validator.valid(a, b) for a, b in itertools.pairwise(short)):
                pts, simplified = short, True
            simplify_time = time.perf_counter() - t0
        del path
        waypoints = len(pts)
        pieces: list[Piece] = []
        step = min(0.05, job.resolution)
        for a, b in itertools.pairwise(pts):
            piece = steering.sample(a, b, step)
            if piece is None:  # cannot happen for a validated motion; leave a visible gap
                piece = Piece(np.vstack([a, b]), np.ones(2, dtype=np.int8), 0.0)
            pieces.append(piece)
        if pieces:
            states, directions, length, cusps = join(pieces)
        else:
            states = np.array(pts[:1])
            directions = np.ones(1, dtype=np.int8)
    stats = {
        "tree_vertices": nv,
        "tree_edges": ne,
        "waypoints": waypoints,
        "motion_checks": plan_motions,
        "motion_validation": job.motion_validation,
        "state_checks": c.states,
        "checker_calls": c.checker_calls,
        "checked_states": c.checked_states,
        "checker_time": c.checker_time,
        "checked_states_per_s": c.checked_states / c.checker_time if c.checker_time else 0.0,
        "checker_calls_per_s": c.checker_calls / planning_time if planning_time else 0.0,
        "first_solution_time": first.get("time"),
        "first_solution_motions": first.get("motions"),
        "first_solution_length": first_length if math.isfinite(first_length) else None,
        "stopped_by": stopped[0],
        "ptc_polls": polls[0],
        "simplify_time": simplify_time,
        "simplified": simplified,
        "ompl_seed": int(ou.RNG.getSeed()),
        "margin": job.margin,
        "resolution": job.resolution,
    }
    # Drop every OMPL reference before returning (nanobind reports leaks at exit otherwise).
    del ptc, planner, validator, start, goal, si, ss, space
    gc.collect()
    return Outcome(
        status="exact" if exact else ("approximate" if approx else "timeout"),
        states=states,
        directions=directions,
        length=length,
        cusps=cusps,
        planning_time=planning_time,
        stats=stats,
        tree=tree,
    )
