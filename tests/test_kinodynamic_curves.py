"""dubins-rrt and rs-rrt: verified paths that end exactly at the goal, repeatable for a seed."""

from __future__ import annotations

import numpy as np
import pytest

import nhplan


@pytest.mark.parametrize(("planner", "world_name"), [("rs-rrt", "parallel_parking"),
                                                     ("dubins-rrt", "open_field")])
def test_curve_rrt_reaches_the_goal_exactly(planner, world_name):
    world = nhplan.load_world(f"maps/{world_name}.yaml")
    r = nhplan.plan(world, planner=planner, seed=2, time_limit=20, record_tree=True)
    assert r.solved and r.feasible, r.violations
    np.testing.assert_allclose(r.states[-1], world.goal.as_array(), atol=1e-9)
    if planner == "dubins-rrt":
        assert r.cusps == 0
    again = nhplan.plan(world, planner=planner, seed=2, time_limit=20)
    np.testing.assert_array_equal(again.states, r.states)
