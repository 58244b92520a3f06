"""Pure pursuit for a car with trailers: of the tractor forward, of the last trailer's axle in
reverse, with an inner LQR on the hitch angles (see :mod:`nhplan.tracking.articulated_control`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from nhplan.tracking.articulated_model import (
    ArticulatedSegment,  # noqa: F401 (the examples use it)
    discretize_zoh,
    error_model,
    steady_hitch_angles,
)
from nhplan.tracking.articulated_observation import ArticulatedObservation
from nhplan.tracking.controllers import PurePursuit
from nhplan.tracking.controllers.lqr import discrete_lqr_gain
from nhplan.vehicles import CarWithTrailers

__all__ = ["ArticulatedPurePursuit"]

FloatArray = NDArray[np.float64]


@dataclass
class ArticulatedPurePursuit:
    """Pure pursuit: of the tractor forward, of the last trailer's axle in reverse (cascade).

    Parameters
    ----------
    lookahead, per_trailer, gain
        Reverse look-ahead ``lookahead + per_trailer * (k - 1) + gain * |v|`` (m) along the
        last trailer's path.  The defaults track the planned reverse manoeuvres of the shipped
        maps within the acceptance bounds; a reverse that *starts* 0.3 m off the path at
        2 m/s needs about twice the look-ahead (4 m + 1 s, plus 2 m for a second trailer)
        or it swings into a jackknife, and with that look-ahead the last trailer converges
        too slowly to end a dock manoeuvre within 0.15 m (see the tests).
    q_hitch, r
        Weights of the inner LQR on the hitch-angle errors.
    forward
        The car's pure pursuit for the tractor going forward.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> st = truck.in_line([[x, 0.0, np.pi] for x in np.linspace(20, 0, 41)])
    >>> seg = ArticulatedSegment(truck, st, -1, np.ones(41))
    >>> pp = ArticulatedPurePursuit()
    >>> obs = ArticulatedObservation.at(seg, np.array([15.0, 0.0, np.pi, np.pi + 0.1]),
    ...                                 speed=-1.0)
    >>> pp.steer(obs) < 0   # the trailer swung left (seen backwards): pull its hitch over
    True
    """

    lookahead: float = 2.0
    per_trailer: float = 0.0
    gain: float = 0.5
    q_hitch: float = 5.0
    r: float = 0.5
    forward: PurePursuit = field(default_factory=PurePursuit)
    name: str = "pure-pursuit"

    def reset(self) -> None:
        """Nothing to forget.

        Examples
        --------
        >>> ArticulatedPurePursuit().reset()
        """

    def steer(self, obs: ArticulatedObservation) -> float:
        """The steering angle (vehicle frame) for ``obs``.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> ArticulatedPurePursuit().steer(ArticulatedObservation.at(seg, v.in_line([1, 0, 0])[0]))
        0.0
        """
        if obs.gear > 0:
            return float(self.forward.steer(obs.car_view()))
        veh = obs.vehicle
        last = obs.segment.last
        pose = veh.body_poses(obs.state)[0, -1]
        heading = float(pose[2]) + math.pi           # the last axle's direction of motion
        p = last.project(float(pose[0]), float(pose[1]), obs.projection.index)
        ld = (self.lookahead + self.per_trailer * (veh.n_trailers - 1)
              + self.gain * abs(obs.speed))
        tx, ty, _, _ = last.sample(p.s + ld)
        rx, ry, rh, _ = last.sample(p.s)
        # curvature of the last axle's motion: the reference's plus the pursuit correction
        kappa = (p.curvature + _pursuit(tx - pose[0], ty - pose[1], heading)
                 - _pursuit(tx - rx, ty - ry, rh))
        c_max = math.tan(obs.max_steer) / veh.wheelbase
        # yaw per signed metre = - motion curvature when reversing
        c0, phi_star = steady_hitch_angles(veh, -kappa, c_max)
        phi = np.asarray(veh.hitch_angles(obs.state)[0])
        K = self._inner_gain(veh, phi_star, c0, obs)
        tan_ff = veh.wheelbase * c0
        return math.atan(tan_ff) - float(K[0] @ (phi - phi_star))

    def _inner_gain(self, veh: CarWithTrailers, phi_star: FloatArray, c0: float,
                    obs: ArticulatedObservation) -> FloatArray:
        """LQR gain on the hitch angles linearized at ``phi_star`` (reversing)."""
        ref = np.concatenate([[0.0, 0.0, 0.0], -np.cumsum(phi_star)])
        v = -max(abs(obs.speed), 0.3)
        A, B = error_model(veh, ref, v, math.atan(veh.wheelbase * c0))
        k = veh.n_trailers
        # hitch angle i = psi_{i-1} - psi_i: a change of coordinates of the heading rows
        T = np.zeros((k, k + 1))
        for i in range(k):
            T[i, i], T[i, i + 1] = 1.0, -1.0
        Ah = _hitch_system(A[1:, 1:], k)
        Bh = T @ B[1:]
        Ad, Bd = discretize_zoh(Ah, Bh, obs.dt)
        Q = self.q_hitch * np.eye(k)
        Q[-1, -1] *= 4.0
        return discrete_lqr_gain(Ad, Bd, Q, np.array([[self.r]]))


def _hitch_system(H: FloatArray, k: int) -> FloatArray:
    """The heading-rate Jacobian ``H (k+1, k+1)`` in hitch angles: the rates depend on the
    hitch angles only, so ``d phi' / d phi = T H S`` with ``S`` mapping hitch angles to
    headings (``yaw_0 = 0``, ``yaw_i = -sum phi_1..i``)."""
    T = np.zeros((k, k + 1))
    S = np.zeros((k + 1, k))
    for i in range(k):
        T[i, i], T[i, i + 1] = 1.0, -1.0
        S[i + 1:, i] = -1.0
    return T @ H @ S


def _pursuit(dx: float, dy: float, heading: float) -> float:
    """Curvature of the circle tangent to ``heading`` at the origin through ``(dx, dy)``."""
    alpha = math.atan2(dy, dx) - heading
    return 2.0 * math.sin(alpha) / max(math.hypot(dx, dy), 1e-6)
