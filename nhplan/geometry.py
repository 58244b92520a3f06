"""Planar geometry: poses, angle wrapping, SE(2) transforms and oriented rectangles.

Conventions: SI units, radians, yaw measured counter-clockwise from +x, and every yaw that
nhplan hands out is wrapped to ``[-pi, pi)``.  Arrays of poses have shape ``(N, 3)`` with columns
``x, y, yaw``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.errors import InputError

__all__ = [
    "Pose",
    "Rectangle",
    "as_poses",
    "finite_float",
    "rectangle_corners",
    "to_local",
    "to_world",
    "wrap_angle",
]

FloatArray = NDArray[np.float64]


def wrap_angle(angle: ArrayLike) -> Any:
    """Wrap angles to ``[-pi, pi)``.

    Works on scalars (returns a float) and arrays (returns an array of the same shape).

    >>> wrap_angle(math.pi)
    -3.141592653589793
    """
    a = np.asarray(angle, dtype=float)
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    # mod can round up to exactly 2*pi for inputs just below -pi; keep the half-open interval.
    w = np.where(w >= np.pi, w - 2.0 * np.pi, w)
    if w.ndim == 0:
        return float(w)
    return w


def finite_float(value: object, field: str) -> float:
    """``value`` as a finite float, else :class:`~nhplan.errors.InputError` naming ``field``.

    Examples
    --------
    >>> finite_float("2.5", "radius")
    2.5
    >>> finite_float("inf", "radius")
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'radius': must be finite, got inf
    """
    try:
        f = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        text = repr(value)
        text = text if len(text) <= 40 else text[:37] + "..."
        raise InputError(f"must be a number, got {text}", field=field) from None
    except OverflowError:
        raise InputError("must be finite, got a number too large", field=field) from None
    if not math.isfinite(f):
        raise InputError(f"must be finite, got {f}", field=field)
    return f


@dataclass(frozen=True, slots=True)
class Pose:
    """A planar pose of a vehicle's reference point (the rear-axle centre).

    ``yaw`` is wrapped to ``[-pi, pi)`` on construction.  Non-finite values raise
    :class:`~nhplan.errors.InputError`.

    Examples
    --------
    >>> p = Pose(1.0, 2.0, 3 * math.pi / 2)
    >>> p
    Pose(x=1.0, y=2.0, yaw=-1.5707963267948966)
    >>> x, y, yaw = p
    >>> x, y
    (1.0, 2.0)
    """

    x: float
    y: float
    yaw: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "yaw"):
            object.__setattr__(self, name, finite_float(getattr(self, name), name))
        object.__setattr__(self, "yaw", wrap_angle(self.yaw))

    @classmethod
    def of(cls, value: Pose | Sequence[float] | ArrayLike) -> Pose:
        """Build a pose from a ``Pose`` or a sequence ``(x, y, yaw)``.

        Examples
        --------
        >>> Pose.of([0, 1, 0.5])
        Pose(x=0.0, y=1.0, yaw=0.5)
        >>> Pose.of((0, 1))
        Traceback (most recent call last):
        ...
        nhplan.errors.InputError: a pose needs 3 numbers (x, y, yaw), got 2
        """
        if isinstance(value, Pose):
            return value
        arr = np.asarray(value, dtype=float).reshape(-1)
        if arr.shape != (3,):
            raise InputError(f"a pose needs 3 numbers (x, y, yaw), got {arr.size}")
        return cls(float(arr[0]), float(arr[1]), float(arr[2]))

    def as_array(self) -> FloatArray:
        """The pose as a ``(3,)`` float array.

        Examples
        --------
        >>> Pose(1, 2, 0.5).as_array()
        array([1. , 2. , 0.5])
        """
        return np.array([self.x, self.y, self.yaw])

    def __iter__(self) -> Iterator[float]:
        yield self.x
        yield self.y
        yield self.yaw


def as_poses(states: ArrayLike, *, name: str = "states") -> FloatArray:
    """Validate and return ``states`` as a float array of shape ``(N, 3)``.

    A single pose of shape ``(3,)`` becomes ``(1, 3)``.  Raises
    :class:`~nhplan.errors.InputError` on a wrong shape or non-finite values.

    Examples
    --------
    >>> as_poses([1, 2, 0])
    array([[1., 2., 0.]])
    >>> as_poses([[1, 2]], name="start")
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'start': expected an array of shape (N, 3), got (1, 2)
    """
    arr = np.asarray(states, dtype=float)
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"expected an array of shape (N, 3), got {arr.shape}", field=name)
    if not np.all(np.isfinite(arr)):
        raise InputError("contains NaN or infinite values", field=name)
    return arr


def to_world(poses: ArrayLike, local_points: ArrayLike) -> FloatArray:
    """Transform points given in each pose's frame into the world frame.

    Parameters
    ----------
    poses
        ``(N, 3)`` poses.
    local_points
        ``(M, 2)`` points in the body frame.

    Returns
    -------
    ndarray
        ``(N, M, 2)`` world coordinates.

    Examples
    --------
    A point 1 m ahead of a car at ``(2, 0)`` facing +y:

    >>> to_world([[2.0, 0.0, math.pi / 2]], [[1.0, 0.0]]).round(12)
    array([[[2., 1.]]])
    """
    p = np.asarray(poses, dtype=float).reshape(-1, 3)
    pts = np.asarray(local_points, dtype=float).reshape(-1, 2)
    c = np.cos(p[:, 2])[:, None]
    s = np.sin(p[:, 2])[:, None]
    x = p[:, 0:1] + c * pts[None, :, 0] - s * pts[None, :, 1]
    y = p[:, 1:2] + s * pts[None, :, 0] + c * pts[None, :, 1]
    return np.stack([x, y], axis=-1)


def to_local(pose: ArrayLike, world_points: ArrayLike) -> FloatArray:
    """Express world points ``(M, 2)`` in the frame of a single ``pose``.

    The inverse of :func:`to_world` for one pose.

    Examples
    --------
    >>> to_local([2.0, 0.0, math.pi / 2], [[2.0, 1.0]]).round(12)
    array([[1., 0.]])
    """
    x, y, yaw = np.asarray(pose, dtype=float).reshape(3)
    pts = np.asarray(world_points, dtype=float).reshape(-1, 2) - (x, y)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([c * pts[:, 0] + s * pts[:, 1], -s * pts[:, 0] + c * pts[:, 1]], axis=-1)


@dataclass(frozen=True, slots=True)
class Rectangle:
    """An axis-aligned rectangle in a body's own frame: ``[xmin, xmax] x [ymin, ymax]``.

    Examples
    --------
    A 4 m x 2 m car body whose rear axle is 1 m ahead of its rear bumper:

    >>> r = Rectangle(-1.0, -1.0, 3.0, 1.0)
    >>> r.length, r.width, r.center
    (4.0, 2.0, (1.0, 0.0))
    >>> Rectangle(0.0, 0.0, 0.0, 1.0)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: rectangle must have positive size, got (0.0, 0.0, 0.0, 1.0)
    """

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    def __post_init__(self) -> None:
        vals = (self.xmin, self.ymin, self.xmax, self.ymax)
        if not all(math.isfinite(v) for v in vals):
            raise InputError("rectangle bounds must be finite")
        if not (self.xmax > self.xmin and self.ymax > self.ymin):
            raise InputError(f"rectangle must have positive size, got {vals}")

    @property
    def length(self) -> float:
        """Extent along the body's x axis, ``xmax - xmin``.

        Examples
        --------
        >>> Rectangle(-1.0, -1.0, 3.0, 1.0).length
        4.0
        """
        return self.xmax - self.xmin

    @property
    def width(self) -> float:
        """Extent along the body's y axis, ``ymax - ymin``.

        Examples
        --------
        >>> Rectangle(-1.0, -1.0, 3.0, 1.0).width
        2.0
        """
        return self.ymax - self.ymin

    @property
    def center(self) -> tuple[float, float]:
        """The rectangle's centre ``(x, y)`` in the body frame.

        Examples
        --------
        >>> Rectangle(-1.0, -1.0, 3.0, 1.0).center
        (1.0, 0.0)
        """
        return (0.5 * (self.xmin + self.xmax), 0.5 * (self.ymin + self.ymax))

    def corners(self) -> FloatArray:
        """The four corners ``(4, 2)``, counter-clockwise, starting at ``(xmin, ymin)``.

        Examples
        --------
        >>> Rectangle(-1.0, -1.0, 3.0, 1.0).corners()
        array([[-1., -1.],
               [ 3., -1.],
               [ 3.,  1.],
               [-1.,  1.]])
        """
        return np.array(
            [
                [self.xmin, self.ymin],
                [self.xmax, self.ymin],
                [self.xmax, self.ymax],
                [self.xmin, self.ymax],
            ]
        )

    def circumradius(self) -> float:
        """Largest distance from the body's reference point to any point of the rectangle.

        Examples
        --------
        >>> Rectangle(-1.0, -1.0, 3.0, 1.0).circumradius() == math.hypot(3.0, 1.0)
        True
        """
        return float(np.max(np.hypot(self.corners()[:, 0], self.corners()[:, 1])))

    def inradius(self) -> float:
        """Radius of the largest disc around the reference point inside the rectangle
        (0 when the reference point is outside or on the boundary).

        Examples
        --------
        >>> Rectangle(-1.0, -1.0, 3.0, 1.0).inradius()
        1.0
        >>> Rectangle(1.0, -1.0, 3.0, 1.0).inradius()
        0.0
        """
        d = min(-self.xmin, self.xmax, -self.ymin, self.ymax)
        return max(0.0, d)

    def as_list(self) -> list[float]:
        """``[xmin, ymin, xmax, ymax]``, the form nhplan writes to YAML and JSON.

        Examples
        --------
        >>> Rectangle(-1.0, -1.0, 3.0, 1.0).as_list()
        [-1.0, -1.0, 3.0, 1.0]
        """
        return [self.xmin, self.ymin, self.xmax, self.ymax]


def rectangle_corners(poses: ArrayLike, rect: Rectangle) -> FloatArray:
    """World corners ``(N, 4, 2)`` of ``rect`` placed at each of ``poses``.

    Examples
    --------
    >>> rectangle_corners([[10.0, 5.0, 0.0]], Rectangle(-1.0, -1.0, 3.0, 1.0))
    array([[[ 9.,  4.],
            [13.,  4.],
            [13.,  6.],
            [ 9.,  6.]]])
    """
    return to_world(poses, rect.corners())
