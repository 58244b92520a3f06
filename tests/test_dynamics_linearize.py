"""nhplan.dynamics.linearize: analytic Jacobians against central differences; discretization."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from nhplan import InputError
from nhplan.dynamics import (
    KinematicCar,
    SecondOrderCar,
    discretize,
    finite_difference_jacobians,
    integrate,
    linearize,
)

KIN = KinematicCar(wheelbase=2.5, max_steer=0.6, v_min=-2.0, v_max=3.0)
SEC = SecondOrderCar(2.5, 0.6, -2.0, 3.0, max_accel=2.0, max_steer_rate=0.5)


def samples(model: KinematicCar | SecondOrderCar, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(5)
    k = len(model.state_names)
    x = rng.uniform(-5, 5, (n, k))
    x[:, 2] = rng.uniform(-math.pi, math.pi, n)
    if k > 3:
        x[:, 3:] = rng.uniform(model.state_low[3:], model.state_high[3:], (n, k - 3))
    return x, rng.uniform(model.low, model.high, (n, len(model.control_names)))


@pytest.mark.parametrize("model", [KIN, SEC], ids=["kinematic", "second_order"])
def test_analytic_jacobians_match_central_differences(
    model: KinematicCar | SecondOrderCar,
) -> None:
    x, u = samples(model, 50)
    A, B = linearize(model, x, u)
    Af, Bf = linearize(model, x, u, method="finite_difference")
    assert A.shape == (50, len(model.state_names), len(model.state_names))
    assert B.shape == (50, len(model.state_names), 2)
    np.testing.assert_allclose(A, Af, rtol=0, atol=1e-6)
    np.testing.assert_allclose(B, Bf, rtol=0, atol=1e-6)
    for i in (0, 17):  # batched equals single
        a1, b1 = linearize(model, x[i], u[i])
        np.testing.assert_array_equal(a1, A[i])
        np.testing.assert_array_equal(b1, B[i])


class Pendulum:
    """A model without analytic Jacobians: linearize falls back to finite differences."""

    state_names = ("theta", "omega")
    control_names = ("torque",)
    n_config = 1
    low = np.array([-1.0])
    high = np.array([1.0])
    state_low = np.full(2, -np.inf)
    state_high = np.full(2, np.inf)
    max_speed = 1.0
    min_turning_radius = 1.0

    def __call__(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        return np.stack([x[..., 1], -np.sin(x[..., 0]) + u[..., 0]], axis=-1)

    def saturate(self, x: np.ndarray) -> np.ndarray:
        return x


def test_finite_difference_fallback_for_models_without_jacobians() -> None:
    A, B = linearize(Pendulum(), [0.3, 0.0], [0.0])  # type: ignore[arg-type]
    np.testing.assert_allclose(A, [[0.0, 1.0], [-math.cos(0.3), 0.0]], atol=1e-9)
    np.testing.assert_allclose(B, [[0.0], [1.0]], atol=1e-9)
    with pytest.raises(InputError) as e:
        linearize(Pendulum(), [0.3, 0.0], [0.0], method="analytic")  # type: ignore[arg-type]
    assert e.value.field == "method"


def test_bad_methods_and_eps() -> None:
    with pytest.raises(InputError) as e:
        linearize(KIN, [0.0, 0.0, 0.0], [1.0, 0.0], method="complex_step")
    assert e.value.field == "method"
    with pytest.raises(InputError) as e:
        finite_difference_jacobians(KIN, [0.0, 0.0, 0.0], [1.0, 0.0], eps=0.0)
    assert e.value.field == "eps"


def test_zoh_matches_the_block_exponential_and_tends_to_euler() -> None:
    x, u = samples(SEC, 4)
    A, B = linearize(SEC, x, u)
    Ad, Bd = discretize(A, B, 0.1)
    for i in range(4):
        n, m = 5, 2
        big = np.zeros((n + m, n + m))
        big[:n, :n], big[:n, n:] = A[i] * 0.1, B[i] * 0.1
        e = scipy.linalg.expm(big)
        np.testing.assert_allclose(Ad[i], e[:n, :n], atol=1e-14)
        np.testing.assert_allclose(Bd[i], e[:n, n:], atol=1e-14)
    Ae, Be = discretize(A, B, 1e-4, method="euler")
    Az, Bz = discretize(A, B, 1e-4)
    np.testing.assert_allclose(Ae, Az, atol=1e-7)
    np.testing.assert_allclose(Be, Bz, atol=1e-7)


def test_zoh_predicts_a_small_perturbation() -> None:
    """The discrete linear model predicts the nonlinear step of a nearby state and control."""
    x0 = np.array([1.0, 2.0, 0.4, 1.5, 0.2])
    u0 = np.array([0.3, 0.05])
    dx = np.array([1e-4, -2e-4, 1e-4, 1e-4, -1e-4])
    du = np.array([1e-4, 1e-4])
    A, B = linearize(SEC, x0, u0)
    Ad, Bd = discretize(A, B, 0.05)
    # around a non-equilibrium point the linearization predicts the deviation of trajectories
    base = integrate(SEC, x0, u0, 0.05, 1e-3, "rk4").final
    moved = integrate(SEC, x0 + dx, u0 + du, 0.05, 1e-3, "rk4").final
    np.testing.assert_allclose(moved - base, Ad @ dx + Bd @ du, atol=5e-7)


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (([[0.0, 1.0]], [[1.0]], 0.1), "A"),
        (([[0.0]], [[1.0], [1.0]], 0.1), "B"),
        (([[0.0]], [[1.0]], 0.0), "dt"),
        (([[math.nan]], [[1.0]], 0.1), "A"),
    ],
)
def test_discretize_bad_input(args: tuple[object, object, float], field: str) -> None:
    with pytest.raises(InputError) as e:
        discretize(*args)  # type: ignore[arg-type]
    assert e.value.field == field
