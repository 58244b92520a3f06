"""OMPL's control planners (RRT, EST, KPIECE) with nhplan's propagator, checker and goal region.

The state space is OMPL's SE(2), Dubins or Reeds-Shepp space (``tree_metric``: the distance
the planner's nearest-neighbour queries use), compounded with a real vector ``(v, steer)`` for
the second-order car.  OMPL calls the Python propagator once per step of ``dt`` (the compiled
chunk kernel of :mod:`nhplan.dynamics` with one step, or the closed-form arc for ``exact``)
and the checker once per propagated state (inflated for the step, see
:mod:`nhplan.planning.kinodynamic.setup`).  ``control_samples`` is refused:
OMPL 2.0.1 cannot build a ``SimpleDirectedControlSampler(si, k)`` from Python, so these
planners sample one control per extension (``control-sst`` samples k).  The goal is a
Python ``GoalRegion`` whose distance is the largest of position, heading (and, second-order
car, speed) errors relative to their tolerances.

Each call runs in a forked child (``isolated``): OMPL's RNG is seeded once per process.  The
path's controls are integrated again from the start by
:func:`~nhplan.planning.kinodynamic.setup.trajectory_of`, the same for every kinodynamic
planner.
"""

from __future__ import annotations

import gc
import math
import time
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import control as oc
from ompl import util as ou

from nhplan.dynamics import exact_flow, get_integrator
from nhplan.dynamics.integrators import exact_step
from nhplan.errors import InputError
from nhplan.geometry import wrap_angle
from nhplan.planning.backend import CheckerSource, Outcome
from nhplan.planning.kinodynamic.setup import (
    DEFAULT_RESOLUTION,
    Edge,
    KinoSetup,
    build_setup,
    kinodynamic_margins,
    trajectory_of,
)
from nhplan.planning.ompl.geometric import seed_rng
from nhplan.planning.problem import PlannerConfig, Problem
from nhplan.trajectory import Trajectory
from nhplan.vehicles import VehicleModel

__all__ = ["BACKEND", "DEFAULT_RESOLUTION", "OmplControl"]

_PLANNERS: dict[str, Any] = {
    "control-rrt": oc.RRT,
    "control-est": oc.EST,
    "control-kpiece": oc.KPIECE1,
}


def _pose_space(metric: str, radius: float) -> Any:
    if metric == "reeds_shepp":
        return ob.ReedsSheppStateSpace(radius)
    if metric == "dubins":
        return ob.DubinsStateSpace(radius, False)
    return ob.SE2StateSpace()


def _make_space(ks: KinoSetup) -> tuple[Any, Any]:
    """The state space and its pose part (the same object for the kinematic car)."""
    pose = _pose_space(ks.tree_metric, float(ks.model.min_turning_radius))
    x0, y0, x1, y1 = ks.bounds
    b = ob.RealVectorBounds(2)
    b.setLow(0, x0)
    b.setHigh(0, x1)
    b.setLow(1, y0)
    b.setHigh(1, y1)
    pose.setBounds(b)
    if len(ks.start) == 3:
        return pose, pose
    rates = ob.RealVectorStateSpace(2)
    rb = ob.RealVectorBounds(2)
    for i in range(2):
        rb.setLow(i, float(ks.model.state_low[3 + i]))
        rb.setHigh(i, float(ks.model.state_high[3 + i]))
    rates.setBounds(rb)
    space = ob.CompoundStateSpace()
    space.addSubspace(pose, 1.0)
    space.addSubspace(rates, 1.0)
    return space, pose


class _Io:
    """Reads and writes nhplan state vectors from/to OMPL states of either space."""

    def __init__(self, n: int) -> None:
        self.n = n

    def get(self, s: Any) -> np.ndarray:
        if self.n == 3:
            return np.array([s.getX(), s.getY(), s.getYaw()])
        p, r = s[0], s[1]
        return np.array([p.getX(), p.getY(), p.getYaw(), r[0], r[1]])

    def set(self, s: Any, x: np.ndarray) -> None:
        if self.n == 3:
            s.setX(float(x[0]))
            s.setY(float(x[1]))
            s.setYaw(float(x[2]))
            return
        p, r = s[0], s[1]
        p.setX(float(x[0]))
        p.setY(float(x[1]))
        p.setYaw(float(x[2]))
        r[0] = float(x[3])
        r[1] = float(x[4])


class _Goal(ob.GoalRegion):
    """Position, heading (and speed) tolerances; distance 1 is the region's edge."""

    def __init__(self, si: Any, ks: KinoSetup, io: _Io) -> None:
        super().__init__(si)
        self._ks = ks
        self._io = io
        self.setThreshold(1.0)

    def distanceGoal(self, state: Any) -> float:  # noqa: N802 - OMPL's name
        x = self._io.get(state)
        g = self._ks.goal_pose
        d = max(math.hypot(x[0] - g[0], x[1] - g[1]) / self._ks.position_tolerance,
                abs(float(wrap_angle(x[2] - g[2]))) / self._ks.heading_tolerance)
        if len(x) > 3:
            d = max(d, abs(x[3]) / self._ks.goal_speed)
        return float(d)


class OmplControl:
    """OMPL's control RRT, EST and KPIECE as one backend (``control-rrt`` ...).

    Examples
    --------
    The registry hands it out for every ``control-*`` planner it runs:

    >>> from nhplan.planning import SPECS
    >>> backend = SPECS["control-rrt"].load()
    >>> type(backend).__name__, SPECS["control-kpiece"].load() is backend
    ('OmplControl', True)
    """

    def margins(self, vehicle: VehicleModel, config: PlannerConfig) -> tuple[float, ...]:
        """The footprint margin of the checks: clearance plus the step's motion margin.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> m0 = OmplControl().margins(vehicle("car"), PlannerConfig())[0]
        >>> m1 = OmplControl().margins(vehicle("car"), PlannerConfig(margin=0.2))[0]
        >>> 0 < m0 < 0.1, round(m1 - m0, 9)
        (True, 0.2)
        """
        return kinodynamic_margins(vehicle, config)

    def solve(self, problem: Problem, checkers: CheckerSource, config: PlannerConfig,
              deadline: float) -> Outcome:
        """Plan ``problem`` (local frame) with ``config.planner`` until the first solution.

        Examples
        --------
        ``nhplan.plan`` calls it in a forked child (``isolated``); a 4 m drive in an empty
        world with a loose goal takes OMPL's control RRT well under the limit:

        >>> import nhplan
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> r = nhplan.plan(world, "car", start=(2, 5, 0), goal=(6, 5, 0),
        ...                 planner="control-rrt", seed=1, time_limit=2.0,
        ...                 goal_tolerance=(1.0, 0.5))
        >>> r.status.value, r.feasible, r.stats["stopped_by"]
        ('exact', True, 'planner')
        >>> r.trajectory.controls.shape[1], r.stats["kinodynamic"]["control_names"]
        (2, ['v', 'steer'])
        """
        t_begin = time.perf_counter()
        if config.verbose:
            ou.setLogLevel(ou.LOG_INFO)
        else:
            ou.noOutputHandler()
        seed_applied = seed_rng(config.seed) if config.seed is not None else False
        ks = build_setup(problem, checkers, config, default_samples=1)
        opts = dict(config.planner_options)
        model: Any = ks.model
        n = len(ks.start)
        io = _Io(n)
        space, _ = _make_space(ks)
        cspace = oc.RealVectorControlSpace(space, 2)
        cb = ob.RealVectorBounds(2)
        for i in range(2):
            cb.setLow(i, float(model.low[i]))
            cb.setHigh(i, float(model.high[i]))
        cspace.setBounds(cb)
        ss = oc.SimpleSetup(cspace)
        si = ss.getSpaceInformation()
        counts = {"propagations": 0, "checks": 0, "prop_time": 0.0, "check_time": 0.0}
        step_fn = get_integrator(ks.method)
        kernel = None
        if step_fn is not exact_step:
            from nhplan.dynamics._kernels import chunk_kernel

            kernel = chunk_kernel(model, step_fn)
        buf_x = np.zeros((1, n))
        buf_u = np.zeros((1, 2))
        left = np.zeros(1)

        def propagate(start: Any, control: Any, duration: float, result: Any) -> None:
            t0 = time.perf_counter()
            counts["propagations"] += 1
            buf_x[0] = io.get(start)
            buf_u[0, 0], buf_u[0, 1] = control[0], control[1]
            if kernel is not None:
                left[0] = duration
                x = kernel(buf_x, buf_u, left, duration, 1)[0, 0]
            elif step_fn is exact_step:
                x = exact_flow(model, buf_x, buf_u, np.array([[duration]]))[0, 0]
            else:
                x = model.saturate(step_fn(model, buf_x, buf_u, duration))[0]
            x = x.copy()
            x[2] = float(wrap_angle(x[2]))
            io.set(result, x)
            counts["prop_time"] += time.perf_counter() - t0

        single = getattr(ks.checker, "is_state_valid", None)

        def valid(s: Any) -> bool:
            t0 = time.perf_counter()
            counts["checks"] += 1
            x = io.get(s)
            ok = bool(single(x[:3])) if single is not None else bool(
                ks.checker.is_valid(x[None, :3])[0])
            counts["check_time"] += time.perf_counter() - t0
            return ok

        ss.setStatePropagator(propagate)
        ss.setStateValidityChecker(valid)
        si.setPropagationStepSize(ks.dt)
        si.setMinMaxControlDuration(ks.duration[0], ks.duration[1])
        k = ks.samples  # 1: OMPL 2.0.1 cannot build SimpleDirectedControlSampler(si, k)
        start = space.allocState()
        io.set(start, ks.start)
        ss.setStartState(start)
        goal = _Goal(si, ks, io)
        ss.setGoal(goal)
        planner = _PLANNERS[config.planner](si)
        if "goal_bias" in opts:
            if not hasattr(planner, "setGoalBias"):
                raise InputError(f"{config.planner} has no option 'goal_bias'",
                                 field="planner_options.goal_bias")
            planner.setGoalBias(float(opts["goal_bias"]))
        ss.setPlanner(planner)
        ss.setup()
        pdef = ss.getProblemDefinition()
        t_start = time.perf_counter()
        first: dict[str, float] = {}
        stopped = ["planner"]

        def terminate() -> bool:
            if time.perf_counter() >= deadline:
                stopped[0] = "time"
                return True
            return bool(pdef.hasExactSolution())

        ptc = ob.PlannerTerminationCondition(terminate)
        status = ss.solve(ptc)
        t_searched = time.perf_counter()
        exact = status == ob.PlannerStatus.EXACT_SOLUTION
        traj = Trajectory.empty()
        stats: dict[str, Any] = {}
        pd = ob.PlannerData(si)
        planner.getPlannerData(pd)
        nv = int(pd.numVertices())
        del pd
        edges: list[Edge] = []
        if exact:
            first["time"] = t_searched - t_begin
            path = ss.getSolutionPath()
            for i in range(path.getControlCount()):
                c = path.getControl(i)
                edges.append(Edge(np.array([c[0], c[1]]), float(path.getControlDuration(i))))
            del path
            traj, full = trajectory_of(ks, edges)
            info = ks.info(edges)
            info["dynamic_states"] = full
            stats["kinodynamic"] = info
        t_end = time.perf_counter()
        steps_time = counts["prop_time"] + counts["check_time"]
        stats.update({
            "setup_time": t_start - t_begin,
            "search_time": t_searched - t_start,
            "first_solution_time": first.get("time"),
            "polish_time": t_end - t_searched,
            "first_solution_length": traj.length if exact else None,
            "stopped_by": stopped[0],
            "tree_vertices": nv,
            "propagations": counts["propagations"],
            "propagated_steps": counts["propagations"],
            "state_checks": counts["checks"],
            "propagation_time": steps_time,
            "steps_per_s": counts["propagations"] / steps_time if steps_time else 0.0,
            "ompl_seed": int(ou.RNG.getSeed()),
            "seed_applied": bool(seed_applied),
            "margin": ks.checker.margin,
            "resolution": ks.step_length,
            "control_samples": k,
            "tree_metric": ks.tree_metric,
        })
        status_value = "exact" if exact else ("timeout" if stopped[0] == "time" else "no_solution")
        del ptc, planner, goal, start, ss, si, cspace, space
        gc.collect()
        return Outcome(status_value, traj, t_end - t_begin, stats, None)


#: The backend object the registry names.
BACKEND = OmplControl()
