"""Planner comparisons: problems x planners x metrics x seeds, one process per run, locally or
on a Dask cluster; OMPL benchmark logs, SQLite, CSV and a self-contained HTML report.

>>> from nhplan.compare import compare, build_specs
>>> len(build_specs(["maps/maze.yaml"], ["rrtstar"], ["reeds_shepp", "dubins"], runs=3))
6
"""

from nhplan.compare.api import Comparison, build_specs, compare, expand_maps, parse_problems
from nhplan.compare.records import FIELDS, STATUSES, RunSpec

__all__ = [
    "FIELDS",
    "STATUSES",
    "Comparison",
    "RunSpec",
    "build_specs",
    "compare",
    "expand_maps",
    "parse_problems",
]
