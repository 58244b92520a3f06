"""nhplan: motion planning for non-holonomic vehicles.

Exact Dubins and Reeds-Shepp metrics, OMPL planners over them, footprint collision checking
through FCL, readers for the map formats users already have, and a command-line front end.
"""

from nhplan.collision import CheckerStats, CollisionChecker
from nhplan.errors import InputError, MapFormatError, NhplanError, PlannerError
from nhplan.geometry import Pose, Rectangle, wrap_angle
from nhplan.limits import Limits
from nhplan.metrics import (
    DubinsMetric,
    ReedsSheppMetric,
    SteeringPath,
    dubins_distance,
    dubins_path,
    reeds_shepp_distance,
    reeds_shepp_path,
    se2_distance,
    so2_distance,
    so3_distance,
)
from nhplan.planning import (
    GoalRegion,
    Planner,
    PlannerConfig,
    Problem,
    Result,
    Status,
    plan,
)
from nhplan.trajectory import Trajectory
from nhplan.vehicles import (
    PRESETS,
    TRAILER_PRESETS,
    Body,
    Car,
    CarWithTrailers,
    RigidVehicle,
    Trailer,
    VehicleModel,
    load_vehicle,
    vehicle,
)
from nhplan.verify import Verification, verify
from nhplan.world import Bounds, OccupancyGrid, Scenario, World, load_scenarios, load_world

__version__ = "0.1.0"

__all__ = [
    "PRESETS",
    "TRAILER_PRESETS",
    "Body",
    "Bounds",
    "Car",
    "CarWithTrailers",
    "CheckerStats",
    "CollisionChecker",
    "DubinsMetric",
    "GoalRegion",
    "InputError",
    "Limits",
    "MapFormatError",
    "NhplanError",
    "OccupancyGrid",
    "Planner",
    "PlannerConfig",
    "PlannerError",
    "Pose",
    "Problem",
    "Rectangle",
    "ReedsSheppMetric",
    "Result",
    "RigidVehicle",
    "Scenario",
    "Status",
    "SteeringPath",
    "Trailer",
    "Trajectory",
    "VehicleModel",
    "Verification",
    "World",
    "__version__",
    "dubins_distance",
    "dubins_path",
    "load_scenarios",
    "load_vehicle",
    "load_world",
    "plan",
    "reeds_shepp_distance",
    "reeds_shepp_path",
    "se2_distance",
    "so2_distance",
    "so3_distance",
    "vehicle",
    "verify",
    "wrap_angle",
]
