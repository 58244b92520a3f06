"""A path as trackers see it: gear segments between cusps, in the frame of motion.

A tracker follows one segment at a time (the states between two cusps, one gear).  Reverse
driving is folded into forward driving: in the *motion frame* a reversing car's heading is its
yaw plus pi and its steering angle is negated, and then the kinematic bicycle (rear-axle
reference) moving backwards obeys exactly the equations of one moving forwards, front-wheel
kinematics included.  So every controller is written once, for forward driving, and
:func:`nhplan.tracking.simulate` negates the steering it asks for in reverse.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.tracking.profile import SpeedProfile
from nhplan.trajectory import motion_lengths

__all__ = ["Projection", "Segment", "gear_spans", "segments"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Projection:
    """Where a point projects onto a segment.

    Attributes
    ----------
    index
        The motion ``index .. index + 1`` the point projects onto.
    s
        Arc length (m) from the segment start; below 0 or above ``length`` on the straight
        extensions beyond the ends.
    cross_track
        Signed distance (m), positive to the left of the direction of motion.
    heading
        Reference heading (rad) in the motion frame there.
    curvature
        Reference curvature (1/m) along the motion there.

    Examples
    --------
    >>> Projection(0, 0.5, 0.1, 0.0, 0.0).cross_track
    0.1
    """

    index: int
    s: float
    cross_track: float
    heading: float
    curvature: float


class Segment:
    """One gear's stretch of a path, in the motion frame.

    Parameters
    ----------
    states
        ``(M, 3)`` poses (rear axle, vehicle yaw) from one cusp (or the start) to the next.
    gear
        +1 forward, -1 reverse.
    speeds
        ``(M,)`` profile speed magnitudes (m/s).

    Examples
    --------
    >>> seg = Segment(np.array([[2, 0, 0], [1, 0, 0], [0, 0, 0]]), -1, np.zeros(3))  # reversing
    >>> seg.heading.round(6).tolist(), seg.length
    ([3.141593, 3.141593, 3.141593], 2.0)
    >>> p = seg.project(1.5, 0.2)
    >>> round(p.s, 6), round(p.cross_track, 6)    # driving towards -x, +y is to the right
    (0.5, -0.2)
    """

    def __init__(self, states: FloatArray, gear: int, speeds: FloatArray) -> None:
        s = np.asarray(states, dtype=float)
        if len(s) < 2:
            raise InputError("a path segment needs at least two states", field="states")
        self.gear = 1 if gear >= 0 else -1
        self.xy = s[:, :2].copy()
        self.heading = np.unwrap(s[:, 2] + (0.0 if self.gear > 0 else math.pi))
        self.s = np.concatenate([[0.0], np.cumsum(motion_lengths(s[:, :3]))])
        self.length = float(self.s[-1])
        ds = np.diff(self.s)
        k = np.zeros(len(ds))
        ok = ds > 1e-12
        k[ok] = np.diff(self.heading)[ok] / ds[ok]
        # curvature per state: the mean of the motions on either side
        self.curvature = np.concatenate([[k[0]], 0.5 * (k[:-1] + k[1:]), [k[-1]]])
        self.speeds = np.abs(np.asarray(speeds, dtype=float))
        d = np.diff(self.xy, axis=0)
        norm = np.hypot(d[:, 0], d[:, 1])
        self._chord = norm
        self._dir = d / np.maximum(norm, 1e-12)[:, None]

        self._front: dict[float, Segment] = {}

    def __len__(self) -> int:
        return len(self.xy)

    def front(self, wheelbase: float) -> Segment:
        """The path the front axle traces while the rear axle follows this segment.

        Its heading is the front wheels' direction of travel, ``heading + atan(L kappa)``.

        Examples
        --------
        >>> seg = Segment(np.array([[0, 0, 0], [1, 0, 0]]), 1, np.ones(2))
        >>> seg.front(2.0).xy.tolist()
        [[2.0, 0.0], [3.0, 0.0]]
        """
        key = float(wheelbase)
        got = self._front.get(key)
        if got is None:
            h = self.heading
            pts = np.stack([self.xy[:, 0] + key * np.cos(h), self.xy[:, 1] + key * np.sin(h),
                            h + np.arctan(key * self.curvature)], axis=1)
            got = Segment(pts, 1, self.speeds)
            self._front[key] = got
        return got

    def project(self, x: float, y: float, hint: int = 0, ahead: float = 4.0) -> Projection:
        """Project ``(x, y)`` onto the motions from 1 m before state ``hint`` to ``ahead`` m
        after it (the search window of a car that moves a little per step).

        Examples
        --------
        >>> seg = Segment(np.array([[0, 0, 0], [1, 0, 0]]), 1, np.zeros(2))
        >>> p = seg.project(2.0, -0.5)   # beyond the end, on the straight extension
        >>> p.index, p.s, p.cross_track
        (0, 2.0, -0.5)
        """
        hint = min(max(hint, 0), len(self._chord) - 1)
        s0 = float(self.s[hint])
        lo = max(int(np.searchsorted(self.s, s0 - 1.0)) - 1, 0)
        hi = min(int(np.searchsorted(self.s, s0 + ahead)) + 1, len(self._chord))
        d = self._dir[lo:hi]
        rx = x - self.xy[lo:hi, 0]
        ry = y - self.xy[lo:hi, 1]
        along = rx * d[:, 0] + ry * d[:, 1]
        t = np.clip(along, 0.0, self._chord[lo:hi])
        px = rx - t * d[:, 0]
        py = ry - t * d[:, 1]
        j = int(np.argmin(px * px + py * py))
        i = lo + j
        a = float(along[j])
        c = float(self._chord[i])
        last = len(self._chord) - 1
        if not ((i == 0 and a < 0.0) or (i == last and a > c)):
            a = min(max(a, 0.0), c)
        dx, dy = float(d[j, 0]), float(d[j, 1])
        cross = dx * float(ry[j]) - dy * float(rx[j])
        f = 0.0 if c <= 0 else min(max(a / c, 0.0), 1.0)
        heading = float(self.heading[i] + f * (self.heading[i + 1] - self.heading[i]))
        curv = float(self.curvature[i] + f * (self.curvature[i + 1] - self.curvature[i]))
        s = float(self.s[i]) + a * float(self.s[i + 1] - self.s[i]) / max(c, 1e-12)
        return Projection(i, s, cross, heading, curv)

    def sample(self, s: float) -> tuple[float, float, float, float]:
        """``(x, y, heading, curvature)`` at arc length ``s``, on the straight extensions
        beyond both ends.

        Examples
        --------
        >>> seg = Segment(np.array([[0, 0, 0], [1, 0, 0]]), 1, np.zeros(2))
        >>> seg.sample(3.0)
        (3.0, 0.0, 0.0, 0.0)
        """
        if s <= 0.0 or s >= self.length:
            end = 0 if s <= 0.0 else len(self.s) - 1
            h = float(self.heading[end])
            extra = s - float(self.s[end])
            return (float(self.xy[end, 0]) + extra * math.cos(h),
                    float(self.xy[end, 1]) + extra * math.sin(h), h, 0.0)
        i = int(np.searchsorted(self.s, s, side="right")) - 1
        i = min(max(i, 0), len(self.s) - 2)
        span = float(self.s[i + 1] - self.s[i])
        f = 0.0 if span <= 0 else (s - float(self.s[i])) / span
        x = float(self.xy[i, 0] + f * (self.xy[i + 1, 0] - self.xy[i, 0]))
        y = float(self.xy[i, 1] + f * (self.xy[i + 1, 1] - self.xy[i, 1]))
        h = float(self.heading[i] + f * (self.heading[i + 1] - self.heading[i]))
        k = float(self.curvature[i] + f * (self.curvature[i + 1] - self.curvature[i]))
        return x, y, h, k

    def speed_at(self, s: float) -> float:
        """The profile speed magnitude (m/s) at arc length ``s`` (0 beyond the ends).

        Examples
        --------
        >>> Segment(np.array([[0, 0, 0], [1, 0, 0]]), 1, np.array([0.0, 1.0])).speed_at(0.5)
        0.5
        """
        if s <= 0.0 or s >= self.length:
            return 0.0
        return float(np.interp(s, self.s, self.speeds))

    def curvature_at(self, s: float) -> float:
        """Reference curvature (1/m) at arc length ``s`` (0 beyond the ends).

        Examples
        --------
        >>> Segment(np.array([[0, 0, 0], [1, 0, 0]]), 1, np.zeros(2)).curvature_at(0.5)
        0.0
        """
        if s <= 0.0 or s >= self.length:
            return 0.0
        return float(np.interp(s, self.s, self.curvature))


def segments(profile: SpeedProfile) -> list[Segment]:
    """The gear segments of a timed path, split at its cusps.

    Examples
    --------
    >>> from nhplan.tracking import speed_profile
    >>> from nhplan.trajectory import Trajectory
    >>> t = Trajectory.of([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 0, 0]])
    >>> [(len(s), s.gear) for s in segments(speed_profile(t))]
    [(3, 1), (2, -1)]
    """
    traj = profile.trajectory
    return [Segment(traj.states[a : b + 1, :3], int(traj.gears[a]), profile.speeds[a : b + 1])
            for a, b in gear_spans(profile)]


def gear_spans(profile: SpeedProfile) -> list[tuple[int, int]]:
    """The first and last state index of every gear segment (the car's and the articulated
    segments are cut the same way).

    Examples
    --------
    >>> from nhplan.tracking import speed_profile
    >>> from nhplan.trajectory import Trajectory
    >>> gear_spans(speed_profile(Trajectory.of([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 0, 0]])))
    [(0, 2), (2, 3)]
    """
    n = len(profile.trajectory)
    if n < 2:
        raise InputError(f"a path to track needs at least two states, got {n}", field="states")
    cuts = [0, *profile.trajectory.cusp_indices.tolist(), n - 1]
    return [(a, b) for a, b in itertools.pairwise(cuts) if b > a]
