"""The speed profile: within every limit, zero at every cusp and at both ends."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nhplan import InputError, Trajectory
from nhplan.tracking import SpeedLimits, motion_curvatures, speed_profile
from nhplan.trajectory import motion_lengths


def _parking_like() -> Trajectory:
    """Forward along a curve, reverse on an arc, forward again: two cusps."""
    th = np.linspace(0.0, 1.2, 80)
    out = np.stack([6 * np.sin(th), 6 - 6 * np.cos(th), th], axis=1)
    a = Trajectory.of(out)
    last = a.states[-1]
    xs = np.linspace(0.0, 3.0, 61)
    back = np.stack([last[0] - xs * math.cos(last[2]), last[1] - xs * math.sin(last[2]),
                     np.full(61, last[2])], axis=1)
    b = Trajectory.of(back)
    c = Trajectory.of(back[::-1][:30])
    return Trajectory.join([a, b, c])


LIMITS = [
    SpeedLimits(),
    SpeedLimits(max_speed=0.7, max_accel=0.3, max_decel=0.4, max_lateral_accel=0.2),
    SpeedLimits(max_speed=5.0, max_accel=3.0, max_decel=3.0, max_lateral_accel=3.0,
                max_steer_rate=0.5),
]


@pytest.mark.parametrize("limits", LIMITS)
def test_profile_never_exceeds_its_limits_and_stops_at_cusps(limits: SpeedLimits) -> None:
    path = _parking_like()
    assert path.cusps == 2
    p = speed_profile(path, limits, wheelbase=2.7)
    v = np.abs(p.speeds)
    tol = 1e-9
    assert np.all(v <= limits.max_speed + tol)
    assert v[0] == 0.0 and v[-1] == 0.0
    assert np.all(v[path.cusp_indices] == 0.0)
    kappa = np.abs(motion_curvatures(path.states))
    lat = np.maximum(v[:-1] ** 2 * kappa, v[1:] ** 2 * kappa)
    assert np.all(lat <= limits.max_lateral_accel + 1e-6)
    ds = motion_lengths(path.states)
    dv2 = np.diff(v**2) / (2.0 * np.maximum(ds, 1e-12))
    assert np.all(dv2 <= limits.max_accel + 1e-6)
    assert np.all(-dv2 <= limits.max_decel + 1e-6)
    # times: increasing, consistent with the speeds (constant acceleration per motion)
    assert np.all(np.diff(p.times) > 0)
    assert p.trajectory.times is not None and np.array_equal(p.trajectory.times, p.times)
    # the sign of the speed is the gear
    moving = v > 0
    assert np.all(np.sign(p.speeds[moving]) == path.directions[moving])


def test_steering_rate_caps_the_speed_at_curvature_steps() -> None:
    xs = np.linspace(0, 10, 201)
    straight = Trajectory.of(np.stack([xs, np.zeros(201), np.zeros(201)], 1))
    th = np.linspace(0, 1.5, 120)
    r = 4.0
    arc = Trajectory.of(np.stack([10 + r * np.sin(th), r - r * np.cos(th), th], 1))
    path = Trajectory.join([straight, arc])
    free = speed_profile(path, SpeedLimits(max_speed=2.0, max_lateral_accel=5.0))
    capped = speed_profile(path, SpeedLimits(max_speed=2.0, max_lateral_accel=5.0,
                                             max_steer_rate=0.5), wheelbase=2.7)
    step = int(np.argmin(np.abs(path.arc_lengths() - 10.0)))
    assert abs(capped.speeds[step]) < abs(free.speeds[step])
    assert capped.duration > free.duration


@pytest.mark.parametrize("field", ["max_speed", "max_accel", "max_decel", "max_lateral_accel",
                                   "max_steer_rate"])
def test_negative_limits_are_refused(field: str) -> None:
    with pytest.raises(InputError, match=field):
        SpeedLimits(**{field: -1.0})
