"""plan(): statuses, inputs, determinism, frames, output hygiene; every path verified."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

import nhplan
from nhplan import Bounds, Pose, Status, World
from nhplan.errors import InputError
from nhplan.planning import METRICS, PLANNERS

REPO = Path(__file__).resolve().parents[1]
EXTERNAL = REPO / "data"
TPCAP = EXTERNAL / "scenarios" / "tpcap"
CAR = nhplan.PRESETS["car"]


def check_path(result: nhplan.Result) -> None:
    """The issue's acceptance checks, made here and by the independent verifier."""
    assert result.status is Status.EXACT, result
    s = result.states
    assert s.shape[1] == 3 and len(s) >= 2
    assert len(result.directions) == len(s)
    assert set(np.unique(result.directions)) <= {-1, 1}
    gaps = np.hypot(*np.diff(s[:, :2], axis=0).T)
    assert gaps.max() <= 0.05 + 1e-9
    assert np.allclose(s[0], result.start.as_array(), atol=1e-9)
    assert np.allclose(s[-1], result.goal.as_array(), atol=1e-9)
    assert np.all(s[:, 2] >= -np.pi) and np.all(s[:, 2] < np.pi)
    # independent: 4x finer than the planner's 0.05 m, curvature <= 1/r_min (+1 %), no contact
    v = nhplan.verify(s, result.directions, result.world, result.vehicle, result.start,
                      result.goal, check_step=result.stats["resolution"] / 4)
    assert v.feasible, v.summary()
    assert result.feasible
    assert v.max_curvature <= 1.01 / result.vehicle.min_turning_radius
    assert result.length == pytest.approx(float(np.sum(gaps)), rel=0.01)
    cusps = int(np.count_nonzero(np.diff(result.directions[:-1]) != 0))
    assert result.cusps == cusps


def open_world() -> World:
    return World(
        Bounds(0.0, 0.0, 40.0, 20.0),
        (shapely.box(15.0, 0.0, 18.0, 12.0),),
        start=Pose(4.0, 4.0, 0.0),
        goal=Pose(30.0, 4.0, 0.0),
        vehicle=CAR,
        name="wall",
    )


@pytest.mark.parametrize("metric", ["reeds_shepp", "dubins"])
def test_plans_around_a_wall(metric: str) -> None:
    r = nhplan.plan(open_world(), planner="rrtconnect", metric=metric, time_limit=3.0, seed=1)
    check_path(r)
    assert r.planner == "rrtconnect" and r.metric == metric and r.seed == 1
    assert r.stats["motion_checks"] > 0 and r.stats["checked_states"] > 0
    if metric == "dubins":
        assert np.all(r.directions == 1) and r.cusps == 0


def test_every_planner_name_plans() -> None:
    w = open_world()
    for name in PLANNERS:
        spec, _ = nhplan.planning.registry.resolve(name, None)
        budget = {"max_checks": 4000} if "max_checks" in spec.settings else {}
        r = nhplan.plan(w, planner=name, time_limit=1.5, seed=2, **budget)
        assert r.status in (Status.EXACT, Status.APPROXIMATE, Status.TIMEOUT,
                            Status.NO_SOLUTION), name
        if r.status is Status.EXACT and spec.kind == "kinodynamic":
            # integrated controls end inside the goal region, not at the goal pose
            assert r.feasible, (name, r.violations)
            assert r.goal_region is not None and r.goal_region.contains(r.states[-1:])[0]
        elif r.status is Status.EXACT:
            check_path(r)
        if name != "aorrtc":  # OMPL's AORRTC exports no planner data
            assert r.stats["tree_vertices"] > 0, name


def test_same_seed_same_states_in_one_process() -> None:
    w = open_world()
    for planner in ("rrtconnect", "rrtstar", "bitstar", "aorrtc"):
        runs = [
            nhplan.plan(w, planner=planner, time_limit=60.0, seed=7,  # stops by its budget
                        **({} if planner == "rrtconnect" else {"improve_checks": 300}))
            for _ in range(2)
        ]
        assert runs[0].status is Status.EXACT, planner
        assert runs[0].stats["stopped_by"] in ("budget", "planner"), planner
        assert np.array_equal(runs[0].states, runs[1].states), planner
        assert np.array_equal(runs[0].directions, runs[1].directions)
    other = nhplan.plan(w, planner="rrtconnect", time_limit=5.0, seed=8)
    check_path(other)


def test_seeded_anytime_run_stops_by_its_work_budget() -> None:
    r = nhplan.plan(open_world(), planner="rrtstar", time_limit=60.0, seed=3)
    check_path(r)
    assert r.stats["stopped_by"] == "budget"
    from nhplan.planning.ompl.geometric import SEEDED_IMPROVE_CHECKS

    extra = r.stats["motion_checks"] - r.stats["first_solution_motions"]
    assert SEEDED_IMPROVE_CHECKS <= extra <= SEEDED_IMPROVE_CHECKS + 500  # checked per iteration


def test_far_from_origin_plans_like_near_it() -> None:
    w = open_world()
    far = w.translated(1.0e6, 4.0e6)
    a = nhplan.plan(w, planner="rrtconnect", time_limit=5.0, seed=11)
    b = nhplan.plan(far, planner="rrtconnect", time_limit=5.0, seed=11)
    check_path(b)
    assert len(a.states) == len(b.states)
    shifted = b.states - np.array([1.0e6, 4.0e6, 0.0])
    assert np.allclose(a.states, shifted, atol=1e-6)


def test_invalid_start_and_goal_are_statuses() -> None:
    w = open_world()
    r = nhplan.plan(w, start=(16.0, 5.0, 0.0), planner="rrtconnect", time_limit=1.0)
    assert r.status is Status.INVALID_START and len(r.states) == 0 and not r.feasible
    r = nhplan.plan(w, goal=(16.5, 2.0, 1.0), planner="rrtconnect", time_limit=1.0)
    assert r.status is Status.INVALID_GOAL and not r.solved
    # partly outside the bounds
    r = nhplan.plan(w, goal=(39.0, 10.0, 0.0), planner="rrtconnect", time_limit=1.0)
    assert r.status is Status.INVALID_GOAL
    d = r.to_dict("x.yaml")
    assert d["status"] == "invalid_goal" and d["states"] == [] and d["feasible"] is False


def test_unreachable_goal_times_out_or_is_approximate() -> None:
    w = World(
        Bounds(0, 0, 30, 20),
        (shapely.box(14, 0, 16, 20),),  # a wall across the whole world
        start=Pose(4, 10, 0),
        goal=Pose(25, 10, 0),
        vehicle=CAR,
    )
    r = nhplan.plan(w, planner="rrtconnect", time_limit=0.5, seed=1)
    assert r.status in (Status.APPROXIMATE, Status.TIMEOUT)
    assert not r.solved
    assert r.stats["stopped_by"] == "time"


def test_prm_se2_ignores_the_car_and_is_caught() -> None:
    w = World(Bounds(0, 0, 30, 20), (), start=Pose(5, 10, 0), goal=Pose(12, 10, 3.0), vehicle=CAR)
    r = nhplan.plan(w, planner="prm", metric="se2", time_limit=1.0, seed=5)
    assert r.status is Status.EXACT
    assert not r.feasible
    v = r.verification
    assert v is not None
    assert v.violations["curvature"] > 0 and v.violations["sideways"] > 0
    assert len(v.violation_indices["curvature"]) == v.violations["curvature"]
    assert v.violations["collision"] == 0 and v.violations["gap"] == 0
    d = r.to_dict()
    assert d["feasible"] is False and d["violations"]["curvature"] == v.violations["curvature"]


def test_bad_inputs_raise() -> None:
    w = open_world()
    with pytest.raises(InputError, match="field 'planner': unknown name 'astar9000'"):
        nhplan.plan(w, planner="astar9000")
    with pytest.raises(InputError, match="did you mean 'rrtstar'"):
        nhplan.plan(w, planner="rrtstr")
    with pytest.raises(InputError, match="field 'metric': unknown name"):
        nhplan.plan(w, metric="manhattan")
    with pytest.raises(TypeError):
        nhplan.plan(w, planer="rrt")  # type: ignore[call-arg]
    with pytest.raises(InputError):
        nhplan.plan(w, time_limit=-1)
    with pytest.raises(InputError):
        nhplan.plan(w, start=(1, 2))
    with pytest.raises(InputError):
        nhplan.plan(World(Bounds(0, 0, 10, 10)), CAR)  # no start/goal
    with pytest.raises(InputError):
        nhplan.plan(World(Bounds(0, 0, 10, 10), start=Pose(1, 1), goal=Pose(5, 5)))  # no car
    with pytest.raises(InputError, match="symmetric"):
        nhplan.plan(w, planner="aorrtc", metric="dubins")
    with pytest.raises(InputError, match="option"):
        nhplan.plan(w, planner="rrt", planner_options={"warp_drive": 1})
    assert set(METRICS) == {"dubins", "reeds_shepp", "se2"}
    assert all(isinstance(t, str) and t for t in PLANNERS.values())


def test_tree_and_json() -> None:
    r = nhplan.plan(open_world(), planner="rrt", time_limit=3.0, seed=4, record_tree=True)
    check_path(r)
    assert r.tree is not None and r.tree.ndim == 3 and r.tree.shape[1:] == (2, 2)
    assert len(r.tree) == r.stats["tree_edges"]
    d = r.to_dict("maps/wall.yaml")
    keys = {"status", "planner", "metric", "seed", "planning_time", "length", "cusps", "feasible",
            "violations", "map", "vehicle", "state_names", "states", "directions", "body_poses"}
    assert keys <= set(d)
    assert d["map"] == "maps/wall.yaml" and d["state_names"] == ["x", "y", "yaw"]
    assert json.loads(json.dumps(d)) == d  # plain JSON types only
    assert len(d["body_poses"]) == len(d["states"]) and len(d["body_poses"][0]) == 1
    assert d["vehicle"]["bodies"][0]["rectangle"] == list(CAR.footprint.as_list())


def test_plain_call_prints_nothing() -> None:
    code = (
        "import nhplan, shapely\n"
        "from nhplan import World, Bounds, Pose\n"
        "w = World(Bounds(0, 0, 40, 20), (shapely.box(15, 0, 18, 12),), Pose(4, 4, 0),"
        " Pose(30, 4, 0), nhplan.PRESETS['car'])\n"
        "r = nhplan.plan(w, planner='rrtstar', time_limit=1.0, simplify=True, seed=0)\n"
        "assert r.stats['seed_applied'] and r.stats['isolated']\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=REPO)
    assert out.returncode == 0, out.stderr
    assert out.stdout == "" and out.stderr == ""


def test_import_does_not_load_ompl() -> None:
    code = "import sys, nhplan; print('ompl' in sys.modules, 'fcl' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "False False"


def test_simplify_keeps_a_valid_path() -> None:
    w = nhplan.load_world(TPCAP / "Case1.csv")
    r = nhplan.plan(w, planner="rrtconnect", time_limit=5.0, seed=1, simplify=True)
    check_path(r)
    raw = nhplan.plan(w, planner="rrtconnect", time_limit=5.0, seed=1, simplify=False)
    check_path(raw)
    assert r.length <= raw.stats["first_solution_length"] + 1e-6
