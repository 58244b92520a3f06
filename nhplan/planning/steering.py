"""Steering between two poses for the planner: the exact curve, sampled at a spacing in metres.

The planner checks every motion by sampling it here and handing all poses to the collision
checker in one batch; the exported path is sampled from the same curves, so what was checked is
what is returned.  ``reeds_shepp`` and ``dubins`` use :mod:`nhplan.metrics` (exact words and
segments); ``se2`` interpolates ``x, y`` linearly and the yaw along the shorter way round.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import wrap_angle

__all__ = ["Piece", "Steering"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Piece:
    """One sampled motion: ``poses (N, 3)`` (first = q0, last = q1), ``gears (N,)``, length."""

    poses: FloatArray
    gears: NDArray[np.int8]
    length: float


class Steering:
    """Exact steering for one metric and turning radius.

    Parameters
    ----------
    metric
        ``"reeds_shepp"``, ``"dubins"`` or ``"se2"``.
    radius
        Minimum turning radius (m) for the curved metrics.
    reach
        Largest distance (m) from the reference point to a footprint point; ``se2`` uses it to
        space samples of a rotation so that no footprint point moves more than the step.
    """

    def __init__(self, metric: str, radius: float, reach: float) -> None:
        self.metric = metric
        self.radius = float(radius)
        self.reach = float(reach)
        from nhplan import metrics

        curves: dict[str, Any] = {
            "reeds_shepp": metrics.reeds_shepp_path,
            "dubins": metrics.dubins_path,
            "se2": None,
        }
        self._curve = curves[metric]

    def sample(self, q0: FloatArray, q1: FloatArray, step: float) -> Piece | None:
        """The motion ``q0 -> q1`` sampled with spacing <= ``step``, or None if no curve exists."""
        if self._curve is None:
            return self._sample_se2(q0, q1, step)
        path = self._curve(tuple(q0), tuple(q1), self.radius)
        if path is None:
            return None
        if path.length <= 0.0:
            if np.allclose(q0, q1, rtol=0.0, atol=1e-12):
                poses = np.vstack([q0, q1]).astype(float)
                return Piece(poses, np.ones(2, dtype=np.int8), 0.0)
            return None  # no curve found between distinct poses: treat the motion as invalid
        poses, gears = path.sample(step)
        poses = np.array(poses, dtype=float)
        end_error = np.abs(poses[-1] - q1)
        end_error[2] = abs(wrap_angle(end_error[2]))
        if len(poses) < 2 or end_error.max() > 1e-6:
            return None  # the curve does not end at q1: never check or export it
        poses[-1] = q1  # the closed-form end equals q1 up to rounding; make pieces join exactly
        poses[:, 2] = wrap_angle(poses[:, 2])
        return Piece(poses, np.asarray(gears, dtype=np.int8), float(path.length))

    def _sample_se2(self, q0: FloatArray, q1: FloatArray, step: float) -> Piece:
        dyaw = float(wrap_angle(q1[2] - q0[2]))
        dx, dy = float(q1[0] - q0[0]), float(q1[1] - q0[1])
        dist = math.hypot(dx, dy)
        n = max(1, math.ceil(max(dist, self.reach * abs(dyaw)) / step))
        t = np.linspace(0.0, 1.0, n + 1)
        poses = np.empty((n + 1, 3))
        poses[:, 0] = q0[0] + t * dx
        poses[:, 1] = q0[1] + t * dy
        poses[:, 2] = wrap_angle(q0[2] + t * dyaw)
        poses[-1] = q1
        # Not a drivable gear: the sign of the displacement along the mean heading.
        along = dx * math.cos(q0[2] + dyaw / 2) + dy * math.sin(q0[2] + dyaw / 2)
        gear = 1 if along >= 0 else -1
        return Piece(poses, np.full(n + 1, gear, dtype=np.int8), dist)


def join(pieces: list[Piece]) -> tuple[FloatArray, NDArray[np.int8], float, int]:
    """Concatenate consecutive pieces into ``(states, directions, length, cusps)``.

    The shared pose between pieces appears once; ``directions[i]`` is the gear of the motion
    leaving state ``i`` (the last state repeats the final gear).
    """
    if not pieces:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int8), 0.0, 0
    states = [pieces[0].poses[:1]]
    labels = []
    for p in pieces:
        states.append(p.poses[1:])
        labels.append(p.gears[1:])
    out = np.vstack(states)
    label = np.concatenate(labels) if labels else np.zeros(0, dtype=np.int8)
    # A cusp pose appears twice in a sampled curve (old gear, then new); keep it once.
    keep = np.ones(len(out), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(out, axis=0)) > 1e-12, axis=1)
    label = np.concatenate([[1], label])[keep][1:] if len(label) else label
    out = out[keep]
    directions = np.ones(len(out), dtype=np.int8)
    if len(out) > 1:
        # The gear of each motion from its geometry (displacement along the mean heading), which
        # does not depend on how the sampler labels a cusp sample; the sampler's label decides
        # only for zero-length steps.
        d = np.diff(out[:, :2], axis=0)
        mean_yaw = out[:-1, 2] + wrap_angle(np.diff(out[:, 2])) / 2.0
        along = d[:, 0] * np.cos(mean_yaw) + d[:, 1] * np.sin(mean_yaw)
        g = np.where(along > 1e-12, 1, np.where(along < -1e-12, -1, label)).astype(np.int8)
        directions[:-1] = g
        directions[-1] = g[-1]
    cusps = int(np.count_nonzero(np.diff(directions[:-1]) != 0)) if len(out) > 2 else 0
    length = float(sum(p.length for p in pieces))
    return out, directions, length, cusps
