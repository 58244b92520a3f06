"""OMPL's control planners with nhplan's propagator and checker (real OMPL, FCL, shipped map)."""

from __future__ import annotations

import pytest
from kinodynamic_helpers import position_error

import nhplan


def _short_query(planner: str, time_limit: float) -> nhplan.Result:
    world = nhplan.load_world("maps/open_field.yaml")
    return nhplan.plan(world, planner=planner, seed=1, time_limit=time_limit,
                       start=(2.0, 20.0, 0.0), goal=(8.0, 23.0, 0.6), goal_tolerance=(0.8, 0.4),
                       tree_metric="reeds_shepp")


def test_control_rrt_short_query():
    _check(_short_query("control-rrt", 20))


@pytest.mark.slow
@pytest.mark.xfail(reason="measured: OMPL's control EST and KPIECE, one control per extension, "
                   "did not reach the 0.8 m / 0.4 rad region of this 7 m query within 60 s",
                   strict=False)
@pytest.mark.parametrize("planner", ["control-est", "control-kpiece"])
def test_other_control_planners_short_query(planner):
    _check(_short_query(planner, 60))


def _check(r: nhplan.Result) -> None:
    assert r.status.value == "exact" and r.feasible, (r.status, r.violations)
    doc = r.to_dict()
    assert doc["goal_tolerance"]["position"] == 0.8
    assert position_error(doc) <= 1e-6


@pytest.mark.slow
@pytest.mark.xfail(reason="measured: OMPL's control RRT with the second-order car did not stop "
                   "inside the region within 30 s (control-sst does, with its goal shots)",
                   strict=False)
def test_control_rrt_second_order():
    world = nhplan.load_world("maps/open_field.yaml")
    r = nhplan.plan(world, planner="control-rrt", seed=1, time_limit=30, start=(2.0, 20.0, 0.0),
                    goal=(9.0, 22.0, 0.5), goal_tolerance=(1.0, 0.5), dynamics="second_order",
                    planner_options={"goal_speed": 1.0})
    assert r.status.value == "exact" and r.feasible, (r.status, r.violations)
    assert position_error(r.to_dict()) <= 1e-6
