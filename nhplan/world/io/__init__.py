"""Readers for map file formats, one module per format (see :mod:`nhplan.world.loader`)."""

from nhplan.world.io.cells import grid_rectangles, grid_to_boxes
from nhplan.world.io.movingai import read_movingai_map, read_movingai_scen
from nhplan.world.io.nhplan_yaml import read_nhplan_yaml
from nhplan.world.io.ros_map import load_ros_image, read_ros_map
from nhplan.world.io.scenario import Scenario
from nhplan.world.io.tpcap import read_tpcap

__all__ = [
    "Scenario",
    "grid_rectangles",
    "grid_to_boxes",
    "load_ros_image",
    "read_movingai_map",
    "read_movingai_scen",
    "read_nhplan_yaml",
    "read_ros_map",
    "read_tpcap",
]
