"""Hybrid A*: real TPCAP cases and shipped maps, every path verified independently."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

import nhplan
from nhplan.collision import rectangle_motion_margin
from nhplan.geometry import rectangle_corners, wrap_angle
from nhplan.planning import Status
from nhplan.planning.hybrid.config import DEFAULT_PORTFOLIO, HybridAStarConfig
from nhplan.planning.hybrid.heuristics import distance_field
from nhplan.planning.hybrid.primitives import arc_offsets, arc_poses, place
from nhplan.verify import verify
from nhplan.world.loader import load_world

REPO = Path(__file__).resolve().parents[1]
def hybrid_astar_plan(
    world: nhplan.World,
    start: object = None,
    goal: object = None,
    *,
    time_limit: float,
    seed: int | None = None,
    portfolio: tuple[HybridAStarConfig, ...] | None = None,
) -> nhplan.Result:
    # An explicit portfolio is the whole run: no finer-lattice retries after it.
    options = {} if portfolio is None else {"portfolio": portfolio, "retries": ()}
    return nhplan.plan(world, None, start, goal, planner="hybrid-astar", time_limit=time_limit,
                       seed=seed, planner_options=options)


TPCAP = REPO / "data" / "scenarios" / "tpcap"
MAPS = REPO / "maps"


def tpcap(n: int) -> nhplan.World:
    return load_world(TPCAP / f"Case{n}.csv")


def shapely_overlap(result: nhplan.planning.Result, step: float = 0.01) -> tuple[int, int]:
    """Own check (no nhplan.verify): footprints between states, interpolated so that no corner
    moves more than ``step`` and yaw no more than 0.25 degrees; returns (collisions, outside)."""
    s = result.states
    rect = result.vehicle.footprint
    reach = rect.circumradius()
    d = np.diff(s, axis=0)
    d[:, 2] = wrap_angle(d[:, 2])
    n = np.maximum(
        1,
        np.ceil(
            np.maximum(
                (np.hypot(d[:, 0], d[:, 1]) + reach * np.abs(d[:, 2])) / step,
                np.abs(d[:, 2]) / math.radians(0.25),
            )
        ).astype(int),
    )
    seg = np.repeat(np.arange(len(d)), n)
    t = (np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n)) / n[seg]
    dense = np.vstack([s[seg] + t[:, None] * d[seg], s[-1:]])
    corners = rectangle_corners(dense, rect)
    polys = shapely.polygons(corners)
    hits = int(np.count_nonzero(shapely.intersects(polys, result.world.obstacle_union)))
    b = result.world.bounds
    out = int(
        np.count_nonzero(
            (corners[..., 0].min(1) < b.xmin - 1e-9)
            | (corners[..., 0].max(1) > b.xmax + 1e-9)
            | (corners[..., 1].min(1) < b.ymin - 1e-9)
            | (corners[..., 1].max(1) > b.ymax + 1e-9)
        )
    )
    return hits, out


def assert_good_path(r: nhplan.planning.Result) -> None:
    assert r.status is Status.EXACT, r
    assert r.planner == "hybrid-astar"
    v = verify(r.states, r.directions, r.world, r.vehicle, r.start, r.goal, check_step=0.01)
    assert v.feasible, v.summary()
    assert v.max_spacing <= 0.05 + 1e-9
    assert v.max_curvature <= 1.01 / r.vehicle.min_turning_radius
    assert shapely_overlap(r) == (0, 0)
    assert np.allclose(r.states[0], r.start.as_array())
    assert np.allclose(r.states[-1], r.goal.as_array())
    assert r.cusps == int(np.count_nonzero(np.diff(r.directions[:-1].astype(int))))
    assert r.length > 0 and math.isfinite(r.length)
    assert r.stats["expansions"] > 0 and r.stats["checker_calls"] > 0
    assert 0 < r.stats["first_solution_time"] <= r.planning_time


@pytest.mark.parametrize("case", [1, 4, 11])
def test_tpcap_cases(case: int) -> None:
    r = nhplan.plan(tpcap(case), planner="hybrid-astar", time_limit=10.0, seed=1)
    assert_good_path(r)


@pytest.mark.slow
def test_tpcap_case7_tight_parallel_slot() -> None:
    r = nhplan.plan(tpcap(7), planner="hybrid-astar", time_limit=30.0, seed=1)
    assert_good_path(r)
    assert r.cusps >= 3  # a many-move escape from a slot 0.5 m longer than the car


def test_shipped_parallel_parking_map() -> None:
    world = load_world(MAPS / "parallel_parking.yaml")
    r = nhplan.plan(world, planner="hybrid-astar", time_limit=10.0)
    assert_good_path(r)
    assert r.cusps >= 1


def test_improvement_never_lengthens() -> None:
    world = tpcap(1)
    r = hybrid_astar_plan(world, time_limit=20.0)
    hist = r.stats["improvements"]
    lengths = [h[1] for h in hist]
    assert lengths == sorted(lengths, reverse=True)
    assert r.length == pytest.approx(lengths[-1])
    assert r.length <= r.stats["first_solution_length"]


def test_deterministic() -> None:
    world = tpcap(4)
    a = hybrid_astar_plan(world, time_limit=30.0, seed=7)
    b = hybrid_astar_plan(world, time_limit=30.0, seed=7)
    assert a.solved and b.solved and a.seed == 7
    assert a.stats["complete"] and b.stats["complete"]
    assert np.array_equal(a.states, b.states)
    assert np.array_equal(a.directions, b.directions)
    assert a.stats["expansions"] == b.stats["expansions"]


def test_far_from_origin_plans_the_same() -> None:
    world = tpcap(4)
    shift = 1.0e6
    a = hybrid_astar_plan(world, time_limit=30.0)
    b = hybrid_astar_plan(world.translated(shift, -shift), time_limit=30.0)
    assert b.solved
    assert a.stats["expansions"] == b.stats["expansions"]
    assert a.states.shape == b.states.shape
    assert np.max(np.abs(b.states - a.states - [shift, -shift, 0.0])) < 1e-6
    assert b.length == pytest.approx(a.length, abs=1e-6)
    assert_good_path(b)


def test_invalid_start_and_goal() -> None:
    world = tpcap(1)
    obstacle = world.obstacles[0]
    inside = obstacle.representative_point()
    r = hybrid_astar_plan(world, start=(inside.x, inside.y, 0.0), time_limit=2.0)
    assert r.status is Status.INVALID_START and len(r.states) == 0 and not r.solved
    b = world.bounds
    r = hybrid_astar_plan(world, goal=(b.xmax - 0.2, b.ymax - 0.2, 0.0), time_limit=2.0)
    assert r.status is Status.INVALID_GOAL and len(r.states) == 0


def test_a_spent_expansion_budget_is_no_solution_by_budget() -> None:
    world = tpcap(1)
    cfg = HybridAStarConfig(max_expansions=5, analytic_every=10**9, analytic_near=-1.0)
    r = hybrid_astar_plan(world, time_limit=2.0, portfolio=(cfg,))
    assert r.status is Status.NO_SOLUTION and len(r.states) == 0 and r.verification is None
    assert r.stats["stopped_by"] == "budget"


def test_swept_margin_covers_motion_between_checks() -> None:
    car = nhplan.vehicle("tpcap")
    r = car.min_turning_radius
    ds = 0.1
    m = rectangle_motion_margin(car.footprint, r, ds)
    assert m == pytest.approx(0.5 * ds * 5.4729 / r, rel=1e-3)
    # Brute force: every corner position along a full-lock arc lies within m of its position
    # at one of the two check poses (so the inflated footprints there cover the sweep).
    corners = car.footprint.corners()
    for kappa in (1 / r, -1 / r, 0.0):
        s = np.linspace(0.0, ds, 201)
        poses = place(np.zeros(3), arc_offsets(kappa, s))[0]
        pts = rectangle_corners(poses, car.footprint)
        d0 = np.linalg.norm(pts - pts[0], axis=-1)
        d1 = np.linalg.norm(pts - pts[-1], axis=-1)
        assert np.max(np.minimum(d0, d1)) <= m + 1e-12
        assert corners.shape == (4, 2)


def test_arcs_are_exact() -> None:
    q0 = np.array([1.0, -2.0, 0.7])
    kappa, length = 1 / 3.0, -2.5
    poses = arc_poses(q0, kappa, length, 0.05)
    assert np.max(np.hypot(*np.diff(poses[:, :2], axis=0).T)) <= 0.05
    # Integrate the kinematics numerically and compare the end.
    n = 200000
    ds = length / n
    x, y, th = q0
    ths = th + kappa * ds * (np.arange(n) + 0.5)
    x += ds * np.cos(ths).sum()
    y += ds * np.sin(ths).sum()
    assert poses[-1, :2] == pytest.approx([x, y], abs=1e-6)
    assert poses[-1, 2] == pytest.approx(wrap_angle(th + kappa * length))


def test_distance_field_is_a_lower_bound_and_blocks_only_collisions() -> None:
    world = tpcap(7)
    car = world.vehicle
    assert car is not None and world.start is not None and world.goal is not None
    target = (world.start.x, world.start.y)
    field = distance_field(world, target, car.footprint.inradius(), 0.25)
    rng = np.random.default_rng(0)
    b = world.bounds
    pts = np.column_stack([rng.uniform(b.xmin, b.xmax, 3000), rng.uniform(b.ymin, b.ymax, 3000)])
    d = field.lookup(pts)
    finite = np.isfinite(d)
    euclid = np.hypot(pts[:, 0] - target[0], pts[:, 1] - target[1])
    # Never below the straight-line distance (less four half cell diagonals) ...
    assert np.all(d[finite] >= euclid[finite] - 4 * 0.25 / math.sqrt(2) - 1e-9)
    # ... and admissible up to the 16-connected grid's 2.7 % where the straight line is clear.
    lines = shapely.linestrings(
        np.stack([pts, np.broadcast_to(np.array(target), pts.shape)], axis=1)
    )
    grown = world.obstacle_union.buffer(car.footprint.inradius())
    clear = finite & ~shapely.intersects(lines, grown)
    assert clear.sum() > 100
    assert np.all(d[clear] <= euclid[clear] * 1.03 + 1e-9)
    # The goal (inside the tight slot) is reachable: the field gives guidance there.
    assert math.isfinite(field.lookup(np.array([[world.goal.x, world.goal.y]]))[0])
    # Positions in blocked cells collide for every heading.
    checker = nhplan.CollisionChecker(world, car)
    j = np.floor((pts[:, 0] - b.xmin) / 0.25).astype(int)
    i = np.floor((pts[:, 1] - b.ymin) / 0.25).astype(int)
    blocked = ~field.free[np.clip(i, 0, field.free.shape[0] - 1),
                          np.clip(j, 0, field.free.shape[1] - 1)]
    for yaw in np.linspace(-math.pi, math.pi, 8, endpoint=False):
        states = np.column_stack([pts[blocked], np.full(int(blocked.sum()), yaw)])
        assert not np.any(checker.is_valid(states))


def test_portfolio_is_documented_and_registered() -> None:
    assert "hybrid-astar" in nhplan.planning.PLANNERS
    assert DEFAULT_PORTFOLIO[0].weight >= 1.0
    with pytest.raises(nhplan.InputError):
        nhplan.plan(tpcap(1), planner="hybrid-astar", metric="dubins")


def test_cli_plan_with_hybrid_astar(tmp_path: Path) -> None:
    out = tmp_path / "p.json"
    proc = subprocess.run(
        [sys.executable, "-m", "nhplan_cli.main", "plan", str(TPCAP / "Case4.csv"),
         "--planner", "hybrid-astar", "--time", "10", "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert out.exists() and '"hybrid-astar"' in out.read_text()


def test_start_equal_to_goal() -> None:
    world = tpcap(1)
    r = hybrid_astar_plan(world, goal=world.start, time_limit=5.0)
    assert r.solved and r.length == 0.0 and r.cusps == 0
    assert r.states.shape == (1, 3) and r.directions.shape == (1,)


def test_tree_is_recorded_in_world_coordinates() -> None:
    world = tpcap(12).translated(5.0e5, 0.0)
    r = nhplan.plan(world, planner="hybrid-astar", time_limit=10.0, record_tree=True)
    assert r.solved and r.tree is not None
    assert r.tree.ndim == 3 and r.tree.shape[1:] == (2, 2) and len(r.tree) > 0
    b = world.bounds
    assert np.all((r.tree[..., 0] >= b.xmin) & (r.tree[..., 0] <= b.xmax))
