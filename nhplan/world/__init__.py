"""Worlds: bounds, obstacles and optional problem data, and readers for map file formats."""

from nhplan.limits import Limits
from nhplan.world.generate import random_world
from nhplan.world.io.ros_map import load_ros_image
from nhplan.world.io.scenario import Scenario
from nhplan.world.loader import FORMATS, detect_format, load_scenarios, load_world
from nhplan.world.model import Bounds, OccupancyGrid, World

__all__ = [
    "FORMATS",
    "Bounds",
    "Limits",
    "OccupancyGrid",
    "Scenario",
    "World",
    "detect_format",
    "load_ros_image",
    "load_scenarios",
    "load_world",
    "random_world",
]
