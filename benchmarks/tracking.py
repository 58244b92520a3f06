"""Closed-loop tracking speed: simulated seconds per wall second, per controller.

Problem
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

Run: ``.venv/bin/python benchmarks/tracking.py [--repeats N]``; the last stdout line is JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from nhplan import Trajectory, vehicle
from nhplan.tracking import CONTROLLERS, SimulationConfig, make_controller, simulate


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    path = course()
    car = vehicle("car")
    cfg = SimulationConfig(offset=(0.0, 0.3, math.radians(5.0)), delay=0.05, seed=1)
    print(f"path: {path.length:.1f} m, {path.cusps} cusps, {len(path)} states")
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
    print(json.dumps({
        "benchmark": "tracking", "path_length_m": path.length, "cusps": path.cusps,
        "control_hz": 1.0 / cfg.dt, "controllers": figures,
        "baseline_sim_per_wall": sim_time / base, "mpc_realtime_factor": mpc,
        "mpc_at_least_10x": mpc >= 10.0,
    }))


if __name__ == "__main__":
    main()
