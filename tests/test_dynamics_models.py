"""nhplan.dynamics.models: parameters, bounds, bad input, batching and the no-slip property."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nhplan import InputError, vehicle
from nhplan.dynamics import (
    DifferentiableModel,
    DynamicsModel,
    KinematicCar,
    SecondOrderCar,
    check_controls,
    check_states,
)

KIN = KinematicCar(wheelbase=2.5, max_steer=0.6, v_min=-2.0, v_max=3.0)
SEC = SecondOrderCar(2.5, 0.6, -2.0, 3.0, max_accel=2.0, max_steer_rate=0.5)


def test_both_models_satisfy_the_protocols() -> None:
    for m in (KIN, SEC):
        assert isinstance(m, DynamicsModel)
        assert isinstance(m, DifferentiableModel)
        assert m.low.shape == m.high.shape == (len(m.control_names),)
        assert np.all(m.low < m.high)
        assert m.state_names[: m.n_config] == ("x", "y", "yaw")


def test_for_car_takes_wheelbase_and_steering_limit() -> None:
    car = vehicle("car")
    fwd = KinematicCar.for_car(car)
    assert (fwd.wheelbase, fwd.max_steer, fwd.v_min, fwd.v_max) == (
        car.wheelbase, car.max_steer, 0.0, car.max_speed)
    rev = KinematicCar.for_car(car, v_max=4.0, reverse=True)
    assert (rev.v_min, rev.v_max) == (-4.0, 4.0)
    assert rev.min_turning_radius == pytest.approx(car.min_turning_radius)
    sec = SecondOrderCar.for_car(car, max_accel=1.0, max_steer_rate=0.3, reverse=True)
    assert sec.state_low[3] == -car.max_speed and sec.state_high[4] == car.max_steer
    with pytest.raises(InputError) as e:
        KinematicCar.for_car(car, v_max=-1.0)
    assert e.value.field == "v_max"


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"v_min": 2.0, "v_max": 1.0}, "v_min"),  # inverted
        ({"v_min": 1.0, "v_max": 1.0}, "v_min"),  # empty
        ({"v_max": 0.0, "v_min": -1.0}, "v_max"),
        ({"wheelbase": 0.0}, "wheelbase"),
        ({"wheelbase": math.nan}, "wheelbase"),
        ({"wheelbase": "long"}, "wheelbase"),
        ({"max_steer": math.pi / 2}, "max_steer"),
        ({"max_steer": -0.1}, "max_steer"),
        ({"v_max": math.inf}, "v_max"),
        ({"v_min": -math.inf}, "v_min"),
    ],
)
def test_bad_parameters_name_the_field(kwargs: dict[str, object], field: str) -> None:
    base: dict[str, object] = {"wheelbase": 2.0, "max_steer": 0.5, "v_min": 0.0, "v_max": 2.0}
    with pytest.raises(InputError) as e:
        KinematicCar(**{**base, **kwargs})  # type: ignore[arg-type]
    assert e.value.field == field
    assert "\n" not in str(e.value) and field in str(e.value)
    with pytest.raises(InputError) as e2:
        SecondOrderCar(**{**base, "max_accel": 1.0, "max_steer_rate": 1.0, **kwargs})  # type: ignore[arg-type]
    assert e2.value.field == field


@pytest.mark.parametrize("field", ["max_accel", "max_steer_rate"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan])
def test_bad_rate_limits(field: str, value: float) -> None:
    kw = {"max_accel": 1.0, "max_steer_rate": 1.0, field: value}
    with pytest.raises(InputError) as e:
        SecondOrderCar(2.0, 0.5, 0.0, 2.0, **kw)
    assert e.value.field == field


def test_parameters_are_frozen() -> None:
    with pytest.raises(AttributeError):
        KIN.wheelbase = 3.0  # type: ignore[misc]


def test_check_controls_and_states() -> None:
    with pytest.raises(InputError, match="'steer' outside") as e:
        check_controls(KIN, [[1.0, 0.0], [1.0, 0.7]], "controls")
    assert e.value.field == "controls"
    with pytest.raises(InputError, match="expected shape"):
        check_controls(KIN, [1.0, 0.0, 0.0])
    with pytest.raises(InputError, match="NaN"):
        check_controls(KIN, [math.nan, 0.0])
    with pytest.raises(InputError, match="empty"):
        check_controls(KIN, np.zeros((0, 2)))
    with pytest.raises(InputError, match="'v' outside") as e:
        check_states(SEC, [0.0, 0.0, 0.0, 3.5, 0.0])
    assert e.value.field == "x0"
    check_states(KIN, [1e9, -1e9, 100.0])  # the kinematic car has no state limits


def test_saturation_clips_speed_and_steer_only() -> None:
    x = np.array([[1.0, 2.0, 9.0, 4.0, -1.0], [1.0, 2.0, 0.1, -3.0, 0.3]])
    out = SEC.saturate(x)
    assert out.tolist() == [[1.0, 2.0, 9.0, 3.0, -0.6], [1.0, 2.0, 0.1, -2.0, 0.3]]
    assert x[0, 3] == 4.0  # a new array
    assert KIN.saturate(x[:, :3]) is not None


def test_batched_calls_equal_single_calls() -> None:
    rng = np.random.default_rng(3)
    for m in (KIN, SEC):
        n = len(m.state_names)
        x = rng.uniform(-1, 1, (7, n))
        u = rng.uniform(m.low, m.high, (7, 2))
        batch = m(x, u)
        assert batch.shape == (7, n)
        for i in range(7):
            np.testing.assert_array_equal(batch[i], m(x[i], u[i]))
        shared = m(x, u[0])  # one control for every state
        for i in range(7):
            np.testing.assert_array_equal(shared[i], m(x[i], u[0]))
        grid = m(x[:, None, :], u[None, :, :])  # every state with every control
        assert grid.shape == (7, 7, n)
        np.testing.assert_array_equal(grid[2, 5], m(x[2], u[5]))


finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(x=finite, y=finite, yaw=st.floats(-10, 10), v=st.floats(-2.0, 3.0),
       steer=st.floats(-0.6, 0.6))
def test_kinematic_car_moves_at_speed_v_without_sideways_slip(
    x: float, y: float, yaw: float, v: float, steer: float
) -> None:
    dx, dy, dyaw = KIN([x, y, yaw], [v, steer])
    assert math.hypot(dx, dy) == pytest.approx(abs(v), abs=1e-12)
    assert dx * math.sin(yaw) - dy * math.cos(yaw) == pytest.approx(0.0, abs=1e-12)
    assert abs(dyaw) <= abs(v) / KIN.min_turning_radius + 1e-12


@settings(max_examples=200, deadline=None)
@given(yaw=st.floats(-10, 10), v=st.floats(-2.0, 3.0), steer=st.floats(-0.6, 0.6),
       a=st.floats(-2.0, 2.0), r=st.floats(-0.5, 0.5))
def test_second_order_car_has_no_sideways_slip(
    yaw: float, v: float, steer: float, a: float, r: float
) -> None:
    dx, dy, _, dv, dsteer = SEC([0.0, 0.0, yaw, v, steer], [a, r])
    assert math.hypot(dx, dy) == pytest.approx(abs(v), abs=1e-12)
    assert dx * math.sin(yaw) - dy * math.cos(yaw) == pytest.approx(0.0, abs=1e-12)
    assert (dv, dsteer) == (a, r)


def test_importing_dynamics_loads_no_compiler_or_adapter() -> None:
    code = (
        "import sys, nhplan.dynamics; "
        "print(','.join(m for m in ('numba', 'ompl', 'fcl', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
