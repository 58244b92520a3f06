"""The checker's separating-axis stage changes no answer: the same as FCL alone, everywhere.

``CollisionChecker(..., prefilter=False)`` sends every in-bounds body to FCL: it is the
reference.  The default checker (first disc cover, then the compiled separating-axis test,
then FCL for what is within 1 mm of touching) must agree with it on every state, batch and
scalar path, and the stage must have decided most of the bodies the cover left open.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import nhplan
from nhplan import Bounds, CollisionChecker, World, vehicle
from nhplan.collision import separation
from nhplan.vehicles import VehicleModel

REPO = Path(__file__).resolve().parents[1]
TPCAP = REPO / "data" / "scenarios" / "tpcap"
SLAM = REPO / "data" / "maps" / "ros" / "zm0612-Hybrid_A_Star" / "20220630.yaml"


def near_states(world: World, veh: VehicleModel, n: int, seed: int,
                spread: float = 3.0, hitch: float = 0.5) -> np.ndarray:
    """Reference points within ``spread`` of an obstacle boundary, any heading; trailers get
    hitch angles within ``hitch`` radians."""
    rng = np.random.default_rng(seed)
    pts = shapely.get_coordinates(shapely.line_interpolate_point(
        world.obstacle_union.boundary, rng.uniform(0, 1, n), normalized=True))
    pts = pts + rng.uniform(-spread, spread, (n, 2))
    states = np.zeros((n, len(veh.state_names)))
    states[:, :2] = pts
    states[:, 2] = rng.uniform(-math.pi, math.pi, n)
    for j in range(3, states.shape[1]):
        states[:, j] = states[:, j - 1] + rng.uniform(-hitch, hitch, n)
    return states


def assert_same_as_fcl(world: World, veh: VehicleModel, states: np.ndarray, *,
                       margin: float = 0.0, n_scalar: int = 1500,
                       batches: int = 1) -> CollisionChecker:
    """Batch and scalar answers of the default checker equal FCL alone's; returns it."""
    staged = CollisionChecker(world, veh, margin=margin)
    without = CollisionChecker(world, veh, margin=margin, separation=False)
    fcl_only = CollisionChecker(world, veh, margin=margin, prefilter=False)
    truth = fcl_only.is_valid(states)
    got = np.concatenate([staged.is_valid(part) for part in np.array_split(states, batches)])
    differ = np.flatnonzero(got != truth)
    assert differ.size == 0, f"{differ.size} differ, e.g. {states[differ[0]].tolist()}"
    assert np.array_equal(without.is_valid(states), truth)
    one = [staged.is_state_valid(q) for q in states[:n_scalar]]
    assert one == truth[:n_scalar].tolist()
    assert 0.02 < truth.mean() < 0.98  # both answers are exercised
    return staged


def assert_stage_decided_most(world: World, veh: VehicleModel, states: np.ndarray,
                              margin: float = 0.0) -> None:
    """FCL sees a small fraction of the bodies it saw without the stage."""
    on = CollisionChecker(world, veh, margin=margin).prepare()
    off = CollisionChecker(world, veh, margin=margin, separation=False).prepare()
    on.is_valid(states)
    off.is_valid(states)
    decided = on.stats.separation_free + on.stats.separation_hit
    assert off.stats.fcl_queries > 20
    assert decided > 10 * on.stats.fcl_queries
    assert on.stats.fcl_queries < 0.1 * off.stats.fcl_queries
    assert on.stats.states_checked == (
        on.stats.bounds_rejected + on.stats.configuration_rejected + on.stats.prefilter_free
        + on.stats.prefilter_collision + decided + on.stats.fcl_states)


@pytest.mark.parametrize("margin", [0.0, 0.25])
def test_car_on_the_maze(maps_dir: Path, margin: float) -> None:
    world = nhplan.load_world(maps_dir / "maze.yaml")
    veh = world.vehicle
    assert veh is not None
    states = near_states(world, veh, 6000, seed=1)
    assert_same_as_fcl(world, veh, states, margin=margin, batches=40)
    assert_stage_decided_most(world, veh, states, margin)


def test_truck_and_trailer(maps_dir: Path) -> None:
    world = nhplan.load_world(maps_dir / "trailer_lane.yaml")
    veh = vehicle("truck-trailer")
    states = near_states(world, veh, 6000, seed=2, spread=8.0, hitch=1.2)
    staged = assert_same_as_fcl(world, veh, states, margin=0.1, batches=20)
    assert staged.stats.configuration_rejected > 0  # the jackknife test still runs first
    assert_stage_decided_most(world, veh, states, 0.1)


def test_world_far_from_the_origin(maps_dir: Path) -> None:
    world = nhplan.load_world(maps_dir / "maze.yaml")
    veh = world.vehicle
    assert veh is not None
    far = world.translated(612_345.0, 4_321_987.0)
    states = near_states(world, veh, 4000, seed=3)
    states_far = states.copy()
    states_far[:, 0] += 612_345.0
    states_far[:, 1] += 4_321_987.0
    assert_same_as_fcl(far, veh, states_far, margin=0.1, batches=10)
    assert np.array_equal(CollisionChecker(far, veh, margin=0.1).is_valid(states_far),
                          CollisionChecker(world, veh, margin=0.1).is_valid(states))


@pytest.mark.parametrize("case", [1, 7])
def test_tpcap_polygons(case: int) -> None:
    world = nhplan.load_world(TPCAP / f"Case{case}.csv")
    veh = world.vehicle
    assert veh is not None
    states = near_states(world, veh, 4000, seed=case, spread=4.0)
    assert_same_as_fcl(world, veh, states, batches=10)
    assert_stage_decided_most(world, veh, states)


def test_large_map_with_unfilled_tiles() -> None:
    """On the SLAM map the field is filled by tiles as queries come back; bodies in tiles not
    filled yet skip the covers and go straight to the stage, which decides them too."""
    world = nhplan.load_world(SLAM)
    car = vehicle("car")
    rng = np.random.default_rng(4)
    n = 4000
    states = np.column_stack([rng.uniform(-10, 30, n), rng.uniform(-10, 10, n),
                              rng.uniform(-3.2, 3.2, n)])
    staged = assert_same_as_fcl(world, car, states, margin=0.1, batches=100)
    assert staged._tiled is not None and not staged._tiled.ready.all()
    assert staged.stats.separation_free + staged.stats.separation_hit > 10 * (
        staged.stats.fcl_states)


def test_touching_poses_go_to_fcl() -> None:
    """A car flush with a wall, or a hair (0.1 mm) off or into it: within 1 mm, FCL decides;
    2 mm off or into it the stage does."""
    world = World(Bounds(0, 0, 30, 20), (shapely.box(10, 0, 12, 8),))
    car = vehicle("car")
    front = car.bodies[0].rectangle.xmax  # the front bumper, ahead of the rear axle
    cc = CollisionChecker(world, car)
    fcl_only = CollisionChecker(world, car, prefilter=False)
    for gap, doubtful in [(0.0, True), (1e-4, True), (-1e-4, True), (2e-3, False),
                          (-2e-3, False)]:
        state = (10.0 - front - gap, 4.0, 0.0)
        before = cc.stats.fcl_states
        assert cc.is_state_valid(state) == fcl_only.is_state_valid(state) == (gap > 0)
        assert (cc.stats.fcl_states > before) == doubtful, gap
        batch = np.tile(state, (12, 1))
        assert cc.is_valid(batch).tolist() == [gap > 0] * 12


def test_off_without_prefilter_or_beyond_max_parts(monkeypatch: pytest.MonkeyPatch) -> None:
    world = World(Bounds(0, 0, 30, 20), (shapely.box(10, 0, 12, 8), shapely.box(20, 12, 22, 20)))
    car = vehicle("car")
    states = near_states(world, car, 500, seed=5)
    assert CollisionChecker(world, car)._separation() is not None
    assert CollisionChecker(world, car, prefilter=False)._separation() is None
    assert CollisionChecker(world, car, separation=False)._separation() is None
    monkeypatch.setattr(separation, "MAX_PARTS", 1)
    many = CollisionChecker(world, car)
    assert many._separation() is None
    assert np.array_equal(many.is_valid(states),
                          CollisionChecker(world, car, prefilter=False).is_valid(states))
    assert many.stats.separation_free + many.stats.separation_hit == 0


def test_margins_share_one_grid_and_pickling_keeps_the_flag() -> None:
    import pickle

    world = World(Bounds(0, 0, 30, 20), (shapely.box(10, 0, 12, 8),))
    cc = CollisionChecker(world, vehicle("car"), margin=0.2)
    narrow = cc.with_margin(0.0)
    a, b = cc._separation(), narrow._separation()
    assert a is not None and b is not None and a.grid is b.grid
    assert a.half[0, 1] - b.half[0, 1] == pytest.approx(0.2)  # each its own inflated body
    off = pickle.loads(pickle.dumps(CollisionChecker(world, vehicle("car"), separation=False)))
    assert off._separation() is None and off.with_margin(0.1)._separation() is None


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    margin=st.sampled_from([0.0, 0.05, 0.3]),
    n_vertices=st.integers(3, 9),
)
def test_random_polygons_agree_with_fcl(seed: int, margin: float, n_vertices: int) -> None:
    rng = np.random.default_rng(seed)
    parts = []
    for _ in range(3):
        centre = rng.uniform(5, 25, 2)
        pts = centre + rng.uniform(-3, 3, (n_vertices, 2))
        hull = shapely.MultiPoint([tuple(p) for p in pts]).convex_hull
        if isinstance(hull, shapely.Polygon) and hull.area > 0.05:
            parts.append(hull)
    if len(parts) > 1:  # a concave piece too: the union minus a bite
        parts[0] = parts[0].difference(shapely.Point(parts[0].centroid).buffer(0.8))
    parts = [p for p in parts if not p.is_empty]
    if not parts:
        return
    world = World(Bounds(0, 0, 30, 30), tuple(parts))
    car = vehicle("car")
    states = near_states(world, car, 64, seed=seed, spread=2.0)
    truth = CollisionChecker(world, car, margin=margin, prefilter=False).is_valid(states)
    staged = CollisionChecker(world, car, margin=margin)
    assert np.array_equal(staged.is_valid(states), truth)
    assert [staged.is_state_valid(q) for q in states[:16]] == truth[:16].tolist()
