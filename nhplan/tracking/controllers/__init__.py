"""Path-tracking controllers: PID, pure pursuit, Stanley, LQR and MPC, behind one protocol.

Examples
--------
>>> sorted(CONTROLLERS)
['lqr', 'mpc', 'pid', 'pure-pursuit', 'stanley']
>>> make_controller("pure_pursuit").name
'pure-pursuit'
"""

from __future__ import annotations

from collections.abc import Callable

from nhplan.errors import InputError
from nhplan.tracking.controllers.base import PID, Controller, Observation
from nhplan.tracking.controllers.geometric import PIDTracker, PurePursuit, Stanley
from nhplan.tracking.controllers.lqr import LQR, PathErrorModel
from nhplan.tracking.controllers.mpc import MPC

__all__ = [
    "CONTROLLERS",
    "LQR",
    "MPC",
    "PID",
    "Controller",
    "Observation",
    "PIDTracker",
    "PathErrorModel",
    "PurePursuit",
    "Stanley",
    "make_controller",
]

#: Controller names (``nhplan track --controller``) and their factories.
CONTROLLERS: dict[str, Callable[[], Controller]] = {
    "pid": PIDTracker,
    "pure-pursuit": PurePursuit,
    "stanley": Stanley,
    "lqr": LQR,
    "mpc": MPC,
}


def make_controller(name: str) -> Controller:
    """A new controller by name (case and ``-``/``_`` variants accepted).

    Examples
    --------
    >>> make_controller("LQR").name
    'lqr'
    >>> make_controller("pd")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'controller': unknown controller 'pd'; known: lqr, mpc, ...
    """
    key = str(name).strip().lower().replace("_", "-")
    factory = CONTROLLERS.get(key)
    if factory is None:
        known = ", ".join(sorted(CONTROLLERS))
        raise InputError(f"unknown controller {name!r}; known: {known}", field="controller")
    return factory()
