"""Articulated vehicles in the collision checker: jackknife limits, self-collision, every body."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from nhplan import Bounds, CollisionChecker, World
from nhplan.vehicles import CarWithTrailers, vehicle
from nhplan.vehicles.articulation import self_collisions

TRAILER_PRESETS = ("car-trailer", "truck-trailer", "tug-2")


def _model(name: str) -> CarWithTrailers:
    model = vehicle(name)
    assert isinstance(model, CarWithTrailers)
    return model


def _random_states(model: CarWithTrailers, n: int, spread: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    base = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    angles = rng.uniform(-spread, spread, (n, model.n_trailers))
    return np.column_stack([base, base[:, 2:3] - np.cumsum(angles, axis=1)])


def _shapely_self_collision(model: CarWithTrailers, state: np.ndarray) -> tuple[bool, float]:
    """The rule written with shapely: (collides, area of the offending overlap)."""
    polys = []
    for body, (x, y, yaw) in zip(model.bodies, model.body_poses(state)[0], strict=True):
        c = body.rectangle.corners()
        cs, sn = math.cos(yaw), math.sin(yaw)
        polys.append(shapely.Polygon(np.column_stack([x + cs * c[:, 0] - sn * c[:, 1],
                                                      y + sn * c[:, 0] + cs * c[:, 1]])))
    hitches = model.hitch_points(state)[0, :, 0]
    worst = 0.0
    for i in range(len(polys)):
        for j in range(i + 1, len(polys)):
            inter = polys[i].intersection(polys[j])
            if j == i + 1:
                zone = shapely.Point(hitches[i]).buffer(model.hitch_zone_radii[i], 256)
                inter = inter.difference(zone)
            worst = max(worst, inter.area)
    return worst > 0, worst


@pytest.mark.parametrize("name", TRAILER_PRESETS)
def test_self_collision_matches_shapely(name: str) -> None:
    model = _model(name)
    states = _random_states(model, 400, 2.6, seed=5)
    ours = self_collisions(model, states)
    assert 20 < ours.sum() < 380  # both kinds are exercised
    for state, mine in zip(states, ours, strict=True):
        theirs, area = _shapely_self_collision(model, state[None])
        if area > 1e-4 or not theirs:  # clear cases (the polygonal disc is slightly inside)
            assert mine == theirs, (state.tolist(), area)


@pytest.mark.parametrize("name", TRAILER_PRESETS)
def test_certified_safe_angle_holds(name: str) -> None:
    model = _model(name)
    assert all(a > t.max_hitch_angle for a, t in
               zip(model.safe_hitch_angles, model.trailers, strict=True))
    for i, safe in enumerate(model.safe_hitch_angles):
        phi = np.linspace(-safe, safe, 20001)
        states = np.zeros((phi.size, 3 + model.n_trailers))
        states[:, 3 + i:] = -phi[:, None]  # this hitch folded, the others straight
        forced = CarWithTrailers(model.tractor, model.hitch_offset, model.trailers)
        object.__setattr__(forced, "_safe", (0.0,) * model.n_trailers)  # exact test everywhere
        assert not self_collisions(forced, states).any()
        beyond = np.zeros((200, 3 + model.n_trailers))
        beyond[:, 3 + i:] = -np.linspace(safe + 0.05, math.pi, 200)[:, None]
        assert self_collisions(forced, beyond).any()  # the certificate is not vacuous


def test_truck_tractor_cab_meets_semi_trailer_at_69_degrees() -> None:
    truck = _model("truck-trailer")
    assert truck.hitch_zone_radii[0] == pytest.approx(math.hypot(1.0, 1.5) + 0.02)
    angles = np.radians([69.2, 69.3])  # onset 69.24 degrees, certified safe to 68.98
    states = np.column_stack([np.zeros((2, 3)), -angles])
    assert self_collisions(truck, states).tolist() == [False, True]


@pytest.mark.parametrize("name", TRAILER_PRESETS)
def test_checker_rejects_jackknife_and_self_collision(name: str) -> None:
    model = _model(name)
    world = World(Bounds(-40, -40, 40, 40), (shapely.box(20, 20, 25, 25),))
    cc = CollisionChecker(world, model)
    rng = np.random.default_rng(2)
    states = _random_states(model, 3000, 2.0, seed=9)
    states[:, :2] += rng.uniform(-10, 10, (3000, 2))
    valid = cc.is_valid(states)
    expected = model.within_limits(states) & ~self_collisions(model, states)
    # obstacle: every body, through shapely, independently of the checker
    bodies_hit = np.zeros(3000, dtype=bool)
    obstacle = world.obstacles[0]
    for k, body in enumerate(model.bodies):
        c = body.rectangle.corners()
        poses = model.body_poses(states)[:, k]
        cs, sn = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        wx = poses[:, 0:1] + cs * c[None, :, 0] - sn * c[None, :, 1]
        wy = poses[:, 1:2] + sn * c[None, :, 0] + cs * c[None, :, 1]
        bodies_hit |= shapely.intersects(shapely.polygons(np.stack([wx, wy], -1)), obstacle)
    expected &= ~bodies_hit
    assert np.array_equal(valid, expected)
    assert cc.stats.configuration_rejected > 0
    scalar = np.array([cc.is_state_valid(s) for s in states[:300]])
    assert np.array_equal(scalar, valid[:300])
    unfiltered = CollisionChecker(world, model, prefilter=False)
    assert np.array_equal(unfiltered.is_valid(states[:500]), valid[:500])


def test_trailer_alone_in_an_obstacle_makes_the_state_invalid() -> None:
    truck = _model("truck-trailer")
    # the tractor in the open; only the trailer (8 m behind) sits on the obstacle
    world = World(Bounds(-30, -10, 30, 10), (shapely.box(-2, -1, -1, 1),))
    cc = CollisionChecker(world, truck)
    inline = truck.in_line([[5.0, 0.0, 0.0], [25.0, 0.0, 0.0]])  # trailer -4..6, 16..26
    assert cc.is_valid(inline).tolist() == [False, True]
    assert [cc.is_state_valid(s) for s in inline] == [False, True]
    assert cc.clearance(inline)[0] == 0.0
