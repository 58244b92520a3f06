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
    """What planners need from a collision checker (:class:`nhplan.CollisionChecker`).

    Examples
    --------
    :class:`nhplan.CollisionChecker` has all three members:

    >>> from nhplan import Bounds, CollisionChecker, World, vehicle
    >>> checker: ValidityChecker = CollisionChecker(World(Bounds(0, 0, 20, 10)), vehicle("car"))
    >>> checker.margin, checker.is_valid([[5.0, 5.0, 0.0]]).tolist()
    (0.0, [True])
    """

    margin: float

    def is_valid(self, states: ArrayLike) -> NDArray[np.bool_]:
        """Whether each state ``(N, n)`` is free and inside the bounds.

        Examples
        --------
        >>> import shapely
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> checker: ValidityChecker = CollisionChecker(world, vehicle("car"))
        >>> checker.is_valid([[2.0, 5.0, 0.0], [8.0, 2.0, 0.0], [-1.0, 5.0, 0.0]]).tolist()
        [True, False, False]
        """
        ...

    def clearance(self, states: ArrayLike) -> NDArray[np.float64]:
        """Distance (m) of each state's footprint to the nearest obstacle (0 in contact).

        Examples
        --------
        >>> import shapely
        >>> from nhplan import Bounds, CollisionChecker, World, vehicle
        >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
        >>> checker: ValidityChecker = CollisionChecker(world, vehicle("car"))
        >>> [round(float(d), 3) for d in checker.clearance([[2.0, 2.0, 0.0], [8.0, 2.0, 0.0]])]
        [1.1, 0.0]
        """
        ...


class CheckerSource(Protocol):
    """Hands out collision checkers of one world and vehicle, one per footprint margin.

    Examples
    --------
    :class:`nhplan.Planner` is the source every backend receives:

    >>> import nhplan
    >>> source: CheckerSource = nhplan.Planner(nhplan.World(nhplan.Bounds(0, 0, 20, 10)), "car")
    >>> source.checker(0.1).margin, source.memo("answer", lambda: 42)
    (0.1, 42)
    """

    def checker(self, margin: float) -> ValidityChecker:
        """A checker whose footprint is inflated by ``margin`` metres (cached by the owner).

        Examples
        --------
        >>> import nhplan
        >>> source: CheckerSource = nhplan.Planner(nhplan.World(nhplan.Bounds(0, 0, 20, 10)), "car")
        >>> source.checker(0.1) is source.checker(0.1), source.checker(0.2).margin
        (True, 0.2)
        """
        ...

    def memo(self, key: Hashable, build: Callable[[], T]) -> T:
        """``build()`` once per ``key`` for this world and vehicle, then the kept value
        (query-independent set-up such as a clearance raster).

        Examples
        --------
        >>> import nhplan
        >>> source: CheckerSource = nhplan.Planner(nhplan.World(nhplan.Bounds(0, 0, 20, 10)), "car")
        >>> calls = []
        >>> source.memo("raster", lambda: calls.append(1) or "built")
        'built'
        >>> source.memo("raster", lambda: calls.append(1) or "again"), len(calls)
        ('built', 1)
        """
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

    Examples
    --------
    An outcome built by hand (backends fill ``stats`` with their counters and times):

    >>> from nhplan import Trajectory
    >>> out = Outcome("exact", Trajectory.of([[0, 0, 0], [1, 0, 0]]), 0.01, {"expansions": 3})
    >>> out.status, out.trajectory.length, out.stats, out.tree
    ('exact', 1.0, {'expansions': 3}, None)
    """

    status: str
    trajectory: Trajectory
    planning_time: float
    stats: dict[str, Any] = field(default_factory=dict)
    tree: NDArray[np.float64] | None = None


class Backend(Protocol):
    """A planner: OMPL's geometric planners, Hybrid A*, and the kinodynamic ones to come.

    Examples
    --------
    The registry loads a planner's backend:

    >>> from nhplan.planning import SPECS
    >>> backend: Backend = SPECS["hybrid-astar"].load()
    >>> type(backend).__name__, callable(backend.solve)
    ('HybridAStar', True)
    """

    def solve(
        self,
        problem: Problem,
        checkers: CheckerSource,
        config: PlannerConfig,
        deadline: float,
    ) -> Outcome:
        """Plan ``problem`` (local frame) under ``config`` until ``deadline`` at the latest.

        Examples
        --------
        Hybrid A* called as :class:`nhplan.Planner` calls it, the planner being the checker
        source (the world's lower-left corner is the origin, so this is the local frame):

        >>> import time, nhplan
        >>> world = nhplan.World(nhplan.Bounds(0, 0, 20, 10))
        >>> planner = nhplan.Planner(world, "car", planner="hybrid-astar", seed=1, simplify=False)
        >>> spec, config = planner.resolved()
        >>> problem = nhplan.Problem.create(world, "car", (3, 5, 0), (12, 5, 0))
        >>> backend: Backend = spec.load()
        >>> out = backend.solve(problem, planner, config, time.perf_counter() + 5.0)
        >>> out.status, out.trajectory.length
        ('exact', 9.0)
        """
        ...
