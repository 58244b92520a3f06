"""The verifier's own geometry and checks for a car with trailers (used by :func:`nhplan.verify`).

Independent of the model's code: the bodies are placed from the hitch geometry the vehicle
publishes in ``to_dict()["bodies"]`` (each trailer's rectangle, the hitch point in its tower's
frame and in its own, the jackknife limit), the same description an outside program reads from
the result JSON.  Checked, per state of the path:

* ``hitch_angle``: every ``|wrap(yaw_{i-1} - yaw_i)|`` within its ``max_hitch_angle`` (at the
  path's states and at every densified sample between them);
* ``hitch``: the model's own body poses (what collision checking used) put each trailer's hitch
  point on its tower's, and where this module places the bodies, to ``hitch_tolerance``
  (1e-6 m);
* ``slip``: each trailer's axle moves along its own heading: between consecutive states the
  axle's displacement ``D`` and the mean heading ``e`` (normal ``n``) satisfy
  ``|D . n| <= slip_tolerance * |D| + 1e-6 m`` (default ``slip_tolerance`` 0.01, the tractor's
  sideways tolerance).  A no-slip axle's chord differs from its mean heading by a second-order
  term (a few 1e-4 of the chord at 5 cm spacing), so the test leaves room for that and none for
  sliding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError

__all__ = ["Hitches", "articulated_checks", "hitches_of", "place_bodies"]

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.intp]


@dataclass(frozen=True)
class Hitches:
    """The published geometry of a car with trailers, as the verifier reads it.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> h = hitches_of(vehicle("truck-trailer"))
    >>> h.towed_by, h.on_tower, h.on_body, h.reach
    ((0,), ((0.0, 0.0),), ((8.0, 0.0),), 17.124...)
    """

    rectangles: tuple[tuple[float, float, float, float], ...]
    towed_by: tuple[int, ...]
    on_tower: tuple[tuple[float, float], ...]
    on_body: tuple[tuple[float, float], ...]
    limits: tuple[float, ...]

    @property
    def reach(self) -> float:
        """A bound on how far any body point moves per radian of any single heading change,
        summed over all headings (the chain of hitch links plus the farthest corner).

        Examples
        --------
        >>> Hitches(((0, -1, 2, 1), (-1, -1, 1, 1)), (0,), ((-1.0, 0.0),), ((2.0, 0.0),),
        ...         (1.0,)).reach
        5.236...
        """
        corner = max(math.hypot(max(abs(r[0]), abs(r[2])), max(abs(r[1]), abs(r[3])))
                     for r in self.rectangles)
        links = sum(math.hypot(*p) for p in self.on_tower) + sum(
            math.hypot(*p) for p in self.on_body)
        return corner + links


def hitches_of(vehicle: Any) -> Hitches | None:
    """The hitch geometry of ``vehicle`` from its ``to_dict()``, or ``None`` if it has none.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> hitches_of(vehicle("car")) is None, len(hitches_of(vehicle("tug-2")).limits)
    (True, 2)
    """
    describe = getattr(vehicle, "to_dict", None)
    if describe is None:
        return None
    bodies = describe().get("bodies")
    if not isinstance(bodies, list) or len(bodies) < 2 or "towed_by" not in bodies[1]:
        return None
    try:
        rects = tuple(tuple(float(v) for v in b["rectangle"]) for b in bodies)
        towed = tuple(int(b["towed_by"]) for b in bodies[1:])
        tower = tuple((float(b["hitch_on_tower"][0]), float(b["hitch_on_tower"][1]))
                      for b in bodies[1:])
        own = tuple((float(b["hitch_on_body"][0]), float(b["hitch_on_body"][1]))
                    for b in bodies[1:])
        limits = tuple(float(b["max_hitch_angle"]) for b in bodies[1:])
    except (KeyError, TypeError, ValueError, IndexError):
        raise InputError("the vehicle's hitch description is incomplete", field="vehicle") from None
    if any(t != i for i, t in enumerate(towed)):
        raise InputError("each trailer must be towed by the body before it", field="vehicle")
    return Hitches(rects, towed, tower, own, limits)  # type: ignore[arg-type]


def _place(pose: FloatArray, point: tuple[float, float]) -> FloatArray:
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    return np.stack([pose[:, 0] + c * point[0] - s * point[1],
                     pose[:, 1] + s * point[0] + c * point[1]], axis=1)


def place_bodies(h: Hitches, states: FloatArray) -> FloatArray:
    """Body poses ``(n, k + 1, 3)`` from states: each trailer hangs from its tower's hitch.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> h = hitches_of(vehicle("car-trailer"))
    >>> place_bodies(h, np.array([[0.0, 0.0, 0.0, 0.0]])).round(6).tolist()
    [[[0.0, 0.0, 0.0], [-3.25, 0.0, 0.0]]]
    """
    n, k = states.shape[0], len(h.towed_by)
    out = np.empty((n, k + 1, 3))
    out[:, 0] = states[:, :3]
    for i in range(k):
        hitch = _place(out[:, h.towed_by[i]], h.on_tower[i])
        yaw = states[:, 3 + i]
        c, s = np.cos(yaw), np.sin(yaw)
        bx, by = h.on_body[i]
        out[:, i + 1, 0] = hitch[:, 0] - (c * bx - s * by)
        out[:, i + 1, 1] = hitch[:, 1] - (s * bx + c * by)
        out[:, i + 1, 2] = yaw
    return out


def _wrap(a: FloatArray) -> FloatArray:
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w >= np.pi, w - 2.0 * np.pi, w)


def articulated_checks(
    h: Hitches,
    states: FloatArray,
    model_poses: FloatArray,
    dense: FloatArray,
    owner: IndexArray,
    *,
    hitch_tolerance: float = 1e-6,
    slip_tolerance: float = 0.01,
) -> dict[str, IndexArray]:
    """State indices breaking each articulated rule (see the module docstring).

    ``model_poses`` are the vehicle's own body poses of ``states``; ``dense`` the densified
    states and ``owner`` the state each comes from.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> s = np.array([[0.0, 0.0, 0.0, 0.0], [0.05, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 1.2]])
    >>> out = articulated_checks(hitches_of(truck), s, truck.body_poses(s), s, np.arange(3))
    >>> out["hitch_angle"].tolist(), out["slip"].tolist(), out["hitch"].tolist()
    ([2], [1], [])
    """
    k = len(h.towed_by)
    # jackknife limits, at the states and between them
    limits = np.asarray(h.limits)
    tol = 1e-9
    angle_bad = np.any(np.abs(_wrap(dense[:, 2:2 + k] - dense[:, 3:3 + k])) > limits + tol, axis=1)
    # the model's poses joined at the hitches and where the verifier puts the bodies
    own = place_bodies(h, states)
    gap = np.zeros(len(states))
    for i in range(k):
        tower = _place(model_poses[:, h.towed_by[i]], h.on_tower[i])
        body = _place(model_poses[:, i + 1], h.on_body[i])
        gap = np.maximum(gap, np.hypot(*(tower - body).T))
    shift = np.max(np.hypot(own[..., 0] - model_poses[..., 0], own[..., 1] - model_poses[..., 1]),
                   axis=1)
    turn = np.max(np.abs(_wrap(own[..., 2] - model_poses[..., 2])), axis=1)
    hitch_bad = (gap > hitch_tolerance) | (shift > hitch_tolerance) | (turn > 1e-9)
    # no slip of any trailer axle
    slip = np.zeros(max(len(states) - 1, 0), dtype=bool)
    for i in range(1, k + 1):
        d = np.diff(own[:, i, :2], axis=0)
        yaw = own[:-1, i, 2] + 0.5 * _wrap(np.diff(own[:, i, 2]))
        lateral = np.abs(-d[:, 0] * np.sin(yaw) + d[:, 1] * np.cos(yaw))
        slip |= lateral > slip_tolerance * np.hypot(d[:, 0], d[:, 1]) + 1e-6
    return {
        "hitch_angle": np.unique(owner[angle_bad]).astype(np.intp),
        "hitch": np.flatnonzero(hitch_bad).astype(np.intp),
        "slip": np.flatnonzero(slip).astype(np.intp),
    }
