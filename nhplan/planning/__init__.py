"""Planning: :func:`plan` over OMPL's geometric planners, and its :class:`Result`.

Only :mod:`nhplan.planning.ompl_backend` imports ompl, and only when :func:`plan` runs.
"""

from nhplan.planning.api import plan
from nhplan.planning.registry import METRICS, PLANNERS
from nhplan.planning.result import Result, Status

__all__ = ["METRICS", "PLANNERS", "Result", "Status", "plan"]
