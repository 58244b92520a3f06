"""Large maps: set-up by region, and the same answers as the whole-map constructions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely

import nhplan
from nhplan import CollisionChecker, Planner, vehicle
from nhplan.collision.distance_field import build_clearance_field, grid_distances
from nhplan.collision.fcl_model import polygon_parts
from nhplan.collision.regions import HOT, ObstacleIndex, TiledField, grid_cells
from nhplan.world.io.cells import grid_to_boxes
from nhplan.world.model import OccupancyGrid

REPO = Path(__file__).resolve().parents[1]
SLAM = REPO / "data" / "maps" / "ros" / "zm0612-Hybrid_A_Star" / "20220630.yaml"


@pytest.fixture(scope="module")
def slam() -> nhplan.World:
    return nhplan.load_world(SLAM)


def test_grid_distances_are_shapely_distances_to_the_cells() -> None:
    rng = np.random.default_rng(4)
    occ = rng.random((30, 40)) < 0.08
    grid = OccupancyGrid(occ, 0.25, (-3.0, 2.0))
    union = shapely.union_all(grid_to_boxes(grid))
    xs = np.sort(rng.uniform(-4.0, 8.0, 37))
    ys = np.sort(rng.uniform(1.0, 10.0, 23))
    got = grid_distances(occ, -3.0, 2.0, 0.25, xs, ys, reach=1.5)
    X, Y = np.meshgrid(xs, ys)
    want = shapely.distance(shapely.points(X.ravel(), Y.ravel()), union).reshape(X.shape)
    near = want < 1.5
    assert np.allclose(got[near], want[near], atol=1e-12)
    assert np.all(got[~near] >= 1.5 - 1e-12)


def test_tiled_field_brackets_the_distances_like_the_eager_field() -> None:
    world = nhplan.world.random_world(25, seed=3, size=40.0)
    parts = polygon_parts(world.obstacles)
    origin, h, shape, reach = (-1.0, -1.0), 0.1, (420, 420), 1.2
    eager = build_clearance_field(polygon_parts([shapely.union_all(parts)]), origin, h, shape,
                                  reach)
    tiled = TiledField(ObstacleIndex(parts), origin, h, shape, reach, halo=2.0)
    tiled.ensure_all()
    a, b = eager.table[:-1], tiled.field.table[:-1]
    assert np.allclose(a[:, 0], b[:, 0], atol=2e-6)  # lower bounds: exact below reach
    exact = a[:, 0] < reach - 1e-5  # upper bounds beyond reach: any obstacle's distance
    assert np.allclose(a[exact, 1], b[exact, 1], atol=2e-6)
    assert np.all(b[~exact, 1] >= reach - 1e-5)
    assert tiled.stats()["tiles_filled"] == tiled.stats()["tiles_total"]


def test_unfilled_tiles_leave_the_decision_to_the_exact_stages(slam: nhplan.World) -> None:
    car = vehicle("car")
    lazy = CollisionChecker(slam, car, margin=0.1)
    exact = CollisionChecker(slam, car, margin=0.1, prefilter=False)
    rng = np.random.default_rng(2)
    states = np.column_stack([rng.uniform(-10, 30, 4000), rng.uniform(-10, 10, 4000),
                              rng.uniform(-3.2, 3.2, 4000)])
    first = lazy.is_valid(states[:HOT - 1])  # too few lookups to fill any tile
    assert lazy.stats.prefilter_free + lazy.stats.prefilter_collision == 0
    assert np.array_equal(first, exact.is_valid(states[:HOT - 1]))
    # every body centre counts: tiles the big call looks up HOT times or more are filled
    # within it, the rest go to the exact stages (separating axes, then FCL); the answers are
    # FCL's either way
    once = lazy.is_valid(states)
    assert np.array_equal(once, exact.is_valid(states))
    st = lazy.stats
    assert 0 < st.separation_free + st.separation_hit + st.fcl_states - (HOT - 1) < len(states)
    got = np.concatenate([lazy.is_valid(part) for part in np.array_split(states, 100)])
    assert np.array_equal(got, once)
    assert lazy.stats.prefilter_free + lazy.stats.prefilter_collision > 0.4 * len(states)
    filled = lazy.field is not None and lazy._tiled is not None and lazy._tiled.stats()
    assert filled and filled["tiles_filled"] < 0.2 * filled["tiles_total"]  # a region only
    one = [lazy.is_state_valid(q) for q in states[:500]]
    assert one == got[:500].tolist()


def test_grid_cells_only_for_worlds_made_of_their_grid(slam: nhplan.World) -> None:
    assert grid_cells(slam) is not None
    moved = slam.translated(-slam.bounds.xmin, -slam.bounds.ymin)
    assert moved.obstacles_are_grid
    other = nhplan.World(slam.bounds, slam.obstacles[:-1], grid=slam.grid)
    assert not other.obstacles_are_grid and grid_cells(other) is None


def test_slam_queries_set_up_by_region_and_verify(slam: nhplan.World) -> None:
    planner = Planner(slam, "car", planner="hybrid-astar", time_limit=10.0, seed=1)
    r = planner.plan((0.0, 0.0, 0.0), (20.0, 0.0, 0.0))
    assert r.solved and r.feasible and abs(r.length - 20.0) < 1e-6
    checker = planner.checker(r.stats["margin_fine"])
    assert checker._tiled is not None
    st = checker._tiled.stats()
    assert st["tiles_filled"] < 0.1 * st["tiles_total"]
    again = planner.plan((24.55, -0.05, 0.892), (-3.21, 0.939, -0.694))  # 28 m, a U-turn
    assert again.solved and again.feasible and again.length > 27.0
