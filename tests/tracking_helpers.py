"""Helpers of the tracking acceptance tests (cars and cars with trailers): the plan of a
shipped map made for tracking, the drive's setting and the arrival criteria they share."""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import nhplan
from nhplan.planning.problem import TRACKING_MARGIN, TRACKING_STEER_RESERVE
from nhplan.tracking import SimulationConfig

MAPS = Path(__file__).resolve().parents[1] / "maps"

#: The start: 0.3 m to the left of the path's first pose, 5 degrees off its heading.
OFFSET = (0.0, 0.3, math.radians(5.0))
#: How close to the path's last pose the drive must end (m, degrees).
FINAL_POSITION, FINAL_HEADING_DEG = 0.15, 3.0


@functools.cache
def plan_for_tracking(name: str) -> tuple[nhplan.World, nhplan.Result]:
    """The map ``name`` and ``nhplan.plan(world, seed=1)`` on it, planned for tracking."""
    world = nhplan.load_world(MAPS / f"{name}.yaml")
    # a generous clock: the seeded plan stops on its work budget, so it is the same under load
    result = nhplan.plan(world, seed=1, time_limit=900.0, margin=TRACKING_MARGIN,
                         steer_reserve=TRACKING_STEER_RESERVE)
    assert result.solved and result.feasible, result
    assert result.stats["stopped_by"] != "time", result.stats
    return world, result


def drive_config(offset: tuple[float, float, float] = OFFSET) -> SimulationConfig:
    """The issue's setting: ``offset``, a 50 ms actuation delay, seed 1."""
    return SimulationConfig(offset=offset, delay=0.05, seed=1)


def check_arrival(metrics: dict[str, Any]) -> None:
    """No contact, and the final pose within :data:`FINAL_POSITION` and
    :data:`FINAL_HEADING_DEG` of the path's last pose."""
    assert metrics["contact"] is False, metrics
    assert metrics["final_position_error"] <= FINAL_POSITION, metrics
    assert math.degrees(metrics["final_heading_error"]) <= FINAL_HEADING_DEG, metrics
