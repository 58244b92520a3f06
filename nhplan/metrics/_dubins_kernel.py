"""Compiled (numba) core of the Dubins metric, in units of the turning radius.

Imported lazily by :mod:`nhplan.metrics.dubins` on the first call, so ``import nhplan`` does not
pay for numba.  Compilation is cached on disk (``cache=True``): a fresh environment compiles once.

Conventions (Shkel & Lumelsky): with ``d`` the distance between the positions divided by the
radius and ``theta`` the direction from start to goal position, ``alpha = th0 - theta`` and
``beta = th1 - theta`` (both taken modulo 2 pi).  A word's three segment lengths ``(t, p, q)``
are in radius units: ``t`` and ``q`` are arc angles in [0, 2 pi), ``p`` the straight length (or,
for LRL/RLR, the middle arc angle).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from nhplan.metrics import _jit
from nhplan.metrics._fastmath import atan2, atan2v, sincos, sincosv

_jit.ensure_cache_dir()  # before the first @njit(cache=True): numba picks the cache then

PI = math.pi
TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI
#: An arc this close to a full turn is rounding noise around zero (1e-11 rad).
SNAP = 1e-11
#: Word order, shared with the Python side: 0 LSL, 1 RSR, 2 RSL, 3 LSR, 4 RLR, 5 LRL.
WORDS = ("LSL", "RSR", "RSL", "LSR", "RLR", "LRL")


@njit(cache=True, forceinline=True)
def _mod2pi(a: float) -> float:
    v = a - TWO_PI * math.floor(a * INV_TWO_PI)
    if v < 0.0:  # a tiny negative a whose quotient rounded to -0
        v += TWO_PI
    if v >= TWO_PI:
        v -= TWO_PI
    return v


@njit(cache=True, forceinline=True)
def _arc(a: float) -> float:
    """An arc angle in [0, 2 pi); an almost full turn caused by rounding becomes zero."""
    v = _mod2pi(a)
    if v > TWO_PI - SNAP:
        v = 0.0
    return v


@njit(cache=True)
def word(w: int, d: float, alpha: float, beta: float) -> tuple[bool, float, float, float]:
    """Segments ``(ok, t, p, q)`` of Dubins word ``w`` (see ``WORDS``)."""
    sa, ca = sincos(alpha)
    sb, cb = sincos(beta)
    if w == 0:  # LSL
        ex = d + sa - sb
        ey = cb - ca
        p = math.hypot(ex, ey)
        if p < 1e-14:  # both left circles coincide: a single left arc
            return True, 0.0, 0.0, _arc(beta - alpha)
        h = atan2(ey, ex)
        return True, _arc(h - alpha), p, _arc(beta - h)
    if w == 1:  # RSR
        ex = d - sa + sb
        ey = ca - cb
        p = math.hypot(ex, ey)
        if p < 1e-14:
            return True, 0.0, 0.0, _arc(alpha - beta)
        h = atan2(ey, ex)
        return True, _arc(alpha - h), p, _arc(h - beta)
    if w == 2:  # RSL
        ex = d - sa - sb
        ey = ca + cb
        c = math.hypot(ex, ey)
        if c < 2.0:
            return False, 0.0, 0.0, 0.0
        p = math.sqrt((c - 2.0) * (c + 2.0))
        h = atan2(ey, ex) - atan2(2.0, p)
        return True, _arc(alpha - h), p, _arc(beta - h)
    if w == 3:  # LSR
        ex = d + sa + sb
        ey = -ca - cb
        c = math.hypot(ex, ey)
        if c < 2.0:
            return False, 0.0, 0.0, 0.0
        p = math.sqrt((c - 2.0) * (c + 2.0))
        h = atan2(ey, ex) - atan2(-2.0, p)
        return True, _arc(h - alpha), p, _arc(h - beta)
    if w == 4:  # RLR
        ex = d - sa + sb
        ey = ca - cb
        c = 1.0 - (ex * ex + ey * ey) / 8.0
        if c < -1.0 or c > 1.0:
            return False, 0.0, 0.0, 0.0
        h = atan2(ey, ex)
        p = _arc(TWO_PI - math.acos(c))
        t = _arc(alpha - h + 0.5 * p)
        return True, t, p, _arc(alpha - beta - t + p)
    # LRL
    ex = d + sa - sb
    ey = cb - ca
    c = 1.0 - (ex * ex + ey * ey) / 8.0
    if c < -1.0 or c > 1.0:
        return False, 0.0, 0.0, 0.0
    h = atan2(ey, ex)
    p = _arc(TWO_PI - math.acos(c))
    t = _arc(h - alpha + 0.5 * p)
    return True, t, p, _arc(beta - alpha - t + p)


@njit(cache=True, forceinline=True)
def _normalize(
    x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, radius: float
) -> tuple[float, float, float]:
    dx = x1 - x0
    dy = y1 - y0
    d = math.hypot(dx, dy) / radius
    theta = atan2(dy, dx) if d > 0.0 else 0.0
    return d, _mod2pi(th0 - theta), _mod2pi(th1 - theta)


@njit(cache=True)
def shortest(
    x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, radius: float
) -> tuple[int, float, float, float]:
    """Best word index and its segments (radius units) for one pair of poses."""
    d, alpha, beta = _normalize(x0, y0, th0, x1, y1, th1, radius)
    best = -1
    bl = np.inf
    bt = bp = bq = 0.0
    for w in range(6):
        ok, t, p, q = word(w, d, alpha, beta)
        if ok:
            length = t + p + q
            if length < bl:
                bl = length
                best = w
                bt = t
                bp = p
                bq = q
    return best, bt, bp, bq


@njit(cache=True)
def fixed(
    w: int, x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, radius: float
) -> tuple[bool, float, float, float]:
    """Segments (radius units) of word ``w`` for one pair of poses."""
    d, alpha, beta = _normalize(x0, y0, th0, x1, y1, th1, radius)
    return word(w, d, alpha, beta)


@njit(cache=True)
def min_length(
    X: float,
    Y: float,
    th0: float,
    th1: float,
    s0: float,
    c0: float,
    s1: float,
    c1: float,
    best: float,
) -> float:
    """Shortest Dubins length (radius units) for displacement ``(X, Y)`` (radius units) between
    headings ``th0`` and ``th1`` (with their sines/cosines), or ``best`` if none is shorter.

    Works in the world frame (no rotation to the start-goal line, so no atan2 for it) and skips
    a word whose lower bound (straight length plus the least turning it needs) cannot win.
    """
    # circle-centre differences (left-left, right-right, left-right, right-left)
    lx = X - s1 + s0
    ly = Y + c1 - c0
    rx = X + s1 - s0
    ry = Y - c1 + c0
    lrx = X + s1 + s0
    lry = Y - c1 - c0
    rlx = X - s1 - s0
    rly = Y + c1 + c0
    pl = math.sqrt(lx * lx + ly * ly)
    pr = math.sqrt(rx * rx + ry * ry)
    ml = _mod2pi(th1 - th0)  # LSL turns left by ml or ml + 2 pi in total
    mr = _mod2pi(th0 - th1)
    turn = min(ml, mr)  # LSR/RSL turn at least this much in total
    # LSL / RSR: evaluate the one with the smaller bound first
    for k in range(2):
        use_l = (pl + ml <= pr + mr) == (k == 0)
        if use_l:
            if pl + ml < best:
                if pl < 1e-14:
                    best = ml
                else:
                    h = atan2(ly, lx)
                    length = _arc(h - th0) + pl + _arc(th1 - h)
                    if length < best:
                        best = length
        elif pr + mr < best:
            if pr < 1e-14:
                best = mr
            else:
                h = atan2(ry, rx)
                length = _arc(th0 - h) + pr + _arc(h - th1)
                if length < best:
                    best = length
    # LSR
    c2 = lrx * lrx + lry * lry
    if c2 >= 4.0:
        p = math.sqrt(c2 - 4.0)
        if p + turn < best:
            h = atan2(lry * p + 2.0 * lrx, lrx * p - 2.0 * lry)
            length = _arc(h - th0) + p + _arc(h - th1)
            if length < best:
                best = length
    # RSL
    c2 = rlx * rlx + rly * rly
    if c2 >= 4.0:
        p = math.sqrt(c2 - 4.0)
        if p + turn < best:
            h = atan2(rly * p - 2.0 * rlx, rlx * p + 2.0 * rly)
            length = _arc(th0 - h) + p + _arc(th1 - h)
            if length < best:
                best = length
    # RLR / LRL: the middle arc alone exceeds pi
    if pr < 4.0 and best > PI:
        c = 1.0 - pr * pr / 8.0
        p = _arc(TWO_PI - math.acos(c))
        if p < best:
            h = atan2(ry, rx)
            t = _arc(th0 - h + 0.5 * p)
            length = t + p + _arc(th0 - th1 - t + p)
            if length < best:
                best = length
    if pl < 4.0 and best > PI:
        c = 1.0 - pl * pl / 8.0
        p = _arc(TWO_PI - math.acos(c))
        if p < best:
            h = atan2(ly, lx)
            t = _arc(h - th0 + 0.5 * p)
            length = t + p + _arc(th1 - th0 - t + p)
            if length < best:
                best = length
    return best


@njit(cache=True, forceinline=True)
def _pair(q0: np.ndarray, q1: np.ndarray, i: int, radius: float) -> float:
    th0 = q0[i, 2]
    th1 = q1[i, 2]
    s0, c0 = sincos(th0)
    s1, c1 = sincos(th1)
    return radius * min_length(
        (q1[i, 0] - q0[i, 0]) / radius,
        (q1[i, 1] - q0[i, 1]) / radius,
        th0,
        th1,
        s0,
        c0,
        s1,
        c1,
        np.inf,
    )


@njit(cache=True)
def distances(q0: np.ndarray, q1: np.ndarray, radius: float, out: np.ndarray) -> None:
    """Shortest Dubins lengths (metres) of rows ``q0[i] -> q1[i]`` into ``out``."""
    for i in range(out.shape[0]):
        out[i] = _pair(q0, q1, i, radius)


@njit(cache=True, parallel=True)
def distances_parallel(q0: np.ndarray, q1: np.ndarray, radius: float, out: np.ndarray) -> None:
    """:func:`distances` spread over the CPU cores (for large batches)."""
    for i in prange(out.shape[0]):
        out[i] = _pair(q0, q1, i, radius)


@njit(cache=True)
def pair_distance(
    x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, radius: float
) -> float:
    """Shortest Dubins length (metres) of one pair of poses."""
    s0, c0 = sincos(th0)
    s1, c1 = sincos(th1)
    return radius * min_length(
        (x1 - x0) / radius,
        (y1 - y0) / radius,
        th0,
        th1,
        s0,
        c0,
        s1,
        c1,
        np.inf,
    )


@njit(cache=True, forceinline=True)
def _mod2pi_v(a: float) -> float:
    v = a - TWO_PI * math.floor(a * INV_TWO_PI)
    v = v + TWO_PI if v < 0.0 else v
    return v - TWO_PI if v >= TWO_PI else v


@njit(cache=True, forceinline=True)
def _arc_v(a: float) -> float:
    v = _mod2pi_v(a)
    return 0.0 if v > TWO_PI - SNAP else v


@njit(cache=True, forceinline=True)
def _acos_v(c: float) -> float:
    return atan2v(math.sqrt(max(1.0 - c * c, 0.0)), c)


@njit(cache=True, forceinline=True)
def _pair_v(x0: float, y0: float, th0: float, x1: float, y1: float, th1: float, r: float) -> float:
    """All six words, branch-free (every word is evaluated; selects pick the feasible ones)."""
    X = (x1 - x0) / r
    Y = (y1 - y0) / r
    s0, c0 = sincosv(th0)
    s1, c1 = sincosv(th1)
    ml = _mod2pi_v(th1 - th0)
    mr = _mod2pi_v(th0 - th1)
    lx = X - s1 + s0
    ly = Y + c1 - c0
    rx = X + s1 - s0
    ry = Y - c1 + c0
    pl = math.sqrt(lx * lx + ly * ly)
    pr = math.sqrt(rx * rx + ry * ry)
    hl = atan2v(ly, lx)
    hr = atan2v(ry, rx)
    lsl = _arc_v(hl - th0) + pl + _arc_v(th1 - hl)
    lsl = ml if pl < 1e-14 else lsl
    rsr = _arc_v(th0 - hr) + pr + _arc_v(hr - th1)
    rsr = mr if pr < 1e-14 else rsr
    best = min(lsl, rsr)
    # LSR
    ex = X + s1 + s0
    ey = Y - c1 - c0
    c2 = ex * ex + ey * ey
    p = math.sqrt(max(c2 - 4.0, 0.0))
    h = atan2v(ey * p + 2.0 * ex, ex * p - 2.0 * ey)
    length = _arc_v(h - th0) + p + _arc_v(h - th1)
    best = min(best, length) if c2 >= 4.0 else best
    # RSL
    ex = X - s1 - s0
    ey = Y + c1 + c0
    c2 = ex * ex + ey * ey
    p = math.sqrt(max(c2 - 4.0, 0.0))
    h = atan2v(ey * p - 2.0 * ex, ex * p + 2.0 * ey)
    length = _arc_v(th0 - h) + p + _arc_v(th1 - h)
    best = min(best, length) if c2 >= 4.0 else best
    # RLR (right circles, angle hr) and LRL (left circles, angle hl)
    p = _arc_v(TWO_PI - _acos_v(1.0 - pr * pr / 8.0))
    t = _arc_v(th0 - hr + 0.5 * p)
    length = t + p + _arc_v(th0 - th1 - t + p)
    best = min(best, length) if pr <= 4.0 else best
    p = _arc_v(TWO_PI - _acos_v(1.0 - pl * pl / 8.0))
    t = _arc_v(hl - th0 + 0.5 * p)
    length = t + p + _arc_v(th1 - th0 - t + p)
    best = min(best, length) if pl <= 4.0 else best
    return best * r


@njit(cache=True, forceinline=True)
def _wrap_v(a: float) -> float:
    """Heading reduced to [-pi, pi) (exact inside that range)."""
    return a - TWO_PI * math.floor((a + PI) * INV_TWO_PI)


@njit(cache=True)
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
    """Shortest Dubins lengths (metres) over contiguous coordinate columns, branch-free so
    that the loop compiles to SIMD code (about 4x the scalar kernel)."""
    for i in range(out.shape[0]):
        out[i] = _pair_v(x0[i], y0[i], _wrap_v(t0[i]), x1[i], y1[i], _wrap_v(t1[i]), radius)




@njit(cache=True, parallel=True)
def distances_v_parallel(
    x0: np.ndarray,
    y0: np.ndarray,
    t0: np.ndarray,
    x1: np.ndarray,
    y1: np.ndarray,
    t1: np.ndarray,
    radius: float,
    out: np.ndarray,
) -> None:
    """:func:`distances_v` spread over the CPU cores."""
    for i in prange(out.shape[0]):
        out[i] = _pair_v(x0[i], y0[i], _wrap_v(t0[i]), x1[i], y1[i], _wrap_v(t1[i]), radius)
