"""Kinodynamic settings: bad values raise one InputError naming the field (or CLI option)."""

from __future__ import annotations

import subprocess
import sys

import pytest

import nhplan
from nhplan.errors import InputError
from nhplan.planning.problem import PlannerConfig

BAD = [
    ({"dynamics": "third_order"}, "dynamics"),
    ({"integrator": "rk5"}, "integrator"),
    ({"integrator": "exact", "dynamics": "second_order"}, "integrator"),
    ({"propagation_step": 0.0}, "propagation_step"),
    ({"propagation_step": -0.1}, "propagation_step"),
    ({"control_duration": (5, 2)}, "control_duration"),
    ({"control_duration": (0, 0)}, "control_duration"),
    ({"control_duration": (1.5, 2)}, "control_duration"),
    ({"control_samples": 0}, "control_samples"),
    ({"tree_metric": "manhattan"}, "tree_metric"),
]


@pytest.mark.parametrize(("settings", "field"), BAD)
def test_bad_setting_names_the_field(settings, field):
    with pytest.raises(InputError) as err:
        PlannerConfig(planner="control-sst", **settings)
    assert err.value.field == field


def test_goal_tolerance_must_be_positive_for_kinodynamic_planners():
    world = nhplan.load_world("maps/parallel_parking.yaml")
    with pytest.raises(InputError) as err:
        nhplan.plan(world, planner="control-sst", goal_tolerance=(0.0, 0.1), time_limit=1)
    assert err.value.field == "goal_tolerance"


def test_inverted_speed_bounds_name_the_option():
    world = nhplan.load_world("maps/parallel_parking.yaml")
    with pytest.raises(InputError) as err:
        nhplan.plan(world, planner="control-sst", planner_options={"v_max": -1.0},
                    time_limit=1)
    assert err.value.field == "planner_options.v_max"


def test_ompl_control_planners_refuse_control_samples():
    world = nhplan.load_world("maps/parallel_parking.yaml")
    with pytest.raises(InputError) as err:
        nhplan.plan(world, planner="control-rrt", control_samples=4, time_limit=1)
    assert err.value.field == "control_samples"


def test_geometric_planners_refuse_dynamics():
    world = nhplan.load_world("maps/parallel_parking.yaml")
    with pytest.raises(InputError) as err:
        nhplan.plan(world, planner="rs-rrt", dynamics="kinematic", time_limit=1)
    assert err.value.field == "dynamics"


def test_cli_bad_duration_exits_2_naming_the_option(repo_dir):
    out = subprocess.run(
        [sys.executable, "-m", "nhplan_cli", "plan", "maps/parallel_parking.yaml", "--planner",
         "control-sst", "--control-duration", "5,2"],
        cwd=repo_dir, capture_output=True, text=True, timeout=60,
    )
    assert out.returncode == 2
    assert "--control-duration" in out.stderr
    assert "Traceback" not in out.stderr


def test_planners_listing_has_the_kinodynamic_planners():
    from nhplan.planning.registry import SPECS

    for name in ("control-rrt", "control-est", "control-kpiece", "control-sst", "dubins-rrt",
                 "rs-rrt"):
        assert name in SPECS
