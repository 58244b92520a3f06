"""Steering paths: they start at q0 and really end at q1, with the curvature they claim.

Also: every one of the 44 Reeds-Shepp candidate formulas (48 gear words) and all 6 Dubins words
reach the goal, degenerate inputs are exact, and invalid input raises InputError.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nhplan import InputError
from nhplan.metrics import (
    DUBINS_WORDS,
    DubinsMetric,
    ReedsSheppMetric,
    SteeringPath,
    dubins_distance,
    dubins_path,
    reeds_shepp_distance,
    reeds_shepp_path,
)
from nhplan.metrics import _rs_kernel as rsk
from nhplan.metrics.reeds_shepp import _segments

TWO_PI = 2.0 * math.pi


def _heading_err(a: float, b: float) -> float:
    return abs(math.remainder(a - b, TWO_PI))


def _pairs(n: int, seed: int) -> list[tuple[tuple[float, ...], tuple[float, ...], float]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        r = float(rng.choice([0.3, 1.0, 4.0]))
        sc = float(rng.choice([0.5, 2.0, 8.0])) * r
        q0 = (*rng.uniform(-sc, sc, 2), rng.uniform(-4.0, 4.0))
        q1 = (*rng.uniform(-sc, sc, 2), rng.uniform(-4.0, 4.0))
        out.append((tuple(map(float, q0)), tuple(map(float, q1)), r))
    return out


def _check_sampled(path: SteeringPath, q0: tuple[float, ...], q1: tuple[float, ...]) -> None:
    step = 0.05 * path.radius + 0.01
    poses, gears = path.sample(step)
    assert poses.shape == (gears.shape[0], 3)
    assert set(np.unique(gears).tolist()) <= {-1, 1}
    # first pose is q0, last pose (computed, not copied) is q1
    assert np.hypot(poses[0, 0] - q0[0], poses[0, 1] - q0[1]) <= 1e-12
    assert _heading_err(poses[0, 2], q0[2]) <= 1e-12
    assert math.hypot(poses[-1, 0] - q1[0], poses[-1, 1] - q1[1]) <= 1e-9
    assert _heading_err(poses[-1, 2], q1[2]) <= 1e-9
    assert np.all((poses[:, 2] >= -math.pi) & (poses[:, 2] < math.pi))
    # spacing: consecutive poses at most one step apart (chord <= arc)
    gaps = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    assert np.all(gaps <= step + 1e-12)
    # a pose repeated only at a cusp, once per gear
    repeated = np.flatnonzero(gaps == 0.0)
    assert np.all(gears[repeated] != gears[repeated + 1])
    assert len(repeated) == len(path.cusps)
    # segments add up to the length
    assert abs(sum(abs(d) for d in path.segments) - path.length) <= 1e-12 * max(1.0, path.length)
    # curvature: |dyaw/ds| = 1/r on arcs, 0 on lines (checked inside every segment)
    s0 = 0.0
    for kind, d in zip(path.kinds, path.segments, strict=True):
        L = abs(d)
        if L > 1e-6:
            s = np.linspace(s0 + 0.1 * L, s0 + 0.9 * L, 5)
            h = 0.05 * L
            a = path.interpolate(s)
            b = path.interpolate(s + h)
            dyaw = np.array([math.remainder(v, TWO_PI) for v in b[:, 2] - a[:, 2]])
            want = 0.0 if kind == "S" else 1.0 / path.radius
            assert np.allclose(np.abs(dyaw) / h, want, atol=1e-9)
            # sideways motion: the displacement follows the heading (no skidding)
            mid = path.interpolate(s + 0.5 * h)
            chord = np.arctan2(b[:, 1] - a[:, 1], b[:, 0] - a[:, 0])
            dirn = mid[:, 2] + (0.0 if d > 0 else math.pi)
            assert np.all([_heading_err(c, t) < 1e-6 for c, t in zip(chord, dirn, strict=True)])
        s0 += L


@pytest.mark.parametrize("seed", [1, 2])
def test_shortest_paths_sample_from_q0_to_q1(seed: int) -> None:
    for q0, q1, r in _pairs(150, seed):
        for steer, dist in (
            (reeds_shepp_path, reeds_shepp_distance),
            (dubins_path, dubins_distance),
        ):
            path = steer(q0, q1, r)
            assert path is not None
            _check_sampled(path, q0, q1)
            assert abs(path.length - dist(q0, q1, r)) <= 1e-12 * max(1.0, path.length)
            assert path.q0[2] == pytest.approx(math.remainder(q0[2], TWO_PI), abs=1e-12)


def test_every_reeds_shepp_candidate_reaches_the_goal_and_48_words_occur() -> None:
    rng = np.random.default_rng(7)
    words: set[str] = set()
    used = np.zeros(rsk.N_CAND, dtype=bool)
    for _ in range(1500):
        sc = float(rng.choice([0.5, 2.0, 6.0, 20.0]))
        q0 = (0.5, -1.0, 0.7)
        q1 = (float(rng.uniform(-sc, sc)), float(rng.uniform(-sc, sc)), float(rng.uniform(-4, 4)))
        segs, ok = rsk.all_candidates(*q0, *q1, 1.0)
        for k in np.flatnonzero(ok):
            kinds, lengths, word = _segments(int(k), segs[k], 1.0)
            p = SteeringPath.build(q0, q1, 1.0, word, kinds, lengths)
            end = p.end
            assert math.hypot(end[0] - q1[0], end[1] - q1[1]) <= 1e-9, (k, word)
            assert _heading_err(end[2], q1[2]) <= 1e-9, (k, word)
            used[k] = True
            if len(kinds) == int(np.sum(rsk.LETTERS[k] != 2)):
                words.add(word)
            # a fixed-word request finds a path at least as short, with that word
            if len(kinds) == int(np.sum(rsk.LETTERS[k] != 2)) and rng.random() < 0.05:
                fixed = reeds_shepp_path(q0, q1, 1.0, word)
                assert fixed is not None and fixed.word == word
                assert fixed.length <= p.length + 1e-12
    assert used.all()
    assert len(words) == 48


@pytest.mark.parametrize("word", DUBINS_WORDS)
def test_every_dubins_word_reaches_the_goal(word: str) -> None:
    found = 0
    for q0, q1, r in _pairs(200, 11):
        p = dubins_path(q0, q1, r, word)
        if p is None:
            continue
        found += 1
        assert p.word == word and p.kinds == tuple(word)
        assert p.length >= dubins_distance(q0, q1, r) - 1e-12
        _check_sampled(p, q0, q1)
    assert found >= 20


def test_gears_and_cusps_of_a_three_point_turn() -> None:
    p = reeds_shepp_path((0.0, 0.0, 0.0), (0.0, 0.0, math.pi), 1.0)
    assert p is not None and len(p.cusps) >= 1
    poses, gears = p.sample(0.01)
    changes = np.flatnonzero(np.diff(gears) != 0)
    assert len(changes) == len(p.cusps)
    for i, s in zip(changes, p.cusps, strict=True):
        assert np.array_equal(poses[i], poses[i + 1])  # the cusp pose, once per gear
        assert np.allclose(poses[i], p.interpolate(s), atol=1e-12)
    assert p.gears == tuple(-1 if d < 0 else 1 for d in p.segments)


def test_degenerate_cases_are_exact() -> None:
    for steer in (reeds_shepp_path, dubins_path):
        # coincident poses, also with the yaw given as +pi vs -pi or off by whole turns
        for q0, q1 in [
            ((1.0, 2.0, 0.3), (1.0, 2.0, 0.3)),
            ((1.0, 2.0, math.pi), (1.0, 2.0, -math.pi)),
            ((0.0, 0.0, 0.3 + 4 * math.pi), (0.0, 0.0, 0.3 - 2 * math.pi)),
        ]:
            p = steer(q0, q1, 1.0)
            assert p is not None and p.length == 0.0
            poses, gears = p.sample(0.1)
            assert poses.shape == (1, 3) and gears.tolist() == [1]
            assert -math.pi <= p.q0[2] < math.pi and -math.pi <= p.q1[2] < math.pi
    assert reeds_shepp_path((0, 0, 0), (0, 0, 0), 1.0).word == ""  # type: ignore[union-attr]
    assert reeds_shepp_distance((5, 5, 1), (5, 5, 1 + TWO_PI), 2.0) == 0.0
    assert dubins_distance((5, 5, 1), (5, 5, 1 - TWO_PI), 2.0) == 0.0
    # pure rotation in place needs a real manoeuvre
    for steer in (reeds_shepp_path, dubins_path):
        p = steer((0, 0, 0), (0, 0, math.pi / 2), 1.0)
        assert p is not None and p.length > 1.0
        _check_sampled(p, (0, 0, 0), (0, 0, math.pi / 2))
    # straight ahead and straight back
    assert reeds_shepp_path((0, 0, 0), (3, 0, 0), 1.0).word == "S+"  # type: ignore[union-attr]
    assert reeds_shepp_path((0, 0, 0), (-3, 0, 0), 1.0).word == "S-"  # type: ignore[union-attr]
    assert dubins_distance((0, 0, 0), (3, 0, 0), 1.0) == pytest.approx(3.0, abs=1e-12)
    # huge distances: still lands on q1 within 1e-9 m
    for steer in (reeds_shepp_path, dubins_path):
        q1 = (6e5, -8e5, 2.0)
        p = steer((3.0, 4.0, -1.0), q1, 1.5)
        assert p is not None
        end = p.end
        assert math.hypot(end[0] - q1[0], end[1] - q1[1]) <= 1e-9
        assert p.length >= 1e6 - 5.0
    # tiny radius: length approaches turn-in-place + straight line
    d = reeds_shepp_distance((0, 0, 0), (10, 0, math.pi / 2), 1e-6)
    assert 10.0 - 1e-5 <= d <= 10.0 + 1e-5
    p = reeds_shepp_path((0, 0, 0), (10, 0, math.pi / 2), 1e-6)
    assert p is not None
    _check_sampled(p, (0, 0, 0), (10, 0, math.pi / 2))


def test_distances_vectorize_and_broadcast() -> None:
    rng = np.random.default_rng(3)
    a = np.column_stack([rng.uniform(-5, 5, (50, 2)), rng.uniform(-3, 3, 50)])
    b = np.column_stack([rng.uniform(-5, 5, (50, 2)), rng.uniform(-3, 3, 50)])
    for dist in (reeds_shepp_distance, dubins_distance):
        many = dist(a, b, 1.3)
        assert many.shape == (50,)
        assert np.allclose(many, [dist(p, q, 1.3) for p, q in zip(a, b, strict=True)], atol=0)
        one_many = dist(a[0], b, 1.3)
        assert np.allclose(one_many, [dist(a[0], q, 1.3) for q in b], atol=0)
        many_one = dist(a, b[0], 1.3)
        assert np.allclose(many_one, [dist(p, b[0], 1.3) for p in a], atol=0)
        par = dist(np.repeat(a, 500, axis=0), np.repeat(b, 500, axis=0), 1.3, parallel=True)
        assert np.allclose(par, np.repeat(many, 500), rtol=0.0, atol=1e-12)
        assert isinstance(dist(a[0], b[0], 1.3), float)


def test_metric_objects() -> None:
    rs = ReedsSheppMetric(2.0)
    du = DubinsMetric(2.0)
    assert rs.is_symmetric and not du.is_symmetric
    a, b = (0.0, 0.0, 0.0), (3.0, 1.0, 2.0)
    assert rs.distance(a, b) == reeds_shepp_distance(a, b, 2.0)
    assert du.distance(a, b) == dubins_distance(a, b, 2.0)
    assert rs.path(a, b).length == pytest.approx(rs.distance(a, b), abs=1e-12)
    assert du.path(a, b).length == pytest.approx(du.distance(a, b), abs=1e-12)
    with pytest.raises(InputError):
        ReedsSheppMetric(0.0)


@pytest.mark.parametrize("radius", [0.0, -1.0, math.nan, math.inf, "x", None])
def test_invalid_radius_raises(radius: object) -> None:
    for f in (reeds_shepp_path, dubins_path, reeds_shepp_distance, dubins_distance):
        with pytest.raises(InputError) as err:
            f((0, 0, 0), (1, 1, 1), radius)  # type: ignore[operator]
        assert err.value.field == "radius"


@pytest.mark.parametrize(
    "bad",
    [(0.0, math.nan, 0.0), (0.0, 0.0, math.inf), (0.0, 0.0), (0, 0, 0, 0), "abc", None],
)
def test_invalid_poses_raise(bad: object) -> None:
    for f in (reeds_shepp_path, dubins_path, reeds_shepp_distance, dubins_distance):
        with pytest.raises(InputError):
            f(bad, (1, 1, 1), 1.0)  # type: ignore[operator]
        with pytest.raises(InputError):
            f((1, 1, 1), bad, 1.0)  # type: ignore[operator]


def test_invalid_arrays_words_and_steps_raise() -> None:
    with pytest.raises(InputError):
        reeds_shepp_distance(np.zeros((4, 3)), np.zeros((5, 3)), 1.0)
    with pytest.raises(InputError):
        dubins_distance(np.zeros((4, 2)), np.zeros((4, 2)), 1.0)
    with pytest.raises(InputError):
        dubins_distance(np.zeros((2, 2, 3)), np.zeros((2, 2, 3)), 1.0)
    with pytest.raises(InputError):
        dubins_path((0, 0, 0), (1, 1, 1), 1.0, "LSX")
    with pytest.raises(InputError):
        reeds_shepp_path((0, 0, 0), (1, 1, 1), 1.0, "L+Q")
    p = reeds_shepp_path((0, 0, 0), (1, 1, 1), 1.0)
    assert p is not None
    for step in (0.0, -1.0, math.nan, "a"):
        with pytest.raises(InputError):
            p.sample(step)  # type: ignore[arg-type]
    with pytest.raises(InputError):
        p.interpolate([p.length + 1.0])
    with pytest.raises(InputError):
        p.interpolate(-0.5)


def test_infeasible_fixed_words_are_none() -> None:
    # far apart: no CCC word exists
    assert dubins_path((0, 0, 0), (10, 0, 0), 1.0, "LRL") is None
    assert reeds_shepp_path((0, 0, 0), (10, 0, 0), 1.0, "L+R-L+") is None
    # but the shortest word is also reachable by name
    p = reeds_shepp_path((0, 0, 0), (10, 0, 0), 1.0, "S+")
    assert p is not None and p.length == pytest.approx(10.0)
    p = reeds_shepp_path((0, 0, 0), (10, 0, 0), 1.0, "LSL")  # letters only, any gears
    assert p is not None and p.length == pytest.approx(10.0)


def test_batch_degenerate_rows_are_exact() -> None:
    q0 = np.array([[1.0, 2.0, 0.3], [1.0, 2.0, math.pi], [-4.0, 7.0, -math.pi], [0.0, 0.0, 0.0]])
    q1 = np.array([[1.0, 2.0, 0.3], [1.0, 2.0, -math.pi], [-4.0, 7.0, math.pi], [3.0, 0.0, 0.0]])
    for dist in (reeds_shepp_distance, dubins_distance):
        d = dist(q0, q1, 1.7)
        assert d[:3].tolist() == [0.0, 0.0, 0.0]
        assert d[3] == pytest.approx(3.0, abs=1e-12)
        # yaw given off by whole turns: zero up to the rounding of the yaw itself
        shifted = q1.copy()
        shifted[:, 2] += 6.0 * math.pi
        assert np.all(np.abs(dist(q0[:3], shifted[:3], 1.7)) <= 1e-12)
