"""Steering between two poses for the planner: the exact curve, sampled at a spacing in metres.

The planner checks every motion by sampling it here and handing all poses to the collision
checker in one batch; the exported path is sampled from the same curves, so what was checked is
what is returned.  ``reeds_shepp`` and ``dubins`` use :mod:`nhplan.metrics` (exact words and
segments); ``se2`` interpolates ``x, y`` linearly and the yaw along the shorter way round.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import wrap_angle
from nhplan.trajectory import Trajectory

__all__ = ["Steering"]

FloatArray = NDArray[np.float64]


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

    Examples
    --------
    >>> import numpy as np
    >>> rs = Steering("reeds_shepp", radius=4.0, reach=3.8)
    >>> back = rs.sample(np.array([0.0, 0.0, 0.0]), np.array([-2.0, 0.0, 0.0]), 0.5)
    >>> back.length, back.directions.tolist()
    (2.0, [-1, -1, -1, -1, -1])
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

    def sample(self, q0: FloatArray, q1: FloatArray, step: float) -> Trajectory | None:
        """The motion ``q0 -> q1`` sampled with spacing <= ``step``, or None if no curve exists.

        Examples
        --------
        ``se2`` moves in a straight line (no metric kernel needed):

        >>> import numpy as np
        >>> se2 = Steering("se2", radius=0.0, reach=3.8)
        >>> se2.sample(np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), 0.25).states[:, 0]
        array([0.  , 0.25, 0.5 , 0.75, 1.  ])

        A Dubins car cannot reverse: 2 m back is a loop of about 27 m:

        >>> dubins = Steering("dubins", radius=4.0, reach=3.8)
        >>> path = dubins.sample(np.array([0.0, 0.0, 0.0]), np.array([-2.0, 0.0, 0.0]), 0.5)
        >>> round(path.length, 3), bool(np.all(path.directions == 1))
        (27.133, True)
        """
        if self._curve is None:
            return self._sample_se2(q0, q1, step)
        path = self._curve(tuple(q0), tuple(q1), self.radius)
        if path is None:
            return None
        if path.length <= 0.0:
            if np.allclose(q0, q1, rtol=0.0, atol=1e-12):
                return Trajectory.of(np.vstack([q0, q1]), 0.0)
            return None  # no curve found between distinct poses: treat the motion as invalid
        poses, _ = path.sample(step)
        poses = np.array(poses, dtype=float)
        end_error = np.abs(poses[-1] - q1)
        end_error[2] = abs(wrap_angle(end_error[2]))
        if len(poses) < 2 or end_error.max() > 1e-6:
            return None  # the curve does not end at q1: never check or export it
        poses[-1] = q1  # the closed-form end equals q1 up to rounding; make pieces join exactly
        poses[:, 2] = wrap_angle(poses[:, 2])
        return Trajectory.of(poses, float(path.length))

    def _sample_se2(self, q0: FloatArray, q1: FloatArray, step: float) -> Trajectory:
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
        return Trajectory.of(poses, dist)
