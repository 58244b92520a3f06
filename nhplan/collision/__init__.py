"""Collision checking of vehicle footprints against a world's obstacles and bounds.

:class:`CollisionChecker` is the entry point.  python-fcl is imported only by
:mod:`nhplan.collision.fcl_model`, and only when a checker is built, so importing nhplan stays
fast.
"""

from nhplan.collision.checker import CheckerStats, CollisionChecker

__all__ = ["CheckerStats", "CollisionChecker"]
