"""nhplan: motion planning for non-holonomic vehicles.

Exact Dubins and Reeds-Shepp metrics, OMPL planners over them, footprint collision checking
through FCL, readers for the map formats users already have, and a command-line front end.
"""

from nhplan.collision import CheckerStats, CollisionChecker
from nhplan.errors import InputError, MapFormatError, NhplanError, PlannerError
from nhplan.geometry import Pose, Rectangle, wrap_angle
from nhplan.planning import Result, Status, plan
from nhplan.vehicles import PRESETS, Body, Car, VehicleModel, load_vehicle, vehicle
from nhplan.verify import Verification, verify
from nhplan.world import Bounds, OccupancyGrid, Scenario, World, load_scenarios, load_world

__version__ = "0.1.0"

__all__ = [
    "PRESETS",
    "Body",
    "Bounds",
    "Car",
    "CheckerStats",
    "CollisionChecker",
    "InputError",
    "MapFormatError",
    "NhplanError",
    "OccupancyGrid",
    "PlannerError",
    "Pose",
    "Rectangle",
    "Result",
    "Scenario",
    "Status",
    "VehicleModel",
    "Verification",
    "World",
    "__version__",
    "load_scenarios",
    "load_vehicle",
    "load_world",
    "plan",
    "vehicle",
    "verify",
    "wrap_angle",
]
