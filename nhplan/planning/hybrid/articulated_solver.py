"""Hybrid A* for cars with trailers behind the backend contract (``hybrid-astar`` calls it).

Margins: checks ``check_step`` (coarse) and ``fine_check_step`` apart along the tractor's path,
footprints inflated by :func:`nhplan.collision.margin.motion_margin` (the trailer bound) for
each step (plus the clearance asked for), which covers the swept area of every body between
two checks; every node is clear by the fine margin (the start and goal are checked so first)
and every motion's checks include both its ends, as in the car's search.

The searches of :data:`~nhplan.planning.hybrid.articulated.ARTICULATED_PORTFOLIO` run one after
the other; with ``simplify`` (the default) the later ones run while time remains and the
shortest path is kept.  There is no Reeds-Shepp shortcutting afterwards: a shortcut of the
tractor would leave the trailers at other headings than the path it replaces.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.collision.margin import motion_margin
from nhplan.errors import InputError
from nhplan.geometry import Rectangle
from nhplan.metrics import SteeringPath
from nhplan.planning.backend import CheckerSource, Outcome
from nhplan.planning.hybrid.articulated import (
    ARTICULATED_PORTFOLIO,
    ArticulatedConfig,
    ArticulatedSearch,
    TrailerGoal,
    drive,
)
from nhplan.planning.hybrid.articulated_heuristic import ArticulatedHeuristic, chain_speeds
from nhplan.planning.hybrid.heuristics import DistanceField, clearance_raster, distance_field
from nhplan.planning.hybrid.search import OUTPUT_STEP, Motions
from nhplan.planning.hybrid.trailer_table import trailer_table
from nhplan.planning.problem import PlannerConfig, Problem, goal_state, start_state
from nhplan.trajectory import Trajectory
from nhplan.vehicles import CarWithTrailers, VehicleModel

__all__ = ["articulated_margins", "search_count", "solve_articulated"]

FloatArray = NDArray[np.float64]

#: Default (fine, coarse) check steps (m) along the tractor's path.
FINE_STEP, COARSE_STEP = 0.05, 0.25
_SEARCH_OPTIONS = ("max_expansions", "weight", "xy_resolution", "yaw_bins", "hitch_resolution")


def _steps(config: PlannerConfig) -> tuple[float, float]:
    opts = config.planner_options
    fine = float(opts.get("fine_check_step", config.resolution or FINE_STEP))
    coarse = float(opts.get("check_step", max(COARSE_STEP, fine)))
    for name, value in (("fine_check_step", fine), ("check_step", coarse)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"must be > 0, got {value}", field=f"planner_options.{name}")
    return coarse, fine


def articulated_margins(vehicle: VehicleModel, config: PlannerConfig) -> tuple[float, float]:
    """(fine, coarse) footprint margins of the articulated search.

    Examples
    --------
    >>> from nhplan import PlannerConfig, vehicle
    >>> fine, coarse = articulated_margins(vehicle("truck-trailer"), PlannerConfig())
    >>> round(fine, 4), round(coarse, 4)
    (0.0391, 0.1955)
    """
    if not isinstance(vehicle, CarWithTrailers):
        raise InputError("expected a CarWithTrailers", field="vehicle")
    coarse, fine = _steps(config)
    extra = config.margin or 0.0
    return (extra + motion_margin(vehicle, fine), extra + motion_margin(vehicle, coarse))


#: Turning radius (m) the default portfolio's cells and primitive lengths are made for (the
#: ``truck-trailer`` preset's 5.1 m); other vehicles get them scaled by their radius, except
#: that the first search, the greedy one meant to find a path fast, is never made finer than
#: the reference: the ``tug-2`` preset (2.6 m radius, two carts, a 7 m train) on 1.05 m cells
#: with 1.05 / 2.1 m moves spent 2,200-2,400 expansions (1.5-3 s) swinging its carts round
#: the goal of ``maps/tug_yard.yaml`` before its first path, on the reference's 257.
REFERENCE_RADIUS = 5.0
#: A vehicle smaller than the reference runs the greedy search again on a ladder of lattices,
#: each about this much finer than the one before, down to its own scale: which lattice finds a
#: short path is close to chance (tug_yard, one greedy search per scale, 4 s each: 0.9 of
#: the reference 41.4 m, 0.85 40.1 m, 0.8 41.4 m, 0.7 44.9 m, 0.65 47.3 m, 0.6 none in 3,000
#: expansions, 0.52 48.1 m; the reference itself 53.9 m), and each is cheap (bounded
#: expansions), so trying several beats spending the time on one finer search (the finer
#: searches after the greedy one found nothing better there in 10 s).
RUNG = 0.85


def _portfolio(config: PlannerConfig, vehicle: CarWithTrailers) -> tuple[ArticulatedConfig, ...]:
    searches = config.planner_options.get("articulated_portfolio")
    if searches is None:
        scale = min(1.5, max(0.3, float(vehicle.min_turning_radius) / REFERENCE_RADIUS))
        # the greedy search on the reference lattice (never finer: it finds a path fast), then
        # for a smaller vehicle on a ladder of finer ones down to the vehicle's own scale, then
        # the finer searches on that scale
        greedy, *finer = ARTICULATED_PORTFOLIO
        rungs = max(1, round(math.log(scale) / math.log(RUNG))) if scale < 1.0 else 0
        scaled = ([(greedy, max(1.0, scale))]
                  + [(greedy, scale ** (r / rungs)) for r in range(1, rungs + 1)]
                  + [(c, scale) for c in finer])
        searches = tuple(
            replace(c, xy_resolution=c.xy_resolution * f, lengths=tuple(L * f for L in c.lengths))
            for c, f in scaled)
    if not (isinstance(searches, (tuple, list)) and searches
            and all(isinstance(c, ArticulatedConfig) for c in searches)):
        raise InputError("must be a non-empty sequence of ArticulatedConfig",
                         field="planner_options.articulated_portfolio")
    changes = {k: config.planner_options[k] for k in _SEARCH_OPTIONS
               if k in config.planner_options}
    for key, value in changes.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise InputError(f"must be a positive number, got {value!r}",
                             field=f"planner_options.{key}")
    out = tuple(replace(c, **changes) for c in searches) if changes else tuple(searches)
    share = config.planner_options.get("articulated_share")
    if share is None:
        return out
    k, n = _share(share)
    if k >= len(out):
        raise InputError(f"share {k} of {n}: there are only {len(out)} searches",
                         field="planner_options.articulated_share")
    return out[k::n]


def _share(share: object) -> tuple[int, int]:
    if not (isinstance(share, (tuple, list)) and len(share) == 2
            and all(isinstance(v, int) and not isinstance(v, bool) for v in share)
            and 0 <= share[0] < share[1]):
        raise InputError(f"must be (k, n) with 0 <= k < n, got {share!r}",
                         field="planner_options.articulated_share")
    return int(share[0]), int(share[1])


def search_count(config: PlannerConfig, vehicle: CarWithTrailers) -> int:
    """How many searches one articulated plan with ``config`` runs in turn (the sequence
    ``planner_options["articulated_share"] = (k, n)`` deals out: the ``k``-th of every ``n``).

    Examples
    --------
    >>> from nhplan import PlannerConfig, vehicle
    >>> search_count(PlannerConfig(), vehicle("tug-2")), search_count(PlannerConfig(),
    ...                                                              vehicle("truck-trailer"))
    (7, 3)
    """
    unshared = {k: v for k, v in config.planner_options.items() if k != "articulated_share"}
    return len(_portfolio(replace(config, planner_options=unshared), vehicle))


def _inradius(rect: Rectangle) -> float:
    return float(min(-rect.xmin, rect.xmax, -rect.ymin, rect.ymax))


def _trailer_goal(problem: Problem) -> TrailerGoal:
    g = problem.goal
    if g.polygon is not None or g.heading_interval is not None:
        raise InputError("hybrid-astar plans cars with trailers to a goal pose with "
                         "tolerances, not to a polygon or heading interval", field="goal")
    state = goal_state(problem)
    k = len(state) - 3
    tol = np.full(k, float(g.trailer_tolerance))
    return TrailerGoal(state, g.position_tolerance, g.heading_tolerance, tol)


def trailer_radii(vehicle: CarWithTrailers) -> FloatArray:
    """Smallest turning radius of each trailer's axle path (m).

    The axle moves along its trailer's heading, which turns at ``tan(t) / d_i`` per metre of
    the axle's path, ``t`` the angle between the hitch's velocity and the trailer: at most the
    hitch angle limit plus the angle ``delta_i`` between the hitch's velocity and its tower's
    heading (0 for an on-axle hitch, ``atan(|a| kappa_max)`` for a hitch ``a`` off the tower's
    axle, whose own path curves at most ``kappa_max``).  So each axle is a Reeds-Shepp car of
    radius ``d_i / tan(max_hitch_i + delta_i)`` (0 when that reaches 90 degrees).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> [round(r, 3) for r in trailer_radii(vehicle("truck-trailer")).tolist()]
    [4.619]
    """
    kappa = 1.0 / float(vehicle.min_turning_radius)
    offs = [float(vehicle.hitch_offset)] + [float(t.hitch_offset) for t in vehicle.trailers]
    out = []
    for i, t in enumerate(vehicle.trailers):
        delta = math.atan(abs(offs[i]) * kappa)
        angle = float(t.max_hitch_angle) + delta
        if angle >= 0.5 * math.pi - 1e-6:
            out.append(0.0)
            kappa = math.inf
            continue
        kappa = math.tan(angle) / float(t.length)
        out.append(1.0 / kappa)
    return np.asarray(out, dtype=float)


def _slack(vehicle: CarWithTrailers, tol: FloatArray) -> FloatArray:
    """How far each trailer's goal axle can lie from the in-tolerance goal's (m)."""
    levers = [float(t.length) for t in vehicle.trailers]
    offs = [float(t.hitch_offset) for t in vehicle.trailers]
    out = []
    for i in range(len(levers)):
        s = 0.0
        for j in range(i + 1):
            reach = levers[j] + sum(abs(offs[m]) + levers[m + 1] for m in range(j, i))
            s += reach * float(tol[j])
        out.append(s)
    return np.asarray(out, dtype=float)


def solve_articulated(
    problem: Problem, checkers: CheckerSource, config: PlannerConfig, deadline: float
) -> Outcome:
    """Plan for a car with trailers (module notes) until ``deadline`` at the latest.

    Examples
    --------
    >>> import nhplan
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 60, 30))
    >>> r = nhplan.plan(world, "car-trailer", start=(10, 15, 0), goal=(30, 15, 0),
    ...                 planner="hybrid-astar", seed=0, time_limit=10)
    >>> r.status.value, r.trajectory.states.shape[1]
    ('exact', 4)
    """
    from nhplan.metrics import reeds_shepp_distance, reeds_shepp_path

    t0 = time.perf_counter()
    veh = problem.vehicle
    if not isinstance(veh, CarWithTrailers):
        raise InputError("expected a CarWithTrailers", field="vehicle")
    check_step, fine_step = _steps(config)
    portfolio = _portfolio(config, veh)
    improve = config.simplify is not False
    r_min = float(veh.min_turning_radius)
    local = problem.world
    q_start = start_state(problem)
    goal = _trailer_goal(problem)
    m_f, m_c = articulated_margins(veh, config)
    hitch_speed, heading_rate = chain_speeds(veh)
    stats: dict[str, Any] = {
        "expansions": 0, "tree_vertices": 0, "checker_calls": 0, "states_checked": 0,
        "resolution": check_step, "fine_resolution": fine_step,
        "margin_coarse": m_c, "margin_fine": m_f, "search_from": "start", "articulated": True,
    }
    fine = checkers.checker(m_f)
    coarse = checkers.checker(m_c)

    def steer(a: FloatArray, b: FloatArray) -> SteeringPath | None:
        path = reeds_shepp_path(a, b, r_min)
        if path is None or path.length <= 0:
            return None
        end = np.asarray(path.sample(1e9)[0][-1], dtype=float)
        if math.hypot(end[0] - b[0], end[1] - b[1]) > 1e-6 or abs(
                math.remainder(end[2] - b[2], 2 * math.pi)) > 1e-6:
            stats["steering_rejected"] = stats.get("steering_rejected", 0) + 1
            return None
        return path

    area = local.bounds.width * local.bounds.height
    res0 = max(0.25, math.sqrt(area / 250_000.0))
    raster = checkers.memo(("hybrid-clearance", res0), lambda: clearance_raster(local, res0))
    g_state = goal.state
    field = distance_field(local, (float(g_state[0]), float(g_state[1])),
                           _inradius(veh.bodies[0].rectangle), res0, raster)
    axles_goal = np.asarray(veh.body_poses(g_state[None]), dtype=float)[0, 1:, :2]
    trailer_fields: list[DistanceField | None] = [
        distance_field(local, (float(p[0]), float(p[1])), _inradius(body.rectangle), res0, raster)
        for p, body in zip(axles_goal, veh.bodies[1:], strict=True)
    ]
    heur = ArticulatedHeuristic(
        field, trailer_fields, g_state, goal.trailer_tolerance,
        _slack(veh, goal.trailer_tolerance), r_min, hitch_speed, heading_rate,
        reeds_shepp_distance,
        lambda q: np.asarray(veh.body_poses(q), dtype=float)[:, 1:],
    )
    heur.trailer_goals = np.asarray(veh.body_poses(g_state[None]), dtype=float)[0, 1:]
    heur.trailer_radii = trailer_radii(veh)
    heur.tables = [  # no table where the axle can turn on the spot (radius 0)
        trailer_table(raster, res0, (local.bounds.xmin, local.bounds.ymin), pose, float(rad),
                      body.rectangle) if rad > 0 else None
        for pose, rad, body in zip(heur.trailer_goals, heur.trailer_radii, veh.bodies[1:],
                                   strict=True)
    ]
    stats["table_time"] = time.perf_counter() - t0
    motions = Motions(local, coarse, fine, check_step, fine_step, r_min, field, steer, stats,
                      fine)
    stats["setup_time"] = time.perf_counter() - t0
    best: Trajectory | None = None
    first_time: float | None = None
    endings: list[str] = []
    stats["searches"] = []
    tree: list[tuple[float, float, float, float]] = []
    for cfg in portfolio:
        if best is not None and (not improve or time.perf_counter() > deadline):
            break
        search = ArticulatedSearch(motions, cfg, veh, q_start, goal, heur, steer)
        found = search.run(deadline)
        endings.append(search.ended)
        stats["expansions"] += search.expansions
        stats["tree_vertices"] += max(1, search.vertices)
        stats["searches"].append({"expansions": search.expansions, "ended": search.ended})
        if config.record_tree:
            tree.extend(search.tree)
        if found is not None:
            path = drive(veh, q_start, found, OUTPUT_STEP)
            if best is None:
                first_time = time.perf_counter() - t0
                stats["first_solution_length"] = path.length
                stats["first_solution_expansions"] = stats["expansions"]
            if best is None or path.length < best.length - 1e-9:
                best = path
        if search.ended in ("time", "unreachable"):
            break
    t_end = time.perf_counter()
    stats["first_solution_time"] = first_time
    stats["search_time"] = t_end - t0 - stats["setup_time"]
    complete = t_end <= deadline and "time" not in endings
    stats["complete"] = complete
    if best is not None:
        stats["stopped_by"] = "budget" if complete else "time"
        traj = best
        traj.states[0] = q_start
        if problem.goal.position_tolerance == 0 and problem.goal.heading_tolerance == 0:
            traj.states[-1, :3] = g_state[:3]
        status = "exact"
    else:
        traj = Trajectory.empty(len(q_start))
        if "time" in endings or not complete:
            status, stats["stopped_by"] = "timeout", "time"
        elif "budget" in endings:
            status, stats["stopped_by"] = "no_solution", "budget"
        else:
            status, stats["stopped_by"] = "no_solution", "planner"
    edges = np.asarray(tree, dtype=float).reshape(-1, 2, 2) if config.record_tree and tree \
        else None
    return Outcome(status, traj, t_end - t0, stats, edges)
