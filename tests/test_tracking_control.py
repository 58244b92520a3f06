"""Control theory checks: LQR closed-loop eigenvalues, PID tuning on a step response, each
controller forward and in reverse, and MPC honouring its steering limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nhplan import Trajectory, vehicle
from nhplan.dynamics import linearize
from nhplan.errors import InputError
from nhplan.tracking import (
    CONTROLLERS,
    LQR,
    MPC,
    PID,
    Observation,
    PathErrorModel,
    Segment,
    SimulationConfig,
    make_controller,
    simulate,
)


@pytest.mark.parametrize("speed", [0.3, 1.0, 2.0, 5.0])
@pytest.mark.parametrize("dt", [0.02, 0.05, 0.1])
def test_lqr_closed_loop_eigenvalues_lie_inside_the_unit_circle(speed: float, dt: float) -> None:
    lqr = LQR()
    Ad, _ = lqr.discrete_model(speed, dt, 2.7)
    assert np.max(np.abs(np.linalg.eigvals(Ad))) >= 1.0 - 1e-12  # open loop: not stable
    eig = lqr.closed_loop_eigenvalues(speed, dt, 2.7)
    assert np.max(np.abs(eig)) < 1.0


def test_path_error_model_linearization_matches_finite_differences() -> None:
    m = PathErrorModel(speed=1.5, curvature=0.2, wheelbase=2.7, max_steer=0.6)
    A, B = linearize(m, [0.05, 0.02], [0.4], method="analytic")
    An, Bn = linearize(m, [0.05, 0.02], [0.4], method="finite_difference")
    assert np.allclose(A, An, atol=1e-7) and np.allclose(B, Bn, atol=1e-7)


def _step_response(kp: float, kd: float, ki: float = 0.0) -> tuple[float, float]:
    """The lecture's 1D point mass (m = 1) driven to q* = 1 by PID force: rise time (10% to
    90%) and overshoot (fraction above 1)."""
    pid = PID(kp=kp, ki=ki, kd=kd, limit=100.0)
    dt, q, qd = 0.001, 0.0, 0.0
    qs = []
    for _ in range(int(10.0 / dt)):
        u = pid.update(1.0 - q, dt, derivative=-qd)
        qd += u * dt
        q += qd * dt
        qs.append(q)
    arr = np.array(qs)
    t10 = np.argmax(arr >= 0.1) * dt
    t90 = np.argmax(arr >= 0.9) * dt
    return t90 - t10, max(float(arr.max()) - 1.0, 0.0)


def test_pid_tuning_follows_the_lecture() -> None:
    rise_lo, over_lo = _step_response(kp=4.0, kd=2.0)
    rise_hi, over_hi = _step_response(kp=16.0, kd=2.0)
    assert rise_hi < rise_lo          # raising Kp shortens the rise time
    assert over_hi > over_lo          # ... and raises the overshoot
    _, over_damped = _step_response(kp=16.0, kd=6.0)
    assert over_damped < over_hi      # Kd lowers the overshoot


def test_pid_anti_windup_holds_the_integral_while_saturated() -> None:
    pid = PID(kp=1.0, ki=1.0, limit=0.5)
    for _ in range(100):
        assert pid.update(2.0, 0.1) == 0.5
    assert pid.integral == 0.0
    free = PID(kp=1.0, ki=1.0)
    for _ in range(100):
        free.update(2.0, 0.1)
    assert free.integral == pytest.approx(20.0)


def _there_and_back() -> Trajectory:
    th = np.linspace(0, 1.0, 120)
    out = Trajectory.of(np.stack([6 * np.sin(th), 6 - 6 * np.cos(th), th], 1))
    return Trajectory.join([out, out.reversed()])


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_every_controller_drives_forward_and_reverses_at_the_cusp(name: str) -> None:
    path = _there_and_back()
    cfg = SimulationConfig(offset=(0.0, 0.2, math.radians(3)), delay=0.05, seed=3)
    r = simulate(path, vehicle("car"), make_controller(name), cfg)
    m = r.metrics
    assert m["completed"]
    assert set(r.segment.tolist()) == {0, 1}
    assert np.all(r.speeds[r.segment == 1] <= 0.05)       # reverse on the second segment
    assert np.min(r.speeds[r.segment == 1]) < -0.3
    assert m["final_position_error"] < 0.15
    assert math.degrees(m["final_heading_error"]) < 3.0
    assert np.all(np.abs(r.steers) <= vehicle("car").max_steer + 1e-12)
    rate = np.abs(np.diff(r.steers)) / 0.05
    assert np.all(rate <= cfg.max_steer_rate + 1e-9)


def test_mpc_respects_steering_and_rate_limits_in_its_plan() -> None:
    seg = Segment(np.array([[x, 0.0, 0.0] for x in np.linspace(0, 10, 201)]), 1, np.ones(201))
    mpc = MPC()
    obs = Observation.at(seg, 1.0, 1.5, 0.0, speed=1.0, steer=0.0, max_steer=0.5,
                         max_steer_rate=0.4)
    steer = mpc.steer(obs)
    assert mpc.last_status == "solved"
    assert steer == pytest.approx(-0.4 * obs.dt, abs=1e-4)   # turning right, at the rate limit


def test_seeded_noise_is_repeatable() -> None:
    path = _there_and_back()
    cfg = SimulationConfig(noise=0.02, seed=7, delay=0.05)
    a = simulate(path, vehicle("car"), make_controller("lqr"), cfg)
    b = simulate(path, vehicle("car"), make_controller("lqr"), cfg)
    assert np.array_equal(a.states, b.states)


def test_second_order_car_tracks_too() -> None:
    path = _there_and_back()
    cfg = SimulationConfig(model="second_order", offset=(0.0, 0.2, 0.0), delay=0.05)
    r = simulate(path, vehicle("car"), make_controller("mpc"), cfg)
    assert r.metrics["completed"] and r.metrics["final_position_error"] < 0.15


def test_mpc_sets_its_wheels_at_standstill_and_is_rate_limited_once_moving() -> None:
    seg = Segment(np.array([[x, 0.0, 0.0] for x in np.linspace(0, 10, 201)]), 1, np.ones(201))
    standing = MPC().steer(Observation.at(seg, 1.0, 0.3, 0.0, speed=0.0, steer=0.0))
    moving = MPC().steer(Observation.at(seg, 1.0, 0.3, 0.0, speed=1.0, steer=0.0))
    # standing, the wheels may turn before the car moves: it asks for far more than one
    # period of steering rate (an S-curve starts at full lock); moving, it cannot
    assert standing < -0.3
    assert moving == pytest.approx(-1.0 * 0.05, abs=1e-4)


def test_the_car_returns_from_an_offset_at_the_recovery_speed() -> None:
    path = Trajectory.of([[x, 0.0, 0.0] for x in np.linspace(0.0, 20.0, 401)])
    cfg = SimulationConfig(offset=(0.0, 0.3, 0.0), recover_speed=0.4, recover_error=0.05)
    r = simulate(path, vehicle("car"), make_controller("mpc"), cfg)
    far = np.abs(r.cross_track) > 0.1   # the commanded speed follows the error a step later
    assert far.any() and np.max(np.abs(r.speeds[far])) <= 0.4 + 1e-9
    assert np.max(np.abs(r.speeds)) > 1.0  # and the profile's speed once back on the path
    free = simulate(path, vehicle("car"), make_controller("mpc"),
                    SimulationConfig(offset=(0.0, 0.3, 0.0), recover_speed=None))
    assert np.max(np.abs(free.speeds[np.abs(free.cross_track) > 0.1])) > 0.5
    with pytest.raises(InputError, match="recover_speed"):
        SimulationConfig(recover_speed=0.0)
