"""propagate_while_valid against the real CollisionChecker on a shipped map."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

import nhplan
from nhplan import Car, CollisionChecker, InputError, World
from nhplan.collision import rectangle_motion_margin
from nhplan.dynamics import (
    KinematicCar,
    SecondOrderCar,
    StateValidityChecker,
    exact_arc,
    integrate,
    max_step_length,
    propagate_while_valid,
)


@pytest.fixture(scope="module")
def maze(maps_dir: Path) -> tuple[World, Car]:
    world = nhplan.load_world(maps_dir / "maze.yaml")
    assert isinstance(world.vehicle, Car)
    return world, world.vehicle


def shapely_free(world: World, car: Car, states: np.ndarray, grow: float = 0.0) -> np.ndarray:
    """Independent of FCL: the footprint (grown by ``grow``) inside bounds, off obstacles."""
    fp = car.footprint
    xs = np.array([fp.xmin - grow, fp.xmax + grow, fp.xmax + grow, fp.xmin - grow])
    ys = np.array([fp.ymin - grow, fp.ymin - grow, fp.ymax + grow, fp.ymax + grow])
    c, s = np.cos(states[:, 2:3]), np.sin(states[:, 2:3])
    px = states[:, 0:1] + c * xs - s * ys
    py = states[:, 1:2] + s * xs + c * ys
    polys = shapely.polygons(np.stack([px, py], axis=-1))
    b = world.bounds
    inside = shapely.box(b.xmin, b.ymin, b.xmax, b.ymax)
    obstacles = shapely.union_all(np.array(world.obstacles, dtype=object))
    return np.asarray(shapely.covered_by(polys, inside) & ~shapely.intersects(polys, obstacles))


def random_controls(model: KinematicCar | SecondOrderCar, n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(model.low, model.high, (n, 2))


def test_the_collision_checker_satisfies_the_protocol(maze: tuple[World, Car]) -> None:
    world, car = maze
    assert isinstance(CollisionChecker(world, car), StateValidityChecker)


def test_valid_prefix_is_free_and_the_next_step_collides(maze: tuple[World, Car]) -> None:
    world, car = maze
    checker = CollisionChecker(world, car)
    model = KinematicCar.for_car(car, v_max=3.0, reverse=True)
    u = random_controls(model, 64, 1)
    start = np.asarray(world.start.as_array())
    out = propagate_while_valid(model, start, u, 12.0, 0.1, "exact", checker, record=True)
    assert out.states is not None
    assert 0 < out.completed.sum() < 64  # some controls hit a wall, some do not
    assert np.all(out.last_valid >= 0)
    for i in range(64):
        k = int(out.last_valid[i])
        prefix = out.states[: k + 1, i]
        assert not np.any(np.isnan(prefix))
        assert np.all(np.isnan(out.states[k + 1 :, i]))
        assert shapely_free(world, car, prefix).all()
        assert checker.is_valid(prefix).all()
        np.testing.assert_array_equal(out.final_states[i], prefix[-1])
        alone = integrate(model, start, u[i], 12.0, 0.1, "exact").states
        np.testing.assert_allclose(prefix, alone[: k + 1], atol=1e-12)
        if out.completed[i]:
            assert k == out.steps[i] == 120 and out.final_times[i] == pytest.approx(12.0)
        else:
            assert not checker.is_valid(alone[k + 1 : k + 2])[0]
            assert not shapely_free(world, car, alone[k + 1 : k + 2])[0]
            assert out.final_times[i] == pytest.approx(0.1 * k)


def test_inflated_checker_makes_the_motion_between_steps_free(maze: tuple[World, Car]) -> None:
    world, car = maze
    model = KinematicCar.for_car(car, v_max=3.0, reverse=True)
    dt = 0.1
    step = max_step_length(model, dt)
    margin = rectangle_motion_margin(car.footprint, model.min_turning_radius, step)
    checker = CollisionChecker(world, car, margin=margin)
    u = random_controls(model, 64, 2)
    start = np.asarray(world.start.as_array())
    out = propagate_while_valid(
        model, start, u, 12.0, dt, "exact", checker, max_step=step, record=True
    )
    assert out.states is not None
    fine = np.linspace(0.0, dt, 21)[1:]
    for i in range(64):
        k = int(out.last_valid[i])
        poses = out.states[:k, i]  # every step that has a valid successor
        between = exact_arc(
            poses[:, None, :], u[i, 0], u[i, 1], model.wheelbase, fine[None, :]
        ).reshape(-1, 3)
        if len(between):
            assert shapely_free(world, car, between).all()
    with pytest.raises(InputError) as e:
        propagate_while_valid(model, start, u, 12.0, 2 * dt, "exact", checker, max_step=step)
    assert e.value.field == "dt"


def test_second_order_car_and_per_control_durations(maze: tuple[World, Car]) -> None:
    world, car = maze
    checker = CollisionChecker(world, car)
    model = SecondOrderCar.for_car(car, max_accel=1.5, max_steer_rate=0.4, v_max=3.0,
                                   reverse=True)
    u = random_controls(model, 32, 3)
    x0 = np.array([*world.start.as_array(), 1.0, 0.0])
    durations = np.linspace(0.55, 14.0, 32)
    out = propagate_while_valid(model, x0, u, durations, 0.1, "verlet", checker, record=True)
    assert out.states is not None
    np.testing.assert_array_equal(out.steps, np.ceil(durations / 0.1 - 1e-9).astype(int))
    for i in range(32):
        alone = integrate(model, x0, u[i], float(durations[i]), 0.1, "verlet")
        k = int(out.last_valid[i])
        np.testing.assert_allclose(out.states[: k + 1, i], alone.states[: k + 1], atol=1e-12)
        assert out.final_times[i] == pytest.approx(alone.times[k])
        if out.completed[i]:
            np.testing.assert_allclose(out.final_states[i], alone.final, atol=1e-12)
        else:
            assert not checker.is_valid(alone.states[k + 1, :3])[0]


@pytest.mark.parametrize("method", ["rk4", "exact"])
@pytest.mark.parametrize("chunk", [1, 3, 50, 1000])
def test_chunk_size_never_changes_the_answer(
    maze: tuple[World, Car], chunk: int, method: str
) -> None:
    world, car = maze
    checker = CollisionChecker(world, car)
    model = KinematicCar.for_car(car, v_max=3.0, reverse=True)
    u = random_controls(model, 40, 4)
    start = np.asarray(world.start.as_array())
    ref = propagate_while_valid(model, start, u, 10.0, 0.1, method, checker)
    out = propagate_while_valid(model, start, u, 10.0, 0.1, method, checker, chunk=chunk)
    np.testing.assert_array_equal(out.last_valid, ref.last_valid)
    np.testing.assert_allclose(out.final_states, ref.final_states, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(out.completed, ref.completed)
    singles = [
        propagate_while_valid(model, start, u[i : i + 1], 10.0, 0.1, method, checker)
        for i in range(0, 40, 7)
    ]
    for j, i in enumerate(range(0, 40, 7)):
        assert singles[j].last_valid[0] == ref.last_valid[i]
        np.testing.assert_allclose(singles[j].final_states[0], ref.final_states[i], atol=1e-13)


def test_invalid_start_states_report_minus_one(maze: tuple[World, Car]) -> None:
    world, car = maze
    checker = CollisionChecker(world, car)
    model = KinematicCar.for_car(car)
    x0 = np.array([[4.0, 8.0, 0.0], [*world.start.as_array()]])  # the first sits on a wall
    out = propagate_while_valid(model, x0, [[1.0, 0.0], [1.0, 0.0]], 1.0, 0.1, "exact", checker,
                                record=True)
    assert out.last_valid.tolist()[0] == -1 and not out.completed[0]
    assert out.states is not None and np.all(np.isnan(out.states[:, 0]))
    np.testing.assert_array_equal(out.final_states[0], x0[0])
    assert out.final_times[0] == 0.0 and out.completed[1]


class CountingChecker:
    """Free where x < 5.003; counts the calls (one per chunk, not per state)."""

    def __init__(self) -> None:
        self.calls = 0

    def is_valid(self, states: np.ndarray) -> np.ndarray:
        self.calls += 1
        assert states.ndim == 2 and states.shape[1] == 3
        return np.asarray(states[:, 0] < 5.003)


def test_few_batched_checker_calls() -> None:
    model = KinematicCar(2.0, 0.5, 0.0, 2.0)
    checker = CountingChecker()
    u = np.column_stack([np.linspace(0.1, 2.0, 64), np.zeros(64)])
    out = propagate_while_valid(model, [0.0, 0.0, 0.0], u, 4.0, 0.01, "exact", checker)
    assert checker.calls <= 1 + math.ceil(400 / 16) + 1
    expect = np.minimum(400, np.ceil(5.003 / (u[:, 0] * 0.01)) - 1).astype(int)
    np.testing.assert_array_equal(out.last_valid, expect)
    assert np.all(out.final_states[:, 0] < 5.003)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"durations": []}, "durations"),
        ({"durations": 0.0}, "durations"),
        ({"durations": [1.0, -1.0]}, "durations"),
        ({"durations": [1.0, 2.0, 3.0]}, "durations"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -0.5}, "dt"),
        ({"method": "midpoint"}, "method"),
        ({"controls": [[9.0, 0.0], [1.0, 0.0]]}, "controls"),
        ({"controls": [1.0, 0.0]}, "controls"),
        ({"x0": [[0.0, 0.0, 0.0]] * 3}, "x0"),
        ({"max_step": 0.01}, "dt"),
    ],
)
def test_bad_input_names_the_field(kwargs: dict[str, object], field: str) -> None:
    model = KinematicCar(2.0, 0.5, 0.0, 2.0)
    args: dict[str, object] = {
        "x0": [0.0, 0.0, 0.0], "controls": [[1.0, 0.0], [2.0, 0.1]], "durations": 1.0,
        "dt": 0.1, "method": "exact", "checker": CountingChecker(),
    }
    args.update(kwargs)
    with pytest.raises(InputError) as e:
        propagate_while_valid(model, **args)  # type: ignore[arg-type]
    assert e.value.field == field


@pytest.mark.parametrize(
    ("kind", "method"),
    [("kinematic", "euler"), ("kinematic", "rk4"), ("second_order", "euler"),
     ("second_order", "rk4"), ("second_order", "semi_implicit_euler"),
     ("second_order", "verlet")],
)
def test_compiled_kernels_agree_with_the_numpy_integrators(
    maze: tuple[World, Car], kind: str, method: str
) -> None:
    world, car = maze
    checker = CollisionChecker(world, car)
    model: KinematicCar | SecondOrderCar
    if kind == "kinematic":
        model = KinematicCar.for_car(car, v_max=3.0, reverse=True)
        x0 = np.asarray(world.start.as_array())
    else:  # limits low enough that many controls saturate speed or steer
        model = SecondOrderCar.for_car(car, max_accel=2.0, max_steer_rate=0.6, v_max=2.0,
                                       reverse=True)
        x0 = np.array([*world.start.as_array(), 1.5, 0.3])
    u = random_controls(model, 48, 5)
    durations = np.random.default_rng(6).uniform(0.5, 12.0, 48)
    fast = propagate_while_valid(model, x0, u, durations, 0.1, method, checker, record=True)
    slow = propagate_while_valid(model, x0, u, durations, 0.1, method, checker, record=True,
                                 compiled=False)
    np.testing.assert_array_equal(fast.last_valid, slow.last_valid)
    np.testing.assert_array_equal(fast.completed, slow.completed)
    np.testing.assert_allclose(fast.final_states, slow.final_states, rtol=0, atol=1e-12)
    assert fast.states is not None and slow.states is not None
    np.testing.assert_allclose(fast.states, slow.states, rtol=0, atol=1e-12)
    if kind == "second_order":
        assert np.any(np.abs(slow.states[..., 3]) == 2.0)  # saturation was exercised


class ScalarChecker:
    """Answers one bool for the whole batch: a broken checker."""

    def is_valid(self, states: np.ndarray) -> np.ndarray:
        return np.asarray(True)


def test_a_checker_answering_the_wrong_shape_is_reported() -> None:
    model = KinematicCar(2.0, 0.5, 0.0, 2.0)
    with pytest.raises(InputError) as e:
        propagate_while_valid(model, [0.0, 0.0, 0.0], [[1.0, 0.0]], 1.0, 0.1, "exact",
                              ScalarChecker())
    assert e.value.field == "checker"


def test_exact_is_refused_for_the_second_order_car() -> None:
    model = SecondOrderCar(2.0, 0.5, 0.0, 2.0, max_accel=1.0, max_steer_rate=1.0)
    with pytest.raises(InputError) as e:
        propagate_while_valid(model, [0.0, 0.0, 0.0, 1.0, 0.0], [[0.5, 0.0]], 1.0, 0.1,
                              "exact", CountingChecker())
    assert e.value.field == "method"
