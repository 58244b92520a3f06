"""Cost-to-go of a car with trailers: the car's terms plus what each trailer still has to do.

``h(q) = max(RS(tractor, goal), field_0(tractor axle), max_i hitch_i(q), max_i field_i(axle_i))``,
every term a lower bound on the tractor's remaining arc length (so the maximum is one too):

* ``RS`` and ``field_0`` are the car's (:class:`~nhplan.planning.hybrid.heuristics.Heuristic`):
  the tractor alone must reach its goal pose, and its rear axle must go round the obstacles.
* **heading term**: trailer ``i`` turns at most ``U_i / d_i`` rad per metre of the tractor's
  path (:func:`chain_speeds`), so a heading still
  ``e_i = max(|yaw_i - goal_i| - tol_i, 0)`` away needs at least ``e_i d_i / U_i`` metres.
  Backing a semi-trailer into a dock from the side is mostly this term: the trailer must turn
  by 90 degrees over a link of 8 m, at least 12.6 m of driving wherever the tractor is.
* **trailer field**: trailer ``i``'s axle moves at most ``U_i`` metres per metre and must reach
  its goal position (within ``slack_i``, how far the goal's heading tolerances let it move),
  around obstacles: a Dijkstra field from that position over cells where the trailer's axle
  can be (blocked only within the trailer body's in-radius about its axle), divided by
  ``U_i``.  In a dock it tells the search that the trailer, not the tractor, goes in first.

Each is admissible (up to the field's 2.7 % grid error); the search multiplies the maximum by
its weight like the car's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import wrap_angle
from nhplan.planning.hybrid.heuristics import DistanceField
from nhplan.vehicles import CarWithTrailers

__all__ = ["ArticulatedHeuristic", "chain_speeds"]

FloatArray = NDArray[np.float64]


def chain_speeds(vehicle: CarWithTrailers) -> tuple[FloatArray, FloatArray]:
    """Per trailer, per metre of the tractor's path: the most its hitch (so its axle) moves,
    and the most its heading turns (rad), whatever the hitch angles.

    The chain of :func:`nhplan.collision.margin.trailer_speed_bounds`: hitch 1 moves at most
    ``U_1 = sqrt(1 + h_0^2 / r_min^2)``; trailer ``i`` turns at most ``U_i / d_i``; the next
    hitch, ``h_i`` along trailer ``i``, moves at most ``U_i max(1, |h_i| / d_i)``.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> [a.round(4).tolist() for a in chain_speeds(vehicle("truck-trailer"))]
    [[1.0], [0.125]]
    """
    r = float(vehicle.min_turning_radius)
    u = math.sqrt(1.0 + (vehicle.hitch_offset / r) ** 2)
    speed, rate = [], []
    for t in vehicle.trailers:
        speed.append(u)
        rate.append(u / t.length)
        u *= max(1.0, abs(t.hitch_offset) / t.length)
    return np.asarray(speed, dtype=float), np.asarray(rate, dtype=float)


class ArticulatedHeuristic:
    """``h`` of the module notes, vectorized over states ``(N, 3 + k)``.

    Parameters
    ----------
    tractor_field
        Field from the tractor's goal rear-axle position.
    trailer_fields
        One field per trailer from its goal axle position, or ``None`` to leave that term out.
    goal
        The goal state ``(3 + k,)`` (tractor pose, trailer headings).
    tolerance
        ``(k,)`` heading tolerance of each trailer (rad).
    slack
        ``(k,)`` how far (m) each trailer's goal axle position may lie from the field's source.
    radius
        The tractor's minimum turning radius.
    hitch_speed, heading_rate
        ``(k,)`` bounds per metre of the tractor's path: axle speed and heading rate of each
        trailer.
    rs_distance
        Vectorized RS distance ``(Q0 (N, 3), Q1 (N, 3), radius) -> (N,)``.
    axles
        ``states (N, 3 + k) -> (N, k, 3)`` trailer axle poses (the vehicle's body poses).

    Examples
    --------
    No obstacles, a trailer 8 m long turned 1 rad from its goal heading (tolerance 0.1): at
    least 7.2 m to drive, more than the tractor's own 3 m:

    >>> from nhplan import Bounds, World
    >>> from nhplan.metrics import reeds_shepp_distance
    >>> from nhplan.planning.hybrid.heuristics import distance_field
    >>> world = World(Bounds(0, 0, 40, 20))
    >>> f0 = distance_field(world, (20.0, 10.0), 1.0, 0.5)
    >>> h = ArticulatedHeuristic(f0, [None], np.array([20.0, 10, 0, 0]), np.array([0.1]),
    ...                          np.array([0.0]), 5.0, np.array([1.0]), np.array([0.125]),
    ...                          reeds_shepp_distance, lambda q: q[:, None, :3])
    >>> h(np.array([[17.0, 10.0, 0.0, 1.0]])).round(3).tolist()
    [7.2]
    """

    def __init__(
        self,
        tractor_field: DistanceField,
        trailer_fields: Sequence[DistanceField | None],
        goal: FloatArray,
        tolerance: FloatArray,
        slack: FloatArray,
        radius: float,
        hitch_speed: FloatArray,
        heading_rate: FloatArray,
        rs_distance: Callable[[FloatArray, FloatArray, float], FloatArray],
        axles: Callable[[FloatArray], FloatArray],
    ) -> None:
        self.field = tractor_field
        self.trailer_fields = list(trailer_fields)
        self.goal = np.asarray(goal, dtype=float)
        self.k = len(self.goal) - 3
        self.tolerance = np.asarray(tolerance, dtype=float).reshape(self.k)
        self.slack = np.asarray(slack, dtype=float).reshape(self.k)
        self.radius = float(radius)
        self.hitch_speed = np.asarray(hitch_speed, dtype=float).reshape(self.k)
        self.heading_rate = np.asarray(heading_rate, dtype=float).reshape(self.k)
        self._rs = rs_distance
        self._axles = axles
        #: Trailer axle goal poses ``(k, 3)`` and turning radii for the trailer RS term.
        self.trailer_goals: FloatArray | None = None
        self.trailer_radii: FloatArray | None = None
        #: Optional obstacle-aware axle tables (:mod:`~nhplan.planning.hybrid.trailer_table`).
        self.tables: list[Any] = []

    def heading_term(self, states: FloatArray) -> FloatArray:
        """The heading term alone, ``(N,)``.

        Examples
        --------
        >>> from nhplan import Bounds, World
        >>> from nhplan.metrics import reeds_shepp_distance
        >>> from nhplan.planning.hybrid.heuristics import distance_field
        >>> f0 = distance_field(World(Bounds(0, 0, 40, 20)), (20.0, 10.0), 1.0, 0.5)
        >>> h = ArticulatedHeuristic(f0, [None], np.array([20.0, 10, 0, 0]), np.array([0.0]),
        ...                          np.array([0.0]), 5.0, np.array([1.0]),
        ...                          np.array([0.125]), reeds_shepp_distance,
        ...                          lambda q: q[:, None, :3])
        >>> h.heading_term(np.array([[0.0, 0, 0, 0.5], [0.0, 0, 0, -0.25]])).tolist()
        [4.0, 2.0]
        """
        q = np.asarray(states, dtype=float).reshape(-1, 3 + self.k)
        err = np.abs(wrap_angle(q[:, 3:] - self.goal[3:]))
        need = np.maximum(err - self.tolerance, 0.0) / self.heading_rate
        return np.asarray(need.max(axis=1) if self.k else np.zeros(len(q)), dtype=float)

    def __call__(self, states: FloatArray) -> FloatArray:
        q = np.asarray(states, dtype=float).reshape(-1, 3 + self.k)
        out = self.field.lookup(q[:, :2])
        finite = np.isfinite(out)
        if finite.any():
            qf = q[finite]
            rs = np.asarray(
                self._rs(qf[:, :3], np.broadcast_to(self.goal[:3], (len(qf), 3)).copy(),
                         self.radius),
                dtype=float,
            )
            out[finite] = np.maximum(out[finite], rs)
        out = np.maximum(out, self.heading_term(q))
        if self.k:
            poses = np.asarray(self._axles(q), dtype=float)
            for i, f in enumerate(self.trailer_fields):
                if f is not None:
                    d = f.lookup(poses[:, i, :2])
                    out = np.maximum(out, np.maximum(d - self.slack[i], 0.0)
                                     / self.hitch_speed[i])
                if (self.trailer_goals is not None and self.trailer_radii is not None
                        and self.trailer_radii[i] > 0):
                    fin = np.isfinite(out)
                    if fin.any():
                        p = np.ascontiguousarray(poses[fin, i, :3])
                        goal = np.broadcast_to(self.trailer_goals[i], p.shape).copy()
                        rs = np.asarray(self._rs(p, goal, float(self.trailer_radii[i])),
                                        dtype=float)
                        out[fin] = np.maximum(out[fin], (rs - self.slack[i])
                                              / self.hitch_speed[i])
                if i < len(self.tables) and self.tables[i] is not None:
                    d = self.tables[i].lookup(poses[:, i, :3])
                    d = np.where(np.isnan(d), 0.0, d)
                    out = np.maximum(out, (d - self.slack[i]) / self.hitch_speed[i])
        return np.asarray(out, dtype=float)
