"""Properties of the metrics (hypothesis): symmetry, ordering, lower bound, rigid invariance."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from nhplan.metrics import dubins_distance, reeds_shepp_distance

coord = st.floats(-50.0, 50.0, allow_nan=False)
yaw = st.floats(-10.0, 10.0, allow_nan=False)  # deliberately outside [-pi, pi) too
pose = st.tuples(coord, coord, yaw)
radius = st.floats(0.05, 10.0)
SETTINGS = settings(max_examples=400, deadline=None)


def _tol(*lengths: float) -> float:
    return 1e-9 * max(1.0, *lengths)


@SETTINGS
@given(pose, pose, radius)
def test_reeds_shepp_is_symmetric(a: tuple, b: tuple, r: float) -> None:
    d1 = reeds_shepp_distance(a, b, r)
    d2 = reeds_shepp_distance(b, a, r)
    assert abs(d1 - d2) <= _tol(d1)


@SETTINGS
@given(pose, pose, radius)
def test_reeds_shepp_at_most_dubins_and_both_at_least_euclid(a: tuple, b: tuple, r: float) -> None:
    rs = reeds_shepp_distance(a, b, r)
    du = dubins_distance(a, b, r)
    euclid = math.hypot(b[0] - a[0], b[1] - a[1])
    # Dubins treats start/goal turning circles closer than 1e-14 r as one circle (rounding);
    # RS resolves such offsets with a Hoelder-1/2 cost, hence the sqrt term.
    assert rs <= du + _tol(du) + 20.0 * math.sqrt(r * 1e-14 * r), (rs, du)
    assert rs >= euclid - _tol(euclid)
    assert du >= euclid - _tol(euclid)
    assert rs >= 0.0 and du >= 0.0


def _rounding_tol(r: float, d: float, *poses: tuple) -> float:
    """Tolerance for comparing lengths of poses that differ by coordinate rounding.

    The Reeds-Shepp distance is only Hoelder-1/2 in the positions (a sideways offset delta
    costs about sqrt(r * delta)), so a rounding of the coordinates by delta ~ 1e-16 * |x| can
    change a short length by ~ sqrt(r * delta), far more than delta itself.
    """
    mag = max(1.0, *(abs(v) for p in poses for v in p[:2]))
    delta = 4e-16 * mag
    return 1e-9 * max(1.0, d) + 20.0 * math.sqrt(r * delta)


def _dubins_is_generic(a: tuple, b: tuple, r: float) -> bool:
    """Away from the sets where the Dubins distance is discontinuous (turning circles of start
    and goal coinciding or touching, CCC feasibility boundary), where rounding may jump it."""
    X, Y = (b[0] - a[0]) / r, (b[1] - a[1]) / r
    s0, c0, s1, c1 = math.sin(a[2]), math.cos(a[2]), math.sin(b[2]), math.cos(b[2])
    ll = math.hypot(X - s1 + s0, Y + c1 - c0)
    rr = math.hypot(X + s1 - s0, Y - c1 + c0)
    lr = math.hypot(X + s1 + s0, Y - c1 - c0)
    rl = math.hypot(X - s1 - s0, Y + c1 + c0)
    eps = 1e-6
    return ll > eps and rr > eps and abs(lr - 2) > eps and abs(rl - 2) > eps and (
        abs(ll - 4) > eps and abs(rr - 4) > eps
    )


@SETTINGS
@given(pose, pose, radius, st.floats(-100, 100), st.floats(-100, 100), st.floats(-7, 7))
def test_invariant_under_a_common_rigid_motion(
    a: tuple, b: tuple, r: float, tx: float, ty: float, rot: float
) -> None:
    c, s = math.cos(rot), math.sin(rot)

    def move(p: tuple) -> tuple:
        return (c * p[0] - s * p[1] + tx, s * p[0] + c * p[1] + ty, p[2] + rot)

    ma, mb = move(a), move(b)
    d0 = reeds_shepp_distance(a, b, r)
    d1 = reeds_shepp_distance(ma, mb, r)
    assert abs(d0 - d1) <= _rounding_tol(r, d0, a, b, ma, mb), (d0, d1)
    if _dubins_is_generic(a, b, r):
        d0 = dubins_distance(a, b, r)
        d1 = dubins_distance(ma, mb, r)
        assert abs(d0 - d1) <= _rounding_tol(r, d0, a, b, ma, mb), (d0, d1)


@SETTINGS
@given(pose, pose, radius, st.floats(0.1, 10.0))
def test_scaling_poses_and_radius_scales_the_length(
    a: tuple, b: tuple, r: float, k: float
) -> None:
    ak = (a[0] * k, a[1] * k, a[2])
    bk = (b[0] * k, b[1] * k, b[2])
    for dist in (reeds_shepp_distance, dubins_distance):
        if dist is dubins_distance and not _dubins_is_generic(a, b, r):
            continue
        d = dist(a, b, r)
        dk = dist(ak, bk, r * k)
        assert abs(dk - k * d) <= k * _rounding_tol(r, d, a, b) + _rounding_tol(r * k, dk, ak, bk)


def test_batch_matches_pairs() -> None:
    rng = np.random.default_rng(5)
    a = rng.uniform(-5, 5, (200, 3))
    b = rng.uniform(-5, 5, (200, 3))
    rs = reeds_shepp_distance(a, b, 1.0)
    du = dubins_distance(a, b, 1.0)
    assert np.all(rs <= du + 1e-12)
