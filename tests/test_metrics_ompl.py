"""nhplan's Dubins / Reeds-Shepp lengths against OMPL's own state spaces (a real OMPL).

OMPL is imported here, in a test; inside ``nhplan/`` only the OMPL backend imports it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nhplan.metrics import dubins_distance, reeds_shepp_distance, reeds_shepp_path

ob = pytest.importorskip("ompl.base")
og = pytest.importorskip("ompl.geometric")
ou = pytest.importorskip("ompl.util")

RADII = (0.2, 1.0, 2.5, 7.0)
PAIRS_PER_RADIUS = 30_000  # 120,000 pairs per metric


def _random_pairs(rng: np.random.Generator, n: int, r: float) -> tuple[np.ndarray, np.ndarray]:
    """Start/goal poses mixing close (a few radii, where CCC/CCCC words win) and far pairs."""
    scale = np.where(rng.random(n) < 0.5, 3.0 * r, 25.0 * r)[:, None]
    q0 = np.column_stack([rng.uniform(-1, 1, (n, 2)) * scale, rng.uniform(-math.pi, math.pi, n)])
    q1 = np.column_stack([rng.uniform(-1, 1, (n, 2)) * scale, rng.uniform(-math.pi, math.pi, n)])
    # some exact structure too: equal headings, opposite headings, headings of exactly +-pi
    q1[: n // 20, 2] = q0[: n // 20, 2]
    q1[n // 20 : n // 10, 2] = -math.pi
    return q0, q1


def _ompl_distances(space: object, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    a = space.allocState()  # type: ignore[attr-defined]
    b = space.allocState()  # type: ignore[attr-defined]
    out = np.empty(q0.shape[0])
    for i in range(q0.shape[0]):
        a.setX(q0[i, 0])
        a.setY(q0[i, 1])
        a.setYaw(q0[i, 2])
        b.setX(q1[i, 0])
        b.setY(q1[i, 1])
        b.setYaw(q1[i, 2])
        out[i] = space.distance(a, b)  # type: ignore[attr-defined]
    return out


@pytest.mark.parametrize(
    ("name", "ours", "space_type"),
    [
        ("dubins", dubins_distance, "DubinsStateSpace"),
        ("reeds_shepp", reeds_shepp_distance, "ReedsSheppStateSpace"),
    ],
)
def test_agrees_with_ompl_on_random_pairs(name: str, ours: object, space_type: str) -> None:
    rng = np.random.default_rng(20261213)
    worst = 0.0
    total = 0
    for r in RADII:
        q0, q1 = _random_pairs(rng, PAIRS_PER_RADIUS, r)
        space = getattr(ob, space_type)(r)
        ref = _ompl_distances(space, q0, q1)
        # our side gets the yaw shifted by whole turns: the metric must not care
        turns = rng.integers(-3, 4, size=(q0.shape[0], 1)) * 2.0 * math.pi
        q0s = q0.copy()
        q0s[:, 2:] += turns
        got = ours(q0s, q1, r)  # type: ignore[operator]
        err = np.abs(got - ref) / np.maximum(r, ref)
        i = int(np.argmax(err))
        assert err[i] <= 1e-9, (name, r, q0[i], q1[i], got[i], ref[i])
        worst = max(worst, float(err[i]))
        total += q0.shape[0]
    assert total >= 100_000
    print(f"{name}: {total} pairs, max |ours - ompl| / max(r, length) = {worst:.3g}")


def test_ompl_planned_rs_path_motions_have_our_length() -> None:
    """Plan with OMPL's built-in RS space; every motion between consecutive states has our RS
    length, and their sum is OMPL's own path length."""
    ou.setLogLevel(ou.LOG_WARN)
    r = 1.5
    space = ob.ReedsSheppStateSpace(r)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-10.0)
    bounds.setHigh(10.0)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: space.satisfiesBounds(s))
    start = space.allocState()
    goal = space.allocState()
    start.setX(-6.0)
    start.setY(-5.0)
    start.setYaw(0.3)
    goal.setX(5.0)
    goal.setY(4.0)
    goal.setYaw(-2.8)
    ss.setStartAndGoalStates(start, goal)
    ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
    status = ss.solve(2.0)
    assert status == ob.PlannerStatus.EXACT_SOLUTION
    path = ss.getSolutionPath()
    states = [path.getState(i) for i in range(path.getStateCount())]
    poses = np.array([[s.getX(), s.getY(), s.getYaw()] for s in states])
    assert poses.shape[0] >= 2
    total = 0.0
    for i in range(poses.shape[0] - 1):
        ref = space.distance(states[i], states[i + 1])
        ours = reeds_shepp_distance(poses[i], poses[i + 1], r)
        steer = reeds_shepp_path(poses[i], poses[i + 1], r)
        assert steer is not None
        assert abs(ours - ref) <= 1e-9 * max(1.0, ref)
        assert abs(steer.length - ref) <= 1e-9 * max(1.0, ref)
        end = steer.end
        assert math.hypot(end[0] - poses[i + 1, 0], end[1] - poses[i + 1, 1]) <= 1e-9
        total += ours
    assert abs(total - path.length()) <= 1e-9 * max(1.0, total)
    del states, path, ss
