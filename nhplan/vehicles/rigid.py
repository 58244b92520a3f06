"""A car with further bodies rigidly mounted on it: a bull bar, a roof-rack overhang, a bike rack.

Every body is a rectangle in the car's rear-axle frame, so every body's world pose is the
car's state itself; a rigid vehicle steers and turns exactly like its car, and the motion
margin of :func:`nhplan.collision.motion_margin` holds over all its corners.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.errors import InputError
from nhplan.vehicles.car import Body, Car

__all__ = ["RigidVehicle"]


@dataclass(frozen=True)
class RigidVehicle:
    """A :class:`Car` plus rigidly attached bodies, each a rectangle in the rear-axle frame.

    Parameters
    ----------
    car
        The car that carries the attachments (its footprint is the first body).
    attachments
        Further bodies; their rectangles are in the car's rear-axle frame.
    name
        A label for outputs (default: the car's name with ``+`` and the attachments' names).

    Examples
    --------
    >>> from nhplan.geometry import Rectangle
    >>> from nhplan.vehicles import vehicle
    >>> car = vehicle("car")
    >>> bar = Body("bull_bar", Rectangle(car.length - car.rear_overhang, -0.8,
    ...                                  car.length - car.rear_overhang + 0.3, 0.8))
    >>> v = RigidVehicle(car, (bar,))
    >>> v.name, [b.name for b in v.bodies], v.body_poses([[1.0, 2.0, 0.5]]).shape
    ('car+bull_bar', ['car', 'bull_bar'], (1, 2, 3))
    """

    car: Car
    attachments: tuple[Body, ...]
    name: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.car, Car):
            raise InputError(f"expected a Car, got {type(self.car).__name__}", field="car")
        extra = tuple(self.attachments)
        if not extra or not all(isinstance(b, Body) for b in extra):
            raise InputError("give one or more Body attachments", field="attachments")
        names = [b.name for b in (*self.car.bodies, *extra)]
        if len(set(names)) != len(names):
            raise InputError(f"body names must be unique, got {names}", field="attachments")
        object.__setattr__(self, "attachments", extra)
        if not self.name:
            object.__setattr__(self, "name", "+".join([self.car.name, *(b.name for b in extra)]))

    @property
    def state_names(self) -> tuple[str, ...]:
        """The car's state names: ``("x", "y", "yaw")``.

        Examples
        --------
        >>> from nhplan.geometry import Rectangle
        >>> from nhplan.vehicles import vehicle
        >>> bar = Body("bull_bar", Rectangle(3.65, -0.8, 3.95, 0.8))
        >>> v = RigidVehicle(vehicle("car"), (bar,))
        >>> v.state_names
        ('x', 'y', 'yaw')
        """
        return self.car.state_names

    @property
    def bodies(self) -> tuple[Body, ...]:
        """The car's body, then the attachments.

        Examples
        --------
        >>> from nhplan.geometry import Rectangle
        >>> from nhplan.vehicles import vehicle
        >>> bar = Body("bull_bar", Rectangle(3.65, -0.8, 3.95, 0.8))
        >>> v = RigidVehicle(vehicle("car"), (bar,))
        >>> [(b.name, b.rectangle.xmax) for b in v.bodies]
        [('car', 3.65), ('bull_bar', 3.95)]
        """
        return (*self.car.bodies, *self.attachments)

    @property
    def min_turning_radius(self) -> float:
        """The car's turning radius (m).

        Examples
        --------
        >>> from nhplan.geometry import Rectangle
        >>> from nhplan.vehicles import vehicle
        >>> bar = Body("bull_bar", Rectangle(3.65, -0.8, 3.95, 0.8))
        >>> v = RigidVehicle(vehicle("car"), (bar,))
        >>> v.min_turning_radius == v.car.min_turning_radius, round(v.min_turning_radius, 3)
        (True, 3.947)
        """
        return self.car.min_turning_radius

    def body_poses(self, states: ArrayLike) -> NDArray[np.float64]:
        """World poses ``(N, n_bodies, 3)``: every body sits at the state itself.

        Examples
        --------
        >>> from nhplan.geometry import Rectangle
        >>> from nhplan.vehicles import vehicle
        >>> bar = Body("bull_bar", Rectangle(3.65, -0.8, 3.95, 0.8))
        >>> v = RigidVehicle(vehicle("car"), (bar,))
        >>> v.body_poses([[1.0, 2.0, 0.5], [3.0, 4.0, -1.0]]).tolist()
        [[[1.0, 2.0, 0.5], [1.0, 2.0, 0.5]], [[3.0, 4.0, -1.0], [3.0, 4.0, -1.0]]]
        """
        s = np.asarray(states, dtype=float).reshape(-1, 3)
        return np.repeat(s[:, None, :], len(self.bodies), axis=1)

    def to_dict(self) -> dict[str, object]:
        """Plain parameters, as written to JSON outputs (the car's, with this vehicle's name).

        Examples
        --------
        >>> from nhplan.geometry import Rectangle
        >>> from nhplan.vehicles import vehicle
        >>> bar = Body("bull_bar", Rectangle(3.65, -0.8, 3.95, 0.8))
        >>> v = RigidVehicle(vehicle("car"), (bar,))
        >>> d = v.to_dict()
        >>> d["name"], d["car"], d["wheelbase"]
        ('car+bull_bar', 'car', 2.7)
        """
        out = dict(self.car.to_dict())
        out["name"] = self.name
        out["car"] = self.car.name
        return out
