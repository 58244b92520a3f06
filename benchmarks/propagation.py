"""Propagation + validity rate of ``propagate_while_valid`` against a per-state Python loop.

Problem
    ``maps/maze.yaml`` with its car; the kinematic car with reverse, ``|v| <= 3`` m/s; ``dt``
    0.1 s; ``--batch`` controls (default 64) drawn uniformly within the control bounds, each
    from its own start state (uniform free states of the maze, as tree nodes would be), for
    ``--duration`` seconds (default 3 s, 30 steps).  The footprint is inflated by
    ``rectangle_motion_margin`` for steps of ``v_max * dt`` so the checks prove the motion
    between steps (both methods use the same inflation).
nhplan
    One ``propagate_while_valid`` call: RK4 through the compiled chunk kernel with the compiled
    screen (the headline, like for like with the baseline's RK4: the checker's own bounds and
    prefilter proofs in compiled code, FCL for the undecided bodies only, see
    ``nhplan.dynamics.screen``; the screened checker is built once, as a planner keeps it),
    the same without the screen (``screened=False``: every state
    through ``CollisionChecker.is_valid``), RK4 with numpy stepping (``compiled=False``), and
    the exact arc (closed form, no stepping).  Also the second-order car with velocity Verlet
    (its own controls and starts; no baseline).  The screened and unscreened runs must agree
    on every control's last valid step (``screen_disagreements``, 0 by construction; the test
    ``tests/test_dynamics_screen.py`` checks it on many more motions).
Baseline (what an OMPL-Python user writes)
    Per control, per step: a plain-Python RK4 step of the bicycle (``math``), then a shapely
    footprint polygon for that state tested against the prepared obstacle union and the
    bounds box; stop at the first invalid step.
Figure
    States per second, counting for both methods the same states: each valid step plus the
    first invalid one (nhplan's chunking integrates a few states past a collision and drops
    them; they are not counted).  Each figure is the best of ``--repeats`` interleaved rounds
    (the machine is shared); medians are given beside.  A round times ``--inner`` (10)
    consecutive nhplan calls (each is only ~1-3 ms) and one baseline run (~30-50 ms).  The
    two methods' last valid steps are compared (they differ only where FCL and shapely
    disagree about touching, or by rounding).

Run: ``.venv/bin/python benchmarks/propagation.py [--quick]``; the last stdout line is JSON.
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
from numpy.typing import NDArray

import nhplan
from nhplan import Car, CollisionChecker, World
from nhplan.collision import rectangle_motion_margin
from nhplan.dynamics import KinematicCar, SecondOrderCar, max_step_length, propagate_while_valid
from nhplan.dynamics.screen import ScreenedChecker

MAP = Path(__file__).resolve().parents[1] / "maps" / "maze.yaml"


def free_starts(
    world: World, checker: CollisionChecker, n: int, rng: np.random.Generator
) -> NDArray[np.float64]:
    b = world.bounds
    out: list[NDArray[np.float64]] = []
    while sum(len(o) for o in out) < n:
        s = np.column_stack([rng.uniform(b.xmin, b.xmax, 4 * n), rng.uniform(b.ymin, b.ymax, 4 * n),
                             rng.uniform(-np.pi, np.pi, 4 * n)])
        out.append(s[checker.is_valid(s)])
    return np.concatenate(out)[:n]


class NaiveLoop:
    """The per-state baseline: Python RK4 of the bicycle plus a shapely footprint test."""

    def __init__(self, world: World, car: Car, margin: float, wheelbase: float) -> None:
        fp = car.footprint
        self.corners = [(fp.xmin - margin, fp.ymin - margin), (fp.xmax + margin, fp.ymin - margin),
                        (fp.xmax + margin, fp.ymax + margin), (fp.xmin - margin, fp.ymax + margin)]
        self.obstacles = shapely.union_all(np.array(world.obstacles, dtype=object))
        shapely.prepare(self.obstacles)
        b = world.bounds
        self.inside = shapely.box(b.xmin, b.ymin, b.xmax, b.ymax)
        shapely.prepare(self.inside)
        self.L = wheelbase

    def f(self, x: float, y: float, yaw: float, v: float, steer: float) -> tuple[float, ...]:
        return v * math.cos(yaw), v * math.sin(yaw), v / self.L * math.tan(steer)

    def rk4(self, s: tuple[float, float, float], v: float, steer: float, h: float
            ) -> tuple[float, float, float]:
        x, y, yaw = s
        k1 = self.f(x, y, yaw, v, steer)
        k2 = self.f(x + h / 2 * k1[0], y + h / 2 * k1[1], yaw + h / 2 * k1[2], v, steer)
        k3 = self.f(x + h / 2 * k2[0], y + h / 2 * k2[1], yaw + h / 2 * k2[2], v, steer)
        k4 = self.f(x + h * k3[0], y + h * k3[1], yaw + h * k3[2], v, steer)
        return (x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                y + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
                yaw + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]))

    def valid(self, s: tuple[float, float, float]) -> bool:
        c, sn = math.cos(s[2]), math.sin(s[2])
        poly = shapely.Polygon([(s[0] + c * a - sn * b, s[1] + sn * a + c * b)
                                for a, b in self.corners])
        return bool(self.inside.covers(poly)) and not self.obstacles.intersects(poly)

    def run(self, starts: NDArray[np.float64], controls: NDArray[np.float64], steps: int,
            dt: float) -> tuple[list[int], int]:
        last, checked = [], 0
        for s0, (v, steer) in zip(starts, controls, strict=True):
            s = (float(s0[0]), float(s0[1]), float(s0[2]))
            checked += 1
            if not self.valid(s):
                last.append(-1)
                continue
            k = 0
            while k < steps:
                s = self.rk4(s, float(v), float(steer), dt)
                checked += 1
                if not self.valid(s):
                    break
                k += 1
            last.append(k)
        return last, checked


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--dt", type=float, default=0.1)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--inner", type=int, default=10,
                    help="consecutive calls per timing (a planner calls it back to back)")
    ap.add_argument("--quick", action="store_true", help="3 repeats")
    args = ap.parse_args()
    repeats = 3 if args.quick else args.repeats

    world = nhplan.load_world(MAP)
    car = world.vehicle
    assert isinstance(car, Car)
    model = KinematicCar.for_car(car, v_max=3.0, reverse=True)
    step = max_step_length(model, args.dt)
    margin = rectangle_motion_margin(car.footprint, model.min_turning_radius, step)
    checker = CollisionChecker(world, car, margin=margin)
    # built once, like the checker (and the baseline's prepared shapely geometry): a planner
    # keeps it for every call (kinodynamic/setup.py)
    fast = ScreenedChecker(checker)
    rng = np.random.default_rng(7)
    n = args.batch
    starts = free_starts(world, checker, n, rng)
    controls = rng.uniform(model.low, model.high, (n, 2))
    steps = math.ceil(args.duration / args.dt - 1e-9)
    naive = NaiveLoop(world, car, margin, model.wheelbase)

    sec = SecondOrderCar.for_car(car, max_accel=2.0, max_steer_rate=0.6, v_max=3.0,
                                 reverse=True)
    sec_starts = np.column_stack([starts, rng.uniform(-3.0, 3.0, n),
                                  rng.uniform(-sec.max_steer, sec.max_steer, n)])
    sec_controls = rng.uniform(sec.low, sec.high, (n, 2))

    def ours(variant: str) -> tuple[float, Any]:
        m: KinematicCar | SecondOrderCar = sec if variant == "verlet" else model
        x0, u = (sec_starts, sec_controls) if variant == "verlet" else (starts, controls)
        method = "rk4" if variant.startswith("rk4") else variant
        ck = fast if variant in ("rk4", "exact", "verlet") else checker
        t0 = time.perf_counter()
        for _ in range(args.inner):
            out = propagate_while_valid(m, x0, u, args.duration, args.dt, method, ck,
                                        max_step=step, compiled=variant != "rk4_numpy",
                                        screened=variant != "rk4_unscreened")
        return (time.perf_counter() - t0) / args.inner, out

    variants = ("rk4", "rk4_unscreened", "rk4_numpy", "exact", "verlet")
    for v in variants:
        ours(v)  # warm-up (kernels from the disk cache, first FCL calls)
    rates: dict[str, list[float]] = {v: [] for v in (*variants, "baseline")}
    counted = 0
    last_naive: list[int] = []
    out_rk4: Any = None
    out_plain: Any = None
    for _ in range(repeats):
        for v in variants:
            t, out = ours(v)
            useful = int(np.sum(out.last_valid + 1) + np.sum(~out.completed))
            rates[v].append(useful / t)
            if v == "rk4":
                counted, out_rk4 = useful, out
            if v == "rk4_unscreened":
                out_plain = out
        t0 = time.perf_counter()
        last_naive, checked = naive.run(starts, controls, steps, args.dt)
        rates["baseline"].append(checked / (time.perf_counter() - t0))
    agree = int(np.sum(np.asarray(last_naive) == out_rk4.last_valid))
    best = {k: max(v) for k, v in rates.items()}
    report: dict[str, Any] = {
        "benchmark": "propagation",
        "map": "maze",
        "model": "KinematicCar(reverse, |v| <= 3 m/s)",
        "controls": n,
        "dt": args.dt,
        "duration": args.duration,
        "margin_m": round(margin, 4),
        "states_counted": counted,
        "completed_fraction": round(float(np.mean(out_rk4.completed)), 3),
        "states_per_s": int(best["rk4"]),
        "states_per_s_median": int(statistics.median(rates["rk4"])),
        "rk4_unscreened_states_per_s": int(best["rk4_unscreened"]),
        "screen_speedup": round(best["rk4"] / best["rk4_unscreened"], 2),
        "screen_disagreements": int(np.sum(out_rk4.last_valid != out_plain.last_valid)),
        "rk4_numpy_states_per_s": int(best["rk4_numpy"]),
        "exact_states_per_s": int(best["exact"]),
        "second_order_verlet_states_per_s": int(best["verlet"]),
        "baseline_states_per_s": int(best["baseline"]),
        "baseline_states_per_s_median": int(statistics.median(rates["baseline"])),
        "ratio_vs_baseline": round(best["rk4"] / best["baseline"], 1),
        "rk4_numpy_ratio_vs_baseline": round(best["rk4_numpy"] / best["baseline"], 1),
        "exact_ratio_vs_baseline": round(best["exact"] / best["baseline"], 1),
        "last_valid_agreement": f"{agree}/{n}",
        "target_ratio": 20.0,
        "target_met": bool(best["rk4"] / best["baseline"] >= 20.0),
        "load_average": [round(x, 2) for x in os.getloadavg()],
        "repeats": repeats,
        "inner": args.inner,
    }
    for label, key in (("rk4 (compiled)", "states_per_s"),
                       ("rk4 (unscreened)", "rk4_unscreened_states_per_s"),
                       ("rk4 (numpy)", "rk4_numpy_states_per_s"),
                       ("exact arc", "exact_states_per_s"),
                       ("2nd-order verlet", "second_order_verlet_states_per_s"),
                       ("baseline", "baseline_states_per_s")):
        print(f"{label:18s} {report[key]:>10,d} states/s  x{report[key] / best['baseline']:.1f}")
    print(json.dumps(report, sort_keys=True))


if __name__ == "__main__":
    main()
