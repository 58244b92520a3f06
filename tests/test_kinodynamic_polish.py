"""The curve polish of control-sst: shorter, verified, drivable, re-integrable paths."""

from __future__ import annotations

import numpy as np
import pytest
from kinodynamic_helpers import model_of, position_error

import nhplan

FAST = {"improve_iterations": 10}


@pytest.fixture(scope="module")
def corridor():
    return nhplan.Planner(nhplan.load_world("maps/narrow_corridor.yaml"))


@pytest.mark.parametrize("dynamics", ["kinematic", "second_order"])
def test_polish_shortens_and_keeps_the_path_drivable(corridor, dynamics):
    plain = corridor.plan(planner="control-sst", seed=2, time_limit=40, dynamics=dynamics,
                          planner_options={**FAST, "polish_links": 0})
    r = corridor.plan(planner="control-sst", seed=2, time_limit=40, dynamics=dynamics,
                      planner_options=FAST)
    assert plain.solved and r.solved and r.feasible, r.violations
    assert plain.stats["unpolished_length"] == pytest.approx(plain.length, rel=0.01)
    assert "polish_links" not in plain.stats
    # same tree (same seed, same budget), then the polish: strictly shorter
    assert r.stats["unpolished_length"] == plain.stats["unpolished_length"]
    assert r.length < plain.length
    assert r.stats["polish_free"] > 0
    doc = r.to_dict()
    assert position_error(doc) <= 1e-6
    model = model_of(doc)
    full = np.asarray(doc["dynamic_states"])
    u = np.asarray(doc["controls"])
    assert np.all(u >= model.low - 1e-12) and np.all(u <= model.high + 1e-12)
    if dynamics == "second_order":
        assert np.all(full[:, 3] >= model.v_min - 1e-12)
        assert np.all(full[:, 3] <= model.v_max + 1e-12)
        assert np.all(np.abs(full[:, 4]) <= model.max_steer + 1e-12)
        assert abs(full[-1, 3]) <= doc["goal_speed"]  # parked means stopped


def test_polished_runs_repeat(corridor):
    a = corridor.plan(planner="control-sst", seed=5, time_limit=40, planner_options=FAST)
    b = corridor.plan(planner="control-sst", seed=5, time_limit=40, planner_options=FAST)
    assert a.stats["stopped_by"] == "budget"
    np.testing.assert_array_equal(a.states, b.states)
