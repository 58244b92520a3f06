"""The planning core's contract: every planner honours or refuses every setting, every status a
planner can reach, one meaning of planning_time, the reusable Planner, seeds through every front
door, a rigid two-body vehicle end to end, and faults in the planning child."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import shapely
from PIL import Image

import nhplan
from nhplan import Body, Bounds, Planner, PlannerConfig, Pose, RigidVehicle, Status, World
from nhplan.errors import InputError
from nhplan.geometry import Rectangle
from nhplan.planning.backend import TIME_STATS, Outcome
from nhplan.planning.isolation import run_isolated
from nhplan.planning.problem import UNIVERSAL_SETTINGS
from nhplan.planning.registry import SPECS
from nhplan.trajectory import Trajectory

REPO = Path(__file__).resolve().parents[1]
MAPS = REPO / "maps"
WALLED = World(
    Bounds(0, 0, 30, 20),
    (
        shapely.Polygon([(18, 4), (29, 4), (29, 16), (18, 16), (18, 15), (28, 15), (28, 5),
                         (18, 5)]),
        shapely.box(18, 5, 19, 15),
    ),
    start=Pose(3, 10, 0),
    goal=Pose(22, 10, 0),
    vehicle=nhplan.vehicle("car"),
    name="walled",
)

#: A value other than the default for every optional setting.
SAMPLE_SETTINGS: dict[str, Any] = {
    "resolution": 0.04,
    "margin": 0.1,
    "simplify": False,
    "max_checks": 100,
    "improve_checks": 100,
    "motion_validation": "per_state",
}


def open_field() -> World:
    return nhplan.load_world(MAPS / "open_field.yaml")


@pytest.mark.parametrize("name", sorted(SPECS))
def test_every_planner_honours_or_refuses_every_setting(name: str) -> None:
    spec = SPECS[name]
    planner = Planner(open_field())
    for setting, value in SAMPLE_SETTINGS.items():
        if setting in spec.settings or setting in UNIVERSAL_SETTINGS:
            _, cfg = planner.resolved(planner=name, **{setting: value})
            assert getattr(cfg, setting) == value
        else:
            with pytest.raises(InputError) as err:
                planner.resolved(planner=name, **{setting: value})
            assert err.value.field == setting and name in err.value.message
    with pytest.raises(InputError, match="bogus"):
        if spec.options is not None:
            planner.resolved(planner=name, planner_options={"bogus": 1})
        else:  # OMPL planners check options against the planner object itself
            planner.plan(planner=name, planner_options={"bogus": 1}, time_limit=0.5)
    with pytest.raises(InputError, match="unknown setting 'warp'"):
        planner.resolved(warp=9)


def test_the_issue_examples_are_refused_not_dropped() -> None:
    world = nhplan.load_world(MAPS / "parallel_parking.yaml")
    for bad in ({"max_checks": 10}, {"improve_checks": 5}, {"motion_validation": "batch"},
                {"planner_options": {"bogus": 1}}):
        with pytest.raises(InputError):
            nhplan.plan(world, planner="hybrid-astar", **bad)
    with pytest.raises(InputError, match="field 'metric'"):
        nhplan.plan(world, planner="hybrid-astar", metric="dubins")
    with pytest.raises(InputError, match="symmetric"):
        nhplan.plan(world, planner="aorrtc", metric="dubins")


@pytest.mark.parametrize("name", ["hybrid-astar", "rrtconnect"])
def test_margin_and_resolution_are_honoured(name: str) -> None:
    world = open_field()
    r = nhplan.plan(world, planner=name, seed=3, time_limit=10.0, margin=0.4, resolution=0.04)
    assert r.solved and r.feasible, r
    checker = nhplan.CollisionChecker(world, world.vehicle)
    assert float(np.min(checker.clearance(r.states))) >= 0.4 - 1e-3
    assert r.stats["resolution" if name == "rrtconnect" else "fine_resolution"] == 0.04
    unsafe = nhplan.plan(world, planner=name, seed=3, time_limit=10.0)
    assert float(np.min(checker.clearance(unsafe.states))) < 0.4  # the margin changed the path


def test_hybrid_astar_without_simplify_returns_its_raw_search_path() -> None:
    r = nhplan.plan(nhplan.load_world(MAPS / "parallel_parking.yaml"), planner="hybrid-astar",
                    simplify=False, time_limit=10.0)
    assert r.solved and r.feasible
    assert r.length == pytest.approx(r.stats["first_solution_length"])
    assert all(step[2].startswith("search") for step in r.stats["improvements"])


def test_statuses_hybrid_astar_no_solution_for_a_walled_goal() -> None:
    t0 = time.perf_counter()
    r = nhplan.plan(WALLED, planner="hybrid-astar", time_limit=20.0, seed=1)
    assert r.status is Status.NO_SOLUTION and r.stats["stopped_by"] == "planner"
    assert r.planning_time < 5.0 and time.perf_counter() - t0 < 15.0
    assert len(r.states) == 0 and r.verification is None and not r.solved


@pytest.mark.parametrize(("name", "expected"), [
    ("rrtconnect", Status.APPROXIMATE), ("bitstar", Status.TIMEOUT),
])
def test_statuses_ompl_when_the_goal_is_walled_in(name: str, expected: Status) -> None:
    r = nhplan.plan(WALLED, planner=name, time_limit=0.5, seed=1)
    assert r.status is expected and r.stats["stopped_by"] == "time"
    if expected is Status.APPROXIMATE:
        assert len(r.states) > 1 and not r.feasible and r.violations["goal"] == 1


def test_statuses_ompl_no_solution_when_its_work_budget_is_spent() -> None:
    r = nhplan.plan(WALLED, planner="rrt", time_limit=10.0, seed=1, max_checks=50)
    assert r.status in (Status.NO_SOLUTION, Status.APPROXIMATE)
    assert r.stats["stopped_by"] == "budget" and r.planning_time < 5.0


@pytest.mark.parametrize("name", ["hybrid-astar", "rrtconnect"])
def test_statuses_invalid_start_and_goal(name: str) -> None:
    world = open_field()
    rock = (12.0, 20.0, 0.0)  # the centre of a circular rock
    r = nhplan.plan(world, planner=name, start=rock, time_limit=1.0)
    assert r.status is Status.INVALID_START and r.planning_time == 0.0
    assert "start" in r.stats["error"]
    r = nhplan.plan(world, planner=name, goal=rock, time_limit=1.0)
    assert r.status is Status.INVALID_GOAL
    car = world.vehicle
    assert car is not None
    nose = car.length - car.rear_overhang
    near = (12.0 - 2.0 - 0.3 - nose, 20.0, 0.0)  # nose 0.3 m from the rock: free, not by 0.5 m
    assert nhplan.plan(world, planner=name, start=near, margin=0.5,
                       time_limit=1.0).status is Status.INVALID_START


@pytest.mark.parametrize("name", ["hybrid-astar", "rrtconnect", "rrtstar"])
def test_planning_time_means_one_thing(name: str) -> None:
    r = nhplan.plan(open_field(), planner=name, seed=2, time_limit=10.0)
    assert r.solved
    s = r.stats
    assert all(key in s for key in TIME_STATS)
    parts = s["setup_time"] + s["search_time"] + s["polish_time"]
    assert parts == pytest.approx(r.planning_time, rel=0.1, abs=0.02)
    assert 0.0 < s["first_solution_time"] <= r.planning_time <= 10.0 + 0.2
    assert s["wall_time"] >= r.planning_time + s["verify_time"]
    assert s["stopped_by"] in ("planner", "budget", "time")


def test_a_crashed_or_hung_child_is_a_status_and_the_caller_goes_on() -> None:
    for sig in (signal.SIGSEGV, signal.SIGKILL):
        def die(sig: int = sig) -> Outcome:
            os.kill(os.getpid(), sig)
            raise AssertionError("unreachable")

        out = run_isolated(die, time.perf_counter() + 5.0)
        assert out.status == "error" and sig.name in out.stats["error"]

    def hang() -> Outcome:
        time.sleep(30)
        raise AssertionError("unreachable")

    t0 = time.perf_counter()
    out = run_isolated(hang, time.perf_counter() + 0.2, grace=0.5)
    assert out.status == "timeout" and "killed" in out.stats["error"]
    assert time.perf_counter() - t0 < 5.0
    ok = run_isolated(lambda: Outcome("exact", Trajectory.empty(), 0.1), time.perf_counter() + 5)
    assert ok.status == "exact" and ok.stats["isolated"]
    assert nhplan.plan(open_field(), planner="rrtconnect", seed=1, time_limit=5.0).solved


def test_the_planner_object_is_reused_and_owned_by_its_caller() -> None:
    planner = Planner(open_field(), planner="rrtconnect", seed=1, time_limit=5.0)
    first = planner.plan()
    checkers = dict(planner._checkers)
    again = planner.plan(goal=(40.0, 5.0, 0.0), seed=4)
    assert first.solved and again.solved and again.seed == 4
    assert planner._checkers == checkers  # nothing rebuilt for the second query
    assert planner.checker(0.0) is planner.checker(0.0)
    errors: list[BaseException] = []

    def other_thread() -> None:
        try:
            planner.plan()
        except BaseException as err:
            errors.append(err)

    t = threading.Thread(target=other_thread)
    t.start()
    t.join()
    assert len(errors) == 1 and isinstance(errors[0], InputError)
    assert "one per thread" in str(errors[0])


@pytest.mark.parametrize("name", ["rrtconnect", "hybrid-astar"])
def test_same_seed_same_states_through_plan_planner_and_cli(name: str, tmp_path: Path) -> None:
    world_path = MAPS / "open_field.yaml"
    world = nhplan.load_world(world_path)
    a = nhplan.plan(world, planner=name, seed=0, time_limit=30.0)
    b = Planner(world, planner=name, time_limit=30.0).plan(seed=0)
    out = tmp_path / "cli.json"
    proc = subprocess.run(
        [sys.executable, "-m", "nhplan_cli", "plan", str(world_path), "--planner", name,
         "--seed", "0", "--time", "30", "--out", str(out)],
        capture_output=True, text=True, timeout=120, cwd=REPO,
    )
    assert proc.returncode == 0, proc.stderr
    c = json.loads(out.read_text())
    assert a.solved and a.stats["stopped_by"] != "time"
    assert np.array_equal(a.states, b.states)
    assert np.array_equal(a.states, np.array(c["states"]))
    assert c["seed"] == 0 and c["planner"] == name


def test_auto_says_which_planner_ran() -> None:
    world = nhplan.load_world(MAPS / "parallel_parking.yaml")
    r = nhplan.plan(world, seed=1, time_limit=5.0)
    ran = Planner(world).resolved()[0].name  # the portfolio, or Hybrid A* on one core
    assert r.planner == ran and r.requested == "auto"
    d = r.to_dict()
    assert d["planner"] == ran and d["requested_planner"] == "auto"
    assert d["nhplan_version"] == nhplan.__version__
    assert d["stats"]["first_solution_time"] > 0 and d["stats"]["stopped_by"]
    assert d["goal_tolerance"] == {"pose": list(r.goal.as_array()), "position": 0.0,
                                   "heading": 0.0}


def bull_bar_car() -> RigidVehicle:
    car = nhplan.vehicle("car")
    front = car.length - car.rear_overhang
    return RigidVehicle(car, (Body("bull_bar", Rectangle(front, -0.7, front + 0.4, 0.7)),))


@pytest.mark.parametrize("name", ["hybrid-astar", "rrtconnect"])
def test_a_rigid_two_body_vehicle_end_to_end(name: str, tmp_path: Path) -> None:
    world = open_field()
    veh = bull_bar_car()
    r = nhplan.plan(world, veh, planner=name, seed=1, time_limit=10.0)
    assert r.solved and r.feasible, r
    assert r.vehicle is veh and r.body_poses().shape == (len(r.states), 2, 3)
    # the verifier checks the bar too: its footprints along the path are free
    bars = nhplan.verify(r.states, r.directions, world, veh, r.start, r.goal)
    assert bars.feasible
    d = json.loads(json.dumps(r.to_dict()))
    assert [b["name"] for b in d["vehicle"]["bodies"]] == ["car", "bull_bar"]
    assert d["vehicle"]["name"] == "car+bull_bar" and len(d["body_poses"][0]) == 2
    from nhplan.render import draw_result, save_figure

    png = tmp_path / "bar.png"
    save_figure(draw_result(r), png)
    with Image.open(png) as img:
        colours = np.unique(np.asarray(img.convert("RGB")).reshape(-1, 3), axis=0)
        assert img.size[0] > 300 and len(colours) > 10


def test_the_second_body_counts_for_collision() -> None:
    car = nhplan.vehicle("car")
    front = car.length - car.rear_overhang
    world = World(Bounds(0, 0, 30, 20), (shapely.box(2 + front + 0.2, 8, 2 + front + 2, 12),),
                  start=Pose(2, 10, 0), goal=Pose(25, 3, 0), vehicle=car)
    assert nhplan.plan(world, car, planner="rrtconnect", time_limit=1.0,
                       seed=1).status is not Status.INVALID_START
    r = nhplan.plan(world, bull_bar_car(), planner="rrtconnect", time_limit=1.0)
    assert r.status is Status.INVALID_START


def test_goal_tolerance_reaches_the_result_and_the_verifier() -> None:
    world = open_field()
    r = nhplan.plan(world, planner="rrtconnect", seed=1, time_limit=5.0,
                    goal_tolerance=(0.5, 0.1))
    assert r.solved and r.goal_region is not None and r.goal_region.position_tolerance == 0.5
    assert r.to_dict()["goal_tolerance"]["heading"] == 0.1
    moved = r.states.copy()
    moved[-1, 0] += 0.3  # within the tolerance: still reaches the goal region
    v = nhplan.verify(moved, None, world, world.vehicle, r.start, r.goal, goal_tolerance=(0.5, 0.1))
    assert v.violations["goal"] == 0
    v = nhplan.verify(moved, None, world, world.vehicle, r.start, r.goal)
    assert v.violations["goal"] == 1


def test_planner_config_refuses_bad_values() -> None:
    for bad in ({"time_limit": 0}, {"time_limit": float("inf")}, {"time_limit": 1e7},
                {"seed": -1}, {"seed": 1.5}, {"resolution": -1}, {"margin": -0.1},
                {"max_checks": -3}, {"motion_validation": "sometimes"},
                {"planner_options": [1, 2]}):
        with pytest.raises(InputError) as err:
            PlannerConfig(**bad)
        assert err.value.field == next(iter(bad))
    assert PlannerConfig(seed=0).seed == 0
