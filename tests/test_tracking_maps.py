"""The acceptance matrix: every controller on the planned path of every shipped map.

Setting (the issue's): the path of ``nhplan.plan(world, seed=1)`` planned *for tracking*
(``margin`` :data:`~nhplan.planning.problem.TRACKING_MARGIN`, ``steer_reserve``
:data:`~nhplan.planning.problem.TRACKING_STEER_RESERVE`: the planner plans with 85 % of the
steering, the verifier judges the path against the real car), cusps included; the car starts
0.3 m to the left of the path's first pose and 5 degrees off its heading; the kinematic car
with the vehicle's real steering limit, a 1 rad/s steering-rate limit and a 50 ms actuation
delay (with its predictor).  Checked per map and controller: no body touches an obstacle
(CollisionChecker, margin 0, every integration step), the drive completes, the final pose is
within 0.15 m and 3 degrees of the path's last pose.  Per map, the best of LQR and MPC tracks
within 0.05 m RMS once the start offset is corrected (from the first time the car is within
2 cm of the path on) and when it starts on the path; over the whole drive, the 0.3 m
transient included, it is at or under 0.05 m, or within 10 % of the floor that no controller
can beat from that offset (``nhplan.tracking.bound``) where that floor is itself above
0.05 m (the short maps: see ``benchmarks/tracking.py`` and DEVELOPERS.md).

Worlds whose vehicle is articulated (trailers) are left out: the trackers drive cars.  The
whole matrix is ``slow`` (planning every map for tracking takes minutes under load, as the
plans run to their work budget, not the clock, so they repeat); the default suite drives
every controller over the parallel-parking plan (four cusps, the quickest map to plan).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
import pytest
from tracking_helpers import MAPS, OFFSET, check_arrival, drive_config, plan_for_tracking

import nhplan
from nhplan.planning.planner import vehicle_kind
from nhplan.planning.problem import TRACKING_STEER_RESERVE
from nhplan.tracking import make_controller, motion_curvatures, simulate
from nhplan.tracking.bound import path_offset_bound

CONTROLLERS = ["pid", "pure-pursuit", "stanley", "lqr", "mpc"]
#: The acceptance criterion of the best controller (the final pose's: tracking_helpers).
BEST_RMS = 0.05
#: Where the floor itself is above 0.05 m, how close to it the best controller must come.
FLOOR_SLACK = 1.1


def _car_maps() -> list[str]:
    out = []
    for p in sorted(MAPS.glob("*.yaml")):
        world = nhplan.load_world(p)
        if world.vehicle is not None and vehicle_kind(world.vehicle) != "articulated":
            out.append(p.stem)
    return out


MAP_NAMES = _car_maps()


@functools.cache
def _drive(name: str, controller: str, offset: tuple[float, float, float] = OFFSET
           ) -> dict[str, Any]:
    world, result = plan_for_tracking(name)
    return simulate(result.trajectory, world.vehicle, make_controller(controller),
                    drive_config(offset), world=world).metrics


def _check(metrics: dict[str, Any]) -> None:
    assert metrics["completed"], metrics
    check_arrival(metrics)


def _check_best(name: str) -> None:
    """The best of LQR and MPC: within 0.05 m RMS once settled and from the planned start;
    over the whole drive, at or under 0.05 m or within 10 % of the floor no controller can
    beat (:func:`~nhplan.tracking.bound.path_offset_bound`), and never below that floor."""
    settled = min(_drive(name, c)["rms_cross_track_settled"] for c in ("lqr", "mpc"))
    on_path = min(_drive(name, c, (0.0, 0.0, 0.0))["rms_cross_track"] for c in ("lqr", "mpc"))
    assert settled <= BEST_RMS, (name, settled)
    assert on_path <= BEST_RMS, (name, on_path)
    world, result = plan_for_tracking(name)
    assert world.vehicle is not None
    floor = path_offset_bound(result.trajectory, world.vehicle.min_turning_radius, OFFSET,
                              step=0.01, max_length=15.0).rms
    whole = min(_drive(name, c)["rms_cross_track"] for c in ("lqr", "mpc"))
    assert 0.98 * floor <= whole <= max(BEST_RMS, FLOOR_SLACK * floor), (name, whole, floor)


@pytest.mark.slow
@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("map_name", MAP_NAMES)
def test_tracking_matrix(map_name: str, controller: str) -> None:
    _check(_drive(map_name, controller))


@pytest.mark.slow
@pytest.mark.parametrize("map_name", MAP_NAMES)
def test_best_controller_rms(map_name: str) -> None:
    _check_best(map_name)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_every_controller_drives_the_parking_manoeuvre(controller: str) -> None:
    """The fast subset: the parallel-parking plan (cusps, reverse between them), every
    criterion of the matrix."""
    _check(_drive("parallel_parking", controller))


def test_best_controller_rms_on_the_parking_manoeuvre() -> None:
    _check_best("parallel_parking")


def test_the_plan_keeps_the_steering_reserve() -> None:
    """The path turns no tighter than the reduced steering allows, and the verifier judged it
    against the real car (its curvature bound is the real one)."""
    world, result = plan_for_tracking("parallel_parking")
    car = world.vehicle
    assert car is not None
    planned = math.tan(car.max_steer * (1 - TRACKING_STEER_RESERVE)) / car.wheelbase
    kappa = np.abs(motion_curvatures(result.trajectory.states))
    assert float(np.max(kappa)) <= planned * 1.01
    assert float(np.max(kappa)) < 0.9 / car.min_turning_radius
    assert result.stats["planned_max_steer"] == pytest.approx(car.max_steer * 0.85)
    assert result.vehicle is car and result.verification is not None
    assert result.verification.max_curvature <= planned * 1.01
    assert result.verification.feasible
