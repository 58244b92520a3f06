"""Planning outcomes as values: :class:`Status` and the frozen :class:`Result`.

A failure to find a path (or an invalid start/goal) is a status, never an exception.  The
``states`` of a result are dense (consecutive states at most 0.05 m apart) and sampled from the
exact steering curves, so they can be checked, drawn and tracked as they are.
"""

from __future__ import annotations

import enum
import itertools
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

__all__ = ["GearSegment", "Result", "Status"]


class Status(enum.StrEnum):
    """How a planning call ended.

    Examples
    --------
    >>> Status("exact") is Status.EXACT, str(Status.INVALID_START)
    (True, 'invalid_start')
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
    """The JSON description of any vehicle model: its parameters and every body's rectangle
    (with, for a car with trailers, each body's hitch geometry from its ``to_dict``).

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> d = vehicle_dict(vehicle("car"))
    >>> d["name"], len(d["bodies"])
    ('car', 1)
    >>> vehicle_dict(vehicle("truck-trailer"))["bodies"][1]["hitch_on_body"]
    [8.0, 0.0]
    """
    out: dict[str, Any] = {}
    to_dict = getattr(vehicle, "to_dict", None)
    if callable(to_dict):
        out.update(to_dict())
    out["name"] = vehicle.name
    out["min_turning_radius"] = float(vehicle.min_turning_radius)
    given = out.get("bodies")
    bodies = [{"name": b.name, "rectangle": b.rectangle.as_list()} for b in vehicle.bodies]
    if isinstance(given, list) and len(given) == len(bodies):
        bodies = [{**g, **b} for g, b in zip(given, bodies, strict=True)]
    out["bodies"] = bodies
    return out


@dataclass(frozen=True)
class GearSegment:
    """A stretch of a path driven in one gear: states ``start`` to ``end`` (both included).

    Consecutive segments share a state, the cusp where the gear changes.

    Examples
    --------
    >>> seg = GearSegment(0, 20, -1, 1.0)
    >>> seg.gear, seg.end - seg.start, seg.to_dict()["length"]
    (-1, 20, 1.0)
    """

    start: int
    end: int
    gear: int
    length: float

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: ``{"start", "end", "gear", "length"}``.

        Examples
        --------
        >>> GearSegment(0, 20, 1, 1.0).to_dict()
        {'start': 0, 'end': 20, 'gear': 1, 'length': 1.0}
        """
        return {"start": self.start, "end": self.end, "gear": self.gear, "length": self.length}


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
    >>> r = _example_result([[0, 0, 0], [1, 0, 0], [0, 0, 0]])
    >>> r.status.value, r.length, r.cusps, len(r.segments)
    ('exact', 2.0, 1, 2)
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
        >>> _example_result([[0, 0, 0], [1, 0, 0]]).states.shape
        (2, 3)
        """
        return self.trajectory.states

    @property
    def directions(self) -> NDArray[np.int8]:
        """``(N,)`` gear of the motion leaving each state (+1 forward, -1 reverse).

        Examples
        --------
        >>> _example_result([[0, 0, 0], [1, 0, 0], [0, 0, 0]]).directions.tolist()
        [1, -1, -1]
        """
        return self.trajectory.directions

    @property
    def length(self) -> float:
        """Path length in metres (``inf`` when there is no path).

        Examples
        --------
        >>> _example_result([[0, 0, 0], [1, 0, 0]]).length
        1.0
        """
        return self.trajectory.length if len(self.trajectory) else math.inf

    @property
    def cusps(self) -> int:
        """Number of gear changes along the path.

        Examples
        --------
        >>> _example_result([[0, 0, 0], [1, 0, 0], [0, 0, 0]]).cusps
        1
        """
        return self.trajectory.cusps

    @property
    def solved(self) -> bool:
        """True only for an exact solution.

        Examples
        --------
        >>> _example_result([[0, 0, 0], [1, 0, 0]]).solved
        True
        """
        return self.status is Status.EXACT

    @property
    def feasible(self) -> bool:
        """Whether the verifier accepted the path (False when there is no path, or when it was
        not verified).

        Examples
        --------
        >>> _example_result([[0, 0, 0], [1, 0, 0]]).feasible  # made by hand: not verified
        False
        """
        return bool(self.verification is not None and self.verification.feasible)

    @property
    def violations(self) -> dict[str, int]:
        """Violation counts by name (empty when there is no path or it was not verified).

        Examples
        --------
        >>> _example_result([[0, 0, 0], [1, 0, 0]]).violations
        {}
        """
        if self.verification is None:
            return {}
        return dict(self.verification.violations)

    @property
    def s(self) -> NDArray[np.float64]:
        """``(N,)`` arc length (m) of the rear-axle centre from the start to each state.

        Examples
        --------
        >>> import numpy as np
        >>> r = _example_result([[0, 0, 0], [1, 0, 0], [0.5, 0, 0]])
        >>> r.s.tolist()
        [0.0, 1.0, 1.5]
        """
        return np.asarray(self.trajectory.arc_lengths(), dtype=float)

    @property
    def curvature(self) -> NDArray[np.float64]:
        """``(N,)`` signed curvature (1/m) of the motion leaving each state.

        Positive means the wheels are turned left (the car turns counter-clockwise when it
        drives forward), whatever the gear: it is ``d(yaw) / (gear * ds)``, the steering
        curvature, bounded by ``1 / vehicle.min_turning_radius`` on a drivable path.  The last
        state repeats the last motion's value; a state repeated at a cusp takes the next one.

        Examples
        --------
        >>> import numpy as np
        >>> yaw = np.linspace(0, 0.5, 11)
        >>> r = _example_result(np.column_stack([4 * np.sin(yaw), 4 - 4 * np.cos(yaw), yaw]))
        >>> np.round(r.curvature, 3).tolist() == [0.25] * 11
        True
        """
        st = np.asarray(self.states, dtype=float)
        n = len(st)
        if n < 2:
            return np.zeros(n)
        ds = np.asarray(self.trajectory.arc_lengths(), dtype=float)
        step = np.diff(ds)
        dyaw = np.angle(np.exp(1j * np.diff(st[:, 2])))
        gears = np.asarray(self.directions[:-1], dtype=float)
        kappa = np.full(n - 1, np.nan)
        moving = step > 1e-12
        kappa[moving] = dyaw[moving] / (gears[moving] * step[moving])
        # Zero-length motions (a cusp repeats its pose) take the next motion's value, else the
        # previous one's.
        idx = np.where(moving, np.arange(n - 1), n - 1)
        nxt = np.minimum.accumulate(idx[::-1])[::-1]
        fill = np.where(nxt < n - 1, kappa[np.minimum(nxt, n - 2)], np.nan)
        kappa = np.where(moving, kappa, fill)
        if np.any(np.isnan(kappa)):
            prev = np.where(~np.isnan(kappa), np.arange(n - 1), 0)
            prev = np.maximum.accumulate(prev)
            kappa = np.where(np.isnan(kappa), kappa[prev], kappa)
            kappa = np.nan_to_num(kappa, nan=0.0)
        return np.append(kappa, kappa[-1])

    @property
    def cusp_indices(self) -> NDArray[np.intp]:
        """Indices of the states where the gear changes (``len == cusps``).

        Examples
        --------
        >>> _example_result([[0, 0, 0], [1, 0, 0], [0, 0, 0]]).cusp_indices.tolist()
        [1]
        """
        return np.asarray(self.trajectory.cusp_indices, dtype=np.intp)

    @property
    def segments(self) -> list[GearSegment]:
        """The path split at its cusps into stretches of one gear (empty without a path).

        Examples
        --------
        >>> r = _example_result([[0, 0, 0], [1, 0, 0], [0, 0, 0]])
        >>> [(g.start, g.end, g.gear, g.length) for g in r.segments]
        [(0, 1, 1, 1.0), (1, 2, -1, 1.0)]
        """
        n = len(self.states)
        if n == 0:
            return []
        s = self.s
        dirs = self.directions
        cuts = [0, *self.cusp_indices.tolist(), n - 1]
        out = []
        for a, b in itertools.pairwise(cuts):
            if b <= a and n > 1:
                continue
            out.append(GearSegment(int(a), int(b), int(dirs[a]), float(s[b] - s[a])))
        return out

    def body_poses(self) -> NDArray[np.float64]:
        """``(N, n_bodies, 3)`` world poses of every vehicle body along the path.

        Examples
        --------
        >>> _example_result([[0, 0, 0], [1, 0, 0]]).body_poses().shape
        (2, 1, 3)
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
        >>> d = _example_result([[0, 0, 0], [1, 0, 0]]).to_dict("m.yaml")
        >>> d["status"], d["map"], d["s"], d["segments"]
        ('exact', 'm.yaml', [0.0, 1.0], [{'start': 0, 'end': 1, 'gear': 1, 'length': 1.0}])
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
            "s": self.s.tolist(),
            "curvature": self.curvature.tolist(),
            "cusp_indices": self.cusp_indices.tolist(),
            "segments": [seg.to_dict() for seg in self.segments],
        }
        hitch_angles = getattr(self.vehicle, "hitch_angles", None)
        if callable(hitch_angles) and len(traj.states):
            out["hitch_angles"] = np.asarray(hitch_angles(traj.states), dtype=float).tolist()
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


def _example_result(states: Any) -> Result:
    """A result holding ``states`` (for the examples)."""
    import shapely  # noqa: F401  (World needs it loaded)

    from nhplan.vehicles import vehicle
    from nhplan.world import Bounds

    traj = Trajectory.of(np.asarray(states, dtype=float))
    world = World(Bounds(-10, -10, 10, 10), ())
    p0, p1 = Pose(*traj.states[0]), Pose(*traj.states[-1])
    return Result(Status.EXACT, traj, 0.0, "example", "reeds_shepp", None, world,
                  vehicle("car"), p0, p1)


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
