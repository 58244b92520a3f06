"""control-sst on shipped maps: verified paths, re-integration, determinism, dynamic limits."""

from __future__ import annotations

import numpy as np
import pytest
from kinodynamic_helpers import model_of, position_error

import nhplan

FAST = {"improve_iterations": 10}


@pytest.fixture(scope="module")
def parking():
    return nhplan.load_world("maps/parallel_parking.yaml")


@pytest.fixture(scope="module")
def kinematic(parking):
    return nhplan.plan(parking, planner="control-sst", seed=3, time_limit=30,
                       planner_options=FAST)


@pytest.fixture(scope="module")
def second_order(parking):
    return nhplan.plan(parking, planner="control-sst", seed=3, time_limit=40,
                       dynamics="second_order", integrator="rk4", planner_options=FAST)


def test_kinematic_path_is_verified_and_reintegrates(kinematic):
    r = kinematic
    assert r.status.value == "exact" and r.feasible, r.violations
    doc = r.to_dict()
    assert doc["dynamics"] == "kinematic" and doc["integrator"] == "rk4"
    assert doc["goal_tolerance"]["position"] == 0.5 and doc["goal_tolerance"]["heading"] == 0.2
    assert len(doc["times"]) == len(doc["states"]) == len(doc["controls"]) + 1
    assert position_error(doc) <= 1e-6
    segs = np.asarray(doc["control_segments"])
    assert np.isclose(segs[:, -1].sum(), doc["times"][-1])


def test_seeded_runs_repeat(parking, kinematic):
    again = nhplan.plan(parking, planner="control-sst", seed=3, time_limit=30,
                        planner_options=FAST)
    assert again.stats["stopped_by"] == "budget"
    np.testing.assert_array_equal(again.states, kinematic.states)


def test_second_order_respects_bounds_and_parks_stopped(second_order):
    r = second_order
    assert r.status.value == "exact" and r.feasible, r.violations
    doc = r.to_dict()
    assert doc["dynamics"] == "second_order"
    assert position_error(doc) <= 1e-6
    model = model_of(doc)
    full = np.asarray(doc["dynamic_states"])
    u = np.asarray(doc["controls"])
    assert np.all(full[:, 3] >= model.v_min - 1e-12) and np.all(full[:, 3] <= model.v_max + 1e-12)
    assert np.all(np.abs(full[:, 4]) <= model.max_steer + 1e-12)
    assert np.all(np.abs(u[:, 0]) <= model.max_accel + 1e-12)
    assert np.all(np.abs(u[:, 1]) <= model.max_steer_rate + 1e-12)
    dt = np.diff(doc["times"])
    assert np.all(np.abs(np.diff(full[:, 3])) <= model.max_accel * dt + 1e-9)  # speed rate
    assert np.all(np.abs(np.diff(full[:, 4])) <= model.max_steer_rate * dt + 1e-9)
    assert abs(full[-1, 3]) <= doc["goal_speed"]
    assert full[0, 3] == 0.0


def test_exact_integrator_reintegrates(parking):
    r = nhplan.plan(parking, planner="control-sst", seed=4, time_limit=30, integrator="exact",
                    planner_options=FAST)
    assert r.solved and r.feasible
    assert position_error(r.to_dict()) <= 1e-6


@pytest.mark.slow
def test_cost_falls_with_time():
    world = nhplan.load_world("maps/open_field.yaml")
    # the tree's own costs (SST's near-optimality): no guide, no final polish
    r = nhplan.plan(world, planner="control-sst", seed=1, time_limit=60,
                    planner_options={"improve_iterations": 600, "guide_bias": 0,
                                     "polish_links": 0})
    assert r.solved and r.feasible
    history = r.stats["cost_history"]
    costs = [c for _, c in history]
    assert len(costs) >= 2 and costs == sorted(costs, reverse=True)
    assert costs[-1] < costs[0]


def test_search_counts_every_propagation_once(parking, monkeypatch):
    """steps_per_s is the search's own propagation work (extensions, curve steering and goal
    shots) over the time spent propagating: each call's valid steps and controls are counted
    exactly once, and the polish afterwards is not."""
    import nhplan.planning.kinodynamic.tree as tree_mod

    seen = {"steps": 0, "controls": 0, "calls": 0}
    real = tree_mod.propagate_while_valid

    def spy(*args, **kwargs):
        out = real(*args, **kwargs)
        seen["steps"] += int(np.maximum(out.last_valid, 0).sum())
        seen["controls"] += len(out.steps)
        seen["calls"] += 1
        return out

    monkeypatch.setattr(tree_mod, "propagate_while_valid", spy)
    r = nhplan.plan(parking, planner="control-sst", seed=3, time_limit=30,
                    dynamics="second_order", planner_options={"improve_iterations": 5})
    s = r.stats
    assert r.solved and s["shots"] > 0 and s["iterations"] < seen["calls"]
    assert s["propagated_steps"] == seen["steps"]
    assert s["propagations"] == seen["controls"]
    assert 0 < s["propagation_time"] < s["search_time"]
    assert s["steps_per_s"] == pytest.approx(s["propagated_steps"] / s["propagation_time"])
    assert s["propagation_cpu_time"] > 0 and s["first_solution_cpu_time"] > 0
