"""Hybrid A* for cars with trailers: kernels, margins, heuristic terms, goals and planned paths.

Every planned path is checked here independently of the planner: the trailer headings against
the no-slip condition (each axle moves along its own heading), the hitch points coinciding, every
hitch angle within its limit, and nhplan.verify (every body against the obstacles at 1 cm).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import nhplan
from nhplan.errors import InputError
from nhplan.geometry import wrap_angle
from nhplan.planning.hybrid._articulated_kernel import arc_rows, curve_ends
from nhplan.planning.hybrid.articulated import TrailerGoal, chain_geometry, curve_states
from nhplan.planning.hybrid.articulated_solver import trailer_radii
from nhplan.planning.problem import GoalRegion, Problem, goal_state, start_state
from nhplan.vehicles import CarWithTrailers

REPO = Path(__file__).resolve().parents[1]
DOCK = REPO / "data" / "scenarios" / "trailer" / "dock_reverse_demo.yaml"
YARD = REPO / "maps" / "trailer_yard.yaml"
PRESETS = ("car-trailer", "truck-trailer", "tug-2")


def random_states(veh: CarWithTrailers, n: int, rng: np.random.Generator) -> np.ndarray:
    pose = np.column_stack([rng.uniform(-5, 5, n), rng.uniform(-5, 5, n),
                            rng.uniform(-math.pi, math.pi, n)])
    s = veh.in_line(pose)
    for i in range(veh.n_trailers):
        s[:, 3 + i] = wrap_angle(s[:, 2 + i] - rng.uniform(-0.8, 0.8, n))
    return s


@pytest.mark.parametrize("name", PRESETS)
def test_kernel_matches_integrate_arc(name: str) -> None:
    veh = nhplan.vehicle(name)
    rng = np.random.default_rng(3)
    s0 = random_states(veh, 12, rng)
    offs, links = chain_geometry(veh)
    for sign in (1.0, -1.0):
        for kappa in (0.0, 1.0 / veh.min_turning_radius, -0.5 / veh.min_turning_radius):
            ref = veh.integrate_arc(s0, sign, kappa, 3.7, 0.3)
            fast = arc_rows(s0, np.full(12, sign), np.full(12, kappa), np.full(12, 3.7),
                            ref.shape[0] - 1, offs, links)
            assert fast.shape == ref.shape
            err = np.abs(wrap_angle(fast - ref))
            assert err.max() < 1e-12


def test_curve_ends_match_dense_states() -> None:
    veh = nhplan.vehicle("truck-trailer")
    s0 = veh.in_line(np.array([[0.0, 0.0, 0.3]]))[0]
    s0[3] = 0.1
    curve = nhplan.reeds_shepp_path((0.0, 0.0, 0.3), (-12.0, 6.0, -1.2), veh.min_turning_radius)
    dense = curve_states(veh, s0, curve, 0.05)
    offs, links = chain_geometry(veh)
    segs = [(k, s) for k, s in zip(curve.kinds, curve.segments, strict=True)]
    kap = np.array([[{"L": 1, "S": 0, "R": -1}[k] / curve.radius for k, _ in segs]])
    lng = np.array([[s for _, s in segs]])
    end = curve_ends(s0[None], kap, lng, offs, links)[0]
    assert np.allclose(dense[-1, :3], [-12.0, 6.0, -1.2], atol=1e-9)
    assert abs(wrap_angle(end[3] - dense[-1, 3])) < 1e-9


def test_trailer_radius_bounds_axle_curvature() -> None:
    veh = nhplan.vehicle("truck-trailer")
    (radius,) = trailer_radii(veh)
    # the hitch angle at its limit, backing at full lock: the axle turns at tan(limit) / d
    assert radius == pytest.approx(8.0 / math.tan(veh.trailers[0].max_hitch_angle))


def test_start_and_goal_states_with_trailer_headings() -> None:
    world = nhplan.World(nhplan.Bounds(0, 0, 60, 30))
    p = Problem.create(world, "car-trailer", (10, 15, 0.2, 0.1), (40, 15, 0.0))
    assert np.allclose(start_state(p), [10.0, 15.0, 0.2, 0.1], atol=1e-12)
    assert goal_state(p).tolist() == [40.0, 15.0, 0.0, 0.0]
    q = Problem.create(world, "car-trailer", (10, 15, 0), (40, 15, 0, 0.25))
    assert q.goal.trailer_headings == (0.25,)
    assert q.translated(1.0, 0.0).start_trailers == ()
    with pytest.raises(InputError, match="2 trailer headings, the vehicle has 1"):
        Problem.create(world, "car-trailer", (10, 15, 0, 0.1, 0.2), (40, 15, 0))
    g = GoalRegion(nhplan.Pose(0, 0, 0), trailer_headings=(0.5,), trailer_tolerance=0.1)
    assert g.contains([[0, 0, 0, 0.55], [0, 0, 0, 0.3]]).tolist() == [True, False]
    assert g.to_dict()["trailer_headings"] == [0.5]


def test_trailer_goal_targets_stay_in_the_region() -> None:
    g = TrailerGoal(np.array([5.0, 5.0, 1.0, 1.0]), 0.5, 0.1, np.array([0.1]))
    for t in g.targets():
        assert g.contains(np.concatenate([t, [1.0]])[None])[0]


def check_articulated_path(r: nhplan.Result) -> None:
    """What the issue asks of every planned articulated path, checked here from the states."""
    assert r.status is nhplan.Status.EXACT, r.stats
    veh = r.vehicle
    assert isinstance(veh, CarWithTrailers)
    s = r.states
    assert s.shape[1] == 3 + veh.n_trailers
    assert bool(np.all(veh.within_limits(s)))
    hp = veh.hitch_points(s)
    assert float(np.abs(hp[:, :, 0] - hp[:, :, 1]).max()) <= 1e-6
    # no slip: every axle moves along its own heading (between samples 5 cm apart)
    poses = veh.body_poses(s)
    for b in range(1, veh.n_trailers + 1):
        d = np.diff(poses[:, b, :2], axis=0)
        mid = poses[:-1, b, 2] + 0.5 * wrap_angle(np.diff(poses[:, b, 2]))
        side = -np.sin(mid) * d[:, 0] + np.cos(mid) * d[:, 1]
        assert float(np.abs(side).max()) <= 1e-4 * max(1.0, float(np.abs(d).max()) * 100)
    v = nhplan.verify(s, r.directions, r.world, veh, r.start, r.goal,
                      goal_tolerance=(r.goal_region.position_tolerance,
                                      r.goal_region.heading_tolerance),
                      check_step=0.01)
    assert v.feasible, v.summary()
    assert r.feasible
    assert r.goal_region.contains(s[-1:])[0]


def test_car_trailer_backs_into_a_bay_quickly() -> None:
    """A non-slow planning case: the car with its box trailer reverses into a bay."""
    import shapely

    world = nhplan.World(nhplan.Bounds(0, 0, 40, 24),
                         (shapely.box(0, 14, 17, 24), shapely.box(23, 14, 40, 24)))
    r = nhplan.plan(world, "car-trailer", start=(8, 6, 0.0), goal=(20, 17, -math.pi / 2),
                    goal_tolerance=(0.3, 0.1), planner="hybrid-astar", seed=0, time_limit=30,
                    simplify=False)
    check_articulated_path(r)
    assert r.cusps >= 1
    assert r.stats["articulated"] is True


def test_trailer_goal_heading_is_honoured() -> None:
    world = nhplan.World(nhplan.Bounds(0, 0, 60, 30))
    goal = GoalRegion(nhplan.Pose(40, 15, 0.0), trailer_headings=(0.3,), trailer_tolerance=0.1)
    r = nhplan.plan(world, "car-trailer", start=(10, 15, 0.0), goal=goal, planner="auto",
                    seed=1, time_limit=30)
    check_articulated_path(r)
    assert abs(wrap_angle(r.states[-1, 3] - 0.3)) <= 0.1 + 1e-9


def test_auto_for_trailers_is_hybrid_astar_alone_or_sharing_its_searches() -> None:
    world = nhplan.World(nhplan.Bounds(0, 0, 60, 30))
    assert nhplan.Planner(world, "truck-trailer").resolved(workers=1)[0].name == "hybrid-astar"
    spec, config = nhplan.Planner(world, "truck-trailer").resolved(workers=2)
    assert spec.name == "portfolio" and config.workers == 2


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_semi_trailer_reversed_into_the_dock_of_trailer_yard(seed: int) -> None:
    world = nhplan.load_world(YARD)
    r = nhplan.plan(world, seed=seed, time_limit=30)  # its own truck, start and goal
    assert r.planner in ("portfolio", "hybrid-astar")
    check_articulated_path(r)
    assert r.cusps >= 1
    tail = r.vehicle.body_poses(r.states[-1:])[0, 1]
    assert tail[1] < 23.0 - 8.0  # the trailer's axle deep inside the dock (its mouth: y = 23)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_published_scripts_dock_with_its_3_degree_goal(seed: int) -> None:
    world = nhplan.load_world(DOCK)
    goal = GoalRegion(world.goal, trailer_tolerance=math.radians(3.0))
    r = nhplan.plan(world, "truck-trailer", goal=goal, seed=seed, time_limit=30)
    check_articulated_path(r)
    assert r.cusps >= 1
    assert r.states[-1, 1] < 23.0 - 3.0  # the whole truck is inside the dock


def test_trailer_dynamics_model_is_a_dynamics_model() -> None:
    from nhplan.dynamics import DynamicsModel
    from nhplan.dynamics.trailers import KinematicCarWithTrailers

    truck = nhplan.vehicle("truck-trailer")
    m = KinematicCarWithTrailers.for_vehicle(truck, v_max=2.0, reverse=True)
    assert isinstance(m, DynamicsModel)
    x = np.array([[0.0, 0.0, 0.3, 0.1], [1.0, 2.0, -0.2, 0.4]])
    u = np.array([-1.5, 0.4])
    assert np.allclose(m(x, u), truck.derivative(x, np.broadcast_to(u, (2, 2))), atol=0)
    assert m(x[None], u[None, None]).shape == (1, 2, 4)


def test_control_sst_plans_the_articulated_state() -> None:
    """The kinodynamic SST grows its tree over (x, y, yaw, yaw_1) and ends with the trailer
    inside the goal's trailer tolerance."""
    world = nhplan.World(nhplan.Bounds(0, 0, 40, 20))
    goal = GoalRegion(nhplan.Pose(20, 10, 0.0), 1.0, 0.3, trailer_tolerance=0.2)
    r = nhplan.plan(world, "car-trailer", start=(8, 10, 0.0), goal=goal, planner="control-sst",
                    seed=2, time_limit=60, planner_options={"improve_iterations": 0})
    assert r.status is nhplan.Status.EXACT, r.stats
    s = r.states
    assert s.shape[1] == 4
    assert goal.contains(s[-1:])[0]
    veh = r.vehicle
    assert isinstance(veh, CarWithTrailers)
    assert bool(np.all(veh.within_limits(s)))
    v = nhplan.verify(s, r.directions, world, veh, r.start, r.goal, goal_tolerance=(1.0, 0.3),
                      check_step=0.01)
    assert v.feasible, v.summary()


def test_cli_takes_trailer_goal_headings_and_tolerance(tmp_path: Path) -> None:
    import json
    import subprocess
    import sys

    world = tmp_path / "open.yaml"
    world.write_text("name: open\nbounds: [0, 0, 60, 30]\nvehicle: car-trailer\nobstacles: []\n"
                     "start: [10, 15, 0]\ngoal: [40, 15, 0]\n")
    out = tmp_path / "plan.json"
    cmd = [sys.executable, "-m", "nhplan_cli", "plan", str(world), "--goal", "40,15,0,10deg",
           "--goal-tolerance", "0.3,0.1,0.05", "--seed", "1", "--time", "60", "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    assert data["goal_tolerance"]["trailer_headings"] == [pytest.approx(math.radians(10))]
    assert data["goal_tolerance"]["trailer"] == 0.05
    assert abs(data["states"][-1][3] - math.radians(10)) <= 0.05 + 1e-9
    bad = subprocess.run([*cmd[:5], "--goal", "40,15,0,x"], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode == 2
    assert "--goal" in bad.stderr and "YAW_1 is not a number" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_articulated_tree_costs_an_edge_by_the_distance_driven() -> None:
    """A car with trailers is kinematic: an edge costs |v| x duration (its fourth state is a
    trailer heading, not a speed, so the second-order trapezoid must not apply)."""
    from nhplan.planning.kinodynamic.setup import build_setup
    from nhplan.planning.kinodynamic.tree import Tree
    from nhplan.planning.problem import PlannerConfig, Problem

    world = nhplan.World(nhplan.Bounds(0, 0, 40, 20))
    p = Problem.create(world, "car-trailer", start=(8, 10, 0.0), goal=(20, 10, 0.0),
                       goal_tolerance=(1.0, 0.3))
    ks = build_setup(p, nhplan.Planner(world, "car-trailer"), PlannerConfig(), default_samples=4)
    tree = Tree(ks, p.vehicle.min_turning_radius)
    stats = {"rejected": 0, "pruned": 0}
    node = tree.try_add(0, np.array([9.5, 10.0, 0.0, 0.3]), np.array([1.5, 0.0]), 1.0, 0.4, stats)
    assert node is not None
    assert float(tree.cost[node]) == pytest.approx(1.5)
