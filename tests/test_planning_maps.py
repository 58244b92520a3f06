"""Plan on every shipped map and on real external maps; verify every path independently."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import nhplan
from nhplan import Car, Pose, Status
from nhplan.collision import CollisionChecker
from nhplan.planning.planner import vehicle_kind
from nhplan.planning.registry import SPECS
from nhplan.vehicles import CarWithTrailers

REPO = Path(__file__).resolve().parents[1]
EXTERNAL = REPO / "data"
TPCAP = EXTERNAL / "scenarios" / "tpcap"
SHIPPED = sorted((REPO / "maps").glob("*.yaml"))


def verified(result: nhplan.Result) -> None:
    """Exact, and the acceptance checks of issue 4, independently of the planner."""
    assert result.status is Status.EXACT, result
    s = result.states
    assert np.hypot(*np.diff(s[:, :2], axis=0).T).max() <= 0.05 + 1e-9
    assert np.allclose(s[0, :3], result.start.as_array(), atol=1e-9)  # trailers follow
    assert np.allclose(s[-1, :3], result.goal.as_array(), atol=1e-9)
    v = nhplan.verify(s, result.directions, result.world, result.vehicle, result.start,
                      result.goal, check_step=result.stats["resolution"] / 4)
    assert v.feasible, v.summary()
    assert v.max_curvature <= 1.01 / result.vehicle.min_turning_radius
    assert result.feasible


def test_shipped_maps_exist() -> None:
    assert len(SHIPPED) >= 4


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_map(path: Path) -> None:
    world = nhplan.load_world(path)
    assert world.vehicle is not None
    kind = vehicle_kind(world.vehicle)
    if kind not in SPECS["rrtconnect"].vehicles:
        # rrtconnect must refuse a car with trailers in one clear error, not plan a car ...
        with pytest.raises(nhplan.InputError, match=f"does not plan for {kind} vehicles"):
            nhplan.plan(world, planner="rrtconnect", time_limit=1.0, seed=1)
        # ... and the default planner (Hybrid A*, its searches shared by the workers) solves it
        assert isinstance(world.vehicle, CarWithTrailers)
        r = nhplan.plan(world, time_limit=30.0, seed=1)  # benchmarks/trailers.py times it
        assert r.planner in ("portfolio", "hybrid-astar")
        assert r.planner == "hybrid-astar" or r.stats["returned_member"].startswith("hybrid-astar[")
        assert bool(np.all(world.vehicle.within_limits(r.states)))
        assert r.goal_region.contains(r.states[-1:])[0]  # every trailer in its tolerance
    else:
        r = nhplan.plan(world, planner="rrtconnect", time_limit=8.0, seed=1, simplify=True)
    verified(r)
    assert r.vehicle == world.vehicle


@pytest.mark.parametrize("case", [1, 2, 6, 9, 12])
def test_tpcap_cases(case: int) -> None:
    world = nhplan.load_world(TPCAP / f"Case{case}.csv")
    r = nhplan.plan(world, nhplan.PRESETS["tpcap"], planner="rrtconnect", time_limit=8.0, seed=2)
    verified(r)
    # the margin makes the planner's 5 cm checks conservative: no contact even at 1 cm
    fine = nhplan.verify(r.states, r.directions, world, r.vehicle, r.start, r.goal,
                         check_step=0.01)
    assert fine.violations["collision"] == 0 and fine.violations["out_of_bounds"] == 0


def free_poses(world: nhplan.World, vehicle: Car, n: int, spacing: float) -> list[Pose]:
    """Deterministic free poses on a lattice, scanning yaws, keeping far-apart ones."""
    checker = CollisionChecker(world, vehicle, margin=0.1)
    b = world.bounds
    xs = np.arange(b.xmin + spacing / 2, b.xmax, spacing)
    ys = np.arange(b.ymin + spacing / 2, b.ymax, spacing)
    gx, gy = np.meshgrid(xs, ys)
    out: list[Pose] = []
    for yaw in (0.0, math.pi / 2, -math.pi / 2, -math.pi):
        q = np.c_[gx.ravel(), gy.ravel(), np.full(gx.size, yaw)]
        ok = checker.is_valid(q)
        out.extend(Pose(*row) for row in q[ok])
    return out[:n] if n else out


def test_ros_occupancy_map_with_the_robot() -> None:
    world = nhplan.load_world(EXTERNAL / "maps" / "ros" / "nav2" / "tb3_sandbox.yaml")
    robot = nhplan.PRESETS["robot"]
    poses = free_poses(world, robot, 0, 0.5)
    assert len(poses) > 20
    # the two free poses farthest apart along x
    start = min(poses, key=lambda p: (p.x, p.y))
    goal = max(poses, key=lambda p: (p.x, -p.y))
    r = nhplan.plan(world, robot, start, goal, planner="rrtconnect", time_limit=10.0, seed=3)
    verified(r)
    assert math.hypot(goal.x - start.x, goal.y - start.y) > 3.0


def test_movingai_street_map_with_a_car_scaled_to_its_cells() -> None:
    scen = EXTERNAL / "maps" / "movingai" / "bench-mr" / "Berlin_0_256.map.scen"
    cell = 2.0  # metres per cell: streets a few cells wide fit a 3 m x 1.4 m car
    car = Car(wheelbase=1.9, length=3.0, width=1.4, rear_overhang=0.5, max_steer=0.6, name="city")
    scenarios = nhplan.load_scenarios(scen, cell_size=cell)
    checker = CollisionChecker(scenarios[0].world, car, margin=0.1)
    chosen = None
    for sc in scenarios:
        if sc.optimal_length is None or not 25.0 <= sc.optimal_length <= 60.0:
            continue
        s, g = sc.world.start, sc.world.goal
        assert s is not None and g is not None
        yaws = [0.0, math.pi / 2, -math.pi, -math.pi / 2]
        sy = [y for y in yaws if checker.is_valid(np.array([s.x, s.y, y]))[0]]
        gy = [y for y in yaws if checker.is_valid(np.array([g.x, g.y, y]))[0]]
        if sy and gy:
            chosen = (sc, Pose(s.x, s.y, sy[0]), Pose(g.x, g.y, gy[0]))
            break
    assert chosen is not None
    sc, start, goal = chosen
    r = nhplan.plan(sc.world, car, start, goal, planner="rrtconnect", time_limit=10.0, seed=4)
    verified(r)
    assert sc.optimal_length is not None
    # octile grid lengths exceed straight lines by at most 8.3 %: a car cannot do much better
    assert r.length >= sc.optimal_length / 1.083 - 1.0


@pytest.mark.parametrize("metric", ["dubins", "se2"])
def test_auto_planner_for_other_metrics(metric: str) -> None:
    world = nhplan.load_world(REPO / "maps" / "open_field.yaml")
    r = nhplan.plan(world, metric=metric, time_limit=5.0, seed=6)
    assert r.status is Status.EXACT
    assert r.planner == {"dubins": "rrtstar", "se2": "aorrtc"}[metric]
    if metric == "dubins":
        verified(r)


def test_default_planner_on_a_parking_map() -> None:
    world = nhplan.load_world(REPO / "maps" / "parallel_parking.yaml")
    r = nhplan.plan(world, time_limit=5.0, seed=5, simplify=True)
    verified(r)
    # what "auto" picks: the portfolio (Hybrid A* alone on one core)
    assert r.planner in ("portfolio", "hybrid-astar") and r.metric == "reeds_shepp"
    assert r.cusps >= 1  # parking into the gap needs reversing
