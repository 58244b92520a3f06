"""A lower bound on the cross-track error of any controller that starts off the path.

A car that starts ``e0`` metres beside its path and ``psi0`` off its heading cannot be back on
it at once: it turns no tighter than its minimum turning radius, so it needs an S-curve of
some metres, and the squared error it accumulates on the way is a floor under the
distance-weighted RMS of the whole drive, whatever the controller.

:func:`offset_rms_bound` computes that floor numerically.  Along the first gear segment (the
only one the start offset is driven on; every later one contributes ``>= 0``) the exact
path-frame kinematics of the rear axle, with the reference arc length ``s`` as the
independent variable, are::

    de/ds   = (1 - kappa e) tan(psi)
    dpsi/ds = (1 - kappa e) u / cos(psi) - kappa        |u| <= 1 / R_min

with the car's curvature ``u`` as the control and the segment's own curvature ``kappa`` (a path
curving towards the offset side helps, and this counts it).  The integral the RMS is made of
is ``integral e^2 d(distance driven)``, ``d(distance driven) = (1 - kappa e) / cos(psi) ds``.
It is minimised over ``u`` (explicit Euler on a ``step`` m grid, single shooting, the gradient
from the discrete adjoint, :func:`scipy.optimize.minimize` with L-BFGS-B and the curvature
bounds).  The steering-rate limit and the actuation delay are left out on purpose: at the start
the car stands still and may set its wheels before it moves, and it may drive as slowly as it
likes, so neither binds a controller that is free to choose its speed; leaving constraints out
only lowers the minimum, so the figure stays a lower bound.  The bound on the RMS is
``sqrt(min integral / drive length)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.tracking.profile import speed_profile
from nhplan.tracking.reference import Segment, segments
from nhplan.trajectory import Trajectory

__all__ = ["OffsetBound", "offset_rms_bound", "path_offset_bound"]

FloatArray = NDArray[np.float64]

#: Heading error (rad) beyond which a penalty wall rises (no correction of a 0.3 m offset
#: comes near it; it keeps the line search away from a car turned sideways).
PSI_MAX = 1.0
WALL = 1e4


@dataclass(frozen=True)
class OffsetBound:
    """The result of :func:`offset_rms_bound`.

    Attributes
    ----------
    integral
        Minimum of ``integral e^2 d(distance)`` over the first segment (m^3).
    length
        The drive length it is divided by (m).
    rms
        ``sqrt(integral / length)`` (m): no controller's whole-drive RMS is below it.
    e0, psi0
        The start's cross-track (m) and heading error (rad) in the motion frame.
    curvature
        ``(n,)`` the minimising car curvature along the grid (1/m).
    errors
        ``(n + 1,)`` the cross-track error it leaves along the grid (m).

    Examples
    --------
    >>> b = OffsetBound(0.1, 40.0, 0.05, 0.3, 0.0, np.zeros(1), np.zeros(2))
    >>> b.rms
    0.05
    """

    integral: float
    length: float
    rms: float
    e0: float
    psi0: float
    curvature: FloatArray
    errors: FloatArray


@numba.njit(cache=True, nogil=True)
def _rollout(u: FloatArray, kappa: FloatArray, e0: float, psi0: float,
             ds: float) -> tuple[FloatArray, FloatArray]:
    n = len(u)
    e = np.empty(n + 1)
    p = np.empty(n + 1)
    e[0], p[0] = e0, psi0
    for k in range(n):
        a = 1.0 - kappa[k] * e[k]
        c = math.cos(p[k])
        e[k + 1] = e[k] + ds * a * math.tan(p[k])
        p[k + 1] = p[k] + ds * (a * u[k] / c - kappa[k])
    return e, p


def _guess(kappa: FloatArray, e0: float, psi0: float, ds: float, umax: float) -> FloatArray:
    """A saturated PD law's curvatures: a start near the optimum (small first steps)."""
    u = np.empty(len(kappa))
    e, p = e0, psi0
    for k in range(len(kappa)):
        u[k] = min(max(kappa[k] - 0.5 * e - 1.2 * p, -umax), umax)
        a = 1.0 - kappa[k] * e
        e, p = e + ds * a * math.tan(p), p + ds * (a * u[k] / math.cos(p) - kappa[k])
    return u


@numba.njit(cache=True, nogil=True)
def _cost_grad(u: FloatArray, kappa: FloatArray, e0: float, psi0: float,
               ds: float) -> tuple[float, FloatArray]:
    """``sum e_k^2 (1 - kappa e_k) / cos(psi_k) ds`` over the grid and its gradient."""
    e, p = _rollout(u, kappa, e0, psi0, ds)
    n = len(u)
    kap = np.empty(n + 1)
    kap[:n] = kappa
    kap[n] = kappa[-1]
    a = 1.0 - kap * e
    c = np.cos(p)
    cost = np.sum(e * e * a / c) * ds
    # a wall at |psi| = PSI_MAX (inactive at any sensible correction; keeps cos(psi) > 0)
    over = np.maximum(np.abs(p) - PSI_MAX, 0.0)
    cost += WALL * np.sum(over * over) * ds
    wall = 2.0 * WALL * ds * over * np.sign(p)
    # the discrete adjoint: lam_k = dc_k/dx_k + (df/dx_k)^T lam_{k+1}
    grad = np.empty(n)
    le = ds * (2.0 * e[n] * a[n] - kap[n] * e[n] ** 2) / c[n]
    lp = ds * e[n] ** 2 * a[n] * math.sin(p[n]) / c[n] ** 2 + wall[n]
    for k in range(n - 1, -1, -1):
        ck, sk, ak, kk = c[k], math.sin(p[k]), a[k], kappa[k]
        grad[k] = lp * ds * ak / ck
        de_e = 1.0 - ds * kk * math.tan(p[k])
        de_p = ds * ak / ck ** 2
        dp_e = -ds * kk * u[k] / ck
        dp_p = 1.0 + ds * ak * u[k] * sk / ck ** 2
        ge = ds * (2.0 * e[k] * ak - kk * e[k] ** 2) / ck
        gp = ds * e[k] ** 2 * ak * sk / ck ** 2 + wall[k]
        le, lp = ge + de_e * le + dp_e * lp, gp + de_p * le + dp_p * lp
    return cost, grad


def offset_rms_bound(segment: Segment, x: float, y: float, yaw: float, turning_radius: float,
                     drive_length: float, *, step: float = 0.005,
                     max_length: float = 20.0) -> OffsetBound:
    """The least whole-drive RMS cross-track error (m) of a car starting at ``(x, y, yaw)``.

    Parameters
    ----------
    segment
        The first gear segment of the path (:func:`nhplan.tracking.segments`).
    x, y, yaw
        The start pose (rear axle, vehicle yaw).
    turning_radius
        The car's minimum turning radius (m).
    drive_length
        The length of the whole drive (m) the integral is divided by.
    step
        Grid step (m) along the segment.
    max_length
        Only the first ``max_length`` m of the segment are optimised over (later errors only
        add to the integral, so this keeps a lower bound).

    Examples
    --------
    >>> seg = Segment(np.array([[0, 0, 0], [60, 0, 0]]), 1, np.ones(2))
    >>> b = offset_rms_bound(seg, 0.0, 0.3, 0.087, 3.95, 60.0, step=0.02, max_length=8.0)
    >>> round(b.integral, 2), round(b.rms, 3)      # 0.3 m and 5 degrees off a straight path
    (0.12, 0.045)
    """
    if not turning_radius > 0 or not drive_length > 0 or not step > 0:
        raise InputError("turning_radius, drive_length and step must be > 0",
                         field="offset_rms_bound")
    start = segment.project(x, y, 0)
    e0 = start.cross_track
    psi0 = float((yaw + (0.0 if segment.gear > 0 else math.pi) - start.heading + math.pi)
                 % (2.0 * math.pi) - math.pi)
    span = min(segment.length - max(start.s, 0.0), max_length)
    n = max(math.ceil(span / step), 1)
    ds = span / n
    s = max(start.s, 0.0) + ds * np.arange(n)
    kappa = np.array([segment.curvature_at(v) for v in s])
    umax = 1.0 / turning_radius
    u0 = _guess(kappa, e0, psi0, ds, umax)
    res = scipy.optimize.minimize(
        _cost_grad, u0, args=(kappa, e0, psi0, ds), jac=True, method="L-BFGS-B",
        bounds=[(-umax, umax)] * n, options={"maxiter": 2000, "ftol": 1e-12, "gtol": 1e-10})
    u = np.asarray(res.x, dtype=float)
    integral = float(_cost_grad(u, kappa, e0, psi0, ds)[0])
    e, _ = _rollout(u, kappa, e0, psi0, ds)
    return OffsetBound(integral, float(drive_length), math.sqrt(integral / drive_length),
                       e0, psi0, u, e)


def path_offset_bound(path: Trajectory, turning_radius: float,
                      offset: tuple[float, float, float], **options: float) -> OffsetBound:
    """:func:`offset_rms_bound` for a whole path and a start ``offset``.

    ``offset`` is ``(dx, dy, dyaw)`` in the frame of the path's first pose (as
    :class:`~nhplan.tracking.SimulationConfig` takes it); the drive length is the path's.

    Examples
    --------
    >>> path = Trajectory.of([[x, 0, 0] for x in np.linspace(0, 30, 61)])
    >>> b = path_offset_bound(path, 3.95, (0.0, 0.3, 0.0), step=0.02, max_length=6.0)
    >>> round(b.e0, 3), b.length, 0.05 < b.rms < 0.06
    (0.3, 30.0, True)
    """
    first = path.states[0]
    dx, dy, dyaw = offset
    c, s = math.cos(first[2]), math.sin(first[2])
    seg = segments(speed_profile(path))[0]
    return offset_rms_bound(seg, float(first[0] + c * dx - s * dy),
                            float(first[1] + s * dx + c * dy), float(first[2] + dyaw),
                            turning_radius, float(path.length), **options)
