"""Reeds-Shepp pairs on a feasibility boundary: a word whose middle segment has length ~0.

Such goals (two tangent turning circles, L+R+ = L+S+R+ with S = 0) are exactly where the pruned
length search and the per-word formulas can round to different sides.  The returned path must
still exist, reach q1 and have the shortest length.  (Regression: a planner once received an
empty path between poses 5.8 m apart.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nhplan.metrics import reeds_shepp_distance, reeds_shepp_path


def _left_then_right(q0: np.ndarray, t: float, v: float, r: float) -> np.ndarray:
    """Exact end pose after a left arc of angle t then a right arc of angle v (forward)."""
    x, y, th = q0
    cx, cy = x - r * math.sin(th), y + r * math.cos(th)
    th1 = th + t
    x1, y1 = cx + r * math.sin(th1), cy - r * math.cos(th1)
    dx, dy = x1 + r * math.sin(th1), y1 - r * math.cos(th1)
    th2 = th1 - v
    return np.array([dx - r * math.sin(th2), dy + r * math.cos(th2), th2])


def test_reported_case_gives_a_real_path() -> None:
    q0 = (-2.654131010231349, -7.441986582100563, 1.0291003282976612)
    q1 = (-2.5124378109452508, -1.66666666666667, 1.0610891326680099)
    r = 2.8 / math.tan(0.75)
    for yaw in (q0[2], np.nextafter(q0[2], 0.0), 1.0291003282976607):
        path = reeds_shepp_path((q0[0], q0[1], yaw), q1, r)
        assert path is not None and path.word != ""
        assert path.length == pytest.approx(reeds_shepp_distance((q0[0], q0[1], yaw), q1, r))
        assert np.allclose(path.end[:2], q1[:2], atol=1e-9)


@pytest.mark.parametrize("radius", [0.5, 3.0055932159382563, 12.0])
def test_tangent_circle_goals_reach_q1(radius: float) -> None:
    rng = np.random.default_rng(7)
    for _ in range(1500):
        q0 = np.array([rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-math.pi, math.pi)])
        t, v = rng.uniform(0.05, 1.4, size=2)
        q1 = _left_then_right(q0, t, v, radius)
        # nudge by a few ulps so that both sides of the boundary are exercised
        q1 = q1 + rng.integers(-4, 5, size=3) * np.spacing(np.abs(q1) + 1.0)
        path = reeds_shepp_path(q0, q1, radius)
        assert path is not None and path.word != "", (q0, q1)
        end = np.array(path.end)
        assert np.hypot(*(end[:2] - q1[:2])) <= 1e-9 * max(1.0, radius)
        dyaw = (end[2] - q1[2] + math.pi) % (2 * math.pi) - math.pi
        assert abs(dyaw) <= 1e-9
        assert path.length <= (t + v) * radius * (1 + 1e-12) + 1e-9
        assert path.length == pytest.approx(reeds_shepp_distance(q0, q1, radius), abs=1e-9)
