"""Naive SO(2), SE(2) and SO(3) metrics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nhplan import InputError
from nhplan.metrics import se2_distance, so2_distance, so3_distance


def test_so2_distance() -> None:
    assert so2_distance(0.0, 0.0) == 0.0
    assert so2_distance(3.0, -3.0) == pytest.approx(2 * math.pi - 6.0)
    assert so2_distance(math.pi, -math.pi) == pytest.approx(0.0, abs=1e-15)
    assert so2_distance(0.0, math.pi) == pytest.approx(math.pi)
    assert so2_distance(0.1, 0.1 + 8 * math.pi) == pytest.approx(0.0, abs=1e-12)
    rng = np.random.default_rng(0)
    a, b = rng.uniform(-20, 20, 1000), rng.uniform(-20, 20, 1000)
    d = so2_distance(a, b)
    assert d.shape == (1000,) and np.all((d >= 0) & (d <= math.pi + 1e-12))
    ref = np.abs(np.angle(np.exp(1j * (a - b))))
    assert np.allclose(d, ref, atol=1e-9)
    with pytest.raises(InputError):
        so2_distance(math.nan, 0.0)


def test_se2_distance() -> None:
    assert se2_distance((0, 0, 0), (3, 4, 0)) == 5.0
    # half a turn: (cos, sin) moves from (1, 0) to (-1, 0)
    assert se2_distance((0, 0, 0), (0, 0, math.pi)) == pytest.approx(2.0)
    assert se2_distance((0, 0, math.pi), (0, 0, -math.pi)) == pytest.approx(0.0, abs=1e-15)
    w = (1.0, 4.0, 0.25, 0.25)
    assert se2_distance((0, 0, 0), (1, 1, math.pi), weights=w) == pytest.approx(
        math.sqrt(1 + 4 + 0.25 * 4)
    )
    many = se2_distance(np.zeros((5, 3)), np.ones((5, 3)))
    assert many.shape == (5,)
    with pytest.raises(InputError):
        se2_distance((0, 0), (1, 1))
    with pytest.raises(InputError):
        se2_distance((0, 0, 0), (1, 1, 1), weights=(1, -1, 1, 1))
    with pytest.raises(InputError):
        se2_distance((0, 0, 0), (1, 1, 1), weights=(1, 1))


def test_so3_distance() -> None:
    q = np.array([1.0, 0.0, 0.0, 0.0])
    assert so3_distance(q, q) == 0.0
    assert so3_distance(q, -q) == 0.0  # same rotation
    r = np.array([math.cos(0.5), math.sin(0.5), 0.0, 0.0])
    assert so3_distance(q, r) == pytest.approx(np.linalg.norm(q - r))
    assert so3_distance(q, -r) == pytest.approx(np.linalg.norm(q - r))
    rng = np.random.default_rng(1)
    a = rng.normal(size=(100, 4))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = rng.normal(size=(100, 4))
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    d = so3_distance(a, b)
    assert d.shape == (100,) and np.all(d <= math.sqrt(2) + 1e-12)
    with pytest.raises(InputError):
        so3_distance((1, 1, 0, 0), q)
    with pytest.raises(InputError):
        so3_distance((1, 0, 0), (1, 0, 0))
