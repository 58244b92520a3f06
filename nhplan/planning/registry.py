"""Names of the planners and metrics :func:`nhplan.plan` accepts, with one-line descriptions.

Plain data (no OMPL import), so the CLI can list them without loading the planning backend.

Post-processing: ``plan(..., simplify=True)`` (the default, and the CLI's) runs OMPL's
``PathSimplifier.simplifyMax`` on an exact path - shortcuts along the exact steering curves -
and keeps the result only if every one of its motions passes the collision check again.

Reproducibility: a seeded run of an anytime planner stops by a work budget (see
:mod:`nhplan.planning.api`); PRM and PRM* are multi-threaded inside OMPL and stop by the
wall clock only, so their seeded runs are not guaranteed to repeat.
"""

from __future__ import annotations

__all__ = [
    "ANYTIME_PLANNERS",
    "AUTO_PLANNERS",
    "DEFAULT_METRIC",
    "DEFAULT_PLANNER",
    "METRICS",
    "PLANNERS",
    "POST_PROCESSING",
]

#: Planner name -> one-line description.
PLANNERS: dict[str, str] = {
    "auto": "the default: hybrid-astar for reeds_shepp (solves every TPCAP case), rrtstar "
    "for dubins, aorrtc for se2",
    "rrt": "RRT: one tree grown from the start towards random samples; first path, not optimal",
    "rrtconnect": "RRT-Connect: two trees that greedily connect; fastest first path, not optimal",
    "rrtstar": "RRT*: asymptotically optimal RRT that rewires its tree; anytime",
    "informed_rrtstar": "Informed RRT*: RRT* that samples only where a shorter path can lie",
    "prm": "PRM: multi-query roadmap of random samples; finds a path, not optimal",
    "prmstar": "PRM*: PRM with the connection radius that makes it asymptotically optimal",
    "bitstar": "BIT*: batch-informed trees, an anytime optimal search over sample batches",
    "fmt": "FMT*: fast marching tree over a fixed sample set (one batch, then stops)",
    "kpiece": "KPIECE: tree expanded through a grid projection of the state space; not optimal",
    "aorrtc": "AORRTC: asymptotically optimal RRT-Connect; RRT-Connect's fast first path, "
    "then anytime shortening",
    "hybrid-astar": "Hybrid A*: lattice search with RS analytic expansion and an obstacle-aware "
    "heuristic, then RS shortcuts; deterministic, made for parking (reeds_shepp only)",
}

#: Planners that keep improving a solution until the time limit or work budget ends.
ANYTIME_PLANNERS: frozenset[str] = frozenset(
    {"rrtstar", "informed_rrtstar", "prmstar", "bitstar", "aorrtc"}
)

#: Metric name -> one-line description.
METRICS: dict[str, str] = {
    "dubins": "Dubins curves: forward only, bounded curvature (the car's minimum turning radius)",
    "reeds_shepp": "Reeds-Shepp curves: forward and reverse with cusps, bounded curvature",
    "se2": "straight lines in (x, y, yaw), ignoring the car's constraints (lecture PRM baseline)",
}

#: What ``"auto"`` plans with, per metric (measured by ``benchmarks/planning.py``: on TPCAP
#: Cases 1-12 hybrid-astar solved 36/36 runs, aorrtc 33/36, rrtconnect 33/36, bitstar 30/36,
#: rrtstar 28/36; AORRTC cannot use the asymmetric Dubins metric and RRT-Connect often fails
#: to connect its two Dubins trees).
AUTO_PLANNERS: dict[str, str] = {
    "reeds_shepp": "hybrid-astar",
    "dubins": "rrtstar",
    "se2": "aorrtc",
}

DEFAULT_PLANNER = "auto"
DEFAULT_METRIC = "reeds_shepp"

#: Post-processing option -> one-line description.
POST_PROCESSING: dict[str, str] = {
    "simplify": "OMPL PathSimplifier shortcuts along the exact curves, re-checked; on by default",
}
