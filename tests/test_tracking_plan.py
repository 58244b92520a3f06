"""Planning for tracking: the steering reserve and its command-line options.

The matrix itself (every controller on every map) is ``tests/test_tracking_maps.py``.
"""

from __future__ import annotations

import math

import pytest
from nhplan_cli.main import main

import nhplan
from nhplan.errors import InputError
from nhplan.geometry import Rectangle
from nhplan.planning.problem import (
    TRACKING_MARGIN,
    TRACKING_STEER_RESERVE,
    PlannerConfig,
    reserved_vehicle,
)
from nhplan.vehicles import Body, RigidVehicle, vehicle


@pytest.mark.parametrize("bad", [-0.1, 0.6, math.nan, True, "0.1"])
def test_steer_reserve_is_a_fraction(bad: object) -> None:
    with pytest.raises(InputError) as info:
        PlannerConfig(steer_reserve=bad)  # type: ignore[arg-type]
    assert info.value.field == "steer_reserve"


def test_reserved_vehicle_keeps_the_bodies_and_widens_the_turn() -> None:
    car = vehicle("car")
    planned = reserved_vehicle(car, 0.2)
    assert planned.bodies == car.bodies
    assert planned.max_steer == pytest.approx(0.8 * car.max_steer)
    assert planned.min_turning_radius > car.min_turning_radius
    bar = Body("bull_bar", Rectangle(3.65, -0.8, 3.95, 0.8))
    rigid = RigidVehicle(car, (bar,))
    got = reserved_vehicle(rigid, 0.2)
    assert got.bodies == rigid.bodies and got.name == rigid.name
    assert got.min_turning_radius == pytest.approx(planned.min_turning_radius)


def test_every_planner_takes_the_reserve() -> None:
    """The Planner applies it before any backend: an OMPL planner plans with it too, and the
    path it returns is judged against the real car."""
    world = nhplan.load_world("maps/open_field.yaml")
    r = nhplan.plan(world, planner="rrtconnect", seed=1, time_limit=10, steer_reserve=0.3)
    assert r.solved and r.feasible, r
    assert r.vehicle is world.vehicle
    assert r.verification is not None
    assert r.verification.max_curvature <= 1.01 * math.tan(0.7 * 0.6) / 2.7


def test_for_tracking_defaults() -> None:
    c = PlannerConfig.for_tracking(margin=0.3)
    assert (c.margin, c.steer_reserve) == (0.3, TRACKING_STEER_RESERVE)
    assert PlannerConfig.for_tracking().margin == TRACKING_MARGIN


@pytest.mark.parametrize("args", [["--steer-reserve", "0.9"], ["--steer-reserve", "x"],
                                  ["--margin", "-1"]])
def test_cli_refuses_bad_values(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["plan", "maps/open_field.yaml", *args])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert args[0] in err and "Traceback" not in err
