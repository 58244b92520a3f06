"""Time-parameterize a path: speeds and times under speed and acceleration limits.

The profile stops at every cusp (and at both ends): the car cannot change gear while moving.
Between stops it is the classic forward-backward pass over the states: a forward pass caps the
speed by what the car can reach from the last stop under ``max_accel``, a backward pass by
what it can still stop from under ``max_decel``, and every state's speed is capped by
``max_speed`` and by the lateral-acceleration limit ``sqrt(max_lateral_accel / |curvature|)``.
Between two states the speed changes at constant acceleration (``v^2`` is linear in arc
length), so the limits that hold at the states hold in between.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError
from nhplan.geometry import finite_float, wrap_angle
from nhplan.trajectory import Trajectory, motion_lengths

__all__ = ["SpeedLimits", "SpeedProfile", "motion_curvatures", "speed_profile"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SpeedLimits:
    """Limits of a speed profile (all > 0, SI units).

    Parameters
    ----------
    max_speed
        Top speed (m/s), forward and in reverse.
    max_accel, max_decel
        Largest speed-up and slow-down (m/s^2).
    max_lateral_accel
        Largest ``v^2 * |curvature|`` (m/s^2).
    max_steer_rate
        Steering-rate limit (rad/s) or ``None``.  With a wheelbase given to
        :func:`speed_profile`, the speed is capped where the path's steering angle
        ``atan(L kappa)`` changes: wherever it changes by ``d_steer`` within
        ``steer_window`` metres, ``v <= max_steer_rate * steer_window / d_steer``, so a car
        whose steering moves at that rate lags the path by at most ``steer_window``.
    steer_window
        See ``max_steer_rate`` (m).

    Examples
    --------
    >>> SpeedLimits(max_speed=3.0).max_speed
    3.0
    >>> SpeedLimits(max_accel=-1)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'max_accel': must be > 0, got -1.0
    """

    max_speed: float = 2.0
    max_accel: float = 1.0
    max_decel: float = 1.5
    max_lateral_accel: float = 1.0
    max_steer_rate: float | None = None
    steer_window: float = 0.4

    def __post_init__(self) -> None:
        names = ["max_speed", "max_accel", "max_decel", "max_lateral_accel", "steer_window"]
        if self.max_steer_rate is not None:
            names.append("max_steer_rate")
        for name in names:
            value = finite_float(getattr(self, name), name)
            if value <= 0:
                raise InputError(f"must be > 0, got {value}", field=name)
            object.__setattr__(self, name, value)


@dataclass(frozen=True, eq=False)
class SpeedProfile:
    """Speeds and times of every state of a path.

    Attributes
    ----------
    speeds
        ``(N,)`` signed speed (m/s): positive forward, negative in reverse, 0 at every cusp
        and at both ends.
    times
        ``(N,)`` time (s) at every state, from 0.
    trajectory
        The path with ``times`` filled in.
    limits
        The limits it obeys.

    Examples
    --------
    >>> p = speed_profile(Trajectory.of([[x, 0, 0] for x in np.linspace(0, 4, 81)]))
    >>> float(p.speeds[0]), float(p.speeds[-1]), round(p.duration, 3)
    (0.0, 0.0, 3.667)
    """

    speeds: FloatArray
    times: FloatArray
    trajectory: Trajectory
    limits: SpeedLimits

    @property
    def duration(self) -> float:
        """Time (s) from the first state to the last.

        Examples
        --------
        >>> speed_profile(Trajectory.of([[0, 0, 0], [1, 0, 0]])).duration > 0
        True
        """
        return float(self.times[-1]) if len(self.times) else 0.0


def motion_curvatures(states: FloatArray) -> FloatArray:
    """Signed curvature (1/m) of each motion between consecutive states: turn over arc length.

    Examples
    --------
    >>> q = [[0, 0, 0], [1, 1, math.pi / 2]]    # a quarter circle of radius 1
    >>> round(float(motion_curvatures(np.array(q))[0]), 9)
    1.0
    """
    s = np.asarray(states, dtype=float)
    ds = motion_lengths(s)
    turn = wrap_angle(np.diff(s[:, 2]))
    out = np.zeros(len(ds))
    ok = ds > 1e-12
    out[ok] = turn[ok] / ds[ok]
    return out


def _steer_caps(states: FloatArray, kappa: FloatArray, lim: SpeedLimits,
                wheelbase: float) -> FloatArray:
    """Per-state speed caps from the steering-rate limit (see :class:`SpeedLimits`)."""
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    k = np.concatenate([[kappa[0]], 0.5 * (kappa[:-1] + kappa[1:]), [kappa[-1]]])
    steer = np.arctan(wheelbase * k)
    ds = motion_lengths(states)
    spacing = float(np.median(ds[ds > 1e-9])) if np.any(ds > 1e-9) else 1.0
    size = 2 * max(1, round(lim.steer_window / spacing)) + 1
    change = np.maximum(maximum_filter1d(steer, size) - steer, steer - minimum_filter1d(
        steer, size))
    rate = float(lim.max_steer_rate or 0.0)
    with np.errstate(divide="ignore"):
        return np.where(change > 1e-6, rate * lim.steer_window / change, np.inf)


def speed_profile(trajectory: Trajectory, limits: SpeedLimits | None = None, *,
                  wheelbase: float | None = None) -> SpeedProfile:
    """The fastest speed profile of ``trajectory`` within ``limits``, stopping at every cusp.

    Parameters
    ----------
    trajectory
        A path (its ``times`` are ignored and replaced).
    limits
        Speed, acceleration and lateral-acceleration limits (default :class:`SpeedLimits`).
    wheelbase
        The car's wheelbase (m): with ``limits.max_steer_rate`` it caps the speed where the
        steering must move (see :class:`SpeedLimits`).

    Examples
    --------
    >>> t = Trajectory.of([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 0, 0]])   # a cusp at x = 2
    >>> p = speed_profile(t, SpeedLimits(max_speed=1.0))
    >>> p.speeds.round(3).tolist()
    [0.0, 1.0, 0.0, 0.0]
    >>> p.trajectory.times is not None
    True
    """
    lim = limits if limits is not None else SpeedLimits()
    states = np.asarray(trajectory.states, dtype=float)
    n = len(states)
    if n == 0:
        return SpeedProfile(np.zeros(0), np.zeros(0), trajectory, lim)
    ds = motion_lengths(states) if n > 1 else np.zeros(0)
    kappa = np.abs(motion_curvatures(states)) if n > 1 else np.zeros(0)
    cap = np.full(n, lim.max_speed)
    if n > 1:
        with np.errstate(divide="ignore"):
            lat = np.sqrt(lim.max_lateral_accel / np.maximum(kappa, 1e-12))
        cap[:-1] = np.minimum(cap[:-1], lat)
        cap[1:] = np.minimum(cap[1:], lat)
        if wheelbase is not None and lim.max_steer_rate is not None:
            signed = motion_curvatures(states)
            gears = trajectory.gears.astype(float)
            cap = np.minimum(cap, _steer_caps(states, signed * gears, lim, float(wheelbase)))
    stops = np.zeros(n, dtype=bool)
    stops[[0, -1]] = True
    stops[trajectory.cusp_indices] = True
    cap[stops] = 0.0
    v = cap.copy()
    for i in range(1, n):  # forward: reachable from the last stop
        v[i] = min(v[i], math.sqrt(v[i - 1] ** 2 + 2.0 * lim.max_accel * ds[i - 1]))
    for i in range(n - 2, -1, -1):  # backward: can still stop
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2.0 * lim.max_decel * ds[i]))
    dt = np.zeros(max(n - 1, 0))
    for i in range(n - 1):
        a, b = v[i], v[i + 1]
        if a + b > 1e-9:
            dt[i] = 2.0 * ds[i] / (a + b)
        elif ds[i] > 0:  # a lone motion between two stops: speed up, then slow down
            peak = math.sqrt(2.0 * ds[i] * lim.max_accel * lim.max_decel
                             / (lim.max_accel + lim.max_decel))
            dt[i] = peak / lim.max_accel + peak / lim.max_decel
    times = np.concatenate([[0.0], np.cumsum(dt)])
    speeds = v * trajectory.directions.astype(float) + 0.0  # no negative zeros
    timed = Trajectory(states, trajectory.gears, trajectory.length, times, trajectory.controls)
    return SpeedProfile(speeds, times, timed, lim)
