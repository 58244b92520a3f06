"""The controller contract, what a controller observes, and a scalar PID with anti-windup.

A controller steers a car driving *forward* along a :class:`~nhplan.tracking.Segment` (reverse
driving is folded into forward driving by the motion frame, see
:mod:`nhplan.tracking.reference`): given an :class:`Observation` it returns the steering
angle it wants.  Speed is not its business: the simulation follows the speed profile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.tracking.reference import Projection, Segment

__all__ = ["PID", "Controller", "Observation"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Observation:
    """What a controller sees at one control step, in the motion frame.

    Attributes
    ----------
    x, y, heading
        The (measured, delay-compensated) rear-axle pose; ``heading`` is the direction of
        motion (yaw + pi in reverse).
    speed
        Speed along the direction of motion (m/s, >= 0 when the car moves as it should).
    steer
        The steering angle now, in the motion frame (negated in reverse) (rad).
    segment
        The segment being driven.
    projection
        The rear axle projected onto ``segment``.
    dt
        Control period (s).
    wheelbase, max_steer, max_steer_rate
        The car: metres, radians, radians per second.

    Examples
    --------
    >>> seg = Segment(np.array([[0, 0, 0], [5, 0, 0]]), 1, np.array([0.0, 1.0]))
    >>> obs = Observation.at(seg, 1.0, 0.2, 0.0, speed=1.0)
    >>> round(obs.cross_track, 6), obs.heading_error
    (0.2, 0.0)
    """

    x: float
    y: float
    heading: float
    speed: float
    steer: float
    segment: Segment
    projection: Projection
    dt: float = 0.05
    wheelbase: float = 2.7
    max_steer: float = 0.6
    max_steer_rate: float = 1.0

    @classmethod
    def at(cls, segment: Segment, x: float, y: float, heading: float, *, speed: float = 1.0,
           steer: float = 0.0, hint: int = 0, **car: float) -> Observation:
        """An observation of the pose ``(x, y, heading)`` (motion frame) on ``segment``.

        Examples
        --------
        >>> seg = Segment(np.array([[0, 0, 0], [5, 0, 0]]), 1, np.ones(2))
        >>> Observation.at(seg, 2.0, 0.0, 0.1).projection.s
        2.0
        """
        return cls(x, y, heading, speed, steer, segment, segment.project(x, y, hint), **car)

    @property
    def cross_track(self) -> float:
        """Signed distance from the path (m), positive to the left.

        Examples
        --------
        >>> seg = Segment(np.array([[0, 0, 0], [5, 0, 0]]), 1, np.ones(2))
        >>> Observation.at(seg, 2.0, -0.3, 0.0).cross_track
        -0.3
        """
        return self.projection.cross_track

    @property
    def heading_error(self) -> float:
        """Heading minus the reference heading (rad), wrapped to ``[-pi, pi)``.

        Examples
        --------
        >>> seg = Segment(np.array([[0, 0, 0], [5, 0, 0]]), 1, np.ones(2))
        >>> Observation.at(seg, 2.0, 0.0, 0.25).heading_error
        0.25
        """
        d = self.heading - self.projection.heading
        return (d + math.pi) % (2.0 * math.pi) - math.pi

    def preview(self, lead_time: float) -> float:
        """The feed-forward steer ``atan(L kappa)`` at the arc length the car reaches in
        ``lead_time`` seconds: a rate-limited steering must start turning before a curvature
        step to be centred on it.

        Examples
        --------
        >>> seg = Segment(np.array([[0, 0, 0], [5, 0, 0]]), 1, np.ones(2))
        >>> Observation.at(seg, 2.0, 0.0, 0.0).preview(0.3)
        0.0
        """
        s = self.projection.s + max(self.speed, 0.0) * lead_time
        return math.atan(self.wheelbase * self.segment.curvature_at(s))

    @property
    def feedforward(self) -> float:
        """The steering angle that drives the reference curvature: ``atan(L kappa)``.

        Examples
        --------
        >>> seg = Segment(np.array([[0, 0, 0], [5, 0, 0]]), 1, np.ones(2))
        >>> Observation.at(seg, 2.0, 0.0, 0.0).feedforward
        0.0
        """
        return math.atan(self.wheelbase * self.projection.curvature)


@runtime_checkable
class Controller(Protocol):
    """A path-tracking steering law.

    ``reset()`` is called at the start of every segment (after a cusp); ``steer(obs)`` returns
    the steering angle (rad, motion frame) wanted for the next control period.

    Examples
    --------
    >>> from nhplan.tracking import make_controller
    >>> isinstance(make_controller("stanley"), Controller)
    True
    """

    name: str

    def reset(self) -> None:
        """Forget any state (integrals, filters) at the start of a segment.

        Examples
        --------
        >>> from nhplan.tracking import make_controller
        >>> make_controller("pid").reset()
        """

    def steer(self, obs: Observation) -> float:
        """The steering angle (rad, motion frame) wanted for ``obs``.

        Examples
        --------
        >>> from nhplan.tracking import make_controller
        >>> seg = Segment(np.array([[0, 0, 0], [9, 0, 0]]), 1, np.ones(2))
        >>> make_controller("lqr").steer(Observation.at(seg, 1.0, 0.0, 0.0))
        0.0
        """
        ...


@dataclass
class PID:
    """A discrete PID controller with output limits and anti-windup by clamping.

    ``u = kp e + ki integral(e) + kd de/dt``, clipped to ``[-limit, limit]``.  The integral
    stops growing while the output is saturated in the direction the error pushes
    (conditional integration), so it does not wind up against the limit; the derivative is
    low-pass filtered with time constant ``tau`` (s).

    Examples
    --------
    >>> pid = PID(kp=2.0, ki=0.5, kd=0.1, limit=1.0)
    >>> round(pid.update(0.2, 0.1), 6)
    0.41
    >>> round(pid.update(10.0, 0.1), 6)   # saturated: the integral does not grow
    1.0
    >>> round(pid.integral, 6)
    0.02
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    limit: float = math.inf
    tau: float = 0.0
    integral: float = 0.0
    _last: float | None = field(default=None, repr=False)
    _deriv: float = field(default=0.0, repr=False)

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd", "tau"):
            if not getattr(self, name) >= 0:
                raise InputError(f"must be >= 0, got {getattr(self, name)}", field=name)
        if not self.limit > 0:
            raise InputError(f"must be > 0, got {self.limit}", field="limit")

    def reset(self) -> None:
        """Forget the integral and the last error.

        Examples
        --------
        >>> pid = PID(kp=1.0, ki=1.0)
        >>> _ = pid.update(1.0, 1.0); pid.reset(); pid.integral
        0.0
        """
        self.integral = 0.0
        self._last = None
        self._deriv = 0.0

    def update(self, error: float, dt: float, derivative: float | None = None) -> float:
        """One step: the output for ``error`` after ``dt`` seconds.

        ``derivative`` replaces the filtered finite difference of the error when the caller
        knows the rate (for example from a heading).

        Examples
        --------
        >>> PID(kp=1.0, kd=1.0).update(0.5, 0.1, derivative=2.0)
        2.5
        """
        if derivative is None:
            raw = 0.0 if self._last is None or dt <= 0 else (error - self._last) / dt
            alpha = 1.0 if self.tau <= 0 else dt / (self.tau + dt)
            self._deriv += alpha * (raw - self._deriv)
            derivative = self._deriv
        self._last = error
        candidate = self.integral + error * dt
        u = self.kp * error + self.ki * candidate + self.kd * derivative
        if abs(u) > self.limit and u * error > 0:  # saturated and pushing further: hold
            u = self.kp * error + self.ki * self.integral + self.kd * derivative
        else:
            self.integral = candidate
        return float(min(max(u, -self.limit), self.limit))
