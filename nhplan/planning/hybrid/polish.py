"""Shortest chains of exact RS curves between any two states of a path (lazy, gear-aware).

:func:`graph_shortcut` treats chosen states of a path (about every ``spacing`` metres, every
cusp and both ends) as the nodes of a graph whose edges are the path's own pieces between
consecutive nodes (known valid) and the exact Reeds-Shepp curve between *any* two nodes ``i <
j`` that is shorter than the path between them.  It finds the cheapest chain from the first
node to the last by dynamic programming over that graph, with the cost ``length + cusp_cost x
cusps`` (cusps inside a curve, and where the gear changes between two edges: gear-aware), and
checks curves lazily: only the curves on the current cheapest chain are sampled and checked
(``valid``), invalid ones are dropped and the chain is found again, until the cheapest chain
consists of checked curves only (then it is optimal over the graph) or the work budget
(``max_checks`` curve checks) or the deadline ends the round.  Rounds repeat on the new path,
whose curves bring new states, while they gain.  Every returned curve passed ``valid``, so the
result is as safe as the checks; it is never longer (by cost) than the input.

Deterministic: no random numbers; the work budget makes seeded runs repeat exactly when the
deadline is not hit.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from nhplan.metrics import SteeringPath
from nhplan.planning.hybrid.path import steering_piece
from nhplan.trajectory import Trajectory, motion_lengths

__all__ = ["graph_shortcut", "perturb_shortcut"]

FloatArray = NDArray[np.float64]

_UNKNOWN, _VALID, _INVALID = 0, 1, 2


def _nodes(path: Trajectory, spacing: float) -> tuple[NDArray[np.intp], FloatArray]:
    """Indices of the chosen states and the arc length at every state."""
    s = np.concatenate([[0.0], np.cumsum(motion_lengths(path.states))])
    marks = np.floor(s / spacing).astype(np.int64)
    cand = set(np.flatnonzero(np.diff(marks) > 0).tolist())
    g = path.gears.astype(int)
    cand |= set((np.flatnonzero(np.diff(g) != 0) + 1).tolist())
    cand |= {0, len(path.states) - 1}
    return np.array(sorted(cand), dtype=np.intp), s


def _gears(curve: SteeringPath) -> tuple[int, int, int]:
    """(first gear, last gear, cusps) of an RS curve."""
    signs = [1 if seg > 0 else -1 for seg in curve.segments if seg != 0]
    if not signs:
        return 1, 1, 0
    cusps = sum(1 for a, b in zip(signs, signs[1:], strict=False) if a != b)
    return signs[0], signs[-1], cusps


def graph_shortcut(
    path: Trajectory,
    steer: Callable[[FloatArray, FloatArray], SteeringPath | None],
    distance: Callable[[FloatArray, FloatArray], FloatArray],
    valid: Callable[[SteeringPath], bool],
    step: float,
    *,
    spacing: float = 0.3,
    cusp_cost: float = 0.0,
    max_checks: int = 300,
    rounds: int = 4,
    deadline: Callable[[], bool] = lambda: False,
) -> tuple[Trajectory, int]:
    """The cheapest chain of path pieces and exact RS curves between any two chosen states.

    Parameters
    ----------
    path
        The path to shorten (dense states, gears per motion).
    steer
        ``steer(a, b)``: the exact RS curve from state ``a`` to ``b`` (or ``None``).
    distance
        Vectorized RS distance ``(Q0 (N, 3), Q1 (N, 3)) -> (N,)`` (which curves could gain).
    valid
        Whether a curve is free (the caller's sound motion check).
    step
        Spacing of the returned states along new curves.
    spacing, cusp_cost, max_checks, rounds, deadline
        Node spacing (m), cost per cusp (m), the work budget (curve checks over all rounds),
        the number of rounds at most, and a clock check that ends the work early.

    Returns
    -------
    (path, checks)
        The new path (the input when nothing gained) and the number of curves checked.

    Examples
    --------
    With nothing in the way the two cusps go, even though no neighbouring states could remove
    them; with ``valid`` refusing every curve the path stays as it was:

    >>> import nhplan
    >>> from nhplan.planning.hybrid.path import arc_piece
    >>> path = Trajectory.join([arc_piece(np.zeros(3), 0.0, 3.0, 0.05),  # 3 m on, 1 back, 1 on
    ...                         arc_piece(np.array([3.0, 0, 0]), 0.0, -1.0, 0.05),
    ...                         arc_piece(np.array([2.0, 0, 0]), 0.0, 1.0, 0.05)])
    >>> steer = lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), 4.0)
    >>> dist = lambda a, b: nhplan.metrics.reeds_shepp_distance(a, b, 4.0)
    >>> out, checks = graph_shortcut(path, steer, dist, lambda c: True, 0.05)
    >>> round(out.length, 6), out.cusps, out.states[-1].tolist(), checks > 0
    (3.0, 0, [3.0, 0.0, 0.0], True)
    >>> same, _ = graph_shortcut(path, steer, dist, lambda c: False, 0.05)
    >>> same.length, same.cusps
    (5.0, 2)
    """
    checks = 0
    for _ in range(rounds):
        if checks >= max_checks or deadline():
            break
        new, used = _one_round(path, steer, distance, valid, step, spacing, cusp_cost,
                               max_checks - checks, deadline)
        checks += used
        if new is None:
            break
        path = new
    return path, checks


def _one_round(
    path: Trajectory,
    steer: Callable[[FloatArray, FloatArray], SteeringPath | None],
    distance: Callable[[FloatArray, FloatArray], FloatArray],
    valid: Callable[[SteeringPath], bool],
    step: float,
    spacing: float,
    cusp_cost: float,
    budget: int,
    deadline: Callable[[], bool],
) -> tuple[Trajectory | None, int]:
    """One lazy DP over the nodes of ``path``; ``None`` when no cheaper chain was proven."""
    idx, s = _nodes(path, spacing)
    n = len(idx)
    if n < 3:
        return None, 0
    q = path.states[idx]
    gears = path.gears.astype(int)
    # Gear of the path piece from node k to node k+1 (no cusp inside: cusps are nodes).
    piece_gear = np.array([gears[idx[k]] if idx[k] < len(gears) else 1 for k in range(n - 1)])
    ii, jj = np.triu_indices(n, k=2)
    rs = np.asarray(distance(q[ii], q[jj]), dtype=float)
    along = s[idx[jj]] - s[idx[ii]]
    gain = rs < along - 1e-6
    ii, jj, rs = ii[gain], jj[gain], rs[gain]
    # Edge table: curve edges (lazy) and the path's own pieces (valid).
    length = np.full((n, n), np.inf)
    length[ii, jj] = rs
    status = np.zeros((n, n), dtype=np.int8)
    first = np.ones((n, n), dtype=np.int8)
    last = np.ones((n, n), dtype=np.int8)
    cusps = np.zeros((n, n), dtype=np.int16)
    curves: dict[tuple[int, int], SteeringPath] = {}
    k = np.arange(n - 1)
    length[k, k + 1] = s[idx[k + 1]] - s[idx[k]]
    status[k, k + 1] = _VALID
    first[k, k + 1] = piece_gear
    last[k, k + 1] = piece_gear
    base = _cost_of_path(path, cusp_cost)
    used = 0
    while True:
        chain = _cheapest(length, status, first, last, cusps, cusp_cost)
        todo = [(a, b) for a, b in chain if status[a, b] == _UNKNOWN]
        if not todo:
            break
        for a, b in todo:
            if used >= budget or deadline():
                return _build(path, idx, chain, curves, step, base, cusp_cost, status), used
            curve = steer(q[a], q[b])
            if curve is None:
                status[a, b] = _INVALID
                continue
            f, la, c = _gears(curve)
            first[a, b], last[a, b], cusps[a, b] = f, la, c
            length[a, b] = curve.length
            used += 1
            if valid(curve):
                status[a, b] = _VALID
                curves[(a, b)] = curve
            else:
                status[a, b] = _INVALID
    return _build(path, idx, chain, curves, step, base, cusp_cost, status), used


def _cheapest(
    length: FloatArray,
    status: NDArray[np.int8],
    first: NDArray[np.int8],
    last: NDArray[np.int8],
    cusps: NDArray[np.int16],
    cusp_cost: float,
) -> list[tuple[int, int]]:
    """Cheapest chain 0 -> n-1 over edges i < j not known invalid; state = (node, gear)."""
    n = len(length)
    best = np.full((n, 2), np.inf)  # gear index 0: reverse, 1: forward
    back = np.full((n, 2, 2), -1, dtype=np.int64)  # (previous node, previous gear index)
    best[0, :] = 0.0
    usable = (status != _INVALID) & np.isfinite(length)
    for j in range(1, n):
        src = np.flatnonzero(usable[:j, j])
        if not len(src):
            continue
        f = (first[src, j] > 0).astype(int)
        arrive = (last[src, j] > 0).astype(int)
        edge = length[src, j] + cusp_cost * cusps[src, j]
        for gi in (0, 1):
            cand = best[src, gi] + edge + np.where(f != gi, cusp_cost, 0.0)
            for lg in (0, 1):
                c = np.where(arrive == lg, cand, np.inf)
                m = int(np.argmin(c))
                if c[m] < best[j, lg]:
                    best[j, lg] = c[m]
                    back[j, lg] = (src[m], gi)
    g = int(np.argmin(best[n - 1]))
    chain: list[tuple[int, int]] = []
    j = n - 1
    while j > 0:
        i, gi = back[j, g]
        if i < 0:
            return []
        chain.append((int(i), j))
        j, g = int(i), int(gi)
    chain.reverse()
    return chain


def _cost_of_path(path: Trajectory, cusp_cost: float) -> float:
    return float(path.length + cusp_cost * path.cusps)


def _build(
    path: Trajectory,
    idx: NDArray[np.intp],
    chain: list[tuple[int, int]],
    curves: dict[tuple[int, int], SteeringPath],
    step: float,
    base: float,
    cusp_cost: float,
    status: NDArray[np.int8],
) -> Trajectory | None:
    """The path along ``chain`` using only checked curves (else the path's own pieces)."""
    if not chain:
        return None
    pieces: list[Trajectory] = []
    for a, b in chain:
        if b == a + 1 or status[a, b] != _VALID:
            # Unchecked curves are replaced by the path between their nodes.
            pieces.append(path.slice(int(idx[a]), int(idx[b])))
        else:
            pieces.append(steering_piece(curves[(a, b)], step))
    out = Trajectory.join(pieces)
    if _cost_of_path(out, cusp_cost) >= base - 1e-6:
        return None
    out.states[0] = path.states[0]
    out.states[-1] = path.states[-1]
    return out


def perturb_shortcut(
    path: Trajectory,
    steer: Callable[[FloatArray, FloatArray], SteeringPath | None],
    valid: Callable[[SteeringPath], bool],
    step: float,
    *,
    tries: int,
    rng: np.random.Generator,
    window: float = 4.0,
    sigma: tuple[float, float] = (0.4, 0.2),
    deadline: Callable[[], bool] = lambda: False,
) -> Trajectory:
    """Move one state (a cusp, half the time) and rejoin through it with two exact RS curves.

    Each try picks a state ``k`` (a cusp with probability 1/2 when the path has any), states
    ``i < k < j`` at most ``window`` metres of path away, and a new state ``q'`` near ``k``
    (normal offsets of ``sigma`` = (position m, heading rad), shrinking as tries go on); the
    path from ``i`` to ``j`` is replaced by ``RS(i, q') + RS(q', j)`` when that is shorter and
    both curves pass ``valid``.  Unlike shortcuts between states of the path, this moves
    cusps and turns to where no state of the path was.  Seeded by ``rng``, bounded by
    ``tries``.

    Examples
    --------
    >>> import nhplan
    >>> from nhplan.planning.hybrid.path import arc_piece
    >>> path = Trajectory.join([arc_piece(np.zeros(3), 0.0, 3.0, 0.05),  # 3 m on, 1 back, 1 on
    ...                         arc_piece(np.array([3.0, 0, 0]), 0.0, -1.0, 0.05),
    ...                         arc_piece(np.array([2.0, 0, 0]), 0.0, 1.0, 0.05)])
    >>> steer = lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), 4.0)
    >>> out = perturb_shortcut(path, steer, lambda c: True, 0.05, tries=50,
    ...                        rng=np.random.default_rng(0))
    >>> out.length < path.length, out.states[-1].tolist()
    (True, [3.0, 0.0, 0.0])
    """
    for t in range(tries):
        n = len(path.states)
        if n < 3 or deadline():
            break
        s = np.concatenate([[0.0], np.cumsum(motion_lengths(path.states))])
        g = path.gears.astype(int)
        cusp_idx = np.flatnonzero(np.diff(g) != 0) + 1
        if len(cusp_idx) and rng.random() < 0.5:
            k = int(cusp_idx[rng.integers(len(cusp_idx))])
        else:
            k = int(rng.integers(1, n - 1))
        lo = int(np.searchsorted(s, s[k] - rng.uniform(0.2, window)))
        hi = int(np.searchsorted(s, s[k] + rng.uniform(0.2, window)))
        i, j = max(0, min(lo, k - 1)), min(n - 1, max(hi, k + 1))
        shrink = 1.0 - 0.8 * t / max(1, tries)
        q = path.states[k] + rng.normal(0.0, 1.0, 3) * shrink * np.array(
            [sigma[0], sigma[0], sigma[1]])
        a = steer(path.states[i], q)
        if a is None:
            continue
        b = steer(q, path.states[j])
        if b is None or a.length + b.length >= (s[j] - s[i]) - 1e-6:
            continue
        if not (valid(a) and valid(b)):
            continue
        out = Trajectory.join([path.slice(0, i), steering_piece(a, step),
                               steering_piece(b, step), path.slice(j, n - 1)])
        out.states[0] = path.states[0]
        out.states[-1] = path.states[-1]
        path = out
    return path
