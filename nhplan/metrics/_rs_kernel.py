"""Compiled (numba) core of the Reeds-Shepp metric, in units of the turning radius.

Imported lazily by :mod:`nhplan.metrics.reeds_shepp`; compilation is cached on disk.

The goal is expressed in the start's frame and divided by the radius, giving ``(x, y, phi)``.
Eleven base formulas of Reeds & Shepp (1990, section 8: 8.1, 8.2, 8.3, 8.7, 8.8, 8.9, 8.10,
8.11, and the "backwards" use of 8.3, 8.9 and 8.10 on the reversed problem) are each evaluated on
four symmetric copies of the problem: as is, time-flipped ``(-x, y, -phi)`` (every gear
reversed), reflected ``(x, -y, -phi)`` (left and right swapped) and both ``(-x, -y, phi)``.
That gives ``N_CAND = 44`` candidate paths covering all 48 words of the sufficient family; the
shortest feasible one is the Reeds-Shepp path.  Candidate ``k`` uses base formula ``k // 4`` and
symmetry ``k % 4``; its steering letters are in :data:`LETTERS` (1 = L, 0 = S, -1 = R, 2 = none).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from nhplan.metrics import _jit
from nhplan.metrics._fastmath import atan2, sincos

_jit.ensure_cache_dir()  # before the first @njit(cache=True): numba picks the cache then

PI = math.pi
HALF_PI = 0.5 * math.pi
TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI
#: Slack on the sign conditions of the formulas (rounding noise), as in the paper's use.
ZERO = 10.0 * float(np.finfo(np.float64).eps)
N_CAND = 44

# Steering letters of the 11 base formulas before reflection (2 = unused slot).
_BASE_LETTERS = np.array(
    [
        [1, 0, 1, 2, 2],  # 8.1   L S L
        [1, 0, -1, 2, 2],  # 8.2   L S R
        [1, -1, 1, 2, 2],  # 8.3   L R L
        [1, -1, 1, 2, 2],  # 8.3 backwards
        [1, -1, 1, -1, 2],  # 8.7   L R L R
        [1, -1, 1, -1, 2],  # 8.8   L R L R
        [1, -1, 0, 1, 2],  # 8.9   L R S L
        [1, -1, 0, -1, 2],  # 8.10  L R S R
        [1, 0, -1, 1, 2],  # 8.9 backwards   L S R L
        [-1, 0, -1, 1, 2],  # 8.10 backwards  R S R L
        [1, -1, 0, 1, -1],  # 8.11  L R S L R
    ],
    dtype=np.int8,
)


def _letters() -> np.ndarray:
    out = np.empty((N_CAND, 5), dtype=np.int8)
    for k in range(N_CAND):
        base = _BASE_LETTERS[k // 4].copy()
        if k % 4 >= 2:  # reflection swaps left and right
            base = np.where(base == 2, 2, -base).astype(np.int8)
        out[k] = base
    return out


#: Steering letters of each candidate (1 = L, 0 = S, -1 = R, 2 = no segment).
LETTERS = _letters()


@njit(cache=True, forceinline=True)
def _m2pi(a: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return a - TWO_PI * math.floor(a * INV_TWO_PI + 0.5)


@njit(cache=True, forceinline=True)
def _tau_omega(
    u: float, v: float, xi: float, eta: float, phi: float
) -> tuple[float, float]:
    delta = _m2pi(u - v)
    su, cu = sincos(u)
    sd, cd = sincos(delta)
    a = su - sd
    b = cu - cd - 1.0
    t1 = atan2(eta * a - xi * b, xi * a + eta * b)
    t2 = 2.0 * (cd - sincos(v)[1] - cu) + 3.0
    tau = _m2pi(t1 + PI) if t2 < 0.0 else _m2pi(t1)
    return tau, _m2pi(tau - u + v - phi)


@njit(cache=True)
def _base(
    f: int, x: float, y: float, phi: float, s: float, c: float, seg: np.ndarray
) -> bool:
    """Evaluate base formula ``f`` on ``(x, y, phi)``; write its 5 signed segments to ``seg``.

    ``s, c`` are ``sin(phi), cos(phi)``.
    """
    seg[3] = 0.0
    seg[4] = 0.0
    if f == 0:  # 8.1 L+ S+ L+
        xi = x - s
        eta = y - 1.0 + c
        u = math.sqrt(xi * xi + eta * eta)
        t = atan2(eta, xi)
        if t < -ZERO:
            return False
        v = _m2pi(phi - t)
        seg[0] = t
        seg[1] = u
        seg[2] = v
        return v >= -ZERO
    if f == 1:  # 8.2 L+ S+ R+
        xi = x + s
        eta = y - 1.0 - c
        r2 = xi * xi + eta * eta
        if r2 < 4.0:
            return False
        u = math.sqrt(r2 - 4.0)
        t = _m2pi(atan2(eta, xi) + atan2(2.0, u))
        v = _m2pi(t - phi)
        seg[0] = t
        seg[1] = u
        seg[2] = v
        return t >= -ZERO and v >= -ZERO
    if f == 2 or f == 3:  # 8.3 L+ R- L(+/-); f == 3 is used on the reversed problem
        xi = x - s
        eta = y - 1.0 + c
        rho = math.sqrt(xi * xi + eta * eta)
        if rho > 4.0:
            return False
        u = -2.0 * math.asin(0.25 * rho)
        t = _m2pi(atan2(eta, xi) + 0.5 * u + PI)
        v = _m2pi(phi - t + u)
        if f == 2:
            seg[0] = t
            seg[2] = v
        else:
            seg[0] = v
            seg[2] = t
        seg[1] = u
        return t >= -ZERO and u <= ZERO
    if f == 4:  # 8.7 L+ R+ L- R-
        xi = x + s
        eta = y - 1.0 - c
        rho = 0.25 * (2.0 + math.sqrt(xi * xi + eta * eta))
        if rho > 1.0:
            return False
        u = math.acos(rho)
        t, v = _tau_omega(u, -u, xi, eta, phi)
        seg[0] = t
        seg[1] = u
        seg[2] = -u
        seg[3] = v
        return t >= -ZERO and v <= ZERO
    if f == 5:  # 8.8 L+ R- L- R+
        xi = x + s
        eta = y - 1.0 - c
        rho = (20.0 - (xi * xi + eta * eta)) / 16.0
        if rho < 0.0 or rho > 1.0:
            return False
        u = -math.acos(rho)
        if u < -HALF_PI:
            return False
        t, v = _tau_omega(u, u, xi, eta, phi)
        seg[0] = t
        seg[1] = u
        seg[2] = u
        seg[3] = v
        return t >= -ZERO and v >= -ZERO
    if f == 6 or f == 8:  # 8.9 L+ R-(pi/2) S- L-; f == 8 on the reversed problem
        xi = x - s
        eta = y - 1.0 + c
        rho = math.sqrt(xi * xi + eta * eta)
        if rho < 2.0:
            return False
        r = math.sqrt(rho * rho - 4.0)
        u = 2.0 - r
        t = _m2pi(atan2(eta, xi) + atan2(r, -2.0))
        v = _m2pi(phi - HALF_PI - t)
        if f == 6:
            seg[0] = t
            seg[1] = -HALF_PI
            seg[2] = u
            seg[3] = v
        else:
            seg[0] = v
            seg[1] = u
            seg[2] = -HALF_PI
            seg[3] = t
        return t >= -ZERO and u <= ZERO and v <= ZERO
    if f == 7 or f == 9:  # 8.10 L+ R-(pi/2) S- R-; f == 9 on the reversed problem
        xi = x + s
        eta = y - 1.0 - c
        rho = math.sqrt(xi * xi + eta * eta)
        if rho < 2.0:
            return False
        t = atan2(xi, -eta)
        u = 2.0 - rho
        v = _m2pi(t + HALF_PI - phi)
        if f == 7:
            seg[0] = t
            seg[1] = -HALF_PI
            seg[2] = u
            seg[3] = v
        else:
            seg[0] = v
            seg[1] = u
            seg[2] = -HALF_PI
            seg[3] = t
        return t >= -ZERO and u <= ZERO and v <= ZERO
    # 8.11 L+ R-(pi/2) S- L-(pi/2) R+
    xi = x + s
    eta = y - 1.0 - c
    rho = math.sqrt(xi * xi + eta * eta)
    if rho < 2.0:
        return False
    u = 4.0 - math.sqrt(rho * rho - 4.0)
    if u > ZERO:
        return False
    t = _m2pi(atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
    v = _m2pi(t - phi)
    seg[0] = t
    seg[1] = -HALF_PI
    seg[2] = u
    seg[3] = -HALF_PI
    seg[4] = v
    return t >= -ZERO and v >= -ZERO


@njit(cache=True)
def candidate(k: int, x: float, y: float, phi: float, seg: np.ndarray) -> bool:
    """Candidate ``k`` for ``(x, y, phi)``: signed segments into ``seg`` (5,); feasible?"""
    f = k // 4
    j = k % 4
    if f == 3 or f == 8 or f == 9:  # the reversed problem (goal to start, seen from the goal)
        s, c = sincos(phi)
        x, y = x * c + y * s, x * s - y * c
    if j == 1 or j == 3:
        x = -x
    if j >= 2:
        y = -y
    if j == 1 or j == 2:
        phi = -phi
    sp, cp = sincos(phi)
    good = _base(f, x, y, phi, sp, cp, seg)
    if j == 1 or j == 3:
        for i in range(5):
            seg[i] = -seg[i]
    return good


@njit(cache=True)
def candidates(x: float, y: float, phi: float, segs: np.ndarray, ok: np.ndarray) -> None:
    """All 44 candidates: signed segments into ``segs`` (44, 5), feasibility into ``ok``."""
    for k in range(N_CAND):
        ok[k] = candidate(k, x, y, phi, segs[k])


@njit(cache=True, forceinline=True)
def _local(
    x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, radius: float
) -> tuple[float, float, float]:
    dx = x1 - x0
    dy = y1 - y0
    s, c = sincos(th0)
    return (c * dx + s * dy) / radius, (-s * dx + c * dy) / radius, _m2pi(th1 - th0)


@njit(cache=True)
def all_candidates(
    x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Candidates of one pair of poses: (44, 5) signed segments (radius units), (44,) ok."""
    segs = np.zeros((N_CAND, 5))
    ok = np.zeros(N_CAND, dtype=np.bool_)
    x, y, phi = _local(x0, y0, th0, x1, y1, th1, radius)
    candidates(x, y, phi, segs, ok)
    return segs, ok


@njit(cache=True)
def shortest(
    x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, radius: float
) -> tuple[int, float, float, float, float, float]:
    """Index of the shortest candidate and its 5 signed segments (radius units)."""
    x, y, phi = _local(x0, y0, th0, x1, y1, th1, radius)
    _, k = min_length(x, y, phi)
    seg = np.zeros(5)
    if k < 0 or not candidate(k, x, y, phi, seg):
        # At a feasibility boundary (a segment of length ~0) the pruned arithmetic of
        # min_length and the candidate formulas can round to different sides; then take the
        # shortest candidate the formulas themselves accept, so the segments always exist.
        k = -1
        best = np.inf
        tmp = np.zeros(5)
        for c in range(N_CAND):
            if candidate(c, x, y, phi, tmp):
                length = np.abs(tmp).sum()
                if length < best:
                    best = length
                    k = c
                    seg[:] = tmp
    return k, seg[0], seg[1], seg[2], seg[3], seg[4]


@njit(cache=True, forceinline=True)
def _mirror(th: float) -> float:
    """``atan2(eta, -xi)`` from ``th = atan2(eta, xi)`` (exact, without a second atan2)."""
    return PI - th if th >= 0.0 else -PI - th


@njit(cache=True, forceinline=True)
def _upd(length: float, k: int, best: float, kbest: int) -> tuple[float, int]:
    if length < best:
        return length, k
    return best, kbest


@njit(cache=True)
def min_length(x: float, y: float, phi: float) -> tuple[float, int]:
    """Length (radius units) and candidate index of the shortest path to ``(x, y, phi)``.

    The same 44 candidates as :func:`candidates`, but: work that the four symmetric copies share
    (circle-centre distances and angles) is computed once; the CSC words come first; and a word
    is skipped without any trigonometry when a lower bound (its straight or fixed parts plus the
    least turning its heading equation allows) cannot beat the best so far.  ``k`` is -1 if
    nothing is feasible (never for finite input).
    """
    s, c = sincos(phi)
    w0 = abs(_m2pi(phi))  # least total turning of words with t +- v = +-phi
    wm = abs(_m2pi(phi - HALF_PI))  # CCSC words of the copies that see +phi
    wp = abs(_m2pi(phi + HALF_PI))  # ... and of those that see -phi
    best = np.inf
    kbest = -1
    # ---- pass 1: CSC (8.1, 8.2) on the four copies of the forward problem
    for refl in range(2):
        Yr = -y if refl else y
        sr = -s if refl else s
        pr = -phi if refl else phi
        axi = x - sr
        aeta = Yr - 1.0 + c
        arho = math.sqrt(axi * axi + aeta * aeta)
        if arho + w0 < best:
            ath = atan2(aeta, axi)
            for tf in range(2):
                t = _mirror(ath) if tf else ath
                if t >= -ZERO:
                    v = _m2pi((-pr if tf else pr) - t)
                    if v >= -ZERO:
                        best, kbest = _upd(abs(t) + arho + abs(v), 2 * refl + tf, best, kbest)
        bxi = x + sr
        beta_ = Yr - 1.0 - c
        brho2 = bxi * bxi + beta_ * beta_
        if brho2 >= 4.0:
            u = math.sqrt(brho2 - 4.0)
            if u + w0 < best:
                # angle of the centre vector turned by atan2(2, u), for the copy and its flip
                rot = atan2(2.0, u)
                bth = atan2(beta_, bxi)
                for tf in range(2):
                    t = _m2pi((_mirror(bth) if tf else bth) + rot)
                    v = _m2pi(t - (-pr if tf else pr))
                    if t >= -ZERO and v >= -ZERO:
                        best, kbest = _upd(abs(t) + u + abs(v), 4 + 2 * refl + tf, best, kbest)
    # ---- pass 2: CCC, CCCC, CCSC, CCSCC on the forward and backward problems
    xb = x * c + y * s
    yb = x * s - y * c
    for back in range(2):
        X = xb if back else x
        Y = yb if back else y
        for refl in range(2):
            Yr = -Y if refl else Y
            sr = -s if refl else s
            pr = -phi if refl else phi
            axi = X - sr
            aeta = Yr - 1.0 + c
            arho2 = axi * axi + aeta * aeta
            arho = math.sqrt(arho2)
            bxi = X + sr
            beta_ = Yr - 1.0 - c
            brho2 = bxi * bxi + beta_ * beta_
            brho = math.sqrt(brho2)
            ath = 2.0 * PI  # computed on first use
            # 8.3 L R L (backwards: the same word read in reverse)
            if arho <= 4.0 and max(0.5 * arho, w0) < best:
                u = -2.0 * math.asin(0.25 * arho)
                ath = atan2(aeta, axi)
                for tf in range(2):
                    t = _m2pi((_mirror(ath) if tf else ath) + 0.5 * u + PI)
                    if t >= -ZERO:
                        v = _m2pi((-pr if tf else pr) - t + u)
                        k = (12 if back else 8) + 2 * refl + tf
                        best, kbest = _upd(abs(t) - u + abs(v), k, best, kbest)
            # 8.7 / 8.8 L R L R (only when the circles are close)
            if not back and brho2 <= 20.0:
                for tf in range(2):
                    bxj = -bxi if tf else bxi
                    ph = -pr if tf else pr
                    if brho <= 2.0:
                        u = math.acos(0.25 * (2.0 + brho))
                        if 2.0 * u < best:
                            t, v = _tau_omega(u, -u, bxj, beta_, ph)
                            if t >= -ZERO and v <= ZERO:
                                k = 16 + 2 * refl + tf
                                best, kbest = _upd(abs(t) + 2.0 * u + abs(v), k, best, kbest)
                    r16 = (20.0 - brho2) / 16.0
                    if 0.0 <= r16 <= 1.0:
                        u = -math.acos(r16)
                        if -2.0 * u < best:
                            t, v = _tau_omega(u, u, bxj, beta_, ph)
                            if t >= -ZERO and v >= -ZERO:
                                k = 20 + 2 * refl + tf
                                best, kbest = _upd(abs(t) - 2.0 * u + abs(v), k, best, kbest)
            # copies seeing +phi have heading equation t + v = phi - pi/2 (8.9) etc.
            wa = wp if refl else wm  # tf = 0 sees pr = -phi when reflected
            wb = wm if refl else wp
            # 8.9 L R S L (backwards: L S R L)
            if arho2 >= 8.0:
                r = math.sqrt(arho2 - 4.0)
                u = 2.0 - r
                if u <= ZERO and HALF_PI - u + min(wa, wb) < best:
                    if ath > PI:
                        ath = atan2(aeta, axi)
                    rot = atan2(r, -2.0)
                    for tf in range(2):
                        if HALF_PI - u + (wb if tf else wa) < best:
                            t = _m2pi((_mirror(ath) if tf else ath) + rot)
                            v = _m2pi((-pr if tf else pr) - HALF_PI - t)
                            if t >= -ZERO and v <= ZERO:
                                k = (32 if back else 24) + 2 * refl + tf
                                length = abs(t) + HALF_PI + abs(u) + abs(v)
                                best, kbest = _upd(length, k, best, kbest)
            # 8.10 L R S R (backwards: R S R L); angle of (-eta, xi)
            if brho2 >= 4.0:
                u = 2.0 - brho
                if HALF_PI - u + min(wa, wb) < best:
                    t0 = atan2(bxi, -beta_)
                    for tf in range(2):
                        if HALF_PI - u + (wb if tf else wa) < best:
                            t = -t0 if tf else t0
                            v = _m2pi(t + HALF_PI - (-pr if tf else pr))
                            if t >= -ZERO and v <= ZERO:
                                k = (36 if back else 28) + 2 * refl + tf
                                length = abs(t) + HALF_PI + abs(u) + abs(v)
                                best, kbest = _upd(length, k, best, kbest)
            # 8.11 L R S L R
            if not back and brho2 >= 20.0:
                u = 4.0 - math.sqrt(brho2 - 4.0)
                if u <= ZERO and PI - u + w0 < best:
                    for tf in range(2):
                        bxj = -bxi if tf else bxi
                        t = _m2pi(
                            atan2(
                                (4.0 - u) * bxj - 2.0 * beta_, -2.0 * bxj + (u - 4.0) * beta_
                            )
                        )
                        v = _m2pi(t - (-pr if tf else pr))
                        if t >= -ZERO and v >= -ZERO:
                            length = abs(t) + PI + abs(u) + abs(v)
                            best, kbest = _upd(length, 40 + 2 * refl + tf, best, kbest)
    return best, kbest


@njit(cache=True)
def distances(q0: np.ndarray, q1: np.ndarray, radius: float, out: np.ndarray) -> None:
    """Shortest Reeds-Shepp lengths (metres) of rows ``q0[i] -> q1[i]`` into ``out``."""
    for n in range(out.shape[0]):
        x, y, phi = _local(q0[n, 0], q0[n, 1], q0[n, 2], q1[n, 0], q1[n, 1], q1[n, 2], radius)
        out[n] = min_length(x, y, phi)[0] * radius


@njit(cache=True, parallel=True)
def distances_parallel(q0: np.ndarray, q1: np.ndarray, radius: float, out: np.ndarray) -> None:
    """:func:`distances` spread over the CPU cores (for large batches)."""
    for n in prange(out.shape[0]):
        x, y, phi = _local(q0[n, 0], q0[n, 1], q0[n, 2], q1[n, 0], q1[n, 1], q1[n, 2], radius)
        out[n] = min_length(x, y, phi)[0] * radius


@njit(cache=True)
def pair_distance(
    x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, radius: float
) -> float:
    """Shortest Reeds-Shepp length (metres) of one pair of poses."""
    x, y, phi = _local(x0, y0, th0, x1, y1, th1, radius)
    return min_length(x, y, phi)[0] * radius
