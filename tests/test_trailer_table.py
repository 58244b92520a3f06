"""The trailer cost-to-go table (compiled breadth-first search) against scipy's Dijkstra over
the same moves, built here independently in numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from nhplan import Bounds, World
from nhplan.geometry import Rectangle
from nhplan.planning.hybrid.heuristics import clearance_raster
from nhplan.planning.hybrid.trailer_table import trailer_table


def _reference(raster: np.ndarray, res: float, origin: tuple[float, float], goal: np.ndarray,
               radius: float, rect: Rectangle, cell: float = 1.0, nt: int = 36) -> np.ndarray:
    """Dijkstra over the table's cells: every cell centre and heading, the trailer blocked
    where a centre-line disc (half the width) meets clearance below its radius less the
    raster's rounding; moves of 1.5 cells on the left arc, straight, right arc."""
    rows, cols = raster.shape
    nx, ny = math.ceil(cols * res / cell), math.ceil(rows * res / cell)
    r, yc = 0.5 * (rect.ymax - rect.ymin), 0.5 * (rect.ymax + rect.ymin)
    lo, hi = rect.xmin + r, rect.xmax - r
    discs = np.linspace(lo, hi, max(2, math.ceil((hi - lo) / (0.5 * r)) + 1))
    i, j, t = np.meshgrid(np.arange(ny), np.arange(nx), np.arange(nt), indexing="ij")
    X, Y = origin[0] + (j + 0.5) * cell, origin[1] + (i + 0.5) * cell
    T = t * (2 * math.pi / nt)
    blocked = np.zeros(X.shape, dtype=bool)
    for px in discs:
        jj = np.floor((X + np.cos(T) * px - np.sin(T) * yc - origin[0]) / res).astype(int)
        ii = np.floor((Y + np.sin(T) * px + np.cos(T) * yc - origin[1]) / res).astype(int)
        out = (ii < 0) | (ii >= rows) | (jj < 0) | (jj >= cols)
        val = np.where(out, -1.0, raster[np.clip(ii, 0, rows - 1), np.clip(jj, 0, cols - 1)])
        blocked |= val < r - res / math.sqrt(2.0)
    g = (min(max(int((goal[1] - origin[1]) // cell), 0), ny - 1),
         min(max(int((goal[0] - origin[0]) // cell), 0), nx - 1),
         round((goal[2] % (2 * math.pi)) / (2 * math.pi) * nt) % nt)
    blocked[g] = False
    idx = np.arange(blocked.size).reshape(blocked.shape)
    step, src, dst = 1.5 * cell, [], []
    for kappa in (1.0 / radius, 0.0, -1.0 / radius):
        th = kappa * step
        ox, oy = (math.sin(th) / kappa, (1 - math.cos(th)) / kappa) if kappa else (step, 0.0)
        j2 = np.floor((X + np.cos(T) * ox - np.sin(T) * oy - origin[0]) / cell).astype(int)
        i2 = np.floor((Y + np.sin(T) * ox + np.cos(T) * oy - origin[1]) / cell).astype(int)
        t2 = np.round(((T + th) % (2 * math.pi)) / (2 * math.pi) * nt).astype(int) % nt
        ok = (i2 >= 0) & (i2 < ny) & (j2 >= 0) & (j2 < nx) & ~blocked
        ok[ok] &= ~blocked[i2[ok], j2[ok], t2[ok]]
        a, b = idx[ok], idx[i2[ok], j2[ok], t2[ok]]
        src.append(a[a != b])
        dst.append(b[a != b])
    s, d = np.concatenate(src), np.concatenate(dst)
    graph = coo_matrix((np.ones(len(s)), (s, d)), shape=(blocked.size,) * 2).tocsr()
    graph.data[:] = step
    return np.asarray(dijkstra(graph, directed=False, indices=int(idx[g]))).reshape(
        blocked.shape)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_table_equals_dijkstra_over_the_same_moves(seed: int) -> None:
    rng = np.random.default_rng(seed)
    boxes = [shapely.box(x, y, x + w, y + h) for x, y, w, h in
             zip(rng.uniform(0, 36, 6), rng.uniform(0, 16, 6), rng.uniform(1, 5, 6),
                 rng.uniform(1, 5, 6), strict=True)]
    world = World(Bounds(0, 0, 40, 20), tuple(boxes))
    raster = clearance_raster(world, 0.25)
    rect = Rectangle(-1.0, -1.2, 7.5, 1.2)
    free = np.argwhere(raster > 2.5)
    i, j = free[rng.integers(len(free))]
    goal = np.array([(j + 0.5) * 0.25, (i + 0.5) * 0.25, rng.uniform(-math.pi, math.pi)])
    want = _reference(raster, 0.25, (0.0, 0.0), goal, 4.6, rect)
    got = trailer_table(raster, 0.25, (0.0, 0.0), goal, 4.6, rect).dist
    assert np.isfinite(want).sum() > 1000  # the goal is in a free region, reachable from afar
    assert np.array_equal(np.isfinite(got), np.isfinite(want))
    assert np.allclose(got[np.isfinite(got)], want[np.isfinite(want)], rtol=1e-12, atol=1e-9)
