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
from nhplan.vehicles import Car
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.verify import Verification

__all__ = ["Result", "Status"]


class Status(enum.StrEnum):
    """How a planning call ended."""

    #: A path that reaches the goal exactly (within the goal tolerance).
    EXACT = "exact"
    #: No path to the goal; the states lead to the closest state found.
    APPROXIMATE = "approximate"
    #: No path at all within the time limit (``states`` is empty).
    TIMEOUT = "timeout"
    #: The start pose is in collision or (partly) outside the bounds.
    INVALID_START = "invalid_start"
    #: The goal pose is in collision or (partly) outside the bounds.
    INVALID_GOAL = "invalid_goal"


def _float(x: float | None) -> float | None:
    if x is None:
        return None
    f = float(x)
    return f if math.isfinite(f) else None


@dataclass(frozen=True, eq=False)
class Result:
    """The outcome of :func:`nhplan.plan`.

    Attributes
    ----------
    status
        How planning ended (:class:`Status`).
    states
        ``(N, len(vehicle.state_names))`` states in world coordinates, consecutive states at most
        0.05 m apart, sampled from the exact steering curves (empty when there is no path).
    directions
        ``(N,)`` gear of the motion leaving each state: +1 forward, -1 reverse (the last state
        repeats the gear of the motion that reached it).
    length
        Path length in metres (sum of absolute segment lengths).
    cusps
        Number of gear changes along the path.
    planning_time
        Wall-clock seconds spent in the planner (``solve``), excluding set-up and sampling.
    planner, metric, seed
        What was asked for (``seed`` is ``None`` for an unseeded run).
    stats
        Counters: tree/graph size, checker calls and states, states/s, iterations, ...
    verification
        The independent verifier's judgement (:class:`nhplan.verify.Verification`), or ``None``
        when there is no path to judge.
    world, vehicle, start, goal
        The problem, in the caller's coordinates.
    tree
        ``None`` or an ``(E, 2, 2)`` array of tree/roadmap edges ``[[x0, y0], [x1, y1]]`` for
        drawing (only with ``record_tree=True``).
    """

    status: Status
    states: NDArray[np.float64]
    directions: NDArray[np.int8]
    length: float
    cusps: int
    planning_time: float
    planner: str
    metric: str
    seed: int | None
    world: World
    vehicle: Car
    start: Pose
    goal: Pose
    stats: dict[str, Any] = field(default_factory=dict)
    verification: Verification | None = None
    tree: NDArray[np.float64] | None = None

    @property
    def solved(self) -> bool:
        """True only for an exact solution."""
        return self.status is Status.EXACT

    @property
    def feasible(self) -> bool:
        """Whether the verifier accepted the path (False when there is no path)."""
        return bool(self.verification is not None and self.verification.feasible)

    @property
    def violations(self) -> dict[str, int]:
        """Violation counts by name (empty when feasible or when there is no path)."""
        if self.verification is None:
            return {}
        return dict(self.verification.violations)

    def body_poses(self) -> NDArray[np.float64]:
        """``(N, n_bodies, 3)`` world poses of every vehicle body along the path."""
        if len(self.states) == 0:
            return np.zeros((0, len(self.vehicle.bodies), 3))
        return np.asarray(self.vehicle.body_poses(self.states), dtype=float)

    def to_dict(self, map_path: str | None = None) -> dict[str, Any]:
        """A JSON-ready dict (the ``nhplan plan --out`` format).

        Parameters
        ----------
        map_path
            The map file to record under ``"map"`` (defaults to ``world.source``).
        """
        veh = self.vehicle
        vehicle: dict[str, Any] = {
            "name": veh.name,
            "wheelbase": veh.wheelbase,
            "length": veh.length,
            "width": veh.width,
            "rear_overhang": veh.rear_overhang,
            "min_turning_radius": veh.min_turning_radius,
            "bodies": [{"name": b.name, "rectangle": b.rectangle.as_list()} for b in veh.bodies],
        }
        return {
            "status": self.status.value,
            "planner": self.planner,
            "metric": self.metric,
            "seed": self.seed,
            "planning_time": _float(self.planning_time),
            "length": _float(self.length),
            "cusps": int(self.cusps),
            "feasible": self.feasible,
            "violations": self.violations,
            "map": map_path if map_path is not None else self.world.source,
            "vehicle": vehicle,
            "state_names": list(veh.state_names),
            "states": np.asarray(self.states, dtype=float).tolist(),
            "directions": [int(d) for d in self.directions],
            "body_poses": self.body_poses().tolist(),
        }

    def __repr__(self) -> str:
        return (
            f"Result(status={self.status.value!r}, planner={self.planner!r}, "
            f"metric={self.metric!r}, length={self.length:.3f}, cusps={self.cusps}, "
            f"states={len(self.states)}, planning_time={self.planning_time:.3f}, "
            f"feasible={self.feasible})"
        )
