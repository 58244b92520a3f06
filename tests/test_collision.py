"""CollisionChecker against an independent shapely check, on 10,000 poses per world.

The reference builds every footprint itself (numpy corners -> shapely polygons) and asks shapely
whether it meets ``world.obstacle_union`` and lies inside the bounds box.  The checker may differ
only for poses within 1 mm of touching (an obstacle or the bounds): those are classified with
shapely distances, and every other difference fails the test.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
from numpy.typing import NDArray

import nhplan
from nhplan import Bounds, CollisionChecker, World, vehicle
from nhplan.vehicles import VehicleModel
from nhplan.world import random_world

EXTERNAL = Path(__file__).resolve().parents[1] / "data"
TB3 = EXTERNAL / "maps" / "ros" / "nav2" / "tb3_sandbox.yaml"
TPCAP = EXTERNAL / "scenarios" / "tpcap"
N_POSES = 10_000
NEAR = 1e-3  # metres: "within 1 mm of touching"


# --- worlds ------------------------------------------------------------------------------------
def hand_world() -> World:
    """Polygons (concave, with a hole, a thin sliver), circles and a rotated box."""
    l_shape = shapely.Polygon([(2, 2), (8, 2), (8, 4), (4, 4), (4, 9), (2, 9)])
    ring = shapely.Polygon(
        [(12, 2), (20, 2), (20, 10), (12, 10)], [[(14, 4), (18, 4), (18, 8), (14, 8)]]
    )
    circle = shapely.Point(25, 15).buffer(2.5, 32)
    small_circle = shapely.Point(6, 16).buffer(0.4, 16)
    sliver = shapely.Polygon([(10, 14), (18, 14.05), (18, 14.1)])
    box = shapely.affinity.rotate(shapely.box(20, 18, 26, 19), 30, origin="centroid")
    return World(Bounds(0, 0, 30, 22), (l_shape, ring, circle, small_circle, sliver, box))


# --- an independent reference ------------------------------------------------------------------
def reference_polygons(
    veh: VehicleModel, states: NDArray[np.float64], margin: float = 0.0
) -> NDArray[np.object_]:
    """Footprints ``(N, n_bodies)`` built here, without the checker's code."""
    poses = np.asarray(veh.body_poses(states)).reshape(len(states), len(veh.bodies), 3)
    out = np.empty((len(states), len(veh.bodies)), dtype=object)
    for k, body in enumerate(veh.bodies):
        r = body.rectangle
        xs = np.array([r.xmin - margin, r.xmax + margin, r.xmax + margin, r.xmin - margin])
        ys = np.array([r.ymin - margin, r.ymin - margin, r.ymax + margin, r.ymax + margin])
        x, y, yaw = poses[:, k, 0:1], poses[:, k, 1:2], poses[:, k, 2:3]
        wx = x + np.cos(yaw) * xs - np.sin(yaw) * ys
        wy = y + np.sin(yaw) * xs + np.cos(yaw) * ys
        out[:, k] = shapely.polygons(np.stack([wx, wy], axis=-1))
    return out


def reference_check(
    world: World, veh: VehicleModel, states: NDArray[np.float64], margin: float = 0.0
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """``(valid, near)``: shapely's answer and whether a pose is within 1 mm of touching."""
    polys = reference_polygons(veh, states, margin)
    b = world.bounds
    box = shapely.box(b.xmin, b.ymin, b.xmax, b.ymax)
    union = world.obstacle_union
    hits = shapely.intersects(polys, union)
    inside = shapely.covers(box, polys)
    valid = ~np.any(hits, axis=1) & np.all(inside, axis=1)
    # near-touching: an obstacle within 1 mm without a 1 mm deep overlap, or a corner within
    # 1 mm of a bounds edge
    near_obstacle = shapely.dwithin(polys, union, NEAR) & ~shapely.intersects(
        shapely.buffer(polys, -NEAR, join_style="mitre"), union
    )
    coords = shapely.get_coordinates(polys.ravel()).reshape(len(states), -1, 2)
    slack = np.minimum.reduce(
        [
            coords[..., 0] - b.xmin,
            b.xmax - coords[..., 0],
            coords[..., 1] - b.ymin,
            b.ymax - coords[..., 1],
        ]
    )
    near_bounds = np.any(np.abs(slack) < NEAR, axis=1)
    near = np.any(near_obstacle, axis=1) | near_bounds
    return valid, near


def uniform_states(world: World, n: int, seed: int, n_extra: int = 0) -> NDArray[np.float64]:
    rng = np.random.default_rng(seed)
    b = world.bounds
    cols = [rng.uniform(b.xmin, b.xmax, n), rng.uniform(b.ymin, b.ymax, n)]
    cols.append(rng.uniform(-np.pi, np.pi, n))
    cols += [rng.uniform(-1.0, 1.0, n) for _ in range(n_extra)]
    return np.column_stack(cols)


def near_obstacle_states(world: World, n: int, seed: int, spread: float) -> NDArray[np.float64]:
    """Poses whose reference point is within ``spread`` of an obstacle boundary point."""
    rng = np.random.default_rng(seed)
    boundary = world.obstacle_union.boundary
    pts = shapely.get_coordinates(
        shapely.line_interpolate_point(boundary, rng.uniform(0, 1, n), normalized=True)
    )
    pts += rng.uniform(-spread, spread, (n, 2))
    return np.column_stack([pts, rng.uniform(-np.pi, np.pi, n)])


def assert_agrees(
    world: World,
    veh: VehicleModel,
    states: NDArray[np.float64],
    margin: float = 0.0,
    checker: CollisionChecker | None = None,
) -> dict[str, int]:
    cc = checker or CollisionChecker(world, veh, margin=margin)
    got = cc.is_valid(states)
    want, near = reference_check(world, veh, states, margin)
    differ = got != want
    bad = np.flatnonzero(differ & ~near)
    assert bad.size == 0, (
        f"{bad.size} disagreements away from touching, e.g. state {states[bad[0]].tolist()}: "
        f"checker {got[bad[0]]}, shapely {want[bad[0]]}"
    )
    return {
        "n": len(states),
        "valid": int(want.sum()),
        "near_touching_differ": int(np.count_nonzero(differ)),
        "fcl_states": cc.stats.fcl_states,
        "separation_states": cc.stats.separation_free + cc.stats.separation_hit,
    }


# --- fixtures -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tb3() -> World:
    return nhplan.load_world(TB3)


@pytest.fixture(scope="module")
def rand_world() -> World:
    return random_world()


# --- the shapely comparisons --------------------------------------------------------------------
@pytest.mark.parametrize("preset", ["car", "robot"])
def test_hand_world_matches_shapely(preset: str) -> None:
    world = hand_world()
    veh = vehicle(preset)
    spread = 0.5 if preset == "robot" else 2.5
    states = np.vstack(
        [
            uniform_states(world, N_POSES // 2, 1),
            near_obstacle_states(world, N_POSES // 2, 2, spread),
        ]
    )
    info = assert_agrees(world, veh, states)
    assert 0 < info["valid"] < len(states)


def test_random_world_matches_shapely(rand_world: World) -> None:
    veh = vehicle("car")
    cc = CollisionChecker(rand_world, veh)
    lazy = assert_agrees(rand_world, veh, uniform_states(rand_world, N_POSES, 3), checker=cc)
    # few poses per tile: no field filled, the exact stages (separating axes, FCL) decide
    assert lazy["fcl_states"] + lazy["separation_states"] > 0.5 * N_POSES
    cc = CollisionChecker(rand_world, veh).prepare()
    info = assert_agrees(rand_world, veh, uniform_states(rand_world, N_POSES, 3), checker=cc)
    assert info["fcl_states"] < 0.1 * N_POSES  # the filled field decides most uniform poses
    assert_agrees(rand_world, veh, near_obstacle_states(rand_world, N_POSES, 4, 3.0), checker=cc)


@pytest.mark.parametrize("case", [1, 4, 7, 10])
def test_tpcap_matches_shapely(case: int) -> None:
    world = nhplan.load_world(TPCAP / f"Case{case}.csv")
    veh = world.vehicle
    assert veh is not None and world.start is not None and world.goal is not None
    states = np.vstack(
        [
            uniform_states(world, N_POSES // 2, case),
            near_obstacle_states(world, N_POSES // 2, case + 100, 2.5),
        ]
    )
    assert_agrees(world, veh, states)
    # the case's own start and goal are free
    assert CollisionChecker(world, veh).is_valid([list(world.start), list(world.goal)]).all()


@pytest.mark.parametrize("preset", ["robot", "car"])
def test_occupancy_map_matches_shapely(tb3: World, preset: str) -> None:
    assert tb3.grid is not None
    veh = vehicle(preset)
    grid = tb3.grid
    rng = np.random.default_rng(5)
    free_rows, free_cols = np.nonzero(~grid.occupied)
    pick = rng.integers(0, free_rows.size, N_POSES // 2)
    free_pts = np.column_stack(
        [
            grid.origin[0] + (free_cols[pick] + rng.uniform(0, 1, pick.size)) * grid.resolution,
            grid.origin[1] + (free_rows[pick] + rng.uniform(0, 1, pick.size)) * grid.resolution,
            rng.uniform(-np.pi, np.pi, pick.size),
        ]
    )
    states = np.vstack([uniform_states(tb3, N_POSES // 2, 6), free_pts])
    info = assert_agrees(tb3, veh, states)
    assert info["valid"] < len(states)
    if preset == "robot":  # a full-size car fits nowhere in the turtlebot sandbox
        assert info["valid"] > 0


def test_prefilter_never_changes_an_answer(rand_world: World, tb3: World) -> None:
    for world, veh, spread in ((rand_world, vehicle("car"), 3.0), (tb3, vehicle("robot"), 0.5)):
        states = near_obstacle_states(world, 4000, 7, spread)
        fast = CollisionChecker(world, veh)
        slow = CollisionChecker(world, veh, prefilter=False)
        np.testing.assert_array_equal(fast.is_valid(states), slow.is_valid(states))
        one = np.array([fast.is_state_valid(s) for s in states[:500]])
        np.testing.assert_array_equal(one, slow.is_valid(states[:500]))


def test_far_from_origin_gives_the_same_answers(rand_world: World, tb3: World) -> None:
    for world, veh, spread in ((rand_world, vehicle("car"), 3.0), (tb3, vehicle("robot"), 0.5)):
        shift = 1e6
        moved = world.translated(shift, shift)
        states = near_obstacle_states(world, 5000, 8, spread)
        states_far = states + np.array([shift, shift, 0.0])
        here = CollisionChecker(world, veh).is_valid(states)
        there = CollisionChecker(moved, veh).is_valid(states_far)
        _, near = reference_check(world, veh, states)
        assert np.count_nonzero((here != there) & ~near) == 0
        assert np.count_nonzero(here != there) <= 2
        assert_agrees(moved, veh, states_far)
