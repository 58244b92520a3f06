"""Occupancy grids to obstacle geometry: runs of occupied cells merged into rectangles."""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from nhplan.errors import MapFormatError
from nhplan.limits import Limits, limit_error
from nhplan.world.model import OccupancyGrid

__all__ = ["grid_rectangles", "grid_to_boxes"]


def grid_rectangles(occupied: NDArray[np.bool_]) -> NDArray[np.int64]:
    """Cover the occupied cells exactly with disjoint axis-aligned rectangles.

    Each row's runs of occupied cells become intervals; runs with the same columns in
    consecutive rows are merged into one rectangle.  Fully vectorized.

    Parameters
    ----------
    occupied
        ``bool[rows, cols]``.

    Returns
    -------
    ndarray
        ``int[K, 4]`` of ``(row0, col0, row1, col1)`` with exclusive ``row1``, ``col1``.

    >>> grid_rectangles(np.array([[1, 1, 0], [1, 1, 0]], bool)).tolist()
    [[0, 0, 2, 2]]
    """
    occ = np.asarray(occupied, dtype=bool)
    if occ.ndim != 2:
        raise ValueError(f"occupied must be 2-D, got shape {occ.shape}")
    rows, cols = occ.shape
    if occ.size == 0 or not occ.any():
        return np.zeros((0, 4), dtype=np.int64)
    padded = np.zeros((rows, cols + 2), dtype=np.int8)
    padded[:, 1:-1] = occ
    step = np.diff(padded, axis=1)
    row, c0 = np.nonzero(step == 1)  # row-major order: starts and ends pair up
    _, c1 = np.nonzero(step == -1)
    order = np.lexsort((row, c1, c0))
    row, c0, c1 = row[order], c0[order], c1[order]
    new = np.ones(row.size, dtype=bool)
    new[1:] = (c0[1:] != c0[:-1]) | (c1[1:] != c1[:-1]) | (row[1:] != row[:-1] + 1)
    first = np.flatnonzero(new)
    last = np.append(first[1:], row.size) - 1
    out = np.stack([row[first], c0[first], row[last] + 1, c1[first]], axis=1)
    return out.astype(np.int64)


def grid_to_boxes(
    grid: OccupancyGrid, *, limits: Limits | None = None, source: str | None = None
) -> tuple[BaseGeometry, ...]:
    """The occupied cells of ``grid`` as shapely boxes in world coordinates (merged runs).

    With ``limits``, more boxes than ``limits.max_obstacles`` is a :class:`MapFormatError`
    naming ``source`` (checked before any box is built).

    Examples
    --------
    A 3 x 3 grid of 0.5 m cells whose lower-left corner is at (10, 20) (row 0 is the lowest y):

    >>> grid = OccupancyGrid(np.array([[1, 1, 0], [1, 1, 0], [0, 0, 1]], bool), 0.5, (10.0, 20.0))
    >>> [box.bounds for box in grid_to_boxes(grid)]
    [(10.0, 20.0, 11.0, 21.0), (11.0, 21.0, 11.5, 21.5)]
    >>> grid_to_boxes(grid, limits=Limits(max_obstacles=1), source="g.map")
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: g.map: obstacle count (merged rectangles of blocked cells) 2 is
    over the limit max_obstacles = 1 (raise it with Limits(max_obstacles=...) or the environment
    variable NHPLAN_MAX_OBSTACLES)
    """
    rects = grid_rectangles(grid.occupied)
    if rects.size == 0:
        return ()
    if limits is not None and len(rects) > limits.max_obstacles:
        raise limit_error(
            "obstacle count (merged rectangles of blocked cells)",
            len(rects),
            "max_obstacles",
            limits,
            source=source,
            error=MapFormatError,
        )
    res = grid.resolution
    ox, oy = grid.origin
    boxes = shapely.box(
        ox + rects[:, 1] * res,
        oy + rects[:, 0] * res,
        ox + rects[:, 3] * res,
        oy + rects[:, 2] * res,
    )
    return tuple(boxes.tolist())
