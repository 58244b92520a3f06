"""Linear time-varying MPC with steering and steering-rate limits, solved by OSQP.

Over a horizon of ``horizon`` steps of ``step`` seconds the state ``(e, psi, steer)`` follows
the path-error model linearized about the reference at each predicted step (its speed from the
profile, its curvature at the predicted arc length, its feed-forward steer ``atan(L kappa)``)::

    e[k+1]     = e[k] + h v[k] psi[k]
    psi[k+1]   = psi[k] + h v[k] / (L cos^2 ff[k]) (steer[k] - ff[k])
    steer[k+1] = steer[k] + h rate[k]

The input is the steering rate.  The speeds along the horizon are the ones the simulation
commands, the profile's at the predicted arc length, reached at 1.5 m/s^2 at most: a lagging
model of the speed (a 0.5 s first-order lag) put the predicted curvature changes where the
car was not, and the loop swung out before every turn of the maze (RMS 7 cm from the
planned start, now 1 mm).  The states are eliminated (condensed form), leaving a QP in
the ``horizon`` rates: quadratic cost on ``e``, ``psi``, ``steer - ff`` and the rates; bounds
``|rate| <= max_steer_rate`` and ``|steer[k]| <= max_steer``.  The constraint matrix does not
change between calls, so one OSQP problem is set up once and only its cost and bounds are
updated, warm-started from the last solution (:class:`~nhplan.tracking.controllers.qp.SteeringQP`,
shared with the articulated MPC).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.tracking.controllers.base import Observation
from nhplan.tracking.controllers.qp import SteeringQP, predicted_speeds

__all__ = ["MPC"]

FloatArray = NDArray[np.float64]

#: Speed (m/s) below which the car counts as standing: it may set its wheels before moving.
STANDING = 0.05


@dataclass
class MPC:
    """LTV-MPC steering through OSQP (see the module documentation).

    Parameters
    ----------
    horizon
        Prediction steps.
    step
        Prediction step (s); by default the control period.
    q_e, q_psi, q_steer, r_rate
        Weights on cross-track error (m), heading error (rad), steering off the feed-forward
        (rad) and steering rate (rad/s); the last step's state weights are multiplied by
        ``terminal``.  The ratio of ``q_e`` to ``r_rate`` decides how hard the steering
        works: with 2 : 0.05 it moved at a seventh of its rate limit into a full-lock
        curve and lagged by 7 cm; 100 : 0.05 follows within 4 mm (the LQR's figure).

    Examples
    --------
    >>> from nhplan.tracking import Segment
    >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
    >>> mpc = MPC()
    >>> mpc.steer(Observation.at(seg, 1.0, 0.3, 0.0)) < 0
    True
    >>> mpc.last_status
    'solved'
    """

    horizon: int = 20
    step: float | None = 0.1
    q_e: float = 100.0
    q_psi: float = 3.0
    q_steer: float = 0.05
    r_rate: float = 0.05
    terminal: float = 5.0
    name: str = "mpc"
    last_status: str = field(default="", init=False)
    _qp: SteeringQP | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if not (isinstance(self.horizon, int) and 2 <= self.horizon <= 200):
            raise InputError(f"must be an integer in 2..200, got {self.horizon}", field="horizon")
        for n in ("q_e", "q_psi", "q_steer", "r_rate", "terminal"):
            if not getattr(self, n) >= 0:
                raise InputError(f"must be >= 0, got {getattr(self, n)}", field=n)
        if self.step is not None and not self.step > 0:
            raise InputError(f"must be > 0, got {self.step}", field="step")

    def reset(self) -> None:
        """Nothing to forget between segments (the solver stays set up).

        Examples
        --------
        >>> MPC().reset()
        """

    def steer(self, obs: Observation) -> float:
        """Solve the QP from ``obs`` and return the steering angle after one control period.

        Examples
        --------
        >>> from nhplan.tracking import Segment
        >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> abs(MPC().steer(Observation.at(seg, 1.0, 0.0, 0.0))) < 1e-3
        True
        """
        N = self.horizon
        h = obs.dt if self.step is None else float(self.step)
        L = obs.wheelbase
        if self._qp is None or self._qp.horizon != N:
            self._qp = SteeringQP(N)
        seg = obs.segment
        # speeds and curvatures along the horizon, from the profile at predicted arc lengths
        arc, v = predicted_speeds(seg, obs.projection.s, obs.speed, h, N)
        ff = np.array([math.atan(L * seg.curvature_at(s)) for s in arc])  # steps 0 .. N
        gain = h * v / (L * np.cos(ff[:N]) ** 2)
        # condensed prediction: x[k+1] = Phi[k] x0 + Gam[k] U + c[k], x = (e, psi, steer)
        x = np.array([obs.cross_track, obs.heading_error, obs.steer])
        Gam = np.zeros((N, 3, N))
        free = np.zeros((N, 3))
        g_prev = np.zeros((3, N))
        f_prev = x
        for k in range(N):
            g = np.empty((3, N))
            g[0] = g_prev[0] + h * v[k] * g_prev[1]
            g[1] = g_prev[1] + gain[k] * g_prev[2]
            g[2] = g_prev[2]
            g[2, k] += h
            f = np.array([f_prev[0] + h * v[k] * f_prev[1],
                          f_prev[1] + gain[k] * (f_prev[2] - ff[k]),
                          f_prev[2]])
            Gam[k], free[k] = g, f
            g_prev, f_prev = g, f
        w = np.tile([self.q_e, self.q_psi, self.q_steer], (N, 1))
        w[-1, :2] *= self.terminal
        ref = np.zeros((N, 3))
        ref[:, 2] = ff[1:]  # x[k + 1] against the feed-forward where it is predicted
        # cost sum_k w (Gam U + free - ref)^2 + r U^2
        G = Gam.reshape(N * 3, N)
        W = w.reshape(-1)
        P = G.T @ (W[:, None] * G) + self.r_rate * np.eye(N)
        q = G.T @ (W * (free - ref).reshape(-1))
        # the car sets its wheels before it moves (the simulation waits for them): standing,
        # the first step's steering is free within the lock, not bound by the rate
        standing = abs(obs.speed) < STANDING
        rates, st0 = self._qp.solve(P, q, h, obs.steer, obs.max_steer, obs.max_steer_rate,
                                    free_first=standing)
        self.last_status = self._qp.status
        if rates is None:
            return float(ff[0])
        return float(st0 + (h if standing else obs.dt) * rates[0])
