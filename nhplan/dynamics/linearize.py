"""Linearization ``xdot ~ A dx + B du`` about ``(x, u)`` and its discretization, for LQR.

Examples
--------
>>> from nhplan.dynamics import KinematicCar
>>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
>>> A, B = linearize(car, [0.0, 0.0, 0.0], [1.0, 0.0])
>>> Ad, Bd = discretize(A, B, 0.1)
>>> np.round(Ad, 12).tolist()
[[1.0, 0.0, 0.0], [0.0, 1.0, 0.1], [0.0, 0.0, 1.0]]
>>> np.round(Bd[1], 12).tolist()   # the steer input reaches y through yaw: dt^2 / (2 L)
[0.0, 0.0025]
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from nhplan.dynamics.integrators import check_dt
from nhplan.dynamics.models import DifferentiableModel, DynamicsModel
from nhplan.errors import InputError

__all__ = ["discretize", "finite_difference_jacobians", "linearize"]

FloatArray = NDArray[np.float64]


def finite_difference_jacobians(
    model: DynamicsModel, x: ArrayLike, u: ArrayLike, eps: float | None = None
) -> tuple[FloatArray, FloatArray]:
    """Central-difference ``A (..., n, n)`` and ``B (..., n, m)`` of ``model`` at ``(x, u)``.

    Each coordinate ``z`` is perturbed by ``eps * max(1, |z|)``; the default ``eps`` (the cube
    root of machine epsilon, about ``6e-6``) balances truncation (``O(eps^2)``) and rounding
    (``O(1e-16 / eps)``) errors, leaving ~1e-10 for smooth models.

    Examples
    --------
    >>> from nhplan.dynamics import KinematicCar
    >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
    >>> A, B = finite_difference_jacobians(car, [0.0, 0.0, 0.0], [1.0, 0.0])
    >>> round(float(A[1, 2]), 8), round(float(B[2, 1]), 8)
    (1.0, 0.5)
    """
    e = float(np.cbrt(np.finfo(float).eps)) if eps is None else float(eps)
    if not (np.isfinite(e) and e > 0):
        raise InputError(f"must be > 0, got {eps}", field="eps")
    xs = np.asarray(x, dtype=float)
    us = np.asarray(u, dtype=float)
    shape = np.broadcast_shapes(xs.shape[:-1], us.shape[:-1])
    xs = np.broadcast_to(xs, (*shape, xs.shape[-1]))
    us = np.broadcast_to(us, (*shape, us.shape[-1]))

    def columns(z: FloatArray, call_with: bool) -> FloatArray:
        cols = []
        for i in range(z.shape[-1]):
            step = e * np.maximum(1.0, np.abs(z[..., i]))
            plus, minus = z.copy(), z.copy()
            plus[..., i] += step
            minus[..., i] -= step
            if call_with:
                df = model(xs, plus) - model(xs, minus)
            else:
                df = model(plus, us) - model(minus, us)
            cols.append(df / (2.0 * step[..., None]))
        return np.stack(cols, axis=-1)

    return columns(xs, False), columns(us, True)


def linearize(
    model: DynamicsModel, x: ArrayLike, u: ArrayLike, method: str = "auto"
) -> tuple[FloatArray, FloatArray]:
    """The Jacobians ``A = df/dx (..., n, n)`` and ``B = df/du (..., n, m)`` at ``(x, u)``.

    Parameters
    ----------
    model
        Any :class:`~nhplan.dynamics.DynamicsModel`.
    x, u
        States ``(..., n)`` and controls ``(..., m)``; leading axes broadcast.
    method
        ``"analytic"`` (the model's own :meth:`jacobians`), ``"finite_difference"`` (central
        differences, :func:`finite_difference_jacobians`) or ``"auto"``: analytic when the
        model is a :class:`~nhplan.dynamics.DifferentiableModel`, else finite differences.

    Examples
    --------
    >>> from nhplan.dynamics import SecondOrderCar
    >>> car = SecondOrderCar(2.0, 0.5, 0.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
    >>> A, B = linearize(car, np.zeros((4, 5)), [1.0, 0.0])
    >>> A.shape, B.shape
    ((4, 5, 5), (4, 5, 2))
    """
    if method == "finite_difference" or (
        method == "auto" and not isinstance(model, DifferentiableModel)
    ):
        return finite_difference_jacobians(model, x, u)
    if method in ("auto", "analytic"):
        if not isinstance(model, DifferentiableModel):
            raise InputError(
                f"{type(model).__name__} has no analytic jacobians; use 'finite_difference'",
                field="method",
            )
        return model.jacobians(x, u)
    raise InputError(
        f"unknown method {method!r}; known: analytic, auto, finite_difference", field="method"
    )


def discretize(
    A: ArrayLike, B: ArrayLike, dt: float, method: str = "zoh"
) -> tuple[FloatArray, FloatArray]:
    """Discrete-time ``(Ad, Bd)`` with ``dx[k+1] = Ad dx[k] + Bd du[k]`` for steps of ``dt``.

    ``"zoh"`` (zero-order hold, exact for the linear system with ``du`` held over each step):
    ``expm([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]`` via :func:`scipy.linalg.expm` (batched
    over leading axes).  ``"euler"``: ``Ad = I + A dt``, ``Bd = B dt`` (first order in ``dt``,
    cheaper; what an Euler-integrated controller sees).

    Examples
    --------
    >>> Ad, Bd = discretize([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], 0.5)
    >>> Ad.tolist(), Bd.tolist()    # the double integrator
    ([[1.0, 0.5], [0.0, 1.0]], [[0.125], [0.5]])
    >>> discretize([[0.0]], [[1.0]], 0.5, method="tustin")
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'method': unknown discretization 'tustin'; known: euler, zoh
    """
    h = check_dt(dt)
    a = np.asarray(A, dtype=float)
    b = np.asarray(B, dtype=float)
    if a.ndim < 2 or a.shape[-1] != a.shape[-2]:
        raise InputError(f"must be square (..., n, n), got {a.shape}", field="A")
    n = a.shape[-1]
    if b.ndim < 2 or b.shape[-2] != n:
        raise InputError(f"expected shape (..., {n}, m), got {b.shape}", field="B")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise InputError("contains NaN or infinite values", field="A" if not np.all(
            np.isfinite(a)) else "B")
    lead = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    a = np.broadcast_to(a, (*lead, n, n))
    m = b.shape[-1]
    b = np.broadcast_to(b, (*lead, n, m))
    if method == "euler":
        return np.eye(n) + a * h, b * h
    if method != "zoh":
        raise InputError(f"unknown discretization {method!r}; known: euler, zoh", field="method")
    big = np.zeros((*lead, n + m, n + m))
    big[..., :n, :n] = a * h
    big[..., :n, n:] = b * h
    e = scipy.linalg.expm(big)
    return e[..., :n, :n], e[..., :n, n:]
