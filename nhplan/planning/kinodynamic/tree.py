"""The tree of integrated controls that :mod:`~nhplan.planning.kinodynamic.sst` grows.

Flat numpy arrays (states, parents, costs, controls, durations, flags) that double when full;
nearest-neighbour queries are brute force over the arrays (vectorized), which at the tree
sizes SST keeps (a few ten thousand nodes) costs less than a kd-tree rebuild per batch.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.dynamics import Propagation, propagate_while_valid
from nhplan.geometry import wrap_angle
from nhplan.planning.kinodynamic.curves import curve_plan
from nhplan.planning.kinodynamic.setup import Edge, KinoSetup

__all__ = ["Tree", "propagate_counted", "shoot_to_goal", "steer_toward"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Spacing (m) of the cheap first check of a goal shot along its curve.
_COARSE = 0.5
#: Candidates by SE(2) distance that the Dubins/Reeds-Shepp tree metrics re-rank.
_RERANK = 12
#: Weight of a trailer heading in the tree metric: one radian counts as this many turning
#: radii (the tractor's own heading counts as one): a trailer swung the wrong way costs as
#: much to undo as turning the tractor round, and more (it needs the hitch angle reversed).
TRAILER_WEIGHT = 2.0


class Tree:
    """Nodes, witnesses and the queries SST needs.

    Parameters
    ----------
    setup
        The resolved kinodynamic problem (model, metric, bounds, start).
    radius
        The car's minimum turning radius (m): scales heading differences in the SE(2)
        distance (a heading error of 1 rad counts as ``radius`` metres).

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan.planning.kinodynamic.setup import KinoSetup
    >>> from nhplan.dynamics import KinematicCar
    >>> ks = KinoSetup(KinematicCar(2.5, 0.5, -2, 2), "kinematic", "rk4", 0.025, (2, 4), 1,
    ...                "se2", np.zeros(3), np.ones(3), 0.5, 0.2, np.inf, None, 0.05,
    ...                (0, 0, 10, 10))
    >>> t = Tree(ks, 4.6)
    >>> t.size, t.best_near(np.array([[1.0, 0.0, 0.0]]), 1.0).tolist()
    (1, [0])
    """

    def __init__(self, setup: KinoSetup, radius: float) -> None:
        self.ks = setup
        n = len(setup.start)
        m = len(setup.model.low)
        cap = 1024
        self.X = np.zeros((cap, n))
        self.parent = np.full(cap, -1, dtype=np.int64)
        self.cost = np.zeros(cap)
        self.U = np.zeros((cap, m))
        self.D = np.zeros(cap)
        self.active = np.zeros(cap, dtype=bool)
        self.alive = np.zeros(cap, dtype=bool)
        self.children = np.zeros(cap, dtype=np.int64)
        self.X[0] = setup.start
        self.active[0] = self.alive[0] = True
        self.size = 1
        self.radius = float(radius)
        self.W = np.zeros((cap, n))
        self.rep = np.full(cap, -1, dtype=np.int64)
        self.n_witness = 0
        lo = setup.model.state_low[3:] if n > 3 else np.zeros(0)
        hi = setup.model.state_high[3:] if n > 3 else np.zeros(0)
        self._rate_low, self._rate_high = lo, hi
        from nhplan import metrics

        self._metric: Any = (
            metrics.dubins_distance if setup.tree_metric == "dubins"
            else metrics.reeds_shepp_distance
        )

    # --- distances ----------------------------------------------------------------------------
    def _se2(self, a: FloatArray, b: FloatArray) -> FloatArray:
        d = np.square(a[..., 0] - b[..., 0]) + np.square(a[..., 1] - b[..., 1])
        turn = np.abs(a[..., 2] - b[..., 2])  # yaws in [-pi, pi]: the wrapped gap, cheaply
        turn = np.minimum(turn, 2.0 * math.pi - turn)
        d = d + np.square(self.radius * turn)
        if a.shape[-1] > 3:
            d = d + self._extra(a, b)
        return np.asarray(np.sqrt(d), dtype=float)

    def _extra(self, a: FloatArray, b: FloatArray) -> FloatArray:
        """Squared distance of the states past the pose: rates as they are; a trailer's
        heading, wrapped, as ``TRAILER_WEIGHT * radius`` metres per radian."""
        diff = a[..., 3:] - b[..., 3:]
        if self.ks.goal_trailers is not None:
            diff = TRAILER_WEIGHT * self.radius * wrap_angle(diff)
        return np.asarray(np.sum(np.square(diff), axis=-1), dtype=float)

    def target_distance(self, ends: FloatArray, targets: FloatArray) -> FloatArray:
        """Distance from each end state to its target (rows paired), in the tree metric.

        Examples
        --------
        >>> import nhplan
        >>> from nhplan.planning.kinodynamic.setup import build_setup
        >>> from nhplan.planning.problem import PlannerConfig, Problem
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> tree = Tree(ks, p.vehicle.min_turning_radius)
        >>> a = np.array([[2.0, 5.0, 0.0], [2.0, 5.0, 0.0]])
        >>> b = np.array([[3.0, 5.0, 0.0], [2.0, 5.0, 0.5]])
        >>> d = tree.target_distance(a, b)   # a heading error of 1 rad counts as tree.radius metres
        >>> round(float(d[0]), 9), round(float(d[1] / tree.radius), 9)
        (1.0, 0.5)
        """
        if self.ks.tree_metric == "se2":
            return self._se2(ends, targets)
        d = np.asarray(self._metric(ends[:, :3], targets[:, :3], self.radius), dtype=float)
        if ends.shape[1] > 3:
            d = d + np.sqrt(self._extra(ends, targets))
        return d

    # --- sampling and selection ---------------------------------------------------------------
    def sample_targets(self, rng: np.random.Generator, count: int, goal_bias: float) -> FloatArray:
        """``count`` random states in the bounds; a fraction ``goal_bias`` is the goal (stopped).

        Examples
        --------
        >>> import nhplan
        >>> from nhplan.planning.kinodynamic.setup import build_setup
        >>> from nhplan.planning.problem import PlannerConfig, Problem
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> tree = Tree(ks, p.vehicle.min_turning_radius)
        >>> t = tree.sample_targets(np.random.default_rng(0), 100, goal_bias=0.0)
        >>> inside = (t[:, 0] >= 0) & (t[:, 0] <= 20) & (t[:, 1] >= 0) & (t[:, 1] <= 10)
        >>> t.shape, bool(inside.all())
        ((100, 3), True)
        >>> tree.sample_targets(np.random.default_rng(0), 2, goal_bias=1.0).tolist()
        [[8.0, 5.0, 0.0], [8.0, 5.0, 0.0]]
        """
        x0, y0, x1, y1 = self.ks.bounds
        n = self.X.shape[1]
        t = np.empty((count, n))
        t[:, 0] = rng.uniform(x0, x1, count)
        t[:, 1] = rng.uniform(y0, y1, count)
        t[:, 2] = rng.uniform(-math.pi, math.pi, count)
        lim = self.ks.hitch_limits
        if lim is not None:  # trailers: hitch angles within their limits
            for i in range(n - 3):
                t[:, 3 + i] = wrap_angle(t[:, 2 + i] - rng.uniform(-lim[i], lim[i], count))
        elif n > 3:
            t[:, 3:] = rng.uniform(self._rate_low, self._rate_high, size=(count, n - 3))
        goal = rng.random(count) < goal_bias
        if goal.any():
            t[goal, :3] = self.ks.goal_pose
            if self.ks.goal_trailers is not None:
                t[goal, 3:] = self.ks.goal_trailers
            elif n > 3:
                t[goal, 3:] = 0.0
        return t

    def best_near(self, targets: FloatArray, delta_bn: float) -> IntArray:
        """For each target, the cheapest active node within ``delta_bn`` (SE(2)), else the
        nearest active node in the tree metric.

        Examples
        --------
        >>> import nhplan
        >>> from nhplan.planning.kinodynamic.setup import build_setup
        >>> from nhplan.planning.problem import PlannerConfig, Problem
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> tree = Tree(ks, p.vehicle.min_turning_radius)
        >>> stats = {"rejected": 0, "pruned": 0}
        >>> a = tree.try_add(0, np.array([3.0, 5.0, 0.0]), np.array([1.0, 0.0]), 1.0, 0.4, stats)
        >>> b = tree.try_add(a, np.array([4.0, 5.0, 0.0]), np.array([1.0, 0.0]), 1.0, 0.4, stats)
        >>> targets = np.array([[3.2, 5.0, 0.0], [3.6, 5.0, 0.0], [12.0, 5.0, 0.0]])
        >>> tree.best_near(targets, 0.7).tolist()   # cheapest within 0.7 m; else the nearest
        [1, 1, 2]
        """
        idx = np.flatnonzero(self.active[: self.size])
        X = self.X[idx]
        d = self._se2(X[None, :, :], targets[:, None, :])  # (B, N)
        out = np.empty(len(targets), dtype=np.int64)
        near = d <= delta_bn
        cost = np.where(near, self.cost[idx][None, :], np.inf)
        has = near.any(axis=1)
        out[has] = idx[np.argmin(cost[has], axis=1)]
        for b in np.flatnonzero(~has):
            if self.ks.tree_metric == "se2" or len(idx) <= 1:
                out[b] = idx[int(np.argmin(d[b]))]
                continue
            k = min(_RERANK, len(idx))
            cand = np.argpartition(d[b], k - 1)[:k]
            dm = self.target_distance(X[cand], np.repeat(targets[b : b + 1], k, axis=0))
            out[b] = idx[cand[int(np.argmin(dm))]]
        return out

    # --- insertion and pruning ----------------------------------------------------------------
    def _grow(self) -> None:
        cap = 2 * len(self.X)
        for name in ("X", "parent", "cost", "U", "D", "active", "alive", "children"):
            old = getattr(self, name)
            new = np.zeros((cap, *old.shape[1:]), dtype=old.dtype)
            if name == "parent":
                new[:] = -1
            new[: len(old)] = old
            setattr(self, name, new)

    def add_witness(self, x: FloatArray, rep: int = 0) -> int:
        """A new witness at ``x`` represented by node ``rep``.

        Examples
        --------
        >>> import nhplan
        >>> from nhplan.planning.kinodynamic.setup import build_setup
        >>> from nhplan.planning.problem import PlannerConfig, Problem
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> tree = Tree(ks, p.vehicle.min_turning_radius)
        >>> tree.add_witness(ks.start), tree.add_witness(np.array([3.0, 5.0, 0.0]), rep=-1)
        (0, 1)
        >>> tree.n_witness, tree.rep[:2].tolist()
        (2, [0, -1])
        """
        if self.n_witness == len(self.W):
            self.W = np.vstack([self.W, np.zeros_like(self.W)])
            self.rep = np.concatenate([self.rep, np.full(len(self.rep), -1, dtype=np.int64)])
        w = self.n_witness
        self.W[w] = x
        self.rep[w] = rep
        self.n_witness += 1
        return w

    def try_add(self, parent: int, x: FloatArray, u: FloatArray, duration: float,
                delta_s: float, stats: dict[str, Any]) -> int | None:
        """Insert ``x`` reached from ``parent`` unless its witness has a cheaper node.

        Examples
        --------
        >>> import nhplan
        >>> from nhplan.planning.kinodynamic.setup import build_setup
        >>> from nhplan.planning.problem import PlannerConfig, Problem
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> tree = Tree(ks, p.vehicle.min_turning_radius)
        >>> stats = {"rejected": 0, "pruned": 0}
        >>> go = np.array([1.0, 0.0])   # 1 m/s straight on
        >>> tree.try_add(0, np.array([3.0, 5.0, 0.0]), go, 1.0, 0.4, stats)
        1
        >>> print(tree.try_add(0, np.array([3.1, 5.0, 0.0]), go, 1.1, 0.4, stats))  # dearer: no
        None
        >>> fast = np.array([2.0, 0.0])
        >>> tree.try_add(0, np.array([3.0, 5.1, 0.0]), fast, 0.45, 0.4, stats)  # cheaper
        2
        >>> tree.active[:3].tolist(), stats
        ([True, False, True], {'rejected': 1, 'pruned': 1})
        """
        seg = self._length(self.X[parent], x, u, duration)
        c = self.cost[parent] + seg
        if self.n_witness:
            dw = self._se2(self.W[: self.n_witness], x[None, :])
            w = int(np.argmin(dw))
            if dw[w] > delta_s:
                w = self.add_witness(x, -1)
        else:
            w = self.add_witness(x, -1)
        peer = int(self.rep[w])
        if peer >= 0 and self.cost[peer] <= c:
            stats["rejected"] += 1
            return None
        if self.size == len(self.X):
            self._grow()
        i = self.size
        self.size += 1
        self.X[i], self.parent[i], self.cost[i], self.U[i], self.D[i] = x, parent, c, u, duration
        self.active[i] = self.alive[i] = True
        self.children[parent] += 1
        self.rep[w] = i
        if peer >= 0:
            self.active[peer] = False
            while peer > 0 and not self.active[peer] and self.children[peer] == 0 \
                    and self.alive[peer]:
                self.alive[peer] = False
                stats["pruned"] += 1
                up = int(self.parent[peer])
                self.children[up] -= 1
                peer = up
        return i

    def _length(self, a: FloatArray, b: FloatArray, u: FloatArray, duration: float) -> float:
        if self.ks.dynamics == "second_order":  # speed changes linearly (trapezoid on |v|)
            return 0.5 * (abs(a[3]) + abs(b[3])) * duration
        return abs(float(u[0])) * duration

    def edges_to(self, node: int) -> list[Edge]:
        """The controls from the root to ``node``.

        Examples
        --------
        >>> import nhplan
        >>> from nhplan.planning.kinodynamic.setup import build_setup
        >>> from nhplan.planning.problem import PlannerConfig, Problem
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> tree = Tree(ks, p.vehicle.min_turning_radius)
        >>> stats = {"rejected": 0, "pruned": 0}
        >>> a = tree.try_add(0, np.array([3.0, 5.0, 0.0]), np.array([1.0, 0.0]), 1.0, 0.4, stats)
        >>> b = tree.try_add(a, np.array([4.0, 5.0, 0.0]), np.array([2.0, 0.0]), 0.5, 0.4, stats)
        >>> [(e.control.tolist(), e.duration) for e in tree.edges_to(b)]
        [([1.0, 0.0], 1.0), ([2.0, 0.0], 0.5)]
        >>> tree.edges_to(0)
        []
        """
        out = []
        while node > 0:
            out.append(Edge(self.U[node].copy(), float(self.D[node])))
            node = int(self.parent[node])
        return out[::-1]

    def edges_xy(self) -> FloatArray:
        """``(E, 2, 2)`` straight parent-child segments of the alive nodes (for drawing).

        Examples
        --------
        >>> import nhplan
        >>> from nhplan.planning.kinodynamic.setup import build_setup
        >>> from nhplan.planning.problem import PlannerConfig, Problem
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
        ...                    goal_tolerance=(0.5, 0.2))
        >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
        >>> tree = Tree(ks, p.vehicle.min_turning_radius)
        >>> stats = {"rejected": 0, "pruned": 0}
        >>> a = tree.try_add(0, np.array([3.0, 5.0, 0.0]), np.array([1.0, 0.0]), 1.0, 0.4, stats)
        >>> tree.edges_xy().tolist()
        [[[2.0, 5.0], [3.0, 5.0]]]
        """
        i = np.flatnonzero(self.alive[1 : self.size]) + 1
        p = self.parent[i]
        return np.stack([self.X[p, :2], self.X[i, :2]], axis=1)


def propagate_counted(ks: KinoSetup, x0: ArrayLike, u: ArrayLike, durations: ArrayLike,
                      stats: dict[str, Any]) -> Propagation:
    """:func:`~nhplan.dynamics.propagate_while_valid` with the setup's model, step, integrator
    and checker, its work added to ``stats``.

    ``stats["propagations"]`` counts the controls, ``stats["propagated_steps"]`` their valid
    steps (each integrated and checked) and ``stats["propagation_time"]`` the seconds spent in
    the call (``stats["propagation_cpu_time"]`` the process's CPU seconds), so that every
    propagation of a search (tree extensions, curve steering, goal shots) is counted once,
    and nothing else is timed with it.

    Examples
    --------
    >>> import nhplan
    >>> from nhplan.planning.kinodynamic.setup import build_setup
    >>> from nhplan.planning.problem import PlannerConfig, Problem
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
    >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
    ...                    goal_tolerance=(0.5, 0.2))
    >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
    >>> stats = {}
    >>> out = propagate_counted(ks, np.array([[2.0, 5.0, 0.0]]), np.array([[1.0, 0.0]]),
    ...                         np.array([1.0]), stats)
    >>> bool(out.completed[0]), stats["propagations"], stats["propagated_steps"]
    (True, 1, 40)
    """
    t0, c0 = time.perf_counter(), time.process_time()
    prop = propagate_while_valid(ks.model, x0, u, durations, ks.dt, ks.method, ks.checker,
                                 max_step=ks.step_length)
    stats["propagation_time"] = stats.get("propagation_time", 0.0) + time.perf_counter() - t0
    stats["propagation_cpu_time"] = (stats.get("propagation_cpu_time", 0.0)
                                     + time.process_time() - c0)
    stats["propagations"] = stats.get("propagations", 0) + len(prop.steps)
    stats["propagated_steps"] = (stats.get("propagated_steps", 0)
                                 + int(np.maximum(prop.last_valid, 0).sum()))
    return prop


def shoot_to_goal(tree: Tree, nodes: list[int], radius: float,
                  stats: dict[str, Any], tries: int = 4) -> tuple[float, list[Edge]] | None:
    """Try the exact curve from the new nodes near the goal to the goal pose.

    Kinematic car: the curve's segments are the controls (full speed, full lock or straight).
    Second-order car: brake, then drive the curve stopping at every segment end (see
    :func:`~nhplan.planning.kinodynamic.curves.curve_plan`); the path ends stopped at the
    goal.  Every control is integrated from its analytic start state and checked, all in one
    batched call; the cheapest free ``(cost, edges)`` is returned, or None.

    Examples
    --------
    >>> import nhplan
    >>> from nhplan.planning.kinodynamic.setup import build_setup
    >>> from nhplan.planning.problem import PlannerConfig, Problem
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
    >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
    ...                    goal_tolerance=(0.5, 0.2))
    >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
    >>> tree = Tree(ks, p.vehicle.min_turning_radius)
    >>> stats = {"shots": 0}
    >>> cost, edges = shoot_to_goal(tree, [0], radius=8.0, stats=stats)
    >>> round(cost, 6), [(e.control.tolist(), e.duration) for e in edges]
    (6.0, [([2.0, 0.0], 3.0)])
    >>> print(shoot_to_goal(tree, [0], radius=1.0, stats=stats))  # the goal is 6 m away
    None
    """
    from nhplan import metrics

    ks = tree.ks
    if ks.goal_trailers is not None:
        return _trailer_shot(tree, nodes, radius, stats, tries)
    model: Any = ks.model
    g = ks.goal_pose
    cand = [i for i in nodes if math.hypot(tree.X[i, 0] - g[0], tree.X[i, 1] - g[1]) <= radius]
    if not cand:
        return None
    reverse = model.v_min < 0
    curve = metrics.reeds_shepp_path if reverse else metrics.dubins_path
    dist = metrics.reeds_shepp_distance if reverse else metrics.dubins_distance
    X = tree.X[cand]
    d = np.asarray(dist(X[:, :3], g, tree.radius), dtype=float).reshape(-1)
    order = np.argsort(tree.cost[cand] + d)[:tries]
    shots = []
    for o in order:
        i = cand[int(o)]
        got = curve_plan(ks, tree.X[i], tree.radius, curve)
        if got is None:
            continue
        stats["shots"] += 1
        shots.append((i, *got))
    if not shots:
        return None
    # most shots hit something: find out cheaply first, all the shots' points in one call
    coarse = [np.asarray(path.sample(_COARSE)[0], dtype=float) for *_, path in shots]
    ok = np.asarray(ks.checker.is_valid(np.concatenate(coarse)), dtype=bool)
    ends = np.cumsum([len(c) for c in coarse])
    shots = [sh for sh, a, b in zip(shots, ends - [len(c) for c in coarse], ends, strict=True)
             if ok[a:b].all()]
    if not shots:
        return None
    stats["full_shots"] = stats.get("full_shots", 0) + len(shots)
    # the curves' controls, each from its analytic start state, in one batched call
    prop = propagate_counted(
        ks, np.array([x for sh in shots for x in sh[2]]),
        np.array([e.control for sh in shots for e in sh[1]]),
        np.array([e.duration for sh in shots for e in sh[1]]), stats)
    best: tuple[float, list[Edge]] | None = None
    k = 0
    for i, edges, _, length, _ in shots:
        done = bool(prop.completed[k : k + len(edges)].all())
        k += len(edges)
        if not done:
            continue
        cost = float(tree.cost[i] + length)
        if best is None or cost < best[0]:
            best = (cost, tree.edges_to(i) + edges)
    return best


def _trailer_shot(tree: Tree, nodes: list[int], radius: float, stats: dict[str, Any],
                  tries: int) -> tuple[float, list[Edge]] | None:
    """Goal shots of a car with trailers: the tractor's exact curve to the goal pose, its
    segments integrated one after another (each segment's start carries the trailers where
    the last one left them), kept only if free and if the trailers end in the goal region."""
    from nhplan import metrics

    ks = tree.ks
    model: Any = ks.model
    g = ks.goal_pose
    cand = [i for i in nodes if math.hypot(tree.X[i, 0] - g[0], tree.X[i, 1] - g[1]) <= radius]
    reverse = model.v_min < 0
    curve = metrics.reeds_shepp_path if reverse else metrics.dubins_path
    best: tuple[float, list[Edge]] | None = None
    for i in cand[:tries]:
        got = curve_plan(ks, tree.X[i, :3], tree.radius, curve)
        if got is None:
            continue
        edges, _, _, path = got
        stats["shots"] += 1
        x = tree.X[i : i + 1].copy()
        ok = True
        for e in edges:
            prop = propagate_counted(ks, x, e.control[None], np.array([e.duration]), stats)
            if not prop.completed.all():
                ok = False
                break
            x = prop.final_states
        if not ok or not ks.in_goal(x)[0]:
            continue
        cost = float(tree.cost[i] + path.length)
        if best is None or cost < best[0]:
            best = (cost, tree.edges_to(i) + edges)
    return best


def steer_toward(tree: Tree, nodes: NDArray[np.int64], targets: FloatArray, reach: float,
                 delta_s: float, stats: dict[str, Any]) -> list[int]:
    """Extend ``nodes`` along the exact curve towards ``targets`` for at most ``reach`` metres.

    The curve's controls (see :func:`~nhplan.planning.kinodynamic.curves.curve_plan`) of all
    the extensions are integrated and checked in one batched call; each extension keeps its
    leading phases that are free, every phase end a node (subject to the witness test).
    Returns the nodes added.

    Examples
    --------
    >>> import nhplan
    >>> from nhplan.planning.kinodynamic.setup import build_setup
    >>> from nhplan.planning.problem import PlannerConfig, Problem
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
    >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
    ...                    goal_tolerance=(0.5, 0.2))
    >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
    >>> tree = Tree(ks, p.vehicle.min_turning_radius)
    >>> stats = {"rejected": 0, "pruned": 0, "propagations": 0, "propagation_time": 0.0,
    ...          "propagation_cpu_time": 0.0}
    >>> added = steer_toward(tree, np.array([0]), np.array([[5.0, 5.0, 0.0]]), 2.0, 0.4, stats)
    >>> len(added) >= 1, bool(tree.X[added[-1], 0] > 2.0)
    (True, True)
    """
    from nhplan import metrics

    ks = tree.ks
    model: Any = ks.model
    curve = metrics.reeds_shepp_path if model.v_min < 0 else metrics.dubins_path
    plans = []
    for i, t in zip(nodes, targets, strict=True):
        got = curve_plan(ks, tree.X[int(i)], tree.radius, curve, t, reach)
        if got is not None:
            plans.append((int(i), got[0], got[1]))
    if not plans:
        return []
    rows_u = np.array([e.control for _, edges, _ in plans for e in edges])
    rows_d = np.array([e.duration for _, edges, _ in plans for e in edges])
    rows_x = np.array([s for _, _, starts in plans for s in starts])
    prop = propagate_counted(ks, rows_x, rows_u, rows_d, stats)
    added = []
    k = 0
    for i, edges, _ in plans:
        node: int | None = i
        for j, e in enumerate(edges):
            if node is None or not prop.completed[k + j]:
                break
            node = tree.try_add(node, prop.final_states[k + j], e.control, e.duration, delta_s,
                                stats)
            if node is not None:
                added.append(node)
        k += len(edges)
    return added
