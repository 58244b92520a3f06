"""Compiled (numba) construction of the trailer cost-to-go table (the fast path of
:func:`nhplan.planning.hybrid.trailer_table.trailer_table`).

The table is a shortest-path search over ``(x, y, yaw)`` cells whose moves all cost the same,
so a breadth-first search from the goal cell gives exactly what Dijkstra gives.  In numpy and
scipy the same table took 0.08-0.25 s per trailer (the blocked test over every cell and disc,
then a sparse matrix of the moves and ``scipy.sparse.csgraph.dijkstra``), inside the time limit
of every trailer plan; here it takes a few milliseconds.  Compiled on first use and cached next
to this file (``make warm`` compiles it).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["blocked_cells", "hop_distances", "move_targets"]

FloatArray = NDArray[np.float64]
_TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, nogil=True)
def blocked_cells(raster: FloatArray, raster_res: float, ox: float, oy: float, ny: int,
                  nx: int, nt: int, resolution: float, discs: FloatArray, yc: float,
                  need: float) -> NDArray[np.bool_]:
    """``bool[ny, nx, nt]``: cells where a disc centred at ``(discs[k], yc)`` in the trailer's
    axle frame (the axle at the cell centre, heading ``t * 2 pi / nt``) meets a raster cell of
    clearance below ``need``, or leaves the raster.

    Examples
    --------
    >>> import numpy as np
    >>> raster = np.full((4, 8), 5.0); raster[:, 6:] = 0.0       # a wall at x >= 6
    >>> b = blocked_cells(raster, 1.0, 0.0, 0.0, 4, 8, 4, 1.0, np.array([0.0, 1.0]), 0.0, 0.5)
    >>> b[1, 4].tolist(), b[1, 5].tolist()   # headings 0, 90, 180, 270 deg
    ([False, False, False, False], [True, False, False, False])
    """
    rows, cols = raster.shape
    out = np.zeros((ny, nx, nt), dtype=np.bool_)
    for t in range(nt):
        yaw = t * (_TWO_PI / nt)
        c, s = math.cos(yaw), math.sin(yaw)
        for i in range(ny):
            y = oy + (i + 0.5) * resolution
            for j in range(nx):
                x = ox + (j + 0.5) * resolution
                for px in discs:
                    jj = math.floor((x + c * px - s * yc - ox) / raster_res)
                    ii = math.floor((y + s * px + c * yc - oy) / raster_res)
                    if ii < 0 or ii >= rows or jj < 0 or jj >= cols or raster[ii, jj] < need:
                        out[i, j, t] = True
                        break
    return out


@numba.njit(cache=True, nogil=True)
def move_targets(blocked: NDArray[np.bool_], ox: float, oy: float, resolution: float,
                 kappas: FloatArray, length: float) -> NDArray[np.int64]:
    """``int[n, len(kappas)]``: the flat cell index each move of arc length ``length`` and
    curvature ``kappas[k]`` reaches from each cell's centre, snapped to the cell it ends in
    (``-1`` where either end is blocked, the end leaves the grid or the move stays in its
    cell).

    Examples
    --------
    >>> import numpy as np
    >>> free = np.zeros((1, 4, 4), dtype=bool)      # one row of 4 cells, 4 headings
    >>> moves = move_targets(free, 0.0, 0.0, 1.0, np.array([0.0]), 1.5)
    >>> moves[[0, 4, 8, 12], 0].tolist()             # straight on at heading 0, cells 0 to 3
    [8, 12, -1, -1]
    """
    ny, nx, nt = blocked.shape
    out = np.full((ny * nx * nt, kappas.size), -1, dtype=np.int64)
    for k in range(kappas.size):
        kappa = kappas[k]
        th = kappa * length
        if abs(kappa) > 1e-12:
            dx, dy = math.sin(th) / kappa, (1.0 - math.cos(th)) / kappa
        else:
            dx, dy = length, 0.0
        for t in range(nt):
            yaw = t * (_TWO_PI / nt)
            c, s = math.cos(yaw), math.sin(yaw)
            t2 = round(((yaw + th) % _TWO_PI) / _TWO_PI * nt) % nt
            for i in range(ny):
                y = oy + (i + 0.5) * resolution
                for j in range(nx):
                    if blocked[i, j, t]:
                        continue
                    x = ox + (j + 0.5) * resolution
                    j2 = math.floor((x + c * dx - s * dy - ox) / resolution)
                    i2 = math.floor((y + s * dx + c * dy - oy) / resolution)
                    if i2 < 0 or i2 >= ny or j2 < 0 or j2 >= nx or blocked[i2, j2, t2]:
                        continue
                    a = (i * nx + j) * nt + t
                    b = (i2 * nx + j2) * nt + t2
                    if a != b:
                        out[a, k] = b
    return out


@numba.njit(cache=True, nogil=True)
def hop_distances(targets: NDArray[np.int64], source: int, step: float) -> FloatArray:
    """Breadth-first distances (``step`` per move, ``inf`` where unreached) from ``source``
    over the moves ``targets`` (as from :func:`move_targets`), each usable both ways.

    Examples
    --------
    >>> import numpy as np
    >>> chain = np.array([[1], [2], [-1], [-1]])              # 0 - 1 - 2, 3 apart
    >>> hop_distances(chain, 2, 1.5).tolist()
    [3.0, 1.5, 0.0, inf]
    """
    n, m = targets.shape
    # the moves into each cell, as compressed rows (a move is an undirected edge)
    into = np.zeros(n + 1, dtype=np.int64)
    for a in range(n):
        for k in range(m):
            b = targets[a, k]
            if b >= 0:
                into[b + 1] += 1
    for a in range(n):
        into[a + 1] += into[a]
    fill = into[:-1].copy()
    back = np.empty(into[n], dtype=np.int64)
    for a in range(n):
        for k in range(m):
            b = targets[a, k]
            if b >= 0:
                back[fill[b]] = a
                fill[b] += 1
    hops = np.full(n, -1, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    hops[source] = 0
    queue[0] = source
    head, tail = 0, 1
    while head < tail:
        u = queue[head]
        head += 1
        h = hops[u] + 1
        for k in range(m):
            v = targets[u, k]
            if v >= 0 and hops[v] < 0:
                hops[v] = h
                queue[tail] = v
                tail += 1
        for q in range(into[u], into[u + 1]):
            v = back[q]
            if hops[v] < 0:
                hops[v] = h
                queue[tail] = v
                tail += 1
    dist = np.full(n, np.inf)
    for u in range(n):
        if hops[u] >= 0:
            dist[u] = hops[u] * step
    return dist
