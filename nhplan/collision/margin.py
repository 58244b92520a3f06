"""Margins that make discrete collision checks of continuous motions exact."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.geometry import Rectangle
from nhplan.vehicles import VehicleModel

__all__ = ["motion_margin", "rectangle_motion_margin", "rigid_corners"]


def _points_margin(points: NDArray[np.float64], min_turning_radius: float, step: float) -> float:
    step = float(step)
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"must be > 0, got {step}", field="step")
    r = float(min_turning_radius)
    far = max(float(np.max(np.hypot(points[:, 0], points[:, 1] - side * r))) for side in (1, -1))
    return 0.5 * step * max(1.0, far / r)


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

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> car = vehicle("tpcap")
    >>> round(rectangle_motion_margin(car.footprint, car.min_turning_radius, 0.1), 3)
    0.091
    """
    return _points_margin(rect.corners(), min_turning_radius, step)


def rigid_corners(vehicle: VehicleModel) -> NDArray[np.float64]:
    """Every body corner in the reference frame of a rigid vehicle (state ``x, y, yaw``).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> rigid_corners(vehicle("car")).shape
    (4, 2)
    """
    if tuple(vehicle.state_names) != ("x", "y", "yaw"):
        raise InputError(
            "defined for rigid vehicles (state x, y, yaw) only: a trailer's swept area is not "
            "bounded by the car's curvature",
            field="vehicle",
        )
    poses = np.asarray(vehicle.body_poses(np.zeros((1, 3))), dtype=float)[0]
    out = []
    for body, (px, py, pyaw) in zip(vehicle.bodies, poses, strict=True):
        c = body.rectangle.corners()
        cos, sin = math.cos(pyaw), math.sin(pyaw)
        out.append(np.stack([px + cos * c[:, 0] - sin * c[:, 1],
                             py + sin * c[:, 0] + cos * c[:, 1]], axis=1))
    return np.concatenate(out)


def motion_margin(vehicle: VehicleModel, step: float) -> float:
    """The margin that makes checking a motion of ``vehicle`` every ``step`` metres exact.

    See :func:`rectangle_motion_margin`; for a rigid vehicle of several bodies (a car with a
    bull bar or a rack) the bound is taken over every body's corners.  Raises
    :class:`~nhplan.errors.InputError` for articulated vehicles or a ``step`` that is not > 0.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> round(motion_margin(vehicle("tpcap"), 0.02), 4)
    0.0182
    """
    return _points_margin(rigid_corners(vehicle), float(vehicle.min_turning_radius), step)
