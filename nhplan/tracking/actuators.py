"""What the car's and the articulated simulation share: the actuators (delay line,
steering-rate and acceleration limits), the measurement noise, the speed command, the rule
that turns the wheels at standstill before setting off, and the parts of the record that do not
depend on the vehicle (metrics of contact and RMS, the JSON of config and reference).

Examples
--------
>>> line = DelayLine(0.1)
>>> line.send(0.0, 1.0, 0.2)                  # computed at t = 0, acts at t = 0.1
>>> line.at(0.05), line.at(0.1)
((0.0, 0.0), (1.0, 0.2))
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

from nhplan.tracking.profile import SpeedLimits, SpeedProfile, speed_profile
from nhplan.trajectory import Trajectory
from nhplan.vehicles import VehicleModel
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.tracking.simulate import SimulationConfig

__all__ = [
    "DelayLine",
    "actuate",
    "commanded_speed",
    "config_record",
    "contact_metrics",
    "measure",
    "metric_record",
    "noise_sigma",
    "reference_record",
    "rms",
    "segment_done",
    "timed_profile",
    "waits_to_steer",
]

FloatArray = NDArray[np.float64]
State = TypeVar("State")

#: Speed (m/s) below which the car counts as stopped (segment ends, steering at standstill).
STOPPED = 0.05


class StateChecker(Protocol):
    """Anything that tells which of a batch of states are free (a collision checker)."""

    def is_valid(self, states: FloatArray) -> Any:
        """A boolean per state."""


class DelayLine:
    """Commands in flight: each ``(speed, steer)`` acts ``delay`` seconds after it was sent.

    Examples
    --------
    >>> line = DelayLine(0.5)
    >>> line.send(0.0, 2.0, 0.1)
    >>> arc = lambda x, v, d, dt: x + v * dt    # a 1-D car
    >>> line.predict(1.0, 0.25, arc)            # where it is when a command sent now acts
    (1.5, 0.1)
    """

    def __init__(self, delay: float) -> None:
        self.delay = delay
        self.pending: deque[tuple[float, float, float]] = deque()
        self.applied = (0.0, 0.0)

    def send(self, t: float, speed: float, steer: float) -> None:
        """Send ``(speed, steer)`` at time ``t``.

        Examples
        --------
        >>> line = DelayLine(0.0)
        >>> line.send(1.0, 0.5, 0.1)
        >>> list(line.pending)
        [(1.0, 0.5, 0.1)]
        """
        self.pending.append((t + self.delay, speed, steer))

    def at(self, t: float) -> tuple[float, float]:
        """The command acting at time ``t`` (every one due by then has arrived).

        Examples
        --------
        >>> DelayLine(0.1).at(5.0)
        (0.0, 0.0)
        """
        while self.pending and self.pending[0][0] <= t + 1e-9:
            _, v_c, d_c = self.pending.popleft()
            self.applied = (v_c, d_c)
        return self.applied

    def predict(self, state: State, t: float,
                advance: Callable[[State, float, float, float], State]) -> tuple[State, float]:
        """``state`` measured at ``t`` carried over the delay by ``advance(state, speed, steer,
        dt)`` under the commands in flight (a Smith predictor), and the steering angle
        commanded for the end of it.

        Examples
        --------
        >>> DelayLine(0.5).predict(1.0, 0.0, lambda x, v, d, dt: x + v * dt)
        (1.0, 0.0)
        """
        tau, cmd = t, self.applied
        for t_eff, v_c, d_c in self.pending:
            if t_eff > tau:
                state = advance(state, cmd[0], cmd[1], t_eff - tau)
                tau = t_eff
            cmd = (v_c, d_c)
        if t + self.delay > tau:
            state = advance(state, cmd[0], cmd[1], t + self.delay - tau)
        return state, cmd[1]


def actuate(speed: float, steer: float, command: tuple[float, float], max_steer: float,
            max_steer_rate: float, accel: float, h: float) -> tuple[float, float]:
    """Speed and steering after ``h`` seconds moving towards ``command`` at the rate limits.

    Examples
    --------
    >>> actuate(0.0, 0.0, (1.0, 0.5), 0.6, 1.0, 2.0, 0.1)
    (0.2, 0.1)
    """
    steer += min(max(command[1] - steer, -max_steer_rate * h), max_steer_rate * h)
    steer = min(max(steer, -max_steer), max_steer)
    speed += min(max(command[0] - speed, -accel * h), accel * h)
    return speed, steer


def noise_sigma(noise: float, wheelbase: float, n_angles: int) -> FloatArray:
    """Standard deviations of the measurement: ``noise`` on x and y, ``noise / wheelbase`` on
    each of the ``n_angles`` yaws.

    Examples
    --------
    >>> noise_sigma(0.1, 2.0, 2).tolist()
    [0.1, 0.1, 0.05, 0.05]
    """
    return np.concatenate([[noise, noise], np.full(n_angles, noise / wheelbase)])


def measure(state: FloatArray, rng: np.random.Generator, sigma: FloatArray,
            noise: float) -> FloatArray:
    """``state`` with Gaussian noise of ``sigma`` (no draw when ``noise`` is 0).

    Examples
    --------
    >>> measure(np.ones(3), np.random.default_rng(0), np.zeros(3), 0.0).tolist()
    [1.0, 1.0, 1.0]
    """
    out: FloatArray = state + (rng.normal(0.0, 1.0, len(state)) * sigma if noise > 0 else 0.0)
    return out


def segment_done(remaining: float, speed: float, stop_tolerance: float) -> bool:
    """A gear segment is done when the car stopped within ``stop_tolerance`` of its end or
    has passed it by 0.1 m.

    Examples
    --------
    >>> segment_done(0.01, 0.0, 0.02), segment_done(0.5, 0.0, 0.02)
    (True, False)
    """
    return (remaining <= stop_tolerance and abs(speed) < STOPPED) or remaining < -0.1


def commanded_speed(profile_speed: float, remaining: float, max_decel: float,
                    stop_tolerance: float, cap: float | None = None) -> float:
    """The speed commanded (magnitude): the profile's, at least 0.4 m/s (or ``1.5
    remaining`` near the end), no faster than stopping at ``max_decel`` allows, at most
    ``cap``, and 0 within ``stop_tolerance`` of the end.

    Examples
    --------
    >>> commanded_speed(1.0, 5.0, 1.5, 0.02), commanded_speed(1.0, 0.01, 1.5, 0.02)
    (1.0, 0.0)
    """
    v_cmd = max(profile_speed, min(0.4, 1.5 * remaining))
    v_cmd = min(v_cmd, math.sqrt(2.0 * max_decel * max(remaining - 0.5 * stop_tolerance, 0.0)))
    if cap is not None:
        v_cmd = min(v_cmd, cap)
    if remaining <= stop_tolerance:
        v_cmd = 0.0
    return v_cmd


def waits_to_steer(steer: float, want: float, path_steer: float, waited: float,
                   max_steer: float, max_steer_rate: float) -> bool:
    """Whether a car at standstill at a segment's start waits for its wheels: while they are
    more than 0.15 rad from what the controller asks and from what the path needs right away
    (``path_steer``, clipped to the lock), for at most one lock-to-lock sweep.

    Examples
    --------
    >>> waits_to_steer(0.0, 0.5, 0.5, 0.0, 0.6, 1.0), waits_to_steer(0.0, 0.5, 0.5, 2.0, 0.6, 1.0)
    (True, False)
    """
    path_steer = min(max(path_steer, -max_steer), max_steer)
    return (waited < 2.0 * max_steer / max_steer_rate
            and max(abs(steer - want), abs(steer - path_steer)) > 0.15)


def timed_profile(path: Trajectory | SpeedProfile, limits: SpeedLimits,
                  max_steer_rate: float, wheelbase: float) -> SpeedProfile:
    """``path`` time-parameterized under ``limits`` (their steering rate by default
    ``max_steer_rate``), or the profile it already is.

    Examples
    --------
    >>> p = timed_profile(Trajectory.of([[0, 0, 0], [4, 0, 0]]), SpeedLimits(), 1.0, 2.7)
    >>> p.limits.max_steer_rate, timed_profile(p, SpeedLimits(), 2.0, 2.7) is p
    (1.0, True)
    """
    if isinstance(path, SpeedProfile):
        return path
    if limits.max_steer_rate is None:
        limits = dataclasses.replace(limits, max_steer_rate=max_steer_rate)
    return speed_profile(path, limits, wheelbase=wheelbase)


def rms(e: FloatArray, weights: FloatArray) -> float:
    """Distance-weighted RMS of ``e``.

    Examples
    --------
    >>> rms(np.array([1.0, 3.0]), np.array([1.0, 0.0]))
    1.0
    """
    return float(np.sqrt(np.sum(e * e * weights) / max(float(np.sum(weights)), 1e-12)))


def contact_metrics(dense: FloatArray, vehicle: VehicleModel | None, world: World | None,
                    checker: StateChecker | None) -> dict[str, Any]:
    """``contact`` and ``contact_states`` of the integrated states ``dense``: checked with
    ``checker`` (anything with ``is_valid(states)``) or a margin-0 collision checker of
    ``world``; both ``None`` without either.

    Examples
    --------
    >>> contact_metrics(np.zeros((2, 3)), None, None, None)
    {'contact': None, 'contact_states': None}
    """
    if checker is None and world is not None:
        from nhplan.collision import CollisionChecker

        checker = CollisionChecker(world, vehicle, margin=0.0)
    if checker is None:
        return {"contact": None, "contact_states": None}
    bad = int(np.count_nonzero(~np.asarray(checker.is_valid(dense))))
    return {"contact": bad > 0, "contact_states": bad}


def config_record(c: SimulationConfig, model: str, integrator: str) -> dict[str, Any]:
    """The JSON of a simulation's settings (``integrator``: the one used).

    Examples
    --------
    >>> from nhplan.tracking import SimulationConfig
    >>> config_record(SimulationConfig(), "kinematic", "exact")["limits"]["max_speed"]
    2.0
    """
    return {
        "model": model, "integrator": integrator, "dt": c.dt,
        "substeps": c.substeps, "delay": c.delay, "noise": c.noise,
        "offset": list(c.offset), "seed": c.seed,
        "max_steer_rate": c.max_steer_rate,
        "limits": {k: getattr(c.limits, k) for k in
                   ("max_speed", "max_accel", "max_decel", "max_lateral_accel")},
    }


def metric_record(metrics: dict[str, Any]) -> dict[str, Any]:
    """The metrics as JSON values (numbers as floats; ``None``, flags, counts and names kept).

    Examples
    --------
    >>> metric_record({"rms": np.float64(0.5), "status": "completed", "contact": None})
    {'rms': 0.5, 'status': 'completed', 'contact': None}
    """
    return {k: (None if v is None else (v if isinstance(v, bool | int | str) else float(v)))
            for k, v in metrics.items()}


def reference_record(profile: SpeedProfile) -> dict[str, Any]:
    """The JSON of the timed reference: states, directions, times and speeds.

    Examples
    --------
    >>> p = speed_profile(Trajectory.of([[0, 0, 0], [1, 0, 0]]))
    >>> sorted(reference_record(p))
    ['directions', 'speeds', 'states', 'times']
    """
    ref = profile.trajectory
    return {
        "states": np.asarray(ref.states, dtype=float).tolist(),
        "directions": [int(d) for d in ref.directions],
        "times": np.asarray(profile.times).tolist(),
        "speeds": np.asarray(profile.speeds).tolist(),
    }
