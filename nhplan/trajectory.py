"""One trajectory type for every planner, the verifier, the pictures and the JSON.

A :class:`Trajectory` is a path sampled densely from exact curves (primitive arcs, Dubins or
Reeds-Shepp curves, integrated controls): ``states (N, n)`` in the vehicle's ``state_names``,
the gear of every motion between consecutive states, the arc length of the reference point, and
optionally the time of every state and the control applied over every motion.  Gears come from
the geometry (the displacement of the reference point against its heading), so pieces from any
source join the same way, and a piece driven backwards is the same states in reverse order with
every gear flipped.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.geometry import wrap_angle

__all__ = ["Trajectory", "motion_gears", "motion_lengths"]

FloatArray = NDArray[np.float64]
GearArray = NDArray[np.int8]


def motion_gears(states: ArrayLike) -> GearArray:
    """Gear (+1 forward, -1 reverse) of each motion between consecutive states.

    The sign of the reference point's displacement along its mean heading; a motion that does
    not move the reference point counts as forward.

    Examples
    --------
    >>> motion_gears([[0, 0, 0], [1, 0, 0], [0.5, 0, 0]]).tolist()
    [1, -1]
    """
    s = np.asarray(states, dtype=float)
    d = np.diff(s[:, :2], axis=0)
    mid = s[:-1, 2] + 0.5 * wrap_angle(np.diff(s[:, 2]))
    along = d[:, 0] * np.cos(mid) + d[:, 1] * np.sin(mid)
    return np.where(along >= 0, 1, -1).astype(np.int8)


def motion_lengths(states: ArrayLike) -> FloatArray:
    """Arc length of each motion between consecutive states.

    Exact for a circular arc or a line: chord ``c`` and turn ``phi`` give
    ``c * (phi / 2) / sin(phi / 2)``.

    Examples
    --------
    >>> import math
    >>> q = [[0, 0, 0], [1, 1, math.pi / 2]]     # a quarter circle of radius 1
    >>> round(float(motion_lengths(q)[0]), 9) == round(math.pi / 2, 9)
    True
    """
    s = np.asarray(states, dtype=float)
    c = np.hypot(np.diff(s[:, 0]), np.diff(s[:, 1]))
    half = 0.5 * np.abs(wrap_angle(np.diff(s[:, 2])))
    ratio = np.ones_like(half)
    big = half > 1e-8
    ratio[big] = half[big] / np.sin(half[big])
    return np.asarray(c * ratio, dtype=float)


def _distinct(states: FloatArray) -> NDArray[np.bool_]:
    """Which states differ from their predecessor (sampled curves repeat the pose at a cusp)."""
    keep = np.ones(len(states), dtype=bool)
    if len(states) > 1:
        step = np.abs(np.diff(states, axis=0))
        step[:, 2:] = np.abs(wrap_angle(step[:, 2:]))
        keep[1:] = np.any(step > 1e-9, axis=1)
    return keep


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A densely sampled path or trajectory.

    Attributes
    ----------
    states
        ``(N, n)`` states (``x, y, yaw`` of the reference point first, then any hitch angles,
        speeds or steering angles of the vehicle model).
    gears
        ``(N - 1,)`` gear of each motion between consecutive states: +1 forward, -1 reverse.
    length
        Arc length (m) of the reference point, from the exact curves.
    times
        ``None`` or ``(N,)`` time (s) of every state, starting at 0.
    controls
        ``None`` or ``(N - 1, m)`` control applied over each motion.

    Examples
    --------
    >>> t = Trajectory.of([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1.5, 0, 0]])
    >>> t.gears.tolist(), t.length, t.cusps, t.cusp_indices.tolist()
    ([1, 1, -1], 2.5, 1, [2])
    >>> t.directions.tolist()
    [1, 1, -1, -1]
    """

    states: FloatArray
    gears: GearArray
    length: float
    times: FloatArray | None = None
    controls: FloatArray | None = None

    def __post_init__(self) -> None:
        n = len(self.states)
        if len(self.gears) != max(n - 1, 0):
            raise ValueError(f"{n} states need {max(n - 1, 0)} gears, got {len(self.gears)}")
        if self.times is not None and len(self.times) != n:
            raise ValueError(f"{n} states need {n} times, got {len(self.times)}")
        if self.controls is not None and len(self.controls) != max(n - 1, 0):
            raise ValueError(f"{n} states need {max(n - 1, 0)} controls, got {len(self.controls)}")

    @classmethod
    def empty(cls, n_state: int = 3) -> Trajectory:
        """A trajectory without states (no path).

        Examples
        --------
        >>> len(Trajectory.empty())
        0
        """
        return cls(np.zeros((0, n_state)), np.zeros(0, np.int8), 0.0)

    @classmethod
    def of(cls, states: ArrayLike, length: float | None = None) -> Trajectory:
        """A trajectory from dense states on exact curves; repeated states are dropped.

        Parameters
        ----------
        states
            ``(N, n)`` states.
        length
            The exact arc length when the caller knows it (a steering curve's); by default the
            sum of :func:`motion_lengths`, exact for arcs and lines.

        Examples
        --------
        >>> Trajectory.of([[0, 0, 0], [1, 0, 0], [1, 0, 0]]).states.shape
        (2, 3)
        """
        s = np.array(states, dtype=float, ndmin=2)
        s = s[_distinct(s)]
        total = float(np.sum(motion_lengths(s))) if length is None else float(length)
        return cls(s, motion_gears(s) if len(s) > 1 else np.zeros(0, np.int8), total)

    def __len__(self) -> int:
        return len(self.states)

    @property
    def directions(self) -> GearArray:
        """``(N,)`` gear of the motion leaving each state; the last state repeats the last gear.

        Examples
        --------
        >>> Trajectory.of([[0, 0, 0], [-1, 0, 0]]).directions.tolist()
        [-1, -1]
        """
        if len(self.states) == 0:
            return np.zeros(0, np.int8)
        last = self.gears[-1:] if len(self.gears) else np.ones(1, np.int8)
        return np.append(self.gears, last).astype(np.int8)

    @property
    def cusp_indices(self) -> NDArray[np.intp]:
        """Indices of the states where the gear changes.

        Examples
        --------
        >>> Trajectory.of([[0, 0, 0], [1, 0, 0], [0, 0, 0]]).cusp_indices.tolist()
        [1]
        """
        g = self.gears.astype(int)
        return (np.flatnonzero(np.diff(g) != 0) + 1).astype(np.intp)

    @property
    def cusps(self) -> int:
        """Number of gear changes.

        Examples
        --------
        >>> Trajectory.of([[0, 0, 0], [1, 0, 0]]).cusps
        0
        """
        return len(self.cusp_indices)

    def arc_lengths(self) -> FloatArray:
        """``(N,)`` arc length of the reference point from the first state to each state.

        Examples
        --------
        >>> Trajectory.of([[0, 0, 0], [1, 0, 0], [0.5, 0, 0]]).arc_lengths().tolist()
        [0.0, 1.0, 1.5]
        """
        if len(self.states) == 0:
            return np.zeros(0)
        return np.concatenate([[0.0], np.cumsum(motion_lengths(self.states))])

    def reversed(self) -> Trajectory:
        """The same motion driven backwards: states in reverse order, gears flipped.

        Examples
        --------
        >>> Trajectory.of([[0, 0, 0], [1, 0, 0]]).reversed().gears.tolist()
        [-1]
        """
        times = None if self.times is None else self.times[-1] - self.times[::-1]
        controls = None if self.controls is None else self.controls[::-1].copy()
        return Trajectory(
            self.states[::-1].copy(),
            (-self.gears[::-1]).astype(np.int8),
            self.length,
            times,
            controls,
        )

    def slice(self, i: int, j: int) -> Trajectory:
        """States ``i..j`` (both included) as a trajectory of their own.

        Examples
        --------
        >>> Trajectory.of([[0, 0, 0], [1, 0, 0], [2, 0, 0]]).slice(1, 2).length
        1.0
        """
        s = self.states[i : j + 1].copy()
        times = None if self.times is None else self.times[i : j + 1] - self.times[i]
        controls = None if self.controls is None else self.controls[i:j].copy()
        return Trajectory(s, self.gears[i:j].copy(), float(np.sum(motion_lengths(s))), times,
                          controls)

    def shifted(self, dx: float, dy: float) -> Trajectory:
        """The trajectory translated by ``(dx, dy)`` (between a local frame and the world's).

        Examples
        --------
        >>> Trajectory.of([[0, 0, 0], [1, 0, 0]]).shifted(10, 0).states[:, 0].tolist()
        [10.0, 11.0]
        """
        s = self.states.copy()
        s[:, 0] += dx
        s[:, 1] += dy
        return Trajectory(s, self.gears, self.length, self.times, self.controls)

    @staticmethod
    def join(pieces: Sequence[Trajectory]) -> Trajectory:
        """Concatenate pieces that meet end to start; the shared state is kept once.

        Times continue from piece to piece; controls are kept only when every piece has them.

        Examples
        --------
        >>> a = Trajectory.of([[0, 0, 0], [1, 0, 0]])
        >>> b = Trajectory.of([[1, 0, 0], [0.5, 0, 0]])
        >>> j = Trajectory.join([a, b])
        >>> len(j), j.length, j.cusps
        (3, 1.5, 1)
        """
        pieces = [p for p in pieces if len(p.states)]
        if not pieces:
            return Trajectory.empty()
        states = [pieces[0].states]
        gears = [pieces[0].gears]
        for p in pieces[1:]:
            states.append(p.states[1:])
            gears.append(p.gears)
        times: FloatArray | None = None
        if all(p.times is not None for p in pieces):
            first = np.asarray(pieces[0].times, dtype=float)
            parts, offset = [first], float(first[-1])
            for p in pieces[1:]:
                t = np.asarray(p.times, dtype=float)
                parts.append(t[1:] - t[0] + offset)
                offset += float(t[-1] - t[0])
            times = np.concatenate(parts)
        controls = None
        if all(p.controls is not None for p in pieces):
            controls = np.concatenate([np.asarray(p.controls) for p in pieces])
        return Trajectory(
            np.concatenate(states),
            np.concatenate(gears).astype(np.int8),
            float(sum(p.length for p in pieces)),
            times,
            controls,
        )
