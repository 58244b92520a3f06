"""Planning outcomes as values: :class:`Status` and the frozen :class:`Result`.

A failure to find a path (or an invalid start/goal) is a status, never an exception.  The
``states`` of a result are dense (consecutive states at most 0.05 m apart) and sampled from the
exact steering curves, so they can be checked, drawn and tracked as they are.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import Pose
from nhplan.planning.problem import GoalRegion
from nhplan.trajectory import Trajectory
from nhplan.vehicles import VehicleModel
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.verify import Verification

__all__ = ["Result", "Status"]


class Status(enum.StrEnum):
    """How a planning call ended.

    A string enum: members compare equal to their values, which the JSON output uses.

    Examples
    --------
    >>> Status("no_solution") is Status.NO_SOLUTION
    True
    >>> Status.EXACT == "exact", [s.value for s in Status][:3]
    (True, ['exact', 'approximate', 'timeout'])
    """

    #: A path that reaches the goal exactly (within the goal tolerance).
    EXACT = "exact"
    #: No path to the goal; the states lead to the closest state found.
    APPROXIMATE = "approximate"
    #: No path at all within the time limit (``states`` is empty).
    TIMEOUT = "timeout"
    #: The planner ended before the time limit without a path: it searched all it could
    #: (Hybrid A*'s open lists emptied, a one-batch planner's samples did not connect) or used up
    #: its work budget (``stats["stopped_by"]`` says which).
    NO_SOLUTION = "no_solution"
    #: The planner itself failed (its process crashed or hung); ``stats["error"]`` says how.
    ERROR = "error"
    #: The start pose is in collision or (partly) outside the bounds.
    INVALID_START = "invalid_start"
    #: The goal pose is in collision or (partly) outside the bounds.
    INVALID_GOAL = "invalid_goal"


def _float(x: float | None) -> float | None:
    if x is None:
        return None
    f = float(x)
    return f if math.isfinite(f) else None


def vehicle_dict(vehicle: VehicleModel) -> dict[str, Any]:
    """The JSON description of any vehicle model: its parameters and every body's rectangle.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> d = vehicle_dict(vehicle("car"))
    >>> d["name"], len(d["bodies"])
    ('car', 1)
    """
    out: dict[str, Any] = {}
    to_dict = getattr(vehicle, "to_dict", None)
    if callable(to_dict):
        out.update(to_dict())
    out["name"] = vehicle.name
    out["min_turning_radius"] = float(vehicle.min_turning_radius)
    out["bodies"] = [{"name": b.name, "rectangle": b.rectangle.as_list()} for b in vehicle.bodies]
    return out


@dataclass(frozen=True, eq=False)
class Result:
    """The outcome of :func:`nhplan.plan` and :meth:`nhplan.Planner.plan`.

    Attributes
    ----------
    status
        How planning ended (:class:`Status`).
    trajectory
        The path (:class:`nhplan.Trajectory`), in world coordinates, consecutive states at most
        0.05 m apart, sampled from the exact curves (empty when there is no path).
    planning_time
        Wall-clock seconds the planner worked on this query: per-query set-up (state space,
        heuristic), search and polishing; the same for every planner.  Excluded: building the
        collision model of the world (done once per :class:`~nhplan.Planner`), the planning
        process's start, and verification; ``stats`` gives each apart (``setup_time``,
        ``search_time``, ``first_solution_time``, ``polish_time``, ``verify_time``,
        ``wall_time``).
    planner
        The planner that ran (``"auto"`` resolved); ``requested`` is what was asked for.
    metric, seed
        The metric and the seed (``None`` for an unseeded run).
    stats
        Counters and times: ``first_solution_time``, ``first_solution_length``, ``stopped_by``
        (``"planner"``, ``"budget"`` or ``"time"``), ``expansions`` or ``iterations``,
        ``checker_calls``, tree size, ...
    verification
        The independent verifier's judgement (:class:`nhplan.verify.Verification`), or ``None``
        when there is no path to judge.
    world, vehicle, start, goal
        The problem, in the caller's coordinates (``goal`` is the goal pose).
    requested
        The planner name that was asked for (``"auto"``, or a spelling variant).
    goal_region
        The goal region with its tolerances (:class:`~nhplan.GoalRegion`; ``None`` means the
        goal pose exactly).
    tree
        ``None`` or an ``(E, 2, 2)`` array of tree/roadmap edges ``[[x0, y0], [x1, y1]]`` for
        drawing (only with ``record_tree=True``).

    Examples
    --------
    Planners build results; here is one made by hand for a path that drives 1 m forward and
    0.5 m back (no verification, so not ``feasible``):

    >>> from nhplan import Bounds, Pose, Trajectory, World, vehicle
    >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])
    >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1,
    ...            World(Bounds(0, 0, 20, 10)), vehicle("car"), Pose(2, 5, 0), Pose(2.5, 5, 0))
    >>> r
    Result(status='exact', planner='hybrid-astar', metric='reeds_shepp', length=1.500, cusps=1,
           states=3, planning_time=0.010, feasible=False)
    """

    status: Status
    trajectory: Trajectory
    planning_time: float
    planner: str
    metric: str
    seed: int | None
    world: World
    vehicle: VehicleModel
    start: Pose
    goal: Pose
    stats: dict[str, Any] = field(default_factory=dict)
    verification: Verification | None = None
    tree: NDArray[np.float64] | None = None
    requested: str | None = None
    goal_region: GoalRegion | None = None

    @property
    def states(self) -> NDArray[np.float64]:
        """``(N, len(vehicle.state_names))`` states (empty when there is no path).

        Examples
        --------
        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle
        >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])  # 1 m on, 0.5 m back
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1,
        ...            World(Bounds(0, 0, 20, 10)), vehicle("car"), Pose(2, 5, 0), Pose(2.5, 5, 0))
        >>> r.states.tolist()
        [[2.0, 5.0, 0.0], [3.0, 5.0, 0.0], [2.5, 5.0, 0.0]]
        """
        return self.trajectory.states

    @property
    def directions(self) -> NDArray[np.int8]:
        """``(N,)`` gear of the motion leaving each state (+1 forward, -1 reverse).

        Examples
        --------
        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle
        >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])  # 1 m on, 0.5 m back
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1,
        ...            World(Bounds(0, 0, 20, 10)), vehicle("car"), Pose(2, 5, 0), Pose(2.5, 5, 0))
        >>> r.directions.tolist()
        [1, -1, -1]
        """
        return self.trajectory.directions

    @property
    def length(self) -> float:
        """Path length in metres (``inf`` when there is no path).

        Examples
        --------
        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle
        >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])  # 1 m on, 0.5 m back
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1,
        ...            World(Bounds(0, 0, 20, 10)), vehicle("car"), Pose(2, 5, 0), Pose(2.5, 5, 0))
        >>> r.length
        1.5
        >>> import dataclasses
        >>> dataclasses.replace(r, status=Status.TIMEOUT, trajectory=Trajectory.empty()).length
        inf
        """
        return self.trajectory.length if len(self.trajectory) else math.inf

    @property
    def cusps(self) -> int:
        """Number of gear changes along the path.

        Examples
        --------
        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle
        >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])  # 1 m on, 0.5 m back
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1,
        ...            World(Bounds(0, 0, 20, 10)), vehicle("car"), Pose(2, 5, 0), Pose(2.5, 5, 0))
        >>> r.cusps
        1
        """
        return self.trajectory.cusps

    @property
    def solved(self) -> bool:
        """True only for an exact solution.

        Examples
        --------
        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle
        >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])  # 1 m on, 0.5 m back
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1,
        ...            World(Bounds(0, 0, 20, 10)), vehicle("car"), Pose(2, 5, 0), Pose(2.5, 5, 0))
        >>> r.solved
        True
        >>> import dataclasses
        >>> dataclasses.replace(r, status=Status.APPROXIMATE).solved
        False
        """
        return self.status is Status.EXACT

    @property
    def feasible(self) -> bool:
        """Whether the verifier accepted the path (False when there is no path).

        Examples
        --------
        A dense straight 1 m drive, checked by :func:`nhplan.verify`:

        >>> import numpy as np
        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle, verify
        >>> world, car = World(Bounds(0, 0, 20, 10)), vehicle("car")
        >>> traj = Trajectory.of(np.column_stack([np.linspace(2, 3, 21), np.full(21, 5.0),
        ...                                       np.zeros(21)]))
        >>> v = verify(traj.states, traj.directions, world, car, traj.states[0], traj.states[-1])
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1, world, car,
        ...            Pose(2, 5, 0), Pose(3, 5, 0), verification=v)
        >>> r.feasible
        True
        """
        return bool(self.verification is not None and self.verification.feasible)

    @property
    def violations(self) -> dict[str, int]:
        """Violation counts by name (all zero when feasible; empty when there is no path).

        Examples
        --------
        Three states 0.5-1 m apart break the verifier's 0.05 m spacing twice (``gap``):

        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle, verify
        >>> world, car = World(Bounds(0, 0, 20, 10)), vehicle("car")
        >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])
        >>> v = verify(traj.states, traj.directions, world, car, traj.states[0], traj.states[-1])
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1, world, car,
        ...            Pose(2, 5, 0), Pose(2.5, 5, 0), verification=v)
        >>> r.feasible, {k: n for k, n in r.violations.items() if n}
        (False, {'gap': 2})
        """
        if self.verification is None:
            return {}
        return dict(self.verification.violations)

    def body_poses(self) -> NDArray[np.float64]:
        """``(N, n_bodies, 3)`` world poses of every vehicle body along the path.

        Examples
        --------
        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle
        >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])  # 1 m on, 0.5 m back
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1,
        ...            World(Bounds(0, 0, 20, 10)), vehicle("car"), Pose(2, 5, 0), Pose(2.5, 5, 0))
        >>> r.body_poses().shape
        (3, 1, 3)
        """
        if len(self.states) == 0:
            return np.zeros((0, len(self.vehicle.bodies), 3))
        return np.asarray(self.vehicle.body_poses(self.states), dtype=float)

    def to_dict(self, map_path: str | None = None) -> dict[str, Any]:
        """A JSON-ready dict (the ``nhplan plan --out`` format, ``docs/result.schema.json``).

        Parameters
        ----------
        map_path
            The map file to record under ``"map"`` (defaults to ``world.source``).

        Examples
        --------
        >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle
        >>> traj = Trajectory.of([[2, 5, 0], [3, 5, 0], [2.5, 5, 0]])  # 1 m on, 0.5 m back
        >>> r = Result(Status.EXACT, traj, 0.01, "hybrid-astar", "reeds_shepp", 1,
        ...            World(Bounds(0, 0, 20, 10)), vehicle("car"), Pose(2, 5, 0), Pose(2.5, 5, 0))
        >>> d = r.to_dict(map_path="maps/example.yaml")
        >>> d["status"], d["map"], d["length"], d["directions"]
        ('exact', 'maps/example.yaml', 1.5, [1, -1, -1])
        """
        from nhplan import __version__

        traj = self.trajectory
        out: dict[str, Any] = {
            "nhplan_version": __version__,
            "status": self.status.value,
            "planner": self.planner,
            "requested_planner": self.requested or self.planner,
            "metric": self.metric,
            "seed": self.seed,
            "planning_time": _float(self.planning_time),
            "length": _float(self.length),
            "cusps": int(self.cusps),
            "feasible": self.feasible,
            "violations": self.violations,
            "map": map_path if map_path is not None else self.world.source,
            "vehicle": vehicle_dict(self.vehicle),
            "start": [self.start.x, self.start.y, self.start.yaw],
            "goal": [self.goal.x, self.goal.y, self.goal.yaw],
            "goal_tolerance": (self.goal_region or GoalRegion(self.goal)).to_dict(),
            "stats": _jsonable({k: v for k, v in self.stats.items() if k != "kinodynamic"}),
            "state_names": list(self.vehicle.state_names),
            "states": np.asarray(traj.states, dtype=float).tolist(),
            "directions": [int(d) for d in traj.directions],
            "body_poses": self.body_poses().tolist(),
        }
        if traj.times is not None:
            out["times"] = np.asarray(traj.times, dtype=float).tolist()
        if traj.controls is not None:
            out["controls"] = np.asarray(traj.controls, dtype=float).tolist()
        # Kinodynamic planners: dynamics, integrator, control segments, full dynamic states.
        out.update(_jsonable(self.stats.get("kinodynamic") or {}))
        return out

    def __repr__(self) -> str:
        return (
            f"Result(status={self.status.value!r}, planner={self.planner!r}, "
            f"metric={self.metric!r}, length={self.length:.3f}, cusps={self.cusps}, "
            f"states={len(self.states)}, planning_time={self.planning_time:.3f}, "
            f"feasible={self.feasible})"
        )


def _jsonable(value: Any) -> Any:
    """Plain JSON values: numpy scalars to Python, non-finite floats to ``None``."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return _float(float(value))
    if value is None or isinstance(value, str):
        return value
    return str(value)
