"""The kernels' own atan2 / sincos against libm (they must be interchangeable)."""

from __future__ import annotations

import math

import numpy as np

from nhplan.metrics._fastmath import atan2, sincos


def test_atan2_matches_libm() -> None:
    rng = np.random.default_rng(0)
    scale = rng.choice([1e-300, 1e-8, 1.0, 1e3, 1e300], size=(20_000, 2))
    ys, xs = (rng.normal(size=(20_000, 2)) * scale).T
    specials = [0.0, -0.0, 1.0, -1.0, 1e-320, -1e-320, 0.41421356237309503, 2.414213562373095]
    pairs = [(y, x) for y in specials for x in specials]
    pairs += list(zip(ys.tolist(), xs.tolist(), strict=True))
    for y, x in pairs:
        want = math.atan2(y, x)
        got = atan2(y, x)
        assert abs(got - want) <= 4e-16 * max(abs(want), 1e-300) or got == want, (y, x, got, want)
        assert math.copysign(1.0, got) == math.copysign(1.0, want), (y, x)


def test_sincos_matches_libm() -> None:
    rng = np.random.default_rng(1)
    xs = np.concatenate(
        [
            rng.uniform(-4.0, 4.0, 10_000),
            rng.uniform(-1e5, 1e5, 5_000),
            rng.uniform(-1e12, 1e12, 100),
            np.arange(-16, 17) * (math.pi / 4),
            [0.0, -0.0, 1e-300, math.pi, -math.pi],
        ]
    )
    for x in xs.tolist():
        s, c = sincos(x)
        assert abs(s - math.sin(x)) <= 3e-16 and abs(c - math.cos(x)) <= 3e-16, x
    assert sincos(0.0) == (0.0, 1.0)
