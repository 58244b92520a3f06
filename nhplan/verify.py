"""An independent check of a returned path: collision, bounds, curvature, gear and continuity.

This module deliberately shares no code with the planner (``nhplan.planning``), the steering
functions (``nhplan.metrics``) or the FCL checker (``nhplan.collision``): footprints are placed
with its own numpy transforms and tested against the obstacles with shapely, and curvature and
tangency are estimated from consecutive states alone.  A path passes when

* at a fine resolution (``check_step``, by default 1/4 of the planner's 0.05 m) no footprint
  touches an obstacle and every footprint corner lies inside the bounds;
* between cusps the curvature is at most ``1 / r_min`` (plus 1 %), both as the rate of change
  of the heading and as the turning of the trace itself (the direction of motion);
* the motion is tangent to the heading (no sideways motion) and agrees with ``directions``;
* consecutive states are at most ``max_spacing`` (0.05 m) apart;
* the first and last states equal the start and goal;
* for a car with trailers (:mod:`nhplan.verify_articulated`): the bodies are placed from the
  vehicle's published hitch geometry, not by the model, and every body is checked as above;
  each hitch angle stays within its limit, the model's bodies meet at the hitches (1e-6 m),
  and no trailer axle slips sideways.  Curvature and sideways checks apply to the tractor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from nhplan.errors import InputError
from nhplan.geometry import Pose
from nhplan.vehicles import VehicleModel
from nhplan.verify_articulated import articulated_checks, hitches_of, place_bodies
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from shapely.geometry.base import BaseGeometry

__all__ = ["VIOLATION_NAMES", "Verification", "verify"]

#: Every violation kind the verifier counts, in report order.
VIOLATION_NAMES: tuple[str, ...] = (
    "collision",
    "out_of_bounds",
    "curvature",
    "sideways",
    "gear",
    "gap",
    "start",
    "goal",
    "hitch_angle",
    "hitch",
    "slip",
)


@dataclass(frozen=True, eq=False)
class Verification:
    """The verifier's judgement of one path.

    Attributes
    ----------
    feasible
        True when no violation of any kind was found.
    violations
        Count per violation kind (every name in :data:`VIOLATION_NAMES`, zeros included).
        Counts are of states (or of the motions leaving them) that break the rule.
    violation_indices
        For each kind, the sorted state indices where it happens (a violation on the motion from
        state ``i`` to ``i + 1`` is reported at ``i``).
    max_curvature
        The largest curvature estimated from the change of heading between consecutive states
        (1/m).
    max_spacing
        The largest distance between consecutive states (m).
    check_step
        The spacing (m) at which footprints were checked against obstacles and bounds.
    checked_poses
        How many poses were checked for collision.

    Examples
    --------
    A straight 4 m drive that ends with the car's nose in the obstacle:

    >>> import numpy as np, shapely
    >>> from nhplan import World, Bounds, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> states = np.column_stack([np.linspace(2, 6, 81), np.full(81, 2.0), np.zeros(81)])
    >>> v = verify(states, np.ones(81), world, vehicle("car"), states[0], states[-1])
    >>> v.feasible, v.violations["collision"], v.violation_indices["collision"][:3]
    (False, 14, array([67, 68, 69]))
    >>> v.check_step, round(v.max_spacing, 6), v.max_curvature
    (0.0125, 0.05, 0.0)
    """

    feasible: bool
    violations: dict[str, int]
    violation_indices: dict[str, NDArray[np.intp]] = field(default_factory=dict)
    max_curvature: float = 0.0
    max_spacing: float = 0.0
    check_step: float = 0.0
    checked_poses: int = 0

    def summary(self) -> str:
        """One line: ``feasible`` or the non-zero violation counts.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> states = np.column_stack([np.linspace(2, 6, 81), np.full(81, 2.0), np.zeros(81)])
        >>> v = verify(states, np.ones(81), world, vehicle("car"), states[0], states[-1])
        >>> v.summary()
        'infeasible (collision=14)'
        """
        if self.feasible:
            return "feasible"
        bad = ", ".join(f"{k}={v}" for k, v in self.violations.items() if v)
        return f"infeasible ({bad})"

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready copy (index arrays as lists), as ``nhplan plan --out`` writes it.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> from nhplan import World, Bounds, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> states = np.column_stack([np.linspace(2, 6, 81), np.full(81, 2.0), np.zeros(81)])
        >>> v = verify(states, np.ones(81), world, vehicle("car"), states[0], states[-1])
        >>> d = v.to_dict()
        >>> d["feasible"], d["violations"]["collision"], d["violation_indices"]["collision"][:3]
        (False, 14, [67, 68, 69])
        """
        return {
            "feasible": self.feasible,
            "violations": dict(self.violations),
            "violation_indices": {
                k: [int(i) for i in v] for k, v in self.violation_indices.items()
            },
            "max_curvature": self.max_curvature,
            "max_spacing": self.max_spacing,
            "check_step": self.check_step,
            "checked_poses": self.checked_poses,
        }


def _wrap(a: NDArray[np.float64]) -> NDArray[np.float64]:
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w >= np.pi, w - 2.0 * np.pi, w)


def _corners(poses: NDArray[np.float64], rect: Any) -> NDArray[np.float64]:
    """World corners ``(M, 4, 2)`` of a body rectangle at poses ``(M, 3)`` (own transform)."""
    local = np.array(
        [
            [rect.xmin, rect.ymin],
            [rect.xmax, rect.ymin],
            [rect.xmax, rect.ymax],
            [rect.xmin, rect.ymax],
        ],
        dtype=float,
    )
    c = np.cos(poses[:, 2])[:, None]
    s = np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * local[None, :, 0] - s * local[None, :, 1]
    y = poses[:, 1:2] + s * local[None, :, 0] + c * local[None, :, 1]
    return np.stack([x, y], axis=-1)


def _densify(
    states: NDArray[np.float64], step: float, reach: float
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """States re-sampled so that no point of a body moves more than ``step`` between samples.

    Positions are interpolated linearly, angles (columns 2..) along the shorter way round.
    ``reach`` bounds how far a body point lies from the reference point (so a rotation by
    ``d`` moves it at most ``reach * d``).  Returns the samples and, for each, the index of the
    state the motion starts from.
    """
    n = len(states)
    if n == 1:
        return states.copy(), np.zeros(1, dtype=np.intp)
    d = np.diff(states, axis=0)
    d[:, 2:] = _wrap(d[:, 2:])
    move = np.hypot(d[:, 0], d[:, 1]) + reach * np.max(np.abs(d[:, 2:]), axis=1)
    pieces = np.maximum(1, np.ceil(move / step).astype(np.intp))
    seg = np.repeat(np.arange(n - 1), pieces)
    offsets = np.arange(len(seg)) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    t = (offsets / pieces[seg])[:, None]
    dense = states[seg] + t * d[seg]
    dense = np.vstack([dense, states[-1:]])
    dense[:, 2:] = _wrap(dense[:, 2:])
    return dense, np.append(seg, n - 1)


def verify(
    states: ArrayLike,
    directions: ArrayLike | None,
    world: World,
    vehicle: VehicleModel,
    start: Pose | ArrayLike | None = None,
    goal: Pose | ArrayLike | None = None,
    *,
    check_step: float = 0.0125,
    max_spacing: float = 0.05,
    curvature_tolerance: float = 0.01,
    sideways_tolerance: float = 0.01,
    endpoint_tolerance: float = 1e-3,
    goal_tolerance: tuple[float, float] = (0.0, 0.0),
    goal_polygon: BaseGeometry | None = None,
    goal_heading_interval: tuple[float, float] | None = None,
    margin: float = 0.0,
) -> Verification:
    """Check a path independently of the code that produced it.

    Parameters
    ----------
    states
        ``(N, len(vehicle.state_names))`` states; columns 0..2 are the lead body's
        ``x, y, yaw`` and further columns are angles.
    directions
        ``(N,)`` gear (+1/-1) of the motion leaving each state, or ``None`` to skip the gear
        check.
    world, vehicle
        The obstacles and bounds, and the vehicle whose bodies are checked.
    start, goal
        Poses the path must begin and end at; default to ``world.start`` / ``world.goal``;
        skipped when neither is given.
    check_step
        Largest movement (m) of any footprint point between two collision checks.
    max_spacing
        Largest allowed distance (m) between consecutive states.
    curvature_tolerance
        Relative slack on ``1 / vehicle.min_turning_radius``.
    sideways_tolerance
        Largest angle (rad) between the displacement and the (mean) heading axis.
    endpoint_tolerance
        Largest position (m) and yaw (rad) error of the first/last state.
    goal_tolerance
        ``(position m, heading rad)`` the last state may be off ``goal`` (a goal region).
    goal_polygon, goal_heading_interval
        A goal region given as a polygon for the reference point and a ``(low, high)``
        heading interval (counter-clockwise), instead of a pose and tolerances.
    margin
        Clearance (m) every footprint must keep from every obstacle (the footprints are
        buffered by it, round corners, before the intersection test).

    Returns
    -------
    Verification

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan import World, Bounds, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), ())
    >>> states = np.column_stack([np.linspace(2, 6, 81), np.full(81, 5.0), np.zeros(81)])
    >>> v = verify(states, np.ones(81), world, vehicle("car"), states[0], states[-1])
    >>> v.feasible, v.summary()
    (True, 'feasible')
    """
    names = tuple(vehicle.state_names)
    arr = np.asarray(states, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != len(names) or arr.shape[0] < 1:
        raise InputError(
            f"expected a non-empty array of shape (N, {len(names)}), got {arr.shape}",
            field="states",
        )
    if not np.all(np.isfinite(arr)):
        raise InputError("contains NaN or infinite values", field="states")
    if not (check_step > 0 and max_spacing > 0):
        raise InputError("check_step and max_spacing must be > 0", field="check_step")
    n = len(arr)
    idx: dict[str, NDArray[np.intp]] = {}
    empty = np.zeros(0, dtype=np.intp)

    # --- collision and bounds, at a fine resolution --------------------------------------
    hitches = hitches_of(vehicle) if len(names) > 3 else None
    if hitches is not None:
        # each heading moves the points of the bodies after it by at most the chain's length
        # per radian; the headings change one after another in the worst case
        reach = hitches.reach * (len(names) - 2)
    else:
        reach = max(
            math.hypot(max(abs(b.rectangle.xmin), abs(b.rectangle.xmax)),
                       max(abs(b.rectangle.ymin), abs(b.rectangle.ymax)))
            for b in vehicle.bodies
        )
        reach *= len(vehicle.bodies)
    dense, owner = _densify(arr, check_step, reach)
    if hitches is not None:
        body_poses = place_bodies(hitches, dense)
    else:
        body_poses = np.asarray(vehicle.body_poses(dense), dtype=float).reshape(
            len(dense), len(vehicle.bodies), 3
        )
    hit = np.zeros(len(dense), dtype=bool)
    out = np.zeros(len(dense), dtype=bool)
    b = world.bounds
    tree = world.obstacle_tree  # the obstacles near each footprint, not a union of them all
    for k, body in enumerate(vehicle.bodies):
        corners = _corners(body_poses[:, k, :], body.rectangle)
        eps = 1e-9 * max(1.0, float(np.max(np.abs(corners))))
        out |= np.any(
            (corners[..., 0] < b.xmin - eps)
            | (corners[..., 0] > b.xmax + eps)
            | (corners[..., 1] < b.ymin - eps)
            | (corners[..., 1] > b.ymax + eps),
            axis=1,
        )
        if len(tree):
            # Only footprints whose enclosing disc (centre of the corners, radius to the
            # farthest corner, plus the margin) reaches an obstacle can touch one: the exact
            # polygon test runs for those alone; one disc per path state covers the discs of
            # all its densified poses.
            centre = corners.mean(axis=1)
            radius = float(np.max(np.hypot(*(corners - centre[:, None, :]).transpose(2, 0, 1))))
            first = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
            sizes = np.diff(np.r_[first, len(owner)])
            anchor = centre[first][np.repeat(np.arange(len(first)), sizes)]
            spread = np.maximum.reduceat(np.hypot(*(centre - anchor).T), first)
            disc = radius * (1 + 1e-9) + 1e-9 + float(margin) + spread
            near_state = np.zeros(len(first), dtype=bool)
            pairs = tree.query(shapely.points(centre[first]), predicate="dwithin", distance=disc)
            near_state[pairs[0]] = True
            rows = np.flatnonzero(np.repeat(near_state, sizes))
            if len(rows):
                polys = shapely.polygons(corners[rows])
                if margin > 0:
                    polys = shapely.buffer(polys, float(margin), quad_segs=4)
                pairs = tree.query(polys, predicate="intersects")
                hit[rows[np.unique(pairs[0])]] = True
    idx["collision"] = np.unique(owner[hit])
    idx["out_of_bounds"] = np.unique(owner[out])

    # --- differential constraints, from consecutive lead-body poses ------------------------
    xy = arr[:, :2]
    if n > 1:
        dxy = np.diff(xy, axis=0)
        chord = np.hypot(dxy[:, 0], dxy[:, 1])
        dyaw = _wrap(np.diff(arr[:, 2]))
        kmax = 1.0 / float(vehicle.min_turning_radius)
        # For a circular arc, chord = 2 r sin(|dyaw| / 2): exact for arcs, tiny steps or not.
        bend = 2.0 * np.sin(np.abs(dyaw) / 2.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            curv = np.where(chord > 0, bend / chord, np.where(bend > 0, np.inf, 0.0))
        max_curv = float(np.max(curv))
        heading_bad = np.flatnonzero(bend > (1.0 + curvature_tolerance) * kmax * chord + 1e-9)
        moving = chord > 1e-6
        mean_yaw = arr[:-1, 2] + dyaw / 2.0
        motion_dir = np.arctan2(dxy[:, 1], dxy[:, 0])
        # The trace itself must bend no more than the car can, whatever the headings say: the
        # direction of motion (modulo pi, so cusps do not count) turns by at most k_max per
        # metre between the midpoints of consecutive steps (exact for a sampled arc).  Steps
        # under 0.1 mm are skipped: their direction is rounding noise far from the origin.
        mv = np.flatnonzero(chord > 1e-4)
        trace_bad = empty
        if mv.size > 1:
            turn = np.abs(_wrap(2.0 * np.diff(motion_dir[mv]))) / 2.0
            between = 0.5 * (chord[mv[:-1]] + chord[mv[1:]])
            trace_bad = mv[1:][turn > (1.0 + curvature_tolerance) * kmax * between + 1e-9]
        idx["curvature"] = np.union1d(heading_bad, trace_bad)
        dev = np.abs(_wrap(motion_dir - mean_yaw))  # 0 forward, pi backward
        axis_dev = np.minimum(dev, np.pi - dev)
        idx["sideways"] = np.flatnonzero(moving & (axis_dev > sideways_tolerance))
        if directions is not None:
            gears = np.asarray(directions).reshape(-1)
            if gears.shape != (n,):
                raise InputError(f"expected {n} directions, got {gears.shape}", field="directions")
            actual = np.where(dev < np.pi / 2, 1, -1)
            clear = moving & (axis_dev <= np.pi / 4)
            idx["gear"] = np.flatnonzero(clear & (actual != np.sign(gears[:-1])))
        else:
            idx["gear"] = empty
        idx["gap"] = np.flatnonzero(chord > max_spacing + 1e-9)
        spacing = float(np.max(chord))
    else:
        max_curv = 0.0
        spacing = 0.0
        for key in ("curvature", "sideways", "gear", "gap"):
            idx[key] = empty

    if hitches is not None:
        model_poses = np.asarray(vehicle.body_poses(arr), dtype=float)
        idx.update(articulated_checks(hitches, arr, model_poses, dense, owner,
                                      slip_tolerance=sideways_tolerance))
    else:
        for key in ("hitch_angle", "hitch", "slip"):
            idx[key] = empty

    # --- endpoints --------------------------------------------------------------------------
    def off(state: NDArray[np.float64], pose: Any, dp_tol: float, dy_tol: float) -> bool:
        if pose is None:
            return False
        full = np.asarray(list(pose), dtype=np.float64).reshape(-1)
        p = full[:3]
        dp = math.hypot(state[0] - p[0], state[1] - p[1])
        dy = abs(float(_wrap(np.array([state[2] - p[2]]))[0]))
        if len(full) > 3 and len(full) == len(state):  # trailer headings given too
            dy = max(dy, float(np.max(np.abs(_wrap(state[3:] - full[3:])))))
        return dp > dp_tol or dy > dy_tol

    def off_goal(state: NDArray[np.float64], pose: Any) -> bool:
        pos_tol = max(endpoint_tolerance, float(goal_tolerance[0]))
        head_tol = max(endpoint_tolerance, float(goal_tolerance[1]))
        if goal_polygon is None and goal_heading_interval is None:
            return off(state, pose, pos_tol, head_tol)
        if goal_polygon is not None:
            where = shapely.Point(float(state[0]), float(state[1]))
            if where.distance(goal_polygon) > endpoint_tolerance:
                return True
        elif off(state, pose, pos_tol, math.inf):
            return True
        if goal_heading_interval is not None:
            lo, hi = (float(v) for v in goal_heading_interval)
            width = (hi - lo) % (2 * math.pi)
            return bool((state[2] - lo) % (2 * math.pi) > width + endpoint_tolerance)
        return off(state, pose, math.inf, head_tol)

    start_pose = start if start is not None else world.start
    goal_pose = goal if goal is not None else world.goal
    bad_start = off(arr[0], start_pose, endpoint_tolerance, endpoint_tolerance)
    idx["start"] = np.array([0], dtype=np.intp) if bad_start else empty
    idx["goal"] = np.array([n - 1], dtype=np.intp) if off_goal(arr[-1], goal_pose) else empty

    indices = {k: np.asarray(idx[k], dtype=np.intp) for k in VIOLATION_NAMES}
    counts = {k: len(v) for k, v in indices.items()}
    return Verification(
        feasible=not any(counts.values()),
        violations=counts,
        violation_indices=indices,
        max_curvature=max_curv,
        max_spacing=spacing,
        check_step=float(check_step),
        checked_poses=len(dense),
    )
