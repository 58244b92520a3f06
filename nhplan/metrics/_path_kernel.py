"""Compiled (numba) closed-form evaluation and sampling of arc/line paths.

Imported lazily by :class:`nhplan.metrics.path.SteeringPath`; compilation is cached on disk.
A path is given by the pose at the start of each segment ``starts (n, 3)``, the steering of each
segment ``kinds (n,)`` (1 = left, 0 = straight, -1 = right) and its signed length ``segs (n,)``
in metres.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from nhplan.metrics import _jit

_jit.ensure_cache_dir()  # before the first @njit(cache=True): numba picks the cache then

PI = math.pi
TWO_PI = 2.0 * math.pi


@njit(cache=True)
def evaluate(
    starts: np.ndarray,
    kinds: np.ndarray,
    segs: np.ndarray,
    radius: float,
    idx: np.ndarray,
    ds: np.ndarray,
    out: np.ndarray,
) -> None:
    """Poses at distance ``ds[i]`` (>= 0, metres) into segment ``idx[i]``, into ``out``."""
    for i in range(idx.shape[0]):
        j = idx[i]
        x0 = starts[j, 0]
        y0 = starts[j, 1]
        th0 = starts[j, 2]
        d = -ds[i] if segs[j] < 0.0 else ds[i]
        k = kinds[j]
        if k == 0.0:
            out[i, 0] = x0 + d * math.cos(th0)
            out[i, 1] = y0 + d * math.sin(th0)
            th = th0
        else:
            a = k * d / radius
            m = th0 + 0.5 * a
            chord = 2.0 * radius * math.sin(0.5 * a) * k  # signed chord of the arc
            out[i, 0] = x0 + chord * math.cos(m)
            out[i, 1] = y0 + chord * math.sin(m)
            th = th0 + a
        w = th - TWO_PI * math.floor((th + PI) / TWO_PI)
        if w >= PI:
            w -= TWO_PI
        elif w < -PI:
            w += TWO_PI
        out[i, 2] = w


@njit(cache=True)
def sample(
    starts: np.ndarray, kinds: np.ndarray, segs: np.ndarray, radius: float, step: float
) -> tuple[np.ndarray, np.ndarray]:
    """Poses at most ``step`` apart along the path and the gear of each (see ``sample``)."""
    n = segs.shape[0]
    counts = np.zeros(n, dtype=np.int64)
    total = 0
    prev = 0
    for j in range(n):
        L = abs(segs[j])
        if L == 0.0:
            continue
        m = max(1, math.ceil(L / step - 1e-12))
        counts[j] = m
        g = -1 if segs[j] < 0.0 else 1
        total += m + (0 if prev == g else 1)
        prev = g
    idx = np.empty(total, dtype=np.int64)
    ds = np.empty(total)
    gears = np.empty(total, dtype=np.int8)
    p = 0
    prev = 0
    for j in range(n):
        m = counts[j]
        if m == 0:
            continue
        L = abs(segs[j])
        g = -1 if segs[j] < 0.0 else 1
        k0 = 1 if prev == g else 0  # same gear: the shared pose is already there
        for k in range(k0, m + 1):
            idx[p] = j
            ds[p] = L if k == m else k * (L / m)
            gears[p] = g
            p += 1
        prev = g
    out = np.empty((total, 3))
    evaluate(starts, kinds, segs, radius, idx, ds, out)
    return out, gears


@njit(cache=True)
def starts(
    kinds: np.ndarray, segs: np.ndarray, x: float, y: float, th: float, radius: float
) -> tuple[np.ndarray, float, float, float]:
    """Pose at the start of each segment ``(n, 3)`` and the end pose (yaw not wrapped)."""
    n = segs.shape[0]
    out = np.empty((n, 3))
    for j in range(n):
        out[j, 0] = x
        out[j, 1] = y
        out[j, 2] = th
        d = segs[j]
        k = kinds[j]
        if k == 0.0:
            x += d * math.cos(th)
            y += d * math.sin(th)
        else:
            a = k * d / radius
            m = th + 0.5 * a
            chord = 2.0 * radius * math.sin(0.5 * a) * k
            x += chord * math.cos(m)
            y += chord * math.sin(m)
            th += a
    return out, x, y, th
