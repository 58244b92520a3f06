"""The kinematic car with trailers as a dynamics model (for the kinodynamic planners).

State ``(x, y, yaw, yaw_1, ..., yaw_k)`` (the whole configuration: ``n_config = 3 + k``),
controls ``(v, steer)``; the equations are the vehicle's own
(:meth:`nhplan.CarWithTrailers.derivative`: the tractor's bicycle, each trailer's heading
from the general on/off-axle hitch ODE).  Jackknife limits are not state bounds here: the
collision checker refuses states past them, so propagation stops before one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.geometry import wrap_angle
from nhplan.vehicles import CarWithTrailers

__all__ = ["KinematicCarWithTrailers"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class KinematicCarWithTrailers:
    """A :class:`~nhplan.CarWithTrailers` driven by speed and steering angle.

    Parameters
    ----------
    vehicle
        The car with trailers.
    v_min, v_max
        Speed bounds (m/s); ``v_min < 0`` reverses too.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> m = KinematicCarWithTrailers.for_vehicle(vehicle("truck-trailer"), v_max=2.0,
    ...                                          reverse=True)
    >>> m.state_names, m.n_config, m.low.tolist()
    (('x', 'y', 'yaw', 'yaw_1'), 4, [-2.0, -0.6])
    >>> m([0.0, 0.0, 0.0, 0.0], [2.0, 0.0]).tolist()
    [2.0, 0.0, 0.0, 0.0]
    """

    vehicle: CarWithTrailers
    v_min: float
    v_max: float

    @classmethod
    def for_vehicle(cls, vehicle: CarWithTrailers, *, v_max: float | None = None,
                    reverse: bool = False) -> KinematicCarWithTrailers:
        """The kinematics of ``vehicle``, speeds up to ``v_max`` (default its tractor's).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("car-trailer")).v_min
        0.0
        """
        vmax = float(vehicle.tractor.max_speed if v_max is None else v_max)
        return cls(vehicle, -vmax if reverse else 0.0, vmax)

    @property
    def state_names(self) -> tuple[str, ...]:
        """``x, y, yaw, yaw_1, ..., yaw_k``.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("tug-2")).state_names[3:]
        ('yaw_1', 'yaw_2')
        """
        return tuple(self.vehicle.state_names)

    @property
    def control_names(self) -> tuple[str, ...]:
        """``v, steer``.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("tug-2")).control_names
        ('v', 'steer')
        """
        return ("v", "steer")

    @property
    def n_config(self) -> int:
        """Every state is configuration (``3 + k``).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("tug-2")).n_config
        5
        """
        return len(self.state_names)

    @property
    def low(self) -> FloatArray:
        """``[v_min, -max_steer]``.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("tug-2")).low.tolist()
        [0.0, -0.6]
        """
        return np.array([self.v_min, -self.vehicle.tractor.max_steer])

    @property
    def high(self) -> FloatArray:
        """``[v_max, max_steer]``.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("tug-2"), v_max=1.0).high.tolist()
        [1.0, 0.6]
        """
        return np.array([self.v_max, self.vehicle.tractor.max_steer])

    @property
    def state_low(self) -> FloatArray:
        """Unbounded (headings wrap; hitch limits are the checker's).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("car-trailer")).state_low.tolist()
        [-inf, -inf, -inf, -inf]
        """
        return np.full(self.n_config, -np.inf)

    @property
    def state_high(self) -> FloatArray:
        """Unbounded.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("car-trailer")).state_high.tolist()
        [inf, inf, inf, inf]
        """
        return np.full(self.n_config, np.inf)

    @property
    def max_steer(self) -> float:
        """The tractor's steering limit (rad).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("truck-trailer")).max_steer
        0.6
        """
        return float(self.vehicle.tractor.max_steer)

    @property
    def wheelbase(self) -> float:
        """The tractor's wheelbase (m).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers.for_vehicle(vehicle("truck-trailer")).wheelbase
        3.5
        """
        return float(self.vehicle.tractor.wheelbase)

    @property
    def max_speed(self) -> float:
        """``max(|v_min|, v_max)``.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> KinematicCarWithTrailers(vehicle("car-trailer"), -1.0, 2.0).max_speed
        2.0
        """
        return max(abs(self.v_min), self.v_max)

    @property
    def min_turning_radius(self) -> float:
        """The tractor's.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> KinematicCarWithTrailers.for_vehicle(v).min_turning_radius == v.min_turning_radius
        True
        """
        return float(self.vehicle.min_turning_radius)

    def __call__(self, x: ArrayLike, u: ArrayLike) -> FloatArray:
        xs = np.asarray(x, dtype=float)
        us = np.asarray(u, dtype=float)
        shape = np.broadcast_shapes(xs.shape[:-1], us.shape[:-1])
        xb = np.broadcast_to(xs, (*shape, xs.shape[-1])).reshape(-1, xs.shape[-1])
        ub = np.broadcast_to(us, (*shape, us.shape[-1])).reshape(-1, us.shape[-1])
        out = np.asarray(self.vehicle.derivative(xb, ub), dtype=float)
        return out.reshape(*shape, xs.shape[-1])

    def saturate(self, x: FloatArray) -> FloatArray:
        """Trailer headings wrapped to ``[-pi, pi)`` (in place); nothing else to bound.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> m = KinematicCarWithTrailers.for_vehicle(vehicle("car-trailer"))
        >>> m.saturate(np.array([0.0, 0.0, 0.0, 4.0])).round(6).tolist()
        [0.0, 0.0, 0.0, -2.283185]
        """
        x[..., 3:] = wrap_angle(x[..., 3:])
        return x
