"""Large-map benchmark: set-up and first solution on the SLAM map (1140 x 1036 cells at 0.1 m).

Ten queries of 10 to 50 m between free poses chosen deterministically (``--seed``): the start
uniformly among free rear-axle positions, the goal at the given distance in a random direction
and heading, both free with a 0.3 m margin and in the same connected free region (the occupancy
grid eroded by the car's half width, labelled).  Each query runs for Hybrid A* and for the
portfolio (``--workers``) three times: ``first`` on a fresh :class:`nhplan.Planner` with
``simplify=False`` (the call returns its first solution: the answer time), ``fresh`` on a fresh
planner with the default polishing (which works until its budget or the limit), and ``kept`` on
one planner kept across the queries (what vehicle software pays).  A fresh planner builds its
collision model and heuristic inside the call, as ``nhplan plan`` does.  Reported per run: status,
set-up (``ends_check_time`` - which builds the checkers - plus the backend's ``setup_time``),
first solution (from the start of the call), wall time of the whole call, length, verified.

Baseline, timed in the same run: the whole-map build the region-limited set-up replaces.  The
old construction (polygon union, then exact distances for every raster cell from the union's
segments, then one FCL model of every triangle) took 173 s; it is timed here on a crop of
``--crop`` metres square (it grows with the area) and scaled to the map's area, and the new
code's own eager path (every tile filled, every tile model built) is timed on the whole map.
Process start-up (imports, loading compiled kernels) is paid once before timing, on a small
world.

Run: ``.venv/bin/python benchmarks/large_map.py [--time 2] [--workers 2] [--seed 1]``.
The last line of stdout is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

import nhplan

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "data" / "maps" / "ros" / "zm0612-Hybrid_A_Star" / "20220630.yaml"
DISTANCES = [10.0 + 40.0 * k / 9 for k in range(10)]


def choose_queries(world: nhplan.World, seed: int) -> list[tuple[tuple[float, ...], ...]]:
    """Deterministic free (start, goal) pairs at :data:`DISTANCES` in one free region."""
    from scipy import ndimage

    car = nhplan.vehicle("car")
    cc = nhplan.CollisionChecker(world, car, margin=0.3)
    g = world.grid
    assert g is not None
    r = math.ceil(0.5 * car.width / g.resolution)
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    room = ndimage.binary_erosion(~g.occupied, structure=(xx * xx + yy * yy) <= r * r)
    labels, _ = ndimage.label(room)
    rng = np.random.default_rng(seed)
    free_rc = np.argwhere(room)
    out = []
    for d in DISTANCES:
        for _ in range(200000):
            i, j = free_rc[rng.integers(len(free_rc))]
            x0 = g.origin[0] + (j + 0.5) * g.resolution
            y0 = g.origin[1] + (i + 0.5) * g.resolution
            a = rng.uniform(-math.pi, math.pi)
            x1, y1 = x0 + d * math.cos(a), y0 + d * math.sin(a)
            i1 = int((y1 - g.origin[1]) // g.resolution)
            j1 = int((x1 - g.origin[0]) // g.resolution)
            if not (0 <= i1 < g.shape[0] and 0 <= j1 < g.shape[1]):
                continue
            if labels[i1, j1] == 0 or labels[i1, j1] != labels[i, j]:
                continue
            s = (x0, y0, float(rng.uniform(-math.pi, math.pi)))
            e = (x1, y1, float(rng.uniform(-math.pi, math.pi)))
            if cc.is_valid([s, e]).all():
                out.append((tuple(round(v, 3) for v in s), tuple(round(v, 3) for v in e)))
                break
    return out


def run(planner: nhplan.Planner, start: tuple[float, ...], goal: tuple[float, ...],
        time_limit: float, **kw: Any) -> dict[str, Any]:
    t0 = time.perf_counter()
    r = planner.plan(start, goal, time_limit=time_limit, seed=1, **kw)
    wall = time.perf_counter() - t0
    st = r.stats
    setup = (st.get("ends_check_time") or 0.0) + (st.get("setup_time") or 0.0)
    first = st.get("first_solution_time")
    before = wall - r.planning_time - (st.get("verify_time") or 0.0)  # checks before solve
    return {
        "status": r.status.value,
        "setup_time": setup,
        "first_solution_time": None if first is None else before + first,
        "wall_time": wall,
        "planning_time": r.planning_time,
        "length": r.length if r.solved else None,
        "feasible": r.feasible,
        "first_member": st.get("first_member"),
    }


def old_build(world: nhplan.World, crop: float) -> dict[str, float]:
    """The whole-map construction replaced (union, every cell's exact distances, one FCL
    model), on a crop of ``crop`` m square around the map's centre."""
    import shapely

    from nhplan.collision.distance_field import build_clearance_field
    from nhplan.collision.fcl_model import FclObstacleModel, polygon_parts, triangulate

    b = world.bounds
    cx, cy = 0.5 * (b.xmin + b.xmax), 0.5 * (b.ymin + b.ymax)
    box = shapely.box(cx - crop / 2, cy - crop / 2, cx + crop / 2, cy + crop / 2)
    t0 = time.perf_counter()
    parts = [p for p in world.obstacles if p.intersects(box)]
    t1 = time.perf_counter()
    union = polygon_parts([shapely.union_all(parts)])
    t2 = time.perf_counter()
    h = 0.05
    n = math.ceil(crop / h)
    build_clearance_field(union, (cx - crop / 2, cy - crop / 2), h, (n, n), reach=1.3)
    t3 = time.perf_counter()
    FclObstacleModel(triangulate(parts), [(2.4, 1.0)])
    t4 = time.perf_counter()
    scale = b.width * b.height / (crop * crop)
    return {"crop_m": crop, "crop_select_s": t1 - t0, "union_s": t2 - t1, "field_s": t3 - t2,
            "fcl_s": t4 - t3, "total_s": t4 - t1, "scaled_to_map_s": (t4 - t1) * scale}


def new_eager(world: nhplan.World) -> dict[str, float]:
    """The new code forced to build everything (every tile, every tile model)."""
    car = nhplan.vehicle("car")
    t0 = time.perf_counter()
    cc = nhplan.CollisionChecker(world, car, margin=0.1)
    t1 = time.perf_counter()
    assert cc._tiled is not None
    cc._tiled.ensure_all()
    t2 = time.perf_counter()
    return {"construct_s": t1 - t0, "all_tiles_s": t2 - t1, "total_s": t2 - t0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time", type=float, default=2.0, help="time limit per query (s)")
    ap.add_argument("--workers", type=int, default=2, help="portfolio workers")
    ap.add_argument("--seed", type=int, default=1, help="query seed")
    ap.add_argument("--crop", type=float, default=15.0, help="crop side for the old build (m)")
    ap.add_argument("--planners", default="hybrid-astar,portfolio")
    args = ap.parse_args(argv)

    # pay process start-up (imports, compiled kernels) on a small world first
    small = nhplan.load_world(ROOT / "maps" / "open_field.yaml")
    for name in args.planners.split(","):
        nhplan.plan(small, planner=name, time_limit=2.0, seed=1)
    t0 = time.perf_counter()
    world = nhplan.load_world(MAP)
    load_time = time.perf_counter() - t0
    queries = choose_queries(world, args.seed)
    print(f"map loaded in {load_time:.2f} s; {len(queries)} queries", flush=True)

    runs: list[dict[str, Any]] = []
    for name in args.planners.split(","):
        kw: dict[str, Any] = {"workers": args.workers} if name in ("portfolio", "auto") else {}
        kept = nhplan.Planner(world, "car", planner=name)
        for qi, (s, g) in enumerate(queries):
            for mode in ("first", "fresh", "kept"):
                planner = kept if mode == "kept" else nhplan.Planner(world, "car", planner=name)
                extra = {"simplify": False} if mode == "first" else {}
                row = run(planner, s, g, args.time, **kw, **extra)
                row.update(planner=name, mode=mode, query=qi, start=s, goal=g,
                           distance=round(math.dist(s[:2], g[:2]), 2))
                runs.append(row)
                print(json.dumps(row), flush=True)

    def summary(name: str, mode: str) -> dict[str, Any]:
        rs = [r for r in runs if r["planner"] == name and r["mode"] == mode]
        solved = [r for r in rs if r["status"] == "exact"]

        def med(key: str) -> float | None:
            xs = [r[key] for r in solved if r[key] is not None]
            return statistics.median(xs) if xs else None

        def worst(key: str, among: list[dict[str, Any]]) -> float | None:
            xs = [r[key] for r in among if r[key] is not None]
            return max(xs) if xs else None

        return {
            "runs": len(rs), "solved": len(solved),
            "verified": sum(bool(r["feasible"]) for r in solved),
            "median_setup_s": med("setup_time"), "max_setup_s": worst("setup_time", rs),
            "median_first_solution_s": med("first_solution_time"),
            "max_first_solution_s": worst("first_solution_time", solved),
            "max_wall_s": worst("wall_time", rs), "median_length_m": med("length"),
            "within_2s": sum(r["wall_time"] <= 2.0 for r in rs),
        }

    baseline = old_build(world, args.crop)
    eager = new_eager(world)
    summaries = {f"{n}/{m}": summary(n, m) for n in args.planners.split(",")
                 for m in ("first", "fresh", "kept")}
    worst_setup = max((s["max_setup_s"] or 0.0) for s in summaries.values())
    result = {
        "benchmark": "large_map", "map": str(MAP.relative_to(ROOT)), "time_limit": args.time,
        "workers": args.workers, "load_time_s": load_time, "queries": len(queries),
        "summary": summaries, "old_whole_map_build": baseline, "new_eager_build": eager,
        "setup_ratio_old_over_new_worst": baseline["scaled_to_map_s"] / max(worst_setup, 1e-9),
        "load_average": list(__import__("os").getloadavg()), "runs": runs,
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
