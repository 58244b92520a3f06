"""The Hybrid A* search core: batched motion checks and the open/closed-list search.

See :mod:`nhplan.planning.hybrid.solver` for the method, the costs and the margin derivation.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from dataclasses import field as dc_field
from functools import partial
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from nhplan.metrics import SteeringPath
from nhplan.planning.backend import ValidityChecker
from nhplan.planning.hybrid.config import HybridAStarConfig
from nhplan.planning.hybrid.heuristics import DistanceField, Heuristic
from nhplan.planning.hybrid.path import arc_piece, steering_piece
from nhplan.planning.hybrid.primitives import make_primitives, place
from nhplan.trajectory import Trajectory
from nhplan.world import World

__all__ = ["OUTPUT_STEP", "Motions", "Search", "pop_open", "search_path"]

FloatArray = NDArray[np.float64]


@dataclass
class Motions:
    """What a search needs from its caller: checkers, steering, and the target (local frame).

    ``checker_coarse``/``checker_fine`` are ``nhplan.CollisionChecker`` objects inflated by
    :func:`nhplan.collision.rectangle_motion_margin` for ``ds``/``ds_fine``; ``steer(q0, q1)``
    returns the exact RS curve.

    Examples
    --------
    >>> import numpy as np, shapely, nhplan
    >>> from nhplan import Bounds, CollisionChecker, World, vehicle
    >>> from nhplan.collision import motion_margin
    >>> from nhplan.planning.hybrid.heuristics import distance_field
    >>> world, car = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)), vehicle("car")
    >>> r = car.min_turning_radius
    >>> cc = CollisionChecker(world, car, margin=motion_margin(car, 0.5))  # one check level
    >>> m = Motions(world, cc, cc, 0.5, 0.5, r, distance_field(world, (15.0, 7.0), 0.9, 0.25),
    ...             lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), r))
    >>> m.ds, m.stats
    (0.5, {})
    """

    world: World
    checker_coarse: ValidityChecker
    checker_fine: ValidityChecker
    ds: float
    ds_fine: float
    r_min: float
    field: DistanceField
    steer: Callable[[FloatArray, FloatArray], SteeringPath | None]
    stats: dict[str, Any] = dc_field(default_factory=dict)
    checker_exact: ValidityChecker | None = None  # proves poses invalid (the fine one)

    def count(self, key: str, n: int = 1) -> None:
        """Add ``n`` to the counter ``stats[key]`` (reported in the outcome's stats).

        Examples
        --------
        >>> import numpy as np, shapely, nhplan
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> from nhplan.collision import motion_margin
        >>> from nhplan.planning.hybrid.heuristics import distance_field
        >>> world, car = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)), vehicle("car")
        >>> r = car.min_turning_radius
        >>> cc = CollisionChecker(world, car, margin=motion_margin(car, 0.5))  # one check level
        >>> m = Motions(world, cc, cc, 0.5, 0.5, r, distance_field(world, (15.0, 7.0), 0.9, 0.25),
        ...             lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), r))
        >>> m.count("tries"); m.count("tries", 2)
        >>> m.stats
        {'tries': 3}
        """
        self.stats[key] = self.stats.get(key, 0) + n

    def blocked(self, xy: FloatArray) -> NDArray[np.bool_]:
        """Rear-axle positions that are certainly in collision (the field's blocked cells).

        Examples
        --------
        >>> import numpy as np, shapely, nhplan
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> from nhplan.collision import motion_margin
        >>> from nhplan.planning.hybrid.heuristics import distance_field
        >>> world, car = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)), vehicle("car")
        >>> r = car.min_turning_radius
        >>> cc = CollisionChecker(world, car, margin=motion_margin(car, 0.5))  # one check level
        >>> m = Motions(world, cc, cc, 0.5, 0.5, r, distance_field(world, (15.0, 7.0), 0.9, 0.25),
        ...             lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), r))
        >>> m.blocked(np.array([[2.0, 5.0], [10.0, 2.0], [-1.0, 5.0]])).tolist()  # free, in, out
        [False, True, True]
        """
        return self.field.blocked(xy)

    def valid_groups(
        self,
        coarse: FloatArray,
        groups: NDArray[np.intp],
        n: int,
        fine: Callable[[NDArray[np.bool_]], tuple[FloatArray, NDArray[np.intp]]],
        *,
        prefixes: bool | NDArray[np.bool_] = False,
    ) -> tuple[NDArray[np.bool_], NDArray[np.intp], NDArray[np.bool_]]:
        """Validity of ``n`` motions from their check poses, one checker call per level.

        ``coarse`` holds the coarse check poses of all motions (``groups`` says which motion each
        belongs to, in order along the motion).  Motions that fail it get a fine check:
        ``fine(mask)`` returns the fine check poses and groups of the motions in ``mask``.
        Returns whether each motion is wholly valid and, for the fine-checked ones (all failing
        ones when ``prefixes``, else only those not already certainly blocked), how many of its
        leading fine poses are valid (-1 for motions not fine-checked), and whether each passed
        the coarse check (then all its poses are clear by the coarse margin).

        Soundness: the interval between two check poses is covered only if *both* are clear by
        that level's margin, so the first pose of every motion must be among its check poses at
        that level or be known to be clear by that margin (the caller's job).

        Examples
        --------
        Two straight motions, the second into the obstacle; its fine check (here the same
        poses) says how many leading poses are free:

        >>> import numpy as np, shapely, nhplan
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> from nhplan.collision import motion_margin
        >>> from nhplan.planning.hybrid.heuristics import distance_field
        >>> world, car = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)), vehicle("car")
        >>> r = car.min_turning_radius
        >>> cc = CollisionChecker(world, car, margin=motion_margin(car, 0.5))  # one check level
        >>> m = Motions(world, cc, cc, 0.5, 0.5, r, distance_field(world, (15.0, 7.0), 0.9, 0.25),
        ...             lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), r))
        >>> from nhplan.planning.hybrid.primitives import arc_poses
        >>> a = arc_poses(np.array([2.0, 7.0, 0.0]), 0.0, 3.0, 0.5)
        >>> b = arc_poses(np.array([2.0, 2.0, 0.0]), 0.0, 6.0, 0.5)
        >>> coarse, groups = np.vstack([a, b]), np.repeat([0, 1], [len(a), len(b)])
        >>> def fine(mask):
        ...     rows = mask[groups]
        ...     return coarse[rows], groups[rows]
        >>> ok, prefix, coarse_ok = m.valid_groups(coarse, groups, 2, fine, prefixes=True)
        >>> ok.tolist(), prefix.tolist(), coarse_ok.tolist()
        ([True, False], [-1, 6], [True, False])
        """
        nc = np.bincount(groups, minlength=n)
        clocal = np.arange(len(groups)) - (np.cumsum(nc) - nc)[groups]
        hard = self.blocked(coarse[:, :2])  # poses certainly in collision
        sure_bad = np.zeros(n, dtype=bool)
        sure_bad[groups[hard]] = True
        bad = sure_bad.copy()
        rows = np.flatnonzero(~sure_bad[groups])
        if len(rows):
            v = np.asarray(self.checker_coarse.is_valid(coarse[rows]), dtype=bool)
            self.count("checker_calls")
            self.count("states_checked", len(rows))
            failed = rows[~v]
            bad[groups[failed]] = True
            if len(failed) and self.checker_exact is not None:
                # Coarse failures that fail the fine margin too: the fine check would fail at
                # or near them, so it can skip those motions (or stop just past that pose).
                h = ~np.asarray(self.checker_exact.is_valid(coarse[failed]), dtype=bool)
                self.count("checker_calls")
                self.count("states_checked", len(failed))
                hard[failed[h]] = True
                sure_bad[groups[failed[h]]] = True
        first_hard = nc.copy()
        np.minimum.at(first_hard, groups[hard], clocal[hard])
        pmask = np.broadcast_to(np.asarray(prefixes, dtype=bool), (n,))
        retry = bad & (pmask | ~sure_bad)
        ok = ~bad
        coarse_ok = ok.copy()
        prefix = np.full(n, -1, dtype=np.intp)
        if retry.any():
            fp, fg = fine(retry)
            nf = np.bincount(fg, minlength=n)
            flocal = np.arange(len(fg)) - (np.cumsum(nf) - nf)[fg]
            # Fine-check a truncatable motion only up to its first certain collision: a prefix
            # is all it needs.  Others are checked whole.
            keep = ~pmask[fg] | ((flocal + 1) * nc[fg] <= (first_hard[fg] + 1) * nf[fg])
            v = keep & ~self.blocked(fp[:, :2])
            idx = np.flatnonzero(v)
            if len(idx):
                v[idx] = np.asarray(self.checker_fine.is_valid(fp[idx]), dtype=bool)
                self.count("checker_calls")
                self.count("states_checked", len(idx))
            first_f = nf.copy()
            stop = ~v
            np.minimum.at(first_f, fg[stop], flocal[stop])
            prefix[retry] = first_f[retry]
            ok |= retry & (first_f == nf)
        return ok, prefix, coarse_ok

    def valid_curve(self, path: SteeringPath) -> bool:
        """Whether an exact steering curve (``SteeringPath``) is free, checked in one batch.

        Examples
        --------
        >>> import numpy as np, shapely, nhplan
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> from nhplan.collision import motion_margin
        >>> from nhplan.planning.hybrid.heuristics import distance_field
        >>> world, car = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)), vehicle("car")
        >>> r = car.min_turning_radius
        >>> cc = CollisionChecker(world, car, margin=motion_margin(car, 0.5))  # one check level
        >>> m = Motions(world, cc, cc, 0.5, 0.5, r, distance_field(world, (15.0, 7.0), 0.9, 0.25),
        ...             lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), r))
        >>> m.valid_curve(m.steer(np.array([2.0, 7.0, 0.0]), np.array([15.0, 7.0, 0.0])))
        True
        >>> m.valid_curve(m.steer(np.array([2.0, 2.0, 0.0]), np.array([15.0, 2.0, 0.0])))
        False
        """
        coarse, _ = path.sample(self.ds)
        coarse = np.asarray(coarse, dtype=float)

        def fine(_: NDArray[np.bool_]) -> tuple[FloatArray, NDArray[np.intp]]:
            p = np.asarray(path.sample(self.ds_fine)[0], dtype=float)
            return p, np.zeros(len(p), dtype=np.intp)

        self.count("curves_checked")
        # The curve's samples include both its end poses, so every interval is covered.
        return bool(self.valid_groups(coarse, np.zeros(len(coarse), np.intp), 1, fine)[0][0])


def _curve_poses(curve: SteeringPath, step: float) -> FloatArray:
    return np.asarray(curve.sample(step)[0], dtype=float)


def _placed(q: FloatArray, offsets: FloatArray) -> FloatArray:
    return place(q, offsets)[0]


class _PrimSet:
    """Primitives of one length, stacked for vectorized placement."""

    def __init__(
        self, r_min: float, length: float, ds: float, ds_fine: float, n_steer: int, straight: float
    ) -> None:
        coarse = make_primitives(r_min, length, ds, n_steer, straight)
        fine = make_primitives(r_min, length, ds_fine, n_steer, straight)
        self.n = len(coarse)
        self.kappa = [p.kappa for p in coarse]
        self.length = [p.length for p in coarse]
        self.gear = [p.gear for p in coarse]
        self.steer = [p.steer for p in coarse]
        self.end = np.array([p.check_offsets[-1] for p in coarse])
        self.c_off = [p.check_offsets for p in coarse]
        self.f_off = [p.check_offsets for p in fine]
        # All coarse offsets stacked, so one transform places every primitive of a node.
        self.c_all = np.concatenate(self.c_off)
        stops = np.cumsum([len(c) for c in self.c_off])
        self.c_slices = list(zip((stops - np.diff(stops, prepend=0)).tolist(), stops.tolist(),
                                 strict=True))
        self.end_rows = (stops - 1).tolist()


def pop_open(heap: list[tuple[float, int, int]], closed: set[int], key_of: Callable[[int], int],
             size: int) -> list[tuple[int, int]]:
    """Up to ``size`` ``(node, cell key)`` pairs off ``heap`` (``(f, tie, node)`` entries),
    best first, skipping nodes whose lattice cell is closed and closing the cells taken.

    Examples
    --------
    >>> heap = [(1.0, 0, 0), (2.0, 1, 1), (3.0, 2, 2)]
    >>> closed = {10}
    >>> pop_open(heap, closed, lambda n: 10 + n, 2), sorted(closed), heap
    ([(1, 11), (2, 12)], [10, 11, 12], [])
    """
    batch: list[tuple[int, int]] = []
    while heap and len(batch) < size:
        _, _, nid = heapq.heappop(heap)
        key = key_of(nid)
        if key in closed:
            continue
        closed.add(key)
        batch.append((nid, key))
    return batch


class Search:
    """One Hybrid A* search from ``source`` to ``target`` (local frame).

    ``penalized_gear`` is the gear (in the search's own direction) whose length costs
    ``reverse_factor``: -1 when searching from the start, +1 when searching from the goal
    (the path is reversed afterwards, so search-forward is reverse driving).

    Examples
    --------
    From below the obstacle's height to a pose past it, from the start:

    >>> import numpy as np, shapely, nhplan
    >>> from nhplan import Bounds, CollisionChecker, World, vehicle
    >>> from nhplan.collision import motion_margin
    >>> from nhplan.planning.hybrid.heuristics import distance_field
    >>> world, car = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)), vehicle("car")
    >>> r = car.min_turning_radius
    >>> cc = CollisionChecker(world, car, margin=motion_margin(car, 0.5))  # one check level
    >>> m = Motions(world, cc, cc, 0.5, 0.5, r, distance_field(world, (15.0, 7.0), 0.9, 0.25),
    ...             lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), r))
    >>> import time
    >>> from nhplan.planning.hybrid.config import HybridAStarConfig
    >>> from nhplan.planning.hybrid.heuristics import Heuristic
    >>> from nhplan.metrics import reeds_shepp_distance
    >>> target = np.array([15.0, 7.0, 0.0])
    >>> h = Heuristic(m.field, target, r, reeds_shepp_distance)
    >>> search = Search(m, HybridAStarConfig(), np.array([2.0, 2.0, 0.0]), target, h, -1,
    ...                 cc.clearance)
    >>> pieces = search.run(time.perf_counter() + 5.0)
    >>> search.ended, len(pieces) > 1
    ('found', True)
    """

    def __init__(
        self,
        m: Motions,
        cfg: HybridAStarConfig,
        source: FloatArray,
        target: FloatArray,
        heuristic: Heuristic,
        penalized_gear: int,
        clearances: Callable[[FloatArray], FloatArray],
    ) -> None:
        self.m, self.cfg = m, cfg
        self.source = np.asarray(source, dtype=float)
        self.target = np.asarray(target, dtype=float)
        self.h = heuristic
        self.pen = penalized_gear
        self.clearances = clearances
        # Straight moves must leave a coarse cell (diagonal 1.42 res); with fine cells and
        # truncation they may be short.
        straight = 0.0 if cfg.fine_clearance > 0 else 1.5 * cfg.xy_resolution
        self.sets = [
            _PrimSet(m.r_min, L, m.ds, m.ds_fine, cfg.n_steer, straight) for L in cfg.lengths
        ]
        b = m.world.bounds
        self.res = cfg.xy_resolution
        self.x0, self.y0 = b.xmin, b.ymin
        self.ny_fine = math.ceil(b.height / cfg.fine_xy_resolution) + 2
        self.expansions = 0
        self.vertices = 0
        #: How the search ended: "found", "exhausted" (open list empty), "unreachable" (the
        #: heuristic proves the target unreachable), "budget" (max_expansions) or "time".
        self.ended = "running"
        self.tree: list[tuple[float, float, float, float]] = []

    def _keys(self, q: FloatArray) -> list[int]:
        """Cell keys: coarse cells, or fine cells where the rear axle is near obstacles."""
        cfg = self.cfg
        tight = self.m.field.cell_clearance(q[:, :2]) < cfg.fine_clearance
        res = np.where(tight, cfg.fine_xy_resolution, self.res)
        bins = np.where(tight, cfg.fine_yaw_bins, cfg.yaw_bins)
        ix = np.floor((q[:, 0] - self.x0) / res).astype(np.int64)
        iy = np.floor((q[:, 1] - self.y0) / res).astype(np.int64)
        it = np.floor((q[:, 2] + math.pi) / (2 * math.pi) * bins).astype(np.int64) % bins
        key = ((ix * self.ny_fine + iy) * bins + it) * 2 + tight
        return cast(list[int], key.tolist())

    def _pick_set(self, c: float) -> _PrimSet:
        """The primitives for a node of clearance ``c``: the longest length within budget."""
        lengths = self.cfg.lengths
        budget = self.cfg.length_clearance_factor * c + lengths[0]
        k = 0
        for idx, L in enumerate(lengths):
            if budget >= L:
                k = idx
        return self.sets[k]

    def run(self, deadline: float) -> list[Trajectory] | None:
        """Search until the analytic expansion succeeds (pieces in search order), the open list
        empties, ``max_expansions`` or ``deadline`` (``time.perf_counter``) is reached.

        The ``batch`` best open nodes are expanded together: their primitives and analytic
        curves are checked in one checker call per check level, which is what a Python search
        pays most for (each call has a fixed cost).

        Examples
        --------
        >>> import numpy as np, shapely, nhplan
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> from nhplan.collision import motion_margin
        >>> from nhplan.planning.hybrid.heuristics import distance_field
        >>> world, car = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),)), vehicle("car")
        >>> r = car.min_turning_radius
        >>> cc = CollisionChecker(world, car, margin=motion_margin(car, 0.5))  # one check level
        >>> m = Motions(world, cc, cc, 0.5, 0.5, r, distance_field(world, (15.0, 7.0), 0.9, 0.25),
        ...             lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), r))
        >>> import time
        >>> from nhplan.planning.hybrid.config import HybridAStarConfig
        >>> from nhplan.planning.hybrid.heuristics import Heuristic
        >>> from nhplan.metrics import reeds_shepp_distance
        >>> target = np.array([15.0, 7.0, 0.0])
        >>> h = Heuristic(m.field, target, r, reeds_shepp_distance)
        >>> search = Search(m, HybridAStarConfig(), np.array([2.0, 2.0, 0.0]), target, h, -1,
        ...                 cc.clearance)
        >>> pieces = search.run(time.perf_counter() + 5.0)
        >>> path = search_path(pieces, reverse=False)
        >>> search.ended, path.states[0].tolist(), path.states[-1].round(9).tolist()
        ('found', [2.0, 2.0, 0.0], [15.0, 7.0, 0.0])
        """
        cfg, m = self.cfg, self.m
        poses: list[FloatArray] = [self.source]
        g: list[float] = [0.0]
        parent: list[int] = [-1]
        motion: list[tuple[float, float]] = [(0.0, 0.0)]
        gear: list[int] = [0]
        steer: list[int] = [0]
        # Whether a node's pose is known clear by the coarse margin (else its motions' coarse
        # checks start with the node's own pose; every node is clear by the fine margin).
        cclear: list[bool] = [False]
        h0 = float(self.h(self.source[None])[0])
        if not math.isfinite(h0):
            self.ended = "unreachable"
            return None
        best_g: dict[int, float] = {self._keys(self.source[None])[0]: 0.0}
        closed: set[int] = set()
        heap: list[tuple[float, int, int]] = [(cfg.weight * h0, 0, 0)]
        hval: list[float] = [h0]
        counter = 1
        w = cfg.weight
        need_clear = len(cfg.lengths) > 1 or cfg.analytic_clearance > 0
        while heap:
            batch = pop_open(heap, closed, lambda nid: self._keys(poses[nid][None])[0],
                             cfg.batch)
            if not batch:
                break
            self.expansions += len(batch)
            if self.expansions > cfg.max_expansions:
                self.ended = "budget"
                return None
            if time.perf_counter() > deadline:
                self.ended = "time"
                return None
            qs = np.array([poses[nid] for nid, _ in batch])
            clear = self.clearances(qs) if need_clear else np.zeros(len(batch))
            # Groups of check poses: primitives (truncatable) and analytic curves (all or none).
            coarse: list[FloatArray] = []
            fine_of: list[Callable[[], FloatArray]] = []
            truncatable: list[bool] = []
            meta: list[tuple[int, int, Any]] = []  # (batch index, primitive or -1, set or curve)
            for bi, (nid, key) in enumerate(batch):
                q = qs[bi]
                c = float(clear[bi])
                near = hval[nid] < cfg.analytic_near and c >= cfg.analytic_clearance
                if near or (self.expansions - len(batch) + bi) % cfg.analytic_every == 0:
                    rs = m.steer(q, self.target)
                    m.count("analytic_tries")
                    if rs is not None:
                        coarse.append(np.asarray(rs.sample(m.ds)[0], dtype=float))
                        fine_of.append(partial(_curve_poses, rs, m.ds_fine))
                        truncatable.append(False)
                        meta.append((bi, -1, rs))
                ps = self._pick_set(c)
                allc = place(q, ps.c_all)[0]
                keys = self._keys(allc[ps.end_rows])
                for k in range(ps.n):
                    if keys[k] in closed or keys[k] == key:
                        continue
                    a, b = ps.c_slices[k]
                    coarse.append(allc[a:b] if cclear[nid] else np.vstack([q, allc[a:b]]))
                    fine_of.append(partial(_placed, q, ps.f_off[k]))
                    truncatable.append(True)
                    meta.append((bi, k, ps))
            if not meta:
                continue
            n = len(meta)
            counts = [len(cp) for cp in coarse]
            grp = np.repeat(np.arange(n), counts)

            def fine(
                mask: NDArray[np.bool_], fine_of: list[Callable[[], FloatArray]] = fine_of
            ) -> tuple[FloatArray, NDArray[np.intp]]:
                sel = np.flatnonzero(mask)
                parts = [fine_of[i]() for i in sel]
                return np.concatenate(parts), np.repeat(sel, [len(p_) for p_ in parts])

            ok, prefix, coarse_ok = m.valid_groups(
                np.concatenate(coarse), grp, n, fine, prefixes=np.array(truncatable)
            )
            # A free analytic curve ends the search (the best-ranked node of the batch wins).
            for i, (bi, k, obj) in enumerate(meta):
                if k < 0 and ok[i]:
                    m.count("curves_valid")
                    self.ended = "found"
                    return self._pieces(batch[bi][0], poses, parent, motion, obj)
            kids: list[tuple[int, int, _PrimSet, FloatArray, float, bool]] = []
            for i, (bi, k, obj) in enumerate(meta):
                if k < 0:
                    continue
                ps = obj
                if ok[i]:
                    end = place(qs[bi], ps.end[k : k + 1])[0][0]
                    kids.append((bi, k, ps, end, ps.length[k], bool(coarse_ok[i])))
                elif prefix[i] > 0:
                    nf = len(ps.f_off[k])
                    Lk = ps.length[k] * prefix[i] / nf
                    if abs(Lk) >= cfg.min_length:
                        end = place(qs[bi], ps.f_off[k][prefix[i] - 1 : prefix[i]])[0][0]
                        kids.append((bi, k, ps, end, Lk, False))
            m.count("children_tried", sum(1 for x in meta if x[1] >= 0))
            m.count("children_valid", len(kids))
            if not kids:
                continue
            kid_poses = np.array([kd[3] for kd in kids])
            kid_keys = self._keys(kid_poses)
            hs = self.h(kid_poses).tolist()
            for (bi, k, ps, end, L, cc), ck, hk in zip(kids, kid_keys, hs, strict=True):
                nid, key = batch[bi]
                if not math.isfinite(hk):
                    m.count("pruned_heuristic")
                    continue
                if ck == key or ck in closed:
                    m.count("pruned_closed")
                    continue
                cost = abs(L) * (cfg.reverse_factor if ps.gear[k] == self.pen else 1.0)
                if gear[nid] != 0 and ps.gear[k] != gear[nid]:
                    cost += cfg.gear_cost
                cost += cfg.steer_cost * abs(ps.steer[k] - steer[nid])
                gc = g[nid] + cost
                if gc >= best_g.get(ck, math.inf):
                    m.count("pruned_cost")
                    continue
                best_g[ck] = gc
                cid = len(poses)
                self.vertices = cid + 1
                poses.append(end)
                g.append(gc)
                parent.append(nid)
                motion.append((ps.kappa[k], L))
                gear.append(ps.gear[k])
                steer.append(ps.steer[k])
                cclear.append(cc)
                hval.append(hk)
                heapq.heappush(heap, (gc + w * hk, counter, cid))
                counter += 1
                q = qs[bi]
                self.tree.append((q[0], q[1], end[0], end[1]))
        self.ended = "exhausted"
        return None

    def _pieces(
        self,
        nid: int,
        poses: list[FloatArray],
        parent: list[int],
        motion: list[tuple[float, float]],
        rs: SteeringPath,
    ) -> list[Trajectory]:
        chain = []
        while parent[nid] >= 0:
            chain.append(nid)
            nid = parent[nid]
        out = []
        for c in reversed(chain):
            kappa, L = motion[c]
            out.append(arc_piece(poses[parent[c]], kappa, L, OUTPUT_STEP))
        out.append(steering_piece(rs, OUTPUT_STEP))
        return out


#: Spacing (m) of the returned states along the exact curves.
OUTPUT_STEP = 0.05


def search_path(pieces: list[Trajectory], reverse: bool) -> Trajectory:
    """Join search-order pieces into one path from the start (reversing a goal-rooted search).

    Examples
    --------
    A search rooted at the goal ``(3, 0, 0)`` found the pieces from there back to the start:

    >>> from nhplan.planning.hybrid.path import arc_piece
    >>> pieces = [arc_piece(np.array([3.0, 0.0, 0.0]), 0.0, -2.0, 0.05),
    ...           arc_piece(np.array([1.0, 0.0, 0.0]), 0.0, -1.0, 0.05)]
    >>> path = search_path(pieces, reverse=True)
    >>> path.states[0].tolist(), path.states[-1].tolist(), path.length
    ([0.0, 0.0, 0.0], [3.0, 0.0, 0.0], 3.0)
    """
    if reverse:
        return Trajectory.join([p.reversed() for p in reversed(pieces)])
    return Trajectory.join(pieces)
