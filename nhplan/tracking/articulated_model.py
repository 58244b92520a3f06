"""The articulated path-error model: a car or truck pulling trailers along a gear segment.

The reference is a planned path of a :class:`~nhplan.CarWithTrailers`: states
``(x, y, yaw, yaw_1, .., yaw_k)``.  A gear segment of it (:class:`ArticulatedSegment`) is the
tractor's :class:`~nhplan.tracking.Segment` (the motion frame, for the projection and the speed
profile) plus the reference trailer headings along the tractor's arc length and the path each
trailer axle traces.

The error state (vehicle frame, signed speed ``v``, negative in reverse) is::

    z = (e, psi_0, psi_1, .., psi_k)

``e`` the tractor rear axle's distance to the left of its reference path (left of the
*vehicle's* heading), ``psi_0`` the tractor's heading error and ``psi_i`` trailer ``i``'s.
It is linearized about the reference at the projection: ``e' = v psi_0``; the heading rows are
the Jacobian of the articulated ODE (:meth:`~nhplan.CarWithTrailers.derivative`, the
equations :class:`~nhplan.dynamics.KinematicCarWithTrailers` integrates) at the reference
state and the feed-forward steer.
The coupling of ``e`` into the heading rows through the projection's speed (of order
``v kappa^2``) is left out.  Reverse driving is not folded into forward driving here: with
the trailers it is a different (unstable) system, and the signed speed carries that.

Examples
--------
>>> from nhplan.vehicles import vehicle
>>> truck = vehicle("truck-trailer")
>>> A, B = error_model(truck, np.zeros(4), speed=-1.0, steer=0.0)
>>> A.round(3).tolist()                      # reversing in line: the trailer diverges
[[0.0, -1.0, 0.0], [0.0, 0.0, 0.0], [0.0, -0.125, 0.125]]
>>> (B.round(3) + 0.0).tolist()
[[0.0], [-0.286], [0.0]]
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.tracking.reference import Segment
from nhplan.vehicles import CarWithTrailers

__all__ = ["ArticulatedSegment", "discretize_zoh", "error_model", "last_axle_row",
           "steady_hitch_angles"]

FloatArray = NDArray[np.float64]


class ArticulatedSegment:
    """One gear's stretch of an articulated path: the tractor's segment plus the trailers'.

    Parameters
    ----------
    vehicle
        The car with trailers.
    states
        ``(M, 3 + k)`` reference states of one gear.
    gear
        +1 forward, -1 reverse.
    speeds
        ``(M,)`` profile speed magnitudes.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> st = truck.in_line([[x, 0.0, 0.0] for x in np.linspace(0, 10, 11)])
    >>> seg = ArticulatedSegment(truck, st, 1, np.ones(11))
    >>> seg.tractor.length, seg.last.xy[0].tolist(), seg.trailer_yaws(3.0).tolist()
    (10.0, [-8.0, 0.0], [0.0])
    """

    def __init__(self, vehicle: CarWithTrailers, states: FloatArray, gear: int,
                 speeds: FloatArray) -> None:
        s = np.asarray(states, dtype=float)
        self.vehicle = vehicle
        self.states = s
        self.gear = 1 if gear >= 0 else -1
        self.tractor = Segment(s[:, :3], self.gear, speeds)
        self.yaws = np.unwrap(s[:, 2:], axis=0)  # tractor and trailer yaws, unwrapped
        poses = vehicle.body_poses(s)
        self.last = Segment(poses[:, -1], self.gear, speeds)

    @property
    def length(self) -> float:
        """The tractor's arc length (m).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> ArticulatedSegment(v, v.in_line([[0, 0, 0], [2, 0, 0]]), 1, np.ones(2)).length
        2.0
        """
        return self.tractor.length

    def reference(self, s: float) -> FloatArray:
        """The reference state ``(3 + k,)`` at the tractor's arc length ``s`` (clamped to the
        segment; yaws unwrapped).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [2, 0, 0]]), 1, np.ones(2))
        >>> seg.reference(1.0).tolist()
        [1.0, 0.0, 0.0, 0.0]
        """
        x, y, _, _ = self.tractor.sample(min(max(s, 0.0), self.length))
        ss = self.tractor.s
        yaws = [float(np.interp(s, ss, self.yaws[:, j])) for j in range(self.yaws.shape[1])]
        return np.array([x, y, *yaws])

    def trailer_yaws(self, s: float) -> FloatArray:
        """Reference trailer headings ``(k,)`` at the tractor's arc length ``s``.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("tug-2")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [2, 0, 0]]), 1, np.ones(2))
        >>> seg.trailer_yaws(0.5).tolist()
        [0.0, 0.0]
        """
        return self.reference(s)[3:]

    def yaw_rates(self, s: float, ds: float = 0.05) -> FloatArray:
        """``d yaw_j / d s`` ``(k + 1,)`` of every body along the tractor's arc length (1/m),
        by a central difference over ``ds`` (yaw per metre driven, not per motion metre).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> seg = ArticulatedSegment(v, v.in_line([[0, 0, 0], [2, 0, 0]]), 1, np.ones(2))
        >>> seg.yaw_rates(1.0).tolist()
        [0.0, 0.0]
        """
        a, b = max(s - ds, 0.0), min(s + ds, self.length)
        if b <= a:
            return np.zeros(self.yaws.shape[1])
        return (self.reference(b)[2:] - self.reference(a)[2:]) / (b - a)


def error_model(vehicle: CarWithTrailers, reference: ArrayLike, speed: ArrayLike,
                steer: ArrayLike, eps: float = 1e-6) -> tuple[FloatArray, FloatArray]:
    """Continuous ``A (..., 2 + k, 2 + k)`` and ``B (..., 2 + k, 1)`` of the error state
    (module docs) at reference states ``(..., 3 + k)``, signed speeds and steering angles
    (batched over the leading axis), by central differences of the articulated ODE
    (:meth:`~nhplan.CarWithTrailers.derivative`, one call for the whole batch).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> A, B = error_model(vehicle("car-trailer"), np.zeros(4), 1.0, 0.0)
    >>> A.shape, B.shape, round(float(A[0, 1]), 6)
    ((3, 3), (3, 1), 1.0)
    """
    ref = np.asarray(reference, dtype=float)
    one = ref.ndim == 1
    ref = np.atleast_2d(ref)
    m, d = ref.shape
    k = d - 3
    v = np.broadcast_to(np.asarray(speed, dtype=float), (m,))
    st = np.broadcast_to(np.asarray(steer, dtype=float), (m,))
    n_var = k + 2  # the k + 1 yaws and the steering angle
    x = np.repeat(ref[:, None, :], 2 * n_var, axis=1)
    u = np.repeat(np.stack([v, st], axis=1)[:, None, :], 2 * n_var, axis=1)
    for j in range(k + 1):
        x[:, 2 * j, 2 + j] += eps
        x[:, 2 * j + 1, 2 + j] -= eps
    u[:, -2, 1] += eps
    u[:, -1, 1] -= eps
    f = np.asarray(vehicle.derivative(x.reshape(-1, d), u.reshape(-1, 2)), dtype=float)
    f = f.reshape(m, 2 * n_var, d)[:, :, 2:]          # the yaw rates
    jac = (f[:, 0::2] - f[:, 1::2]) / (2.0 * eps)      # (m, variable, yaw rate)
    n = 2 + k
    A = np.zeros((m, n, n))
    B = np.zeros((m, n, 1))
    A[:, 0, 1] = v
    A[:, 1:, 1:] = np.swapaxes(jac[:, : k + 1], 1, 2)
    B[:, 1:, 0] = jac[:, k + 1]
    return (A[0], B[0]) if one else (A, B)


def discretize_zoh(A: FloatArray, B: FloatArray, dt: float,
                   order: int = 6) -> tuple[FloatArray, FloatArray]:
    """Zero-order-hold ``(Ad, Bd)`` of ``(..., n, n)`` and ``(..., n, 1)`` over ``dt``, batched:
    ``exp([[A, B], [0, 0]] dt)`` by its power series to ``order`` terms.

    :func:`nhplan.dynamics.discretize` computes the same through :func:`scipy.linalg.expm`;
    the control loop calls this one, for a batch of small matrices with ``|A| dt`` about 0.1
    (the series' error is then below 1e-10), where ``expm``'s per-matrix cost dominated the
    MPC step.

    Examples
    --------
    >>> A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    >>> Ad, Bd = discretize_zoh(A, B, 0.5)
    >>> Ad.tolist(), Bd.tolist()
    ([[1.0, 0.5], [0.0, 1.0]], [[0.125], [0.5]])
    """
    n = A.shape[-1]
    M = np.zeros((*A.shape[:-2], n + 1, n + 1))
    M[..., :n, :n] = A * dt
    M[..., :n, n:] = B * dt
    E = np.broadcast_to(np.eye(n + 1), M.shape).copy()
    term = E.copy()
    for i in range(1, order + 1):
        term = term @ M / i
        E += term
    return E[..., :n, :n], E[..., :n, n:]


def last_axle_row(vehicle: CarWithTrailers, reference: FloatArray) -> FloatArray:
    """The row ``c (2 + k,)`` with ``c . z`` the last trailer axle's sideways displacement
    (left of its reference heading) for a small error ``z``.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> last_axle_row(vehicle("truck-trailer"), np.zeros(4)).round(6).tolist()
    [1.0, 0.0, -8.0]
    """
    r = np.asarray(reference, dtype=float)
    yaws = r[2:]
    k = vehicle.n_trailers
    nk = np.array([-math.sin(yaws[-1]), math.cos(yaws[-1])])
    row = np.zeros(2 + k)
    row[0] = float(nk @ np.array([-math.sin(yaws[0]), math.cos(yaws[0])]))
    offsets = vehicle.offsets
    for j in range(k + 1):
        arm = (offsets[j] if j < k else 0.0) - (vehicle.trailers[j - 1].length if j else 0.0)
        nj = np.array([-math.sin(yaws[j]), math.cos(yaws[j])])
        row[1 + j] = arm * float(nk @ nj)
    return row


def _chain(vehicle: CarWithTrailers, c0: float) -> tuple[float, FloatArray] | None:
    """Steady turning with tractor curvature ``c0`` (yaw per signed metre): the last axle's
    curvature and the hitch angles, or ``None`` if no steady state exists."""
    c = c0
    phis = np.empty(vehicle.n_trailers)
    for i, (t, h) in enumerate(zip(vehicle.trailers, vehicle.offsets, strict=True)):
        # all bodies turn at the same rate: sin(phi) + h c cos(phi) = d c
        r = math.hypot(1.0, h * c)
        arg = t.length * c / r
        if abs(arg) >= 1.0:
            return None
        phi = math.asin(arg) - math.atan2(h * c, 1.0)
        phis[i] = phi
        den = math.cos(phi) - h * c * math.sin(phi)
        if den <= 1e-9:
            return None
        c = c / den
    return c, phis


def steady_hitch_angles(vehicle: CarWithTrailers, last_curvature: float,
                        max_curvature: float) -> tuple[float, FloatArray]:
    """The tractor curvature and hitch angles ``(k,)`` at which every body turns steadily and
    the last trailer's axle follows ``last_curvature`` (yaw per signed metre of that axle);
    clamped to the tractor's ``|curvature| <= max_curvature``.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> c0, phi = steady_hitch_angles(vehicle("truck-trailer"), 0.05, 0.2)
    >>> round(c0, 4), round(math.degrees(float(phi[0])), 2)       # tan(phi) = d c
    (0.0464, 21.8)
    """
    import scipy.optimize

    def last(c0: float) -> float:
        got = _chain(vehicle, c0)
        return math.copysign(1e3, c0) if got is None else got[0]

    hi = max_curvature
    while _chain(vehicle, hi) is None and hi > 1e-6:
        hi *= 0.95
    if last_curvature >= last(hi):
        c0 = hi
    elif last_curvature <= last(-hi):
        c0 = -hi
    else:
        c0 = float(scipy.optimize.brentq(lambda c: last(c) - last_curvature, -hi, hi,
                                         xtol=1e-10))
    got = _chain(vehicle, c0)
    assert got is not None
    return c0, got[1]
