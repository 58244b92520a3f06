"""CollisionChecker contract details: clearance, margin, several bodies, inputs, the field."""

from __future__ import annotations

import math
import pickle
import subprocess
import sys

import numpy as np
import pytest
import shapely
from numpy.typing import ArrayLike, NDArray
from test_collision import (
    assert_agrees,
    hand_world,
    near_obstacle_states,
    reference_polygons,
    uniform_states,
)

from nhplan import Body, Bounds, CollisionChecker, InputError, Pose, Rectangle, World, vehicle
from nhplan.collision import motion_margin
from nhplan.collision.distance_field import build_clearance_field
from nhplan.vehicles import VehicleModel


class TractorTrailer:
    """A minimal two-body vehicle: state ``(x, y, yaw, hitch)``; the trailer is pinned at the
    tractor's rear-axle centre and heads ``yaw + hitch``."""

    name = "tractor-trailer"
    min_turning_radius = 3.0

    @property
    def state_names(self) -> tuple[str, ...]:
        return ("x", "y", "yaw", "hitch")

    @property
    def bodies(self) -> tuple[Body, ...]:
        return (
            Body("tractor", Rectangle(-0.5, -0.6, 2.5, 0.6)),
            Body("trailer", Rectangle(-3.5, -0.7, -0.8, 0.7)),
        )

    def body_poses(self, states: ArrayLike) -> NDArray[np.float64]:
        s = np.asarray(states, dtype=float).reshape(-1, 4)
        trailer = np.column_stack([s[:, 0], s[:, 1], s[:, 2] + s[:, 3]])
        return np.stack([s[:, :3], trailer], axis=1)


def wall_world() -> World:
    """A wall at x >= 10 inside bounds [0, 20] x [0, 10]."""
    return World(Bounds(0, 0, 20, 10), (shapely.box(10, 0, 12, 10),))


def test_tractor_trailer_is_a_vehicle_model() -> None:
    assert isinstance(TractorTrailer(), VehicleModel)


def test_margin_inflates_every_side() -> None:
    car = vehicle("car")
    front = car.footprint.xmax
    # front bumper 0.05 m from the wall, heading +x; then the same gap on the left side
    pose_front = [10.0 - 0.05 - front, 5.0, 0.0]
    pose_side = [3.0, 10.0 - 0.05 - car.width / 2, 0.0]  # 0.05 m from the top bound
    for pose in (pose_front, pose_side):
        assert CollisionChecker(wall_world(), car).is_valid(pose).tolist() == [True]
        assert CollisionChecker(wall_world(), car, margin=0.1).is_valid(pose).tolist() == [False]
        assert CollisionChecker(wall_world(), car, margin=0.04).is_state_valid(pose)
    # rear: backing towards the wall
    pose_rear = [10.0 - 0.05 - car.rear_overhang, 5.0, math.pi]
    assert not CollisionChecker(wall_world(), car, margin=0.1).is_state_valid(pose_rear)
    assert CollisionChecker(wall_world(), car).is_state_valid(pose_rear)


def test_margin_matches_shapely_on_random_poses() -> None:
    world = hand_world()
    veh = vehicle("car")
    states = np.vstack(
        [uniform_states(world, 2000, 11), near_obstacle_states(world, 2000, 12, 2.5)]
    )
    assert_agrees(world, veh, states, margin=0.3)


def test_every_body_is_checked() -> None:
    veh = TractorTrailer()
    world = wall_world()
    cc = CollisionChecker(world, veh)
    # tractor heads -x (spans x 5.0 .. 8.0, free); the trailer heads -x too (yaw + hitch = pi)
    # so it trails towards +x and spans x 8.3 .. 11.0, into the wall
    trailer_hits = [7.5, 5.0, math.pi, 0.0]
    tractor_hits = [8.0, 5.0, 0.0, 0.0]  # tractor x 7.5 .. 10.5, trailer x 4.5 .. 7.2
    trailer_out = [3.0, 5.0, 0.0, 0.0]  # trailer x -0.5 .. 2.2 leaves the bounds
    free = [6.0, 5.0, 0.0, 0.0]  # tractor x 5.5 .. 8.5, trailer x 2.5 .. 5.2
    cases = [trailer_hits, tractor_hits, trailer_out, free]
    assert cc.is_valid(cases).tolist() == [False, False, False, True]
    assert [cc.is_state_valid(s) for s in cases] == [False, False, False, True]
    # the single body the tractor alone would be: trailer_hits is free for it
    assert CollisionChecker(world, vehicle("robot")).is_state_valid([7.5, 5.0, math.pi])
    # and against shapely on random states of both bodies
    hw = hand_world()
    states = np.vstack(
        [
            uniform_states(hw, 3000, 13, n_extra=1),
            np.column_stack([near_obstacle_states(hw, 3000, 14, 2.0), np.zeros(3000)]),
        ]
    )
    states[:, 3] *= 1.2
    info = assert_agrees(hw, veh, states)
    assert 0 < info["valid"] < len(states)


def test_clearance_sign_and_value_agree_with_shapely() -> None:
    world = hand_world()
    veh = vehicle("robot")
    states = np.vstack(
        [uniform_states(world, 1500, 15), near_obstacle_states(world, 1500, 16, 0.5)]
    )
    cc = CollisionChecker(world, veh)
    valid = cc.is_valid(states)
    clear = cc.clearance(states)
    assert np.all(clear[valid] > 0.0)
    assert np.all(clear[~valid] <= 0.0)
    # the value: distance to the obstacle union or to the bounds edge, whichever is smaller
    polys = reference_polygons(veh, states)[:, 0]
    b = world.bounds
    d_obs = shapely.distance(polys, world.obstacle_union)
    coords = shapely.get_coordinates(polys).reshape(len(states), -1, 2)
    d_edge = np.min(
        np.minimum.reduce(
            [coords[..., 0] - b.xmin, b.xmax - coords[..., 0],
             coords[..., 1] - b.ymin, b.ymax - coords[..., 1]]
        ),
        axis=1,
    )
    want = np.where(valid, np.minimum(d_obs, d_edge), np.nan)
    np.testing.assert_allclose(clear[valid], want[valid], atol=1e-6)
    assert cc.stats.clearance_queries == len(states)


def test_margin_lowers_clearance() -> None:
    car = vehicle("car")
    pose = [10.0 - 0.5 - car.footprint.xmax, 5.0, 0.0]
    c0 = CollisionChecker(wall_world(), car).clearance(pose)[0]
    c1 = CollisionChecker(wall_world(), car, margin=0.2).clearance(pose)[0]
    assert c0 == pytest.approx(0.5, abs=1e-9)
    assert c1 == pytest.approx(0.3, abs=1e-9)
    assert CollisionChecker(wall_world(), car).clearance([-5.0, 5.0, 0.0])[0] < 0


def test_world_without_obstacles_checks_bounds_only() -> None:
    world = World(Bounds(0, 0, 10, 10))
    cc = CollisionChecker(world, vehicle("car"))
    got = cc.is_valid([[5.0, 5.0, 0.0], [0.5, 5.0, 0.0], [5.0, 5.0, 1.0]])
    assert got.tolist() == [True, False, True]
    assert cc.clearance([5, 5, 0])[0] == pytest.approx(10 - (5 + 4.5 - 0.85))  # the front
    assert cc.stats.fcl_queries == 0


def test_bad_inputs_raise_input_error() -> None:
    cc = CollisionChecker(wall_world(), vehicle("car"))
    for bad in ([1.0, math.nan, 0.0], [[1.0, 2.0, math.inf]], [1.0, 2.0], [[1, 2, 3, 4]]):
        with pytest.raises(InputError):
            cc.is_valid(bad)
        with pytest.raises(InputError):
            cc.clearance(bad)
    with pytest.raises(InputError):
        cc.is_state_valid([0.0, math.nan, 0.0])
    for margin in (-0.1, math.nan, "x"):
        with pytest.raises(InputError, match="margin"):
            CollisionChecker(wall_world(), vehicle("car"), margin=margin)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="vehicle"):
        CollisionChecker(wall_world())
    with pytest.raises(InputError, match="obstacles"):
        CollisionChecker(World(Bounds(0, 0, 5, 5), (shapely.LineString([(1, 1), (2, 2)]),)),
                         vehicle("car"))


def test_stats_count_every_state_once() -> None:
    world = hand_world()
    cc = CollisionChecker(world, vehicle("car"))
    states = uniform_states(world, 3000, 17)
    cc.is_valid(states)
    s = cc.stats
    assert s.states_checked == 3000
    assert (s.bounds_rejected + s.prefilter_free + s.prefilter_collision + s.separation_free
            + s.separation_hit + s.fcl_states) == 3000
    assert s.fcl_queries >= s.fcl_states
    assert 0.0 < s.prefilter_decided_fraction <= 1.0
    assert s.as_dict()["states_checked"] == 3000
    s.reset()
    assert cc.stats.states_checked == 0


def test_pickle_rebuilds_the_checker() -> None:
    world = hand_world()
    cc = CollisionChecker(world, vehicle("car"), margin=0.1)
    copy = pickle.loads(pickle.dumps(cc))
    states = uniform_states(world, 1000, 18)
    np.testing.assert_array_equal(copy.is_valid(states), cc.is_valid(states))
    assert copy.margin == 0.1


def test_importing_nhplan_does_not_load_fcl() -> None:
    code = "import sys, nhplan; print('fcl' in sys.modules, 'scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_field_bounds_are_conservative_and_tight() -> None:
    world = hand_world()
    parts = list(shapely.get_parts(world.obstacle_union))
    h, reach = 0.1, 1.5
    field = build_clearance_field(parts, (-0.3, -0.3), h, (230, 310), reach=reach)
    rng = np.random.default_rng(19)
    x, y = rng.uniform(0, 30, 20000), rng.uniform(0, 22, 20000)
    lower, upper = field.lookup(x, y)
    dist = shapely.distance(shapely.points(x, y), world.obstacle_union)
    assert np.all(lower <= dist + 1e-6)
    assert np.all(upper >= dist - 1e-6)
    # exact centre distances: within a cell diagonal of the truth inside the reach
    close = dist < reach - h
    assert np.all(dist[close] - lower[close] <= math.sqrt(2) * h + 1e-6)
    assert np.all(upper[close] - dist[close] <= math.sqrt(2) * h + 1e-6)
    far = dist > reach + h
    assert np.all(lower[far] >= reach - h / math.sqrt(2) - 1e-6)
    off_lower, off_upper = field.lookup(np.array([-5.0, 40.0]), np.array([0.0, 0.0]))
    assert np.all(np.isneginf(off_lower)) and np.all(np.isposinf(off_upper))


def test_field_centres_inside_obstacles_are_at_distance_zero() -> None:
    cells = shapely.union_all([shapely.box(2, 2, 3, 5), shapely.box(3, 4, 6, 5)])
    parts = list(shapely.get_parts(cells))
    field = build_clearance_field(parts, (0.0, 0.0), 0.25, (40, 40), reach=1.0)
    lo = field.lower_grid()
    hi = field.table[:-1, 1].reshape(40, 40)
    centres = np.arange(40) * 0.25 + 0.125
    inside = shapely.contains_xy(cells, centres[None, :], centres[:, None])
    np.testing.assert_array_equal(hi == 0.0, inside)
    np.testing.assert_array_equal(lo == 0.0, inside)
    want = shapely.distance(shapely.points(*np.meshgrid(centres, centres)), cells)
    np.testing.assert_allclose(lo, np.minimum(want, 1.0), atol=1e-6)


def _arc(start: NDArray[np.float64], kappa: float, s: NDArray[np.float64]) -> NDArray[np.float64]:
    x0, y0, t0 = start
    if abs(kappa) < 1e-9:
        return np.column_stack([x0 + s * np.cos(t0), y0 + s * np.sin(t0), np.full_like(s, t0)])
    t = t0 + kappa * s
    return np.column_stack(
        [x0 + (np.sin(t) - np.sin(t0)) / kappa, y0 - (np.cos(t) - np.cos(t0)) / kappa, t]
    )


def test_motion_margin_makes_discrete_checks_exact() -> None:
    world = hand_world()
    car = vehicle("car")
    step = 0.3
    margin = motion_margin(car, step)
    assert margin > step / 2
    coarse = CollisionChecker(world, car, margin=margin)
    exact = CollisionChecker(world, car)
    rng = np.random.default_rng(21)
    starts = np.vstack([uniform_states(world, 500, 23), near_obstacle_states(world, 300, 22, 3.0)])
    proven = 0
    for start in starts:
        kappa = rng.uniform(-1.0, 1.0) / car.min_turning_radius
        length = rng.choice([-1.0, 1.0]) * rng.uniform(1.0, 4.0)
        n = math.ceil(abs(length) / step) + 1
        checks = _arc(start, kappa, np.linspace(0.0, length, n))  # spacing <= step
        if coarse.is_valid(checks).all():
            proven += 1
            dense = _arc(start, kappa, np.linspace(0.0, length, int(abs(length) / 0.002) + 2))
            assert exact.is_valid(dense).all(), (start.tolist(), kappa, length)
    assert proven > 30
    with pytest.raises(InputError):
        motion_margin(TractorTrailer(), 0.1)
    with pytest.raises(InputError):
        motion_margin(car, 0.0)


def test_poses_are_accepted_as_states() -> None:
    cc = CollisionChecker(wall_world(), vehicle("car"))
    free, hit = Pose(2.0, 5.0, 0.0), Pose(8.0, 5.0, 0.0)
    assert cc.is_valid(free).tolist() == [True]
    assert cc.is_state_valid(free) and not cc.is_state_valid(hit)
    assert cc.is_valid([free, hit]).tolist() == [True, False]
    assert cc.clearance([free, hit])[1] == 0.0
