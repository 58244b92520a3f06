"""Vehicle models: parameters, footprints (one rectangle per body) and kinematics."""

from nhplan.vehicles.car import Body, Car, VehicleModel
from nhplan.vehicles.presets import PRESETS, TRAILER_PRESETS, Vehicle, load_vehicle, vehicle
from nhplan.vehicles.rigid import RigidVehicle
from nhplan.vehicles.trailers import CarWithTrailers, Trailer

__all__ = [
    "PRESETS",
    "TRAILER_PRESETS",
    "Body",
    "Car",
    "CarWithTrailers",
    "RigidVehicle",
    "Trailer",
    "Vehicle",
    "VehicleModel",
    "load_vehicle",
    "vehicle",
]
