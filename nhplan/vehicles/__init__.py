"""Vehicle models: parameters, footprints (one rectangle per body) and kinematics."""

from nhplan.vehicles.car import Body, Car, VehicleModel
from nhplan.vehicles.presets import PRESETS, load_vehicle, vehicle
from nhplan.vehicles.rigid import RigidVehicle

__all__ = ["PRESETS", "Body", "Car", "RigidVehicle", "VehicleModel", "load_vehicle", "vehicle"]
