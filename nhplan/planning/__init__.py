"""Planning: one contract for every planner, the reusable :class:`Planner` and :func:`plan`.

``problem`` (what to plan: :class:`Problem`, :class:`GoalRegion`; how: :class:`PlannerConfig`),
``backend`` (the contract), ``registry`` (names and capabilities), ``planner`` and ``api``
(the front doors), ``isolation`` (forked children), ``result`` (:class:`Status`,
:class:`Result`), ``ompl/`` (the only folder importing ompl) and ``hybrid/`` (Hybrid A*).
"""

from nhplan.planning.api import plan
from nhplan.planning.planner import Planner
from nhplan.planning.problem import GoalRegion, PlannerConfig, Problem
from nhplan.planning.registry import METRICS, PLANNERS, SPECS, PlannerSpec
from nhplan.planning.result import Result, Status

__all__ = [
    "METRICS",
    "PLANNERS",
    "SPECS",
    "GoalRegion",
    "Planner",
    "PlannerConfig",
    "PlannerSpec",
    "Problem",
    "Result",
    "Status",
    "plan",
]
