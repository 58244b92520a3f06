"""The one contract every planner implements: ``solve(problem, checkers, config, deadline)``.

A backend receives the problem already moved to a local frame near the origin, a
:class:`CheckerSource` that hands out collision checkers for any footprint margin (built once
per :class:`~nhplan.Planner` and reused across queries), the resolved :class:`PlannerConfig`
(``planner`` and ``metric`` never ``"auto"``/``None``; every setting it does not honour was
refused before), and the absolute ``time.perf_counter()`` deadline of its work.  It returns an
:class:`Outcome` of plain data in the local frame: the status, the :class:`~nhplan.Trajectory`
and its counters.  Every backend reports the same times in ``stats`` (see
:data:`TIME_STATS`) measured from the start of its ``solve``.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.planning.problem import PlannerConfig, Problem
from nhplan.trajectory import Trajectory

__all__ = ["TIME_STATS", "Backend", "CheckerSource", "Outcome", "ValidityChecker"]

T = TypeVar("T")

#: Times (s) every backend reports in ``Outcome.stats``, all measured from the start of
#: ``solve``: set-up of the query, the search, the first exact solution (``None`` without
#: one), and polishing after the search.
TIME_STATS = ("setup_time", "search_time", "first_solution_time", "polish_time")


class ValidityChecker(Protocol):
    """What planners need from a collision checker (:class:`nhplan.CollisionChecker`)."""

    margin: float

    def is_valid(self, states: ArrayLike) -> NDArray[np.bool_]:
        """Whether each state ``(N, n)`` is free and inside the bounds."""
        ...

    def clearance(self, states: ArrayLike) -> NDArray[np.float64]:
        """Distance (m) of each state's footprint to the nearest obstacle (0 in contact)."""
        ...


class CheckerSource(Protocol):
    """Hands out collision checkers of one world and vehicle, one per footprint margin."""

    def checker(self, margin: float) -> ValidityChecker:
        """A checker whose footprint is inflated by ``margin`` metres (cached by the owner)."""
        ...

    def memo(self, key: Hashable, build: Callable[[], T]) -> T:
        """``build()`` once per ``key`` for this world and vehicle, then the kept value
        (query-independent set-up such as a clearance raster)."""
        ...


@dataclass
class Outcome:
    """What a backend returns: plain data in the local frame.

    Attributes
    ----------
    status
        A :class:`~nhplan.planning.Status` value.
    trajectory
        The path (empty when there is none).
    planning_time
        Seconds from the start of ``solve`` to its end.
    stats
        Counters and :data:`TIME_STATS`.
    tree
        ``None`` or ``(E, 2, 2)`` edges for drawing.
    """

    status: str
    trajectory: Trajectory
    planning_time: float
    stats: dict[str, Any] = field(default_factory=dict)
    tree: NDArray[np.float64] | None = None


class Backend(Protocol):
    """A planner: OMPL's geometric planners, Hybrid A*, and the kinodynamic ones to come."""

    def solve(
        self,
        problem: Problem,
        checkers: CheckerSource,
        config: PlannerConfig,
        deadline: float,
    ) -> Outcome:
        """Plan ``problem`` (local frame) under ``config`` until ``deadline`` at the latest."""
        ...
