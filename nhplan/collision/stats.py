"""Counters a :class:`~nhplan.collision.CollisionChecker` keeps (planners report rates)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

__all__ = ["CheckerStats"]


@dataclass
class CheckerStats:
    """Counters of a :class:`CollisionChecker` since construction or :meth:`reset`.

    Attributes
    ----------
    states_checked
        States passed to ``is_valid`` / ``is_state_valid``.
    bounds_rejected
        States rejected because a body leaves the bounds.
    prefilter_free, prefilter_collision
        States decided valid / invalid by the clearance field alone.
    fcl_states
        States that needed FCL (the doubtful band).
    fcl_queries
        FCL collide calls (one per doubtful body).
    clearance_queries
        States passed to ``clearance``.
    """

    states_checked: int = 0
    bounds_rejected: int = 0
    prefilter_free: int = 0
    prefilter_collision: int = 0
    fcl_states: int = 0
    fcl_queries: int = 0
    clearance_queries: int = 0

    @property
    def prefilter_decided_fraction(self) -> float:
        """Fraction of checked states decided without FCL (bounds or clearance field)."""
        if self.states_checked == 0:
            return 0.0
        return 1.0 - self.fcl_states / self.states_checked

    def as_dict(self) -> dict[str, float]:
        out: dict[str, float] = dict(asdict(self))
        out["prefilter_decided_fraction"] = self.prefilter_decided_fraction
        return out

    def reset(self) -> None:
        for name in self.__dataclass_fields__:
            setattr(self, name, 0)
