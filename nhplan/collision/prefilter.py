"""The prefilter: disc covers of placed bodies tested against a clearance field.

Decisions are proofs (see :mod:`nhplan.collision.distance_field` and
:mod:`nhplan.collision.cover`): "surely free" and "surely colliding" are never wrong; everything
else is left to FCL.  Lookups assume bodies already inside the world bounds (the raster covers
the bounds with a pad of cells), which the checker tests first.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from nhplan.collision.cover import BodyShape, DiscCover
from nhplan.collision.distance_field import ClearanceField

__all__ = ["Prefilter"]


class Prefilter:
    """Vectorized and scalar cover tests on one :class:`ClearanceField`.

    Examples
    --------
    >>> import numpy as np, shapely
    >>> from nhplan.collision.cover import body_shape
    >>> from nhplan.collision.distance_field import build_clearance_field
    >>> from nhplan.geometry import Rectangle
    >>> box = shapely.box(0, 0, 1, 1)
    >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
    >>> body = body_shape(Rectangle(-0.5, -0.25, 0.5, 0.25), 0.0, field.cell)
    >>> prefilter = Prefilter(field, [body])

    A 1 m x 0.5 m body, heading along +x, far from a unit box, inside it, and overlapping
    its top edge (the coarse cover leaves that one open):

    >>> places = [(-1.0, -1.0), (0.5, 0.5), (0.5, 1.2)]
    >>> [prefilter.first_cover_one(0, x, y, 1.0, 0.0) for x, y in places]
    [1, -1, 0]
    """

    def __init__(self, field: ClearanceField, bodies: Sequence[BodyShape]) -> None:
        self.field = field
        # (lo, hi) float32 pairs seen as one uint64 each: one gather per lookup
        self._table64 = field.table.view(np.uint64).ravel()
        # for the scalar path: Python floats without numpy scalars
        self._flat = field.table.reshape(-1).data
        self._bodies = tuple(bodies)
        self._first = [
            list(
                zip(
                    g.covers[0].ox.tolist(),
                    g.covers[0].oy.tolist(),
                    g.covers[0].hit_at_most.tolist(),
                    strict=True,
                )
            )
            for g in self._bodies
        ]

    def first_cover_one(self, body: int, X: float, Y: float, c: float, s: float) -> int:
        """The first cover of one placed body in plain Python: ``1`` surely free, ``-1``
        surely colliding, ``0`` undecided.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> from nhplan.collision.cover import body_shape
        >>> from nhplan.collision.distance_field import build_clearance_field
        >>> from nhplan.geometry import Rectangle
        >>> box = shapely.box(0, 0, 1, 1)
        >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
        >>> body = body_shape(Rectangle(-0.5, -0.25, 0.5, 0.25), 0.0, field.cell)
        >>> prefilter = Prefilter(field, [body])
        >>> prefilter.first_cover_one(0, -1.0, -1.0, 1.0, 0.0)
        1
        """
        f = self.field
        flat = self._flat
        inv = 1.0 / f.cell
        fox, foy = f.origin
        cols, top = f.cols, f.sentinel - 1
        free_above = self._bodies[body].covers[0].free_above
        free = True
        for ox, oy, hit_at in self._first[body]:
            idx = int((Y + s * ox + c * oy - foy) * inv) * cols + int(
                (X + c * ox - s * oy - fox) * inv
            )
            idx = min(max(idx, 0), top)
            if flat[2 * idx + 1] <= hit_at:
                return -1
            if not flat[2 * idx] > free_above:
                free = False
        return 1 if free else 0

    def decide(
        self,
        cov: DiscCover,
        X: NDArray[np.float64],
        Y: NDArray[np.float64],
        c: NDArray[np.float64],
        s: NDArray[np.float64],
        *,
        tight: bool = False,
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """``(surely free, surely colliding)`` for bodies placed inside the bounds.

        The plain test uses one cell per disc centre and the worst-case cell half-diagonal;
        ``tight`` uses the four cell centres around each disc centre and their exact distances
        to it (the obstacle distance is 1-Lipschitz, so ``max_i lo_i - |p - c_i|`` and
        ``min_i hi_i + |p - c_i|`` bound it) - four gathers, so only for the last cover.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> from nhplan.collision.cover import body_shape
        >>> from nhplan.collision.distance_field import build_clearance_field
        >>> from nhplan.geometry import Rectangle
        >>> box = shapely.box(0, 0, 1, 1)
        >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
        >>> body = body_shape(Rectangle(-0.5, -0.25, 0.5, 0.25), 0.0, field.cell)
        >>> prefilter = Prefilter(field, [body])
        >>> X, Y = np.array([-1.0, 0.5, 0.5]), np.array([-1.0, 0.5, 1.2])
        >>> c, s = np.ones(3), np.zeros(3)
        >>> prefilter.decide(body.covers[0], X, Y, c, s)
        (array([ True, False, False]), array([False,  True, False]))
        >>> prefilter.decide(body.covers[-1], X, Y, c, s, tight=True)
        (array([ True, False, False]), array([False,  True,  True]))
        """
        if not tight:
            rows = self._rows(cov, X, Y, c, s)
            return (
                np.all(rows[..., 0] > cov.free_above, axis=1),
                np.any(rows[..., 1] <= cov.hit_at_most, axis=1),
            )
        f = self.field
        jf, if_ = self.cell_coords(cov, X, Y, c, s)
        jf -= 0.5  # now in units where cell centres are the integers
        if_ -= 0.5
        j0 = jf.astype(np.intp)
        i0 = if_.astype(np.intp)
        fx = jf - j0
        fy = if_ - i0
        base = i0 * f.cols + j0
        np.clip(base, 0, f.sentinel - f.cols - 2, out=base)
        h2 = f.cell * f.cell
        sx = (fx * fx * h2, (1.0 - fx) ** 2 * h2)  # squared offsets to the four centres
        sy = (fy * fy * h2, (1.0 - fy) ** 2 * h2)
        lower = upper = None
        for di, dj in ((0, 0), (0, 1), (1, 0), (1, 1)):
            rows = self._table64.take(base + (di * f.cols + dj)).view(np.float32)
            rows = rows.reshape((*base.shape, 2))
            gap = np.sqrt(sx[dj] + sy[di])
            lo = rows[..., 0] - gap
            hi = rows[..., 1] + gap
            if lower is None or upper is None:
                lower, upper = lo, hi
            else:
                np.maximum(lower, lo, out=lower)
                np.minimum(upper, hi, out=upper)
        assert lower is not None and upper is not None
        return (
            np.all(lower > cov.radius, axis=1),
            np.any(upper <= cov.inner, axis=1),
        )

    def cell_coords(
        self,
        cov: DiscCover,
        X: NDArray[np.float64],
        Y: NDArray[np.float64],
        c: NDArray[np.float64],
        s: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Disc centres ``(M, cov.size)`` in raster cell units (column, row).

        Examples
        --------
        >>> import numpy as np, shapely
        >>> from nhplan.collision.cover import body_shape
        >>> from nhplan.collision.distance_field import build_clearance_field
        >>> from nhplan.geometry import Rectangle
        >>> box = shapely.box(0, 0, 1, 1)
        >>> field = build_clearance_field([box], (-2.0, -2.0), 0.1, (40, 40), reach=1.0)
        >>> body = body_shape(Rectangle(-0.5, -0.25, 0.5, 0.25), 0.0, field.cell)
        >>> prefilter = Prefilter(field, [body])
        >>> X, Y = np.array([-1.0, 0.5, 0.5]), np.array([-1.0, 0.5, 1.2])
        >>> c, s = np.ones(3), np.zeros(3)
        >>> columns, rows = prefilter.cell_coords(body.covers[0], X[:1], Y[:1], c[:1], s[:1])
        >>> columns.round(4), rows
        (array([[ 6.6667, 10.    , 13.3333]]), array([[10., 10., 10.]]))
        """
        f = self.field
        inv = 1.0 / f.cell
        ci, si = (c * inv)[:, None], (s * inv)[:, None]
        jf = ((X - f.origin[0]) * inv)[:, None] + ci * cov.ox
        if_ = ((Y - f.origin[1]) * inv)[:, None] + si * cov.ox
        if cov.oy.any():
            jf -= si * cov.oy
            if_ += ci * cov.oy
        return jf, if_

    def _rows(
        self,
        cov: DiscCover,
        X: NDArray[np.float64],
        Y: NDArray[np.float64],
        c: NDArray[np.float64],
        s: NDArray[np.float64],
    ) -> NDArray[np.float32]:
        """Clearance-field rows ``(M, cov.size, 2)`` at the cover's disc centres.

        Only meaningful for bodies inside the bounds (the raster covers the bounds with a pad);
        indices of other bodies are clipped, not flagged.
        """
        f = self.field
        jf, if_ = self.cell_coords(cov, X, Y, c, s)
        # in-bounds bodies lie inside the raster's pad, where truncation is floor
        idx = if_.astype(np.intp)
        idx *= f.cols
        idx += jf.astype(np.intp)
        np.clip(idx, 0, f.sentinel, out=idx)
        return self._table64.take(idx).view(np.float32).reshape((*idx.shape, 2))
