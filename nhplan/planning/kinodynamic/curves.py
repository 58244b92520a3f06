"""Dubins and Reeds-Shepp curves driven as piecewise-constant controls of the car models.

Kinematic car: each segment of the curve is one control at full speed, full lock or straight.
Second-order car: brake on the current arc, then for each segment turn the wheels standing
still and drive it with a trapezoidal speed profile, stopping at its end; constant steer keeps
the car on the segment's arc at any speed, so the path is the curve itself and ends stopped.
Every phase is returned with its analytic start state, so a batch of phases can be integrated
and checked in one :func:`~nhplan.dynamics.propagate_while_valid` call.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.planning.kinodynamic.setup import Edge, KinoSetup

__all__ = ["Plan", "curve_plan"]

FloatArray = NDArray[np.float64]


def _wrap(a: float) -> float:
    """One angle to ``[-pi, pi)``, as :func:`nhplan.geometry.wrap_angle` (float modulo as
    ``numpy.mod``), without its array round trip: the curve plans call it per phase."""
    w = (a + math.pi) % (2.0 * math.pi) - math.pi
    return w - 2.0 * math.pi if w >= math.pi else w


def _along(q: FloatArray, s: float, curvature: float, *rest: float) -> FloatArray:
    """The pose ``s`` metres (signed) along the arc of ``curvature`` from ``q`` (followed by
    ``rest``, the state's other columns)."""
    x, y, yaw = float(q[0]), float(q[1]), float(q[2])
    if abs(curvature) < 1e-12:
        return np.array([x + s * math.cos(yaw), y + s * math.sin(yaw), yaw, *rest])
    yaw1 = yaw + curvature * s
    return np.array([x + (math.sin(yaw1) - math.sin(yaw)) / curvature,
                     y - (math.cos(yaw1) - math.cos(yaw)) / curvature,
                     _wrap(yaw1), *rest])


#: ``(edges, the analytic start state of each, length (m), the steering path)``.
Plan = tuple[list[Edge], list[FloatArray], float, Any]


def _segments(path: Any, reach: float) -> list[tuple[str, float]]:
    """The path's non-empty ``(kind, signed length)`` segments, cut after ``reach`` metres."""
    out, left = [], reach
    for kind, seg in zip(path.kinds, path.segments, strict=True):
        if abs(seg) < 1e-9 or left <= 1e-9:
            continue
        cut = math.copysign(min(abs(seg), left), seg)
        out.append((kind, cut))
        left -= abs(cut)
    return out


def _kinematic_plan(ks: KinoSetup, x0: FloatArray, radius: float, curve: Any,
                    target: FloatArray | None = None, reach: float = math.inf) -> Plan | None:
    """Controls, their analytic start states and the length of the curve from ``x0`` to
    ``target`` (the goal pose by default), cut after ``reach`` metres."""
    model: Any = ks.model
    goal = ks.goal_pose if target is None else target
    path = curve(tuple(x0[:3]), tuple(goal[:3]), radius)
    if path is None or path.length <= 0:
        return None
    segs = _segments(path, reach)
    edges = [Edge(np.array([math.copysign(model.v_max, seg),
                            {"L": model.max_steer, "R": -model.max_steer, "S": 0.0}[kind]]),
                  abs(seg) / model.v_max) for kind, seg in segs]
    if not edges:
        return None
    starts = [np.array(x0[:3], dtype=float)]
    for e in edges[:-1]:
        v, steer = e.control
        k = math.tan(steer) / model.wheelbase
        starts.append(_along(starts[-1], v * e.duration, k))
    return edges, starts, float(sum(abs(seg) for _, seg in segs)), path


def _second_order_plan(ks: KinoSetup, x0: FloatArray, radius: float, curve: Any,
                       target: FloatArray | None = None, reach: float = math.inf) -> Plan | None:
    """Brake, then drive the curve from the stopping pose to the goal, stopping at every
    segment end: wheels are turned while standing still (``v = 0``: the car does not move),
    then each segment is driven with constant steer under a trapezoidal speed profile (full
    acceleration, cruise at most at ``v_max``, full braking).  Constant steer keeps the car on
    the segment's arc whatever its speed, so the path is the curve itself and ends stopped."""
    model: Any = ks.model
    a, rate, L = model.max_accel, model.max_steer_rate, model.wheelbase
    x = np.array(x0, dtype=float)
    edges: list[Edge] = []
    starts: list[FloatArray] = []
    v, steer = float(x[3]), float(x[4])
    length = 0.0
    dt = ks.dt
    if abs(v) > 1e-12:  # brake on the current arc, in whole steps (no sliver of a last step)
        n = math.ceil(abs(v) / (a * dt) - 1e-9)
        t = n * dt
        edges.append(Edge(np.array([min(a, max(-a, -v / t)), 0.0]), t))
        starts.append(x.copy())
        s = 0.5 * v * t
        length += abs(s)
        x = _along(x, s, math.tan(steer) / L, 0.0, steer)
    goal = ks.goal_pose if target is None else target
    path = curve(tuple(x[:3]), tuple(goal[:3]), radius)
    if path is None:
        return None
    segs = _segments(path, reach)
    length += float(sum(abs(seg) for _, seg in segs))
    for kind, seg in segs:
        want = {"L": model.max_steer, "R": -model.max_steer, "S": 0.0}[kind]
        if abs(want - x[4]) > 1e-12:  # turn the wheels standing still
            edges.append(Edge(np.array([0.0, math.copysign(rate, want - x[4])]),
                              abs(want - x[4]) / rate))
            starts.append(x.copy())
            x = x.copy()
            x[4] = want
        d, sign = abs(seg), math.copysign(1.0, seg)
        vp = min(model.v_max if sign > 0 else -model.v_min, math.sqrt(a * d))
        # whole steps of full acceleration: slivers of steps would leave chords too short for
        # the verifier to measure the turning they carry
        n_acc = math.floor(vp / (a * dt) + 1e-9)
        if n_acc < 1:
            return None
        t_acc = n_acc * dt
        vp = a * t_acc
        cruise = d - vp * vp / a
        k = math.tan(want) / L
        phases = [(sign * a, t_acc, vp * vp / (2 * a))]
        if cruise > 1e-9:
            phases.append((0.0, cruise / vp, cruise))
        phases.append((-sign * a, t_acc, vp * vp / (2 * a)))
        for acc, t, dist in phases:
            edges.append(Edge(np.array([acc, 0.0]), t))
            starts.append(x.copy())
            v_end = x[3] + acc * t
            x = _along(x, sign * dist, k, v_end, want)
        x[3] = 0.0
    if not edges:
        return None
    return edges, starts, length, path


def curve_plan(ks: KinoSetup, x0: FloatArray, radius: float, curve: Any,
               target: FloatArray | None = None, reach: float = math.inf) -> Plan | None:
    """The curve (``curve(q0, q1, radius)``: Dubins or Reeds-Shepp) from state ``x0`` to
    ``target`` (the goal pose by default) as controls of ``ks.model``, cut after ``reach``
    metres; None when it cannot be driven in whole steps.

    Examples
    --------
    >>> import nhplan
    >>> from nhplan.metrics import reeds_shepp_path
    >>> from nhplan.planning.kinodynamic.setup import build_setup
    >>> from nhplan.planning.problem import PlannerConfig, Problem
    >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
    >>> p = Problem.create(world, "car", start=(2, 5, 0), goal=(8, 5, 0),
    ...                    goal_tolerance=(0.5, 0.2))
    >>> ks = build_setup(p, nhplan.Planner(world, "car"), PlannerConfig(), default_samples=4)
    >>> edges, starts, length, path = curve_plan(ks, ks.start, 4.6, reeds_shepp_path)
    >>> [(e.control.tolist(), e.duration) for e in edges], length, path.word
    ([([2.0, 0.0], 3.0)], 6.0, 'S+')
    """
    if ks.dynamics == "second_order":
        return _second_order_plan(ks, x0, radius, curve, target, reach)
    return _kinematic_plan(ks, x0, radius, curve, target, reach)
