"""Generated worlds for tests, benchmarks and soak runs (deterministic for a given seed)."""

from __future__ import annotations

import numpy as np
import shapely
import shapely.affinity

from nhplan.world.model import Bounds, World

__all__ = ["random_world"]


def random_world(n: int = 100, seed: int = 0, size: float = 100.0) -> World:
    """``n`` rotated boxes, discs and convex polygons scattered over a ``size`` x ``size`` square.

    Obstacles cycle through the three kinds: boxes of 1-6 m sides at any angle, discs of
    0.5-3 m radius (16-gons), and convex hulls of 7 points within 3 m of a centre.  Obstacles
    may overlap each other and the bounds.

    Examples
    --------
    >>> world = random_world(10, seed=1, size=50.0)
    >>> world.name, world.bounds.as_list()
    ('random10-1', [0.0, 0.0, 50.0, 50.0])
    >>> len(random_world(10, seed=1).obstacles)
    10
    """
    rng = np.random.default_rng(seed)
    obstacles = []
    for i in range(n):
        cx, cy = rng.uniform(0, size, 2)
        if i % 3 == 0:
            length, width = rng.uniform(1, 6, 2)
            box = shapely.box(cx - length / 2, cy - width / 2, cx + length / 2, cy + width / 2)
            obstacles.append(shapely.affinity.rotate(box, rng.uniform(-180, 180)))
        elif i % 3 == 1:
            obstacles.append(shapely.Point(cx, cy).buffer(rng.uniform(0.5, 3), 16))
        else:
            pts = rng.uniform(-3, 3, (7, 2)) + np.array([cx, cy])
            obstacles.append(shapely.MultiPoint(pts).convex_hull)
    return World(
        Bounds(0, 0, size, size), tuple(obstacles), format="generated", name=f"random{n}-{seed}"
    )
