"""RRT with the exact Dubins or Reeds-Shepp curves as its controls (``dubins-rrt``, ``rs-rrt``).

The lecture's "use the Dubins curves as controls": each iteration draws a target pose (the
goal with probability ``goal_bias``), picks the node nearest to it in the curve metric (the
exact Dubins/Reeds-Shepp length from node to target, batched over the whole tree), follows the
shortest curve towards it for at most ``range`` metres, checks every pose along that piece in
one batched call (a coarse pass first) and keeps its free prefix as a new node.  From every new
node the curve to the goal pose itself is tried: when it is free the path ends exactly at the
goal.  Poses are checked ``resolution`` metres apart with the footprint inflated by
:func:`~nhplan.collision.margin.motion_margin`, so the curves between checks are free too.
Deterministic for a seed (numpy's ``default_rng``); it stops at the first solution.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.collision.margin import motion_margin
from nhplan.errors import InputError
from nhplan.planning.backend import CheckerSource, Outcome, ValidityChecker
from nhplan.planning.problem import PlannerConfig, Problem
from nhplan.trajectory import Trajectory, motion_lengths
from nhplan.vehicles import VehicleModel

__all__ = ["BACKEND", "DEFAULT_RESOLUTION", "CurveRRT"]

#: Default spacing (m) of the checks along every curve.
DEFAULT_RESOLUTION = 0.05

FloatArray = NDArray[np.float64]


def _opt(options: dict[str, Any], name: str, default: float) -> float:
    value = options.get(name, default)
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise InputError(f"must be a number, got {value!r}",
                         field=f"planner_options.{name}") from None
    if not (math.isfinite(f) and f >= 0):
        raise InputError(f"must be a finite number >= 0, got {value!r}",
                         field=f"planner_options.{name}")
    return f


def _free_prefix(checker: ValidityChecker, poses: FloatArray) -> int:
    """How many leading poses are free (all of them when the piece is free)."""
    if len(poses) == 0:
        return 0
    if len(poses) > 24:  # most rejected pieces are rejected by a coarse pass
        coarse = np.asarray(checker.is_valid(poses[::8]), dtype=bool)
        if coarse.all():
            ok = np.asarray(checker.is_valid(poses), dtype=bool)
        else:
            stop = 8 * int(np.argmin(coarse))
            ok = np.asarray(checker.is_valid(poses[: stop + 1]), dtype=bool)
    else:
        ok = np.asarray(checker.is_valid(poses), dtype=bool)
    return len(ok) if ok.all() else int(np.argmin(ok))


class CurveRRT:
    """The curve RRT backend; the metric (``dubins`` or ``reeds_shepp``) names the curves.

    Examples
    --------
    >>> import nhplan
    >>> r = nhplan.plan(nhplan.load_world("maps/open_field.yaml"), planner="rs-rrt", seed=1)
    >>> r.status.value, r.feasible
    ('exact', True)
    """

    def margins(self, vehicle: VehicleModel, config: PlannerConfig) -> tuple[float, ...]:
        """Clearance plus the motion margin of checks ``resolution`` metres apart (+1 mm).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> m0 = CurveRRT().margins(vehicle("car"), PlannerConfig())[0]
        >>> m1 = CurveRRT().margins(vehicle("car"), PlannerConfig(margin=0.2))[0]
        >>> 0 < m0 < 0.1, round(m1 - m0, 9)
        (True, 0.2)
        """
        step = config.resolution or DEFAULT_RESOLUTION
        return ((config.margin or 0.0) + motion_margin(vehicle, step) + 1e-3,)

    def solve(self, problem: Problem, checkers: CheckerSource, config: PlannerConfig,
              deadline: float) -> Outcome:
        """Grow the tree until the goal curve is free, the deadline or ``max_iterations``.

        Examples
        --------
        In an empty world the curve from the start to the goal is free at once:

        >>> import time
        >>> import nhplan
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0))
        >>> out = CurveRRT().solve(p, nhplan.Planner(world, "car"), PlannerConfig(seed=1),
        ...                        deadline=time.perf_counter() + 5.0)
        >>> out.status, round(out.trajectory.length, 6), out.trajectory.states[-1].tolist()
        ('exact', 6.0, [8.0, 5.0, 0.0])
        """
        from nhplan import metrics

        t_begin = time.perf_counter()
        opts = dict(config.planner_options)
        metric = config.metric or "reeds_shepp"
        curve = metrics.reeds_shepp_path if metric == "reeds_shepp" else metrics.dubins_path
        distance = (metrics.reeds_shepp_distance if metric == "reeds_shepp"
                    else metrics.dubins_distance)
        r = float(problem.vehicle.min_turning_radius)
        step = config.resolution or DEFAULT_RESOLUTION
        reach = _opt(opts, "range", 3.0 * r)
        if reach <= 0:
            raise InputError("must be > 0", field="planner_options.range")
        bias = _opt(opts, "goal_bias", 0.05)
        max_iter = opts.get("max_iterations")
        limit = None if max_iter is None else int(_opt(opts, "max_iterations", 0))
        checker = checkers.checker(self.margins(problem.vehicle, config)[0])
        rng = np.random.default_rng(config.seed)
        b = problem.world.bounds
        goal = problem.goal.pose.as_array()
        X = np.zeros((1024, 3))
        X[0] = problem.start.as_array()
        parent = [-1]
        pieces: list[FloatArray] = [X[:1].copy()]
        n = 1
        checks = 0

        def piece_to(q0: FloatArray, q1: FloatArray) -> tuple[FloatArray, float] | None:
            path = curve(tuple(q0), tuple(q1), r)
            if path is None:
                return None
            if path.length <= 0:
                return np.vstack([q0, q0]), 0.0
            poses, _ = path.sample(step)
            return np.asarray(poses, dtype=float), float(path.length)

        def connect(i: int) -> FloatArray | None:
            nonlocal checks
            got = piece_to(X[i], goal)
            if got is None:
                return None
            poses, _ = got
            if np.abs(poses[-1, :2] - goal[:2]).max() > 1e-6:
                return None
            checks += 1
            if _free_prefix(checker, poses[1:]) < len(poses) - 1:
                return None
            poses[-1] = goal
            return poses

        solution: list[FloatArray] | None = None
        stopped = "planner"
        it = 0
        t_search = time.perf_counter()
        shot = connect(0)
        if shot is not None:
            solution = [shot]
        while solution is None:
            if time.perf_counter() >= deadline:
                stopped = "time"
                break
            if limit is not None and it >= limit:
                stopped = "budget"
                break
            it += 1
            if rng.random() < bias:
                target = goal.copy()
            else:
                target = np.array([rng.uniform(b.xmin, b.xmax), rng.uniform(b.ymin, b.ymax),
                                   rng.uniform(-math.pi, math.pi)])
            d = np.asarray(distance(X[:n], target, r), dtype=float).reshape(-1)
            i = int(np.argmin(d))
            got = piece_to(X[i], target)
            if got is None:
                continue
            poses, _ = got
            s = np.concatenate([[0.0], np.cumsum(motion_lengths(poses))])
            poses = poses[s <= reach + 1e-9]
            checks += 1
            free = _free_prefix(checker, poses[1:])
            if free < 2:
                continue
            piece = poses[: free + 1]
            if n == len(X):
                X = np.vstack([X, np.zeros_like(X)])
            X[n] = piece[-1]
            parent.append(i)
            pieces.append(piece)
            n += 1
            shot = connect(n - 1)
            if shot is not None:
                chain = [shot]
                j = n - 1
                while j > 0:
                    chain.append(pieces[j])
                    j = parent[j]
                solution = chain[::-1]
        t_searched = time.perf_counter()
        traj = Trajectory.empty()
        if solution is not None:
            traj = Trajectory.join([Trajectory.of(p) for p in solution])
        tree = None
        if config.record_tree and n > 1:
            idx = np.arange(1, n)
            tree = np.stack([X[np.array(parent[1:]), :2], X[idx, :2]], axis=1)
        t_end = time.perf_counter()
        status = "exact" if solution is not None else (
            "timeout" if stopped == "time" else "no_solution")
        stats = {
            "setup_time": t_search - t_begin,
            "search_time": t_searched - t_search,
            "first_solution_time": (t_searched - t_begin) if solution is not None else None,
            "polish_time": t_end - t_searched,
            "first_solution_length": traj.length if solution is not None else None,
            "stopped_by": stopped,
            "iterations": it,
            "tree_vertices": n,
            "motion_checks": checks,
            "margin": checker.margin,
            "resolution": step,
        }
        return Outcome(status, traj, t_end - t_begin, stats, tree)


#: The backend object the registry names.
BACKEND = CurveRRT()
