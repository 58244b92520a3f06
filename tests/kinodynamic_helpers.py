"""Helpers of the kinodynamic tests: re-integrate a result's JSON, check dynamic limits."""

from __future__ import annotations

from typing import Any

import numpy as np

from nhplan.dynamics import KinematicCar, SecondOrderCar, get_integrator
from nhplan.geometry import wrap_angle


def model_of(doc: dict[str, Any]) -> KinematicCar | SecondOrderCar:
    params = dict(doc["model"])
    name = params.pop("name")
    return KinematicCar(**params) if name == "KinematicCar" else SecondOrderCar(**params)


def reintegrate(doc: dict[str, Any]) -> np.ndarray:
    """The JSON's controls integrated from its start, one integrator step per motion."""
    model = model_of(doc)
    step = get_integrator(doc["integrator"])
    x = np.zeros(len(model.state_names))
    x[:3] = doc["start"]
    x[:3] -= 0.0
    times = np.asarray(doc["times"])
    out = [x.copy()]
    for u, h in zip(np.asarray(doc["controls"]), np.diff(times), strict=True):
        x = model.saturate(step(model, x[None, :], u[None, :], float(h)))[0]
        x[2] = float(wrap_angle(x[2]))
        out.append(x.copy())
    return np.array(out)


def position_error(doc: dict[str, Any]) -> float:
    again = reintegrate(doc)
    states = np.asarray(doc["states"])
    return float(np.max(np.hypot(*(again[:, :2] - states[:, :2]).T)))
