"""LQR on the linearized path-error model, gains from the discrete algebraic Riccati equation.

The path-error model of a car at speed ``v`` on a path of curvature ``kappa`` has the state
``(e, psi)`` (cross-track and heading error) and the control ``steer``::

    e'   = v sin(psi)
    psi' = v tan(steer) / L - v kappa cos(psi) / (1 - kappa e)

It is linearized about ``e = psi = 0`` and the feed-forward steer ``atan(L kappa)`` with
:func:`nhplan.dynamics.linearize`, discretized over the control period with
:func:`nhplan.dynamics.discretize` (zero-order hold), and ``K`` comes from
:func:`scipy.linalg.solve_discrete_are`.  Gains are scheduled on speed (cached per 0.1 m/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from nhplan.dynamics import discretize, linearize
from nhplan.errors import InputError
from nhplan.tracking.controllers.base import Observation

__all__ = ["LQR", "PathErrorModel", "discrete_lqr_gain"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PathErrorModel:
    """The path-error dynamics above as a :class:`~nhplan.dynamics.DifferentiableModel`.

    Examples
    --------
    >>> m = PathErrorModel(speed=2.0, curvature=0.0, wheelbase=2.0, max_steer=0.5)
    >>> m([0.0, 0.1], [0.0]).round(6).tolist()
    [0.199667, 0.0]
    >>> A, B = m.jacobians([0.0, 0.0], [0.0])
    >>> float(A[0, 1]), B.tolist()
    (2.0, [[0.0], [1.0]])
    """

    speed: float
    curvature: float
    wheelbase: float
    max_steer: float

    state_names = ("e", "psi")
    control_names = ("steer",)
    n_config = 2

    @property
    def low(self) -> FloatArray:
        """The steering lower bound ``(-max_steer,)``.

        Examples
        --------
        >>> PathErrorModel(1.0, 0.0, 2.0, 0.5).low.tolist()
        [-0.5]
        """
        return np.array([-self.max_steer])

    @property
    def high(self) -> FloatArray:
        """The steering upper bound ``(max_steer,)``.

        Examples
        --------
        >>> PathErrorModel(1.0, 0.0, 2.0, 0.5).high.tolist()
        [0.5]
        """
        return np.array([self.max_steer])

    @property
    def state_low(self) -> FloatArray:
        """No state limits: ``-inf``.

        Examples
        --------
        >>> PathErrorModel(1.0, 0.0, 2.0, 0.5).state_low.tolist()
        [-inf, -inf]
        """
        return np.full(2, -np.inf)

    @property
    def state_high(self) -> FloatArray:
        """No state limits: ``inf``.

        Examples
        --------
        >>> PathErrorModel(1.0, 0.0, 2.0, 0.5).state_high.tolist()
        [inf, inf]
        """
        return np.full(2, np.inf)

    @property
    def max_speed(self) -> float:
        """``|speed|``.

        Examples
        --------
        >>> PathErrorModel(-1.5, 0.0, 2.0, 0.5).max_speed
        1.5
        """
        return abs(self.speed)

    @property
    def min_turning_radius(self) -> float:
        """``wheelbase / tan(max_steer)``.

        Examples
        --------
        >>> round(PathErrorModel(1.0, 0.0, 2.0, 0.5).min_turning_radius, 3)
        3.661
        """
        return self.wheelbase / math.tan(self.max_steer)

    def __call__(self, x: ArrayLike, u: ArrayLike) -> FloatArray:
        """``(e', psi')`` for states ``(..., 2)`` and controls ``(..., 1)``."""
        s = np.asarray(x, dtype=float)
        c = np.asarray(u, dtype=float)
        out = np.empty((*np.broadcast_shapes(s.shape[:-1], c.shape[:-1]), 2))
        v, k = self.speed, self.curvature
        out[..., 0] = v * np.sin(s[..., 1])
        out[..., 1] = (v * np.tan(c[..., 0]) / self.wheelbase
                       - v * k * np.cos(s[..., 1]) / (1.0 - k * s[..., 0]))
        return out

    def saturate(self, x: FloatArray) -> FloatArray:
        """The state itself (no state limits).

        Examples
        --------
        >>> PathErrorModel(1.0, 0.0, 2.0, 0.5).saturate(np.zeros(2)).tolist()
        [0.0, 0.0]
        """
        return x

    def jacobians(self, x: ArrayLike, u: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Analytic ``A (..., 2, 2)`` and ``B (..., 2, 1)``.

        Examples
        --------
        >>> A, B = PathErrorModel(2.0, 0.0, 2.0, 0.5).jacobians([0.0, 0.0], [0.0])
        >>> float(A[0, 1]), float(B[1, 0])
        (2.0, 1.0)
        """
        s = np.asarray(x, dtype=float)
        c = np.asarray(u, dtype=float)
        shape = np.broadcast_shapes(s.shape[:-1], c.shape[:-1])
        v, k = self.speed, self.curvature
        e, psi = s[..., 0], s[..., 1]
        d = 1.0 - k * e
        A = np.zeros((*shape, 2, 2))
        A[..., 0, 1] = v * np.cos(psi)
        A[..., 1, 0] = -v * k * k * np.cos(psi) / (d * d)
        A[..., 1, 1] = v * k * np.sin(psi) / d
        B = np.zeros((*shape, 2, 1))
        B[..., 1, 0] = v / (self.wheelbase * np.cos(c[..., 0]) ** 2)
        return A, B


def discrete_lqr_gain(Ad: FloatArray, Bd: FloatArray, Q: FloatArray,
                      R: FloatArray) -> FloatArray:
    """The infinite-horizon discrete LQR gain ``K`` (``u = -K x``) of ``x' = Ad x + Bd u``
    with cost ``x Q x + u R u``: ``(R + Bd' P Bd)^-1 Bd' P Ad``, ``P`` from
    :func:`scipy.linalg.solve_discrete_are`.

    Examples
    --------
    >>> discrete_lqr_gain(np.eye(1), np.eye(1), np.eye(1), np.eye(1)).round(6).tolist()
    [[0.618034]]
    """
    P = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
    return np.asarray(np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad))


@dataclass
class LQR:
    """Discrete LQR on ``(e, psi)`` with weights ``Q = diag(q_e, q_psi)``, ``R = r``.

    Examples
    --------
    >>> lqr = LQR()
    >>> K = lqr.gain(speed=1.5, dt=0.05, wheelbase=2.7)
    >>> K.shape, bool(np.all(np.abs(lqr.closed_loop_eigenvalues(1.5, 0.05, 2.7)) < 1))
    ((1, 2), True)
    """

    q_e: float = 1.0
    q_psi: float = 0.6
    r: float = 1.2
    min_speed: float = 0.3
    lead_time: float = 0.25
    name: str = "lqr"
    _cache: dict[tuple[int, float, float, int], FloatArray] = field(
        default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        for n in ("q_e", "q_psi", "r", "min_speed"):
            if not getattr(self, n) > 0:
                raise InputError(f"must be > 0, got {getattr(self, n)}", field=n)

    def reset(self) -> None:
        """Nothing to forget (the gain cache stays).

        Examples
        --------
        >>> LQR().reset()
        """

    def discrete_model(self, speed: float, dt: float, wheelbase: float,
                       curvature: float = 0.0) -> tuple[FloatArray, FloatArray]:
        """``(Ad, Bd)`` of the linearized path-error model at ``speed`` over ``dt``.

        Examples
        --------
        >>> Ad, Bd = LQR().discrete_model(1.0, 0.1, 2.0)
        >>> Ad.round(6).tolist()
        [[1.0, 0.1], [0.0, 1.0]]
        """
        v = max(abs(speed), self.min_speed)
        model = PathErrorModel(v, curvature, wheelbase, 1.5)
        ff = math.atan(wheelbase * curvature)
        A, B = linearize(model, [0.0, 0.0], [ff])
        return discretize(A, B, dt)

    def gain(self, speed: float, dt: float, wheelbase: float) -> FloatArray:
        """The ``(1, 2)`` feedback gain at ``speed`` (cached per 0.1 m/s).

        Examples
        --------
        >>> float(LQR().gain(1.0, 0.05, 2.7)[0, 0]) > 0
        True
        """
        key = (round(max(abs(speed), self.min_speed) * 10), dt, wheelbase, 0)
        K = self._cache.get(key)
        if K is None:
            Ad, Bd = self.discrete_model(key[0] / 10.0, dt, wheelbase)
            K = discrete_lqr_gain(Ad, Bd, np.diag([self.q_e, self.q_psi]),
                                  np.array([[self.r]]))
            self._cache[key] = K
        return K

    def closed_loop_eigenvalues(self, speed: float, dt: float,
                                wheelbase: float) -> NDArray[np.complex128]:
        """Eigenvalues of ``Ad - Bd K``: inside the unit circle for a stable loop.

        Examples
        --------
        >>> bool(np.max(np.abs(LQR().closed_loop_eigenvalues(2.0, 0.05, 2.7))) < 1)
        True
        """
        Ad, Bd = self.discrete_model(speed, dt, wheelbase)
        return np.asarray(np.linalg.eigvals(Ad - Bd @ self.gain(speed, dt, wheelbase)))

    def steer(self, obs: Observation) -> float:
        """``atan(L kappa) - K (e, psi)``.

        Examples
        --------
        >>> from nhplan.tracking import Segment
        >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> LQR().steer(Observation.at(seg, 1.0, 0.3, 0.0)) < 0
        True
        """
        K = self.gain(obs.speed, obs.dt, obs.wheelbase)
        dx = K[0, 0] * obs.cross_track + K[0, 1] * obs.heading_error
        ff = obs.preview(self.lead_time) if self.lead_time > 0 else obs.feedforward
        return ff - float(dx)
