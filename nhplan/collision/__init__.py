"""Collision checking of vehicle footprints against a world's obstacles and bounds.

:class:`CollisionChecker` is the entry point.  python-fcl is imported only by
:mod:`nhplan.collision.fcl_model`, and only when a checker is built, so importing nhplan stays
fast.  :func:`motion_margin` gives the margin that makes discrete checks of a
curvature-bounded motion exact.
"""

from nhplan.collision.checker import CollisionChecker
from nhplan.collision.margin import motion_margin, rectangle_motion_margin
from nhplan.collision.stats import CheckerStats

__all__ = ["CheckerStats", "CollisionChecker", "motion_margin", "rectangle_motion_margin"]
