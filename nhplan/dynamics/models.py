"""Continuous-time car models ``xdot = f(x, u)`` with named states, controls and bounds.

A model is a callable over arrays: ``model(x, u)`` takes states ``(..., n)`` and controls
``(..., m)`` (leading axes broadcast, so ``N`` states may share one control or each have its
own) and returns ``xdot`` with the broadcast shape ``(..., n)``.  The first ``n_config`` states
are the vehicle's configuration, what a collision checker sees (``x, y, yaw`` for a car, the
rear-axle centre); any further states are rates driven by the controls (``v, steer`` for the
second-order car).

Both models here satisfy :class:`~nhplan.dynamics.base.DynamicsModel` (and
:class:`~nhplan.dynamics.base.DifferentiableModel`: they give analytic Jacobians; both
protocols and the input checks live in :mod:`nhplan.dynamics.base` and are re-exported here).
Parameters are frozen dataclasses checked on construction: a bad value raises
:class:`~nhplan.errors.InputError` whose message names the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.dynamics.base import DifferentiableModel, DynamicsModel, check_controls, check_states
from nhplan.errors import InputError
from nhplan.geometry import finite_float
from nhplan.vehicles import Car

__all__ = [
    "DifferentiableModel",
    "DynamicsModel",
    "KinematicCar",
    "SecondOrderCar",
    "check_controls",
    "check_states",
]

FloatArray = NDArray[np.float64]


def _positive(name: str, value: object) -> float:
    f = finite_float(value, name)
    if f <= 0:
        raise InputError(f"must be > 0, got {f}", field=name)
    return f


def _steer_limit(value: object) -> float:
    f = _positive("max_steer", value)
    if f >= math.pi / 2:
        raise InputError(f"must be below pi/2 (90 degrees), got {f}", field="max_steer")
    return f


def _speed_range(v_min: object, v_max: object) -> tuple[float, float]:
    lo = finite_float(v_min, "v_min")
    hi = _positive("v_max", v_max)
    if lo >= hi:
        raise InputError(
            f"must be below v_max ({hi:g}), got {lo:g} (empty or inverted range)", field="v_min"
        )
    return lo, hi


# --- the kinematic car -------------------------------------------------------------------------
@dataclass(frozen=True)
class KinematicCar:
    """The kinematic bicycle: rear-axle state ``(x, y, yaw)``, controls ``(v, steer)``.

    ::

        x'   = v cos(yaw)
        y'   = v sin(yaw)
        yaw' = v / wheelbase * tan(steer)

    Parameters
    ----------
    wheelbase
        Rear axle to front axle (m), > 0.
    max_steer
        Steering limit (rad), in ``(0, pi/2)``; ``steer`` is bounded to ``[-max_steer, max_steer]``.
    v_min, v_max
        Speed bounds (m/s), ``v_min < v_max`` and ``v_max > 0``.  ``v_min >= 0`` drives forward
        only (Dubins-like); ``v_min < 0`` also reverses (Reeds-Shepp-like).

    Examples
    --------
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
    >>> car([0.0, 0.0, 0.0], [2.0, 0.0]).tolist()
    [2.0, 0.0, 0.0]
    >>> car.control_names, car.low.tolist(), car.high.tolist()
    (('v', 'steer'), [-1.0, -0.5], [2.0, 0.5])
    >>> KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=2.0, v_max=1.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'v_min': must be below v_max (1), got 2 (empty or inverted...
    """

    wheelbase: float
    max_steer: float
    v_min: float
    v_max: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "wheelbase", _positive("wheelbase", self.wheelbase))
        object.__setattr__(self, "max_steer", _steer_limit(self.max_steer))
        lo, hi = _speed_range(self.v_min, self.v_max)
        object.__setattr__(self, "v_min", lo)
        object.__setattr__(self, "v_max", hi)

    @classmethod
    def for_car(
        cls, car: Car, *, v_max: float | None = None, reverse: bool = False
    ) -> KinematicCar:
        """The kinematics of ``car``: its wheelbase and steering limit, speeds up to ``v_max``.

        ``v_max`` defaults to ``car.max_speed``; ``reverse=True`` allows ``v`` down to
        ``-v_max``, otherwise the car drives forward only (``v_min = 0``).

        Examples
        --------
        >>> from nhplan import vehicle
        >>> m = KinematicCar.for_car(vehicle("car"), v_max=3.0, reverse=True)
        >>> m.v_min, m.v_max, math.isclose(m.min_turning_radius, vehicle("car").min_turning_radius)
        (-3.0, 3.0, True)
        """
        vmax = car.max_speed if v_max is None else v_max
        vmax = _positive("v_max", vmax)
        return cls(car.wheelbase, car.max_steer, -vmax if reverse else 0.0, vmax)

    @property
    def state_names(self) -> tuple[str, ...]:
        """State names, in column order: ``x, y, yaw`` of the rear axle.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.state_names
        ('x', 'y', 'yaw')
        """
        return ("x", "y", "yaw")

    @property
    def control_names(self) -> tuple[str, ...]:
        """Control names, in column order: speed (m/s) and steering angle (rad).

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.control_names
        ('v', 'steer')
        """
        return ("v", "steer")

    @property
    def n_config(self) -> int:
        """The first ``n_config`` states are the configuration a collision checker sees.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.n_config
        3
        """
        return 3

    @property
    def low(self) -> FloatArray:
        """Lower control bounds ``(v_min, -max_steer)``.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.low.tolist()
        [-1.0, -0.5]
        """
        return np.array([self.v_min, -self.max_steer])

    @property
    def high(self) -> FloatArray:
        """Upper control bounds ``(v_max, max_steer)``.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.high.tolist()
        [2.0, 0.5]
        """
        return np.array([self.v_max, self.max_steer])

    @property
    def state_low(self) -> FloatArray:
        """Lower state bounds: none (``-inf``) for the kinematic car.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.state_low.tolist()
        [-inf, -inf, -inf]
        """
        return np.full(3, -np.inf)

    @property
    def state_high(self) -> FloatArray:
        """Upper state bounds: none (``inf``) for the kinematic car.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.state_high.tolist()
        [inf, inf, inf]
        """
        return np.full(3, np.inf)

    @property
    def max_speed(self) -> float:
        """The largest speed (m/s) either way: ``max(|v_min|, |v_max|)``.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.max_speed
        2.0
        """
        return max(abs(self.v_min), abs(self.v_max))

    @property
    def min_turning_radius(self) -> float:
        """``wheelbase / tan(max_steer)`` (m): the tightest circle the rear axle drives.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> round(car.min_turning_radius, 4)
        3.661
        """
        return self.wheelbase / math.tan(self.max_steer)

    def __call__(self, x: ArrayLike, u: ArrayLike) -> FloatArray:
        """``xdot (..., 3)`` for states ``x (..., 3)`` and controls ``u (..., 2)``."""
        s = np.asarray(x, dtype=float)
        c = np.asarray(u, dtype=float)
        out = np.empty((*np.broadcast_shapes(s.shape[:-1], c.shape[:-1]), 3))
        yaw, v = s[..., 2], c[..., 0]
        out[..., 0] = v * np.cos(yaw)
        out[..., 1] = v * np.sin(yaw)
        out[..., 2] = v * np.tan(c[..., 1]) / self.wheelbase
        return out

    def saturate(self, x: FloatArray) -> FloatArray:
        """The state itself: the kinematic car has no state limits.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.saturate(np.array([0.0, 0.0, 7.0])).tolist()
        [0.0, 0.0, 7.0]
        """
        return x

    def jacobians(self, x: ArrayLike, u: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Analytic ``A = df/dx`` ``(..., 3, 3)`` and ``B = df/du`` ``(..., 3, 2)``.

        Examples
        --------
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
        >>> A, B = car.jacobians([0.0, 0.0, 0.0], [1.0, 0.0])
        >>> float(A[1, 2]), float(B[2, 1])
        (1.0, 0.5)
        """
        s = np.asarray(x, dtype=float)
        c = np.asarray(u, dtype=float)
        shape = np.broadcast_shapes(s.shape[:-1], c.shape[:-1])
        yaw, v, steer = s[..., 2], c[..., 0], c[..., 1]
        cy, sy = np.cos(yaw), np.sin(yaw)
        A = np.zeros((*shape, 3, 3))
        A[..., 0, 2] = -v * sy
        A[..., 1, 2] = v * cy
        B = np.zeros((*shape, 3, 2))
        B[..., 0, 0] = cy
        B[..., 1, 0] = sy
        B[..., 2, 0] = np.tan(steer) / self.wheelbase
        B[..., 2, 1] = v / (self.wheelbase * np.cos(steer) ** 2)
        return A, B


# --- the second-order car ----------------------------------------------------------------------
@dataclass(frozen=True)
class SecondOrderCar:
    """The bicycle with speed and steering angle as states, driven by their rates.

    State ``(x, y, yaw, v, steer)``, controls ``(accel, steer_rate)``::

        x' = v cos(yaw),  y' = v sin(yaw),  yaw' = v / wheelbase * tan(steer),
        v' = accel,       steer' = steer_rate

    State limits are enforced by **saturation**: after every integration step the propagators
    (:func:`~nhplan.dynamics.integrate`, :func:`~nhplan.dynamics.propagate_while_valid`) clip
    ``v`` to ``[v_min, v_max]`` and ``steer`` to ``[-max_steer, max_steer]`` (:meth:`saturate`),
    as an actuator stops at its end stop.  Within a step the ODE is unconstrained, so a step that
    crosses a limit carries at most one step's overshoot into the configuration; keep ``dt``
    small against ``(v_max - v_min) / max_accel``.  Initial states must lie within the limits.

    Parameters
    ----------
    wheelbase
        Rear axle to front axle (m), > 0.
    max_steer
        Steering-angle limit (rad), in ``(0, pi/2)``.
    v_min, v_max
        Speed limits (m/s), ``v_min < v_max``, ``v_max > 0``.
    max_accel
        ``|accel| <= max_accel`` (m/s^2), > 0.
    max_steer_rate
        ``|steer_rate| <= max_steer_rate`` (rad/s), > 0.

    Examples
    --------
    >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
    >>> car([0.0, 0.0, 0.0, 1.0, 0.0], [2.0, -0.4]).tolist()
    [1.0, 0.0, 0.0, 2.0, -0.4]
    >>> car.saturate(np.array([0.0, 0.0, 0.0, 5.0, -0.7])).tolist()
    [0.0, 0.0, 0.0, 3.0, -0.5]
    """

    wheelbase: float
    max_steer: float
    v_min: float
    v_max: float
    max_accel: float
    max_steer_rate: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "wheelbase", _positive("wheelbase", self.wheelbase))
        object.__setattr__(self, "max_steer", _steer_limit(self.max_steer))
        lo, hi = _speed_range(self.v_min, self.v_max)
        object.__setattr__(self, "v_min", lo)
        object.__setattr__(self, "v_max", hi)
        object.__setattr__(self, "max_accel", _positive("max_accel", self.max_accel))
        object.__setattr__(
            self, "max_steer_rate", _positive("max_steer_rate", self.max_steer_rate)
        )

    @classmethod
    def for_car(
        cls,
        car: Car,
        *,
        max_accel: float,
        max_steer_rate: float,
        v_max: float | None = None,
        reverse: bool = False,
    ) -> SecondOrderCar:
        """``car``'s wheelbase and steering limit with the given rate limits.

        Examples
        --------
        >>> from nhplan import vehicle
        >>> m = SecondOrderCar.for_car(vehicle("car"), max_accel=1.5, max_steer_rate=0.5)
        >>> m.state_names, m.v_min, m.v_max == vehicle("car").max_speed
        (('x', 'y', 'yaw', 'v', 'steer'), 0.0, True)
        """
        vmax = _positive("v_max", car.max_speed if v_max is None else v_max)
        return cls(
            car.wheelbase, car.max_steer, -vmax if reverse else 0.0, vmax, max_accel,
            max_steer_rate,
        )

    @property
    def state_names(self) -> tuple[str, ...]:
        """State names, in column order: rear-axle pose, then speed and steering angle.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.state_names
        ('x', 'y', 'yaw', 'v', 'steer')
        """
        return ("x", "y", "yaw", "v", "steer")

    @property
    def control_names(self) -> tuple[str, ...]:
        """Control names: acceleration (m/s^2) and steering rate (rad/s).

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.control_names
        ('accel', 'steer_rate')
        """
        return ("accel", "steer_rate")

    @property
    def n_config(self) -> int:
        """The first ``n_config`` states (the pose) are what a collision checker sees.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.n_config
        3
        """
        return 3

    @property
    def low(self) -> FloatArray:
        """Lower control bounds ``(-max_accel, -max_steer_rate)``.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.low.tolist()
        [-2.0, -0.4]
        """
        return np.array([-self.max_accel, -self.max_steer_rate])

    @property
    def high(self) -> FloatArray:
        """Upper control bounds ``(max_accel, max_steer_rate)``.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.high.tolist()
        [2.0, 0.4]
        """
        return np.array([self.max_accel, self.max_steer_rate])

    @property
    def state_low(self) -> FloatArray:
        """Lower state bounds: the pose is free, ``v >= v_min``, ``steer >= -max_steer``.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.state_low.tolist()
        [-inf, -inf, -inf, -1.0, -0.5]
        """
        return np.array([-np.inf, -np.inf, -np.inf, self.v_min, -self.max_steer])

    @property
    def state_high(self) -> FloatArray:
        """Upper state bounds: the pose is free, ``v <= v_max``, ``steer <= max_steer``.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.state_high.tolist()
        [inf, inf, inf, 3.0, 0.5]
        """
        return np.array([np.inf, np.inf, np.inf, self.v_max, self.max_steer])

    @property
    def max_speed(self) -> float:
        """The largest speed (m/s) either way: ``max(|v_min|, |v_max|)``.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.max_speed
        3.0
        """
        return max(abs(self.v_min), abs(self.v_max))

    @property
    def min_turning_radius(self) -> float:
        """``wheelbase / tan(max_steer)`` (m): the tightest circle the rear axle drives.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> round(car.min_turning_radius, 4)
        3.661
        """
        return self.wheelbase / math.tan(self.max_steer)

    def __call__(self, x: ArrayLike, u: ArrayLike) -> FloatArray:
        """``xdot (..., 5)`` for states ``x (..., 5)`` and controls ``u (..., 2)``."""
        s = np.asarray(x, dtype=float)
        c = np.asarray(u, dtype=float)
        out = np.empty((*np.broadcast_shapes(s.shape[:-1], c.shape[:-1]), 5))
        yaw, v = s[..., 2], s[..., 3]
        out[..., 0] = v * np.cos(yaw)
        out[..., 1] = v * np.sin(yaw)
        out[..., 2] = v * np.tan(s[..., 4]) / self.wheelbase
        out[..., 3:] = c
        return out

    def saturate(self, x: FloatArray) -> FloatArray:
        """``x`` with ``v`` and ``steer`` clipped to their limits (a new array).

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.saturate(np.array([0.0, 0.0, 0.0, 5.0, -1.0])).tolist()
        [0.0, 0.0, 0.0, 3.0, -0.5]
        """
        out = np.array(x, dtype=float, copy=True)
        np.clip(out[..., 3], self.v_min, self.v_max, out=out[..., 3])
        np.clip(out[..., 4], -self.max_steer, self.max_steer, out=out[..., 4])
        return out

    def jacobians(self, x: ArrayLike, u: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Analytic ``A = df/dx`` ``(..., 5, 5)`` and ``B = df/du`` ``(..., 5, 2)``.

        Examples
        --------
        >>> car = SecondOrderCar(2.0, 0.5, 0.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> A, B = car.jacobians([0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0])
        >>> [float(v) for v in (A[0, 3], A[2, 4], B[3, 0], B[4, 1])]
        [1.0, 0.5, 1.0, 1.0]
        """
        s = np.asarray(x, dtype=float)
        c = np.asarray(u, dtype=float)
        shape = np.broadcast_shapes(s.shape[:-1], c.shape[:-1])
        yaw, v, steer = s[..., 2], s[..., 3], s[..., 4]
        cy, sy = np.cos(yaw), np.sin(yaw)
        L = self.wheelbase
        A = np.zeros((*shape, 5, 5))
        A[..., 0, 2] = -v * sy
        A[..., 0, 3] = cy
        A[..., 1, 2] = v * cy
        A[..., 1, 3] = sy
        A[..., 2, 3] = np.tan(steer) / L
        A[..., 2, 4] = v / (L * np.cos(steer) ** 2)
        B = np.zeros((*shape, 5, 2))
        B[..., 3, 0] = 1.0
        B[..., 4, 1] = 1.0
        return A, B
