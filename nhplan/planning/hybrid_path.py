"""Dense paths for Hybrid A*: pieces sampled from exact curves, reversal, joining, shortcutting.

A :class:`Piece` is a stretch of path sampled densely (consecutive poses at most ``step`` apart)
from an exact curve (a primitive arc or an RS curve), with the gear of every motion between
consecutive poses.  Gears are derived from the geometry (the displacement against the heading), so
pieces from any curve join the same way, and a piece driven backwards is the same poses in reverse
order with every gear flipped.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import wrap_angle
from nhplan.planning.primitives import arc_poses

__all__ = [
    "Piece",
    "arc_piece",
    "cusp_count",
    "join",
    "motion_gears",
    "motion_lengths",
    "random_shortcut",
    "shortcut",
    "steering_piece",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int8]


def motion_gears(poses: FloatArray) -> IntArray:
    """Gear (+1/-1) of each motion between consecutive poses, from displacement vs heading."""
    d = np.diff(poses[:, :2], axis=0)
    mid = poses[:-1, 2] + 0.5 * wrap_angle(np.diff(poses[:, 2]))
    along = d[:, 0] * np.cos(mid) + d[:, 1] * np.sin(mid)
    return np.where(along >= 0, 1, -1).astype(np.int8)


def motion_lengths(poses: FloatArray) -> FloatArray:
    """Arc length of each motion between consecutive poses, exact for a circular arc or a line
    (chord ``c`` and turn ``phi`` give ``c * (phi / 2) / sin(phi / 2)``)."""
    c = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    half = 0.5 * np.abs(wrap_angle(np.diff(poses[:, 2])))
    ratio = np.ones_like(half)
    big = half > 1e-8
    ratio[big] = half[big] / np.sin(half[big])
    return c * ratio


def _dedupe(poses: FloatArray) -> FloatArray:
    """Drop poses that repeat their predecessor (RS samples repeat the pose at a cusp)."""
    if len(poses) < 2:
        return poses
    d = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    dyaw = np.abs(wrap_angle(np.diff(poses[:, 2])))
    keep = np.concatenate([[True], (d > 1e-9) | (dyaw > 1e-9)])
    return poses[keep]


@dataclass(frozen=True, eq=False)
class Piece:
    """Poses ``(n, 3)`` sampled from an exact curve, gears ``(n - 1,)``, and the curve length."""

    poses: FloatArray
    gears: IntArray
    length: float

    @classmethod
    def of(cls, poses: FloatArray) -> Piece:
        """A piece from dense poses on an exact curve (gears and length from the geometry)."""
        p = _dedupe(np.asarray(poses, dtype=float))
        return cls(p, motion_gears(p), float(np.sum(motion_lengths(p))))

    def reversed(self) -> Piece:
        """The same motion driven backwards: poses in reverse order, gears flipped."""
        return Piece(self.poses[::-1].copy(), (-self.gears[::-1]).astype(np.int8), self.length)


def arc_piece(q0: FloatArray, kappa: float, length: float, step: float) -> Piece:
    """A primitive arc of signed ``length`` at curvature ``kappa`` from ``q0``, sampled densely."""
    return Piece.of(arc_poses(q0, kappa, length, step))


def steering_piece(path: object, step: float) -> Piece:
    """A ``SteeringPath`` (``nhplan.metrics``) sampled at ``step``."""
    poses, _ = path.sample(step)  # type: ignore[attr-defined]
    return Piece.of(np.asarray(poses, dtype=float))


def join(pieces: Sequence[Piece]) -> Piece:
    """Concatenate pieces that meet end to start (the shared pose is kept once)."""
    if not pieces:
        return Piece(np.zeros((0, 3)), np.zeros(0, np.int8), 0.0)
    poses = [pieces[0].poses]
    gears = [pieces[0].gears]
    for p in pieces[1:]:
        poses.append(p.poses[1:])
        gears.append(p.gears)
    return Piece(
        np.concatenate(poses), np.concatenate(gears).astype(np.int8), sum(p.length for p in pieces)
    )


def cusp_count(gears: IntArray) -> int:
    """Number of gear changes."""
    return int(np.count_nonzero(np.diff(gears.astype(int)))) if len(gears) > 1 else 0


def shortcut(
    path: Piece,
    steer: Callable[[FloatArray, FloatArray], object | None],
    valid: Callable[[object], bool],
    step: float,
    *,
    spacing: float = 0.5,
    deadline: Callable[[], bool] = lambda: False,
) -> Piece:
    """Greedy RS shortcuts between states of ``path``, kept only when shorter and valid.

    Candidate waypoints are the path's states about every ``spacing`` metres plus every cusp and
    both ends.  From the current waypoint the farthest later waypoint whose RS curve (``steer``)
    is shorter than the path between them and passes ``valid`` is jumped to; when none does, the
    path is followed to the next waypoint.  Deterministic.
    """
    n = len(path.poses)
    if n < 3:
        return path
    s = np.concatenate([[0.0], np.cumsum(motion_lengths(path.poses))])
    marks = np.floor(s / spacing).astype(np.int64)
    cand = set(np.flatnonzero(np.diff(marks) > 0).tolist())
    g = path.gears
    cand |= set((np.flatnonzero(np.diff(g.astype(int)) != 0) + 1).tolist())
    cand |= {0, n - 1}
    wps = sorted(cand)
    pieces: list[Piece] = []
    a = 0
    while a < len(wps) - 1:
        i = wps[a]
        jumped = False
        if not deadline():
            for b in range(len(wps) - 1, a + 1, -1):
                j = wps[b]
                rs = steer(path.poses[i], path.poses[j])
                if rs is None or rs.length >= (s[j] - s[i]) - 1e-6:  # type: ignore[attr-defined]
                    continue
                if valid(rs):
                    pieces.append(steering_piece(rs, step))
                    a = b
                    jumped = True
                    break
        if not jumped:
            j = wps[a + 1]
            pieces.append(_slice(path, i, j, s))
            a += 1
    out = join(pieces)
    # Endpoints exactly as given.
    out.poses[0] = path.poses[0]
    out.poses[-1] = path.poses[-1]
    return out


def _slice(path: Piece, i: int, j: int, s: FloatArray) -> Piece:
    return Piece(path.poses[i : j + 1].copy(), path.gears[i:j].copy(), float(s[j] - s[i]))


def random_shortcut(
    path: Piece,
    steer: Callable[[FloatArray, FloatArray], object | None],
    valid: Callable[[object], bool],
    step: float,
    *,
    tries: int,
    rng: np.random.Generator,
    deadline: Callable[[], bool] = lambda: False,
) -> Piece:
    """RS shortcuts between random pairs of states (``tries`` pairs drawn from ``rng``), each kept
    only when shorter and valid: a seeded, work-bounded polish after :func:`shortcut`."""
    for _ in range(tries):
        n = len(path.poses)
        if n < 3 or deadline():
            break
        i, j = sorted(rng.choice(n, size=2, replace=False).tolist())
        if j - i < 2:
            continue
        s = np.concatenate([[0.0], np.cumsum(motion_lengths(path.poses))])
        rs = steer(path.poses[i], path.poses[j])
        if rs is None or rs.length >= (s[j] - s[i]) - 1e-6:  # type: ignore[attr-defined]
            continue
        if not valid(rs):
            continue
        out = join([_slice(path, 0, i, s), steering_piece(rs, step), _slice(path, j, n - 1, s)])
        out.poses[0] = path.poses[0]
        out.poses[-1] = path.poses[-1]
        path = out
    return path
