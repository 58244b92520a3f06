"""Closed-loop tracking: the acceptance matrix over the shipped maps, and the loop's speed.

Matrix
    Every shipped map whose vehicle is a car (articulated vehicles left out), planned for
    tracking (``nhplan.plan(world, seed=1, margin=TRACKING_MARGIN,
    steer_reserve=TRACKING_STEER_RESERVE)``, run to its work budget), driven by every
    controller from a 0.3 m / 5 degree start offset with a 50 ms actuation delay, the real
    steering limit and 1 rad/s steering rate.  Per cell: contact, final position and heading
    error, RMS cross-track over the whole drive (the offset's transient included: the issue's
    figure), the distance to first come within 2 cm of the path and the RMS from there on, the
    max cross-track error, and the RMS of the same drive started on the path (no offset).
    Per map, the floor no controller can beat (``nhplan.tracking.bound``: the least
    ``integral e^2`` of a car bounded by its turning radius returning from the offset, over
    the drive length) and the best controller's RMS as a multiple of it.
Speed problem
    A ~100 m path with two cusps, built from exact arcs and lines (no map, so the figure is
    the tracking loop alone): forward through S-bends, reverse along a curve, forward again.
    The kinematic car preset; 20 Hz control (``dt`` 0.05 s), 5 exact-arc integration steps
    per period, 50 ms actuation delay (with its predictor), 0.3 m / 5 degree initial offset,
    1 rad/s steering-rate limit; the default speed profile (2 m/s, 1 m/s^2, 1.5 m/s^2,
    1 m/s^2 lateral, steering-rate caps).
nhplan
    ``nhplan.tracking.simulate`` with each controller (PID, pure pursuit, Stanley, LQR, MPC
    through OSQP), speed profile included.
Baseline (same run)
    A plain-Python loop stepping the same kinematic model (``math`` exact arc, same 5 steps per
    period and the same simulated time) with a fixed control and no controller: what the
    model alone costs per simulated second in Python.
Figure
    Simulated seconds per wall second (best of ``--repeats``); for MPC also whether it runs at
    least 10x faster than real time at 20 Hz.

Articulated (cars with trailers)
    The trailer maps (``trailer_lane``, ``trailer_yard``, ``tug_yard``) planned the same way
    (the steering reserve applies to the tractor), driven by pure pursuit, LQR and MPC from
    the same offset and delay: pass/fail, RMS of the tractor and of the last trailer's axle,
    simulated seconds per wall second against a loop of the articulated model alone (RK4,
    same steps) timed in the same run.

Run: ``.venv/bin/python benchmarks/tracking.py [--repeats N] [--no-matrix] [--no-articulated]
[--only-articulated]``; the last stdout line is JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

import nhplan
from nhplan import Trajectory, vehicle
from nhplan.planning.planner import vehicle_kind
from nhplan.planning.problem import TRACKING_MARGIN, TRACKING_STEER_RESERVE
from nhplan.tracking import CONTROLLERS, SimulationConfig, make_controller, simulate
from nhplan.tracking.bound import path_offset_bound

MAPS = Path(__file__).resolve().parents[1] / "maps"
OFFSET = (0.0, 0.3, math.radians(5.0))


def arc(start: np.ndarray, radius: float, angle: float, n: int) -> Trajectory:
    """A circular arc (left for angle > 0) of the rear axle from ``start`` driving forward."""
    x0, y0, h0 = start
    t = np.linspace(0.0, abs(angle), n)
    side = 1.0 if angle > 0 else -1.0
    cx, cy = x0 - side * radius * math.sin(h0), y0 + side * radius * math.cos(h0)
    h = h0 + side * t
    return Trajectory.of(np.stack([cx + side * radius * np.sin(h), cy - side * radius * np.cos(h),
                                   h], axis=1))


def line(start: np.ndarray, length: float, n: int) -> Trajectory:
    s = np.linspace(0.0, length, n)
    x0, y0, h0 = start
    return Trajectory.of(np.stack([x0 + s * math.cos(h0), y0 + s * math.sin(h0),
                                   np.full(n, h0)], axis=1))


def backwards(piece: Trajectory) -> Trajectory:
    """The same curve driven in reverse: the car faces the other way (yaw - pi)."""
    s = piece.states.copy()
    s[:, 2] -= math.pi
    return Trajectory.of(s)


def course() -> Trajectory:
    """About 100 m: forward S-bends, a cusp, a reversing curve, a cusp, forward again."""
    pieces: list[Trajectory] = []
    pose = np.array([0.0, 0.0, 0.0])

    def add(p: Trajectory) -> None:
        nonlocal pose
        pieces.append(p)
        pose = p.states[-1].copy()

    add(line(pose, 12.0, 241))
    add(arc(pose, 8.0, math.pi / 2, 252))
    add(line(pose, 8.0, 161))
    add(arc(pose, 8.0, -math.pi / 2, 252))
    add(line(pose, 10.0, 201))
    # reverse: drive a curve with the car facing the other way
    flipped = pose + np.array([0.0, 0.0, math.pi])
    first = arc(flipped, 7.0, math.pi / 3, 150)
    second = line(first.states[-1], 10.0, 201)
    add(backwards(Trajectory.join([first, second])))
    add(line(pose, 12.0, 241))
    add(arc(pose, 7.0, -1.0, 140))
    add(line(pose, 6.0, 121))
    return Trajectory.join(pieces)


def baseline(sim_time: float, dt: float, substeps: int, wheelbase: float) -> float:
    """Wall seconds for a plain-Python loop stepping the kinematic car for ``sim_time``."""
    h = dt / substeps
    x = y = yaw = 0.0
    v, steer = 1.5, 0.2
    t0 = time.perf_counter()
    for _ in range(round(sim_time / dt)):
        for _ in range(substeps):
            ds = v * h
            turn = ds * math.tan(steer) / wheelbase
            half = 0.5 * turn
            chord = ds if abs(half) < 1e-9 else ds * math.sin(half) / half
            x += chord * math.cos(yaw + half)
            y += chord * math.sin(yaw + half)
            yaw += turn
    return time.perf_counter() - t0


def matrix() -> dict[str, Any]:
    """Plan every car map for tracking and drive it with every controller."""
    cells: dict[str, Any] = {}
    print(f"acceptance matrix: plans with margin {TRACKING_MARGIN} m, steer reserve "
          f"{TRACKING_STEER_RESERVE:.0%}; start offset 0.3 m / 5 deg, delay 50 ms")
    print(f"{'map':17s} {'controller':13s} {'ok':4s} {'contact':7s} {'final m':>7s} "
          f"{'deg':>5s} {'RMS':>6s} {'settle m':>8s} {'RMS set':>7s} {'max':>6s} "
          f"{'RMS 0':>6s}")
    for p in sorted(MAPS.glob("*.yaml")):
        world = nhplan.load_world(p)
        car = world.vehicle
        if car is None or vehicle_kind(car) == "articulated":
            print(f"{p.stem}: skipped (articulated vehicle)")
            continue
        t0 = time.perf_counter()
        result = nhplan.plan(world, seed=1, time_limit=900.0, margin=TRACKING_MARGIN,
                             steer_reserve=TRACKING_STEER_RESERVE)
        plan_s = time.perf_counter() - t0
        path = result.trajectory
        print(f"{p.stem}: {result.status.value}, {path.length:.1f} m, {path.cusps} cusps, "
              f"planned in {plan_s:.0f} s ({result.stats.get('stopped_by')})")
        row: dict[str, Any] = {"length_m": path.length, "cusps": path.cusps,
                               "plan_s": plan_s, "controllers": {}}
        for name in CONTROLLERS:
            cfg = SimulationConfig(offset=OFFSET, delay=0.05, seed=1)
            m = simulate(path, car, make_controller(name), cfg, world=world).metrics
            cfg0 = SimulationConfig(delay=0.05, seed=1)
            m0 = simulate(path, car, make_controller(name), cfg0, world=world).metrics
            ok = bool(m["completed"] and not m["contact"] and m["final_position_error"] <= 0.15
                      and math.degrees(m["final_heading_error"]) <= 3.0)
            settled = m["rms_cross_track_settled"]
            cell = {"ok": ok, "contact": bool(m["contact"]),
                    "final_position_error": m["final_position_error"],
                    "final_heading_error_deg": math.degrees(m["final_heading_error"]),
                    "rms_cross_track": m["rms_cross_track"], "settle_distance":
                    m["settle_distance"], "rms_cross_track_settled": settled,
                    "max_cross_track": m["max_cross_track"],
                    "rms_cross_track_no_offset": m0["rms_cross_track"],
                    "no_offset_ok": bool(m0["completed"] and not m0["contact"])}
            row["controllers"][name] = cell
            print(f"{p.stem:17s} {name:13s} {'PASS' if ok else 'FAIL':4s} "
                  f"{'yes' if m['contact'] else 'no':7s} {m['final_position_error']:7.3f} "
                  f"{cell['final_heading_error_deg']:5.2f} {m['rms_cross_track']:6.3f} "
                  f"{m['settle_distance'] or float('nan'):8.1f} "
                  f"{settled if settled is not None else float('nan'):7.3f} "
                  f"{m['max_cross_track']:6.3f} {m0['rms_cross_track']:6.3f}", flush=True)
        best = min(("lqr", "mpc"), key=lambda c: row["controllers"][c]["rms_cross_track"])
        row["best"] = best
        bound = path_offset_bound(path, car.min_turning_radius, OFFSET)
        row["rms_bound"] = bound.rms
        row["offset_integral_bound"] = bound.integral
        got = row["controllers"][best]["rms_cross_track"]
        print(f"{p.stem}: floor on the whole-drive RMS from the offset {bound.rms:.4f} m "
              f"(min integral e^2 ds {bound.integral:.4f} m^3 over {bound.length:.1f} m); "
              f"best ({best}) {got:.4f} m = {got / bound.rms:.2f}x the floor"
              + ("; 0.05 m is infeasible here" if bound.rms > 0.05 else ""), flush=True)
        cells[p.stem] = row
    return cells


ARTICULATED = ("pure-pursuit", "lqr", "mpc")


def articulated_baseline(vehicle_: Any, sim_time: float, dt: float, substeps: int) -> float:
    """Wall seconds of a loop stepping the articulated model alone (RK4, fixed control)."""
    from nhplan.dynamics import rk4_step
    from nhplan.dynamics.trailers import KinematicCarWithTrailers

    model = KinematicCarWithTrailers(vehicle_, -2.4, 2.4)
    x = np.asarray(vehicle_.in_line([0.0, 0.0, 0.0])[0], dtype=float)
    u = np.array([1.0, 0.1])
    h = dt / substeps
    t0 = time.perf_counter()
    for _ in range(round(sim_time / dt) * substeps):
        x = rk4_step(model, x, u, h)
    return time.perf_counter() - t0


def articulated_matrix() -> dict[str, Any]:
    """The trailer maps planned for tracking (margin and steering reserve, as for the cars),
    each driven by pure pursuit, LQR and MPC from the 0.3 m / 5 degree offset with a 50 ms
    delay: the acceptance figures per cell, and each drive's simulated seconds per wall second
    (the contact check included) beside the articulated model's own loop."""
    from nhplan.tracking import simulate_articulated

    cells: dict[str, Any] = {}
    for name in ("trailer_lane", "trailer_yard", "tug_yard"):
        world = nhplan.load_world(MAPS / f"{name}.yaml")
        t0 = time.perf_counter()
        result = nhplan.plan(world, seed=1, time_limit=900.0, margin=TRACKING_MARGIN,
                             steer_reserve=TRACKING_STEER_RESERVE)
        plan_s = time.perf_counter() - t0
        path = result.trajectory
        cfg = SimulationConfig(offset=OFFSET, delay=0.05, seed=1)
        row: dict[str, Any] = {"length_m": path.length, "cusps": path.cusps, "plan_s": plan_s,
                               "controllers": {}}
        print(f"{name}: {result.status}, {path.length:.1f} m, {path.cusps} cusps, planned in "
              f"{plan_s:.0f} s")
        for c in ARTICULATED:
            t0 = time.perf_counter()
            r = simulate_articulated(path, world.vehicle, c, cfg, world=world)
            wall = time.perf_counter() - t0
            m = r.metrics
            ok = (m["completed"] and m["contact"] is False and m["final_position_error"] <= 0.15
                  and math.degrees(m["final_heading_error"]) <= 3.0)
            sim = float(r.times[-1])
            base = articulated_baseline(world.vehicle, sim, cfg.dt, cfg.substeps)
            row["controllers"][c] = {
                "ok": bool(ok), "status": m["status"], "contact": m["contact"],
                "final_position_error": m["final_position_error"],
                "final_heading_error_deg": math.degrees(m["final_heading_error"]),
                "final_trailer_heading_error_deg": math.degrees(
                    m["final_trailer_heading_error"]),
                "rms_cross_track": m["rms_cross_track"],
                "rms_cross_track_last": m["rms_cross_track_last"],
                "max_cross_track_last": m["max_cross_track_last"],
                "max_hitch_angle_deg": math.degrees(m["max_hitch_angle"]),
                "sim_s": sim, "wall_s": wall, "sim_per_wall": sim / wall,
                "baseline_sim_per_wall": sim / base,
            }
            print(f"  {c:13s} {'PASS' if ok else 'FAIL'} {m['status']:9s} contact "
                  f"{m['contact']!s:5s} final {m['final_position_error']:.3f} m "
                  f"{math.degrees(m['final_heading_error']):.2f} deg, RMS tractor "
                  f"{m['rms_cross_track']:.3f} last trailer {m['rms_cross_track_last']:.3f} m,"
                  f" {sim / wall:.1f}x real time (model loop alone {sim / base:.0f}x)")
        cells[name] = row
    return cells


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-matrix", action="store_true", help="only the speed figures")
    ap.add_argument("--no-articulated", action="store_true",
                    help="leave out the trailer maps (cars with trailers)")
    ap.add_argument("--only-articulated", action="store_true",
                    help="only the trailer maps")
    args = ap.parse_args()
    articulated = {} if args.no_articulated else articulated_matrix()
    if args.only_articulated:
        print(json.dumps({"benchmark": "tracking", "articulated": articulated}))
        return
    table = {} if args.no_matrix else matrix()
    path = course()
    car = vehicle("car")
    cfg = SimulationConfig(offset=OFFSET, delay=0.05, seed=1)
    print(f"speed: path {path.length:.1f} m, {path.cusps} cusps, {len(path)} states")
    figures: dict[str, dict[str, float]] = {}
    sim_time = 0.0
    for name in CONTROLLERS:
        walls, last = [], None
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            last = simulate(path, car, make_controller(name), cfg)
            walls.append(time.perf_counter() - t0)
        assert last is not None
        sim = float(last.times[-1])
        sim_time = max(sim_time, sim)
        best = min(walls)
        figures[name] = {"sim_s": sim, "wall_s": best, "sim_per_wall": sim / best,
                         "rms_cross_track": last.metrics["rms_cross_track"],
                         "completed": bool(last.metrics["completed"])}
        print(f"{name:13s} simulated {sim:6.1f} s in {best:6.3f} s wall: "
              f"{sim / best:7.1f}x real time, RMS {last.metrics['rms_cross_track']:.3f} m")
    base = min(baseline(sim_time, cfg.dt, cfg.substeps, car.wheelbase)
               for _ in range(args.repeats))
    print(f"baseline (plain-Python model loop, no controller): {sim_time / base:,.0f}x real time")
    mpc = figures["mpc"]["sim_per_wall"]
    summary: dict[str, Any] = {}
    if table:
        rms = {c: float(np.mean([r["controllers"][c]["rms_cross_track"] for r in table.values()]))
               for c in CONTROLLERS}
        cells = [c for r in table.values() for c in r["controllers"].values()]
        summary = {
            "cells": len(cells), "cells_passing": sum(c["ok"] for c in cells),
            "mean_rms_cross_track": rms,
            "best_rms_per_map": {m: r["controllers"][r["best"]]["rms_cross_track"]
                                 for m, r in table.items()},
            "rms_bound_per_map": {m: r["rms_bound"] for m, r in table.items()},
            "best_over_bound_per_map": {
                m: r["controllers"][r["best"]]["rms_cross_track"] / r["rms_bound"]
                for m, r in table.items()},
            "best_rms_settled_per_map": {
                m: min(r["controllers"][c]["rms_cross_track_settled"] or math.inf
                       for c in ("lqr", "mpc")) for m, r in table.items()},
            "best_rms_no_offset_per_map": {
                m: min(r["controllers"][c]["rms_cross_track_no_offset"] for c in ("lqr", "mpc"))
                for m, r in table.items()},
        }
        print(f"matrix: {summary['cells_passing']}/{summary['cells']} cells pass; mean RMS "
              + ", ".join(f"{c} {v:.3f}" for c, v in rms.items()))
    print(json.dumps({
        "benchmark": "tracking", "path_length_m": path.length, "cusps": path.cusps,
        "control_hz": 1.0 / cfg.dt, "controllers": figures,
        "baseline_sim_per_wall": sim_time / base, "mpc_realtime_factor": mpc,
        "mpc_at_least_10x": mpc >= 10.0, "matrix": table, "matrix_summary": summary,
        "articulated": articulated,
    }))


if __name__ == "__main__":
    main()
