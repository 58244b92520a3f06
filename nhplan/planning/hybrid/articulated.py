"""Hybrid A* for a car pulling trailers: the lattice, the primitives and the search.

The search is the car's (:mod:`nhplan.planning.hybrid.search`) on the articulated state
``(x, y, yaw, yaw_1, ..., yaw_k)``:

* **Lattice.**  A cell is the tractor's ``(x, y, yaw)`` cell and one cell per hitch angle
  (``hitch_resolution`` rad): two nodes whose tractors coincide but whose trailers swing
  differently are different nodes.
* **Primitives.**  The tractor drives exact arcs and lines (forward and reverse, ``n_steer``
  curvatures); the trailer headings are integrated along each by the vehicle's
  ``integrate_arc`` (RK4 sub-steps of the hitch ODE), from each node's own hitch angles.
* **Jackknife pruning.**  A motion is dropped when any of its check states has a hitch angle
  past ``max_hitch_angle`` less :func:`nhplan.collision.margin.hitch_angle_margins` (half a
  step times how fast that angle can change per metre), so between checks no hitch angle
  passes its limit.
* **Analytic expansion.**  The Reeds-Shepp curve of the *tractor* to its goal pose, with the
  trailers integrated along its segments; it ends the search only when every trailer's final
  heading lies within the goal's tolerance, no hitch angle passes its limit on the way, and
  every body is free at every check (the coarse, then the fine margin, as for the car).
* **Goal.**  A node inside the goal region (tractor within the position and heading tolerance,
  every trailer heading within its tolerance) ends the search too.
* **Direction.**  Always from the start: the start state is exact and the goal has trailer
  tolerances, so the analytic curve must end at the goal (a curve ending at the start would
  have to hit the start's trailer headings exactly).

Heuristic: :class:`~nhplan.planning.hybrid.articulated_heuristic.ArticulatedHeuristic`.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from nhplan.collision.margin import hitch_angle_margins
from nhplan.geometry import wrap_angle
from nhplan.metrics import SteeringPath
from nhplan.planning.hybrid._articulated_kernel import arc_rows, curve_ends
from nhplan.planning.hybrid.search import Motions, pop_open
from nhplan.trajectory import Trajectory
from nhplan.vehicles import CarWithTrailers

__all__ = ["ARTICULATED_PORTFOLIO", "ArticulatedConfig", "ArticulatedSearch", "TrailerGoal",
           "arc_states", "chain_geometry", "curve_states", "drive"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ArticulatedConfig:
    """Settings of one articulated Hybrid A* search (lengths in metres, angles in radians).

    Attributes
    ----------
    xy_resolution, yaw_bins, hitch_resolution
        Cell of the tractor's position and heading, and of each hitch angle.
    lengths, length_clearance_factor
        Primitive arc lengths; a node uses the longest ``L <= factor * clearance + lengths[0]``
        (clearance of the tractor's rear axle and trailer axles in the heuristic's raster).
    n_steer
        Curvature levels (odd).
    reverse_factor, gear_cost, steer_cost
        Cost of reversing (factor on length), per gear switch (m), per steering level changed.
    weight
        Heuristic weight.
    analytic_near, analytic_every
        Analytic expansion from every node with heuristic below ``analytic_near`` and from
        every ``analytic_every``-th expanded node otherwise.
    max_expansions, batch
        Work bound, and open nodes expanded together.

    Examples
    --------
    >>> ArticulatedConfig().hitch_resolution, len(ARTICULATED_PORTFOLIO) > 1
    (0.1, True)
    """

    xy_resolution: float = 1.0
    yaw_bins: int = 72
    hitch_resolution: float = 0.1
    lengths: tuple[float, ...] = (1.0, 2.0)
    length_clearance_factor: float = 1.0
    n_steer: int = 5
    reverse_factor: float = 1.1
    gear_cost: float = 2.0
    steer_cost: float = 0.1
    weight: float = 2.0
    analytic_near: float = 20.0
    analytic_every: int = 3
    max_expansions: int = 20000
    batch: int = 8


#: Searches run one after another: a greedy quick one, then finer and less greedy ones.
ARTICULATED_PORTFOLIO: tuple[ArticulatedConfig, ...] = (
    ArticulatedConfig(xy_resolution=2.0, yaw_bins=36, hitch_resolution=0.2, lengths=(2.0, 4.0),
                      weight=3.0, max_expansions=3000),
    ArticulatedConfig(xy_resolution=1.5, yaw_bins=48, hitch_resolution=0.15, lengths=(1.5, 3.0),
                      weight=3.0, max_expansions=8000),
    ArticulatedConfig(weight=2.0, max_expansions=20000),
)


@dataclass(frozen=True)
class TrailerGoal:
    """The goal of an articulated search: the full goal state and the tolerances.

    Examples
    --------
    >>> g = TrailerGoal(np.array([10.0, 5, 0, 0]), 0.0, 0.0, np.array([0.1]))
    >>> g.contains(np.array([[10.0, 5, 0, 0.05], [10.0, 5, 0, 0.2]])).tolist()
    [True, False]
    """

    state: FloatArray
    position_tolerance: float
    heading_tolerance: float
    trailer_tolerance: FloatArray

    def targets(self) -> list[FloatArray]:
        """Tractor poses ``(3,)`` analytic curves aim at: the goal pose, and with tolerances
        the poses at the edges of the tractor's goal region (side, along, heading), so that
        a curve whose trailers miss at one may land them at another.

        Examples
        --------
        >>> len(TrailerGoal(np.array([0.0, 0, 0, 0]), 0.0, 0.0, np.array([0.1])).targets())
        1
        >>> len(TrailerGoal(np.array([0.0, 0, 0, 0]), 0.5, 0.1, np.array([0.1])).targets())
        7
        """
        g = self.state[:3]
        out = [g.copy()]
        p, h = 0.8 * self.position_tolerance, 0.8 * self.heading_tolerance
        c, s = math.cos(g[2]), math.sin(g[2])
        moves = []
        if h > 0:
            moves += [(0.0, 0.0, h), (0.0, 0.0, -h)]
        if p > 0:
            moves += [(-s * p, c * p, 0.0), (s * p, -c * p, 0.0), (c * p, s * p, 0.0),
                      (-c * p, -s * p, 0.0)]
        out += [g + np.asarray(mv) for mv in moves]
        return [np.asarray(t, dtype=float) for t in out]

    def trailers_ok(self, states: FloatArray, slack: float = 1e-9) -> NDArray[np.bool_]:
        """Whether every trailer heading of ``states (N, 3 + k)`` is within its tolerance.

        Examples
        --------
        >>> g = TrailerGoal(np.array([0.0, 0, 0, 0]), 0.0, 0.0, np.array([0.1]))
        >>> g.trailers_ok(np.array([[5.0, 5, 3, -0.05]])).tolist()
        [True]
        """
        err = np.abs(wrap_angle(states[:, 3:] - self.state[3:]))
        return np.asarray(np.all(err <= self.trailer_tolerance + slack, axis=1), dtype=bool)

    def contains(self, states: FloatArray, slack: float = 1e-9) -> NDArray[np.bool_]:
        """Whether ``states (N, 3 + k)`` lie in the goal region (``slack`` on every bound).

        Examples
        --------
        >>> g = TrailerGoal(np.array([0.0, 0, 0, 0]), 0.5, 0.1, np.array([0.1]))
        >>> g.contains(np.array([[0.3, 0, 0.05, 0.0], [0.6, 0, 0, 0]])).tolist()
        [True, False]
        """
        s = np.atleast_2d(states)
        d = np.hypot(s[:, 0] - self.state[0], s[:, 1] - self.state[1])
        head = np.abs(wrap_angle(s[:, 2] - self.state[2]))
        ok = (d <= self.position_tolerance + slack) & (head <= self.heading_tolerance + slack)
        return np.asarray(ok & self.trailers_ok(s, slack), dtype=bool)


def chain_geometry(vehicle: CarWithTrailers) -> tuple[FloatArray, FloatArray]:
    """``(offsets, links)`` of a car with trailers: where each hitch sits on its tower and
    each trailer's hitch-to-axle length.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> [a.tolist() for a in chain_geometry(vehicle("truck-trailer"))]
    [[0.0], [8.0]]
    """
    trailers = tuple(vehicle.trailers)
    offs = [float(vehicle.hitch_offset)] + [float(t.hitch_offset) for t in trailers[:-1]]
    return np.asarray(offs, dtype=float), np.asarray([float(t.length) for t in trailers])


def arc_states(vehicle: CarWithTrailers, states: FloatArray, kappa: float, length: float,
               step: float) -> FloatArray:
    """States ``(m + 1, n, 3 + k)`` along a tractor arc of signed ``length`` from each of
    ``states (n, 3 + k)``, spaced at most ``step`` apart, the first row the start states
    (what ``CarWithTrailers.integrate_arc`` gives, computed by the compiled kernel).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> s = arc_states(truck, truck.in_line(np.zeros((1, 3))), 0.0, -2.0, 0.5)
    >>> s.shape, s[-1, 0].round(9).tolist()
    ((5, 1, 4), [-2.0, 0.0, 0.0, 0.0])
    """
    q = np.atleast_2d(np.asarray(states, dtype=float))
    n = max(1, math.ceil(abs(length) / step - 1e-9))
    offs, links = chain_geometry(vehicle)
    return arc_rows(q, np.array([1.0 if length >= 0 else -1.0]), np.array([float(kappa)]),
                    np.array([abs(float(length))]), n, offs, links)


def _arc_of(vehicle: CarWithTrailers, q: FloatArray, kappa: float, length: float,
            step: float) -> FloatArray:
    return arc_states(vehicle, q[None], kappa, length, step)[:, 0]


def _segments(curve: SteeringPath) -> list[tuple[float, float]]:
    r = float(curve.radius)
    kappa = {"L": 1.0 / r, "S": 0.0, "R": -1.0 / r}
    return [(kappa[k], float(s)) for k, s in zip(curve.kinds, curve.segments, strict=True)
            if abs(s) > 1e-12]


def curve_states(vehicle: CarWithTrailers, state: FloatArray, curve: SteeringPath,
                 step: float) -> FloatArray:
    """States ``(M, 3 + k)`` along a tractor steering curve from the articulated ``state``,
    the trailers integrated segment by segment (every segment's ends included).

    Examples
    --------
    >>> import nhplan
    >>> truck = nhplan.vehicle("truck-trailer")
    >>> curve = nhplan.reeds_shepp_path((0, 0, 0), (-3, 0, 0), truck.min_turning_radius)
    >>> s = curve_states(truck, truck.in_line(np.zeros((1, 3)))[0], curve, 0.5)
    >>> s[-1].round(9).tolist()
    [-3.0, 0.0, 0.0, 0.0]
    """
    parts = [np.asarray(state, dtype=float)[None]]
    q = parts[0]
    for kappa, length in _segments(curve):
        seg = arc_states(vehicle, q, kappa, length, step)[:, 0]
        parts.append(seg[1:])
        q = seg[-1:]
    return np.concatenate(parts)


def _limits(vehicle: CarWithTrailers, step: float) -> FloatArray:
    """Hitch limits tightened by how far each angle can move in half a check step."""
    lim = np.array([t.max_hitch_angle for t in vehicle.trailers], dtype=float)
    return cast(FloatArray, lim - np.asarray(hitch_angle_margins(vehicle, step)))


class ArticulatedSearch:
    """One articulated Hybrid A* search from ``source`` to ``goal`` (module notes).

    Parameters
    ----------
    m
        The checks (:class:`~nhplan.planning.hybrid.search.Motions`) of the articulated vehicle.
    cfg
        The search settings.
    vehicle
        The car with trailers.
    source
        Start state ``(3 + k,)``.
    goal
        The goal.
    heuristic
        ``states (N, 3 + k) -> (N,)``.
    steer
        Tractor steering curve ``(q0 (3,), q1 (3,)) -> SteeringPath | None``.

    Examples
    --------
    See :func:`nhplan.planning.hybrid.articulated_solver.solve_articulated`, which builds one.
    """

    def __init__(
        self,
        m: Motions,
        cfg: ArticulatedConfig,
        vehicle: CarWithTrailers,
        source: FloatArray,
        goal: TrailerGoal,
        heuristic: Callable[[FloatArray], FloatArray],
        steer: Callable[[FloatArray, FloatArray], SteeringPath | None],
    ) -> None:
        self.m, self.cfg, self.veh = m, cfg, vehicle
        self.k = int(vehicle.n_trailers)
        self.source = np.asarray(source, dtype=float)
        self.goal = goal
        self.h = heuristic
        self.steer = steer
        self.lim_c = _limits(vehicle, m.ds)
        self.offs, self.links = chain_geometry(vehicle)
        self.targets = goal.targets()
        r = float(m.r_min)
        half = cfg.n_steer // 2
        self.prims: list[list[tuple[float, float, int]]] = []
        for L in cfg.lengths:
            ps = []
            for gear in (1, -1):
                for s in range(-half, half + 1):
                    Ls = max(L, 1.5 * cfg.xy_resolution) if s == 0 else L
                    ps.append((s / half / r, gear * Ls, s))
            self.prims.append(ps)
        b = m.world.bounds
        self.x0, self.y0 = b.xmin, b.ymin
        self.nx = math.ceil(b.width / cfg.xy_resolution) + 2
        self.ny = math.ceil(b.height / cfg.xy_resolution) + 2
        self.nh = math.ceil(2 * math.pi / cfg.hitch_resolution) + 1
        self.expansions = 0
        self.vertices = 0
        self.ended = "running"
        self.tree: list[tuple[float, float, float, float]] = []

    def _keys(self, q: FloatArray) -> list[int]:
        cfg = self.cfg
        ix = np.floor((q[:, 0] - self.x0) / cfg.xy_resolution).astype(np.int64)
        iy = np.floor((q[:, 1] - self.y0) / cfg.xy_resolution).astype(np.int64)
        it = np.floor((q[:, 2] + math.pi) / (2 * math.pi) * cfg.yaw_bins).astype(np.int64)
        key = (ix * self.ny + iy) * cfg.yaw_bins + it % cfg.yaw_bins
        if self.k:
            hitch = np.asarray(self.veh.hitch_angles(q), dtype=float).reshape(len(q), self.k)
            ih = np.floor((hitch + math.pi) / cfg.hitch_resolution).astype(np.int64)
            for j in range(self.k):
                key = key * self.nh + ih[:, j]
        return cast(list[int], key.tolist())

    def _within(self, states: FloatArray, lim: FloatArray) -> NDArray[np.bool_]:
        hitch = np.abs(np.asarray(self.veh.hitch_angles(states), dtype=float))
        return np.asarray(np.all(hitch.reshape(len(states), self.k) <= lim, axis=1), dtype=bool)

    def _set_of(self, clearance: float) -> int:
        budget = self.cfg.length_clearance_factor * clearance + self.cfg.lengths[0]
        k = 0
        for idx, L in enumerate(self.cfg.lengths):
            if budget >= L:
                k = idx
        return k

    def _clearance(self, qs: FloatArray) -> FloatArray:
        """Raster clearance at the tractor's rear axle (a cheap lower bound of room)."""
        return np.asarray(self.m.field.cell_clearance(qs[:, :2]), dtype=float)

    def run(self, deadline: float) -> list[tuple[float, float]] | None:
        """Search until a goal connection, an empty open list, the budget or ``deadline``.

        Returns the motions ``(kappa, signed length)`` from the source to the goal (the last
        ones the analytic curve's segments), or ``None`` (see :attr:`ended`).

        Examples
        --------
        The solver runs one search per portfolio entry and reports how each ended:

        >>> import nhplan
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 60, 30))
        >>> r = nhplan.plan(world, "car-trailer", start=(10, 15, 0), goal=(30, 15, 0),
        ...                 planner="hybrid-astar", simplify=False)
        >>> r.stats["searches"][0]["ended"]
        'found'
        """
        cfg, m = self.cfg, self.m
        states: list[FloatArray] = [self.source]
        g: list[float] = [0.0]
        parent: list[int] = [-1]
        motion: list[tuple[float, float]] = [(0.0, 0.0)]
        gear: list[int] = [0]
        steer: list[int] = [0]
        h0 = float(self.h(self.source[None])[0])
        if not math.isfinite(h0):
            self.ended = "unreachable"
            return None
        if self.goal.contains(self.source[None])[0]:
            self.ended = "found"
            return []
        best_g: dict[int, float] = {self._keys(self.source[None])[0]: 0.0}
        closed: set[int] = set()
        heap: list[tuple[float, int, int]] = [(cfg.weight * h0, 0, 0)]
        hval: list[float] = [h0]
        counter = 1
        while heap:
            batch = pop_open(heap, closed, lambda nid: self._keys(states[nid][None])[0],
                             cfg.batch)
            if not batch:
                break
            self.expansions += len(batch)
            if self.expansions > cfg.max_expansions:
                self.ended = "budget"
                return None
            if time.perf_counter() > deadline:
                self.ended = "time"
                return None
            qs = np.array([states[nid] for nid, _ in batch])
            coarse: list[FloatArray] = []
            fine_of: list[Callable[[], FloatArray]] = []
            meta: list[tuple[int, Any]] = []  # (batch index, curve or (kappa, L, steer, end))
            tries = [bi for bi, (nid, _) in enumerate(batch)
                     if hval[nid] < cfg.analytic_near
                     or (self.expansions - len(batch) + bi) % cfg.analytic_every == 0]
            curves = []
            for bi in tries:
                m.count("analytic_tries")
                for tgt in self.targets:
                    curve = self.steer(qs[bi, :3], tgt)
                    if curve is not None:
                        curves.append((bi, curve))
            if curves:
                segs = [_segments(c) for _, c in curves]
                width = max(len(sg) for sg in segs)
                kap = np.zeros((len(curves), width))
                lng = np.zeros((len(curves), width))
                for r_, sg in enumerate(segs):
                    for c_, (kp, ln) in enumerate(sg):
                        kap[r_, c_], lng[r_, c_] = kp, ln
                # A coarse first test (RK4 steps of 0.5 m, a little slack), then the dense one.
                ends = curve_ends(qs[[bi for bi, _ in curves]], kap, lng, self.offs, self.links,
                                  max_substep=0.5)
                in_goal = self.goal.contains(ends, slack=0.01)
                m.count("analytic_trailer_off", int(np.sum(~in_goal)))
                for (bi, curve), good in zip(curves, in_goal.tolist(), strict=True):
                    if not good:
                        continue
                    cs = curve_states(self.veh, qs[bi], curve, m.ds)
                    if not self.goal.contains(cs[-1:])[0]:
                        m.count("analytic_trailer_off")
                        continue
                    if not self._within(cs, self.lim_c).all():
                        m.count("analytic_jackknife")
                        continue
                    coarse.append(cs)
                    fine_of.append(partial(curve_states, self.veh, qs[bi], curve, m.ds_fine))
                    meta.append((bi, curve))
            sets = [self._set_of(c) for c in self._clearance(qs).tolist()]
            for si in sorted(set(sets)):
                rows = [bi for bi in range(len(batch)) if sets[bi] == si]
                prims = self.prims[si]
                P = len(prims)
                kap = np.tile([p[0] for p in prims], len(rows))
                lens = np.tile([p[1] for p in prims], len(rows))
                n_s = max(1, math.ceil(float(np.max(np.abs(lens))) / m.ds - 1e-9))
                # Every node with every primitive of its set in one kernel call.
                tr = arc_rows(np.repeat(qs[rows], P, axis=0), np.sign(lens), kap, np.abs(lens),
                              n_s, self.offs, self.links)
                flat = tr.reshape(-1, tr.shape[2])
                within = self._within(flat, self.lim_c).reshape(tr.shape[0], -1)
                ok_lim: list[bool] = np.all(within, axis=0).tolist()
                ends = tr[-1]
                end_keys = self._keys(ends)
                for pair in range(len(rows) * P):
                    bi = rows[pair // P]
                    kappa, L, st = prims[pair % P]
                    if end_keys[pair] in closed or end_keys[pair] == batch[bi][1]:
                        continue
                    if not ok_lim[pair]:
                        m.count("pruned_jackknife")
                        continue
                    coarse.append(tr[:, pair])
                    fine_of.append(partial(_arc_of, self.veh, qs[bi], kappa, L, m.ds_fine))
                    meta.append((bi, (kappa, L, st, ends[pair])))
            if not meta:
                continue
            n = len(meta)
            grp = np.repeat(np.arange(n), [len(c) for c in coarse])

            def fine(mask: NDArray[np.bool_], fine_of: list[Callable[[], FloatArray]] = fine_of,
                     ) -> tuple[FloatArray, NDArray[np.intp]]:
                sel = np.flatnonzero(mask)
                # No hitch test needed here: the coarse states kept every hitch angle within
                # its limit less half a coarse step's change, so none passes it in between.
                parts = [fine_of[i]() for i in sel]
                return np.concatenate(parts), np.repeat(sel, [len(p_) for p_ in parts])

            ok, _, _ = m.valid_groups(np.concatenate(coarse), grp, n, fine)
            for i, (bi, obj) in enumerate(meta):
                if isinstance(obj, tuple) or not ok[i]:
                    continue
                m.count("curves_valid")
                self.ended = "found"
                return self._chain(batch[bi][0], parent, motion) + _segments(obj)
            kids = [(bi, obj) for i, (bi, obj) in enumerate(meta)
                    if isinstance(obj, tuple) and ok[i]]
            m.count("children_tried", sum(1 for _, o in meta if isinstance(o, tuple)))
            m.count("children_valid", len(kids))
            if not kids:
                continue
            kid_states = np.array([obj[3] for _, obj in kids])
            kid_keys = self._keys(kid_states)
            hs = self.h(kid_states).tolist()
            in_goal = self.goal.contains(kid_states)
            for (bi, (kappa, L, st, end)), ck, hk, done in zip(kids, kid_keys, hs, in_goal,
                                                                strict=True):
                nid, key = batch[bi]
                if not math.isfinite(hk):
                    m.count("pruned_heuristic")
                    continue
                if ck == key or ck in closed:
                    m.count("pruned_closed")
                    continue
                gr = 1 if L > 0 else -1
                cost = abs(L) * (cfg.reverse_factor if gr < 0 else 1.0)
                if gear[nid] != 0 and gr != gear[nid]:
                    cost += cfg.gear_cost
                cost += cfg.steer_cost * abs(st - steer[nid])
                gc = g[nid] + cost
                if gc >= best_g.get(ck, math.inf):
                    m.count("pruned_cost")
                    continue
                best_g[ck] = gc
                cid = len(states)
                self.vertices = cid + 1
                states.append(end)
                g.append(gc)
                parent.append(nid)
                motion.append((kappa, L))
                gear.append(gr)
                steer.append(st)
                hval.append(hk)
                q = qs[bi]
                self.tree.append((q[0], q[1], end[0], end[1]))
                if done:
                    self.ended = "found"
                    return self._chain(cid, parent, motion)
                heapq.heappush(heap, (gc + cfg.weight * hk, counter, cid))
                counter += 1
        self.ended = "exhausted"
        return None

    @staticmethod
    def _chain(nid: int, parent: list[int], motion: list[tuple[float, float]],
               ) -> list[tuple[float, float]]:
        out = []
        while parent[nid] >= 0:
            out.append(motion[nid])
            nid = parent[nid]
        return out[::-1]


def drive(vehicle: CarWithTrailers, start: FloatArray, motions: list[tuple[float, float]],
          step: float) -> Trajectory:
    """The path of ``motions`` (``(kappa, signed length)``) from ``start``, integrated once
    more in order at spacing ``step``, so consecutive pieces join exactly.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> path = drive(truck, truck.in_line(np.zeros((1, 3)))[0], [(0.0, 2.0), (0.0, -1.0)], 0.05)
    >>> round(path.length, 9), path.cusps, path.states.shape[1]
    (3.0, 1, 4)
    """
    q = np.asarray(start, dtype=float)[None]
    parts = [q]
    for kappa, length in motions:
        seg = arc_states(vehicle, q, kappa, length, step)[:, 0]
        parts.append(seg[1:])
        q = seg[-1:]
    return Trajectory.of(np.concatenate(parts))
