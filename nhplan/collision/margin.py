"""Margins that make discrete collision checks of continuous motions exact."""

from __future__ import annotations

import math

from nhplan.errors import InputError
from nhplan.vehicles import VehicleModel

__all__ = ["motion_margin"]


def motion_margin(vehicle: VehicleModel, step: float) -> float:
    """The margin that makes checking a motion at points ``step`` metres apart exact.

    Along a path of curvature at most ``1 / vehicle.min_turning_radius`` (Dubins, Reeds-Shepp
    and any curvature-bounded car path), a body point at distance ``rho`` from the reference
    point moves at most ``(1 + rho / r_min)`` metres per metre of path.  Every pose between two
    check points is within half a step of one of them, so each point of the body there lies
    within ``step / 2 * (1 + rho_max / r_min)`` of the body at that check point.  A checker
    with at least this ``margin`` that finds every check point valid therefore proves the whole
    motion valid (the sharp-cornered inflation contains the rounded one).

    Only for single-body vehicles (a trailer's motion is not bounded by the car's curvature);
    raises :class:`~nhplan.errors.InputError` otherwise or for a ``step`` that is not > 0.
    """
    if len(vehicle.bodies) != 1:
        raise InputError("defined for single-body vehicles only", field="vehicle")
    step = float(step)
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"must be > 0, got {step}", field="step")
    rho = vehicle.bodies[0].rectangle.circumradius()
    return 0.5 * step * (1.0 + rho / float(vehicle.min_turning_radius))
