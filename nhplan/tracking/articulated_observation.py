"""What a controller of a car with trailers sees, its contract, and the weights of the
articulated error model's cost (shared by the LQR, the MPC and the pure pursuit's inner loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from nhplan.tracking.articulated_model import ArticulatedSegment, last_axle_row
from nhplan.tracking.controllers import Observation
from nhplan.tracking.reference import Projection
from nhplan.vehicles import CarWithTrailers

__all__ = ["ArticulatedController", "ArticulatedObservation", "state_weights"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ArticulatedObservation:
    """What an articulated controller sees at one control step (vehicle frame).

    Attributes
    ----------
    state
        ``(3 + k,)`` measured (delay-compensated) state.
    speed
        Signed tractor speed (m/s, negative in reverse).
    steer
        The steering angle now (rad, vehicle frame).
    segment, projection
        The gear segment and the tractor's rear axle projected onto its tractor path.
    vehicle, dt, max_steer, max_steer_rate
        The vehicle, the control period (s) and the steering limits (rad, rad/s).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> st = truck.in_line([[x, 0.0, 0.0] for x in np.linspace(0, 20, 41)])
    >>> seg = ArticulatedSegment(truck, st, 1, np.ones(41))
    >>> obs = ArticulatedObservation.at(seg, np.array([5.0, 0.2, 0.0, 0.0]), speed=1.0)
    >>> obs.errors().round(6).tolist()
    [0.2, 0.0, 0.0]
    """

    state: FloatArray
    speed: float
    steer: float
    segment: ArticulatedSegment
    projection: Projection
    vehicle: CarWithTrailers
    dt: float = 0.05
    max_steer: float = 0.6
    max_steer_rate: float = 1.0

    @classmethod
    def at(cls, segment: ArticulatedSegment, state: FloatArray, *, speed: float = 1.0,
           steer: float = 0.0, hint: int = 0, dt: float = 0.05) -> ArticulatedObservation:
        """An observation of ``state`` on ``segment`` (the vehicle's own steering limit).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> ArticulatedObservation.at(seg, v.in_line([2.0, 0.0, 0.0])[0]).projection.s
        2.0
        """
        p = segment.tractor.project(float(state[0]), float(state[1]), hint)
        v = segment.vehicle
        return cls(np.asarray(state, dtype=float), speed, steer, segment, p, v, dt,
                   v.max_steer, 1.0)

    @property
    def gear(self) -> int:
        """+1 forward, -1 reverse (the segment's).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), -1, np.ones(2))
        >>> ArticulatedObservation.at(seg, v.in_line([2.0, 0.0, 0.0])[0]).gear
        -1
        """
        return self.segment.gear

    def reference(self) -> FloatArray:
        """The reference state at the projection (yaws unwrapped).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> ArticulatedObservation.at(seg, v.in_line([2.0, 0.1, 0.0])[0]).reference().tolist()
        [2.0, 0.0, 0.0, 0.0]
        """
        return self.segment.reference(self.projection.s)

    def errors(self) -> FloatArray:
        """The error state ``z = (e, psi_0, .., psi_k)`` (vehicle frame).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("tug-2")
        >>> seg = ArticulatedSegment(v, v.in_line([[9, 0, 0], [0, 0, 0]]), -1, np.ones(2))
        >>> obs = ArticulatedObservation.at(seg, np.array([2.0, 0.1, 0.0, 0.0, 0.2]))
        >>> obs.errors().round(6).tolist()     # e is to the left of the vehicle's heading
        [0.1, 0.0, 0.0, 0.2]
        """
        ref = self.reference()
        yaw_err = (self.state[2:] - ref[2:] + math.pi) % (2.0 * math.pi) - math.pi
        return np.concatenate([[self.gear * self.projection.cross_track], yaw_err])

    def feedforward(self, s: float | None = None) -> float:
        """The steering (vehicle frame) that drives the tractor's reference curvature.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> ArticulatedObservation.at(seg, v.in_line([2.0, 0.0, 0.0])[0]).feedforward()
        0.0
        """
        at = self.projection.s if s is None else s
        kappa = self.segment.tractor.curvature_at(at)
        return self.gear * math.atan(self.vehicle.wheelbase * kappa)

    def car_view(self) -> Observation:
        """The tractor alone as the car's controllers see it (motion frame).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> ArticulatedObservation.at(seg, v.in_line([2.0, 0.3, 0.0])[0]).car_view().cross_track
        0.3
        """
        g = self.gear
        x, y, yaw = (float(v) for v in self.state[:3])
        return Observation(x, y, yaw + (0.0 if g > 0 else math.pi), self.speed * g,
                           g * self.steer, self.segment.tractor, self.projection, self.dt,
                           self.vehicle.wheelbase, self.max_steer, self.max_steer_rate)


@runtime_checkable
class ArticulatedController(Protocol):
    """A steering law for a car with trailers (vehicle-frame steering).

    Examples
    --------
    >>> from nhplan.tracking.articulated_control import make_articulated_controller
    >>> isinstance(make_articulated_controller("lqr"), ArticulatedController)
    True
    """

    name: str

    def reset(self) -> None:
        """Forget any state at the start of a segment.

        Examples
        --------
        >>> from nhplan.tracking.articulated_control import make_articulated_controller
        >>> make_articulated_controller("mpc").reset()
        """

    def steer(self, obs: ArticulatedObservation) -> float:
        """The steering angle (rad, vehicle frame) wanted for ``obs``.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> from nhplan.tracking.articulated_control import make_articulated_controller
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> make_articulated_controller("lqr").steer(
        ...     ArticulatedObservation.at(seg, v.in_line([1, 0, 0])[0]))
        0.0
        """
        ...


def state_weights(vehicle: CarWithTrailers, ref: FloatArray, gear: int, q_e: float,
                  q_psi: float, q_last: float, q_hitch: float,
                  reverse_gain: float) -> FloatArray:
    """The state weight ``Q = C' W C`` ``(2 + k, 2 + k)``: tractor cross-track and heading,
    last trailer axle's cross-track and heading, every hitch-angle error (the last trailer's
    weighed ``reverse_gain`` times more in reverse).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> Q = state_weights(vehicle("tug-2"), np.zeros(5), -1, 1.0, 0.5, 1.0, 0.5, 4.0)
    >>> Q.shape, bool(np.all(np.linalg.eigvalsh(Q) > 0))
    ((4, 4), True)
    """
    k = vehicle.n_trailers
    n = 2 + k
    rows, w = [], []
    r = np.zeros(n)
    r[0] = 1.0
    rows.append(r)
    r = np.zeros(n)
    r[1] = 1.0
    rows.append(r)
    boost = reverse_gain if gear < 0 else 1.0
    w += [q_e, q_psi]
    rows.append(last_axle_row(vehicle, ref))
    w.append(q_last * boost)
    r = np.zeros(n)
    r[-1] = 1.0
    rows.append(r)
    w.append(q_psi * boost)
    for i in range(k):
        r = np.zeros(n)
        r[1 + i], r[2 + i] = 1.0, -1.0
        rows.append(r)
        w.append(q_hitch * boost)
    C = np.array(rows)
    return C.T @ (np.array(w)[:, None] * C)
