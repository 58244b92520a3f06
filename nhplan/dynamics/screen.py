"""Compiled screening of propagated states against a checker's own raster (the fast path).

A checker that offers ``raster_screen()`` (:class:`nhplan.CollisionChecker` does; see
:mod:`nhplan.collision.screen`) lets :func:`~nhplan.dynamics.propagate_while_valid` decide most
propagated states in one compiled call per chunk (or per batch, :mod:`nhplan.dynamics.fused`),
with the checker's own proofs: the bounds test of every body rectangle, then the disc covers of
each body from coarse to fine against the clearance field (the last cover with the tight
four-cell bound), then, for the band within about a raster cell of an obstacle that the covers
cannot decide, the exact separating-axis test of the body rectangle against the obstacle
triangles FCL is built from (:mod:`nhplan.collision.separation`), which leaves only the bodies
within :data:`~nhplan.collision.separation.SEPARATION` (1 mm) of touching.  Each row (one
control) is screened step by step and stops at its first *surely invalid* state; the states
left undecided before it go to the checker's own FCL model, body by body (only the bodies left
undecided), in step order, and a row stops at its first colliding state.  So every answer the
propagation uses is one the checker would give, and the Python cost per chunk is two calls
instead of a dozen numpy passes per cover.

Why it is exact: a state is declared free here only when every body's discs are proven farther
than their radius from every obstacle (cell-centre distance bounds minus the cell
half-diagonal, or the tight bound), i.e. by the same inequalities the checker's
:class:`~nhplan.collision.prefilter.Prefilter` evaluates, or when a separating axis puts the
body more than 1 mm from every obstacle triangle; declared invalid only when a body leaves the
bounds, a disc inside a body is proven to reach an obstacle, or the body overlaps a triangle
by more than 1 mm along every separating-axis candidate.  Everything else is the checker's
answer.  ``tests/test_dynamics_screen.py`` compares both paths on many random motions, and the
separating-axis verdicts with FCL's on poses next to the obstacles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.collision.separation import (
    MAX_PARTS,
    SEPARATION,
    no_grid,
    rectangle_verdict,
    triangle_grid,
)
from nhplan.errors import InputError

__all__ = ["ScreenedChecker", "screened"]

FloatArray = NDArray[np.float64]

#: Verdicts: proven free, left to FCL, proven colliding, a body outside the bounds, not asked.
FREE, DOUBT, INVALID, OUTSIDE, SKIPPED = 1, 0, -1, -3, -2


class _Field(Protocol):
    origin: tuple[float, float]
    cell: float
    cols: int
    table: NDArray[np.float32]

    @property
    def sentinel(self) -> int: ...


class _Cover(Protocol):
    ox: FloatArray
    oy: FloatArray
    radius: float
    inner: FloatArray
    free_above: float
    hit_at_most: FloatArray


class _Body(Protocol):
    cx: float
    cy: float
    hx: float
    hy: float
    covers: Sequence[_Cover]


class _Vehicle(Protocol):
    @property
    def state_names(self) -> Sequence[str]: ...

    def body_poses(self, states: FloatArray) -> FloatArray: ...


class _Model(Protocol):
    def collides(self, body: int, x: float, y: float, yaw: float) -> bool: ...


class _Stats(Protocol):
    states_checked: int
    bounds_rejected: int
    prefilter_free: int
    prefilter_collision: int
    fcl_states: int
    fcl_queries: int


class _Screen(Protocol):
    field: _Field
    bodies: Sequence[_Body]
    ref: tuple[float, float]
    bounds: tuple[float, float, float, float]
    vehicle: _Vehicle
    model: _Model
    stats: _Stats

    def triangles(self, max_parts: int | None = None) -> FloatArray | None: ...


class _ScreenSource(Protocol):
    """A checker that can hand out its raster screen (``None`` when it has none)."""

    def raster_screen(self) -> _Screen | None:
        """The screen (see :mod:`nhplan.collision.screen`)."""
        ...

    def is_valid(self, states: FloatArray) -> NDArray[np.bool_]:
        """The checker's own answer for configurations ``(K, n_config)``."""
        ...

    def clearance(self, states: ArrayLike) -> FloatArray:
        """The checker's distance (m) from each state's footprint to the obstacles."""
        ...


@numba.njit(cache=True, nogil=True)
def _state_verdict(P: FloatArray, r: int, i: int, geo: FloatArray, bodies: FloatArray,
                   body_cov: NDArray[np.int64], cov_disc: NDArray[np.int64],
                   cov_sc: FloatArray, disc: FloatArray, table: NDArray[np.float32],
                   mask: NDArray[np.int64], carry: FloatArray, placed: FloatArray,
                   tri: FloatArray, tgeo: FloatArray, tstart: NDArray[np.int64],
                   tids: NDArray[np.int64], seen: NDArray[np.int64]) -> int:
    """Verdict for the state at ``P[r, i]`` (``(nbp, 3)`` body poses; one pose for all
    bodies when ``nbp == 1``); ``mask[r, i]`` gets a bit per body left undecided.

    A cover that is not the body's last stops at its first disc it cannot prove free (after
    that disc's hit test): the next cover decides, and the last one tests every disc.
    ``placed`` is scratch ``(n_bodies, 4)``: each body's centre and ``cos, sin`` of its yaw.
    A body no cover decides gets the separating-axis test against the obstacle triangles
    (``tri`` .. ``seen``, see :mod:`nhplan.collision.separation`) before it is left to FCL.

    ``carry[k]`` is ``(X, Y, yaw, m, o)`` of body ``k`` at the row's previous state when one
    of its covers proved it free with every disc centre more than ``radius + m`` from the
    obstacles (by that cover's bound: the cell-centre bound minus the half-diagonal, or the
    tight four-cell bound), ``o`` the farthest disc centre of that cover from the body centre
    (``m <= 0``: nothing carried).  The distance is 1-Lipschitz and a disc centre ``o`` of a
    body moved by ``dC`` and turned by ``dyaw`` moves at most ``|dC| + |o| |dyaw|``, so a
    move ``delta < m`` keeps the body free, with ``m - delta`` carried on: no lookups for
    bodies far from every obstacle, and a few steps without lookups near them.
    """
    rx, ry, bx0, by0, bx1, by1 = geo[0], geo[1], geo[2], geo[3], geo[4], geo[5]
    fox, foy, inv, cell = geo[6], geo[7], geo[8], geo[9]
    cols, sentinel = int(geo[10]), int(geo[11])
    nb = bodies.shape[0]
    nbp = P.shape[2]
    # stage 1: every body inside the bounds (as the checker, before any prefilter test)
    for k in range(nb):
        q = 0 if nbp == 1 else k
        px, py, yaw = P[r, i, q, 0], P[r, i, q, 1], P[r, i, q, 2]
        c, s = math.cos(yaw), math.sin(yaw)
        cx, cy, hx, hy = bodies[k, 0], bodies[k, 1], bodies[k, 2], bodies[k, 3]
        X = px - rx + c * cx - s * cy
        Y = py - ry + s * cx + c * cy
        placed[k, 0], placed[k, 1], placed[k, 2], placed[k, 3] = X, Y, c, s
        ac, as_ = abs(c), abs(s)
        ex = ac * hx + as_ * hy
        ey = as_ * hx + ac * hy
        if X - ex < bx0 or X + ex > bx1 or Y - ey < by0 or Y + ey > by1:
            return OUTSIDE
    verdict = FREE
    bits = 0
    for k in range(nb):
        q = 0 if nbp == 1 else k
        yaw = P[r, i, q, 2]
        X, Y, c, s = placed[k, 0], placed[k, 1], placed[k, 2], placed[k, 3]
        if carry[k, 3] > 0.0:
            turn = abs(yaw - carry[k, 2])
            turn = min(turn, 2.0 * math.pi - turn)
            delta = math.hypot(X - carry[k, 0], Y - carry[k, 1]) + carry[k, 4] * turn
            if delta < carry[k, 3]:
                carry[k, 0], carry[k, 1], carry[k, 2] = X, Y, yaw
                carry[k, 3] -= delta
                continue
        carry[k, 3] = -1.0
        ci, si = c * inv, s * inv
        bj, bi = (X - fox) * inv, (Y - foy) * inv
        c0, c1 = body_cov[k], body_cov[k + 1]
        body_free = False
        for lv in range(c0, c1):
            free_above, radius = cov_sc[lv, 0], cov_sc[lv, 1]
            tight = cov_sc[lv, 2] > 0.0
            last = lv == c1 - 1
            all_free = True
            room = math.inf
            for d in range(cov_disc[lv], cov_disc[lv + 1]):
                ox, oy, hit_at, inner = disc[d, 0], disc[d, 1], disc[d, 2], disc[d, 3]
                jf = bj + ci * ox - si * oy
                if_ = bi + si * ox + ci * oy
                if not tight:
                    idx = int(if_) * cols + int(jf)
                    idx = min(max(idx, 0), sentinel)
                    if table[idx, 1] <= hit_at:
                        return INVALID
                    if not table[idx, 0] > free_above:
                        all_free = False
                        if not last:
                            break
                    room = min(room, table[idx, 0] - free_above)
                    continue
                jf -= 0.5
                if_ -= 0.5
                j0, i0 = int(jf), int(if_)
                fx, fy = jf - j0, if_ - i0
                base = min(max(i0 * cols + j0, 0), sentinel - cols - 2)
                h2 = cell * cell
                sx0, sx1 = fx * fx * h2, (1.0 - fx) ** 2 * h2
                sy0, sy1 = fy * fy * h2, (1.0 - fy) ** 2 * h2
                lower, upper = -math.inf, math.inf
                for di in range(2):
                    for dj in range(2):
                        row = base + di * cols + dj
                        gap = math.sqrt((sx1 if dj else sx0) + (sy1 if di else sy0))
                        lower = max(lower, table[row, 0] - gap)
                        upper = min(upper, table[row, 1] + gap)
                if upper <= inner:
                    return INVALID
                if not lower > radius:
                    all_free = False
                    if not last:
                        break
                room = min(room, lower - radius)
            if all_free:
                body_free = True  # carry the cover's room to the row's next state
                carry[k, 0], carry[k, 1], carry[k, 2], carry[k, 3] = X, Y, yaw, room
                carry[k, 4] = cov_sc[lv, 3]
                break
        if not body_free:
            sat = rectangle_verdict(X, Y, c, s, bodies[k, 2], bodies[k, 3], tri, tgeo, tstart,
                                    tids, seen, SEPARATION)
            if sat == INVALID:
                return INVALID
            if sat == DOUBT:
                verdict = DOUBT
                bits |= 1 << k
    mask[r, i] = bits
    return verdict


@numba.njit(cache=True, nogil=True)
def _screen_rows(P: FloatArray, live: NDArray[np.int64], geo: FloatArray, bodies: FloatArray,
                 body_cov: NDArray[np.int64], cov_disc: NDArray[np.int64], cov_sc: FloatArray,
                 disc: FloatArray, table: NDArray[np.float32], tri: FloatArray,
                 tgeo: FloatArray, tstart: NDArray[np.int64], tids: NDArray[np.int64],
                 out: NDArray[np.int8], mask: NDArray[np.int64]) -> NDArray[np.int8]:
    """``out[j, i]``: verdict of step ``j`` of row ``i`` for ``j < live[i]``; a row stops at its
    first proven invalid step (later steps ``SKIPPED``); ``mask`` as in ``_state_verdict``."""
    c, n = P.shape[0], P.shape[1]
    carry = np.zeros((bodies.shape[0], 5))
    placed = np.zeros((bodies.shape[0], 4))
    seen = np.zeros(tri.shape[0] + 1, dtype=np.int64)
    for i in range(n):
        stop = False
        carry[:, 3] = -1.0  # nothing carried from another row
        for j in range(c):
            if stop or j >= live[i]:
                out[j, i] = SKIPPED
                continue
            v = _state_verdict(P, j, i, geo, bodies, body_cov, cov_disc, cov_sc, disc, table,
                               mask, carry, placed, tri, tgeo, tstart, tids, seen)
            out[j, i] = v
            if v < 0:  # INVALID or OUTSIDE
                stop = True
    return out


class ScreenedChecker:
    """A checker whose states are decided by its own raster proofs in compiled code first.

    Wraps any checker offering ``raster_screen()`` (:class:`nhplan.CollisionChecker`); every
    answer equals the wrapped checker's (see the module documentation), and the checker's
    counters (``stats``) keep counting.  Build it once per checker (it flattens the covers
    into arrays) and hand it to :func:`~nhplan.dynamics.propagate_while_valid`, which then
    screens each control's states up to its first invalid one and asks FCL only about the
    undecided bodies before it.

    Parameters
    ----------
    checker
        The checker; its ``raster_screen()`` must not be ``None`` (see :func:`screened`).
    n_config
        The configuration columns of the states the checker sees.
    separation
        Test the bodies the covers leave open against the obstacle triangles in compiled code
        (:mod:`nhplan.collision.separation`) before FCL; ``False`` leaves them all to FCL.

    Examples
    --------
    >>> import numpy as np, shapely
    >>> from nhplan import Bounds, CollisionChecker, World, vehicle
    >>> cc = CollisionChecker(World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)),
    ...                       vehicle("car"))
    >>> fast = ScreenedChecker(cc)
    >>> states = np.array([[2.0, 5.0, 0.0], [8.0, 2.0, 0.0], [0.5, 5.0, 0.0]])
    >>> fast.is_valid(states).tolist(), cc.is_valid(states).tolist(), fast.margin
    ([True, False, False], [True, False, False], 0.0)
    """

    def __init__(self, checker: _ScreenSource, n_config: int = 3, *,
                 separation: bool = True) -> None:
        screen = checker.raster_screen()
        if screen is None:
            raise InputError("the checker has no raster screen (prefilter off)", field="checker")
        f = screen.field
        self.checker = checker
        #: The wrapped checker's footprint margin (m; 0 when it has none).
        self.margin = float(getattr(checker, "margin", 0.0))
        self.n_config = int(n_config)
        self._screen = screen
        self._geo = np.array([*screen.ref, *screen.bounds, f.origin[0], f.origin[1],
                              1.0 / f.cell, f.cell, float(f.cols), float(f.sentinel)])
        self._table = f.table
        # centre and half sizes of each body
        self._bodies = np.array([[b.cx, b.cy, b.hx, b.hy] for b in screen.bodies], dtype=float)
        # the checker's covers, its last one with the tight bound (the band they leave open
        # goes to the separating-axis test: measured on the kinodynamic searches' own calls,
        # the finer tight cover of 3-cell discs tried here before cost 25 % of the rate)
        per_body = [[(cov, i == len(b.covers) - 1) for i, cov in enumerate(b.covers)]
                    for b in screen.bodies]
        covers = [cov for levels in per_body for cov, _ in levels]
        self._body_cov = np.cumsum([0] + [len(levels) for levels in per_body]).astype(np.int64)
        self._cov_disc = np.cumsum([0] + [cov.ox.size for cov in covers]).astype(np.int64)
        # per cover: its free bound, radius, tight flag and farthest disc centre (for the carry)
        self._cov_sc = np.array([[cov.free_above, cov.radius, float(tight),
                                  float(np.max(np.hypot(cov.ox, cov.oy)))]
                                 for levels in per_body for cov, tight in levels], dtype=float)
        self._disc = np.concatenate([
            np.column_stack([cov.ox, cov.oy, cov.hit_at_most, cov.inner]) for cov in covers
        ]).astype(float)
        # the obstacle triangles by grid cell, for the exact separating-axis test of the bodies
        # the covers leave open (cells about a body's half length plus half width across)
        tris = screen.triangles(MAX_PARTS) if separation and len(self._bodies) else None
        side = float(np.max(self._bodies[:, 2] + self._bodies[:, 3])) if len(self._bodies) else 1
        self._triangles = (no_grid() if tris is None
                           else triangle_grid(tris, screen.bounds, side))
        vehicle = screen.vehicle
        # bodies placed at the state itself (a car, a car with a bull bar): no body_poses call
        self._at_state = tuple(vehicle.state_names) == ("x", "y", "yaw") and bool(
            np.all(np.asarray(vehicle.body_poses(np.zeros((1, 3)))) == 0.0))

    def raster_screen(self) -> _Screen | None:
        """The wrapped checker's screen.

        Examples
        --------
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> cc = CollisionChecker(World(Bounds(0, 0, 9, 9), ()), vehicle("car"))
        >>> ScreenedChecker(cc).raster_screen().field is cc.field
        True
        """
        return self._screen

    def _poses(self, block: FloatArray) -> FloatArray:
        c, n = block.shape[0], block.shape[1]
        cfg = block[..., : self.n_config]
        if self._at_state:
            return np.ascontiguousarray(cfg[..., :3]).reshape(c, n, 1, 3)
        poses = np.asarray(self._screen.vehicle.body_poses(cfg.reshape(c * n, -1)), dtype=float)
        return np.ascontiguousarray(poses.reshape(c, n, -1, 3))

    def _fcl(self, poses: FloatArray, mask: NDArray[np.int64],
             row: NDArray[np.intp]) -> NDArray[np.bool_]:
        """FCL for the undecided bodies (bits of ``mask``) of states placed at ``poses``
        ``(K, nbp, 3)``, body rectangles placed as the checker places them.  ``row`` (sorted,
        steps in order within a row) names each state's row: after a row's first colliding
        state the rest of that row is not asked (``False``)."""
        sc = self._screen
        b = self._bodies
        yaw = poses[..., 2]
        c, s = np.cos(yaw), np.sin(yaw)
        X = poses[..., 0] - sc.ref[0] + c * b[:, 0] - s * b[:, 1]
        Y = poses[..., 1] - sc.ref[1] + s * b[:, 0] + c * b[:, 1]
        yaws = np.broadcast_to(yaw, X.shape)
        xs, ys, ws, bits = X.tolist(), Y.tolist(), yaws.tolist(), mask.tolist()
        rows = row.tolist()
        res = np.ones(len(xs), dtype=bool)
        model = sc.model
        queries = 0
        dead = -1
        for i in range(len(xs)):
            if rows[i] == dead:
                res[i] = False
                continue
            m = bits[i]
            for k in range(len(xs[i])):
                if m >> k & 1:
                    queries += 1
                    if model.collides(k, xs[i][k], ys[i][k], ws[i][k]):
                        res[i] = False
                        dead = rows[i]
                        break
        sc.stats.fcl_queries += queries
        return res

    def _verdicts(self, poses: FloatArray,
                  live: ArrayLike) -> tuple[NDArray[np.int8], NDArray[np.int64]]:
        c, n = poses.shape[0], poses.shape[1]
        out = np.empty((c, n), dtype=np.int8)
        mask = np.zeros((c, n), dtype=np.int64)
        g = self._triangles
        _screen_rows(poses, np.ascontiguousarray(live, dtype=np.int64), self._geo, self._bodies,
                     self._body_cov, self._cov_disc, self._cov_sc, self._disc, self._table,
                     g.tri, g.geo, g.start, g.ids, out, mask)
        return out, mask

    def verdicts(self, block: ArrayLike,
                 live: ArrayLike) -> tuple[NDArray[np.int8], NDArray[np.int64]]:
        """The compiled screen alone (no FCL, no counters) on states ``block`` ``(c, N, n)``:
        ``verdicts[j, i]`` (``FREE``, ``DOUBT``, ``INVALID``, ``OUTSIDE``, or ``SKIPPED`` after
        row ``i``'s first invalid step and from ``live[i]`` on) and per state the bit mask of
        the bodies left to FCL.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> cc = CollisionChecker(World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)),
        ...                       vehicle("car"))
        >>> v, mask = ScreenedChecker(cc).verdicts([[[2.0, 5.0, 0.0], [8.0, 2.0, 0.0]]], [1, 1])
        >>> v.tolist(), mask.tolist()
        ([[1, -1]], [[0, 0]])
        """
        return self._verdicts(self._poses(np.asarray(block, dtype=float)), live)

    def rows(self, block: FloatArray, live: NDArray[np.int64]) -> NDArray[np.bool_]:
        """``ok[j, i]`` for the states ``block`` ``(c, N, n)``: exact for every step up to row
        ``i``'s first invalid one, ``False`` after it; steps ``j >= live[i]`` are not asked.

        Examples
        --------
        >>> import numpy as np, shapely
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> cc = CollisionChecker(World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)),
        ...                       vehicle("car"))
        >>> block = np.array([[[2.0, 5.0, 0.0], [5.0, 2.0, 0.0]],
        ...                   [[3.0, 5.0, 0.0], [8.0, 2.0, 0.0]]])   # (2 steps, 2 rows, 3)
        >>> ScreenedChecker(cc).rows(block, np.array([2, 2])).tolist()
        [[True, True], [True, False]]
        """
        poses = self._poses(block)
        out, mask = self._verdicts(poses, live)
        self.settle(out, mask, poses)
        return np.asarray(out == FREE)

    def settle(self, out: NDArray[np.int8], mask: NDArray[np.int64],
               poses: FloatArray) -> None:
        """Count the compiled screen's verdicts ``out`` ``(c, N)`` in the checker's stats and
        replace each ``DOUBT`` by FCL's answer (``FREE`` or ``INVALID``; a row's doubts after
        its first FCL collision are ``INVALID`` unasked), in place.  ``poses`` ``(c, N, nbp,
        3)`` are the states' body poses and ``mask`` the bodies left open (as from
        :meth:`verdicts`).

        Examples
        --------
        >>> import numpy as np, shapely
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> cc = CollisionChecker(World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)),
        ...                       vehicle("car"))
        >>> fast = ScreenedChecker(cc, separation=False)
        >>> block = np.array([[[2.0, 5.0, 0.0], [5.3, 2.0, 0.0]]])  # the second one doubtful
        >>> v, mask = fast.verdicts(block, [1, 1])
        >>> v.tolist(), fast.settle(v, mask, block.reshape(1, 2, 1, 3)), v.tolist()
        ([[1, 0]], None, [[1, 1]])
        """
        st = self._screen.stats
        counts = np.bincount((out + 3).ravel(), minlength=5)  # OUTSIDE .. FREE
        n_doubt = int(counts[DOUBT + 3])
        st.states_checked += int(counts.sum() - counts[SKIPPED + 3])
        st.bounds_rejected += int(counts[OUTSIDE + 3])
        st.prefilter_collision += int(counts[INVALID + 3])
        st.prefilter_free += int(counts[FREE + 3])
        if n_doubt:
            i, j = np.nonzero((out == DOUBT).T)  # by row, then step
            ok = self._fcl(poses[j, i], mask[j, i], i)
            st.fcl_states += n_doubt
            out[j, i] = np.where(ok, FREE, INVALID)

    @property
    def places_at_state(self) -> bool:
        """Whether the vehicle is one body placed at the state itself (a car): its pose is
        the state's ``x, y, yaw``, with no ``body_poses`` call.

        Examples
        --------
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> ScreenedChecker(CollisionChecker(World(Bounds(0, 0, 9, 9)), vehicle("car"))
        ...                 ).places_at_state
        True
        """
        return self._at_state and len(self._bodies) == 1

    def kernel_arrays(self) -> tuple[FloatArray, FloatArray, NDArray[np.int64],
                                     NDArray[np.int64], FloatArray, FloatArray,
                                     NDArray[np.float32], FloatArray, FloatArray,
                                     NDArray[np.int64], NDArray[np.int64]]:
        """The arrays the compiled screen reads, in the order of the state verdict's
        arguments after the mask scratch (for kernels that screen as they integrate,
        :mod:`nhplan.dynamics.fused`); read only.

        Examples
        --------
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> arrays = ScreenedChecker(CollisionChecker(World(Bounds(0, 0, 9, 9)),
        ...                                          vehicle("car"))).kernel_arrays()
        >>> len(arrays), arrays[6].dtype.name
        (11, 'float32')
        """
        g = self._triangles
        return (self._geo, self._bodies, self._body_cov, self._cov_disc, self._cov_sc,
                self._disc, self._table, g.tri, g.geo, g.start, g.ids)

    def is_valid(self, states: ArrayLike) -> NDArray[np.bool_]:
        """``bool[K]`` for configurations ``(K, n_config)``: the wrapped checker's answers.

        Examples
        --------
        >>> import numpy as np
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> cc = CollisionChecker(World(Bounds(0, 0, 9, 9), ()), vehicle("car"))
        >>> ScreenedChecker(cc).is_valid(np.array([[4.0, 4.0, 0.0], [0.0, 0.0, 0.0]])).tolist()
        [True, False]
        """
        arr = np.asarray(states, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != self.n_config or not np.all(np.isfinite(arr)):
            return np.asarray(self.checker.is_valid(arr), dtype=bool)  # its own error
        return self.rows(arr[None, :, :], np.ones(len(arr), dtype=np.int64))[0]

    def clearance(self, states: ArrayLike) -> FloatArray:
        """The wrapped checker's clearance (m) of each state (no screening: distances).

        Examples
        --------
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> cc = CollisionChecker(World(Bounds(0, 0, 9, 9), ()), vehicle("car"))
        >>> ScreenedChecker(cc).clearance([[4.0, 4.0, 0.0]]).round(2).tolist()
        [1.35]
        """
        return np.asarray(self.checker.clearance(states), dtype=float)

    def is_state_valid(self, state: ArrayLike) -> bool:
        """One state, through the wrapped checker's scalar path when it has one.

        Examples
        --------
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> cc = CollisionChecker(World(Bounds(0, 0, 9, 9), ()), vehicle("car"))
        >>> ScreenedChecker(cc).is_state_valid((4.0, 4.0, 0.0))
        True
        """
        single = getattr(self.checker, "is_state_valid", None)
        if single is not None:
            return bool(single(state))
        return bool(self.is_valid(np.asarray(state, dtype=float).reshape(1, -1))[0])


def screened(checker: object, n_config: int = 3) -> ScreenedChecker | None:
    """``checker`` itself when it is a :class:`ScreenedChecker`, its screened version when it
    offers a raster screen, else None.

    Examples
    --------
    >>> from nhplan import Bounds, CollisionChecker, World, vehicle
    >>> world = World(Bounds(0, 0, 9, 9), ())
    >>> fast = screened(CollisionChecker(world, vehicle("car")))
    >>> type(fast).__name__, screened(fast) is fast
    ('ScreenedChecker', True)
    >>> print(screened(CollisionChecker(world, vehicle("car"), prefilter=False)))
    None
    """
    if isinstance(checker, ScreenedChecker):
        return checker
    get = getattr(checker, "raster_screen", None)
    if get is None or get() is None:
        return None
    return ScreenedChecker(checker, n_config)  # type: ignore[arg-type]
