"""Speed bounds of every body of a car with trailers, and the check margin they give.

A car's margin (:func:`nhplan.collision.margin.rectangle_motion_margin`) bounds how far a body
point moves per metre the rear axle travels on a path of curvature at most ``1 / r_min``.  A
trailer's points are not bounded by the car's curvature alone; they are bounded through the
hitch, link by link.  Per metre ``s`` of the tractor's rear axle (``|kappa| <= 1 / r_min``):

* **Hitch 1** sits at ``(a, 0)`` in the tractor frame (``a`` = ``hitch_offset``, negative
  behind the axle); its velocity is ``(1, a kappa)``, so its speed is at most
  ``U_1 = sqrt(1 + a^2 / r_min^2)``.
* **Trailer i** is a link of length ``d_i`` from hitch ``i`` to its axle, which moves along the
  trailer's heading only (no slip).  Write the hitch's velocity ``V`` (speed ``|V| <= U_i``) as
  ``|V| (cos t, sin t)`` in the trailer frame: the axle moves at ``|V| cos t`` and the trailer
  turns at ``omega = |V| sin t / d_i``.  A trailer point ``P`` (axle frame) then moves at
  ``|V| |cos t e_x + sin t w|`` with ``w = (-P_y, P_x) / d_i``, which by Cauchy-Schwarz is at
  most ``|V| sqrt(1 + |P|^2 / d_i^2)``; over the body rectangle it is largest at a corner.
  The trailer's heading changes at most ``U_i / d_i`` radians per metre.
* **Hitch i+1** is the point ``(b_i, 0)`` of trailer i (``b_i`` its ``hitch_offset``):
  ``U_{i+1} = U_i sqrt(1 + b_i^2 / d_i^2)``.

As for a car, every pose between two checks ``step`` metres apart (of the tractor's arc) is
within ``step / 2`` of one of them, so each point of each body lies within
``step / 2 * v_max`` of its place at that check, ``v_max`` the largest bound over all bodies
(tractor: its corners' full-lock bound).  Footprints inflated by that margin that are free at
every check prove the articulated motion free.  For the ``truck-trailer`` preset (trailer
corners 9 m ahead of and 1 m behind an on-axle hitch's axle, 8 m link) the trailer bound is
``sqrt(1 + (81 + 2.25) / 64) = 1.52``, below the tractor's 1.56.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.geometry import Rectangle
from nhplan.vehicles import CarWithTrailers

__all__ = ["ArticulatedBounds", "articulated_bounds", "articulated_motion_margin"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ArticulatedBounds:
    """Per metre of the tractor's rear-axle path: the speed bounds of a car with trailers.

    Attributes
    ----------
    body_speed
        ``(k + 1,)`` largest speed of any point of each body (tractor first).
    hitch_speed
        ``(k,)`` largest speed of hitch ``i`` (so of trailer ``i``'s axle).
    heading_rate
        ``(k + 1,)`` largest rate of change of each body's heading (rad per metre):
        ``1 / r_min`` for the tractor, ``U_i / d_i`` for trailer ``i``.

    Examples
    --------
    >>> b = ArticulatedBounds(np.array([1.5, 1.2]), np.array([1.0]), np.array([0.2, 0.125]))
    >>> float(b.body_speed.max())
    1.5
    """

    body_speed: FloatArray
    hitch_speed: FloatArray
    heading_rate: FloatArray


def _corner_speed(rect: Rectangle, r_min: float) -> float:
    c = rect.corners()
    far = max(float(np.max(np.hypot(c[:, 0], c[:, 1] - side * r_min))) for side in (1, -1))
    return max(1.0, far / r_min)


def articulated_bounds(vehicle: CarWithTrailers) -> ArticulatedBounds:
    """The speed bounds (module notes) of a car with trailers.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> b = articulated_bounds(vehicle("truck-trailer"))
    >>> b.hitch_speed.tolist(), round(float(b.body_speed[1]), 3), b.heading_rate.round(4).tolist()
    ([1.0], 1.517, [0.1955, 0.125])
    """
    r_min = float(vehicle.min_turning_radius)
    trailers = tuple(vehicle.trailers)
    bodies = tuple(vehicle.bodies)
    if not (math.isfinite(r_min) and r_min > 0) or len(bodies) != len(trailers) + 1:
        raise InputError("needs a turning radius > 0 and one body per trailer plus the tractor",
                         field="vehicle")
    a = float(vehicle.hitch_offset)
    u = math.sqrt(1.0 + (a / r_min) ** 2)
    body_speed = [_corner_speed(bodies[0].rectangle, r_min)]
    hitch_speed: list[float] = []
    rate = [1.0 / r_min]
    for trailer, body in zip(trailers, bodies[1:], strict=True):
        d = float(trailer.length)
        c = body.rectangle.corners()
        reach = float(np.max(np.hypot(c[:, 0], c[:, 1])))
        hitch_speed.append(u)
        body_speed.append(u * math.sqrt(1.0 + (reach / d) ** 2))
        rate.append(u / d)
        u *= math.sqrt(1.0 + (float(trailer.hitch_offset) / d) ** 2)
    return ArticulatedBounds(np.array(body_speed), np.array(hitch_speed), np.array(rate))


def articulated_motion_margin(vehicle: CarWithTrailers, step: float) -> float:
    """The margin that makes checks ``step`` metres apart (of the tractor's rear-axle path)
    cover the swept area of every body of a car with trailers (see the module notes).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> round(articulated_motion_margin(vehicle("truck-trailer"), 0.1), 4)
    0.0782
    """
    step = float(step)
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"must be > 0, got {step}", field="step")
    return 0.5 * step * float(np.max(articulated_bounds(vehicle).body_speed))
