"""Batch footprint validity: nhplan's CollisionChecker against the naive per-state FCL query.

Worlds
    ``random100``: 100 obstacles (rotated boxes, 16-gon discs, convex 7-point hulls) over a
    100 m x 100 m square, vehicle ``car``; ``tb3``: nav2's ``tb3_sandbox`` occupancy map (0.05 m
    cells, merged into rectangles by the ROS reader), vehicle ``robot`` (the full-size car fits
    nowhere in it).
States (drawn with a fixed seed, the same states for both methods)
    ``uniform``: x, y uniform in the world bounds, yaw uniform in [-pi, pi) - the headline;
    ``near``: the reference point within half a vehicle length of an obstacle boundary point
    (the hard band, reported for honesty); ``tb3`` also gets ``free_cells``: uniform over the
    map's free cells.
Naive baseline
    What one writes with python-fcl directly: one ``DynamicAABBTreeCollisionManager`` holding
    one object per obstacle (a ``Box`` for rectangles, the obstacle's own triangle ``BVHModel``
    otherwise), and per state a new transform on the footprint box, a Python-callback
    ``manager.collide`` and a bounds test of the four corners.  It is timed on a subset and
    its answers are compared with the checker's on that subset.

The separating-axis stage (``separation`` in the JSON; ``--part separation`` runs it alone)
    On ``maps/maze.yaml`` (car) and ``maps/trailer_lane.yaml`` (truck + trailer), the stage on
    against the same checker with ``separation=False`` (the baseline), in the same run:
    ``batches``: the very batches one seeded 1 s Hybrid A* plan (``auto``) sent to
    ``is_valid``, recorded and replayed in order through fresh checkers of the same margins,
    states/s and FCL queries of the first replay (tiles of the field filled as the plan
    filled them) and the best of ``--repeats`` later ones (``steady``), the two interleaved,
    and the first 20,000 of those states one by one through ``is_state_valid`` (``scalar``,
    the path of OMPL's per-state callback);
    ``plans``: ``--plans`` default 1 s Hybrid A* plans (``Planner(world, vehicle,
    PlannerConfig(planner="auto", time_limit=1))``, unseeded, as ``nhplan plan MAP --time 1``
    runs) alternating on and off: medians of the first-solution time and of the returned
    length, statuses, and the FCL queries of the search's checkers.

Run: ``.venv/bin/python benchmarks/collision.py [--quick] [--part naive|separation|all]``.  The
last stdout line is one JSON object; ``states_per_s`` and ``ratio_vs_naive`` are the minima
over worlds of the ``uniform`` figures.  Each figure is the best of ``--repeats`` rounds that
interleave both methods (the machine is shared, so the best round is the least disturbed one);
medians are given beside.  ``separation_batch_ratio`` and ``separation_first_solution_ratio``
are the minima over the two maps of on/off states/s (steady) and off/on first-solution time.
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

import fcl
import numpy as np
import shapely
from numpy.typing import NDArray

import nhplan
from nhplan import CollisionChecker, Planner, PlannerConfig, World, vehicle
from nhplan.collision.fcl_model import polygon_parts, triangulate
from nhplan.vehicles import VehicleModel
from nhplan.world import random_world

ROOT = Path(__file__).resolve().parents[1]
EXTERNAL = ROOT / "data"
TB3 = EXTERNAL / "maps" / "ros" / "nav2" / "tb3_sandbox.yaml"


# --- states ------------------------------------------------------------------------------------
def uniform_states(world: World, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
    b = world.bounds
    return np.column_stack(
        [rng.uniform(b.xmin, b.xmax, n), rng.uniform(b.ymin, b.ymax, n),
         rng.uniform(-np.pi, np.pi, n)]
    )


def near_states(
    world: World, n: int, rng: np.random.Generator, spread: float
) -> NDArray[np.float64]:
    pts = shapely.get_coordinates(
        shapely.line_interpolate_point(
            world.obstacle_union.boundary, rng.uniform(0, 1, n), normalized=True
        )
    )
    pts += rng.uniform(-spread, spread, (n, 2))
    return np.column_stack([pts, rng.uniform(-np.pi, np.pi, n)])


def free_cell_states(world: World, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
    grid = world.grid
    assert grid is not None
    rows, cols = np.nonzero(~grid.occupied)
    pick = rng.integers(0, rows.size, n)
    return np.column_stack(
        [grid.origin[0] + (cols[pick] + rng.uniform(0, 1, n)) * grid.resolution,
         grid.origin[1] + (rows[pick] + rng.uniform(0, 1, n)) * grid.resolution,
         rng.uniform(-np.pi, np.pi, n)]
    )


# --- the naive baseline ------------------------------------------------------------------------
class NaiveChecker:
    """Per-state python-fcl broadphase query with the default Python callback."""

    def __init__(self, world: World, veh: VehicleModel) -> None:
        self.objects = []
        for poly in polygon_parts(world.obstacles):
            rect = poly.minimum_rotated_rectangle
            if len(poly.exterior.coords) == 5 and abs(rect.area - poly.area) < 1e-9 * poly.area:
                xy = np.asarray(rect.exterior.coords)[:4]
                e1, e2 = xy[1] - xy[0], xy[3] - xy[0]
                c = xy.mean(axis=0)
                yaw = math.atan2(e1[1], e1[0])
                geom = fcl.Box(float(np.hypot(*e1)), float(np.hypot(*e2)), 2.0)
                tf = fcl.Transform(_rot(yaw), np.array([c[0], c[1], 0.0]))
            else:
                tri = triangulate([poly])
                verts = np.zeros((3 * len(tri), 3))
                verts[:, :2] = tri.reshape(-1, 2)
                geom = fcl.BVHModel()
                geom.beginModel(len(verts), len(tri))
                geom.addSubModel(verts, np.arange(len(verts)).reshape(-1, 3))
                geom.endModel()
                tf = fcl.Transform()
            self.objects.append(fcl.CollisionObject(geom, tf))
        self.manager = fcl.DynamicAABBTreeCollisionManager()
        self.manager.registerObjects(self.objects)
        self.manager.setup()
        (body,) = veh.bodies
        r = body.rectangle
        self.rect = r
        self.center = r.center
        self.box = fcl.CollisionObject(fcl.Box(r.length, r.width, 2.0), fcl.Transform())
        self.bounds = world.bounds
        self.corners = r.corners()

    def is_valid(self, state: NDArray[np.float64]) -> bool:
        x, y, yaw = (float(v) for v in state)
        c, s = math.cos(yaw), math.sin(yaw)
        b = self.bounds
        for px, py in self.corners:
            wx, wy = x + c * px - s * py, y + s * px + c * py
            if wx < b.xmin or wx > b.xmax or wy < b.ymin or wy > b.ymax:
                return False
        cx, cy = self.center
        self.box.setTransform(
            fcl.Transform(_rot(yaw), np.array([x + c * cx - s * cy, y + s * cx + c * cy, 0.0]))
        )
        data = fcl.CollisionData()
        self.manager.collide(self.box, data, fcl.defaultCollisionCallback)
        return not data.result.is_collision


def _rot(yaw: float) -> NDArray[np.float64]:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# --- measurement -------------------------------------------------------------------------------
def measure(
    world: World,
    veh: VehicleModel,
    states: NDArray[np.float64],
    checker: CollisionChecker,
    naive: NaiveChecker,
    n_naive: int,
    repeats: int,
) -> dict[str, Any]:
    # Rounds interleave the two methods so that both see the same machine load; the headline
    # uses each method's best round (timeit's convention), the medians are reported too.
    rates, naive_rates, decided = [], [], []
    sub = states[:n_naive]
    got = np.zeros(0, dtype=bool)
    ref = np.zeros(0, dtype=bool)
    for _ in range(repeats):
        checker.stats.reset()
        t0 = time.perf_counter()
        got = checker.is_valid(states)
        rates.append(len(states) / (time.perf_counter() - t0))
        decided.append(checker.stats.prefilter_decided_fraction)
        t0 = time.perf_counter()
        ref = np.array([naive.is_valid(s) for s in sub])
        naive_rates.append(len(sub) / (time.perf_counter() - t0))
    differ = np.flatnonzero(ref != got[: len(sub)])
    # classify disagreements with shapely: within 1 mm of touching (an obstacle closer than
    # 1 mm but no 1 mm deep overlap) is allowed, anything else is an error
    fps = checker.footprints(sub[differ], inflated=False)[:, 0]
    union = world.obstacle_union
    touching = shapely.dwithin(fps, union, 1e-3) & ~shapely.intersects(
        shapely.buffer(fps, -1e-3, join_style="mitre"), union
    )
    rate, naive_rate = max(rates), max(naive_rates)
    return {
        "n_states": len(states),
        "states_per_s": round(rate),
        "states_per_s_median": round(statistics.median(rates)),
        "naive_states_per_s": round(naive_rate),
        "naive_states_per_s_median": round(statistics.median(naive_rates)),
        "naive_states": len(sub),
        "ratio_vs_naive": round(rate / naive_rate, 1),
        "ratio_vs_naive_median": round(
            statistics.median(rates) / statistics.median(naive_rates), 1
        ),
        "prefilter_decided_fraction": round(statistics.median(decided), 4),
        "valid_fraction": round(float(got.mean()), 4),
        "disagreements_vs_naive": int(differ.size),
        "disagreements_beyond_1mm": int(np.count_nonzero(~touching)),
    }


# --- the separating-axis stage ----------------------------------------------------------------
SEPARATION_MAPS = ("maze", "trailer_lane")
Batches = list[tuple[float, NDArray[np.float64]]]
#: States of the recorded batches also timed one by one through ``is_state_valid``.
SCALAR_STATES = 20_000


class StageOff(Planner):
    """A planner whose checkers leave every body the covers leave open to FCL (the baseline)."""

    def _new_checker(self, margin: float, *, separation: bool = False) -> CollisionChecker:
        return super()._new_checker(margin, separation=False)


def _config(seed: int | None) -> PlannerConfig:
    return PlannerConfig(planner="auto", time_limit=1.0, seed=seed)


def record_batches(world: World) -> tuple[list[float], Batches]:
    """The margins and the ``is_valid`` batches (local frame) of one seeded 1 s plan."""
    probe = Planner(world, config=_config(1))
    probe.warm_up()
    stats = probe.plan().stats
    margins = sorted({stats["margin_coarse"], stats["margin_fine"]}, reverse=True)
    planner = Planner(world, config=_config(1))
    planner.warm_up()
    batches: Batches = []
    for m in margins:  # the widest first: the narrower ones share its field
        checker = planner.checker(m)
        original = checker.is_valid

        def recording(states: Any, m: float = m, original: Any = original) -> Any:
            batches.append((m, np.array(states, dtype=float)))
            return original(states)

        checker.is_valid = recording  # type: ignore[method-assign]
    planner.plan()
    return margins, batches


def replay(world: World, margins: list[float], batches: Batches,
           repeats: int) -> dict[str, Any]:
    """States/s and FCL queries of the batches through fresh checkers, stage on and off."""
    local = world.translated(-world.bounds.xmin, -world.bounds.ymin)  # the planner's frame
    n = sum(len(b) for _, b in batches)
    out: dict[str, Any] = {"batches": len(batches), "states": n,
                           "median_batch": int(statistics.median(len(b) for _, b in batches))}
    checkers = {}
    for flag in (True, False):
        widest = CollisionChecker(local, world.vehicle, margin=margins[0], separation=flag)
        checkers[flag] = {m: widest if m == margins[0] else widest.with_margin(m)
                          for m in margins}
    rates: dict[bool, list[float]] = {True: [], False: []}
    for r in range(repeats + 1):
        for flag in (True, False):
            ccs = checkers[flag]
            for cc in ccs.values():
                cc.stats.reset()
            t0 = time.perf_counter()
            for m, b in batches:
                ccs[m].is_valid(b)
            rate = n / (time.perf_counter() - t0)
            key = "on" if flag else "off"
            queries = sum(cc.stats.fcl_queries for cc in ccs.values())
            if r == 0:
                out[f"first_{key}_states_per_s"] = round(rate)
                out[f"first_{key}_fcl_queries"] = queries
            else:
                rates[flag].append(rate)
                out[f"steady_{key}_fcl_queries"] = queries
    out["first_ratio"] = round(out["first_on_states_per_s"] / out["first_off_states_per_s"], 2)
    for flag, key in ((True, "on"), (False, "off")):
        out[f"steady_{key}_states_per_s"] = round(max(rates[flag]))
    out["steady_ratio"] = round(max(rates[True]) / max(rates[False]), 2)
    # the scalar path (OMPL's per-state callback) on the first states of the same batches
    rows = [tuple(q) for q in np.concatenate([b for _, b in batches])[:SCALAR_STATES].tolist()]
    scalar: dict[bool, list[float]] = {True: [], False: []}
    for _ in range(max(1, repeats // 2)):
        for flag in (True, False):
            one = checkers[flag][margins[-1]].is_state_valid
            t0 = time.perf_counter()
            for q in rows:
                one(q)
            scalar[flag].append(len(rows) / (time.perf_counter() - t0))
    out["scalar_states"] = len(rows)
    out["scalar_on_states_per_s"] = round(max(scalar[True]))
    out["scalar_off_states_per_s"] = round(max(scalar[False]))
    out["scalar_ratio"] = round(max(scalar[True]) / max(scalar[False]), 2)
    return out


def plan_runs(world: World, rounds: int) -> dict[str, Any]:
    """Default 1 s Hybrid A* plans, stage on and off alternating."""
    runs: dict[str, list[dict[str, Any]]] = {"on": [], "off": []}
    for _ in range(rounds):
        for key, cls in (("on", Planner), ("off", StageOff)):
            planner = cls(world, config=_config(None))
            planner.warm_up()
            res = planner.plan()
            margins = {res.stats.get("margin_coarse"), res.stats.get("margin_fine")} - {None}
            runs[key].append({
                "status": res.status.value,
                "first": res.stats.get("first_solution_time"),
                "length": res.trajectory.length if res.solved else None,
                "fcl_queries": sum(planner.checker(m).stats.fcl_queries for m in margins),
                "stopped_by": res.stats.get("stopped_by"),
            })
    out: dict[str, Any] = {}
    for key, got in runs.items():
        firsts = [g["first"] for g in got if g["first"] is not None]
        lengths = [g["length"] for g in got if g["length"] is not None]
        out[key] = {
            "runs": len(got),
            "solved": len(lengths),
            "statuses": sorted(g["status"] for g in got),
            "first_solution_s_median": round(statistics.median(firsts), 3) if firsts else None,
            "first_solution_s": [round(f, 3) for f in firsts],
            "length_median": round(statistics.median(lengths), 2) if lengths else None,
            "lengths": [round(v, 2) for v in lengths],
            "fcl_queries_median": int(statistics.median(g["fcl_queries"] for g in got)),
            "stopped_by": sorted(str(g["stopped_by"]) for g in got),
        }
    on, off = out["on"]["first_solution_s_median"], out["off"]["first_solution_s_median"]
    out["first_solution_ratio"] = round(off / on, 2) if on and off else None
    return out


def separation_report(repeats: int, rounds: int) -> dict[str, Any]:
    report: dict[str, Any] = {"load_average": [round(v, 2) for v in os.getloadavg()]}
    for name in SEPARATION_MAPS:
        world = nhplan.load_world(ROOT / "maps" / f"{name}.yaml")
        margins, batches = record_batches(world)
        entry = {"vehicle": getattr(world.vehicle, "name", None),
                 "batches": replay(world, margins, batches, repeats),
                 "plans": plan_runs(world, rounds)}
        b, p = entry["batches"], entry["plans"]
        print(f"{name:13s} batches on {b['steady_on_states_per_s']:>9,d}/s off "
              f"{b['steady_off_states_per_s']:>9,d}/s x{b['steady_ratio']} (first replay "
              f"x{b['first_ratio']}, scalar x{b['scalar_ratio']}), FCL queries "
              f"{b['first_on_fcl_queries']} vs {b['first_off_fcl_queries']}; plans first solution "
              f"{p['on']['first_solution_s_median']} vs {p['off']['first_solution_s_median']} s,"
              f" length {p['on']['length_median']} vs {p['off']['length_median']} m, solved "
              f"{p['on']['solved']}/{p['on']['runs']} vs {p['off']['solved']}/{p['off']['runs']}")
        report[name] = entry
    report["load_average_end"] = [round(v, 2) for v in os.getloadavg()]
    return report


def naive_report(n: int, n_naive: int, repeats: int) -> dict[str, Any]:
    setups = [
        ("random100", random_world(), vehicle("car")),
        ("tb3", nhplan.load_world(TB3), vehicle("robot")),
    ]
    report: dict[str, Any] = {"worlds": {}}
    for name, world, veh in setups:
        t0 = time.perf_counter()
        checker = CollisionChecker(world, veh)
        build = time.perf_counter() - t0
        naive = NaiveChecker(world, veh)
        rng = np.random.default_rng(42)
        length = max(b.rectangle.length for b in veh.bodies)
        dists = {
            "uniform": uniform_states(world, n, rng),
            "near": near_states(world, n, rng, 0.5 * length),
        }
        if world.grid is not None:
            dists["free_cells"] = free_cell_states(world, n, rng)
        entry: dict[str, Any] = {
            "vehicle": veh.name,
            "obstacles": len(world.obstacles),
            "fcl_triangles": checker.model.n_triangles,
            "cell_size": round(checker.cell_size, 5),
            "build_s": round(build, 3),
        }
        for dname, states in dists.items():
            entry[dname] = measure(world, veh, states, checker, naive, n_naive, repeats)
            fig = entry[dname]
            print(
                f"{name:10s} {dname:10s} {fig['states_per_s']:>10,d} states/s  "
                f"naive {fig['naive_states_per_s']:>7,d}/s  x{fig['ratio_vs_naive']:<6} "
                f"decided w/o FCL {fig['prefilter_decided_fraction']:.3f}  "
                f"valid {fig['valid_fraction']:.3f}  "
                f"disagree {fig['disagreements_vs_naive']} "
                f"(>1mm {fig['disagreements_beyond_1mm']})"
            )
        report["worlds"][name] = entry
    uniform = [w["uniform"] for w in report["worlds"].values()]
    report["states_per_s"] = min(u["states_per_s"] for u in uniform)
    report["ratio_vs_naive"] = min(u["ratio_vs_naive"] for u in uniform)
    report["near_states_per_s"] = min(w["near"]["states_per_s"] for w in report["worlds"].values())
    report["near_ratio_vs_naive"] = min(
        w["near"]["ratio_vs_naive"] for w in report["worlds"].values()
    )
    report["distribution"] = "uniform x, y in bounds, uniform yaw (headline); near, free_cells"
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer states (a smoke run)")
    parser.add_argument("--n", type=int, default=200_000, help="states per distribution")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--plans", type=int, default=5, help="1 s plans per map, stage on/off")
    parser.add_argument("--part", choices=("naive", "separation", "all"), default="all")
    args = parser.parse_args()
    n = 20_000 if args.quick else args.n
    n_naive = 2_000 if args.quick else 5_000
    repeats = 2 if args.quick else args.repeats

    report: dict[str, Any] = {}
    if args.part in ("naive", "all"):
        report.update(naive_report(n, n_naive, repeats))
    if args.part in ("separation", "all"):
        sep = separation_report(repeats, 2 if args.quick else args.plans)
        report["separation"] = sep
        report["separation_batch_ratio"] = min(sep[m]["batches"]["steady_ratio"]
                                               for m in SEPARATION_MAPS)
        ratios = [sep[m]["plans"]["first_solution_ratio"] for m in SEPARATION_MAPS]
        report["separation_first_solution_ratio"] = (
            min(ratios) if all(r is not None for r in ratios) else None)
    print(json.dumps(report, sort_keys=True))


if __name__ == "__main__":
    main()
