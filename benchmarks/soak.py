"""Soak: thousands of plans in one process, and what they leave behind.

Plans random problems over the shipped maps and generated worlds with mixed planners, metrics
and vehicles, half through ``nhplan.plan()`` and half through kept ``nhplan.Planner`` objects,
some with a start inside an obstacle and some with a walled-in goal.  It reports:

- crashes (any exception out of a call; expected 0),
- resident-memory growth after a warm-up of ``--warmup`` plans (target under 50 MB),
- the share of exact results the independent verifier accepts (target 100 %; the
  constraint-ignoring ``se2`` baseline's paths are counted apart, being undrivable by design),
- time-limit overruns: the share of calls returning within ``time_limit * 1.1 + 0.2 s``
  (target 99 %) and the calls beyond ``2 * time_limit + 1 s`` (target 0),
- child processes still alive or unreaped and open file descriptors beyond the start (0).

Memory, and what is retained by design.  The warm-up is a fixed number of plans (200 by
default); RSS is sampled every 100 plans (``rss_every_100_plans_mb``) so a still-rising curve
shows.  The soak keeps one :class:`nhplan.Planner` per (world, vehicle), 24 in all, as vehicle
software would; each keeps up to ``MAX_CHECKERS`` collision checkers sharing one obstacle index
and one clearance field (up to 8 MB, filled tile by tile where queries go) and up to
``MAX_MEMO`` Hybrid A* rasters: these bounded caches fill as more of each map is queried,
which is most of the growth after warm-up.  At the end the soak reports the RSS after a full
collection and ``malloc_trim`` (``rss_end_trimmed_mb``: what is held, not allocator slack),
then drops the kept planners and reports the RSS again (``rss_held_by_kept_planners_mb`` is
the difference; what is left is the process: libraries, compiled kernels, the worlds).  The
soak's own sampler of free poses checks with FCL only (``prefilter=False``): a clearance field
of its own per (world, vehicle) would be the benchmark's memory, not the planners'
(``--sampler-field`` restores it, to compare).

Run: ``.venv/bin/python benchmarks/soak.py [--plans 2000] [--seed 1]`` (about 10 minutes for
2,000 on 2 cores).  A small run is part of ``make test`` (``tests/test_reliability.py``).  The
last line of stdout is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import time
from pathlib import Path
from typing import Any

import shapely

import nhplan
from nhplan.geometry import Rectangle
from nhplan.vehicles.car import Car

ROOT = Path(__file__).resolve().parents[1]
MAPS = ["open_field", "maze", "narrow_corridor", "parallel_parking", "bay_parking"]
PLANNERS = [
    ("hybrid-astar", "reeds_shepp"),
    ("rrtconnect", "reeds_shepp"),
    ("rrtconnect", "dubins"),
    ("rrt", "reeds_shepp"),
    ("rrtstar", "dubins"),
    ("bitstar", "reeds_shepp"),
    ("aorrtc", "se2"),
    ("kpiece", "reeds_shepp"),
]


def _rss_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return 0.0


def _children() -> int:
    """Processes whose parent is this one (alive or zombie)."""
    me, n = str(os.getpid()), 0
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        n += fields[1] == me
    return n


def _fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def _worlds() -> dict[str, nhplan.World]:
    worlds = {name: nhplan.load_world(ROOT / "maps" / f"{name}.yaml") for name in MAPS}
    for seed in (1, 2):
        w = nhplan.world.random_world(25, seed=seed, size=60.0)
        worlds[w.name] = w
    walled = nhplan.World(
        nhplan.Bounds(0, 0, 30, 20),
        (shapely.Polygon([(18, 4), (29, 4), (29, 16), (18, 16), (18, 15), (28, 15), (28, 5),
                          (18, 5)]), shapely.box(18, 5, 19, 15)),
        start=nhplan.Pose(3, 10, 0), goal=nhplan.Pose(22, 10, 0), name="walled",
    )
    worlds["walled"] = walled
    return worlds


def _vehicles() -> list[nhplan.VehicleModel]:
    car = nhplan.vehicle("car")
    assert isinstance(car, Car)
    front = car.length - car.rear_overhang
    bar = nhplan.Body("bull_bar", Rectangle(front, -0.7, front + 0.3, 0.7))
    return [car, nhplan.vehicle("robot"), nhplan.RigidVehicle(car, (bar,))]


def _free_pose(world: nhplan.World, checker: nhplan.CollisionChecker,
               rng: random.Random) -> tuple[float, float, float] | None:
    b = world.bounds
    for _ in range(200):
        q = (rng.uniform(b.xmin, b.xmax), rng.uniform(b.ymin, b.ymax), rng.uniform(-3.14, 3.14))
        if checker.is_state_valid(q):
            return q
    return None


def _trimmed_rss_mb() -> float:
    """Resident memory after a full collection and glibc's ``malloc_trim`` (freed memory the
    allocator still holds is given back: what is left is retained, not fragmentation)."""
    import contextlib
    import ctypes
    import gc

    gc.collect()
    with contextlib.suppress(OSError, AttributeError):  # not glibc: the plain RSS
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    return _rss_mb()


def run(plans: int, seed: int, warmup: int, sampler_field: bool = False) -> dict[str, Any]:
    from nhplan.metrics.warmup import warm_up

    warm_up()  # the one-time kernel load of a process is not what the soak measures
    rng = random.Random(seed)
    worlds = _worlds()
    vehicles = _vehicles()
    kept: dict[tuple[str, str], nhplan.Planner] = {}
    checkers: dict[tuple[str, str], nhplan.CollisionChecker] = {}
    fds0, children0 = _fds(), _children()
    crashes: list[str] = []
    slow: list[str] = []
    errors: list[str] = []  # results with status "error" (a planning child died or raised)
    statuses: dict[str, int] = {}
    exact = verified = within = beyond = se2_exact = 0
    rss_after_warmup = None
    trace: list[float] = []  # RSS (MB) after every 100 plans
    worst_ratio = 0.0
    t_start = time.perf_counter()
    for i in range(plans):
        if i == warmup:
            rss_after_warmup = _rss_mb()
        wname = rng.choice(sorted(worlds))
        world = worlds[wname]
        veh = rng.choice(vehicles)
        planner, metric = rng.choice(PLANNERS)
        key = (wname, veh.name)
        if key not in checkers:  # the soak's own sampler: FCL only unless --sampler-field
            checkers[key] = nhplan.CollisionChecker(world, veh, prefilter=sampler_field)
        start = _free_pose(world, checkers[key], rng)
        goal = _free_pose(world, checkers[key], rng)
        if wname == "walled":
            start, goal = (3.0, 10.0, 0.0), (22.0, 10.0, 0.0)
        elif rng.random() < 0.1 and world.obstacles:
            p = world.obstacles[rng.randrange(len(world.obstacles))].representative_point()
            start = (p.x, p.y, 0.0)  # inside an obstacle
        if start is None or goal is None:
            continue
        time_limit = rng.choice([0.2, 0.5, 1.0])
        settings: dict[str, Any] = {"planner": planner, "metric": metric,
                                    "time_limit": time_limit, "seed": rng.randrange(1000)}
        t0 = time.perf_counter()
        try:
            if rng.random() < 0.5:
                r = nhplan.plan(world, veh, start, goal, **settings)
            else:
                if key not in kept:
                    kept[key] = nhplan.Planner(world, veh)
                r = kept[key].plan(start, goal, **settings)
        except Exception as err:  # a crash is what the soak looks for
            crashes.append(f"{wname}/{veh.name}/{planner}/{metric}: {type(err).__name__}: {err}")
            continue
        wall = time.perf_counter() - t0
        statuses[r.status.value] = statuses.get(r.status.value, 0) + 1
        if r.status.value == "error":
            errors.append(f"plan {i}: {wname}/{veh.name}/{planner}/{metric} limit {time_limit}: "
                          f"{str(r.stats.get('error', ''))[:400]}")
        within += wall <= time_limit * 1.1 + 0.2
        beyond += wall > 2 * time_limit + 1.0
        worst_ratio = max(worst_ratio, wall / time_limit)
        if wall > 2 * time_limit + 1.0:
            st = r.stats
            slow.append(f"{wname}/{veh.name}/{planner}/{metric} limit {time_limit} wall "
                        f"{wall:.2f} planning {r.planning_time:.2f} ends "
                        f"{st.get('ends_check_time', 0):.2f} verify {st.get('verify_time', 0):.2f}"
                        f" isolation {st.get('isolation_time', 0) or 0:.2f} {r.status.value}")
        if r.solved and metric == "se2":
            se2_exact += 1  # the constraint-ignoring baseline: infeasible paths are expected
        elif r.solved:
            exact += 1
            again = nhplan.verify(r.states, r.directions, world, veh, r.start, r.goal)
            verified += bool(again.feasible and r.feasible)
        if (i + 1) % 100 == 0:
            trace.append(round(_rss_mb(), 1))
            print(f"{i + 1} plans, {time.perf_counter() - t_start:.0f} s, rss {_rss_mb():.0f} MB,"
                  f" {len(crashes)} crashes", flush=True)
    done = sum(statuses.values())
    rss_end = _rss_mb()
    rss_end_trimmed = _trimmed_rss_mb()
    n_kept = len(kept)
    kept.clear()  # what the kept planners (and the sampler) held: retained by design
    checkers.clear()
    rss_without_caches = _trimmed_rss_mb()
    return {
        "plans": done,
        "crashes": len(crashes),
        "crash_examples": crashes[:5],
        "statuses": statuses,
        "error_examples": errors[:5],
        "rss_after_warmup_mb": rss_after_warmup,
        "rss_end_mb": rss_end,
        "rss_growth_mb": None if rss_after_warmup is None else rss_end - rss_after_warmup,
        "rss_every_100_plans_mb": trace,
        "rss_end_trimmed_mb": rss_end_trimmed,
        "kept_planners": n_kept,
        "rss_without_kept_planners_mb": rss_without_caches,
        "rss_held_by_kept_planners_mb": rss_end_trimmed - rss_without_caches,
        "exact": exact,
        "exact_verified_share": verified / exact if exact else None,
        "se2_exact_unverified": se2_exact,
        "within_limit_share": within / done if done else None,
        "beyond_2x_plus_1s": beyond,
        "worst_wall_over_limit": worst_ratio,
        "overrun_examples": slow[:8],
        "children_left": _children() - children0,
        "fds_left": _fds() - fds0,
        "seconds": time.perf_counter() - t_start,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--warmup", type=int, default=200)
    ap.add_argument("--sampler-field", action="store_true",
                    help="give the soak's own free-pose sampler a clearance field as well")
    args = ap.parse_args()
    out = run(args.plans, args.seed, min(args.warmup, max(args.plans // 2, 1)),
              sampler_field=args.sampler_field)
    print(json.dumps({"benchmark": "soak", **out}))


if __name__ == "__main__":
    main()
