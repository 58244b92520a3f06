"""The Hybrid A* search core: batched motion checks and the open/closed-list search.

See :mod:`nhplan.planning.hybrid_astar` for the method, the costs and the margin derivation.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import NDArray

from nhplan.planning.heuristics import DistanceField, Heuristic
from nhplan.planning.hybrid_path import Piece, arc_piece, join, steering_piece
from nhplan.planning.primitives import make_primitives, place
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.planning.hybrid_astar import HybridAStarConfig

__all__ = ["OUTPUT_STEP", "Motions", "Search", "search_path"]

FloatArray = NDArray[np.float64]


@dataclass
class Motions:
    """What a search needs from its caller: checkers, steering, and the target (local frame).

    ``checker_coarse``/``checker_fine`` are ``nhplan.CollisionChecker`` objects inflated by
    :func:`swept_margin` for ``ds``/``ds_fine``; ``steer(q0, q1)`` returns the exact RS curve.
    """

    world: World
    checker_coarse: Any
    checker_fine: Any
    ds: float
    ds_fine: float
    r_min: float
    field: DistanceField
    steer: Callable[[FloatArray, FloatArray], Any]
    stats: dict[str, Any] = dc_field(default_factory=dict)
    checker_exact: Any = None  # a checker that proves poses invalid (the fine one)

    def count(self, key: str, n: int = 1) -> None:
        self.stats[key] = self.stats.get(key, 0) + n

    def blocked(self, xy: FloatArray) -> NDArray[np.bool_]:
        """Rear-axle positions that are certainly in collision (the field's blocked cells)."""
        f = self.field
        j = np.floor((xy[:, 0] - f.origin[0]) / f.resolution).astype(np.int64)
        i = np.floor((xy[:, 1] - f.origin[1]) / f.resolution).astype(np.int64)
        rows, cols = f.free.shape
        out = (i < 0) | (i >= rows) | (j < 0) | (j >= cols)
        ins = ~out
        out[ins] = ~f.free[i[ins], j[ins]]
        return out

    def valid_groups(
        self,
        coarse: FloatArray,
        groups: NDArray[np.intp],
        n: int,
        fine: Callable[[NDArray[np.bool_]], tuple[FloatArray, NDArray[np.intp]]],
        *,
        prefixes: bool = False,
    ) -> tuple[NDArray[np.bool_], NDArray[np.intp]]:
        """Validity of ``n`` motions from their check poses, one checker call per level.

        ``coarse`` holds the coarse check poses of all motions (``groups`` says which motion each
        belongs to, in order along the motion).  Motions that fail it get a fine check:
        ``fine(mask)`` returns the fine check poses and groups of the motions in ``mask``.
        Returns whether each motion is wholly valid and, for the fine-checked ones (all failing
        ones when ``prefixes``, else only those not already certainly blocked), how many of its
        leading fine poses are valid (-1 for motions not fine-checked).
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
        retry = bad if prefixes else bad & ~sure_bad
        ok = ~bad
        prefix = np.full(n, -1, dtype=np.intp)
        if retry.any():
            fp, fg = fine(retry)
            nf = np.bincount(fg, minlength=n)
            flocal = np.arange(len(fg)) - (np.cumsum(nf) - nf)[fg]
            if prefixes:
                # Fine-check a motion only up to its first certain collision: a prefix is all
                # a truncated motion needs.
                keep = (flocal + 1) * nc[fg] <= (first_hard[fg] + 1) * nf[fg]
            else:
                keep = np.ones(len(fg), dtype=bool)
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
        return ok, prefix

    def valid_curve(self, path: Any) -> bool:
        """Whether an exact steering curve (``SteeringPath``) is free, checked in one batch."""
        coarse, _ = path.sample(self.ds)
        coarse = np.asarray(coarse, dtype=float)

        def fine(_: NDArray[np.bool_]) -> tuple[FloatArray, NDArray[np.intp]]:
            p = np.asarray(path.sample(self.ds_fine)[0], dtype=float)
            return p, np.zeros(len(p), dtype=np.intp)

        self.count("curves_checked")
        return bool(self.valid_groups(coarse, np.zeros(len(coarse), np.intp), 1, fine)[0][0])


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


class Search:
    """One Hybrid A* search from ``source`` to ``target`` (local frame).

    ``penalized_gear`` is the gear (in the search's own direction) whose length costs
    ``reverse_factor``: -1 when searching from the start, +1 when searching from the goal
    (the path is reversed afterwards, so search-forward is reverse driving).
    """

    def __init__(
        self,
        m: Motions,
        cfg: HybridAStarConfig,
        source: FloatArray,
        target: FloatArray,
        heuristic: Heuristic,
        penalized_gear: int,
        clearance: Callable[[FloatArray], float],
    ) -> None:
        self.m, self.cfg = m, cfg
        self.source = np.asarray(source, dtype=float)
        self.target = np.asarray(target, dtype=float)
        self.h = heuristic
        self.pen = penalized_gear
        self.clearance = clearance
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

    def run(self, deadline: float) -> list[Piece] | None:
        """Search until the analytic expansion succeeds (pieces in search order), the open list
        empties, ``max_expansions`` or ``deadline`` (``time.perf_counter``) is reached."""
        cfg, m = self.cfg, self.m
        poses: list[FloatArray] = [self.source]
        g: list[float] = [0.0]
        parent: list[int] = [-1]
        motion: list[tuple[float, float]] = [(0.0, 0.0)]
        gear: list[int] = [0]
        steer: list[int] = [0]
        h0 = float(self.h(self.source[None])[0])
        if not math.isfinite(h0):
            return None
        best_g: dict[int, float] = {self._keys(self.source[None])[0]: 0.0}
        closed: set[int] = set()
        heap: list[tuple[float, int, int]] = [(cfg.weight * h0, 0, 0)]
        hval: list[float] = [h0]
        counter = 1
        w = cfg.weight
        while heap:
            _, _, nid = heapq.heappop(heap)
            q = poses[nid]
            key = self._keys(q[None])[0]
            if key in closed:
                continue
            closed.add(key)
            self.expansions += 1
            if self.expansions > cfg.max_expansions or (
                self.expansions % 16 == 0 and time.perf_counter() > deadline
            ):
                return None
            # Analytic expansion.
            c = self.clearance(q) if len(cfg.lengths) > 1 or cfg.analytic_clearance > 0 else 0.0
            near = hval[nid] < cfg.analytic_near and c >= cfg.analytic_clearance
            if near or self.expansions % cfg.analytic_every == 1:
                rs = m.steer(q, self.target)
                m.count("analytic_tries")
                if rs is not None and m.valid_curve(rs):
                    return self._pieces(nid, poses, parent, motion, rs)
            ps = self._pick_set(c)
            ends = place(q, ps.end)[0]
            keys = self._keys(ends)
            cand = [k for k in range(ps.n) if keys[k] not in closed and keys[k] != key]
            if not cand:
                continue
            coarse = place(q, np.concatenate([ps.c_off[k] for k in cand]))[0]
            grp = np.repeat(np.arange(len(cand)), [len(ps.c_off[k]) for k in cand])

            def fine(mask: NDArray[np.bool_], q: FloatArray = q, ps: _PrimSet = ps,
                     cand: list[int] = cand) -> tuple[FloatArray, NDArray[np.intp]]:
                sel = [c for c, flag in zip(cand, mask, strict=True) if flag]
                idx = [i for i, flag in enumerate(mask) if flag]
                fp = place(q, np.concatenate([ps.f_off[k] for k in sel]))[0]
                fg = np.repeat(np.array(idx), [len(ps.f_off[k]) for k in sel])
                return fp, fg

            ok, prefix = m.valid_groups(coarse, grp, len(cand), fine, prefixes=True)
            kids: list[tuple[int, FloatArray, float, int]] = []
            for c, k in enumerate(cand):
                if ok[c]:
                    kids.append((k, ends[k], ps.length[k], keys[k]))
                elif prefix[c] > 0:
                    nf = len(ps.f_off[k])
                    Lk = ps.length[k] * prefix[c] / nf
                    if abs(Lk) >= cfg.min_length:
                        e = place(q, ps.f_off[k][prefix[c] - 1 : prefix[c]])[0][0]
                        kids.append((k, e, Lk, -1))
            m.count("children_valid", len(kids))
            m.count("children_tried", len(cand))
            if not kids:
                continue
            kid_poses = np.array([kd[1] for kd in kids])
            trunc = [i for i, kd in enumerate(kids) if kd[3] < 0]
            if trunc:
                tk = self._keys(kid_poses[trunc])
                for i, kk in zip(trunc, tk, strict=True):
                    kids[i] = (kids[i][0], kids[i][1], kids[i][2], kk)
            hs = self.h(kid_poses)
            gq, gr, st = g[nid], gear[nid], steer[nid]
            for (k, end, L, ck), hk in zip(kids, hs.tolist(), strict=True):
                if not math.isfinite(hk):
                    m.count("pruned_heuristic")
                    continue
                if ck == key or ck in closed:
                    m.count("pruned_closed")
                    continue
                cost = abs(L) * (cfg.reverse_factor if ps.gear[k] == self.pen else 1.0)
                if gr != 0 and ps.gear[k] != gr:
                    cost += cfg.gear_cost
                cost += cfg.steer_cost * abs(ps.steer[k] - st)
                gc = gq + cost
                if gc >= best_g.get(ck, math.inf):
                    m.count("pruned_cost")
                    continue
                best_g[ck] = gc
                cid = len(poses)
                poses.append(end)
                g.append(gc)
                parent.append(nid)
                motion.append((ps.kappa[k], L))
                gear.append(ps.gear[k])
                steer.append(ps.steer[k])
                hval.append(hk)
                heapq.heappush(heap, (gc + w * hk, counter, cid))
                counter += 1
                self.tree.append((q[0], q[1], end[0], end[1]))
        return None

    def _pieces(
        self,
        nid: int,
        poses: list[FloatArray],
        parent: list[int],
        motion: list[tuple[float, float]],
        rs: Any,
    ) -> list[Piece]:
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


def search_path(pieces: list[Piece], reverse: bool) -> Piece:
    """Join search-order pieces into one path from the start (reversing a goal-rooted search)."""
    if reverse:
        return join([p.reversed() for p in reversed(pieces)])
    return join(pieces)
