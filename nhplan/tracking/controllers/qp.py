"""The steering QP both MPCs solve (the car's and the articulated one), and the speeds they
predict along their horizon.

Over ``N`` steps of ``h`` seconds the unknowns are the steering rates ``u[0..N-1]``; the
steering angle is ``steer[k+1] = steer0 + h (u[0] + .. + u[k])``.  The bounds are
``|u| <= max_steer_rate`` and ``|steer[k+1]| <= max_steer``, so the constraint matrix is
``[I; h tril(1)]`` and does not change between calls: one OSQP problem is set up per
``(h, max_steer, max_steer_rate)`` and only its cost and bounds are updated, warm-started
from the last solution.  The cost (built by the controller from its own model) is scaled to a
unit diagonal before it is handed over: OSQP's tolerances are absolute, and with large error
weights it stopped "solved inaccurate".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse
from numpy.typing import NDArray

from nhplan.tracking.reference import Segment

__all__ = ["SteeringQP", "predicted_speeds"]

FloatArray = NDArray[np.float64]


@dataclass
class SteeringQP:
    """A rate- and angle-limited steering QP over ``horizon`` steps, solved by OSQP.

    Examples
    --------
    >>> qp = SteeringQP(3)
    >>> rates, start = qp.solve(np.eye(3), np.array([-1.0, 0.0, 0.0]), 0.1, 0.0, 0.5, 1.0)
    >>> qp.status, start, round(float(rates[0]), 3)    # the rate limit binds at 1 rad/s
    ('solved', 0.0, 1.0)
    """

    horizon: int
    status: str = field(default="", init=False)
    _solver: Any = field(default=None, init=False, repr=False)
    _key: tuple[float, float, float] | None = field(default=None, init=False, repr=False)
    _rows: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, np.intp), init=False,
                                    repr=False)
    _cols: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, np.intp), init=False,
                                    repr=False)

    def _setup(self, h: float, max_steer: float, rate: float) -> None:
        import osqp

        N = self.horizon
        # the triangle of P, column by column (OSQP wants the upper triangle in CSC order)
        cols, rows = np.nonzero(np.tril(np.ones((N, N))))
        self._rows, self._cols = rows, cols
        P = scipy.sparse.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(N, N))
        A = scipy.sparse.csc_matrix(np.vstack([np.eye(N), h * np.tril(np.ones((N, N)))]))
        lo = np.concatenate([np.full(N, -rate), np.full(N, -max_steer)])
        solver = osqp.OSQP()
        solver.setup(P, np.zeros(N), A, lo, -lo, verbose=False, warm_starting=True,
                     polishing=False, eps_abs=1e-5, eps_rel=1e-5, max_iter=4000)
        self._solver = solver
        self._key = (h, max_steer, rate)

    def solve(self, P: FloatArray, q: FloatArray, h: float, steer: float, max_steer: float,
              max_steer_rate: float, *, free_first: bool = False
              ) -> tuple[FloatArray | None, float]:
        """Minimise ``u P u / 2 + q u`` under the limits, from the steering angle ``steer``.

        ``P`` and ``q`` are scaled in place.  With ``free_first`` the first step's rate is
        bound only by the lock (a standing car may set its wheels before it moves).  Returns
        the rates (``None`` when OSQP found none) and the start angle, ``steer`` clipped to
        the lock; :attr:`status` is OSQP's.

        Examples
        --------
        >>> qp = SteeringQP(2)
        >>> rates, start = qp.solve(np.eye(2), np.zeros(2), 0.1, 0.9, 0.5, 1.0)
        >>> start, bool(np.allclose(rates, 0.0, atol=1e-4))
        (0.5, True)
        """
        N = self.horizon
        key = (h, max_steer, max_steer_rate)
        if self._solver is None or self._key != key:
            self._setup(*key)
        scale = 1.0 / max(float(np.max(np.diag(P))), 1e-12)
        P *= scale
        q *= scale
        st0 = min(max(steer, -max_steer), max_steer)
        rate = max_steer_rate
        lo = np.concatenate([np.full(N, -rate), np.full(N, -max_steer - st0)])
        hi = np.concatenate([np.full(N, rate), np.full(N, max_steer - st0)])
        if free_first:
            lo[0], hi[0] = -2.0 * max_steer / h, 2.0 * max_steer / h
        self._solver.update(Px=P[self._rows, self._cols], q=q, l=lo, u=hi)
        res = self._solver.solve(raise_error=False)
        self.status = str(res.info.status)
        if res.x is None or not np.all(np.isfinite(res.x)):
            return None, st0
        return np.asarray(res.x, dtype=float), st0


def predicted_speeds(seg: Segment, s: float, speed: float, h: float, n: int
                     ) -> tuple[FloatArray, FloatArray]:
    """The speeds the simulation commands along the horizon and where they take the car.

    From arc length ``s`` at ``speed`` (m/s, magnitude): at every step the profile's speed at
    the predicted arc length (at least 0.4 m/s or ``1.5 rem`` near the end, as commanded),
    reached at 1.5 m/s^2 at most.  Returns ``n + 1`` arc lengths (the first is ``s``) and the
    ``n`` speeds driven between them (each at least 0.05 m/s).

    Examples
    --------
    >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
    >>> s, v = predicted_speeds(seg, 1.0, 0.0, 0.1, 2)
    >>> v.round(2).tolist(), s.round(4).tolist()
    ([0.05, 0.2], [1.0, 1.0125, 1.04])
    """
    arc = np.empty(n + 1)
    v = np.empty(n)
    speed = max(abs(speed), 0.05)
    for k in range(n):
        arc[k] = s
        v[k] = speed
        rem = max(seg.length - s, 0.0)
        target = max(seg.speed_at(s), min(0.4, 1.5 * rem), 0.05)
        speed = max(min(target, speed + 1.5 * h), speed - 1.5 * h, 0.05)
        s += 0.5 * (v[k] + speed) * h
    arc[n] = s
    return arc, v
