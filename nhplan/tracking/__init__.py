"""Drive a planned path: a speed profile, five trackers and a closed-loop simulation.

- :func:`speed_profile` time-parameterizes a path under speed, acceleration and
  lateral-acceleration limits, stopping at every cusp;
- :mod:`~nhplan.tracking.controllers`: PID, pure pursuit, Stanley, LQR (Riccati gains on the
  linearized path-error model) and LTV-MPC (OSQP), all behind :class:`Controller`, forward and
  in reverse through the motion frame (:mod:`~nhplan.tracking.reference`);
- :func:`simulate` drives the kinematic or second-order car in closed loop with steering
  limits, delay, noise and an initial offset, and measures errors and contact;
- :func:`simulate_articulated` does the same for a car pulling trailers (pure pursuit, LQR and
  MPC on the articulated error model, :mod:`~nhplan.tracking.articulated_control`), with
  jackknife detection.

Examples
--------
>>> import numpy as np
>>> from nhplan import Trajectory, vehicle
>>> path = Trajectory.of([[x, 0.0, 0.0] for x in np.linspace(0, 8, 161)])
>>> r = simulate(path, vehicle("car"), make_controller("pure-pursuit"),
...              SimulationConfig(offset=(0, 0.3, 0.0)))
>>> r.metrics["completed"], r.metrics["final_position_error"] < 0.15
(True, True)
"""

from nhplan.tracking.articulated_control import (
    ARTICULATED_CONTROLLERS,
    make_articulated_controller,
)
from nhplan.tracking.articulated_sim import ArticulatedTrackingResult, simulate_articulated
from nhplan.tracking.controllers import (
    CONTROLLERS,
    LQR,
    MPC,
    PID,
    Controller,
    Observation,
    PathErrorModel,
    PIDTracker,
    PurePursuit,
    Stanley,
    make_controller,
)
from nhplan.tracking.files import load_track_input
from nhplan.tracking.profile import SpeedLimits, SpeedProfile, motion_curvatures, speed_profile
from nhplan.tracking.reference import Projection, Segment, segments
from nhplan.tracking.simulate import MODELS, SimulationConfig, TrackingResult, simulate

__all__ = [
    "ARTICULATED_CONTROLLERS",
    "CONTROLLERS",
    "LQR",
    "MODELS",
    "MPC",
    "PID",
    "ArticulatedTrackingResult",
    "Controller",
    "Observation",
    "PIDTracker",
    "PathErrorModel",
    "Projection",
    "PurePursuit",
    "Segment",
    "SimulationConfig",
    "SpeedLimits",
    "SpeedProfile",
    "Stanley",
    "TrackingResult",
    "load_track_input",
    "make_articulated_controller",
    "make_controller",
    "motion_curvatures",
    "segments",
    "simulate",
    "simulate_articulated",
    "speed_profile",
]
