"""Worlds: bounds, obstacles and optional problem data, and readers for map file formats."""

from nhplan.world.model import Bounds, OccupancyGrid, World

__all__ = ["Bounds", "OccupancyGrid", "World"]
