"""nhplan.dynamics.integrators: orders of convergence, the exact arc, batching and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nhplan import InputError
from nhplan.dynamics import (
    INTEGRATORS,
    KinematicCar,
    SecondOrderCar,
    exact_arc,
    get_integrator,
    integrate,
)
from nhplan.geometry import wrap_angle

KIN = KinematicCar(wheelbase=2.5, max_steer=0.6, v_min=-2.0, v_max=3.0)
SEC = SecondOrderCar(2.5, 0.6, -2.0, 3.0, max_accel=2.0, max_steer_rate=0.5)
T = 2.0
X0 = np.array([1.0, -2.0, 0.3])
U = np.array([1.5, 0.45])
S0 = np.array([1.0, -2.0, 0.3, 1.0, 0.1])
SU = np.array([0.5, -0.1])  # v 1 -> 2, steer 0.1 -> -0.1: never at a limit


def state_error(a: np.ndarray, b: np.ndarray) -> float:
    d = np.asarray(a - b, dtype=float).copy()
    d[..., 2] = wrap_angle(d[..., 2])
    return float(np.max(np.abs(d)))


def slope(dts: list[float], errors: list[float]) -> float:
    return float(np.polyfit(np.log(dts), np.log(errors), 1)[0])


def exact_final() -> np.ndarray:
    return exact_arc(X0, U[0], U[1], KIN.wheelbase, T)


@pytest.mark.parametrize(
    ("method", "order", "dts"),
    [
        ("euler", 1, [0.2, 0.1, 0.05, 0.025, 0.0125]),
        ("rk4", 4, [0.4, 0.2, 0.1, 0.05, 0.025]),
    ],
)
def test_global_error_order_on_the_kinematic_car(
    method: str, order: int, dts: list[float]
) -> None:
    ref = exact_final()
    errs = [state_error(integrate(KIN, X0, U, T, dt, method).final, ref) for dt in dts]
    assert all(e > 1e-13 for e in errs)  # above rounding, so the slope means something
    assert slope(dts, errs) == pytest.approx(order, abs=0.3)


@pytest.mark.parametrize(
    ("method", "order"),
    [("euler", 1), ("semi_implicit_euler", 1), ("verlet", 2), ("rk4", 4)],
)
def test_global_error_order_on_the_second_order_car(method: str, order: int) -> None:
    ref = integrate(SEC, S0, SU, T, T / 4000, "rk4").final
    dts = [0.2, 0.1, 0.05, 0.025] if order < 4 else [0.4, 0.2, 0.1, 0.05]
    errs = [state_error(integrate(SEC, S0, SU, T, dt, method).final, ref) for dt in dts]
    assert slope(dts, errs) == pytest.approx(order, abs=0.3)


def test_exact_arc_matches_fine_rk4() -> None:
    fine = integrate(KIN, X0, U, T, 1e-3, "rk4").final
    assert state_error(fine, exact_final()) < 1e-9
    stepped = integrate(KIN, X0, U, T, 0.1, "exact").final
    assert state_error(stepped, exact_final()) < 1e-12
    rev = np.array([-1.2, -0.5])
    assert state_error(
        integrate(KIN, X0, rev, T, 1e-3, "rk4").final, exact_arc(X0, rev[0], rev[1], 2.5, T)
    ) < 1e-9


def test_exact_arc_straight_line_limit() -> None:
    straight = exact_arc(X0, 2.0, 0.0, 2.5, 1.5)
    expected = X0 + np.array([3.0 * math.cos(0.3), 3.0 * math.sin(0.3), 0.0])
    np.testing.assert_allclose(straight, expected, rtol=0, atol=1e-15)
    for steer in (1e-4, 1e-8, 1e-12, -1e-10):
        near = exact_arc(X0, 2.0, steer, 2.5, 1.5)
        fine = integrate(KIN, X0, [2.0, steer], 1.5, 1e-2, "rk4").final
        assert state_error(near, fine) < 1e-12
        assert state_error(near, straight) <= 3.0 * 3.0 * abs(steer) / 2.5


def test_exact_arc_quarter_circle() -> None:
    L = 2.5
    steer = math.atan(L / 4.0)  # radius 4
    p = exact_arc([0.0, 0.0, 0.0], 2.0, steer, L, 4.0 * (math.pi / 2) / 2.0)
    np.testing.assert_allclose(p, [4.0, 4.0, math.pi / 2], atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(yaw=st.floats(-4, 4), v=st.floats(-2.0, 3.0), steer=st.floats(-0.6, 0.6),
       dt=st.floats(1e-3, 3.0))
def test_exact_arc_chord_and_heading(yaw: float, v: float, steer: float, dt: float) -> None:
    p = exact_arc([0.0, 0.0, yaw], v, steer, 2.5, dt)
    assert math.hypot(p[0], p[1]) <= abs(v) * dt + 1e-12  # a chord is no longer than its arc
    assert p[2] - yaw == pytest.approx(v * dt * math.tan(steer) / 2.5, abs=1e-12)
    # two half steps compose to one step (the flow property)
    half = exact_arc(exact_arc([0.0, 0.0, yaw], v, steer, 2.5, dt / 2), v, steer, 2.5, dt / 2)
    np.testing.assert_allclose(half, p, atol=1e-12)


@pytest.mark.parametrize("method", sorted(INTEGRATORS))
def test_batched_steps_equal_single_steps(method: str) -> None:
    model = KIN if method in ("euler", "rk4", "exact") else SEC
    n = len(model.state_names)
    rng = np.random.default_rng(11)
    x = rng.uniform(-1, 1, (9, n))
    x[:, 3:] = rng.uniform(model.state_low[3:], model.state_high[3:], (9, n - 3))
    u = rng.uniform(model.low, model.high, (9, 2))
    step = get_integrator(method)
    batch = step(model, x, u, 0.1)
    per_row_dt = step(model, x, u, np.full(9, 0.1))
    np.testing.assert_array_equal(batch, per_row_dt)
    for i in range(9):
        np.testing.assert_allclose(batch[i], step(model, x[i], u[i], 0.1), rtol=0, atol=1e-15)
    shared = step(model, x, u[0], 0.1)
    for i in range(9):
        np.testing.assert_allclose(shared[i], step(model, x[i], u[0], 0.1), rtol=0, atol=1e-15)
    tr = integrate(model, x, u, 1.0, 0.1, method if method != "exact" else "exact")
    for i in range(0, 9, 4):
        one = integrate(model, x[i], u[i], 1.0, 0.1, method)
        np.testing.assert_allclose(tr.states[:, i], one.states, rtol=0, atol=1e-14)


def test_integrate_times_and_wrapping() -> None:
    tr = integrate(KIN, [0.0, 0.0, 3.0], [3.0, 0.6], 1.0, 0.3, "exact")
    np.testing.assert_allclose(tr.times, [0.0, 0.3, 0.6, 0.9, 1.0])
    assert tr.states.shape == (5, 3)
    assert np.all((tr.states[:, 2] >= -math.pi) & (tr.states[:, 2] < math.pi))
    assert tr.state_names == ("x", "y", "yaw")


def test_second_order_car_saturates_at_its_limits() -> None:
    tr = integrate(SEC, [0.0, 0.0, 0.0, 2.5, 0.5], [2.0, 0.5], 3.0, 0.05, "verlet")
    assert np.max(tr.states[:, 3]) == 3.0 and np.max(tr.states[:, 4]) == 0.6
    assert tr.final[3] == 3.0 and tr.final[4] == 0.6


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"dt": 0.0}, "dt"),
        ({"dt": -0.1}, "dt"),
        ({"dt": math.nan}, "dt"),
        ({"dt": 1e-9}, "dt"),  # 2e9 steps
        ({"duration": 0.0}, "duration"),
        ({"duration": -1.0}, "duration"),
        ({"method": "rk45"}, "method"),
        ({"method": "verlet"}, "method"),  # needs rate states
        ({"method": "semi_implicit_euler"}, "method"),
        ({"u": [5.0, 0.0]}, "u"),
        ({"u": [1.0]}, "u"),
        ({"x0": [0.0, 0.0]}, "x0"),
        ({"x0": [0.0, math.inf, 0.0]}, "x0"),
    ],
)
def test_integrate_bad_input_names_the_field(kwargs: dict[str, object], field: str) -> None:
    args: dict[str, object] = {
        "x0": [0.0, 0.0, 0.0], "u": [1.0, 0.0], "duration": 2.0, "dt": 0.1, "method": "rk4"
    }
    args.update(kwargs)
    with pytest.raises(InputError) as e:
        integrate(KIN, **args)  # type: ignore[arg-type]
    assert e.value.field == field


def test_exact_refuses_the_second_order_car() -> None:
    with pytest.raises(InputError, match="KinematicCar") as e:
        integrate(SEC, S0, SU, 1.0, 0.1, "exact")
    assert e.value.field == "method"


def test_unknown_integrator_is_one_line() -> None:
    with pytest.raises(InputError) as e:
        get_integrator("leapfrog")
    msg = str(e.value)
    assert msg.startswith("field 'method': unknown integrator 'leapfrog'") and "\n" not in msg
    with pytest.raises(InputError):
        get_integrator(None)  # type: ignore[arg-type]
