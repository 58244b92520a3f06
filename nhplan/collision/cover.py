"""Disc covers of body rectangles for the clearance prefilter.

A body rectangle (half sizes ``hx, hy`` about its centre) is cut into an ``n_long x n_short``
lattice of equal sub-rectangles.  The disc around each sub-rectangle centre with the
sub-rectangle's half-diagonal as radius covers it, so:

* the body is **free** when every centre is farther than that radius from every obstacle;
* the body **collides** when some centre is within ``inner`` of a point inside an obstacle,
  ``inner`` being the centre's distance to the rectangle boundary (that disc lies in the body).

Coarse covers are cheap but their discs stick out of the rectangle; finer covers stick out less.
The checker runs the covers of :class:`BodyShape` from coarse to fine, each only on the bodies
the previous one left undecided.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import Rectangle

__all__ = ["BodyShape", "DiscCover", "body_shape", "lattice"]


@dataclass(frozen=True, eq=False)
class DiscCover:
    """Disc centres ``(ox, oy)`` in the rectangle-centre frame, one covering radius, and the
    radius of the largest disc inside the rectangle around each centre.

    ``free_above`` and ``hit_at_most`` are the same tests expressed on a clearance field's
    cell-centre bounds: ``lo > radius + slack`` proves the disc free and
    ``hi <= inner - slack`` proves it meets an obstacle, ``slack`` being the field's cell
    half-diagonal (the farthest a disc centre can be from its cell centre).

    Examples
    --------
    Two discs cover a 4 m x 2 m rectangle (see :func:`lattice`):

    >>> cover = lattice(2.0, 1.0, 2, 1)
    >>> cover.ox, cover.oy, round(cover.radius, 6), cover.inner
    (array([-1.,  1.]), array([0., 0.]), 1.414214, array([1., 1.]))
    """

    ox: NDArray[np.float64]
    oy: NDArray[np.float64]
    radius: float
    inner: NDArray[np.float64]
    free_above: float
    hit_at_most: NDArray[np.float64]

    @property
    def size(self) -> int:
        """The number of discs.

        Examples
        --------
        >>> lattice(2.0, 1.0, 4, 2).size
        8
        """
        return int(self.ox.size)


def lattice(hx: float, hy: float, nx: int, ny: int, slack: float = 0.0) -> DiscCover:
    """The ``nx x ny`` lattice cover of the rectangle ``[-hx, hx] x [-hy, hy]``.

    Examples
    --------
    >>> cover = lattice(2.0, 1.0, 2, 1, slack=0.1)
    >>> cover.ox.tolist(), round(cover.free_above, 6), cover.hit_at_most.tolist()
    ([-1.0, 1.0], 1.514214, [0.9, 0.9])
    """
    ax, ay = 2.0 * hx / nx, 2.0 * hy / ny
    xs = -hx + (np.arange(nx) + 0.5) * ax
    ys = -hy + (np.arange(ny) + 0.5) * ay
    ox, oy = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))
    inner = np.minimum(hx - np.abs(ox), hy - np.abs(oy))
    radius = math.hypot(0.5 * ax, 0.5 * ay)
    return DiscCover(ox, oy, radius, inner, radius + slack, inner - slack)


@dataclass(frozen=True, eq=False)
class BodyShape:
    """A body's inflated rectangle (centre ``cx, cy`` in the body frame, half sizes) and its
    covers, coarse to fine.

    Examples
    --------
    >>> from nhplan.geometry import Rectangle
    >>> shape = body_shape(Rectangle(-1.0, -1.0, 3.0, 1.0), 0.0, 0.1)
    >>> shape.cx, shape.cy, shape.hx, shape.hy, [cover.size for cover in shape.covers]
    (1.0, 0.0, 2.0, 1.0, [3, 8, 18])
    """

    cx: float
    cy: float
    hx: float
    hy: float
    covers: tuple[DiscCover, ...]


def body_shape(
    rect: Rectangle, margin: float, cell: float, n_discs: int | None = None
) -> BodyShape:
    """Inflate ``rect`` by ``margin`` and build its covers for a clearance field of cell
    ``cell`` (see :mod:`nhplan.collision.distance_field`).

    The first cover is ``n_discs`` discs along the long axis (default ``ceil(1.5 * long /
    short)``); the next ones use roughly square sub-rectangles of half, then a third, of the
    short side (never much below three cells, where the raster's own error dominates).  The
    checker tests the last cover with the tight four-cell bound; measured on the benchmark
    worlds, a third cover finer than a third of the short side costs more than the FCL
    queries it saves.

    Examples
    --------
    >>> from nhplan.geometry import Rectangle
    >>> shape = body_shape(Rectangle(-1.0, -1.0, 3.0, 1.0), 0.5, 0.1, n_discs=2)
    >>> shape.hx, shape.hy, [cover.size for cover in shape.covers]
    (2.5, 1.5, [2, 8, 15])
    """
    xmin, ymin = rect.xmin - margin, rect.ymin - margin
    xmax, ymax = rect.xmax + margin, rect.ymax + margin
    hx, hy = 0.5 * (xmax - xmin), 0.5 * (ymax - ymin)
    long_, short = max(hx, hy), min(hx, hy)

    slack = cell / math.sqrt(2.0)

    def cover(n_long: int, n_short: int) -> DiscCover:
        if hx >= hy:
            return lattice(hx, hy, n_long, n_short, slack)
        return lattice(hx, hy, n_short, n_long, slack)

    k = n_discs if n_discs is not None else max(1, math.ceil(1.5 * long_ / short))
    covers = [cover(k, 1)]
    for parts in (2, 3):
        side = max(2.0 * short / parts, 3.0 * cell)
        n_short = max(1, round(2.0 * short / side))
        n_long = max(1, math.ceil(2.0 * long_ / side))
        if n_short * n_long > covers[-1].size:
            covers.append(cover(n_long, n_short))
    return BodyShape(0.5 * (xmin + xmax), 0.5 * (ymin + ymax), hx, hy, tuple(covers))
