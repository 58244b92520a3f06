"""Steering a car with trailers: LQR and LTV-MPC on the articulated error model, and pure
pursuit (the tractor forward, the last trailer's axle in reverse).

Unlike the car's controllers these return the steering angle in the *vehicle* frame (not
negated in reverse): reversing with trailers is a different system, not a mirrored one.

- :class:`ArticulatedLQR`: ``steer = ff - K z`` with ``z = (e, psi_0, .., psi_k)``
  (:mod:`nhplan.tracking.articulated_model`), ``K`` from
  :func:`scipy.linalg.solve_discrete_are` at the reference state of the projection; the cost
  weighs the tractor's and the last trailer axle's cross-track errors, the headings and the
  hitch-angle errors, the last trailer more in reverse.
- :class:`ArticulatedMPC`: the same model with the steering angle as a state and its rate as
  the input, linearized along the predicted reference over the horizon, steering and rate
  limits as constraints; a QP through OSQP.
- :class:`ArticulatedPurePursuit`: forward, the car's :class:`~nhplan.tracking.PurePursuit`
  steers the tractor (the trailers follow, stably); in reverse, pure pursuit on the last
  trailer's axle asks for a curvature of that axle, the steady hitch angles that give it are
  solved for (:func:`~nhplan.tracking.articulated_model.steady_hitch_angles`) and an inner
  LQR on the hitch angles steers the tractor to them (the cascade of Evestedt et al., 2016).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.tracking.articulated_model import (
    ArticulatedSegment,  # noqa: F401 (the examples use it)
    discretize_zoh,
    error_model,
)
from nhplan.tracking.articulated_observation import (
    ArticulatedController,
    ArticulatedObservation,
    state_weights,
)
from nhplan.tracking.articulated_pursuit import ArticulatedPurePursuit
from nhplan.tracking.controllers.lqr import discrete_lqr_gain
from nhplan.tracking.controllers.qp import SteeringQP, predicted_speeds
from nhplan.vehicles import CarWithTrailers

__all__ = [
    "ARTICULATED_CONTROLLERS",
    "ArticulatedController",
    "ArticulatedLQR",
    "ArticulatedMPC",
    "ArticulatedObservation",
    "ArticulatedPurePursuit",
    "make_articulated_controller",
]

FloatArray = NDArray[np.float64]


@dataclass
class ArticulatedLQR:
    """Discrete LQR on the articulated error model, re-solved at every step's reference.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> st = truck.in_line([[x, 0.0, np.pi] for x in np.linspace(20, 0, 41)])  # reversing
    >>> seg = ArticulatedSegment(truck, st, -1, np.ones(41))
    >>> obs = ArticulatedObservation.at(seg, np.array([15.0, 0.0, np.pi, np.pi + 0.1]),
    ...                                 speed=-1.0)
    >>> lqr = ArticulatedLQR()
    >>> bool(np.max(np.abs(lqr.closed_loop_eigenvalues(obs))) < 1)
    True
    """

    q_e: float = 1.0
    q_psi: float = 0.5
    q_last: float = 1.0
    q_hitch: float = 0.5
    reverse_gain: float = 4.0
    r: float = 1.0
    min_speed: float = 0.3
    lead_time: float = 0.25
    name: str = "lqr"
    _cache: dict[tuple[float, ...], FloatArray] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        for n in ("q_e", "q_psi", "q_last", "q_hitch", "reverse_gain", "r", "min_speed"):
            if not getattr(self, n) > 0:
                raise InputError(f"must be > 0, got {getattr(self, n)}", field=n)

    def reset(self) -> None:
        """Nothing to forget.

        Examples
        --------
        >>> ArticulatedLQR().reset()
        """

    def _key(self, obs: ArticulatedObservation) -> tuple[float, ...]:
        """The gain's schedule: gear, speed (0.1 m/s), feed-forward steer and the reference
        hitch angles (0.01 rad): the model depends on the yaws only through the hitch angles."""
        ref = obs.reference()
        v = obs.gear * max(abs(obs.speed), self.min_speed)
        phi = np.diff(-ref[2:])
        return (float(obs.gear), round(v, 1), round(obs.feedforward(), 2),
                *(round(float(p), 2) for p in phi), obs.dt)

    def _model(self, key: tuple[float, ...],
               vehicle: CarWithTrailers) -> tuple[FloatArray, FloatArray, FloatArray]:
        gear, v, ff, *phi, dt = key
        ref = np.concatenate([[0.0, 0.0, 0.0], -np.cumsum(phi)])
        A, B = error_model(vehicle, ref, v, ff)
        Ad, Bd = discretize_zoh(A, B, dt)
        Q = state_weights(vehicle, ref, int(gear), self.q_e, self.q_psi, self.q_last,
                     self.q_hitch, self.reverse_gain)
        return Ad, Bd, Q

    def gain(self, obs: ArticulatedObservation) -> FloatArray:
        """The ``(1, 2 + k)`` gain at the observation's reference (cached on its schedule).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> ArticulatedLQR().gain(ArticulatedObservation.at(seg, v.in_line([1, 0, 0])[0])).shape
        (1, 3)
        """
        key = self._key(obs)
        K = self._cache.get(key)
        if K is None:
            Ad, Bd, Q = self._model(key, obs.vehicle)
            K = discrete_lqr_gain(Ad, Bd, Q, np.array([[self.r]]))
            self._cache[key] = K
        return K

    def closed_loop_eigenvalues(self, obs: ArticulatedObservation) -> NDArray[np.complex128]:
        """Eigenvalues of ``Ad - Bd K`` at the observation's reference.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("tug-2")
        >>> seg = ArticulatedSegment(v, v.in_line([[9, 0, np.pi], [0, 0, np.pi]]), -1, np.ones(2))
        >>> obs = ArticulatedObservation.at(seg, v.in_line([5, 0, np.pi])[0], speed=-1.0)
        >>> bool(np.max(np.abs(ArticulatedLQR().closed_loop_eigenvalues(obs))) < 1)
        True
        """
        Ad, Bd, _ = self._model(self._key(obs), obs.vehicle)
        return np.asarray(np.linalg.eigvals(Ad - Bd @ self.gain(obs)))

    def steer(self, obs: ArticulatedObservation) -> float:
        """``ff - K z``, the feed-forward previewed ``lead_time`` seconds ahead (the steering
        is rate-limited: it must start turning before a curvature step to be centred on it).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> ArticulatedLQR().steer(ArticulatedObservation.at(seg, v.in_line([1, 0.3, 0])[0])) < 0
        True
        """
        K = self.gain(obs)
        ahead = obs.projection.s + abs(obs.speed) * self.lead_time
        return obs.feedforward(ahead) - float(K[0] @ obs.errors())


@dataclass
class ArticulatedMPC:
    """LTV-MPC on the articulated error model with the steering angle as a state (OSQP).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> v = vehicle("car-trailer")
    >>> seg = ArticulatedSegment(v, v.in_line([[x, 0, 0] for x in range(10)]), 1, np.ones(10))
    >>> mpc = ArticulatedMPC()
    >>> mpc.steer(ArticulatedObservation.at(seg, v.in_line([1, 0.3, 0])[0])) < 0
    True
    >>> mpc.last_status
    'solved'
    """

    horizon: int = 20
    step: float = 0.1
    q_e: float = 20.0
    q_psi: float = 5.0
    q_last: float = 20.0
    q_hitch: float = 5.0
    reverse_gain: float = 4.0
    q_steer: float = 0.05
    r_rate: float = 0.05
    terminal: float = 5.0
    name: str = "mpc"
    last_status: str = field(default="", init=False)
    _qp: SteeringQP | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if not (isinstance(self.horizon, int) and 2 <= self.horizon <= 200):
            raise InputError(f"must be an integer in 2..200, got {self.horizon}", field="horizon")
        for n in ("step", "q_e", "q_psi", "q_last", "q_hitch", "reverse_gain"):
            if not getattr(self, n) > 0:
                raise InputError(f"must be > 0, got {getattr(self, n)}", field=n)

    def reset(self) -> None:
        """Nothing to forget (the solver stays set up).

        Examples
        --------
        >>> ArticulatedMPC().reset()
        """

    def steer(self, obs: ArticulatedObservation) -> float:
        """Solve the QP and return the steering angle after one control period.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[x, 0, 0] for x in range(10)]), 1, np.ones(10))
        >>> abs(ArticulatedMPC().steer(ArticulatedObservation.at(seg, v.in_line([1, 0, 0])[0])))
        0.0
        """
        N, h = self.horizon, float(self.step)
        if self._qp is None or self._qp.horizon != N:
            self._qp = SteeringQP(N)
        seg, g = obs.segment, obs.gear
        veh = obs.vehicle
        # the reference along the horizon at the arc lengths the profile speeds reach
        arc, speeds = predicted_speeds(seg.tractor, obs.projection.s, obs.speed, h, N)
        refs = [seg.reference(s) for s in arc]
        vs = [g * max(v, 0.3) for v in speeds]
        ffs = [obs.feedforward(s) for s in arc]
        nz = 2 + veh.n_trailers
        nx = nz + 1
        x0 = np.concatenate([obs.errors(), [obs.steer]])
        Gam = np.zeros((N, nx, N))
        free = np.zeros((N, nx))
        g_prev, f_prev = np.zeros((nx, N)), x0
        Qs = []
        As, Bs = error_model(veh, np.array(refs[:N]), np.array(vs), np.array(ffs[:N]))
        Ads, Bds = discretize_zoh(As, Bs, h)
        for k in range(N):
            Ad, Bd = Ads[k], Bds[k]
            M = np.zeros((nx, nx))
            M[:nz, :nz], M[:nz, nz], M[nz, nz] = Ad, Bd[:, 0], 1.0
            g_k = M @ g_prev
            g_k[nz, k] += h
            f_k = M @ f_prev
            f_k[:nz] -= Bd[:, 0] * ffs[k]
            Gam[k], free[k] = g_k, f_k
            g_prev, f_prev = g_k, f_k
            Q = np.zeros((nx, nx))
            Q[:nz, :nz] = state_weights(veh, refs[k + 1], g, self.q_e, self.q_psi, self.q_last,
                                   self.q_hitch, self.reverse_gain)
            Q[nz, nz] = self.q_steer
            Qs.append(Q * (self.terminal if k == N - 1 else 1.0))
        P = self.r_rate * np.eye(N)
        q = np.zeros(N)
        for k in range(N):
            ref = np.zeros(nx)
            ref[nz] = ffs[k + 1]
            P += Gam[k].T @ Qs[k] @ Gam[k]
            q += Gam[k].T @ Qs[k] @ (free[k] - ref)
        rates, st0 = self._qp.solve(P, q, h, obs.steer, obs.max_steer, obs.max_steer_rate)
        self.last_status = self._qp.status
        if rates is None:
            return ffs[0]
        return float(st0 + obs.dt * rates[0])


#: The controllers for cars with trailers (``nhplan track --controller``).
ARTICULATED_CONTROLLERS = {
    "pure-pursuit": ArticulatedPurePursuit,
    "lqr": ArticulatedLQR,
    "mpc": ArticulatedMPC,
}


def make_articulated_controller(name: str) -> ArticulatedController:
    """A new articulated controller by name (case and ``-``/``_`` variants accepted).

    Examples
    --------
    >>> make_articulated_controller("MPC").name
    'mpc'
    >>> make_articulated_controller("stanley")
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'controller': no controller 'stanley' for cars with ...
    """
    key = str(name).strip().lower().replace("_", "-")
    factory = ARTICULATED_CONTROLLERS.get(key)
    if factory is None:
        known = ", ".join(sorted(ARTICULATED_CONTROLLERS))
        raise InputError(f"no controller {name!r} for cars with trailers; known: {known}",
                         field="controller")
    out: ArticulatedController = factory()
    return out
