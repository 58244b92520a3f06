"""A planning problem read from a file: a world with start and goal, plus its reference data."""

from __future__ import annotations

from dataclasses import dataclass

from nhplan.world.model import World

__all__ = ["Scenario"]


@dataclass(frozen=True, eq=False)
class Scenario:
    """One problem of a scenario file.

    Attributes
    ----------
    world
        The map, with ``start`` and ``goal`` set.
    index
        0-based position of the problem in its file.
    bucket
        The file's difficulty bucket (MovingAI), 0 where the format has none.
    optimal_length
        The file's reference length in metres (MovingAI: the optimal *grid* path with octile
        moves, scaled by the cell size; it ignores the vehicle), ``None`` if the file gives none.
    source
        The scenario file.

    Examples
    --------
    >>> from nhplan.world import load_scenarios
    >>> scen = load_scenarios("data/scenarios/tpcap/Case1.csv")[0]
    >>> scen.index, scen.bucket, scen.optimal_length, scen.world.vehicle.name
    (0, 0, None, 'tpcap')
    """

    world: World
    index: int
    bucket: int = 0
    optimal_length: float | None = None
    source: str | None = None

    def __repr__(self) -> str:
        w = self.world
        return (
            f"Scenario(index={self.index}, bucket={self.bucket}, world={w.name!r}, "
            f"start={w.start}, goal={w.goal}, optimal_length={self.optimal_length})"
        )
