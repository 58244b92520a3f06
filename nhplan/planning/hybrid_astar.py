"""Hybrid A*: a search over (x, y, yaw) cells with continuous states inside, for parking.

How it works
------------
* **Frame.**  The problem is moved to a local frame (``World.translated``) whose origin is the
  lower-left corner of the bounds, so that worlds far from the origin (UTM-like, 1e6 m) plan with
  the same numerics as the same world near the origin; results are moved back.
* **Direction.**  The search grows from the *more constrained* end (the one with the smaller
  clearance, usually the parking slot) towards the other, and the Reeds-Shepp analytic expansion
  aims at the open end, where it succeeds.  A car path driven backwards is a car path (gears
  flipped), so a path found from the goal is reversed at the end.
* **Primitives.**  Forward and reverse arcs at ``n_steer`` curvature levels from ``-1/r_min`` to
  ``+1/r_min`` (exact circular arcs and lines, :mod:`nhplan.planning.primitives`), with an arc
  length picked per node from a few lengths by the node's clearance (short moves in a slot, long
  ones in the open).
* **Costs** (weights in :class:`HybridAStarConfig`): arc length, times ``reverse_factor`` when
  reversing, plus ``gear_cost`` metres per gear switch and ``steer_cost`` metres per steering
  level changed (defaults 1.05, 0.5 m and 0.05 m; 0.1 m per cusp in the tight-space search,
  whose escapes need many).  All weights are mild, so the search prefers short paths; the
  improvement pass removes what the grid costs anyway, and the reported length is the plain
  arc length.
* **Heuristic.**  ``max(RS distance, obstacle-aware 2D distance)``
  (:mod:`nhplan.planning.heuristics`), times ``weight``.
* **Analytic expansion.**  From every expanded node whose heuristic is below ``analytic_near``
  and from every ``analytic_every``-th node otherwise, the exact RS curve to the target is
  sampled and checked in one batch; the first one that is free ends the search.
* **Batches.**  The ``batch`` best open nodes are expanded together, so that all their
  primitives and analytic curves go to the checker in one call per check level (a checker call
  has a large fixed cost in Python).
* **Tight spaces.**  If the quick coarse search fails (its open list empties, as in a slot only
  0.5 m longer than the car, TPCAP Case 7), :data:`TIGHT` searches again with every move cut
  back to its longest valid start ("drive until nearly touching"), 2 cm / 1 degree cells where
  the rear axle is near obstacles, and cheap cusps: the many-move wiggle out of the slot.
* **Improvement** (while time remains): RS shortcuts between states of the path (checked the
  same way), kept only when shorter, then further searches with other settings; the shortest
  path found is returned, and each search's path is polished by RS shortcuts between random
  pairs of its states (seeded).  Every phase is bounded by work, not time, so a run that
  finishes inside its time limit is deterministic for a given seed.

Correctness between check poses
-------------------------------
Poses are checked every ``ds`` of arc length with the footprint inflated by a margin ``m``.  For a
motion at curvature ``kappa`` (``|kappa| <= 1/r_min``), a body point ``P`` (rear-axle frame)
rotates about the instantaneous centre ``C = (0, 1/kappa)``; its speed per unit arc length is
``|kappa| * |P - C| = |kappa P - e_y|``, a convex function of ``kappa``, so its maximum over
``[-1/r_min, 1/r_min]`` is at full lock or straight: ``v_max = max(1, max_P |P -+ r_min e_y| /
r_min)``, and over the rectangle at a corner.  Between two check poses ``ds`` apart each point
travels at most ``ds * v_max``, so every point it passes lies within ``ds * v_max / 2`` of its
position at one of the two check poses.  Hence with ``m = ds * v_max / 2`` the union of the two
inflated footprints covers the swept area between them, and if both are free of obstacles and
inside the bounds (the checker tests the whole inflated footprint against the bounds), so is the
motion.  For the TPCAP car (corners at x = -0.929 / 3.76, y = +-0.971, r_min = 3.0056)
``v_max = 5.473 / 3.0056 = 1.821``: ``ds = 0.1 m`` needs ``m = 0.091 m`` and ``ds = 0.02 m``
needs ``m = 0.018 m``.  Each motion is first checked coarsely (``ds = check_step``); motions that
fail are re-checked finely (``ds = fine_check_step``, smaller margin); both are sound because
both end poses of every interval are checked at that level: every node is clear by the fine
margin (the start and goal are checked so at the outset), and a motion's coarse check includes
its parent pose unless that pose passed a coarse check itself.  RS curves are checked the same
way, their samples including both end poses.  The checker tests the whole inflated footprint
against the bounds too, so no corner leaves the box.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.collision.margin import rectangle_motion_margin
from nhplan.errors import InputError
from nhplan.geometry import Pose
from nhplan.planning.heuristics import Heuristic, distance_field
from nhplan.planning.hybrid_path import Piece, cusp_count, random_shortcut, shortcut
from nhplan.planning.hybrid_search import OUTPUT_STEP, Motions, Search, search_path
from nhplan.planning.result import Result, Status
from nhplan.vehicles import Car
from nhplan.world import World

__all__ = ["DEFAULT_PORTFOLIO", "HybridAStarConfig", "hybrid_astar_plan"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class HybridAStarConfig:
    """Settings of one Hybrid A* search (all lengths in metres).

    Attributes
    ----------
    xy_resolution, yaw_bins
        Cell size of the search grid (x, y) and number of yaw cells.
    fine_xy_resolution, fine_yaw_bins, fine_clearance
        Finer cells used where the rear axle is closer than ``fine_clearance`` to an obstacle
        (slots), so that short primitives there reach new cells.
    lengths
        Primitive arc lengths available; a node uses the longest ``L`` with
        ``L <= length_clearance_factor * clearance(node) + lengths[0]``.
    min_length
        A primitive that collides is cut back to its longest valid start (in fine check steps)
        and kept if at least this long: "drive until nearly touching", as in a tight slot.
    n_steer
        Curvature levels (odd): 3 = full left, straight, full right; 5 adds half steer.
    reverse_factor, gear_cost, steer_cost
        Cost of reversing (factor on length), per gear switch (m), per steering level changed (m).
    weight
        Heuristic weight (1 = A*, larger = greedier).
    analytic_near, analytic_every
        Analytic RS expansion from every node with heuristic below ``analytic_near`` (m) and from
        every ``analytic_every``-th expanded node otherwise; near nodes need a clearance of
        ``analytic_clearance`` (m) too (a car deep in a slot cannot leave on one RS curve).
    field_resolution
        Cell size of the 2D distance field.
    max_expansions
        Work bound of one search.
    batch
        Open nodes expanded together (their checks share one checker call per level).
    """

    xy_resolution: float = 0.5
    yaw_bins: int = 72
    fine_xy_resolution: float = 0.1
    fine_yaw_bins: int = 180
    fine_clearance: float = 1.4
    lengths: tuple[float, ...] = (0.15, 0.35, 0.8, 1.6)
    min_length: float = 0.08
    length_clearance_factor: float = 1.0
    n_steer: int = 5
    reverse_factor: float = 1.05
    gear_cost: float = 0.5
    steer_cost: float = 0.05
    weight: float = 1.5
    analytic_near: float = 8.0
    analytic_clearance: float = 0.0
    analytic_every: int = 5
    field_resolution: float = 0.25
    max_expansions: int = 20000
    batch: int = 4


#: Tight-space settings: every move is "drive until nearly touching" (primitives of 0.6 m cut
#: back to their longest valid start), full lock or straight, on 2 cm / 1 degree cells near
#: obstacles, with cheap cusps: the wiggle that gets a car out of a slot barely longer than it.
TIGHT = HybridAStarConfig(
    fine_clearance=1.4,
    fine_xy_resolution=0.02,
    fine_yaw_bins=360,
    min_length=0.02,
    lengths=(0.6,),
    n_steer=3,
    gear_cost=0.1,
    analytic_clearance=0.25,
    analytic_every=10,
    max_expansions=40000,
    batch=8,
)

#: Searches run one after the other: a quick coarse one, the tight-space one if that failed,
#: then (while time remains) less greedy ones that can only make the returned path shorter.
#: Fine cells are off (``fine_clearance=0``) and truncation is off (``min_length=inf``) in the
#: coarse searches.
DEFAULT_PORTFOLIO: tuple[HybridAStarConfig, ...] = (
    HybridAStarConfig(weight=2.0, n_steer=3, fine_clearance=0.0, min_length=math.inf,
                      lengths=(0.5, 1.0, 2.0), max_expansions=1500),
    TIGHT,
    HybridAStarConfig(weight=1.1, xy_resolution=0.4, analytic_every=3, n_steer=3,
                      fine_clearance=0.0, min_length=math.inf, lengths=(0.5, 1.0, 2.0),
                      max_expansions=4000),
    HybridAStarConfig(weight=1.1, xy_resolution=0.4, analytic_every=3, fine_clearance=0.0,
                      min_length=math.inf, lengths=(0.35, 0.8, 1.6), max_expansions=6000),
    HybridAStarConfig(weight=1.0, analytic_every=2, fine_clearance=0.0, min_length=math.inf,
                      lengths=(0.35, 0.8, 1.6), max_expansions=4000),
)


def _as_pose(value: Any, name: str) -> Pose:
    if value is None:
        raise InputError("no pose given and the world has none", field=name)
    return Pose.of(value)


def hybrid_astar_plan(
    world: World,
    vehicle: Car | None = None,
    start: Pose | Sequence[float] | None = None,
    goal: Pose | Sequence[float] | None = None,
    *,
    time_limit: float = 10.0,
    seed: int | None = None,
    check_step: float = 0.1,
    fine_check_step: float = 0.02,
    portfolio: Sequence[HybridAStarConfig] = DEFAULT_PORTFOLIO,
    improve: bool = True,
    polish_tries: int = 300,
    final_polish_tries: int = 1500,
    defer_refine: int = 0,
    record_tree: bool = False,
) -> Result:
    """Plan a parking manoeuvre with Hybrid A* and Reeds-Shepp analytic expansion.

    Parameters
    ----------
    world
        Obstacles and bounds (start, goal and vehicle default to the world's).
    vehicle, start, goal
        The car and the rear-axle poses to plan between.
    time_limit
        Wall-clock budget (s) for the whole call; the first search stops at it, the improvement
        phases only run while time remains.
    seed
        Seeds the polishing shortcuts (``polish_tries``); the search itself uses no randomness.
    check_step, fine_check_step
        Arc-length spacing (m) of the coarse and fine collision checks; the footprint is inflated
        by :func:`nhplan.collision.rectangle_motion_margin` of each, which makes the checks
        cover the swept area.
    portfolio
        The searches to run (the first finds the first solution).
    improve
        Shortcut the path with RS curves and run the remaining searches while time remains.
    polish_tries
        After the greedy shortcuts of each search's path, RS shortcuts between this many random
        pairs of its states (drawn from a generator seeded with ``seed``, or 0).
    final_polish_tries
        Random RS shortcuts tried on the best path once every search has run.
    defer_refine
        Paths found by the searches up to this portfolio index are shortcut only after it ran.
    record_tree
        Keep the search tree's edges in ``Result.tree``.

    Returns
    -------
    Result
        ``EXACT`` with dense states (<= 0.05 m apart) from the exact curves, ``TIMEOUT`` when no
        path was found, ``INVALID_START``/``INVALID_GOAL`` when an end pose collides or leaves
        the bounds.  ``stats`` holds ``expansions``, ``checker_calls``, ``states_checked``,
        ``first_solution_time``, ``first_solution_length`` and ``improvements`` (``[time,
        length, phase]`` triples) and ``complete`` (every phase ran to its work bound before the
        time limit, so the result is reproducible).
    """
    from nhplan.collision import CollisionChecker
    from nhplan.metrics import reeds_shepp_distance, reeds_shepp_path

    t0 = time.perf_counter()
    deadline = t0 + float(time_limit)
    veh = vehicle if vehicle is not None else world.vehicle
    if veh is None:
        raise InputError("no vehicle given and the world names none", field="vehicle")
    if tuple(veh.state_names) != ("x", "y", "yaw"):
        raise InputError("hybrid-astar plans for a single-body car (x, y, yaw)", field="vehicle")
    p_start = _as_pose(start if start is not None else world.start, "start")
    p_goal = _as_pose(goal if goal is not None else world.goal, "goal")
    r_min = float(veh.min_turning_radius)
    rect = veh.bodies[0].rectangle

    # Local frame: origin at the lower-left corner of the bounds.
    ox, oy = world.bounds.xmin, world.bounds.ymin
    local = world.translated(-ox, -oy)
    q_start = np.array([p_start.x - ox, p_start.y - oy, p_start.yaw])
    q_goal = np.array([p_goal.x - ox, p_goal.y - oy, p_goal.yaw])
    stats: dict[str, Any] = {
        "expansions": 0,
        "tree_vertices": 0,
        "checker_calls": 0,
        "states_checked": 0,
        "resolution": check_step,
        "fine_resolution": fine_check_step,
    }

    def finish(status: Status, path: Piece | None) -> Result:
        elapsed = time.perf_counter() - t0
        if path is None or status is not Status.EXACT:
            states = np.zeros((0, 3))
            dirs = np.zeros(0, dtype=np.int8)
            length, cusps = math.inf, 0
        else:
            states = path.poses.copy()
            states[:, 0] += ox
            states[:, 1] += oy
            states[0] = p_start.as_array()
            states[-1] = p_goal.as_array()
            last = path.gears[-1:] if len(path.gears) else np.ones(1, dtype=np.int8)
            dirs = np.append(path.gears, last).astype(np.int8)
            length, cusps = path.length, cusp_count(path.gears)
        verification = None
        if len(states):
            from nhplan.verify import verify

            verification = verify(states, dirs, world, veh, p_start, p_goal)
        tree = None
        if record_tree and tree_edges:
            tree = np.asarray(tree_edges, dtype=float).reshape(-1, 2, 2) + np.array([ox, oy])
        return Result(
            status=status, states=states, directions=dirs, length=float(length), cusps=cusps,
            planning_time=elapsed, planner="hybrid-astar", metric="reeds_shepp", seed=seed,
            world=world, vehicle=veh, start=p_start, goal=p_goal, stats=stats,
            verification=verification, tree=tree,
        )

    tree_edges: list[tuple[float, float, float, float]] = []
    m_c = rectangle_motion_margin(rect, r_min, check_step)
    m_f = rectangle_motion_margin(rect, r_min, fine_check_step)
    stats["margin_coarse"] = m_c
    stats["margin_fine"] = m_f
    fine = CollisionChecker(local, veh, margin=m_f)
    ends = np.stack([q_start, q_goal])
    ends_fine = fine.is_valid(ends)
    stats["checker_calls"] += 1
    if not ends_fine.all():
        exact = CollisionChecker(local, veh, margin=0.0)
        valid_ends = exact.is_valid(ends)
        stats["checker_calls"] += 1
        if not valid_ends[0]:
            return finish(Status.INVALID_START, None)
        if not valid_ends[1]:
            return finish(Status.INVALID_GOAL, None)
        # The margin argument needs the end poses clear by the fine margin.
        stats["note"] = "start or goal closer to an obstacle than the fine check margin"
        return finish(Status.TIMEOUT, None)
    coarse = CollisionChecker(local, veh, margin=m_c)

    # Search from the more constrained end towards the open one.
    clear = np.asarray(fine.clearance(ends), dtype=float)
    from_goal = bool(clear[1] < clear[0])
    source, target = (q_goal, q_start) if from_goal else (q_start, q_goal)
    stats["search_from"] = "goal" if from_goal else "start"

    def steer(a: NDArray[np.float64], b: NDArray[np.float64]) -> Any:
        path = reeds_shepp_path(a, b, r_min)
        if path is None:
            return None
        # Use a curve only if it really ends at b (defence against a steering-function fault).
        end = np.asarray(getattr(path, "end", None) or path.sample(1e9)[0][-1], dtype=float)
        if math.hypot(end[0] - b[0], end[1] - b[1]) > 1e-6 or abs(
            math.remainder(end[2] - b[2], 2 * math.pi)
        ) > 1e-6:
            stats["steering_rejected"] = stats.get("steering_rejected", 0) + 1
            return None
        return path

    # At most ~250k field cells, so that large maps keep a quick set-up.
    area = local.bounds.width * local.bounds.height
    res0 = max(portfolio[0].field_resolution, math.sqrt(area / 250_000.0))
    stats["field_resolution"] = res0
    field = distance_field(local, (float(target[0]), float(target[1])), rect.inradius(), res0)
    heur = Heuristic(field, target, r_min, reeds_shepp_distance)
    motions = Motions(
        local, coarse, fine, check_step, fine_check_step, r_min, field, steer, stats, fine
    )

    def clearance(q: NDArray[np.float64]) -> NDArray[np.float64]:
        stats["clearance_calls"] = stats.get("clearance_calls", 0) + 1
        return np.asarray(fine.clearance(q), dtype=float)

    best: Piece | None = None
    rng = np.random.default_rng(0 if seed is None else int(seed))
    stats["improvements"] = []
    stats["searches"] = []

    def offer(path: Piece, what: str) -> None:
        nonlocal best
        if best is None or path.length < best.length - 1e-9:
            best = path
            stats["improvements"].append([time.perf_counter() - t0, path.length, what])

    def valid_curve(rs: Any) -> bool:
        return motions.valid_curve(rs)

    stats["setup_time"] = time.perf_counter() - t0
    def refine(path: Piece, n: int) -> None:
        """Greedy RS shortcuts (until no gain, at most 3 passes), then the seeded polish."""
        for _ in range(3):
            shorter = shortcut(
                path, steer, valid_curve, OUTPUT_STEP,
                deadline=lambda: time.perf_counter() > deadline,
            )
            if shorter.length >= path.length - 1e-6:
                break
            path = shorter
            offer(path, f"shortcut{n}")
        if polish_tries > 0:
            polished = random_shortcut(
                path, steer, valid_curve, OUTPUT_STEP, tries=polish_tries, rng=rng,
                deadline=lambda: time.perf_counter() > deadline,
            )
            offer(polished, f"polish{n}")

    # Paths of the searches up to ``defer`` are refined only after that search has run: a raw
    # path of a less greedy search is often already shorter than a refined first path.
    defer = min(defer_refine, len(portfolio) - 1)
    waiting: list[tuple[Piece, int]] = []
    for n, cfg in enumerate(portfolio):
        if best is not None and (not improve or time.perf_counter() > deadline):
            break
        if best is not None and cfg is TIGHT:
            continue  # the tight-space search is for finding a first path only
        search = Search(motions, cfg, source, target, heur, 1 if from_goal else -1, clearance)
        pieces = search.run(deadline)
        stats["expansions"] += search.expansions
        stats["tree_vertices"] += max(1, search.vertices)
        stats["searches"].append({"expansions": search.expansions, "found": pieces is not None})
        if record_tree:
            tree_edges.extend(search.tree)
        if pieces is not None:
            path = search_path(pieces, from_goal)
            if best is None:
                stats["first_solution_time"] = time.perf_counter() - t0
                stats["first_solution_length"] = path.length
            offer(path, f"search{n}")
            waiting.append((path, n))
        if improve and n >= defer:
            for path, k in sorted(waiting, key=lambda item: item[0].length):
                refine(path, k)
            waiting = []
    if improve:
        for path, k in sorted(waiting, key=lambda item: item[0].length):
            refine(path, k)
    if improve and best is not None and final_polish_tries > 0 and (
        time.perf_counter() < deadline
    ):
        polished = random_shortcut(
            best, steer, valid_curve, OUTPUT_STEP, tries=final_polish_tries, rng=rng,
            deadline=lambda: time.perf_counter() > deadline,
        )
        offer(polished, "polish")
    # Every phase ran to its work bound (so the result does not depend on the clock).
    stats["complete"] = time.perf_counter() <= deadline
    if best is None:
        return finish(Status.TIMEOUT, None)
    return finish(Status.EXACT, best)
