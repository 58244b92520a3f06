"""Compiled (numba) trailer integration along tractor arcs: the search's fast path.

Formula for formula the same as ``CarWithTrailers.integrate_arc`` (exact tractor arc; the
trailer headings by classical RK4 in arc length, the tractor's exact heading at every stage,
sub-steps of at most ``max_substep``), for many rows at once, each row with its own gear,
curvature and length.  In numpy each RK4 stage is a dozen array operations on a few rows, and
the search spent 85 % of its time there; one call here integrates a whole batch of primitives.
A test holds both to 1e-12.  Compiled on first use and cached next to this file.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import wrap_angle

__all__ = ["arc_rows", "curve_ends"]

FloatArray = NDArray[np.float64]


@numba.njit(cache=True, nogil=True)
def _rates(yaw0: float, tr: FloatArray, v: float, w: float, offs: FloatArray,
           links: FloatArray, out: FloatArray) -> None:
    prev = yaw0
    for t in range(tr.shape[0]):
        phi = prev - tr[t]
        c, s = math.cos(phi), math.sin(phi)
        w_next = (v * s + offs[t] * w * c) / links[t]
        v = v * c - offs[t] * w * s
        w = w_next
        out[t] = w
        prev = tr[t]


@numba.njit(cache=True, nogil=True)
def _rk4_step(yaw0: float, u: float, h: float, sg: float, w: float, offs: FloatArray,
              links: FloatArray, tr: FloatArray, tmp: FloatArray, k1: FloatArray,
              k2: FloatArray, k3: FloatArray, k4: FloatArray) -> None:
    """Advance the trailer headings ``tr`` in place by one RK4 step of ``h`` metres of arc.

    The tractor drives an arc of signed curvature ``w`` (direction ``sg``) from heading
    ``yaw0``; ``u`` is the arc length at the start of the step.  ``tmp`` and ``k1..k4`` are
    scratch arrays of the trailers' count.
    """
    k = tr.shape[0]
    ya = yaw0 + w * u
    yb = yaw0 + w * (u + 0.5 * h)
    yc = yaw0 + w * (u + h)
    _rates(ya, tr, sg, w, offs, links, k1)
    for t in range(k):
        tmp[t] = tr[t] + 0.5 * h * k1[t]
    _rates(yb, tmp, sg, w, offs, links, k2)
    for t in range(k):
        tmp[t] = tr[t] + 0.5 * h * k2[t]
    _rates(yb, tmp, sg, w, offs, links, k3)
    for t in range(k):
        tmp[t] = tr[t] + h * k3[t]
    _rates(yc, tmp, sg, w, offs, links, k4)
    for t in range(k):
        tr[t] = tr[t] + h / 6.0 * (k1[t] + 2.0 * k2[t] + 2.0 * k3[t] + k4[t])


@numba.njit(cache=True, nogil=True)
def _arc_rows(s0: FloatArray, sign: FloatArray, kappa: FloatArray, length: FloatArray, m: int,
              max_sub: float, offs: FloatArray, links: FloatArray, out: FloatArray) -> None:
    n, d = s0.shape
    k = d - 3
    k1 = np.empty(k)
    k2 = np.empty(k)
    k3 = np.empty(k)
    k4 = np.empty(k)
    tmp = np.empty(k)
    tr = np.empty(k)
    for i in range(n):
        ds = length[i] / m
        sub = max(1, math.ceil(ds / max_sub - 1e-9))
        h = ds / sub
        sg = sign[i]
        w = sg * kappa[i]
        x0, y0, yaw0 = s0[i, 0], s0[i, 1], s0[i, 2]
        for c in range(d):
            out[0, i, c] = s0[i, c]
        for t in range(k):
            tr[t] = s0[i, 3 + t]
        u = 0.0
        for j in range(1, m + 1):
            for _ in range(sub):
                _rk4_step(yaw0, u, h, sg, w, offs, links, tr, tmp, k1, k2, k3, k4)
                u += h
            u = j * ds
            turn = w * u
            a = turn / 2.0
            sinc = math.sin(a) / a if a != 0.0 else 1.0
            chord = sg * u * sinc
            head = yaw0 + 0.5 * turn
            out[j, i, 0] = x0 + chord * math.cos(head)
            out[j, i, 1] = y0 + chord * math.sin(head)
            out[j, i, 2] = yaw0 + turn
            for t in range(k):
                out[j, i, 3 + t] = tr[t]


@numba.njit(cache=True, nogil=True)
def _curve_ends(s0: FloatArray, kap: FloatArray, seg: FloatArray, max_sub: float,
                offs: FloatArray, links: FloatArray, out: FloatArray) -> None:
    n, d = s0.shape
    k = d - 3
    k1 = np.empty(k)
    k2 = np.empty(k)
    k3 = np.empty(k)
    k4 = np.empty(k)
    tmp = np.empty(k)
    tr = np.empty(k)
    for i in range(n):
        yaw = s0[i, 2]
        x, y = s0[i, 0], s0[i, 1]
        for t in range(k):
            tr[t] = s0[i, 3 + t]
        for g in range(seg.shape[1]):
            length = abs(seg[i, g])
            if length == 0.0:
                continue
            sg = 1.0 if seg[i, g] > 0 else -1.0
            w = sg * kap[i, g]
            sub = max(1, math.ceil(length / max_sub - 1e-9))
            h = length / sub
            u = 0.0
            for _ in range(sub):
                _rk4_step(yaw, u, h, sg, w, offs, links, tr, tmp, k1, k2, k3, k4)
                u += h
            turn = w * length
            a = turn / 2.0
            sinc = math.sin(a) / a if a != 0.0 else 1.0
            chord = sg * length * sinc
            head = yaw + 0.5 * turn
            x += chord * math.cos(head)
            y += chord * math.sin(head)
            yaw += turn
        out[i, 0], out[i, 1], out[i, 2] = x, y, yaw
        for t in range(k):
            out[i, 3 + t] = tr[t]


def curve_ends(states: FloatArray, kappas: FloatArray, segments: FloatArray,
               offsets: FloatArray, links: FloatArray, max_substep: float = 0.05) -> FloatArray:
    """End states ``(n, 3 + k)`` of each row's chain of tractor arcs (row ``i``: curvatures
    ``kappas[i]`` and signed lengths ``segments[i]``, zeros for no segment), the trailers by
    the same RK4 sub-steps as :func:`arc_rows`: a cheap first test of an analytic curve.

    Examples
    --------
    >>> e = curve_ends(np.zeros((1, 4)), np.array([[0.0, 0.0]]), np.array([[3.0, -1.0]]),
    ...                np.array([0.0]), np.array([8.0]))
    >>> e.round(9).tolist()
    [[2.0, 0.0, 0.0, 0.0]]
    """
    s0 = np.ascontiguousarray(states, dtype=float)
    out = np.empty_like(s0)
    _curve_ends(s0, np.ascontiguousarray(kappas, dtype=float),
                np.ascontiguousarray(segments, dtype=float), float(max_substep),
                np.ascontiguousarray(offsets, dtype=float),
                np.ascontiguousarray(links, dtype=float), out)
    out[:, 2:] = wrap_angle(out[:, 2:])
    return out


def arc_rows(states: FloatArray, sign: FloatArray, kappa: FloatArray, length: FloatArray,
             m: int, offsets: FloatArray, links: FloatArray,
             max_substep: float = 0.05) -> FloatArray:
    """States ``(m + 1, n, 3 + k)`` along each row's tractor arc (row ``i``: gear ``sign[i]``,
    curvature ``kappa[i]``, arc length ``length[i] >= 0`` in ``m`` equal samples).

    ``offsets[t]`` is where hitch ``t`` sits on its tower (signed, from the tower's axle) and
    ``links[t]`` trailer ``t``'s hitch-to-axle length.

    Examples
    --------
    >>> s = arc_rows(np.zeros((1, 4)), np.array([-1.0]), np.array([0.0]), np.array([2.0]), 4,
    ...              np.array([0.0]), np.array([8.0]))
    >>> s.shape, s[-1, 0].round(9).tolist()
    ((5, 1, 4), [-2.0, 0.0, 0.0, 0.0])
    """
    s0 = np.ascontiguousarray(states, dtype=float)
    n = s0.shape[0]
    out = np.empty((m + 1, n, s0.shape[1]))
    _arc_rows(s0, np.ascontiguousarray(np.broadcast_to(sign, (n,)), dtype=float),
              np.ascontiguousarray(np.broadcast_to(kappa, (n,)), dtype=float),
              np.ascontiguousarray(np.broadcast_to(length, (n,)), dtype=float), int(m),
              float(max_substep), np.ascontiguousarray(offsets, dtype=float),
              np.ascontiguousarray(links, dtype=float), out)
    out[..., 2:] = wrap_angle(out[..., 2:])
    return out
