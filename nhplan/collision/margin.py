"""Margins that make discrete collision checks of continuous motions exact."""

from __future__ import annotations

import math

import numpy as np

from nhplan.errors import InputError
from nhplan.geometry import Rectangle
from nhplan.vehicles import VehicleModel

__all__ = ["motion_margin", "rectangle_motion_margin"]


def rectangle_motion_margin(rect: Rectangle, min_turning_radius: float, step: float) -> float:
    """The inflation of ``rect`` that makes checks ``step`` metres apart cover its swept area.

    Along a path of curvature ``k`` with ``|k| <= 1 / r_min``, a body point ``P`` (in the body
    frame) moves ``|e_x + k e_z x P| = |(1 - k P_y, k P_x)|`` metres per metre of path.  That is
    convex in ``k``, so its maximum is at full lock, ``k = +-1 / r_min``, where it equals the
    point's distance to the turning centre ``(0, +-r_min)`` divided by ``r_min``; over the
    rectangle it is largest at a corner (and at least 1, the reference point's own speed).
    Every pose between two check points is within ``step / 2`` of one of them, so each body
    point there lies within ``m = step / 2 * v_max`` of the body at that check point.  A
    footprint inflated by ``m`` that is free at every check point proves the motion free (the
    sharp-cornered inflation contains the rounded one).
    """
    step = float(step)
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"must be > 0, got {step}", field="step")
    r = float(min_turning_radius)
    corners = rect.corners()
    far = max(float(np.max(np.hypot(corners[:, 0], corners[:, 1] - side * r))) for side in (1, -1))
    return 0.5 * step * max(1.0, far / r)


def motion_margin(vehicle: VehicleModel, step: float) -> float:
    """The margin that makes checking a motion of ``vehicle`` every ``step`` metres exact.

    See :func:`rectangle_motion_margin`.  Only for single-body vehicles (a trailer's motion is
    not bounded by the car's curvature); raises :class:`~nhplan.errors.InputError` otherwise or
    for a ``step`` that is not > 0.
    """
    if len(vehicle.bodies) != 1:
        raise InputError("defined for single-body vehicles only", field="vehicle")
    return rectangle_motion_margin(
        vehicle.bodies[0].rectangle, float(vehicle.min_turning_radius), step
    )
