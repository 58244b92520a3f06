"""Shortcut a kinodynamic path with exact curves while keeping it drivable by the model.

The path's states are thinned to waypoints (every ``spacing`` metres, every cusp, the end).
A shortest chain of links from the first waypoint to the last is then found by dynamic
programming over the waypoints in path order: a link from waypoint ``i`` to a later ``j`` is
the exact Reeds-Shepp (Dubins, forward only) curve between their poses, driven as the model's
controls by :func:`~nhplan.planning.kinodynamic.curves.curve_plan` and accepted only when every
phase integrates free of collisions (the same propagation and inflated checker as the planner:
the motion between steps is covered by the motion margin).  For the kinematic car the original
piece between consecutive waypoints is a link too (it was checked when the planner built it),
so the chain is never longer than the path.  The second-order car has no such piece: its
original states carry speeds a curve driven from standstill cannot join, so every link is a
curve driven from standstill to standstill (wheels turned while standing, a trapezoidal speed
profile on each segment); its polished path stops at every link end, and a path whose
waypoints cannot all be chained is left as it was.

Work is bounded by ``max_links`` link checks (and the deadline), so a seeded run repeats.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.dynamics import propagate_while_valid
from nhplan.planning.kinodynamic.curves import curve_plan
from nhplan.planning.kinodynamic.setup import Edge, KinoSetup, trajectory_of
from nhplan.trajectory import motion_lengths

__all__ = ["polish"]

FloatArray = NDArray[np.float64]

#: Spacing (m) of the cheap first check of a link along its curve.
_COARSE = 0.5


def _piece(controls: FloatArray, times: FloatArray, a: int, b: int) -> list[Edge]:
    """The original controls between output states ``a`` and ``b``, equal ones merged."""
    out: list[Edge] = []
    for m in range(a, b):
        d = float(times[m + 1] - times[m])
        if out and np.array_equal(out[-1].control, controls[m]):
            out[-1] = Edge(out[-1].control, out[-1].duration + d)
        else:
            out.append(Edge(np.array(controls[m], dtype=float), d))
    return out


def _waypoints(cfg: FloatArray, s: FloatArray, gears: NDArray[np.int8],
               spacing: float) -> NDArray[np.int64]:
    marks = np.searchsorted(s, np.arange(0.0, s[-1], spacing))
    cusps = np.flatnonzero(gears[1:] != gears[:-1]) + 1
    return np.unique(np.concatenate([[0, len(cfg) - 1], marks, cusps]).astype(np.int64))


def polish(ks: KinoSetup, edges: list[Edge], radius: float, *, spacing: float = 1.0,
           window: float = 15.0, tries: int = 8, max_links: int = 2000,
           deadline: float = math.inf,
           stats: dict[str, Any] | None = None) -> tuple[float, list[Edge]] | None:
    """A shorter drivable version of the path ``edges`` from ``ks.start``, or None.

    Parameters
    ----------
    ks
        The planner's setup (model, checker, step, start).
    edges
        The path as ``(control, duration)`` edges from the start.
    radius
        The turning radius of the curves (the car's minimum).
    spacing
        Waypoint spacing (m) along the path.
    window
        Links reach back at most this far (m, along the path): farther ones mostly meet
        obstacles; a second call on the result reaches farther.
    tries
        Curves tried per waypoint (cheapest first) before it keeps its best link so far
        (second-order car: after the link from the previous waypoint, always tried).
    max_links, deadline
        Bounds on the work: link checks, and the ``time.perf_counter()`` to stop at.
    stats
        If given, gets ``polish_links`` (links checked) and ``polish_free`` (of them free).

    Returns
    -------
    (float, list of Edge) or None
        The polished length (m) and edges, when shorter than the path by more than 1 mm.

    Examples
    --------
    A path that wanders (out and back along a straight line) polishes to the straight drive:

    >>> import nhplan
    >>> from nhplan.planning.kinodynamic.setup import build_setup
    >>> from nhplan.planning.problem import PlannerConfig, Problem
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 30, 10))
    >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(12, 5, 0),
    ...                    goal_tolerance=(0.5, 0.2))
    >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
    >>> wander = [Edge(np.array([2.0, 0.0]), 7.0), Edge(np.array([-2.0, 0.0]), 2.0)]
    >>> length, better = polish(ks, wander, p.vehicle.min_turning_radius)
    >>> round(length, 6), [(e.control.tolist(), round(e.duration, 6)) for e in better]
    (10.0, [([2.0, 0.0], 5.0)])
    """
    from nhplan import metrics

    model: Any = ks.model
    traj, full = trajectory_of(ks, edges)
    cfg = full[:, :3]
    if len(cfg) < 3 or traj.controls is None or traj.times is None:
        return None
    s = np.concatenate([[0.0], np.cumsum(motion_lengths(cfg))])
    way = _waypoints(cfg, s, traj.gears, spacing)
    poses = cfg[way]
    M = len(way)
    second = ks.dynamics == "second_order"
    reverse = model.v_min < 0
    curve = metrics.reeds_shepp_path if reverse else metrics.dubins_path
    dist = metrics.reeds_shepp_distance if reverse else metrics.dubins_distance
    best = np.full(M, np.inf)
    best[0] = 0.0
    link: list[Any] = [None] * M
    checked = free = 0

    def state_at(k: int) -> FloatArray:
        if not second:
            return np.array(poses[k], dtype=float)
        return np.concatenate([poses[k], [0.0, 0.0]])

    def drivable(i: int, j: int) -> bool:
        got = curve_plan(ks, state_at(i), radius, curve, poses[j])
        if got is None:
            return False
        plan_edges, starts, _, path = got
        coarse, _ = path.sample(_COARSE)
        if not np.all(ks.checker.is_valid(np.asarray(coarse, dtype=float))):
            return False
        prop = propagate_while_valid(
            model, np.array(starts), np.array([e.control for e in plan_edges]),
            np.array([e.duration for e in plan_edges]), ks.dt, ks.method, ks.checker,
            max_step=ks.step_length,
        )
        return bool(prop.completed.all())

    sw = s[way]
    for j in range(1, M):
        if not second:
            best[j] = best[j - 1] + (sw[j] - sw[j - 1])
            link[j] = ("piece", j - 1)
        lo = int(np.searchsorted(sw, sw[j] - window))  # links reach back at most ``window`` m
        lo = min(lo, j - 1)
        d = np.asarray(dist(poses[lo:j], np.broadcast_to(poses[j], (j - lo, 3)).copy(),
                            radius), dtype=float).reshape(-1)
        cand = best[lo:j] + d
        if second and checked < max_links:  # the neighbour first, or the chain breaks here
            checked += 1
            if drivable(j - 1, j):
                free += 1
                best[j], link[j] = cand[j - 1 - lo], ("curve", j - 1)
        for tried, o in enumerate(np.argsort(cand, kind="stable")):
            if tried >= tries or not cand[o] < best[j] - 1e-6 or checked >= max_links \
                    or time.perf_counter() >= deadline:
                break
            checked += 1
            if drivable(lo + int(o), j):
                free += 1
                best[j], link[j] = cand[o], ("curve", lo + int(o))
                break
    if stats is not None:
        stats["polish_links"] = stats.get("polish_links", 0) + checked
        stats["polish_free"] = stats.get("polish_free", 0) + free
    if not math.isfinite(best[-1]) or best[-1] >= s[-1] - 1e-3:
        return None
    chain = []
    j = M - 1
    while j > 0:
        chain.append((link[j][0], link[j][1], j))
        j = link[j][1]
    out: list[Edge] = []
    x = ks.start.copy()  # second-order car: stopped at each link end, its wheels as they are
    for kind, i, j in reversed(chain):
        if kind == "piece":
            out.extend(_piece(traj.controls, traj.times, int(way[i]), int(way[j])))
            continue
        got = curve_plan(ks, x if second else poses[i], radius, curve, poses[j])
        assert got is not None  # checked above; the wheels' start angle changes no geometry
        out.extend(got[0])
        if second:
            x = np.concatenate([poses[j], [0.0, float(got[1][-1][4])]])
    merged: list[Edge] = []  # consecutive links along one straight or arc become one edge
    for e in out:
        if merged and np.array_equal(merged[-1].control, e.control):
            merged[-1] = Edge(merged[-1].control, merged[-1].duration + e.duration)
        else:
            merged.append(e)
    return float(best[-1]), merged
