"""Dense pieces of Hybrid A* paths sampled from exact curves, and RS shortcutting.

Every piece is a :class:`nhplan.Trajectory` sampled densely (consecutive states at most
``step`` apart) from an exact curve (a primitive arc or an RS curve); joining and reversal are
the trajectory's own.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from nhplan.metrics import SteeringPath
from nhplan.planning.hybrid.primitives import arc_poses
from nhplan.trajectory import Trajectory, motion_lengths

__all__ = ["arc_piece", "random_shortcut", "shortcut", "steering_piece"]

FloatArray = NDArray[np.float64]


def arc_piece(q0: FloatArray, kappa: float, length: float, step: float) -> Trajectory:
    """A primitive arc of signed ``length`` at curvature ``kappa`` from ``q0``, sampled densely.

    Examples
    --------
    >>> arc = arc_piece(np.zeros(3), 0.25, 2.0, 0.5)
    >>> arc.length, arc.states[-1].round(3).tolist()
    (2.0, [1.918, 0.49, 0.5])
    """
    return Trajectory.of(arc_poses(q0, kappa, length, step))


def steering_piece(path: SteeringPath, step: float) -> Trajectory:
    """A ``SteeringPath`` (``nhplan.metrics``) sampled at ``step``.

    Examples
    --------
    >>> import nhplan
    >>> back = steering_piece(nhplan.reeds_shepp_path((0, 0, 0), (-2, 0, 0), 4.0), 0.5)
    >>> back.length, back.directions.tolist()
    (2.0, [-1, -1, -1, -1, -1])
    """
    poses, _ = path.sample(step)
    return Trajectory.of(np.asarray(poses, dtype=float))


def shortcut(
    path: Trajectory,
    steer: Callable[[FloatArray, FloatArray], SteeringPath | None],
    valid: Callable[[SteeringPath], bool],
    step: float,
    *,
    spacing: float = 0.5,
    deadline: Callable[[], bool] = lambda: False,
) -> Trajectory:
    """Greedy RS shortcuts between states of ``path``, kept only when shorter and valid.

    Candidate waypoints are the path's states about every ``spacing`` metres plus every cusp and
    both ends.  From the current waypoint the farthest later waypoint whose RS curve (``steer``)
    is shorter than the path between them and passes ``valid`` is jumped to; when none does, the
    path is followed to the next waypoint.  Deterministic.

    Examples
    --------
    With nothing in the way (``valid`` accepts every curve) the two cusps go:

    >>> import nhplan
    >>> from nhplan import Trajectory
    >>> path = Trajectory.join([arc_piece(np.zeros(3), 0.0, 3.0, 0.05),  # 3 m on, 1 back, 1 on
    ...                         arc_piece(np.array([3.0, 0, 0]), 0.0, -1.0, 0.05),
    ...                         arc_piece(np.array([2.0, 0, 0]), 0.0, 1.0, 0.05)])
    >>> steer = lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), 4.0)
    >>> path.length, path.cusps
    (5.0, 2)
    >>> out = shortcut(path, steer, lambda curve: True, 0.05)
    >>> round(out.length, 6), out.cusps, out.states[-1].tolist()
    (3.0, 0, [3.0, 0.0, 0.0])
    """
    n = len(path.states)
    if n < 3:
        return path
    s = np.concatenate([[0.0], np.cumsum(motion_lengths(path.states))])
    marks = np.floor(s / spacing).astype(np.int64)
    cand = set(np.flatnonzero(np.diff(marks) > 0).tolist())
    g = path.gears
    cand |= set((np.flatnonzero(np.diff(g.astype(int)) != 0) + 1).tolist())
    cand |= {0, n - 1}
    wps = sorted(cand)
    pieces: list[Trajectory] = []
    a = 0
    while a < len(wps) - 1:
        i = wps[a]
        jumped = False
        if not deadline():
            for b in range(len(wps) - 1, a + 1, -1):
                j = wps[b]
                rs = steer(path.states[i], path.states[j])
                if rs is None or rs.length >= (s[j] - s[i]) - 1e-6:
                    continue
                if valid(rs):
                    pieces.append(steering_piece(rs, step))
                    a = b
                    jumped = True
                    break
        if not jumped:
            j = wps[a + 1]
            pieces.append(path.slice(i, j))
            a += 1
    out = Trajectory.join(pieces)
    # Endpoints exactly as given.
    out.states[0] = path.states[0]
    out.states[-1] = path.states[-1]
    return out


def random_shortcut(
    path: Trajectory,
    steer: Callable[[FloatArray, FloatArray], SteeringPath | None],
    valid: Callable[[SteeringPath], bool],
    step: float,
    *,
    tries: int,
    rng: np.random.Generator,
    deadline: Callable[[], bool] = lambda: False,
) -> Trajectory:
    """RS shortcuts between random pairs of states (``tries`` pairs drawn from ``rng``), each kept
    only when shorter and valid: a seeded, work-bounded polish after :func:`shortcut`.

    Examples
    --------
    >>> import nhplan
    >>> from nhplan import Trajectory
    >>> path = Trajectory.join([arc_piece(np.zeros(3), 0.0, 3.0, 0.05),  # 3 m on, 1 back, 1 on
    ...                         arc_piece(np.array([3.0, 0, 0]), 0.0, -1.0, 0.05),
    ...                         arc_piece(np.array([2.0, 0, 0]), 0.0, 1.0, 0.05)])
    >>> steer = lambda a, b: nhplan.reeds_shepp_path(tuple(a), tuple(b), 4.0)
    >>> out = random_shortcut(path, steer, lambda curve: True, 0.05, tries=20,
    ...                       rng=np.random.default_rng(0))
    >>> round(out.length, 6), out.cusps
    (3.0, 0)
    """
    for _ in range(tries):
        n = len(path.states)
        if n < 3 or deadline():
            break
        i, j = sorted(rng.choice(n, size=2, replace=False).tolist())
        if j - i < 2:
            continue
        s = np.concatenate([[0.0], np.cumsum(motion_lengths(path.states))])
        rs = steer(path.states[i], path.states[j])
        if rs is None or rs.length >= (s[j] - s[i]) - 1e-6:
            continue
        if not valid(rs):
            continue
        out = Trajectory.join([path.slice(0, i), steering_piece(rs, step), path.slice(j, n - 1)])
        out.states[0] = path.states[0]
        out.states[-1] = path.states[-1]
        path = out
    return path
