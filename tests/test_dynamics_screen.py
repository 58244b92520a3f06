"""The compiled screen of propagate_while_valid gives the checker's own answers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import nhplan
from nhplan import Car, CollisionChecker, World
from nhplan.collision import motion_margin
from nhplan.collision.separation import SEPARATION
from nhplan.dynamics import KinematicCar, SecondOrderCar, propagate_while_valid
from nhplan.dynamics.screen import (
    DOUBT,
    FREE,
    INVALID,
    OUTSIDE,
    SKIPPED,
    ScreenedChecker,
    screened,
)
from nhplan.geometry import Rectangle
from nhplan.vehicles import Body, RigidVehicle


def _world(maps_dir: Path, name: str) -> tuple[World, Car]:
    world = nhplan.load_world(maps_dir / f"{name}.yaml")
    assert isinstance(world.vehicle, Car)
    return world, world.vehicle


def _starts(world: World, checker: CollisionChecker, n: int, seed: int) -> np.ndarray:
    """Free start states, half of them near obstacles (where the prefilter is undecided)."""
    rng = np.random.default_rng(seed)
    b = world.bounds
    got: list[np.ndarray] = []
    while sum(len(g) for g in got) < n:
        s = np.column_stack([rng.uniform(b.xmin, b.xmax, 4 * n), rng.uniform(b.ymin, b.ymax, 4 * n),
                             rng.uniform(-np.pi, np.pi, 4 * n)])
        got.append(s[checker.is_valid(s)])
    return np.concatenate(got)[:n]


@pytest.mark.parametrize("name", ["maze", "parallel_parking", "narrow_corridor"])
def test_screened_states_agree_with_the_checker(maps_dir: Path, name: str) -> None:
    """Random states over the bounds and beyond: every decided verdict is the checker's."""
    world, car = _world(maps_dir, name)
    checker = CollisionChecker(world, car, margin=motion_margin(car, 0.05))
    fast = ScreenedChecker(checker)
    rng = np.random.default_rng(11)
    b = world.bounds
    n = 20_000
    states = np.column_stack([rng.uniform(b.xmin - 2, b.xmax + 2, n),
                              rng.uniform(b.ymin - 2, b.ymax + 2, n),
                              rng.uniform(-np.pi, np.pi, n)])
    truth = checker.is_valid(states)
    out, mask = fast.verdicts(states[None], np.ones(n, np.int64))  # one row per state
    v = out[0]
    assert not np.any(v == SKIPPED)
    assert np.count_nonzero(~truth[v == FREE]) == 0
    assert np.count_nonzero(truth[(v == INVALID) | (v == OUTSIDE)]) == 0
    assert np.all(mask[0][v == DOUBT] == 1) and np.all(mask[0][v != DOUBT] == 0)
    assert np.count_nonzero(v == DOUBT) < 0.1 * n  # most decided without FCL
    for code in (FREE, INVALID, OUTSIDE):
        assert np.count_nonzero(v == code) > 0
    np.testing.assert_array_equal(fast.is_valid(states), truth)  # with FCL for the rest


@pytest.mark.parametrize("name", ["maze", "parallel_parking"])
@pytest.mark.parametrize("dynamics", ["kinematic", "second_order"])
def test_screened_propagation_equals_the_plain_one(maps_dir: Path, name: str,
                                                   dynamics: str) -> None:
    world, car = _world(maps_dir, name)
    checker = CollisionChecker(world, car, margin=motion_margin(car, 0.3))
    rng = np.random.default_rng(5)
    n = 600
    x0 = _starts(world, checker, n, 3)
    if dynamics == "kinematic":
        model: KinematicCar | SecondOrderCar = KinematicCar.for_car(car, v_max=3.0, reverse=True)
        method = "rk4"
    else:
        model = SecondOrderCar.for_car(car, max_accel=2.0, max_steer_rate=0.6, v_max=3.0,
                                       reverse=True)
        x0 = np.column_stack([x0, rng.uniform(-3, 3, n), rng.uniform(-0.3, 0.3, n)])
        method = "verlet"
    u = rng.uniform(model.low, model.high, (n, 2))
    d = rng.uniform(0.3, 6.0, n)
    fast = propagate_while_valid(model, x0, u, d, 0.1, method, checker, max_step=0.3)
    plain = propagate_while_valid(model, x0, u, d, 0.1, method, checker, max_step=0.3,
                                  screened=False)
    assert np.count_nonzero(fast.last_valid != plain.last_valid) == 0
    np.testing.assert_array_equal(fast.completed, plain.completed)
    np.testing.assert_allclose(fast.final_states, plain.final_states, rtol=0, atol=1e-12)
    assert 0 < fast.completed.sum() < n  # both outcomes occur


def test_invalid_starts_and_records_match(maps_dir: Path) -> None:
    world, car = _world(maps_dir, "maze")
    checker = CollisionChecker(world, car)
    model = KinematicCar.for_car(car)
    x0 = np.array([[4.0, 8.0, 0.0], [*world.start.as_array()], [-5.0, 0.0, 0.0]])
    u = [[1.0, 0.0], [1.0, 0.2], [1.0, 0.0]]
    fast = propagate_while_valid(model, x0, u, 3.0, 0.1, "exact", checker, record=True)
    plain = propagate_while_valid(model, x0, u, 3.0, 0.1, "exact", checker, record=True,
                                  screened=False)
    assert fast.last_valid.tolist() == plain.last_valid.tolist()
    assert fast.last_valid[0] == -1 and fast.last_valid[2] == -1
    assert fast.states is not None and plain.states is not None
    np.testing.assert_array_equal(np.isnan(fast.states), np.isnan(plain.states))


def test_several_bodies(maps_dir: Path) -> None:
    """A car with a bull bar: every body is screened (and a bar touching a wall is caught)."""
    world, car = _world(maps_dir, "maze")
    bar = Body("bull_bar", Rectangle(car.footprint.xmax, -0.6, car.footprint.xmax + 0.5, 0.6))
    vehicle = RigidVehicle(car, (bar,))
    checker = CollisionChecker(world, vehicle, margin=0.05)
    plain_car = CollisionChecker(world, car, margin=0.05)
    model = KinematicCar.for_car(car, v_max=3.0, reverse=True)
    rng = np.random.default_rng(8)
    n = 400
    x0 = _starts(world, checker, n, 4)
    u = rng.uniform(model.low, model.high, (n, 2))
    fast = propagate_while_valid(model, x0, u, 5.0, 0.1, "rk4", checker)
    plain = propagate_while_valid(model, x0, u, 5.0, 0.1, "rk4", checker, screened=False)
    np.testing.assert_array_equal(fast.last_valid, plain.last_valid)
    car_only = propagate_while_valid(model, x0, u, 5.0, 0.1, "rk4", plain_car)
    assert np.all(fast.last_valid <= car_only.last_valid)
    assert np.any(fast.last_valid < car_only.last_valid)  # the bar hits first somewhere


def test_checker_without_prefilter_is_asked_directly(maps_dir: Path) -> None:
    world, car = _world(maps_dir, "maze")
    checker = CollisionChecker(world, car, prefilter=False)
    assert screened(checker) is None
    model = KinematicCar.for_car(car)
    out = propagate_while_valid(model, world.start.as_array(), [[1.0, 0.0]], 1.0, 0.1, "rk4",
                                checker)
    assert out.completed[0]


def _near_obstacle_poses(world: World, checker: CollisionChecker, n: int,
                         seed: int) -> np.ndarray:
    """Poses whose inflated body is within about a raster cell of an obstacle (the band the
    covers leave open), some of them exactly touching an obstacle's edge."""
    rng = np.random.default_rng(seed)
    fast = ScreenedChecker(checker, separation=False)
    b = world.bounds
    got: list[np.ndarray] = []
    while sum(len(g) for g in got) < n:
        s = np.column_stack([rng.uniform(b.xmin, b.xmax, 20 * n),
                             rng.uniform(b.ymin, b.ymax, 20 * n),
                             rng.uniform(-np.pi, np.pi, 20 * n)])
        v, _ = fast.verdicts(s[None], np.ones(len(s), np.int64))
        got.append(s[v[0] == DOUBT])
    return np.concatenate(got)[:n]


@pytest.mark.parametrize("name", ["maze", "open_field", "bay_parking"])
def test_separating_axis_stage_agrees_with_fcl(maps_dir: Path, name: str) -> None:
    """Bodies the covers leave open: each one the separating-axis test decides gets FCL's own
    answer, and it leaves very few to FCL; touching poses (an axis-aligned body flush with an
    axis-aligned obstacle edge) stay FCL's."""
    world, car = _world(maps_dir, name)
    checker = CollisionChecker(world, car, margin=motion_margin(car, 0.05))
    fast = ScreenedChecker(checker)
    poses = _near_obstacle_poses(world, checker, 3000, 2)
    sc = checker.raster_screen()
    assert sc is not None
    body = sc.bodies[0]
    rx, ry = sc.ref
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    X = poses[:, 0] - rx + c * body.cx - s * body.cy
    Y = poses[:, 1] - ry + s * body.cx + c * body.cy
    fcl_hit = np.array([sc.model.collides(0, x, y, w)
                        for x, y, w in zip(X, Y, poses[:, 2], strict=True)])
    v, _ = fast.verdicts(poses[None], np.ones(len(poses), np.int64))
    v = v[0]
    inside = v != OUTSIDE
    assert np.count_nonzero(fcl_hit[v == FREE]) == 0
    assert np.count_nonzero(~fcl_hit[v == INVALID]) == 0
    assert np.count_nonzero(v == DOUBT) <= 0.1 * np.count_nonzero(inside)
    # what it leaves open is within SEPARATION of touching: the free ones by FCL's distance
    open_free = np.flatnonzero((v == DOUBT) & ~fcl_hit)
    gaps = [sc.model.distance(0, X[i], Y[i], poses[i, 2]) for i in open_free]
    assert max(gaps, default=0.0) <= SEPARATION * 1.001
    assert np.count_nonzero(v == FREE) > 100 and np.count_nonzero(v == INVALID) > 100
    np.testing.assert_array_equal(fast.is_valid(poses), checker.is_valid(poses))
    # flush against an obstacle's edge: touching is FCL's "collides", never decided here
    tris = sc.triangles()
    assert tris is not None
    lo = tris.min(axis=1)
    k = int(np.argmin(lo[:, 1] + 1e3 * (lo[:, 1] < sc.bounds[1] + 2 * body.hy + 1e-9)))
    # the lowest obstacle point above the floor band: put the body's top on it
    tx = float(tris[k, np.argmin(tris[k, :, 1]), 0])
    top = float(lo[k, 1])
    flush = np.array([[tx + rx - body.cx, top + ry - body.hy - body.cy, 0.0]])
    fv, _ = fast.verdicts(flush[None], np.ones(1, np.int64))
    if fv[0, 0] != OUTSIDE:
        assert fv[0, 0] == DOUBT
        assert sc.model.collides(0, tx, top - body.hy, 0.0)


def test_separating_axis_stage_cuts_fcl_queries(maps_dir: Path) -> None:
    """The same propagation with and without the stage: equal answers, far fewer FCL states."""
    world, car = _world(maps_dir, "maze")
    model = KinematicCar.for_car(car, v_max=3.0, reverse=True)
    rng = np.random.default_rng(9)
    n = 400
    base = CollisionChecker(world, car, margin=motion_margin(car, 0.3))
    x0 = _starts(world, base, n, 6)
    u = rng.uniform(model.low, model.high, (n, 2))
    got = []
    for separation in (True, False):
        checker = CollisionChecker(world, car, margin=motion_margin(car, 0.3))
        fast = ScreenedChecker(checker, separation=separation)
        out = propagate_while_valid(model, x0, u, 5.0, 0.1, "rk4", fast, max_step=0.3)
        got.append((out.last_valid, checker.stats.fcl_states))
    np.testing.assert_array_equal(got[0][0], got[1][0])
    assert got[1][1] > 200 and got[0][1] < 0.1 * got[1][1]


@pytest.mark.parametrize("dynamics", ["kinematic", "second_order"])
def test_fused_propagation_equals_the_chunked_one(maps_dir: Path, dynamics: str) -> None:
    """One compiled call for the batch (the default for a car) against the chunked screen
    (``chunk`` given): the same last valid steps, states to rounding, records, FCL use."""
    world, car = _world(maps_dir, "bay_parking")
    rng = np.random.default_rng(12)
    n = 500
    base = CollisionChecker(world, car, margin=motion_margin(car, 0.3))
    x0 = _starts(world, base, n, 7)
    if dynamics == "kinematic":
        model: KinematicCar | SecondOrderCar = KinematicCar.for_car(car, v_max=3.0, reverse=True)
        methods = ["euler", "rk4"]
    else:
        model = SecondOrderCar.for_car(car, max_accel=2.0, max_steer_rate=0.6, v_max=3.0,
                                       reverse=True)
        x0 = np.column_stack([x0, rng.uniform(-3, 3, n), rng.uniform(-0.3, 0.3, n)])
        methods = ["euler", "semi_implicit_euler", "verlet", "rk4"]
    u = rng.uniform(model.low, model.high, (n, 2))
    d = rng.uniform(0.05, 6.0, n)
    for method in methods:
        got = []
        for chunk in (None, 7):
            checker = CollisionChecker(world, car, margin=motion_margin(car, 0.3))
            out = propagate_while_valid(model, x0, u, d, 0.1, method, checker, max_step=0.3,
                                        record=True, chunk=chunk)
            got.append((out, checker.stats.fcl_states))
        (fused, f_fcl), (chunked, c_fcl) = got
        np.testing.assert_array_equal(fused.last_valid, chunked.last_valid)
        np.testing.assert_array_equal(fused.completed, chunked.completed)
        np.testing.assert_allclose(fused.final_states, chunked.final_states, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(fused.final_times, chunked.final_times)
        assert fused.states is not None and chunked.states is not None
        np.testing.assert_array_equal(np.isnan(fused.states), np.isnan(chunked.states))
        np.testing.assert_allclose(fused.states, chunked.states, rtol=0, atol=1e-12)
        assert 0 < fused.completed.sum() < n and np.any(fused.last_valid == 0)
        assert f_fcl <= c_fcl  # the chunked path integrates (and may ask) past collisions


def test_fused_path_is_taken_for_a_car_only(maps_dir: Path) -> None:
    from nhplan.dynamics.fused import propagate_screened
    from nhplan.dynamics.integrators import exact_step, rk4_step

    world, car = _world(maps_dir, "maze")
    model = KinematicCar.for_car(car, v_max=3.0)
    x = np.array([[*world.start.as_array()]])
    args = (x, np.array([[1.0, 0.0]]), np.array([1.0]), np.array([10]), 0.1)
    fast = ScreenedChecker(CollisionChecker(world, car))
    got = propagate_screened(model, fast, *args, rk4_step, False)
    assert got is not None and got[0].tolist() == [10]
    assert propagate_screened(model, fast, *args, exact_step, False) is None
    bar = Body("bull_bar", Rectangle(car.footprint.xmax, -0.6, car.footprint.xmax + 0.5, 0.6))
    two = ScreenedChecker(CollisionChecker(world, RigidVehicle(car, (bar,))))
    assert propagate_screened(model, two, *args, rk4_step, False) is None
