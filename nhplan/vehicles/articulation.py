"""When an articulated vehicle's own bodies collide: the hitch-zone rule, vectorized.

Rule (documented in DEVELOPERS.md, "Trailers"):

* two bodies that are **not** joined by a hitch must not overlap at all (touching counts as
  overlapping, as it does against obstacles);
* two **neighbours** (a tower and the trailer hitched to it) may overlap only inside the
  *hitch zone*: the disc around their hitch point whose radius ``rho`` is the farthest distance
  from the hitch of any point where the two bodies overlap when the vehicle stands in line,
  plus :data:`ALLOWANCE` (2 cm).  A semi-trailer's nose over the tractor's fifth wheel overlaps
  the tractor in line, so ``rho`` is the distance from the kingpin to the corners of that shared
  rectangle plus 2 cm (1.82 m for ``truck-trailer``); as the hitch turns, the overlap stays in
  that disc until the trailer's side reaches the cab (at 69.2 degrees).  Neighbours that do not
  overlap in line (a drawbar trailer) get ``rho = 0.02``: they may touch within 2 cm of the hitch
  point and nowhere else.

Speed: whether two neighbours collide depends on their hitch angle only, so each hitch gets a
*certified safe angle* (:func:`safe_hitch_angles`) below which they provably do not; only states
beyond it (usually beyond the jackknife limit already) need the exact test.  Bodies that share no
hitch are first compared by their bounding circles.

The test is exact for rectangles: the intersection of two convex polygons is a convex polygon
whose vertices are corners of one inside the other or crossings of their edges, and it lies in a
disc exactly when all those vertices do.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import Rectangle

if TYPE_CHECKING:
    from nhplan.vehicles.trailers import CarWithTrailers

__all__ = [
    "ALLOWANCE",
    "hitch_zone_radii",
    "overlap_outside",
    "safe_hitch_angles",
    "self_collisions",
    "world_corners",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Slack (m) of the containment and disc tests, far below any geometry that matters.
TOL = 1e-9
#: Added to every hitch zone's radius (m): neighbours may overlap this close to the hitch.
ALLOWANCE = 0.02


def hitch_zone_radii(model: CarWithTrailers) -> tuple[float, ...]:
    """The hitch-zone radius ``rho_i`` of every hitch (m): see the module docstring.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> [round(r, 4) for r in hitch_zone_radii(vehicle("truck-trailer"))]
    [1.8228]
    >>> hitch_zone_radii(vehicle("tug-2"))
    (0.02, 0.02)
    """
    radii = []
    bodies = model.bodies
    for i, (t, h) in enumerate(zip(model.trailers, model.offsets, strict=True)):
        tower = bodies[i].rectangle
        # the trailer's rectangle in the tower's frame, in line: its axle at h - d
        ax = h - t.length
        own = Rectangle(ax + t.rectangle.xmin, t.rectangle.ymin, ax + t.rectangle.xmax,
                        t.rectangle.ymax)
        x0, x1 = max(tower.xmin, own.xmin), min(tower.xmax, own.xmax)
        y0, y1 = max(tower.ymin, own.ymin), min(tower.ymax, own.ymax)
        if x0 > x1 or y0 > y1:
            radii.append(ALLOWANCE)
        else:
            far = max(math.hypot(x - h, y) for x in (x0, x1) for y in (y0, y1))
            radii.append(far + ALLOWANCE)
    return tuple(radii)


def _trailer_in_tower_frame(t_length: float, h: float, phi: FloatArray) -> FloatArray:
    """Axle poses ``(n, 3)`` of a trailer at hitch angles ``phi`` in its tower's axle frame."""
    yaw = -phi
    return np.stack([h - t_length * np.cos(yaw), -t_length * np.sin(yaw), yaw], axis=1)


def safe_hitch_angles(model: CarWithTrailers, radii: tuple[float, ...]) -> tuple[float, ...]:
    """For every hitch, an angle ``a`` (rad) such that for ``|phi| <= a`` the two neighbours
    provably satisfy the hitch-zone rule with zone radii ``radii``.

    Hitch angles ``phi_j = j * delta`` are tested with the trailer's rectangle grown by
    ``R delta / 2`` (``R``: its farthest corner from the hitch).  Turning the trailer about the
    hitch by at most ``delta / 2`` moves none of its points farther than that and keeps every
    point's distance to the hitch, so a point of overlap outside the zone at any angle within
    ``delta / 2`` of ``phi_j`` would show as one of the grown rectangle at ``phi_j``.  The
    certified range ends half a step after the last passing sample (both signs, the smaller).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> [round(math.degrees(a), 1) for a in safe_hitch_angles(truck, truck.hitch_zone_radii)]
    [69.0]
    """
    out = []
    bodies = model.bodies
    for i, (t, h) in enumerate(zip(model.trailers, model.offsets, strict=True)):
        rect = t.rectangle
        far = max(math.hypot(x - t.length, y) for x, y in rect.corners())
        delta = 0.5 * ALLOWANCE / far
        grow = 0.5 * far * delta
        grown = Rectangle(rect.xmin - grow, rect.ymin - grow, rect.xmax + grow, rect.ymax + grow)
        steps = np.arange(0, math.floor(math.pi / delta) + 1, dtype=float) * delta
        tower = world_corners(bodies[i].rectangle, np.zeros((1, 3)))
        best = math.pi
        for sign in (1.0, -1.0):
            poses = _trailer_in_tower_frame(t.length, h, sign * steps)
            corners = world_corners(grown, poses)
            n = len(steps)
            bad = overlap_outside(np.broadcast_to(tower, (n, 4, 2)), corners,
                                  np.tile([h, 0.0], (n, 1)), radii[i])
            first = int(np.argmax(bad)) if bad.any() else n
            best = min(best, 0.0 if first == 0 else (first - 1) * delta + 0.5 * delta)
        out.append(best)
    return tuple(out)


def world_corners(rect: Rectangle, poses: FloatArray) -> FloatArray:
    """Corners ``(n, 4, 2)`` (counter-clockwise) of ``rect`` placed at ``poses`` ``(n, 3)``.

    Examples
    --------
    >>> world_corners(Rectangle(0, 0, 2, 1), np.array([[1.0, 1.0, 0.0]])).tolist()
    [[[1.0, 1.0], [3.0, 1.0], [3.0, 2.0], [1.0, 2.0]]]
    """
    local = rect.corners()
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * local[None, :, 0] - s * local[None, :, 1]
    y = poses[:, 1:2] + s * local[None, :, 0] + c * local[None, :, 1]
    return np.stack([x, y], axis=-1)


def _inside(points: FloatArray, quad: FloatArray) -> BoolArray:
    """``points`` ``(n, m, 2)`` inside or on the convex counter-clockwise ``quad`` ``(n, 4, 2)``."""
    ok = np.ones(points.shape[:2], dtype=bool)
    for j in range(4):
        a, b = quad[:, j], quad[:, (j + 1) % 4]
        ex, ey = (b - a)[:, 0:1], (b - a)[:, 1:2]
        norm = np.hypot(ex, ey)
        cross = ex * (points[..., 1] - a[:, 1:2]) - ey * (points[..., 0] - a[:, 0:1])
        ok &= cross >= -TOL * norm
    return ok


def overlap_outside(
    a: FloatArray, b: FloatArray, centre: FloatArray | None = None, radius: float = 0.0
) -> BoolArray:
    """Whether convex quads ``a`` and ``b`` ``(n, 4, 2)`` overlap outside a disc, ``(n,)``.

    With ``centre=None`` any overlap (touching included) counts.

    Examples
    --------
    >>> sq = world_corners(Rectangle(-1, -1, 1, 1), np.array([[0.0, 0.0, 0.0]]))
    >>> far = world_corners(Rectangle(-1, -1, 1, 1), np.array([[1.5, 0.0, 0.0]]))
    >>> overlap_outside(sq, far).tolist(), overlap_outside(sq, far, np.zeros((1, 2)), 1.0).tolist()
    ([True], [True])
    >>> overlap_outside(sq, far, np.array([[0.75, 0.0]]), 1.1).tolist()
    [False]
    """
    pts = [a, b]
    masks = [_inside(a, b), _inside(b, a)]
    # edge crossings
    p = a[:, :, None, :]
    r = np.roll(a, -1, axis=1)[:, :, None, :] - p
    q = b[:, None, :, :]
    s = np.roll(b, -1, axis=1)[:, None, :, :] - q
    denom = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / denom
        u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / denom
    # (near-)parallel edges never cross at a single point; their overlap, if any, ends at
    # corners of one inside the other, found above
    scale = np.hypot(r[..., 0], r[..., 1]) * np.hypot(s[..., 0], s[..., 1])
    cross_ok = (np.abs(denom) > 1e-12 * scale) & (t >= -TOL) & (t <= 1 + TOL) & (u >= -TOL) & (
        u <= 1 + TOL
    )
    n = a.shape[0]
    crossing = p + np.where(cross_ok, t, 0.0)[..., None] * r
    pts.append(crossing.reshape(n, 16, 2))
    masks.append(cross_ok.reshape(n, 16))
    points = np.concatenate(pts, axis=1)
    mask = np.concatenate(masks, axis=1)
    if centre is None:
        return np.any(mask, axis=1)
    dist = np.hypot(points[..., 0] - centre[:, 0:1], points[..., 1] - centre[:, 1:2])
    return np.any(mask & (dist > radius + TOL), axis=1)


def _circle(rect: Rectangle) -> tuple[float, float, float]:
    """Centre (in the body frame) and radius of the circle through a rectangle's corners."""
    cx, cy = 0.5 * (rect.xmin + rect.xmax), 0.5 * (rect.ymin + rect.ymax)
    return cx, cy, 0.5 * math.hypot(rect.xmax - rect.xmin, rect.ymax - rect.ymin)


def self_collisions(model: CarWithTrailers, states: FloatArray) -> BoolArray:
    """True where two of the vehicle's own bodies collide under the hitch-zone rule, ``(n,)``.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> truck = vehicle("truck-trailer")
    >>> self_collisions(truck, np.array([[0, 0, 0, 0.0], [0, 0, 0, 1.0], [0, 0, 0, 2.0]])).tolist()
    [False, False, True]
    """
    poses = model.body_poses(states)
    n = poses.shape[0]
    radii = model.hitch_zone_radii
    safe = model.safe_hitch_angles
    angles = np.abs(model.hitch_angles(states))
    bodies = model.bodies
    hit = np.zeros(n, dtype=bool)
    for i in range(len(bodies)):
        for j in range(i + 1, len(bodies)):
            if j == i + 1:
                todo = np.flatnonzero(~hit & (angles[:, i] > safe[i]))
            else:  # bounding circles first
                (ax, ay, ar), (bx, by, br) = _circle(bodies[i].rectangle), _circle(
                    bodies[j].rectangle)
                pi, pj = poses[:, i], poses[:, j]
                dx = (pi[:, 0] + np.cos(pi[:, 2]) * ax - np.sin(pi[:, 2]) * ay) - (
                    pj[:, 0] + np.cos(pj[:, 2]) * bx - np.sin(pj[:, 2]) * by)
                dy = (pi[:, 1] + np.sin(pi[:, 2]) * ax + np.cos(pi[:, 2]) * ay) - (
                    pj[:, 1] + np.sin(pj[:, 2]) * bx + np.cos(pj[:, 2]) * by)
                todo = np.flatnonzero(~hit & (np.hypot(dx, dy) <= ar + br + TOL))
            if todo.size == 0:
                continue
            a = world_corners(bodies[i].rectangle, poses[todo, i])
            b = world_corners(bodies[j].rectangle, poses[todo, j])
            if j == i + 1:
                h = model.offsets[i]
                pt = poses[todo, i]
                centre = np.stack([pt[:, 0] + h * np.cos(pt[:, 2]),
                                   pt[:, 1] + h * np.sin(pt[:, 2])], axis=1)
                found = overlap_outside(a, b, centre, radii[i])
            else:
                found = overlap_outside(a, b)
            hit[todo[found]] = True
    return hit
