"""The model contract (:class:`DynamicsModel`) and the input checks every model shares.

A model is a callable over arrays: ``model(x, u)`` takes states ``(..., n)`` and controls
``(..., m)`` (leading axes broadcast, so ``N`` states may share one control or each have its
own) and returns ``xdot`` with the broadcast shape ``(..., n)``.  The first ``n_config`` states
are the vehicle's configuration, what a collision checker sees (``x, y, yaw`` for a car, the
rear-axle centre); any further states are rates driven by the controls.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nhplan.errors import InputError

__all__ = ["DifferentiableModel", "DynamicsModel", "check_controls", "check_states"]

FloatArray = NDArray[np.float64]


@runtime_checkable
class DynamicsModel(Protocol):
    """What integrators, propagation and linearization need from a model.

    ``low``/``high`` bound the controls (``(m,)`` each, ``low < high``); ``state_low`` /
    ``state_high`` bound the states (``-inf``/``inf`` where unbounded).  ``saturate`` maps a
    state onto those limits (the propagators apply it after every step).  ``max_speed`` and
    ``min_turning_radius`` bound the motion of the reference point: at most ``max_speed`` m/s
    along a path of curvature at most ``1 / min_turning_radius``.

    Examples
    --------
    >>> from nhplan.dynamics import KinematicCar
    >>> isinstance(KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=1.0),
    ...            DynamicsModel)
    True
    """

    @property
    def state_names(self) -> tuple[str, ...]:
        """State names ``(n,)``, in column order.

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.state_names
        ('x', 'y', 'yaw')
        """
        ...

    @property
    def control_names(self) -> tuple[str, ...]:
        """Control names ``(m,)``, in column order.

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.control_names
        ('v', 'steer')
        """
        ...

    @property
    def n_config(self) -> int:
        """How many leading states are the configuration a checker sees.

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.n_config
        3
        """
        ...

    @property
    def low(self) -> FloatArray:
        """Lower control bounds ``(m,)``.

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.low.tolist()
        [-1.0, -0.5]
        """
        ...

    @property
    def high(self) -> FloatArray:
        """Upper control bounds ``(m,)``.

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.high.tolist()
        [2.0, 0.5]
        """
        ...

    @property
    def state_low(self) -> FloatArray:
        """Lower state bounds ``(n,)`` (``-inf`` where unbounded).

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.state_low.tolist()
        [-inf, -inf, -inf]
        """
        ...

    @property
    def state_high(self) -> FloatArray:
        """Upper state bounds ``(n,)`` (``inf`` where unbounded).

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.state_high.tolist()
        [inf, inf, inf]
        """
        ...

    @property
    def max_speed(self) -> float:
        """The largest speed (m/s) of the reference point.

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> car.max_speed
        2.0
        """
        ...

    @property
    def min_turning_radius(self) -> float:
        """The smallest turning radius (m) of the reference point.

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=-1.0, v_max=2.0)
        >>> round(car.min_turning_radius, 4)
        3.661
        """
        ...

    def __call__(self, x: ArrayLike, u: ArrayLike) -> FloatArray: ...

    def saturate(self, x: FloatArray) -> FloatArray:
        """``x`` mapped onto ``[state_low, state_high]`` (applied after every step).

        Examples
        --------
        >>> import numpy as np
        >>> from nhplan.dynamics import SecondOrderCar
        >>> car = SecondOrderCar(2.0, 0.5, -1.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
        >>> car.saturate(np.array([0.0, 0.0, 0.0, 5.0, -1.0])).tolist()
        [0.0, 0.0, 0.0, 3.0, -0.5]
        """
        ...


@runtime_checkable
class DifferentiableModel(DynamicsModel, Protocol):
    """A model with analytic Jacobians ``A = df/dx (..., n, n)`` and ``B = df/du (..., n, m)``.

    Examples
    --------
    >>> from nhplan.dynamics import SecondOrderCar
    >>> car = SecondOrderCar(2.0, 0.5, 0.0, 3.0, max_accel=2.0, max_steer_rate=0.4)
    >>> isinstance(car, DifferentiableModel)
    True
    """

    def jacobians(self, x: ArrayLike, u: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``A (..., n, n)`` and ``B (..., n, m)`` at states ``x`` and controls ``u``.

        Examples
        --------
        >>> from nhplan.dynamics import KinematicCar
        >>> car = KinematicCar(wheelbase=2.0, max_steer=0.5, v_min=0.0, v_max=2.0)
        >>> A, B = car.jacobians([[0.0, 0.0, 0.0]], [[1.0, 0.0]])
        >>> A.shape, B.shape
        ((1, 3, 3), (1, 3, 2))
        """
        ...


# --- input checks shared by every model -------------------------------------------------------
def _as_array(value: ArrayLike, width: int, names: tuple[str, ...], field: str) -> FloatArray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"must be numbers, got {value!r}", field=field) from None
    if arr.ndim == 0 or arr.shape[-1] != width:
        raise InputError(
            f"expected shape (..., {width}) for {names}, got {arr.shape}", field=field
        )
    if arr.size == 0:
        raise InputError("is empty", field=field)
    if not np.all(np.isfinite(arr)):
        raise InputError("contains NaN or infinite values", field=field)
    return arr


def check_states(model: DynamicsModel, x: ArrayLike, field: str = "x0") -> FloatArray:
    """``x`` as a float array ``(..., n)`` within the model's state limits.

    Raises :class:`~nhplan.errors.InputError` naming ``field`` for a wrong shape, non-finite
    values or a state outside ``[state_low, state_high]``.

    Examples
    --------
    >>> from nhplan.dynamics import KinematicCar
    >>> car = KinematicCar(wheelbase=2.5, max_steer=0.6, v_min=0.0, v_max=2.0)
    >>> check_states(car, [0.0, 1.0, 0.5]).tolist()
    [0.0, 1.0, 0.5]
    """
    arr = _as_array(x, len(model.state_names), model.state_names, field)
    bad = (arr < model.state_low) | (arr > model.state_high)
    if np.any(bad):
        k = int(np.flatnonzero(np.any(bad.reshape(-1, arr.shape[-1]), axis=0))[0])
        raise InputError(
            f"state '{model.state_names[k]}' outside "
            f"[{model.state_low[k]:g}, {model.state_high[k]:g}]",
            field=field,
        )
    return arr


def check_controls(model: DynamicsModel, u: ArrayLike, field: str = "u") -> FloatArray:
    """``u`` as a float array ``(..., m)`` within ``[low, high]``.

    Raises :class:`~nhplan.errors.InputError` naming ``field`` otherwise.

    Examples
    --------
    >>> from nhplan.dynamics import KinematicCar
    >>> car = KinematicCar(wheelbase=2.5, max_steer=0.6, v_min=0.0, v_max=2.0)
    >>> check_controls(car, [[1.0, 0.1], [2.0, -0.6]]).shape
    (2, 2)
    >>> check_controls(car, [3.0, 0.0])
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'u': control 'v' outside [0, 2]
    """
    arr = _as_array(u, len(model.control_names), model.control_names, field)
    bad = (arr < model.low) | (arr > model.high)
    if np.any(bad):
        k = int(np.flatnonzero(np.any(bad.reshape(-1, arr.shape[-1]), axis=0))[0])
        raise InputError(
            f"control '{model.control_names[k]}' outside "
            f"[{model.low[k]:g}, {model.high[k]:g}]",
            field=field,
        )
    return arr
