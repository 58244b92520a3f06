"""The trailer motion margin: each body's swept area between checks is covered."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from nhplan import Bounds, CollisionChecker, World
from nhplan.collision.margin import (
    body_motion_margins,
    hitch_angle_margins,
    motion_margin,
    trailer_speed_bounds,
)
from nhplan.vehicles import CarWithTrailers, vehicle
from nhplan.vehicles.articulation import world_corners

TRAILER_PRESETS = ("car-trailer", "truck-trailer", "tug-2")


def _model(name: str) -> CarWithTrailers:
    model = vehicle(name)
    assert isinstance(model, CarWithTrailers)
    return model


def _random_arcs(model: CarWithTrailers, n: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    base = np.column_stack([rng.uniform(-1, 1, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    angles = rng.uniform(-1.0, 1.0, (n, model.n_trailers))
    starts = np.column_stack([base, base[:, 2:3] - np.cumsum(angles, axis=1)])
    kappa = rng.choice([-1.0, 1.0], n) * model.max_curvature * rng.choice([1.0, 0.5, 0.0], n)
    return starts, rng.choice([-1.0, 1.0], n), kappa


@pytest.mark.parametrize("name", TRAILER_PRESETS)
def test_speed_bounds_hold_for_every_corner(name: str) -> None:
    model = _model(name)
    starts, signs, kappa = _random_arcs(model, 300, seed=4)
    ds = 0.01
    worst = np.zeros(model.n_trailers + 1)
    for sign in (-1.0, 1.0):
        sel = signs == sign
        path = model.integrate_arc(starts[sel], sign, kappa[sel], 3.0, ds)  # (m, n, d)
        m, n, d = path.shape
        poses = model.body_poses(path.reshape(m * n, d)).reshape(m, n, -1, 3)
        for k, body in enumerate(model.bodies):
            corners = world_corners(body.rectangle, poses[:, :, k].reshape(-1, 3))
            corners = corners.reshape(m, n, 4, 2)
            moved = np.hypot(*np.moveaxis(np.diff(corners, axis=0), -1, 0)) / ds
            worst[k] = max(worst[k], float(moved.max()))
    bounds = np.array(body_motion_margins(model, 2.0))  # step 2 m: margin = bound
    assert np.all(worst <= bounds * (1 + 1e-6))
    # the trailers' bounds are not loose by more than a factor of 2 on these motions
    assert np.all(worst[1:] >= 0.5 * np.array(trailer_speed_bounds(model)))


def _footprints(model: CarWithTrailers, states: np.ndarray, k: int, grow: float) -> object:
    r = model.bodies[k].rectangle
    rect = type(r)(r.xmin - grow, r.ymin - grow, r.xmax + grow, r.ymax + grow)
    corners = world_corners(rect, model.body_poses(states)[:, k])
    return shapely.union_all(shapely.polygons(corners))


@pytest.mark.parametrize("name", TRAILER_PRESETS)
def test_dense_check_finds_nothing_the_margin_allows(name: str) -> None:
    """Every body's dense sweep lies inside its margined footprints at the checks, and an
    obstacle where the unmargined checks miss the sweep is found by the margined ones."""
    model = _model(name)
    step = 1.0
    margin = motion_margin(model, step)
    starts, signs, kappa = _random_arcs(model, 12, seed=12)
    uncovered_without_margin = []
    for start, sign, k in zip(starts, signs, kappa, strict=True):
        coarse = model.integrate_arc(start, sign, k, 6.0, step)[:, 0]
        dense = model.integrate_arc(start, sign, k, 6.0, 0.01)[:, 0]
        for body in range(model.n_trailers + 1):
            swept = _footprints(model, dense, body, 0.0)
            covered = _footprints(model, coarse, body, margin)
            assert swept.difference(covered).area < 1e-8  # type: ignore[attr-defined]
            gap = swept.difference(_footprints(model, coarse, body, 0.0))  # type: ignore[attr-defined]
            if gap.area > 1e-4:
                uncovered_without_margin.append((start, sign, k, gap))
    assert uncovered_without_margin  # the margin is needed
    start, sign, k, gap = max(uncovered_without_margin, key=lambda item: item[3].area)
    spot = shapely.get_coordinates(gap.point_on_surface())[0]
    world = World(Bounds(-60, -60, 60, 60), (shapely.box(*(spot - 0.001), *(spot + 0.001)),))
    coarse = model.integrate_arc(start, sign, k, 6.0, step)[:, 0]
    dense = model.integrate_arc(start, sign, k, 6.0, 0.01)[:, 0]
    assert not CollisionChecker(world, model).is_valid(dense).all()  # the motion hits it
    assert not CollisionChecker(world, model, margin=margin).is_valid(coarse).all()


@pytest.mark.parametrize("name", TRAILER_PRESETS)
def test_hitch_angle_rate_bound_holds(name: str) -> None:
    model = _model(name)
    starts, signs, kappa = _random_arcs(model, 200, seed=8)
    ds = 0.01
    bound = np.array(hitch_angle_margins(model, 2.0))  # step 2 m: margin = rate bound
    for sign in (-1.0, 1.0):
        sel = signs == sign
        path = model.integrate_arc(starts[sel], sign, kappa[sel], 3.0, ds)
        m, n, d = path.shape
        phi = model.hitch_angles(path.reshape(m * n, d)).reshape(m, n, -1)
        rate = np.abs(np.diff(np.unwrap(phi, axis=0), axis=0)) / ds
        assert np.all(rate.max(axis=(0, 1)) <= bound * (1 + 1e-6))
