"""Cars with trailers: collision-check throughput, ODE accuracy and verification time.

Measured in one run, each articulated figure beside the car's (the baseline) on the same world:

* ``check``: ``CollisionChecker.is_valid`` states/s in batches of 10^4 on 100 random obstacles
  over 100 m x 100 m (x, y, yaw uniform; every hitch angle uniform within its jackknife limit),
  and ``is_state_valid`` states/s one by one; best of ``--repeats`` rounds;
* ``ode``: the largest sideways slip speed of any trailer axle under ``derivative`` (central
  difference of the hitch geometry, as in the tests) and the heading error of ``integrate_arc``
  against a 10x finer integration over a 20 m full-lock reverse arc;
* ``verify``: ``nhplan.verify`` seconds for a 90 m path (5 cm states) at 1 cm.

Run: ``.venv/bin/python benchmarks/trailer_checks.py [--quick]``.  The last stdout line is one
JSON object.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from typing import Any

import numpy as np
import shapely

import nhplan
from nhplan import Bounds, CollisionChecker, World
from nhplan.vehicles import CarWithTrailers, VehicleModel, vehicle

NAMES = ("car", "car-trailer", "truck-trailer", "tug-2")


def _world(seed: int) -> World:
    rng = np.random.default_rng(seed)
    boxes = []
    for x, y, a, w, h in zip(rng.uniform(0, 100, 100), rng.uniform(0, 100, 100),
                             rng.uniform(0, math.pi, 100), rng.uniform(0.5, 3, 100),
                             rng.uniform(0.5, 3, 100), strict=True):
        box = shapely.box(-w / 2, -h / 2, w / 2, h / 2)
        boxes.append(shapely.affinity.translate(shapely.affinity.rotate(box, a, use_radians=True),
                                                x, y))
    return World(Bounds(0, 0, 100, 100), tuple(boxes))


def _states(model: VehicleModel, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    base = np.column_stack([rng.uniform(0, 100, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    if not isinstance(model, CarWithTrailers):
        return base
    limits = model.max_hitch_angles
    phi = rng.uniform(-1, 1, (n, model.n_trailers)) * limits
    return np.column_stack([base, base[:, 2:3] - np.cumsum(phi, axis=1)])


def _best(fn: Any, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def check_rates(n: int, repeats: int) -> dict[str, dict[str, float]]:
    world = _world(1)
    out: dict[str, dict[str, float]] = {}
    for name in NAMES:
        model = vehicle(name)
        cc = CollisionChecker(world, model)
        states = _states(model, n, 2)
        cc.is_valid(states[:200])
        batch = _best(lambda: cc.is_valid(states), repeats)  # noqa: B023
        few = states[: max(200, n // 20)]
        one = _best(lambda: [cc.is_state_valid(s) for s in few], repeats)  # noqa: B023
        out[name] = {"batch_states_per_s": n / batch, "single_states_per_s": len(few) / one,
                     "valid_share": float(np.mean(cc.is_valid(states)))}
    for name in NAMES:
        out[name]["batch_ratio_vs_car"] = (out[name]["batch_states_per_s"]
                                           / out["car"]["batch_states_per_s"])
        out[name]["single_ratio_vs_car"] = (out[name]["single_states_per_s"]
                                            / out["car"]["single_states_per_s"])
    return out


def ode_errors() -> dict[str, float]:
    worst_slip = 0.0
    worst_arc = 0.0
    rng = np.random.default_rng(3)
    for name in NAMES[1:]:
        model = vehicle(name)
        assert isinstance(model, CarWithTrailers)
        states = _states(model, 2000, 4)
        controls = np.column_stack([rng.uniform(-2, 2, 2000),
                                    rng.uniform(-model.max_steer, model.max_steer, 2000)])
        f = model.derivative(states, controls)
        eps = 1e-5
        ahead = model.body_poses(states + eps * f)
        behind = model.body_poses(states - eps * f)
        vel = (ahead[..., :2] - behind[..., :2]) / (2 * eps)
        yaw = model.body_poses(states)[..., 2]
        slip = np.abs(-vel[..., 0] * np.sin(yaw) + vel[..., 1] * np.cos(yaw))
        worst_slip = max(worst_slip, float(slip.max()))
        start = model.in_line(np.zeros(3))
        coarse = model.integrate_arc(start, -1, model.max_curvature, 20.0, 0.5)
        fine = model.integrate_arc(start, -1, model.max_curvature, 20.0, 0.5, max_substep=0.005)
        worst_arc = max(worst_arc, float(np.max(np.abs(nhplan.wrap_angle(coarse - fine)))))
    return {"max_slip_speed_m_per_s": worst_slip, "integrate_arc_max_heading_error": worst_arc}


def verify_times(repeats: int) -> dict[str, float]:
    world = World(Bounds(-100, -100, 100, 100), (shapely.box(90, 90, 95, 95),))
    out: dict[str, float] = {}
    for name in ("car", "truck-trailer"):
        model = vehicle(name)
        pieces = [(1, 0.0, 30.0), (1, 0.05, 30.0), (1, 0.0, 20.0), (-1, 0.0, 5.0), (1, -0.03, 5.0)]
        state = np.array([[-40.0, 0.0, 0.0]])
        if isinstance(model, CarWithTrailers):
            state = model.in_line(state)
        chunks, gears = [state], []
        for sign, k, length in pieces:
            if isinstance(model, CarWithTrailers):
                arc = model.integrate_arc(state, sign, k, length, 0.05)[1:, 0]
            else:
                from nhplan.dynamics.integrators import exact_arc

                s = np.arange(1, round(length / 0.05) + 1) * 0.05
                arc = exact_arc(state[0], sign, math.atan(k * model.wheelbase),  # type: ignore[attr-defined]
                                model.wheelbase, s[:, None])  # type: ignore[attr-defined]
                arc = arc.reshape(-1, 3)
            chunks.append(arc)
            gears += [sign] * len(arc)
            state = arc[-1:]
        states = np.vstack(chunks)
        g = np.array([*gears, gears[-1]], dtype=float)  # gear leaving each state
        v = nhplan.verify(states, g, world, model, states[0], states[-1], check_step=0.01)
        assert v.feasible, (name, v.summary())
        out[f"{name}_s"] = _best(
            lambda: nhplan.verify(states, g, world, model, states[0], states[-1],  # noqa: B023
                                  check_step=0.01), repeats)
        out[f"{name}_checked_poses"] = v.checked_poses
    out["ratio_truck_vs_car"] = out["truck-trailer_s"] / out["car_s"]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    n = 2000 if args.quick else 10000
    report = {
        "load_average": os.getloadavg()[0],
        "check": check_rates(n, args.repeats),
        "ode": ode_errors(),
        "verify": verify_times(1 if args.quick else args.repeats),
    }
    for key, value in report.items():
        print(f"{key}: {value}")
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
