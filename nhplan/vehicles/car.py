"""The kinematic car (bicycle model, rear-axle reference) and its rectangular footprint.

State ``(x, y, yaw)`` of the rear-axle centre; controls ``(v, steer)``::

    x'   = v cos(yaw)
    y'   = v sin(yaw)
    yaw' = v / L tan(steer)

Every vehicle model exposes the same small contract (see :class:`VehicleModel`), so that a car
pulling trailers later adds bodies and hitch states without changing collision or rendering.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.errors import InputError
from nhplan.geometry import Rectangle, finite_float

__all__ = ["Body", "Car", "VehicleModel", "pose_states"]


@dataclass(frozen=True, slots=True)
class Body:
    """One rigid body of a vehicle: a name and a rectangle in the body's own frame.

    The body frame's origin is the body's reference point (for a car, the rear-axle centre),
    with +x pointing forward.

    Examples
    --------
    >>> from nhplan.geometry import Rectangle
    >>> Body("car", Rectangle(-0.5, -1.0, 3.5, 1.0))
    Body(name='car', rectangle=Rectangle(xmin=-0.5, ymin=-1.0, xmax=3.5, ymax=1.0))
    """

    name: str
    rectangle: Rectangle


@runtime_checkable
class VehicleModel(Protocol):
    """What planners, collision checking and rendering need to know about a vehicle.

    Examples
    --------
    :class:`Car` is one (the protocol is checked at run time by attribute names only):

    >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5, min_turning_radius=5.0)
    >>> isinstance(car, VehicleModel)
    True
    """

    @property
    def name(self) -> str:  # read-only, so frozen dataclasses such as Car satisfy it
        """A label used in outputs.

        Examples
        --------
        >>> from nhplan.vehicles import PRESETS
        >>> PRESETS["tpcap"].name
        'tpcap'
        """
        ...

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state's columns; the first three are the pose ``x, y, yaw``.

        Examples
        --------
        >>> from nhplan.vehicles import PRESETS
        >>> PRESETS["car"].state_names
        ('x', 'y', 'yaw')
        """
        ...

    @property
    def bodies(self) -> tuple[Body, ...]:
        """The rigid bodies to draw and check, in the order of :meth:`body_poses`.

        Examples
        --------
        >>> from nhplan.vehicles import PRESETS
        >>> [body.name for body in PRESETS["car"].bodies]
        ['car']
        """
        ...

    @property
    def min_turning_radius(self) -> float:
        """Smallest turning radius of the reference point (m).

        Examples
        --------
        >>> from nhplan.vehicles import PRESETS
        >>> round(PRESETS["tpcap"].min_turning_radius, 4)
        3.0056
        """
        ...

    def body_poses(self, states: ArrayLike) -> NDArray[np.float64]:
        """World poses ``(N, n_bodies, 3)`` of every body for states ``(N, len(state_names))``.

        Examples
        --------
        >>> from nhplan.vehicles import PRESETS
        >>> PRESETS["car"].body_poses([[1.0, 2.0, 0.5]]).shape
        (1, 1, 3)
        """
        ...


def _check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    f = finite_float(value, name)
    if f < 0 or (f == 0 and not allow_zero):
        raise InputError(f"must be {'>= 0' if allow_zero else '> 0'}, got {f}", field=name)
    return f


@dataclass(frozen=True)
class Car:
    """A kinematic car with a rectangular footprint around its rear-axle reference pose.

    Give either ``max_steer`` or ``min_turning_radius``; the other is derived
    (``min_turning_radius = wheelbase / tan(max_steer)``).

    Parameters
    ----------
    wheelbase
        Distance rear axle to front axle (m), > 0.
    length, width
        Outer size of the footprint rectangle (m), > 0.
    rear_overhang
        Rear axle to rear bumper (m), >= 0 and < ``length``.
    max_steer
        Steering limit (rad), in ``(0, pi/2)``.
    min_turning_radius
        Turning radius of the rear-axle centre at full lock (m), > 0.
    name
        A label used in outputs.
    max_speed
        Speed bound (m/s) for kinodynamic planning and tracking.

    Examples
    --------
    >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5, min_turning_radius=5.0)
    >>> round(car.max_steer, 6)
    0.463648
    >>> car.footprint
    Rectangle(xmin=-0.5, ymin=-1.0, xmax=3.5, ymax=1.0)
    >>> Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'max_steer': give max_steer or min_turning_radius
    """

    wheelbase: float
    length: float
    width: float
    rear_overhang: float
    # Either may be omitted (None) on construction; after __post_init__ both are floats.
    max_steer: float = None  # type: ignore[assignment]
    min_turning_radius: float = None  # type: ignore[assignment]
    name: str = "custom"
    max_speed: float = 2.0
    _footprint: Rectangle = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for fname in ("wheelbase", "length", "width", "max_speed"):
            object.__setattr__(self, fname, _check_positive(fname, getattr(self, fname)))
        ro = _check_positive("rear_overhang", self.rear_overhang, allow_zero=True)
        object.__setattr__(self, "rear_overhang", ro)
        if ro >= self.length:
            raise InputError(
                f"must be less than length ({self.length}), got {ro}", field="rear_overhang"
            )
        steer: float | None = self.max_steer
        radius: float | None = self.min_turning_radius
        if steer is not None:
            steer = _check_positive("max_steer", steer)
            if steer >= math.pi / 2:
                raise InputError(f"must be below pi/2 (90 degrees), got {steer}", field="max_steer")
            derived = self.wheelbase / math.tan(steer)
            if radius is not None:
                radius = _check_positive("min_turning_radius", radius)
                if not math.isclose(radius, derived, rel_tol=1e-6):
                    raise InputError(
                        f"{radius} disagrees with wheelbase/tan(max_steer) = {derived:.6g}",
                        field="min_turning_radius",
                    )
            radius = derived
        elif radius is not None:
            radius = _check_positive("min_turning_radius", radius)
            steer = math.atan(self.wheelbase / radius)
        else:
            raise InputError("give max_steer or min_turning_radius", field="max_steer")
        object.__setattr__(self, "max_steer", float(steer))
        object.__setattr__(self, "min_turning_radius", float(radius))
        object.__setattr__(
            self,
            "_footprint",
            Rectangle(-ro, -self.width / 2, self.length - ro, self.width / 2),
        )

    # --- geometry -------------------------------------------------------------------------
    @property
    def front_overhang(self) -> float:
        """Front axle to front bumper (m); negative if the front axle lies outside the body.

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.front_overhang
        1.0
        """
        return self.length - self.rear_overhang - self.wheelbase

    @property
    def footprint(self) -> Rectangle:
        """The footprint rectangle in the rear-axle frame.

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.footprint.as_list()
        [-0.5, -1.0, 3.5, 1.0]
        """
        return self._footprint

    @property
    def state_names(self) -> tuple[str, ...]:
        """The state columns: the pose of the rear-axle centre.

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.state_names
        ('x', 'y', 'yaw')
        """
        return ("x", "y", "yaw")

    @property
    def control_names(self) -> tuple[str, ...]:
        """The controls of :meth:`derivative`: speed (m/s) and steering angle (rad).

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.control_names
        ('v', 'steer')
        """
        return ("v", "steer")

    @property
    def bodies(self) -> tuple[Body, ...]:
        """One body, ``"car"``, whose rectangle is :attr:`footprint`.

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.bodies[0].name, car.bodies[0].rectangle == car.footprint
        ('car', True)
        """
        return (Body("car", self._footprint),)

    @property
    def max_curvature(self) -> float:
        """``1 / min_turning_radius`` (1/m).

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.max_curvature
        0.2
        """
        return 1.0 / self.min_turning_radius

    def body_poses(self, states: ArrayLike) -> NDArray[np.float64]:
        """World poses ``(N, 1, 3)`` of the single body: the states themselves.

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.body_poses([[1.0, 2.0, 0.5], [0.0, 0.0, 0.0]])
        array([[[1. , 2. , 0.5]],
        <BLANKLINE>
               [[0. , 0. , 0. ]]])
        """
        s = np.asarray(states, dtype=float).reshape(-1, 3)
        return s[:, None, :].copy()

    # --- kinematics -----------------------------------------------------------------------
    def derivative(self, state: ArrayLike, control: ArrayLike) -> NDArray[np.float64]:
        """Time derivative of ``state`` (..., 3) under ``control`` (..., 2) = ``(v, steer)``.

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.derivative([0.0, 0.0, 0.0], [2.0, 0.0])
        array([2., 0., 0.])
        >>> car.derivative([[0.0, 0.0, 0.0]], [[1.0, car.max_steer]]).round(6)
        array([[1. , 0. , 0.2]])
        """
        s = np.asarray(state, dtype=float)
        u = np.asarray(control, dtype=float)
        v, steer = u[..., 0], u[..., 1]
        yaw = s[..., 2]
        return np.stack(
            [v * np.cos(yaw), v * np.sin(yaw), v / self.wheelbase * np.tan(steer)], axis=-1
        )

    def to_dict(self) -> dict[str, object]:
        """Plain parameters, as written to JSON outputs.

        Examples
        --------
        >>> car = Car(wheelbase=2.5, length=4.0, width=2.0, rear_overhang=0.5,
        ...           min_turning_radius=5.0)
        >>> car.to_dict()
        {'name': 'custom', 'wheelbase': 2.5, 'length': 4.0, 'width': 2.0, 'rear_overhang': 0.5,
         'max_steer': 0.4636476090008061, 'min_turning_radius': 5.0}
        """
        return {
            "name": self.name,
            "wheelbase": self.wheelbase,
            "length": self.length,
            "width": self.width,
            "rear_overhang": self.rear_overhang,
            "max_steer": self.max_steer,
            "min_turning_radius": self.min_turning_radius,
        }


def pose_states(vehicle: VehicleModel, poses: ArrayLike) -> NDArray[np.float64]:
    """States ``(n, len(state_names))`` for poses ``(n, 3)``: any further state (a trailer's
    heading) equal to the pose's yaw, i.e. a car with trailers standing in line.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> pose_states(vehicle("car-trailer"), [[1.0, 2.0, 0.5]]).tolist()
    [[1.0, 2.0, 0.5, 0.5]]
    >>> pose_states(vehicle("car"), [1.0, 2.0, 0.5]).tolist()
    [[1.0, 2.0, 0.5]]
    """
    p = np.asarray(poses, dtype=float).reshape(-1, 3)
    extra = len(vehicle.state_names) - 3
    return np.concatenate([p, np.repeat(p[:, 2:3], extra, axis=1)], axis=1)
