"""Closed-loop simulation: a controller drives a simulated car along a timed path.

The car is :class:`~nhplan.dynamics.KinematicCar` (controls speed and steering angle, behind
actuators that limit the steering rate and the acceleration) or
:class:`~nhplan.dynamics.SecondOrderCar` (speed and steering are states; the simulation
commands their rates), integrated by the :mod:`nhplan.dynamics` integrators at ``substeps``
steps per control period.  Commands reach the car ``delay`` seconds after they are computed;
the controller sees the pose with Gaussian measurement noise and, unless
``compensate_delay=False``, predicted over the delay with the commands still in flight (a
Smith predictor on the kinematic model).  Everything random comes from ``seed``.

The speed follows the profile (:func:`~nhplan.tracking.speed_profile`) at the car's projection
onto the current gear segment; each segment ends when the car has stopped within
``stop_tolerance`` of its end (or has passed it), then the next segment starts in the other
gear.  The controller steers; for a reversing segment the steering it asks for is negated
(:mod:`nhplan.tracking.reference`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.dynamics import KinematicCar, SecondOrderCar, get_integrator
from nhplan.errors import InputError
from nhplan.geometry import finite_float, wrap_angle
from nhplan.tracking.actuators import (
    STOPPED,
    DelayLine,
    actuate,
    commanded_speed,
    config_record,
    contact_metrics,
    measure,
    metric_record,
    noise_sigma,
    reference_record,
    rms,
    segment_done,
    timed_profile,
    waits_to_steer,
)
from nhplan.tracking.controllers import Controller, Observation
from nhplan.tracking.profile import SpeedLimits, SpeedProfile
from nhplan.tracking.reference import Segment, segments
from nhplan.trajectory import Trajectory
from nhplan.vehicles import Car
from nhplan.world import World

__all__ = ["MODELS", "SimulationConfig", "TrackingResult", "simulate"]

FloatArray = NDArray[np.float64]

#: Cross-track error (m) below which the initial offset counts as corrected: the metrics
#: ``settle_distance`` and ``rms_cross_track_settled`` start there.
SETTLED = 0.02

#: The simulated car models and their default integrators.
MODELS = {"kinematic": "exact", "second_order": "rk4"}


def _nonneg(name: str, value: object) -> float:
    f = finite_float(value, name)
    if f < 0:
        raise InputError(f"must be >= 0, got {f:g}", field=name)
    return f


@dataclass(frozen=True)
class SimulationConfig:
    """Settings of :func:`simulate` (SI units; all checked on construction).

    Parameters
    ----------
    model
        ``"kinematic"`` or ``"second_order"``.
    integrator
        A :mod:`nhplan.dynamics` integrator name; default ``exact`` (kinematic) or ``rk4``.
    dt, substeps
        Control period (s) and integration steps per period.
    delay
        Actuation delay (s), >= 0.
    noise
        Measurement noise: standard deviation ``noise`` (m) on x and y and
        ``noise / wheelbase`` (rad) on yaw.
    offset
        Initial pose error ``(dx, dy, dyaw)`` in the frame of the path's first pose.
    seed
        Seed of the noise.
    limits
        The speed profile's limits; without a ``max_steer_rate`` of their own the profile
        takes ``max_steer_rate`` below (the car's steering must keep up with the path).
    max_steer
        Steering-angle limit (rad); default the vehicle's.
    max_steer_rate
        Steering-rate limit (rad/s).
    compensate_delay
        Predict the measured pose over the delay before the controller sees it.
    stop_tolerance
        How close to a segment's end (m) the car must stop.
    time_limit
        Simulated seconds before giving up; default ``2 * profile + 20 + 5 per segment``.
    recover_speed, recover_error
        While the (measured) cross-track error exceeds ``recover_error`` (m) the commanded
        speed is capped at ``recover_speed`` (m/s; ``None``: no cap).  Returning from an
        offset is an S-curve at full lock both ways; the steering reverses at its rate limit,
        and at walking pace it does so within a few centimetres instead of a metre (on the
        narrow-corridor plan from a 0.3 m offset MPC's whole-drive RMS: 0.053 m uncapped,
        0.050 m capped at 0.5 m/s).

    Examples
    --------
    >>> SimulationConfig(delay=0.05).delay
    0.05
    >>> SimulationConfig(delay=-1)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'delay': must be >= 0, got -1
    """

    model: str = "kinematic"
    integrator: str | None = None
    dt: float = 0.05
    substeps: int = 5
    delay: float = 0.0
    noise: float = 0.0
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    seed: int = 0
    limits: SpeedLimits = field(default_factory=SpeedLimits)
    max_steer: float | None = None
    max_steer_rate: float = 1.0
    compensate_delay: bool = True
    stop_tolerance: float = 0.02
    time_limit: float | None = None
    recover_speed: float | None = 0.5
    recover_error: float = 0.05

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise InputError(f"unknown model {self.model!r}; known: {', '.join(MODELS)}",
                             field="model")
        if self.recover_speed is not None:
            v = _nonneg("recover_speed", self.recover_speed)
            if v == 0:
                raise InputError("must be > 0 (or None), got 0", field="recover_speed")
            object.__setattr__(self, "recover_speed", v)
        for name in ("delay", "noise", "stop_tolerance", "recover_error"):
            object.__setattr__(self, name, _nonneg(name, getattr(self, name)))
        for name in ("dt", "max_steer_rate"):
            v = _nonneg(name, getattr(self, name))
            if v == 0:
                raise InputError("must be > 0, got 0", field=name)
            object.__setattr__(self, name, v)
        if not (isinstance(self.substeps, int) and 1 <= self.substeps <= 1000):
            raise InputError(f"must be an integer in 1..1000, got {self.substeps}",
                             field="substeps")
        if len(self.offset) != 3:
            raise InputError("expected (dx, dy, dyaw)", field="offset")
        object.__setattr__(self, "offset", tuple(finite_float(v, "offset") for v in self.offset))
        if self.max_steer is not None:
            v = _nonneg("max_steer", self.max_steer)
            if not 0 < v < math.pi / 2:
                raise InputError(f"must be in (0, pi/2), got {v:g}", field="max_steer")
        if self.time_limit is not None and not _nonneg("time_limit", self.time_limit) > 0:
            raise InputError("must be > 0", field="time_limit")


@dataclass(frozen=True, eq=False)
class TrackingResult:
    """One simulated drive: what the car did, against the reference, and its metrics.

    Attributes
    ----------
    controller, model
        Names of the controller and the car model.
    profile
        The timed reference (speeds and times per path state).
    times
        ``(M,)`` simulated time (s) at every control step.
    states
        ``(M, 3)`` true rear-axle poses.
    speeds, steers
        ``(M,)`` true speed (m/s, negative in reverse) and steering angle (rad).
    cross_track, heading_error
        ``(M,)`` true errors against the segment being driven (m, rad).
    segment
        ``(M,)`` index of that segment.
    metrics
        ``rms_cross_track`` (distance-weighted: each step counts by the distance driven,
        over the whole drive, the initial offset's transient included),
        ``settle_distance`` (m driven until the car first comes within :data:`SETTLED` of the
        path, ``None`` if it never does) and ``rms_cross_track_settled`` (the RMS from there
        on), ``max_cross_track``, ``max_heading_error``, ``final_position_error``,
        ``final_heading_error`` (m, rad), ``time`` (s to complete), ``profile_time``,
        ``completed``, ``contact`` (``None`` without a world), ``contact_states``.

    Examples
    --------
    >>> from nhplan import vehicle
    >>> from nhplan.tracking import make_controller
    >>> path = Trajectory.of([[x, 0, 0] for x in np.linspace(0, 6, 121)])
    >>> r = simulate(path, vehicle("car"), make_controller("lqr"))
    >>> r.metrics["completed"], r.metrics["final_position_error"] < 0.05
    (True, True)
    """

    controller: str
    model: str
    profile: SpeedProfile
    times: FloatArray
    states: FloatArray
    speeds: FloatArray
    steers: FloatArray
    cross_track: FloatArray
    heading_error: FloatArray
    segment: NDArray[np.intp]
    metrics: dict[str, Any]
    config: SimulationConfig

    @property
    def trajectory(self) -> Trajectory:
        """The driven poses with their times and ``(speed, steer)`` controls.

        Examples
        --------
        >>> from nhplan import vehicle
        >>> from nhplan.tracking import make_controller
        >>> path = Trajectory.of([[x, 0, 0] for x in np.linspace(0, 3, 61)])
        >>> r = simulate(path, vehicle("car"), make_controller("stanley"))
        >>> r.trajectory.times is not None
        True
        """
        from nhplan.trajectory import motion_gears, motion_lengths

        s = self.states
        gears = motion_gears(s) if len(s) > 1 else np.zeros(0, np.int8)
        controls = np.stack([self.speeds[:-1], self.steers[:-1]], axis=1)
        return Trajectory(s, gears, float(np.sum(motion_lengths(s))), self.times.copy(),
                          controls)

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready record (``nhplan track --out``) without vehicle and map.

        Examples
        --------
        >>> from nhplan import vehicle
        >>> from nhplan.tracking import make_controller
        >>> path = Trajectory.of([[x, 0, 0] for x in np.linspace(0, 3, 61)])
        >>> d = simulate(path, vehicle("car"), make_controller("pid")).to_dict()
        >>> sorted(d)[:4]
        ['config', 'controller', 'cross_track', 'heading_error']
        """
        c = self.config
        return {
            "controller": self.controller,
            "model": self.model,
            "config": config_record(c, c.model, c.integrator or MODELS[c.model]),
            "metrics": metric_record(self.metrics),
            "reference": reference_record(self.profile),
            "times": self.times.tolist(),
            "states": self.states.tolist(),
            "speeds": self.speeds.tolist(),
            "steers": self.steers.tolist(),
            "cross_track": self.cross_track.tolist(),
            "heading_error": self.heading_error.tolist(),
            "segment": self.segment.tolist(),
        }


def _arc(x: float, y: float, yaw: float, v: float, steer: float, L: float,
         dt: float) -> tuple[float, float, float]:
    """The kinematic car's exact arc (the controller's internal model for prediction)."""
    ds = v * dt
    turn = ds * math.tan(steer) / L
    half = 0.5 * turn
    chord = ds if abs(half) < 1e-9 else ds * math.sin(half) / half
    return x + chord * math.cos(yaw + half), y + chord * math.sin(yaw + half), yaw + turn


def simulate(
    path: Trajectory | SpeedProfile,
    vehicle: Car,
    controller: Controller,
    config: SimulationConfig | None = None,
    *,
    world: World | None = None,
    checker: Any = None,
) -> TrackingResult:
    """Drive ``path`` with ``controller`` in closed loop and measure how well it went.

    Parameters
    ----------
    path
        The path (time-parameterized here with ``config.limits``) or a ready profile.
    vehicle
        The car (wheelbase, steering limit; its bodies for the contact check).
    controller
        Any :class:`~nhplan.tracking.Controller`.
    config
        :class:`SimulationConfig`.
    world, checker
        With a world (or any checker with ``is_valid(states)``), every integration step is
        checked for contact (margin 0).

    Examples
    --------
    >>> from nhplan import vehicle
    >>> from nhplan.tracking import make_controller
    >>> out = Trajectory.of([[x, 0, 0] for x in np.linspace(0, 5, 101)])
    >>> path = Trajectory.join([out, out.reversed()])                # forward, then back
    >>> cfg = SimulationConfig(offset=(0.0, 0.3, 0.05), delay=0.05, seed=1)
    >>> r = simulate(path, vehicle("car"), make_controller("mpc"), cfg)
    >>> r.metrics["completed"], sorted(set(r.segment.tolist()))
    (True, [0, 1])
    """
    cfg = config if config is not None else SimulationConfig()
    wheelbase = getattr(vehicle, "wheelbase", None)
    if wheelbase is None:
        raise InputError(f"tracking needs a car with a wheelbase, got {type(vehicle).__name__}",
                         field="vehicle")
    L = float(wheelbase)
    max_steer = float(cfg.max_steer if cfg.max_steer is not None else vehicle.max_steer)
    profile = timed_profile(path, cfg.limits, cfg.max_steer_rate, L)
    segs: list[Segment] = segments(profile)
    lim = profile.limits
    v_top = lim.max_speed * 1.2
    step = get_integrator(cfg.integrator or MODELS[cfg.model])
    kin = KinematicCar(L, max_steer, -v_top, v_top)
    accel = 1.5 * max(lim.max_accel, lim.max_decel)
    second = SecondOrderCar(L, max_steer, -v_top, v_top, accel, cfg.max_steer_rate)
    rng = np.random.default_rng(cfg.seed)
    dt, n_sub = cfg.dt, cfg.substeps
    h = dt / n_sub
    first = profile.trajectory.states[0]
    dx, dy, dyaw = cfg.offset
    c0, s0 = math.cos(first[2]), math.sin(first[2])
    x = np.array([first[0] + c0 * dx - s0 * dy, first[1] + s0 * dx + c0 * dy,
                  float(wrap_angle(first[2] + dyaw)), 0.0, 0.0])
    limit = cfg.time_limit if cfg.time_limit is not None else (
        2.0 * profile.duration + 20.0 + 5.0 * len(segs))

    line = DelayLine(cfg.delay)
    k, hint, waited = 0, 0, 0.0
    controller.reset()
    t = 0.0
    rec_t, rec_x, rec_v, rec_d, rec_e, rec_h, rec_k = [], [], [], [], [], [], []
    dense = [x[:3].copy()]
    completed = False
    sig = noise_sigma(cfg.noise, L, 1)

    def arc(p: tuple[float, float, float], v: float, d: float,
            span: float) -> tuple[float, float, float]:
        return _arc(*p, v, d, L, span)

    while True:
        seg = segs[k]
        g = seg.gear
        # --- measure, predict over the delay -------------------------------------------
        mx, my, myaw = measure(x[:3], rng, sig, cfg.noise)
        steer_now = line.applied[1]
        if cfg.compensate_delay and cfg.delay > 0:
            (mx, my, myaw), steer_now = line.predict((mx, my, myaw), t, arc)
        heading = myaw + (0.0 if g > 0 else math.pi)
        proj = seg.project(mx, my, hint)
        hint = proj.index
        rem = seg.length - proj.s
        speed = float(x[3]) * g
        # --- gear segment finished? ------------------------------------------------------
        if segment_done(rem, x[3], cfg.stop_tolerance):
            if k == len(segs) - 1:
                completed = True
            else:
                k, hint, waited = k + 1, 0, 0.0
                controller.reset()
                continue
        # --- true errors for the record --------------------------------------------------
        tp = seg.project(float(x[0]), float(x[1]), hint)
        rec_t.append(t)
        rec_x.append(x[:3].copy())
        rec_v.append(float(x[3]))
        rec_d.append(float(x[4]))
        rec_e.append(tp.cross_track)
        rec_h.append(float(wrap_angle(x[2] + (0.0 if g > 0 else math.pi) - tp.heading)))
        rec_k.append(k)
        if completed or t >= limit:
            break
        # --- control ---------------------------------------------------------------------
        obs = Observation(mx, my, heading, speed, g * steer_now, seg, proj, dt, L, max_steer,
                          cfg.max_steer_rate)
        want = min(max(float(controller.steer(obs)), -max_steer), max_steer)
        steer_cmd = g * want
        recovering = abs(proj.cross_track) > cfg.recover_error
        v_cmd = commanded_speed(seg.speed_at(proj.s), rem, lim.max_decel, cfg.stop_tolerance,
                                cfg.recover_speed if recovering else None)
        if proj.s < 0.2 and abs(x[3]) < STOPPED:
            # turn the wheels at standstill before setting off: to what the controller asks
            # and to what the path needs right away, for at most one lock-to-lock sweep
            path_steer = g * math.atan(L * seg.curvature_at(max(proj.s, 0.0) + 0.1))
            if waits_to_steer(x[4], steer_cmd, path_steer, waited, max_steer,
                              cfg.max_steer_rate):
                v_cmd = 0.0
                waited += dt
        line.send(t, g * v_cmd, steer_cmd)
        # --- integrate -------------------------------------------------------------------
        for i in range(n_sub):
            applied = line.at(t + i * h)
            if cfg.model == "kinematic":
                x[3], x[4] = actuate(x[3], x[4], applied, max_steer, cfg.max_steer_rate, accel,
                                     h)
                x[:3] = step(kin, x[:3], x[3:5], h)
            else:
                a = min(max((applied[0] - x[3]) / 0.1, -accel), accel)
                r = min(max((applied[1] - x[4]) / h, -cfg.max_steer_rate),
                        cfg.max_steer_rate)
                x = second.saturate(step(second, x, np.array([a, r]), h))
            x[2] = float(wrap_angle(x[2]))
            dense.append(x[:3].copy())
        t += dt

    states = np.array(rec_x)
    v = np.array(rec_v)
    e = np.array(rec_e)
    he = np.array(rec_h)
    weights = np.abs(v) * dt
    rms_all = rms(e, weights)
    # the initial offset's transient: until the car first comes within SETTLED m of the path
    near = np.nonzero(np.abs(e) <= SETTLED)[0]
    first = int(near[0]) if len(near) else len(e)
    last = profile.trajectory.states[-1]
    metrics: dict[str, Any] = {
        "rms_cross_track": rms_all,
        "rms_cross_track_settled": rms(e[first:], weights[first:]) if len(near) else None,
        "settle_distance": float(np.sum(weights[:first])) if len(near) else None,
        "max_cross_track": float(np.max(np.abs(e))),
        "max_heading_error": float(np.max(np.abs(he))),
        "final_position_error": float(math.hypot(states[-1, 0] - last[0],
                                                 states[-1, 1] - last[1])),
        "final_heading_error": abs(float(wrap_angle(states[-1, 2] - last[2]))),
        "time": float(rec_t[-1]),
        "profile_time": profile.duration,
        "completed": completed,
        **contact_metrics(np.array(dense), vehicle, world, checker),
    }
    return TrackingResult(
        getattr(controller, "name", type(controller).__name__), cfg.model, profile,
        np.array(rec_t), states, v, np.array(rec_d), e, he, np.array(rec_k, dtype=np.intp),
        metrics, cfg)
