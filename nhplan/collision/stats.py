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
    separation_free, separation_hit
        States the prefilter left open that the separating-axis stage
        (:mod:`nhplan.collision.separation`) proved valid (every open body more than 1 mm from
        every obstacle) / invalid (a body overlapping an obstacle by more than 1 mm).
    fcl_states
        States that still needed FCL (the doubtful band, within 1 mm of touching or where
        the separating-axis stage is off).
    fcl_queries
        FCL collide calls (one per body left open).
    clearance_queries
        States passed to ``clearance``.
    configuration_rejected
        States of an articulated vehicle rejected before the obstacles: a hitch beyond its
        jackknife limit, or two of its own bodies overlapping (see
        :mod:`nhplan.vehicles.articulation`).

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, CollisionChecker, World, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> cc = CollisionChecker(world, vehicle("car")).prepare()
    >>> _ = cc.is_valid([[2.0, 5.0, 0.0], [8.0, 2.0, 0.0], [-1.0, 5.0, 0.0]])
    >>> cc.stats
    CheckerStats(states_checked=3, bounds_rejected=1, prefilter_free=1, prefilter_collision=1,
                 separation_free=0, separation_hit=0, fcl_states=0, fcl_queries=0,
                 clearance_queries=0, configuration_rejected=0)
    """

    states_checked: int = 0
    bounds_rejected: int = 0
    prefilter_free: int = 0
    prefilter_collision: int = 0
    separation_free: int = 0
    separation_hit: int = 0
    fcl_states: int = 0
    fcl_queries: int = 0
    clearance_queries: int = 0
    configuration_rejected: int = 0

    @property
    def prefilter_decided_fraction(self) -> float:
        """Fraction of checked states decided without FCL (bounds, clearance field or the
        separating-axis stage).

        Examples
        --------
        >>> CheckerStats(states_checked=200, fcl_states=5).prefilter_decided_fraction
        0.975
        >>> CheckerStats().prefilter_decided_fraction
        0.0
        """
        if self.states_checked == 0:
            return 0.0
        return 1.0 - self.fcl_states / self.states_checked

    def as_dict(self) -> dict[str, float]:
        """The counters and :attr:`prefilter_decided_fraction`, as planners report them.

        Examples
        --------
        >>> CheckerStats(states_checked=4, prefilter_free=3, fcl_states=1).as_dict()
        {'states_checked': 4, 'bounds_rejected': 0, 'prefilter_free': 3, 'prefilter_collision': 0,
         'separation_free': 0, 'separation_hit': 0, 'fcl_states': 1, 'fcl_queries': 0,
         'clearance_queries': 0, 'configuration_rejected': 0, 'prefilter_decided_fraction': 0.75}
        """
        out: dict[str, float] = dict(asdict(self))
        out["prefilter_decided_fraction"] = self.prefilter_decided_fraction
        return out

    def reset(self) -> None:
        """Set every counter back to zero.

        Examples
        --------
        >>> stats = CheckerStats(states_checked=4, fcl_states=1)
        >>> stats.reset()
        >>> stats == CheckerStats()
        True
        """
        for name in self.__dataclass_fields__:
            setattr(self, name, 0)
