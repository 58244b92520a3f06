"""The lower bound on the RMS cross-track error after a start offset (nhplan.tracking.bound):
sandwiched between an analytic floor and a feasible S-curve, ordered by the path's curvature,
and below what a real controller drives."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nhplan import Trajectory, vehicle
from nhplan.tracking import Segment, SimulationConfig, make_controller, simulate
from nhplan.tracking.bound import _cost_grad, offset_rms_bound

R, E0, STEP = 3.95, 0.3, 0.01


def _straight(length: float = 30.0) -> Segment:
    return Segment(np.array([[0.0, 0.0, 0.0], [length, 0.0, 0.0]]), 1, np.ones(2))


def _arc(curvature: float, length: float = 12.0) -> Segment:
    s = np.linspace(0.0, length, 601)
    h = curvature * s
    xy = np.stack([np.sin(h) / curvature, (1 - np.cos(h)) / curvature], axis=1)
    return Segment(np.column_stack([xy, h]), 1, np.ones(len(s)))


def test_the_bound_lies_between_an_analytic_floor_and_a_feasible_s_curve() -> None:
    b = offset_rms_bound(_straight(), 0.0, E0, 0.0, R, 30.0, step=STEP, max_length=8.0)
    # floor: the heading error grows by at most 1/R per metre, so e(s) >= e0 - R (1 - cos s/R)
    s = np.linspace(0.0, 3.0, 30001)
    floor = float(np.sum(np.maximum(E0 - R * (1 - np.cos(s / R)), 0.0) ** 2) * (s[1] - s[0]))
    # a feasible control: full lock towards the path, then the other way (an S of two arcs)
    theta = math.acos(1.0 - E0 / (2.0 * R))
    n = int(8.0 / STEP)
    u = np.zeros(n)
    half = round(R * theta / STEP)
    u[:half], u[half : 2 * half] = -1.0 / R, 1.0 / R
    s_curve = float(_cost_grad(u, np.zeros(n), E0, 0.0, STEP)[0])
    assert floor * 0.99 <= b.integral <= s_curve
    assert b.rms == pytest.approx(math.sqrt(b.integral / 30.0))
    assert abs(b.errors[-1]) < 1e-3 and np.max(np.abs(b.curvature)) <= 1.0 / R + 1e-12


def test_a_path_curving_towards_the_offset_helps_and_away_hurts() -> None:
    straight = offset_rms_bound(_straight(), 0.0, E0, 0.0, R, 30.0, step=0.02, max_length=8.0)
    # the car starts 0.3 m to the left: a left curve comes to it, a right curve runs away
    left = offset_rms_bound(_arc(0.2), 0.0, E0, 0.0, R, 30.0, step=0.02, max_length=8.0)
    right = offset_rms_bound(_arc(-0.2), 0.0, E0, 0.0, R, 30.0, step=0.02, max_length=8.0)
    assert left.integral < straight.integral < right.integral
    on_path = offset_rms_bound(_straight(), 0.0, 0.0, 0.0, R, 30.0, step=0.02, max_length=8.0)
    assert on_path.integral < 1e-9


def test_no_controller_beats_the_bound() -> None:
    car = vehicle("car")
    path = Trajectory.of([[x, 0.0, 0.0] for x in np.linspace(0.0, 30.0, 601)])
    offset = (0.0, E0, math.radians(5.0))
    drives = [simulate(path, car, make_controller(c), SimulationConfig(offset=offset))
              for c in ("lqr", "mpc")]
    length = float(np.sum(np.abs(drives[0].speeds) * 0.05))
    b = offset_rms_bound(_straight(), 0.0, E0, math.radians(5.0), car.min_turning_radius,
                         length, step=STEP, max_length=10.0)
    best = min(d.metrics["rms_cross_track"] for d in drives)
    assert b.rms <= best <= 1.25 * b.rms  # a lower bound, and MPC is near it
