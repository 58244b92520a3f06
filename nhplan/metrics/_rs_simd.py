"""Branch-free (SIMD) batch Reeds-Shepp distance kernel (numba), in radius units.

The same 44 candidates as :mod:`nhplan.metrics._rs_kernel` (Reeds & Shepp formulas 8.1-8.11 on
the four symmetric copies of the forward and backward problems), but every candidate is
evaluated and selects keep the feasible ones, so the loop over pairs compiles to vector code.
Used for batches; the scalar kernel (with pruning) serves single pairs and builds the paths.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nhplan.metrics import _jit
from nhplan.metrics._fastmath import atan2v, sincosv

_jit.ensure_cache_dir()  # before the first @njit(cache=True): numba picks the cache then

PI = math.pi
HALF_PI = 0.5 * math.pi
TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI
ZERO = 10.0 * float(np.finfo(np.float64).eps)
INF = math.inf


@njit(cache=True, forceinline=True)
def _m2pi(a: float) -> float:
    return a - TWO_PI * math.floor(a * INV_TWO_PI + 0.5)


@njit(cache=True, forceinline=True)
def _tau_omega(
    u: float, v: float, xi: float, eta: float, phi: float
) -> tuple[float, float]:
    delta = _m2pi(u - v)
    su, cu = sincosv(u)
    sd, cd = sincosv(delta)
    cv = sincosv(v)[1]
    a = su - sd
    b = cu - cd - 1.0
    t1 = atan2v(eta * a - xi * b, xi * a + eta * b)
    t2 = 2.0 * (cd - cv - cu) + 3.0
    tau = _m2pi(t1 + PI) if t2 < 0.0 else _m2pi(t1)
    return tau, _m2pi(tau - u + v - phi)


@njit(cache=True, forceinline=True)
def _mirror(th: float) -> float:
    """``atan2(eta, -xi)`` from ``th = atan2(eta, xi)``."""
    return PI - th if th >= 0.0 else -PI - th


@njit(cache=True, forceinline=True)
def _c81(t: float, rho: float, P: float) -> float:
    v = _m2pi(P - t)
    return abs(t) + rho + abs(v) if (t >= -ZERO and v >= -ZERO) else INF


@njit(cache=True, forceinline=True)
def _c82(th: float, rot: float, u: float, P: float) -> float:
    t = _m2pi(th + rot)
    v = _m2pi(t - P)
    return abs(t) + u + abs(v) if (t >= -ZERO and v >= -ZERO) else INF


@njit(cache=True, forceinline=True)
def _c83(th: float, u: float, P: float) -> float:
    t = _m2pi(th + 0.5 * u + PI)
    v = _m2pi(P - t + u)
    return abs(t) - u + abs(v) if t >= -ZERO else INF


@njit(cache=True, forceinline=True)
def _c87(u: float, xi: float, eta: float, P: float) -> float:
    t, v = _tau_omega(u, -u, xi, eta, P)
    return abs(t) + 2.0 * u + abs(v) if (t >= -ZERO and v <= ZERO) else INF


@njit(cache=True, forceinline=True)
def _c88(u: float, xi: float, eta: float, P: float) -> float:
    t, v = _tau_omega(u, u, xi, eta, P)
    return abs(t) - 2.0 * u + abs(v) if (t >= -ZERO and v >= -ZERO) else INF


@njit(cache=True, forceinline=True)
def _c89(th: float, rot: float, u: float, P: float) -> float:
    t = _m2pi(th + rot)
    v = _m2pi(P - HALF_PI - t)
    length = abs(t) + HALF_PI + abs(u) + abs(v)
    return length if (t >= -ZERO and v <= ZERO) else INF


@njit(cache=True, forceinline=True)
def _c810(t: float, u: float, P: float) -> float:
    v = _m2pi(t + HALF_PI - P)
    length = abs(t) + HALF_PI + abs(u) + abs(v)
    return length if (t >= -ZERO and v <= ZERO) else INF


@njit(cache=True, forceinline=True)
def _c811(u: float, xi: float, eta: float, P: float) -> float:
    t = _m2pi(atan2v((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
    v = _m2pi(t - P)
    length = abs(t) + PI + abs(u) + abs(v)
    return length if (t >= -ZERO and v >= -ZERO) else INF


@njit(cache=True, forceinline=True)
def _fwd(X: float, Y: float, S: float, C: float, P: float) -> float:
    """Shortest of formulas 8.1-8.11 on one copy of the forward problem and on its time-flip
    ``(-X, Y, -P)``, which shares the circle-centre distances and (mirrored) angles."""
    axi = X - S  # A-type circle centre (8.1, 8.3, 8.9); the time-flip has (-axi, aeta)
    aeta = Y - 1.0 + C
    arho2 = axi * axi + aeta * aeta
    arho = math.sqrt(arho2)
    ath = atan2v(aeta, axi)
    athm = _mirror(ath)
    bxi = X + S  # B-type circle centre (8.2, 8.7, 8.8, 8.10, 8.11); time-flip (-bxi, beta)
    beta = Y - 1.0 - C
    brho2 = bxi * bxi + beta * beta
    brho = math.sqrt(brho2)
    bth = atan2v(beta, bxi)
    bthm = _mirror(bth)
    # 8.1 L+ S+ L+
    best = min(_c81(ath, arho, P), _c81(athm, arho, -P))
    # 8.2 L+ S+ R+
    u = math.sqrt(max(brho2 - 4.0, 0.0))
    rot = atan2v(2.0, u)
    length = min(_c82(bth, rot, u, P), _c82(bthm, rot, u, -P))
    best = min(best, length) if brho2 >= 4.0 else best
    # 8.3 L+ R- L
    q = 0.25 * arho
    u = -2.0 * atan2v(q, math.sqrt(max(1.0 - q * q, 0.0)))
    length = min(_c83(ath, u, P), _c83(athm, u, -P))
    best = min(best, length) if arho <= 4.0 else best
    # 8.7 L+ R+ L- R-
    rho = 0.25 * (2.0 + brho)
    rc = min(rho, 1.0)
    u = atan2v(math.sqrt(max(1.0 - rc * rc, 0.0)), rc)
    length = min(_c87(u, bxi, beta, P), _c87(u, -bxi, beta, -P))
    best = min(best, length) if rho <= 1.0 else best
    # 8.8 L+ R- L- R+
    rho = (20.0 - brho2) / 16.0
    rc = min(max(rho, 0.0), 1.0)
    u = -atan2v(math.sqrt(max(1.0 - rc * rc, 0.0)), rc)
    length = min(_c88(u, bxi, beta, P), _c88(u, -bxi, beta, -P))
    best = min(best, length) if (rho >= 0.0 and rho <= 1.0) else best
    # 8.9, 8.10
    best = min(best, _ccsc(arho2, ath, athm, bxi, beta, brho, P))
    # 8.11 L+ R-(pi/2) S- L-(pi/2) R+
    u = 4.0 - math.sqrt(max(brho2 - 4.0, 0.0))
    length = min(_c811(u, bxi, beta, P), _c811(u, -bxi, beta, -P))
    return min(best, length) if (brho2 >= 4.0 and u <= ZERO) else best


@njit(cache=True, forceinline=True)
def _ccsc(
    arho2: float, ath: float, athm: float, bxi: float, beta: float, brho: float, P: float
) -> float:
    """8.9 and 8.10 on a copy and its time-flip."""
    r = math.sqrt(max(arho2 - 4.0, 0.0))
    u = 2.0 - r
    rot = atan2v(r, -2.0)
    length = min(_c89(ath, rot, u, P), _c89(athm, rot, u, -P))
    best = length if (arho2 >= 4.0 and u <= ZERO) else INF
    t0 = atan2v(bxi, -beta)
    u = 2.0 - brho
    length = min(_c810(t0, u, P), _c810(-t0, u, -P))
    return min(best, length) if brho >= 2.0 else best


@njit(cache=True, forceinline=True)
def _back(X: float, Y: float, S: float, C: float, P: float) -> float:
    """Formulas 8.3, 8.9, 8.10 on a copy of the backward problem and its time-flip."""
    axi = X - S
    aeta = Y - 1.0 + C
    arho2 = axi * axi + aeta * aeta
    arho = math.sqrt(arho2)
    ath = atan2v(aeta, axi)
    athm = _mirror(ath)
    bxi = X + S
    beta = Y - 1.0 - C
    brho = math.sqrt(bxi * bxi + beta * beta)
    q = 0.25 * arho
    u = -2.0 * atan2v(q, math.sqrt(max(1.0 - q * q, 0.0)))
    length = min(_c83(ath, u, P), _c83(athm, u, -P))
    best = length if arho <= 4.0 else INF
    return min(best, _ccsc(arho2, ath, athm, bxi, beta, brho, P))


@njit(cache=True)
def _prepare(
    x0: np.ndarray,
    y0: np.ndarray,
    t0: np.ndarray,
    x1: np.ndarray,
    y1: np.ndarray,
    t1: np.ndarray,
    radius: float,
    w: np.ndarray,
) -> None:
    """Goal in the start frame (radius units): rows x, y, sin phi, cos phi, phi, xb, yb."""
    for i in range(x0.shape[0]):
        th0 = t0[i] - TWO_PI * math.floor((t0[i] + PI) * INV_TWO_PI)
        s0, c0 = sincosv(th0)
        dx = x1[i] - x0[i]
        dy = y1[i] - y0[i]
        x = (c0 * dx + s0 * dy) / radius
        y = (-s0 * dx + c0 * dy) / radius
        phi = _m2pi(t1[i] - t0[i])
        s, c = sincosv(phi)
        w[0, i] = x
        w[1, i] = y
        w[2, i] = s
        w[3, i] = c
        w[4, i] = phi
        w[5, i] = x * c + y * s  # the backward problem (goal to start, seen from the goal)
        w[6, i] = x * s - y * c


@njit(cache=True)
def _pass_fwd(w: np.ndarray, fx: float, fy: float, fs: float, best: np.ndarray) -> None:
    for i in range(best.shape[0]):
        length = _fwd(fx * w[0, i], fy * w[1, i], fs * w[2, i], w[3, i], fs * w[4, i])
        best[i] = min(best[i], length)


@njit(cache=True)
def _pass_back(w: np.ndarray, fx: float, fy: float, fs: float, best: np.ndarray) -> None:
    for i in range(best.shape[0]):
        length = _back(fx * w[5, i], fy * w[6, i], fs * w[2, i], w[3, i], fs * w[4, i])
        best[i] = min(best[i], length)


#: Copies (x, y, phi signs) handed to the passes: as is and reflected; each pass also
#: evaluates the time-flip of its copy.
COPIES = ((1.0, 1.0, 1.0), (1.0, -1.0, -1.0))


def distances_v(
    x0: np.ndarray,
    y0: np.ndarray,
    t0: np.ndarray,
    x1: np.ndarray,
    y1: np.ndarray,
    t1: np.ndarray,
    radius: float,
    out: np.ndarray,
) -> None:
    """Shortest Reeds-Shepp lengths (metres) over contiguous coordinate columns.

    One pass over the arrays per copy (as is / reflected, each with its time-flip) and problem
    direction; each pass is a branch-free loop that compiles to SIMD code.
    """
    w = np.empty((7, out.shape[0]))
    _prepare(x0, y0, t0, x1, y1, t1, radius, w)
    out[:] = np.inf
    for fx, fy, fs in COPIES:
        _pass_fwd(w, fx, fy, fs, out)
        _pass_back(w, fx, fy, fs, out)
    out *= radius
