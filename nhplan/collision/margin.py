"""Margins that make discrete collision checks of continuous motions exact.

Rigid vehicles: :func:`rectangle_motion_margin`.  Articulated vehicles (a tractor pulling
trailers): :func:`trailer_speed_bounds` and :func:`body_motion_margins`; the derivation is in
the docstring of :func:`trailer_speed_bounds` and in DEVELOPERS.md ("Trailers").
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.geometry import Rectangle
from nhplan.vehicles import CarWithTrailers, VehicleModel

__all__ = [
    "body_motion_margins",
    "hitch_angle_margins",
    "motion_margin",
    "rectangle_motion_margin",
    "rigid_corners",
    "trailer_speed_bounds",
]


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


def _check_step(step: float) -> float:
    step = float(step)
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"must be > 0, got {step}", field="step")
    return step


def _spectral_norm(a: float, c: float) -> float:
    """Largest singular value of the matrix ``[[1, a], [0, c]]``."""
    # sigma_max^2 is the larger eigenvalue of M^T M: trace 1 + a^2 + c^2, determinant c^2
    t = 1.0 + a * a + c * c
    det = c * c
    return math.sqrt(0.5 * (t + math.sqrt(max(t * t - 4.0 * det, 0.0))))


def trailer_speed_bounds(model: CarWithTrailers) -> tuple[float, ...]:
    """Per trailer, the most any point of its body moves per metre of tractor arc (m/m).

    Per metre of tractor arc the tractor's axle moves 1 m and turns by ``|k| <= 1 / r_min``.
    Hitch ``i`` sits ``h`` along the tower's heading from the tower's axle, so it moves
    ``|P_i'| = |v_{i-1} e_{i-1} + h w_{i-1} n_{i-1}|``; for the first hitch that is
    ``S_1 = sqrt(1 + h_0^2 / r_min^2)``.  Trailer ``i``'s axle rolls without slip, so in its
    frame the hitch velocity splits as ``P_i' = v_i e_i + d_i w_i n_i`` (``v_i`` the axle's
    speed, ``w_i`` its yaw rate), i.e. ``(v_i, d_i w_i) = |P_i'| (cos b, sin b)`` for some
    angle ``b`` set by the hitch angle.  Hence

    * the next hitch, at ``h_i`` along trailer ``i``, moves with ``(v_i, h_i w_i)``:
      ``|P_{i+1}'| <= |P_i'| max(1, |h_i| / d_i)``, giving ``S_{i+1} = S_i max(1, |h_i| / d_i)``;
    * a body point ``q = (q_x, q_y)`` of trailer ``i`` (in its axle frame) moves with
      ``(v_i - w_i q_y, w_i q_x) = |P_i'| A_q (cos b, sin b)``, ``A_q = [[1, -q_y/d_i],
      [0, q_x/d_i]]``, at most ``S_i sigma_max(A_q)`` per metre.  ``sigma_max`` of a matrix
      affine in ``q`` is convex in ``q``, so over the rectangle it is largest at a corner.

    Every bound holds whatever the hitch angles (``b`` is taken at its worst).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> [round(v, 4) for v in trailer_speed_bounds(vehicle("truck-trailer"))]
    [1.1793]
    """
    r = float(model.min_turning_radius)
    speed = math.sqrt(1.0 + (model.hitch_offset / r) ** 2)
    out = []
    for t in model.trailers:
        d = t.length
        out.append(speed * max(_spectral_norm(-qy / d, qx / d) for qx, qy in
                               t.rectangle.corners()))
        speed *= max(1.0, abs(t.hitch_offset) / d)
    return tuple(out)


def hitch_angle_margins(model: CarWithTrailers, step: float) -> tuple[float, ...]:
    """Per hitch, how far its angle can change between checks ``step`` metres of arc apart.

    The tractor turns at most ``1 / r_min`` per metre and trailer ``i`` at most ``S_i / d_i``
    (its hitch's speed bound over its length; see :func:`trailer_speed_bounds`), so hitch angle
    ``i`` changes at most ``step / 2`` times the sum of its two bodies' rates between a pose and
    the nearer check.  A motion whose checked states keep ``|phi_i| <= limit_i - margin_i``
    stays within the jackknife limits throughout; and since every preset's certified
    self-collision-free angle exceeds its limit, free of self-collision too.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> [round(m, 4) for m in hitch_angle_margins(vehicle("truck-trailer"), 0.1)]
    [0.016]
    """
    step = _check_step(step)
    r = float(model.min_turning_radius)
    speed = math.sqrt(1.0 + (model.hitch_offset / r) ** 2)
    rates = [1.0 / r]
    for t in model.trailers:
        rates.append(speed / t.length)
        speed *= max(1.0, abs(t.hitch_offset) / t.length)
    return tuple(0.5 * step * (rates[i] + rates[i + 1]) for i in range(model.n_trailers))


def body_motion_margins(vehicle: VehicleModel, step: float) -> tuple[float, ...]:
    """Per body, the inflation that makes checks ``step`` metres of tractor arc apart exact.

    Every pose between two checks is within ``step / 2`` of one of them, and every point of a
    body moves at most its speed bound per metre (the tractor: :func:`rectangle_motion_margin`;
    trailer ``i``: :func:`trailer_speed_bounds`), so each body lies within ``step / 2`` times
    that bound of the same body at the nearer check.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> [round(m, 4) for m in body_motion_margins(vehicle("truck-trailer"), 0.1)]
    [0.0782, 0.059]
    >>> [round(m, 4) for m in body_motion_margins(vehicle("car"), 0.1)]
    [0.0769]
    """
    step = _check_step(step)
    if isinstance(vehicle, CarWithTrailers):
        tractor = rectangle_motion_margin(vehicle.tractor.footprint,
                                          vehicle.min_turning_radius, step)
        return (tractor, *(0.5 * step * v for v in trailer_speed_bounds(vehicle)))
    return (motion_margin(vehicle, step),)


def motion_margin(vehicle: VehicleModel, step: float) -> float:
    """The margin that makes checking a motion of ``vehicle`` every ``step`` metres exact.

    See :func:`rectangle_motion_margin`; for a rigid vehicle of several bodies (a car with a
    bull bar or a rack) the bound is taken over every body's corners.  For an articulated
    vehicle (:class:`~nhplan.vehicles.CarWithTrailers`; ``step`` is metres of tractor arc) it
    is the largest of :func:`body_motion_margins`, since the checker grows every body by one
    margin.  Raises :class:`~nhplan.errors.InputError` for a ``step`` that is not > 0.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> round(motion_margin(vehicle("tpcap"), 0.02), 4)
    0.0182
    >>> round(motion_margin(vehicle("truck-trailer"), 0.1), 4)
    0.0782
    """
    if isinstance(vehicle, CarWithTrailers):
        return max(body_motion_margins(vehicle, step))
    return _points_margin(rigid_corners(vehicle), float(vehicle.min_turning_radius), step)
