"""The acceptance for cars with trailers: pure pursuit, LQR and MPC on the planned path of every
trailer map.

Setting (the issue's, as for the cars in ``test_tracking_maps.py``): the path of
``nhplan.plan(world, seed=1)`` planned for tracking (``margin``
:data:`~nhplan.planning.problem.TRACKING_MARGIN`, ``steer_reserve``
:data:`~nhplan.planning.problem.TRACKING_STEER_RESERVE` of the tractor's steering), the tractor
starting 0.3 m to the left of the path's first pose and 5 degrees off its heading (the trailers
in line as planned), the vehicle's steering limit, 1 rad/s steering rate and a 50 ms actuation
delay.  Checked per map and controller: no body touches an obstacle (every integration step),
no jackknife, the drive completes, the tractor's final pose is within 0.15 m and 3 degrees,
every trailer's final heading within 3 degrees.

The whole matrix is ``slow``; the default suite drives the three controllers over the lane
(the quickest trailer map to plan, forward only; the reverse cases of the quick suite are in
``test_tracking_articulated.py``).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import pytest
from tracking_helpers import (
    FINAL_HEADING_DEG,
    MAPS,
    check_arrival,
    drive_config,
    plan_for_tracking,
)

import nhplan
from nhplan.tracking import simulate_articulated

TRAILER_MAPS = ["trailer_lane", "trailer_yard", "tug_yard"]
CONTROLLERS = ["pure-pursuit", "lqr", "mpc"]


@functools.cache
def _drive(name: str, controller: str) -> dict[str, Any]:
    world, result = plan_for_tracking(name)
    return simulate_articulated(result.trajectory, world.vehicle, controller, drive_config(),
                                world=world).metrics


def _check(m: dict[str, Any]) -> None:
    assert m["status"] == "completed" and not m["jackknife"], m
    check_arrival(m)
    assert math.degrees(m["final_trailer_heading_error"]) <= FINAL_HEADING_DEG, m


def test_the_trailer_maps_are_the_articulated_ones() -> None:
    from nhplan.vehicles import CarWithTrailers

    for name in TRAILER_MAPS:
        assert isinstance(nhplan.load_world(MAPS / f"{name}.yaml").vehicle, CarWithTrailers)


def test_the_plan_keeps_the_tractors_steering_reserve() -> None:
    world, result = plan_for_tracking("trailer_lane")
    assert world.vehicle is not None
    assert result.stats["planned_max_steer"] == pytest.approx(world.vehicle.max_steer * 0.85)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_every_controller_drives_the_trailer_lane(controller: str) -> None:
    _check(_drive("trailer_lane", controller))


@pytest.mark.slow
@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("name", ["trailer_yard", "tug_yard"])
def test_articulated_tracking_matrix(name: str, controller: str) -> None:
    _check(_drive(name, controller))
