"""Three geometric steering laws: PID on the path errors, pure pursuit and Stanley.

Each works on the forward-driving car of the motion frame (see
:mod:`nhplan.tracking.reference`); the simulation negates the steering in reverse.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from nhplan.errors import InputError
from nhplan.tracking.controllers.base import PID, Observation

__all__ = ["PIDTracker", "PurePursuit", "Stanley"]


def _positive(name: str, value: float) -> None:
    if not (value > 0 and math.isfinite(value)):
        raise InputError(f"must be a positive finite number, got {value}", field=name)


@dataclass
class PIDTracker:
    """PID on the cross-track error plus a proportional term on the heading error.

    The law asks for a curvature: the reference curvature, minus the PID output on the
    cross-track error ``e`` (its integral taken over distance, so gains are per metre and do
    not depend on speed), minus ``k_heading`` times the heading error; the steering angle is
    ``atan(wheelbase * curvature)``.  The PID output is clamped to ``curvature_limit`` with
    anti-windup (:class:`PID`).

    Parameters
    ----------
    kp, ki, kd
        Gains on ``e`` (1/m^2), its integral over distance (1/m^3) and its rate per metre
        driven (1/m).
    k_heading
        Gain on the heading error (1/m).
    curvature_limit
        Largest curvature correction the PID may ask for (1/m).

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan.tracking import Segment
    >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
    >>> PIDTracker().steer(Observation.at(seg, 1.0, 0.3, 0.0)) < 0    # left of the path
    True
    """

    kp: float = 0.6
    ki: float = 0.02
    kd: float = 0.3
    k_heading: float = 1.6
    curvature_limit: float = 0.5
    lead_time: float = 0.25
    name: str = "pid"
    _pid: PID = field(init=False, repr=False)

    def __post_init__(self) -> None:
        _positive("curvature_limit", self.curvature_limit)
        self._pid = PID(self.kp, self.ki, self.kd, limit=self.curvature_limit, tau=0.1)

    def reset(self) -> None:
        """Clear the integral (at every segment start).

        Examples
        --------
        >>> PIDTracker().reset()
        """
        self._pid.reset()

    def steer(self, obs: Observation) -> float:
        """The steering angle for ``obs``.

        Examples
        --------
        >>> import numpy as np
        >>> from nhplan.tracking import Segment
        >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> PIDTracker().steer(Observation.at(seg, 1.0, 0.0, 0.0))
        0.0
        """
        ds = max(abs(obs.speed), 0.05) * obs.dt   # distance per step: gains per metre
        e = obs.cross_track
        rate = math.sin(obs.heading_error)        # de/ds, exact on a straight line
        u = self._pid.update(e, ds, derivative=rate)
        ff = obs.preview(self.lead_time) if self.lead_time > 0 else obs.feedforward
        kappa = math.tan(ff) / obs.wheelbase - u - self.k_heading * obs.heading_error
        return math.atan(obs.wheelbase * kappa)


@dataclass
class PurePursuit:
    """Pure pursuit: steer onto the circle through a point one look-ahead distance ahead.

    The look-ahead grows with speed, ``min_lookahead + gain * speed``, up to
    ``max_lookahead``; beyond a segment's end the target slides along its straight extension,
    so the car arrives aligned.  The look-ahead also sets how steeply the car comes back to
    the path (about ``atan(e / lookahead)``): with 0.8 m the 0.3 m start offset of the
    acceptance matrix swung the nose of the car into a parked car on the parallel-parking
    map, with 1.0 m it does not.

    Classic pure pursuit (``feedforward=False``) cuts corners: where the path's curvature
    steps by ``dk`` it starts turning half a look-ahead early and lags by a heading error of
    about ``dk * lookahead / 2`` (5 degrees from full lock to straight with a 1 m look-ahead),
    which a short last stretch before a stop cannot remove.  With ``feedforward`` (the
    default) the car steers the path's curvature (previewed ``lead_time`` ahead, for the
    rate-limited steering) plus the difference between its own pursuit circle and the one the
    reference pose on the path would drive to the same target: on the path the two circles
    agree and the car steers exactly the path; off it the pure-pursuit geometry corrects.

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan.tracking import Segment
    >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
    >>> PurePursuit().lookahead(2.0)
    1.8
    >>> PurePursuit().steer(Observation.at(seg, 1.0, 0.3, 0.0)) < 0
    True
    """

    min_lookahead: float = 1.0
    gain: float = 0.4
    max_lookahead: float = 6.0
    feedforward: bool = True
    lead_time: float = 0.25
    name: str = "pure-pursuit"

    def __post_init__(self) -> None:
        for n in ("min_lookahead", "max_lookahead"):
            _positive(n, getattr(self, n))

    def reset(self) -> None:
        """Nothing to forget.

        Examples
        --------
        >>> PurePursuit().reset()
        """

    def lookahead(self, speed: float) -> float:
        """The look-ahead distance (m) at ``speed`` (m/s).

        Examples
        --------
        >>> PurePursuit(min_lookahead=1.0, gain=1.0).lookahead(0.5)
        1.5
        """
        return min(self.min_lookahead + self.gain * abs(speed), self.max_lookahead)

    def steer(self, obs: Observation) -> float:
        """The steering angle for ``obs``.

        Examples
        --------
        >>> import numpy as np
        >>> from nhplan.tracking import Segment
        >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> PurePursuit().steer(Observation.at(seg, 1.0, 0.0, 0.0))
        0.0
        """
        ld = self.lookahead(obs.speed)
        s = obs.projection.s
        tx, ty, _, _ = obs.segment.sample(s + ld)
        kappa = _pursuit(tx - obs.x, ty - obs.y, obs.heading)
        if self.feedforward:
            rx, ry, rh, _ = obs.segment.sample(s)
            ff = obs.preview(self.lead_time) if self.lead_time > 0 else obs.feedforward
            kappa += math.tan(ff) / obs.wheelbase - _pursuit(tx - rx, ty - ry, rh)
        return math.atan(obs.wheelbase * kappa)


def _pursuit(dx: float, dy: float, heading: float) -> float:
    """Curvature of the circle tangent to ``heading`` at the origin through ``(dx, dy)``."""
    alpha = math.atan2(dy, dx) - heading
    return 2.0 * math.sin(alpha) / max(math.hypot(dx, dy), 1e-6)


@dataclass
class Stanley:
    """Stanley: the front wheels' heading error plus ``atan(k e / (soft + v))``.

    The front axle is projected onto the path the front axle traces when the rear axle follows
    the plan (:meth:`~nhplan.tracking.Segment.front`, with its straight extension beyond the
    end), so that on the path the law steers exactly the planned angle: ``e`` is the front
    axle's cross-track error and the heading error is that of the front wheels' direction of
    travel, ``heading + steer``, against that path's tangent.

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan.tracking import Segment
    >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
    >>> Stanley().steer(Observation.at(seg, 1.0, 0.3, 0.0)) < 0
    True
    """

    k: float = 1.2
    soft: float = 0.6
    k_heading: float = 1.0
    name: str = "stanley"

    def __post_init__(self) -> None:
        _positive("k", self.k)
        _positive("soft", self.soft)

    def reset(self) -> None:
        """Nothing to forget.

        Examples
        --------
        >>> Stanley().reset()
        """

    def steer(self, obs: Observation) -> float:
        """The steering angle for ``obs``.

        Examples
        --------
        >>> import numpy as np
        >>> from nhplan.tracking import Segment
        >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> abs(Stanley().steer(Observation.at(seg, 1.0, 0.0, 0.0)))
        0.0
        """
        L = obs.wheelbase
        fx = obs.x + L * math.cos(obs.heading)
        fy = obs.y + L * math.sin(obs.heading)
        front = obs.segment.front(L).project(fx, fy, obs.projection.index)
        err = obs.heading - front.heading
        err = (err + math.pi) % (2.0 * math.pi) - math.pi
        lateral = math.atan2(self.k * front.cross_track, self.soft + abs(obs.speed))
        return -self.k_heading * err - lateral
