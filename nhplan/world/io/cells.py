"""Occupancy grids to obstacle geometry: runs of occupied cells merged into rectangles."""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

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

    Examples
    --------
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


def grid_to_boxes(grid: OccupancyGrid) -> tuple[BaseGeometry, ...]:
    """The occupied cells of ``grid`` as shapely boxes in world coordinates (merged runs).

    Examples
    --------
    >>> cells = np.array([[1, 1, 0], [1, 1, 0], [0, 0, 1]], bool)
    >>> [box.bounds for box in grid_to_boxes(OccupancyGrid(cells, 0.5, (10.0, 0.0)))]
    [(10.0, 0.0, 11.0, 1.0), (11.0, 1.0, 11.5, 1.5)]
    """
    rects = grid_rectangles(grid.occupied)
    if rects.size == 0:
        return ()
    res = grid.resolution
    ox, oy = grid.origin
    boxes = shapely.box(
        ox + rects[:, 1] * res,
        oy + rects[:, 0] * res,
        ox + rects[:, 3] * res,
        oy + rects[:, 2] * res,
    )
    return tuple(boxes.tolist())
