"""The independent verifier can fail: hand-made bad paths are caught, and where."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

import nhplan
from nhplan import Bounds, Pose, World
from nhplan.errors import InputError

CAR = nhplan.PRESETS["car"]  # footprint x in [-0.85, 3.65], y in [-0.9, 0.9], r_min 3.95 m


def straight(x0: float, x1: float, y: float = 5.0, step: float = 0.05) -> np.ndarray:
    n = math.ceil((x1 - x0) / step)
    xs = np.linspace(x0, x1, n + 1)
    return np.c_[xs, np.full_like(xs, y), np.zeros_like(xs)]


def arc(center: tuple[float, float], radius: float, a0: float, a1: float, step: float = 0.05):
    """Forward left turn (counter-clockwise) on a circle: heading = angle + pi/2."""
    n = math.ceil(radius * abs(a1 - a0) / step)
    a = np.linspace(a0, a1, n + 1)
    x = center[0] + radius * np.cos(a)
    y = center[1] + radius * np.sin(a)
    return np.c_[x, y, nhplan.wrap_angle(a + math.pi / 2)]


def world(*obstacles: shapely.Geometry, bounds=(0.0, 0.0, 30.0, 20.0)) -> World:
    return World(Bounds(*bounds), tuple(obstacles))


def fwd(states: np.ndarray) -> np.ndarray:
    return np.ones(len(states), dtype=np.int8)


def test_clean_straight_and_arc_paths_pass():
    s = straight(2.0, 12.0)
    v = nhplan.verify(s, fwd(s), world(), CAR, s[0], s[-1])
    assert v.feasible, v.summary()
    assert all(c == 0 for c in v.violations.values())
    assert v.max_spacing <= 0.05 + 1e-12
    a = arc((10.0, 10.0), CAR.min_turning_radius * 1.001, -1.0, 1.0)
    v = nhplan.verify(a, fwd(a), world(), CAR, a[0], a[-1])
    assert v.feasible, v.summary()
    assert v.max_curvature == pytest.approx(1 / (CAR.min_turning_radius * 1.001), rel=1e-6)
    # reverse along the same line is fine too, when the gear says so
    r = s[::-1].copy()
    v = nhplan.verify(r, -fwd(r), world(), CAR)
    assert v.feasible, v.summary()


def test_clipped_corner_is_a_collision_at_the_right_states():
    s = straight(2.0, 12.0)
    # the car's left side is at y = 5.9; the obstacle's corner reaches 1 cm into it near x = 8
    corner = shapely.box(7.0, 5.89, 7.5, 7.0)
    v = nhplan.verify(s, fwd(s), world(corner), CAR, s[0], s[-1])
    assert not v.feasible
    assert v.violations["collision"] > 0
    hit = s[v.violation_indices["collision"]]
    # the body spans x - 0.85 .. x + 3.65: only reference points with x in (3.35, 8.35) touch
    assert hit[:, 0].min() >= 3.35 - 0.05 and hit[:, 0].max() <= 8.35 + 0.05
    assert v.violations["out_of_bounds"] == 0


def test_contact_between_check_points_is_found():
    """A tiny obstacle swept only by the outer front corner between two path states."""
    r = CAR.min_turning_radius * 1.01
    a = arc((15.0, 10.0), r, -0.5, 0.5, step=0.05)
    k = len(a) // 2
    # outer front corner (right front, for a left turn) half-way between states k and k+1
    mid_angle = (math.atan2(a[k, 1] - 10, a[k, 0] - 15) + math.atan2(a[k + 1, 1] - 10,
                 a[k + 1, 0] - 15)) / 2
    mid = np.array([15 + r * math.cos(mid_angle), 10 + r * math.sin(mid_angle),
                    mid_angle + math.pi / 2])
    fr = CAR.footprint
    c, s_ = math.cos(mid[2]), math.sin(mid[2])
    cx = mid[0] + c * fr.xmax - s_ * fr.ymin
    cy = mid[1] + s_ * fr.xmax + c * fr.ymin
    # push a 4 mm square 1 mm inside the corner's path, outward along the corner's radius
    ox, oy = cx - 15, cy - 10
    d = math.hypot(ox, oy)
    px, py = 15 + ox / d * (d - 0.001 + 0.002), 10 + oy / d * (d - 0.001 + 0.002)
    tiny = shapely.box(px - 0.002, py - 0.002, px + 0.002, py + 0.002)

    def body(q):
        ca, sa = math.cos(q[2]), math.sin(q[2])
        pts = [(q[0] + ca * x - sa * y, q[1] + sa * x + ca * y)
               for x, y in fr.corners()]
        return shapely.Polygon(pts)

    assert not body(a[k]).intersects(tiny) and not body(a[k + 1]).intersects(tiny)
    assert body(mid).intersects(tiny)
    v = nhplan.verify(a, fwd(a), world(tiny), CAR)
    assert v.violations["collision"] >= 1
    assert k in set(v.violation_indices["collision"].tolist())


def test_sideways_step_is_caught():
    s = straight(2.0, 12.0)
    s[100:, 1] += 0.03  # one lateral jump of 3 cm between states 99 and 100
    v = nhplan.verify(s, fwd(s), world(), CAR)
    assert not v.feasible
    assert v.violations["sideways"] == 1
    assert v.violation_indices["sideways"].tolist() == [99]


def test_curvature_spike_is_caught():
    s = straight(2.0, 12.0)
    s[120:, 2] += 0.05  # 0.05 rad in 5 cm: curvature 1/m, far above 1/3.95
    v = nhplan.verify(s, fwd(s), world(), CAR)
    assert v.violations["curvature"] == 1
    assert v.violation_indices["curvature"].tolist() == [119]
    assert v.max_curvature == pytest.approx(1.0, rel=0.01)
    # a curvature 2 % above the limit on an arc is caught everywhere, 0.5 % above passes
    tight = arc((10.0, 10.0), CAR.min_turning_radius / 1.02, 0.0, 1.0)
    assert nhplan.verify(tight, fwd(tight), world(), CAR).violations["curvature"] == len(tight) - 1
    ok = arc((10.0, 10.0), CAR.min_turning_radius / 1.005, 0.0, 1.0)
    assert nhplan.verify(ok, fwd(ok), world(), CAR).violations["curvature"] == 0


def test_gap_is_caught():
    s = straight(2.0, 12.0)
    s = np.delete(s, [50, 51], axis=0)  # 15 cm between two consecutive states
    v = nhplan.verify(s, fwd(s), world(), CAR)
    assert v.violations["gap"] == 1
    assert v.violation_indices["gap"].tolist() == [49]
    assert v.max_spacing == pytest.approx(0.15, rel=1e-6)


def test_wrong_endpoints_are_caught():
    s = straight(2.0, 12.0)
    v = nhplan.verify(s, fwd(s), world(), CAR, Pose(2.0, 5.0, 0.0), Pose(12.1, 5.0, 0.0))
    assert v.violations["goal"] == 1 and v.violations["start"] == 0
    assert v.violation_indices["goal"].tolist() == [len(s) - 1]
    v = nhplan.verify(s, fwd(s), world(), CAR, Pose(2.0, 5.0, 0.1), Pose(12.0, 5.0, 0.0))
    assert v.violations["start"] == 1 and v.violations["goal"] == 0


def test_leaving_the_bounds_and_wrong_gear_are_caught():
    s = straight(2.0, 12.0, y=19.5)  # body reaches y = 20.4 > 20
    v = nhplan.verify(s, fwd(s), world(), CAR)
    assert v.violations["out_of_bounds"] == len(s) - 1 or v.violations["out_of_bounds"] == len(s)
    s = straight(2.0, 12.0)
    v = nhplan.verify(s, -fwd(s), world(), CAR)  # claims reverse while driving forward
    assert v.violations["gear"] == len(s) - 1


def test_se2_style_rotation_in_place_is_infeasible():
    s = np.array([[5.0, 5.0, 0.0], [5.0, 5.0, 0.3], [5.04, 5.0, 0.3]])
    v = nhplan.verify(s, fwd(s), world(), CAR)
    assert v.violations["curvature"] >= 1
    assert 0 in v.violation_indices["curvature"].tolist()


def test_bad_input_raises():
    with pytest.raises(InputError):
        nhplan.verify(np.zeros((0, 3)), None, world(), CAR)
    with pytest.raises(InputError):
        nhplan.verify(np.full((3, 3), np.nan), None, world(), CAR)
    with pytest.raises(InputError):
        nhplan.verify(np.zeros((3, 2)), None, world(), CAR)


def test_a_zigzag_trace_is_a_curvature_violation_even_with_a_steady_heading():
    # heading fixed at 0; the motion alternates +-0.0095 rad about it, inside the sideways
    # tolerance (0.01 rad), so only the turning of the trace (0.019 rad per 4.9 cm) gives it away
    n = 200
    dy = np.where(np.arange(n) % 2 == 0, 1.0, -1.0) * 0.049 * math.tan(0.0095)
    xy = np.c_[2.0 + 0.049 * np.arange(n + 1), 10.0 + np.r_[0.0, np.cumsum(dy)]]
    s = np.c_[xy, np.zeros(n + 1)]
    v = nhplan.verify(s, fwd(s), world(), CAR, s[0], s[-1])
    assert v.violations["sideways"] == 0 and v.violations["gap"] == 0
    assert v.violations["curvature"] > 0.9 * n and not v.feasible
    assert v.max_curvature == 0.0  # the headings alone look straight
