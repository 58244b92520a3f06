"""The picklable planning job handed to the planning process, and the outcome it returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nhplan.vehicles import Car
from nhplan.world import World

__all__ = ["Job", "Outcome"]


@dataclass(frozen=True)
class Job:
    """A planning problem in the local frame plus the settings (picklable)."""

    world: World
    vehicle: Car
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    planner: str
    metric: str
    time_limit: float
    seed: int | None
    resolution: float
    margin: float
    simplify: bool
    max_checks: int | None
    improve_checks: int | None
    record_tree: bool
    verbose: bool
    planner_options: dict[str, Any] = field(default_factory=dict)
    motion_validation: str = "batch"


@dataclass
class Outcome:
    """What :func:`run` returns (plain data, local frame)."""

    status: str
    states: np.ndarray
    directions: np.ndarray
    length: float
    cusps: int
    planning_time: float
    stats: dict[str, Any]
    tree: np.ndarray | None = None
