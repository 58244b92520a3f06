"""One-step integrators over batches, a registry by name, and :func:`integrate`.

Every integrator is a function ``step(model, x, u, dt) -> x_next`` over arrays: ``x (..., n)``,
``u (..., m)`` (leading axes broadcast: ``N`` states with one shared control or one control
each) and ``dt`` a float or an array ``(...)`` of per-row step lengths.  Steps are pure: they
neither wrap yaw nor saturate; :func:`integrate` and the propagators do both after each step.

======================  =====  =====================================================
name                    order  what
======================  =====  =====================================================
``euler``               1      explicit Euler ``x + dt f(x, u)``
``semi_implicit_euler`` 1      symplectic Euler: rates first, then the configuration
                               with the new rates (models with rate states only)
``verlet``              2      velocity Verlet (kick-drift-kick): half a rate step,
                               a midpoint configuration step, half a rate step
``rk4``                 4      classical Runge-Kutta
``exact``               exact  the kinematic car's arc for constant ``(v, steer)``
======================  =====  =====================================================

These numpy steps are the reference implementation, generic over any model.  Their cost at
``N = 64`` is call overhead (~50-100 us per RK4 step), so
:func:`~nhplan.dynamics.propagate_while_valid` integrates whole chunks of steps either in
closed form (``exact``) or with the numba kernels of :mod:`nhplan.dynamics._kernels` for the
two shipped cars; tests hold both to these results.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.dynamics.models import DynamicsModel, KinematicCar, check_controls, check_states
from nhplan.errors import InputError
from nhplan.geometry import finite_float, wrap_angle

__all__ = [
    "INTEGRATORS",
    "Integration",
    "Integrator",
    "euler_step",
    "exact_arc",
    "exact_flow",
    "exact_step",
    "get_integrator",
    "integrate",
    "rk4_step",
    "semi_implicit_euler_step",
    "verlet_step",
]

FloatArray = NDArray[np.float64]
#: Most steps :func:`integrate` takes in one call (a guard against ``dt`` typos).
MAX_STEPS = 10_000_000


class Integrator(Protocol):
    """``step(model, x, u, dt) -> x_next``; see the module documentation for shapes.

    Examples
    --------
    >>> step: Integrator = get_integrator("euler")
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> step(car, np.zeros(3), np.array([1.0, 0.0]), 0.1).tolist()
    [0.1, 0.0, 0.0]
    """

    def __call__(
        self, model: DynamicsModel, x: FloatArray, u: FloatArray, dt: float | FloatArray
    ) -> FloatArray: ...


def _col(dt: float | FloatArray) -> float | FloatArray:
    """``dt`` shaped to multiply ``(..., n)`` rows: a float, or ``(..., 1)``."""
    if isinstance(dt, np.ndarray) and dt.ndim > 0:
        return dt[..., None]
    return float(dt)


def euler_step(
    model: DynamicsModel, x: FloatArray, u: FloatArray, dt: float | FloatArray
) -> FloatArray:
    """Explicit Euler: ``x + dt f(x, u)`` (first order).

    Examples
    --------
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> euler_step(car, np.zeros((2, 3)), np.array([1.0, 0.0]), 0.5).tolist()
    [[0.5, 0.0, 0.0], [0.5, 0.0, 0.0]]
    """
    return x + _col(dt) * model(x, u)


def rk4_step(
    model: DynamicsModel, x: FloatArray, u: FloatArray, dt: float | FloatArray
) -> FloatArray:
    """Classical fourth-order Runge-Kutta with ``u`` held over the step.

    Examples
    --------
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> rk4_step(car, np.zeros(3), np.array([2.0, 0.0]), 0.25).tolist()
    [0.5, 0.0, 0.0]
    """
    h = _col(dt)
    k1 = model(x, u)
    k2 = model(x + 0.5 * h * k1, u)
    k3 = model(x + 0.5 * h * k2, u)
    k4 = model(x + h * k3, u)
    return x + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)


def _cat(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a (..., i)`` and ``b (..., j)`` side by side, leading axes broadcast."""
    lead = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    return np.concatenate(
        [np.broadcast_to(a, (*lead, a.shape[-1])), np.broadcast_to(b, (*lead, b.shape[-1]))],
        axis=-1,
    )


def _split(model: DynamicsModel, x: FloatArray, name: str) -> int:
    c = model.n_config
    if c >= x.shape[-1]:
        raise InputError(
            f"'{name}' needs a model with rate states after the configuration (such as "
            "SecondOrderCar); use 'rk4' or 'exact'",
            field="method",
        )
    return c


def semi_implicit_euler_step(
    model: DynamicsModel, x: FloatArray, u: FloatArray, dt: float | FloatArray
) -> FloatArray:
    """Symplectic (semi-implicit) Euler for a model with rate states (first order).

    The rate states (after ``n_config``) take an Euler step first; the configuration then
    moves with the *new* rates: ``w1 = w + dt f_w(x, u)``, ``p1 = p + dt f_p((p, w1), u)``.

    Examples
    --------
    >>> from nhplan.dynamics import SecondOrderCar
    >>> car = SecondOrderCar(2.0, 0.5, 0.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
    >>> semi_implicit_euler_step(car, np.array([0, 0, 0, 1.0, 0]), np.array([2.0, 0]), 0.5).tolist()
    [1.0, 0.0, 0.0, 2.0, 0.0]
    """
    c = _split(model, x, "semi_implicit_euler")
    h = _col(dt)
    w1 = x[..., c:] + h * model(x, u)[..., c:]
    p1 = x[..., :c] + h * model(_cat(x[..., :c], w1), u)[..., :c]
    return _cat(p1, w1)


def verlet_step(
    model: DynamicsModel, x: FloatArray, u: FloatArray, dt: float | FloatArray
) -> FloatArray:
    """Velocity Verlet (kick-drift-kick) for a model with rate states (second order).

    Half a step of the rates, a full explicit-midpoint step of the configuration with those
    half-step rates held, then the second half step of the rates.  It is the Strang splitting
    of the rate flow and the configuration flow, hence second order.

    Examples
    --------
    >>> from nhplan.dynamics import SecondOrderCar
    >>> car = SecondOrderCar(2.0, 0.5, 0.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
    >>> verlet_step(car, np.array([0, 0, 0, 1.0, 0]), np.array([2.0, 0]), 0.5).tolist()
    [0.75, 0.0, 0.0, 2.0, 0.0]
    """
    c = _split(model, x, "verlet")
    h = _col(dt)
    p = x[..., :c]
    wh = x[..., c:] + 0.5 * h * model(x, u)[..., c:]
    half = p + 0.5 * h * model(_cat(p, wh), u)[..., :c]
    p1 = p + h * model(_cat(half, wh), u)[..., :c]
    w1 = wh + 0.5 * h * model(_cat(p1, wh), u)[..., c:]
    return _cat(p1, w1)


def exact_arc(
    pose: ArrayLike,
    v: ArrayLike,
    steer: ArrayLike,
    wheelbase: float,
    dt: float | FloatArray,
) -> FloatArray:
    """Where the kinematic car is after ``dt`` at constant ``v`` and ``steer``: a circular arc.

    With ``s = v dt`` and curvature ``k = tan(steer) / wheelbase`` the car turns by ``k s``
    and moves along the chord ``s sinc(k s / 2)`` in the direction ``yaw + k s / 2``.  Written
    with ``sinc`` the formula has no division by ``k``, so it is exact and smooth through the
    straight-line limit ``k -> 0`` (a straight segment of length ``s``).  Yaw is not wrapped.

    Examples
    --------
    >>> p = exact_arc([0.0, 0.0, 0.0], 1.0, math.atan(1.0), 1.0, math.pi / 2)
    >>> np.round(p, 12).tolist()   # a quarter circle of radius 1
    [1.0, 1.0, 1.570796326795]
    >>> exact_arc([0.0, 0.0, 0.0], 2.0, 0.0, 1.0, 1.5).tolist()
    [3.0, 0.0, 0.0]
    """
    x = np.asarray(pose, dtype=float)
    h = np.asarray(dt, dtype=float)
    s = np.asarray(v, dtype=float) * h
    turn = s * np.tan(np.asarray(steer, dtype=float)) / wheelbase
    chord = s * np.sinc(turn / (2.0 * np.pi))  # np.sinc(z) = sin(pi z) / (pi z)
    head = x[..., 2] + 0.5 * turn
    out = np.stack(
        np.broadcast_arrays(
            x[..., 0] + chord * np.cos(head), x[..., 1] + chord * np.sin(head), x[..., 2] + turn
        ),
        axis=-1,
    )
    return out


def exact_step(
    model: DynamicsModel, x: FloatArray, u: FloatArray, dt: float | FloatArray
) -> FloatArray:
    """The exact solution over one step; defined for :class:`KinematicCar` only.

    Examples
    --------
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> exact_step(car, np.zeros(3), np.array([2.0, 0.0]), 0.25).tolist()
    [0.5, 0.0, 0.0]
    """
    return exact_flow(model, x, u, dt)


def exact_flow(
    model: DynamicsModel, x: FloatArray, u: FloatArray, t: float | FloatArray
) -> FloatArray:
    """The kinematic car's exact states after times ``t`` from ``x`` under constant ``u``.

    ``t`` broadcasts against the batch axes of ``x``/``u`` (not the state axis), so one call
    gives a whole trajectory: ``t (K, 1)`` against ``x (N, 3)`` gives the ``(K, N, 3)``
    states at those times, without stepping (yaw not wrapped).

    Examples
    --------
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> exact_flow(car, np.zeros(3), np.array([2.0, 0.0]), np.array([0.5, 1.0])).tolist()
    [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]
    """
    if not isinstance(model, KinematicCar):
        raise InputError(
            f"'exact' is the arc of a KinematicCar (constant v and steer), not of "
            f"{type(model).__name__}; use 'rk4' or 'verlet'",
            field="method",
        )
    return exact_arc(x, u[..., 0], u[..., 1], model.wheelbase, t)


#: Integrators by name (read-only).  ``symplectic_euler`` and ``velocity_verlet`` are aliases.
INTEGRATORS: Mapping[str, Integrator] = MappingProxyType(
    {
        "euler": euler_step,
        "semi_implicit_euler": semi_implicit_euler_step,
        "symplectic_euler": semi_implicit_euler_step,
        "verlet": verlet_step,
        "velocity_verlet": verlet_step,
        "rk4": rk4_step,
        "exact": exact_step,
    }
)


def get_integrator(method: str) -> Integrator:
    """The integrator registered as ``method``.

    Examples
    --------
    >>> get_integrator("rk4") is rk4_step
    True
    >>> get_integrator("rk5")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'method': unknown integrator 'rk5'; known: euler, exact, ...
    """
    try:
        return INTEGRATORS[method]
    except (KeyError, TypeError):
        known = ", ".join(sorted(INTEGRATORS))
        raise InputError(f"unknown integrator {method!r}; known: {known}", field="method") from None


def check_dt(dt: object) -> float:
    """``dt`` as a float > 0, else :class:`~nhplan.errors.InputError` naming ``dt``.

    Examples
    --------
    >>> check_dt("0.1")
    0.1
    """
    h = finite_float(dt, "dt")
    if h <= 0:
        raise InputError(f"must be > 0, got {h:g}", field="dt")
    return h


def wrap_yaw(model: DynamicsModel, x: FloatArray) -> FloatArray:
    """``x`` with its yaw column (named ``yaw``) wrapped to ``[-pi, pi)``, in place.

    Examples
    --------
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> wrap_yaw(car, np.array([1.0, 2.0, 4.0])).round(6).tolist()
    [1.0, 2.0, -2.283185]
    """
    if "yaw" in model.state_names:
        k = model.state_names.index("yaw")
        x[..., k] = wrap_angle(x[..., k])
    return x


@dataclass(frozen=True)
class Integration:
    """The states of a batch of integrated motions (one per start state and control).

    Attributes
    ----------
    times
        ``(K + 1,)`` from 0 to the duration; the last step is shortened to end exactly there.
    states
        ``(K + 1, ..., n)``: ``states[k]`` at ``times[k]``, with the batch axes of ``x0``/``u``;
        yaw wrapped to ``[-pi, pi)``, state limits saturated.
    state_names
        The model's state names.

    Examples
    --------
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> tr = integrate(car, np.zeros((4, 3)), [1.0, 0.1], duration=1.0, dt=0.1)
    >>> tr.times.shape, tr.states.shape, tr.final.shape
    ((11,), (11, 4, 3), (4, 3))
    """

    times: FloatArray
    states: FloatArray
    state_names: tuple[str, ...]

    @property
    def final(self) -> FloatArray:
        """The states at the end, ``(..., n)``.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
        >>> tr = integrate(car, [0.0, 0.0, 0.0], [2.0, 0.0], duration=1.5, dt=0.5)
        >>> tr.final.tolist()
        [3.0, 0.0, 0.0]
        """
        return self.states[-1]


def step_times(duration: float, dt: float) -> FloatArray:
    """``0, dt, 2 dt, ..., duration``: the last interval is shortened, never longer than ``dt``.

    Examples
    --------
    >>> step_times(1.0, 0.4).tolist()
    [0.0, 0.4, 0.8, 1.0]
    """
    n = max(1, math.ceil(duration / dt - 1e-9))
    if n > MAX_STEPS:
        raise InputError(f"{n} steps exceed {MAX_STEPS}; use a larger dt", field="dt")
    t = np.arange(n + 1, dtype=float) * dt
    t[-1] = duration
    return t


def integrate(
    model: DynamicsModel,
    x0: ArrayLike,
    u: ArrayLike,
    duration: float,
    dt: float,
    method: str = "rk4",
) -> Integration:
    """Integrate constant controls ``u`` from ``x0`` for ``duration`` seconds in steps of ``dt``.

    Parameters
    ----------
    model
        Any :class:`~nhplan.dynamics.DynamicsModel`.
    x0
        Start states ``(..., n)``, within the model's state limits.
    u
        Controls ``(..., m)`` within ``[model.low, model.high]``; broadcast against ``x0``.
    duration, dt
        Seconds, both > 0.  The last step is shortened so the trajectory ends at ``duration``.
    method
        A name in :data:`INTEGRATORS`.

    Returns
    -------
    Integration
        Times ``(K + 1,)`` and states ``(K + 1, ..., n)`` (yaw wrapped, limits saturated).

    Examples
    --------
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> tr = integrate(car, [0.0, 0.0, 0.0], [2.0, 0.0], duration=1.0, dt=0.25, method="exact")
    >>> tr.times.tolist(), tr.final.tolist()
    ([0.0, 0.25, 0.5, 0.75, 1.0], [2.0, 0.0, 0.0])
    >>> integrate(car, [0.0, 0.0, 0.0], [2.0, 0.0], duration=1.0, dt=0.0)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'dt': must be > 0, got 0
    """
    step = get_integrator(method)
    x = check_states(model, x0, "x0")
    c = check_controls(model, u, "u")
    h = check_dt(dt)
    d = finite_float(duration, "duration")
    if d <= 0:
        raise InputError(f"must be > 0, got {d:g}", field="duration")
    times = step_times(d, h)
    shape = (*np.broadcast_shapes(x.shape[:-1], c.shape[:-1]), x.shape[-1])
    states = np.empty((len(times), *shape))
    cur = wrap_yaw(model, np.broadcast_to(x, shape).copy())
    states[0] = cur
    for k in range(1, len(times)):
        cur = wrap_yaw(model, model.saturate(step(model, cur, c, times[k] - times[k - 1])))
        states[k] = cur
    return Integration(times, states, model.state_names)
