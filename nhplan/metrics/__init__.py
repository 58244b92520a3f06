"""Metrics and steering functions: exact Dubins and Reeds-Shepp paths, naive SO(2)/SE(2)/SO(3).

The compiled Dubins/Reeds-Shepp kernels (numba) load on the first call, not on import.
"""

from nhplan.metrics.dubins import DUBINS_WORDS, DubinsMetric, dubins_distance, dubins_path
from nhplan.metrics.naive import se2_distance, so2_distance, so3_distance
from nhplan.metrics.path import SteeringPath
from nhplan.metrics.reeds_shepp import ReedsSheppMetric, reeds_shepp_distance, reeds_shepp_path

__all__ = [
    "DUBINS_WORDS",
    "DubinsMetric",
    "ReedsSheppMetric",
    "SteeringPath",
    "dubins_distance",
    "dubins_path",
    "reeds_shepp_distance",
    "reeds_shepp_path",
    "se2_distance",
    "so2_distance",
    "so3_distance",
]
