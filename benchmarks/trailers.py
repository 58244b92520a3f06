"""Trailer benchmark: a semi-trailer reversed into a dock, and every shipped trailer world.

(a) ``dock``: the semi-trailer (``truck-trailer``) reversed into a 12 m wide, 23 m deep dock
    from 18 m to the side, start heading west, goal facing out of the dock with the trailer
    deep inside (``data/scenarios/trailer/dock_reverse_demo.yaml``, the demo scenario of a
    published Python Hybrid A* trailer script, zhm-real/MotionPlanning).  The goal is the
    script's own: the tractor exactly at the goal pose, the trailer within 3 degrees.  Target:
    first solution within 2 s on every seed, with ``planner="auto"``.
(b) ``script``: the same scenario.  The script itself (point obstacles 1 m apart, collision
    checked every 2 m of path) took 188 s on this machine for a 90 m path with 1 cusp (the
    figure in issue 10; its code is not run or copied here): the ratio is 188 s over (a)'s
    first-solution time, target >= 50.  The baseline timed in the same run is nhplan's own
    articulated search with a naive checker: every state's bodies built as shapely polygons
    and tested one by one against the obstacles and bounds (no batching, no prefilter, no
    FCL), so the JSON also has a same-run ratio of the checker's share.
(c) ``worlds``: every shipped map whose vehicle pulls trailers, planned with its own start,
    goal and vehicle by ``auto`` (10 s limit), 3 seeds: solved and first-solution times.

Every path is checked by ``nhplan.verify`` (the planner does it; ``feasible`` is recorded).
Times are wall-clock seconds; the CPU seconds of the process are recorded beside them, since
this machine is shared (``load_average``).

Usage::

    python benchmarks/trailers.py [--seeds 3] [--baseline-limit 120]

The last line of stdout is one JSON object with every figure.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
import shapely

import nhplan
from nhplan.planning.hybrid.articulated_solver import solve_articulated
from nhplan.planning.problem import GoalRegion, PlannerConfig, Problem
from nhplan.vehicles import CarWithTrailers

REPO = Path(__file__).resolve().parents[1]
DOCK = REPO / "data" / "scenarios" / "trailer" / "dock_reverse_demo.yaml"
SCRIPT_SECONDS = 188.0  # the published script on this machine (issue 10)
SCRIPT_TRAILER_TOLERANCE = math.radians(3.0)


def record(r: nhplan.Result, wall: float, cpu: float) -> dict[str, Any]:
    st = r.stats
    return {
        "status": r.status.value,
        "solved": r.solved,
        "feasible": bool(r.feasible),
        "first_solution_time": st.get("first_solution_time"),
        "planning_time": r.planning_time,
        "wall_time": wall,
        "cpu_time": cpu,
        "length": r.trajectory.length if r.solved else None,
        "cusps": r.cusps if r.solved else None,
        "expansions": st.get("first_solution_expansions", st.get("expansions")),
        "setup_time": st.get("setup_time"),
    }


def timed(fn: Any) -> tuple[Any, float, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


class ShapelyChecker:
    """The naive baseline checker: per state, shapely polygons of every body, one by one."""

    def __init__(self, world: nhplan.World, vehicle: CarWithTrailers, margin: float) -> None:
        self.vehicle = vehicle
        self.margin = margin
        self.union = world.obstacle_union
        b = world.bounds
        self.box = shapely.box(b.xmin, b.ymin, b.xmax, b.ymax)
        self.rects = [body.rectangle for body in vehicle.bodies]

    def is_valid(self, states: Any) -> np.ndarray:
        s = np.atleast_2d(np.asarray(states, dtype=float))
        out = np.zeros(len(s), dtype=bool)
        for i, state in enumerate(s):
            if not bool(self.vehicle.within_limits(state[None])[0]):
                continue
            poses = self.vehicle.body_poses(state[None])[0]
            ok = True
            for rect, (x, y, yaw) in zip(self.rects, poses, strict=True):
                m = self.margin
                c, sn = math.cos(yaw), math.sin(yaw)
                x0, x1 = rect.xmin - m, rect.xmax + m
                y0, y1 = rect.ymin - m, rect.ymax + m
                pts = [(x + c * px - sn * py, y + sn * px + c * py)
                       for px, py in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
                poly = shapely.Polygon(pts)
                if not self.box.contains(poly) or poly.intersects(self.union):
                    ok = False
                    break
            out[i] = ok
        return out


class ShapelySource:
    """A ``CheckerSource`` handing out :class:`ShapelyChecker` objects."""

    def __init__(self, world: nhplan.World, vehicle: CarWithTrailers) -> None:
        self.world, self.vehicle = world, vehicle
        self._memo: dict[Any, Any] = {}

    def checker(self, margin: float) -> ShapelyChecker:
        return ShapelyChecker(self.world, self.vehicle, margin)

    def memo(self, key: Any, build: Any) -> Any:
        if key not in self._memo:
            self._memo[key] = build()
        return self._memo[key]


def dock_runs(seeds: int) -> list[dict[str, Any]]:
    world = nhplan.load_world(DOCK)
    truck = nhplan.vehicle("truck-trailer")
    goal = GoalRegion(world.goal, trailer_tolerance=SCRIPT_TRAILER_TOLERANCE)
    planner = nhplan.Planner(world, truck, time_limit=10.0, simplify=False)
    out = []
    for seed in range(seeds):
        r, wall, cpu = timed(lambda seed=seed: planner.plan(goal=goal, seed=seed))
        row = {"scenario": "dock", "seed": seed, "planner": r.planner, **record(r, wall, cpu)}
        out.append(row)
        print(json.dumps(row), flush=True)
    return out


def baseline_run(limit: float) -> dict[str, Any]:
    """The same search with the naive shapely checker (the world in its own frame: its lower
    left corner is moved to the origin as the Planner does)."""
    world = nhplan.load_world(DOCK)
    truck = nhplan.vehicle("truck-trailer")
    local = world.translated(-world.bounds.xmin, -world.bounds.ymin)
    goal = GoalRegion(world.goal, trailer_tolerance=SCRIPT_TRAILER_TOLERANCE)
    problem = Problem.create(world, truck, goal=goal).translated(
        -world.bounds.xmin, -world.bounds.ymin, world=local)
    config = PlannerConfig(planner="hybrid-astar", simplify=False, time_limit=limit)
    source = ShapelySource(local, truck)

    def go() -> Any:
        return solve_articulated(problem, source, config, time.perf_counter() + limit)

    out, wall, cpu = timed(go)
    st = out.stats
    row = {
        "scenario": "dock-naive-shapely-checker", "status": out.status,
        "first_solution_time": st.get("first_solution_time"), "wall_time": wall, "cpu_time": cpu,
        "length": out.trajectory.length if out.status == "exact" else None,
        "cusps": int(np.sum(np.diff(out.trajectory.gears.astype(int)) != 0))
        if out.status == "exact" else None,
        "expansions": st.get("first_solution_expansions", st.get("expansions")),
    }
    print(json.dumps(row), flush=True)
    return row


def shipped_trailer_worlds() -> list[Path]:
    found = []
    for path in sorted((REPO / "maps").glob("*.yaml")):
        try:
            world = nhplan.load_world(path)
        except nhplan.InputError:
            continue
        if isinstance(world.vehicle, CarWithTrailers):
            found.append(path)
    return found


def world_runs(seeds: int) -> list[dict[str, Any]]:
    out = []
    for path in shipped_trailer_worlds():
        world = nhplan.load_world(path)
        planner = nhplan.Planner(world, time_limit=10.0)
        for seed in range(seeds):
            r, wall, cpu = timed(lambda seed=seed, planner=planner: planner.plan(seed=seed))
            row = {"scenario": path.name, "seed": seed, "planner": r.planner,
                   "vehicle": world.vehicle.name if world.vehicle else None,
                   **record(r, wall, cpu)}
            out.append(row)
            print(json.dumps(row), flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--baseline-limit", type=float, default=120.0)
    args = ap.parse_args()
    from nhplan.metrics.warmup import warm_up

    warm_up(("reeds_shepp",))
    load0 = os.getloadavg()
    dock = dock_runs(args.seeds)
    base = baseline_run(args.baseline_limit)
    worlds = world_runs(args.seeds)
    firsts = [r["first_solution_time"] for r in dock if r["solved"]]
    worst = max(firsts) if len(firsts) == len(dock) else None
    med = statistics.median(firsts) if firsts else None
    base_first = base["first_solution_time"]
    summary: dict[str, Any] = {
        "benchmark": "trailers",
        "load_average_start": load0,
        "load_average_end": os.getloadavg(),
        "dock": {
            "runs": dock,
            "solved": sum(r["solved"] for r in dock),
            "feasible": sum(r["feasible"] for r in dock),
            "first_solution_max": worst,
            "first_solution_median": med,
            "target_s": 2.0,
            "met": worst is not None and worst <= 2.0,
        },
        "script": {
            "script_seconds": SCRIPT_SECONDS,
            "ratio_vs_script": SCRIPT_SECONDS / worst if worst else None,
            "target_ratio": 50.0,
            "met": bool(worst) and SCRIPT_SECONDS / worst >= 50.0,
            "naive_checker_baseline": base,
            "ratio_vs_naive_checker_same_run": (base_first / med)
            if base_first and med else None,
        },
        "worlds": {
            "runs": worlds,
            "solved": sum(r["solved"] for r in worlds),
            "total": len(worlds),
            "max_first_solution": max((r["first_solution_time"] or math.inf) for r in worlds)
            if worlds else None,
            "target_s": 10.0,
            "met": bool(worlds) and all(r["solved"] and r["feasible"] for r in worlds),
        },
    }
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
