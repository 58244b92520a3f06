"""nhplan's own SST (Stable Sparse RRT; Li, Littlefield and Bekris 2016) over batched propagation.

SST grows a tree of integrated controls and keeps it sparse: **best-near selection** extends,
for each random target, the cheapest active node within ``delta_bn`` of it (the nearest node
when none is that close), and **witness-based pruning** keeps at most one active node per
``delta_s``-ball around a witness state, the cheapest to reach; a node beaten by a cheaper one
becomes inactive and, once it has no children, is removed with its inactive ancestors.  The
tree thus stays small while its costs keep falling: SST is asymptotically near-optimal.

Batching.  Each iteration draws ``batch`` targets, selects their nodes and integrates
``control_samples`` random controls from each (random durations in ``control_duration``
steps) in one :func:`~nhplan.dynamics.propagate_while_valid` call, which checks every step of
every control with one batched validity call per chunk.  A control that hits an obstacle keeps
its free prefix.  Of the controls of one target, the one ending nearest the target is kept
(control-based sampling), then the witness test decides.  For the kinematic car, nodes that
land near the goal also try the exact Reeds-Shepp (or Dubins, forward only) curve to the goal
pose, integrated as its piecewise-constant controls (full lock or straight at full speed); for
the second-order car (brake, turn the wheels standing, drive each segment with a trapezoidal
speed profile) the same curves, cut after ``steer_reach`` metres, also serve as the controls of
a fraction ``steer_fraction`` of the extensions (default 0.8; 0 for the kinematic car).

Until the first solution a fraction ``guide_bias`` of the targets is drawn along the guide
(:mod:`~nhplan.planning.kinodynamic.guide`: Hybrid A*'s obstacle-aware 2D distance field,
descended from the start), just ahead of the tree's progress.  The best path found is then
polished (:mod:`~nhplan.planning.kinodynamic.polish`: exact curves between its waypoints,
driven as controls and checked), within ``polish_links`` link checks; once a solution exists
the search keeps 20 % of the time limit (at most 6 s) for it.

Determinism: a seeded run draws from ``numpy.random.default_rng(seed)`` only, and stops by work
(``improve_iterations`` batches after the first solution, default
:data:`SEEDED_IMPROVE_ITERATIONS`) unless the clock stops it first (``stopped_by == "time"``).
The cost is the path length (m).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.planning.backend import CheckerSource, Outcome
from nhplan.planning.kinodynamic.guide import build_guide
from nhplan.planning.kinodynamic.polish import polish
from nhplan.planning.kinodynamic.setup import (
    DEFAULT_RESOLUTION,
    Edge,
    build_setup,
    kinodynamic_margins,
    sample_controls,
    trajectory_of,
    within_limits,
)
from nhplan.planning.kinodynamic.tree import Tree, propagate_counted, shoot_to_goal, steer_toward
from nhplan.planning.problem import PlannerConfig, Problem
from nhplan.trajectory import Trajectory
from nhplan.vehicles import VehicleModel

__all__ = ["BACKEND", "DEFAULT_RESOLUTION", "OPTIONS", "SEEDED_IMPROVE_ITERATIONS", "SST"]

#: Batches a seeded run spends improving after its first solution (when no budget is given).
SEEDED_IMPROVE_ITERATIONS = 400
#: ``planner_options`` of control-sst (with the model options of the setup).
OPTIONS = frozenset({"delta_bn", "delta_s", "goal_bias", "batch", "max_iterations",
                     "improve_iterations", "shoot_radius", "steer_fraction", "steer_reach",
                     "polish_links", "guide_bias"})
#: Share of the targets drawn along the guide (see :mod:`~nhplan.planning.kinodynamic.guide`)
#: until the first solution: kinematic car, second-order car (measured: 0.6 beat 0.3 and 0.8
#: on the slowest second-order cases).
GUIDE_BIAS = (0.3, 0.6)
#: Link checks of the final polish (see :mod:`~nhplan.planning.kinodynamic.polish`).
POLISH_LINKS = 2000
#: Polish passes at most (each reaches ``window`` metres farther back along the path).
POLISH_PASSES = 4
#: Share of the time limit (at most :data:`POLISH_RESERVE_MAX` s) kept for the polish once a
#: solution exists (measured on the maze, 30 s, a loaded machine: 3 s polished 445 links to
#: 83 m where a full polish of 927 links reached 77 m; the tree itself had not improved).
POLISH_RESERVE = 0.2
POLISH_RESERVE_MAX = 6.0

FloatArray = NDArray[np.float64]


def _num(options: dict[str, Any], name: str, default: float, *, integer: bool = False) -> Any:
    value = options.get(name, default)
    ok = not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
    if integer:
        ok = ok and float(value).is_integer()
    if not ok or not math.isfinite(float(value)) or float(value) < 0:
        raise InputError(f"must be a non-negative number, got {value!r}",
                         field=f"planner_options.{name}")
    return int(value) if integer else float(value)


class SST:
    """The SST backend (``control-sst``); see the module documentation.

    Examples
    --------
    >>> import nhplan
    >>> world = nhplan.load_world("maps/open_field.yaml")
    >>> r = nhplan.plan(world, planner="control-sst", seed=1, time_limit=20)
    >>> r.status.value, r.feasible
    ('exact', True)
    """

    def margins(self, vehicle: VehicleModel, config: PlannerConfig) -> tuple[float, ...]:
        """The footprint margin of the checks: clearance plus the step's motion margin.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> m0 = SST().margins(vehicle("car"), PlannerConfig())[0]
        >>> m1 = SST().margins(vehicle("car"), PlannerConfig(margin=0.2))[0]
        >>> 0 < m0 < 0.1, round(m1 - m0, 9)
        (True, 0.2)
        """
        return kinodynamic_margins(vehicle, config)

    def solve(self, problem: Problem, checkers: CheckerSource, config: PlannerConfig,
              deadline: float) -> Outcome:
        """Plan ``problem`` (local frame) until ``deadline`` or the work budget.

        Examples
        --------
        In an empty world the first goal shot from the start is free;
        ``improve_iterations=0`` stops at that first solution:

        >>> import time
        >>> import nhplan
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> config = PlannerConfig(seed=1, planner_options={"improve_iterations": 0})
        >>> out = SST().solve(p, nhplan.Planner(world, "car"), config,
        ...                   deadline=time.perf_counter() + 5.0)
        >>> out.status, round(out.trajectory.length, 2), out.stats["stopped_by"]
        ('exact', 6.0, 'budget')
        >>> out.stats["kinodynamic"]["control_names"]
        ['v', 'steer']
        """
        t_begin, cpu_begin = time.perf_counter(), time.process_time()
        opts = dict(config.planner_options)
        ks = build_setup(problem, checkers, config, default_samples=4)
        r_min = float(ks.model.min_turning_radius)
        delta_bn = _num(opts, "delta_bn", 1.0)
        delta_s = _num(opts, "delta_s", 0.4)
        goal_bias = _num(opts, "goal_bias", 0.05)
        batch = max(1, _num(opts, "batch", 16, integer=True))
        max_iter = opts.get("max_iterations")
        max_iter = None if max_iter is None else _num(opts, "max_iterations", 0, integer=True)
        improve = opts.get("improve_iterations")
        if improve is not None:
            improve = _num(opts, "improve_iterations", 0, integer=True)
        elif config.seed is not None and max_iter is None:
            improve = SEEDED_IMPROVE_ITERATIONS
        second = ks.dynamics == "second_order"
        # measured on the maze (second order): shots from far away and no steered extensions
        # found nothing in 30 s; steering half the extensions and shooting from 2.5 r_min
        # solved it in 15-17 s; with the guide, steering 80 % of them found first solutions
        # sooner on the maze, open_field and narrow_corridor than 50 % or 100 %
        shoot_radius = _num(opts, "shoot_radius", (2.5 if second else 8.0) * r_min)
        steer_fraction = _num(opts, "steer_fraction", 0.8 if second else 0.0)
        steer_reach = _num(opts, "steer_reach", 2.0 * r_min)
        polish_links = _num(opts, "polish_links", POLISH_LINKS, integer=True)
        if ks.goal_trailers is not None:
            # curve steering and the curve polish give the tractor's controls with analytic
            # start states; a car with trailers has no analytic trailer headings there
            steer_fraction, polish_links = 0.0, 0
        guide_bias = _num(opts, "guide_bias", GUIDE_BIAS[1 if second else 0])
        guide = build_guide(problem, checkers) if guide_bias > 0 else None
        reserve = min(POLISH_RESERVE_MAX, POLISH_RESERVE * max(0.0, deadline - t_begin)) \
            if polish_links else 0.0
        rng = np.random.default_rng(config.seed)
        tree = Tree(ks, r_min)
        tree.add_witness(ks.start)
        stats: dict[str, Any] = {"propagations": 0, "propagated_steps": 0,
                                 "propagation_time": 0.0, "propagation_cpu_time": 0.0,
                                 "shots": 0, "pruned": 0,
                                 "rejected": 0}
        best_cost = math.inf
        best_edges: list[Edge] | None = None
        first_time: float | None = None
        first_cpu: float | None = None
        first_cost: float | None = None
        first_iter = 0
        costs: list[tuple[float, float]] = []
        stopped = "planner"
        it = 0
        t_search = time.perf_counter()
        while True:
            now = time.perf_counter()
            if now >= (deadline if best_edges is None else deadline - reserve):
                stopped = "time"
                break
            if max_iter is not None and it >= max_iter:
                stopped = "budget"
                break
            if improve is not None and first_time is not None and it - first_iter >= improve:
                stopped = "budget"
                break
            it += 1
            targets = tree.sample_targets(rng, batch, goal_bias)
            if guide is not None and best_edges is None:  # until the first solution
                near = rng.random(batch) < guide_bias
                if near.any():
                    targets[near, :3] = guide.sample(rng, int(near.sum()))
            sel = tree.best_near(targets, delta_bn)
            k = ks.samples
            parents = np.repeat(sel, k)
            u = sample_controls(ks.model, rng, len(parents))
            steps = rng.integers(ks.duration[0], ks.duration[1] + 1, size=len(parents))
            u, steps = within_limits(ks.model, tree.X[parents], u, steps, ks.dt)
            prop = propagate_counted(ks, tree.X[parents], u, steps * ks.dt, stats)
            ends = prop.final_states
            used = np.maximum(prop.last_valid, 0)
            gap = tree.target_distance(ends, np.repeat(targets, k, axis=0))
            gap[used < 1] = np.inf
            gap = gap.reshape(batch, k)
            pick = np.argmin(gap, axis=1)
            new_nodes = []
            for b in range(batch):
                j = b * k + int(pick[b])
                if not math.isfinite(gap[b, pick[b]]):
                    continue
                duration = float(used[j]) * ks.dt
                node = tree.try_add(int(parents[j]), ends[j], u[j], duration, delta_s, stats)
                if node is None:
                    continue
                new_nodes.append(node)
                if ks.in_goal(ends[j][None, :])[0] and tree.cost[node] < best_cost:
                    best_cost = float(tree.cost[node])
                    best_edges = tree.edges_to(node)
            steer = (rng.random(batch) < steer_fraction) if steer_fraction > 0 else None
            if steer is not None and steer.any():
                for node in steer_toward(tree, sel[steer], targets[steer], steer_reach, delta_s,
                                         stats):
                    new_nodes.append(node)
                    if ks.in_goal(tree.X[node][None, :])[0] and tree.cost[node] < best_cost:
                        best_cost = float(tree.cost[node])
                        best_edges = tree.edges_to(node)
            if new_nodes:
                if guide is not None:
                    guide.advance(tree.X[new_nodes])
                shot = shoot_to_goal(tree, new_nodes, shoot_radius, stats)
                if shot is not None and shot[0] < best_cost:
                    best_cost, best_edges = shot
            if best_edges is not None and (not costs or best_cost < costs[-1][1]):
                costs.append((time.perf_counter() - t_begin, best_cost))
                if first_time is None:
                    first_time, first_cost, first_iter = costs[-1][0], best_cost, it
                    first_cpu = time.process_time() - cpu_begin
        t_searched = time.perf_counter()
        prop_time = stats["propagation_time"]  # the search's; the polish is not counted
        prop_cpu = stats["propagation_cpu_time"]
        searched = (stats["propagations"], stats["propagated_steps"])
        unpolished = best_cost if best_edges is not None else None
        # the output (integrated once more) comes after the polish: leave it a moment
        polish_end = deadline - min(0.5, 0.02 * max(0.0, deadline - t_begin))
        for _ in range(POLISH_PASSES if polish_links else 0):
            if best_edges is None:
                break
            left = polish_links - stats.get("polish_links", 0)
            got = polish(ks, best_edges, r_min, max_links=left, deadline=polish_end, stats=stats)
            if got is None or got[0] >= best_cost:
                break
            gain = best_cost - got[0]
            best_cost, best_edges = got
            if gain < 0.005 * best_cost:  # another pass reaches a little farther back only
                break
        traj = Trajectory.empty()
        full = None
        info: dict[str, Any] = {}
        if best_edges is not None:
            traj, full = trajectory_of(ks, best_edges)
            info = ks.info(best_edges)
            info["dynamic_states"] = full
        t_end = time.perf_counter()
        status = "exact" if best_edges is not None else (
            "timeout" if stopped == "time" else "no_solution")
        stats.update({
            "setup_time": t_search - t_begin,
            "search_time": t_searched - t_search,
            "first_solution_time": first_time,
            "first_solution_cpu_time": first_cpu,
            "polish_time": t_end - t_searched,
            "first_solution_length": first_cost,
            "unpolished_length": unpolished,
            "stopped_by": stopped,
            "iterations": it,
            "tree_vertices": tree.size,
            "tree_active": int(tree.active[: tree.size].sum()),
            "witnesses": tree.n_witness,
            "cost_history": costs,
            "propagations": searched[0],
            "propagated_steps": searched[1],
            "propagation_time": prop_time,
            "propagations_per_s": searched[0] / prop_time if prop_time else 0.0,
            "steps_per_s": searched[1] / prop_time if prop_time else 0.0,
            "propagation_cpu_time": prop_cpu,
            "steps_per_cpu_s": searched[1] / prop_cpu if prop_cpu else 0.0,
            "margin": ks.checker.margin,
            "resolution": ks.step_length,
            "control_samples": ks.samples,
            "tree_metric": ks.tree_metric,
        })
        if info:
            stats["kinodynamic"] = info
        edges = tree.edges_xy() if config.record_tree else None
        return Outcome(status, traj, t_end - t_begin, stats, edges)


#: The backend object the registry names.
BACKEND = SST()
