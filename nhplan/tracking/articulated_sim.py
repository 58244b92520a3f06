"""Closed-loop simulation of a car or truck pulling trailers along a planned articulated path.

The state ``(x, y, yaw, yaw_1, .., yaw_k)`` is integrated by a :mod:`nhplan.dynamics`
integrator (default ``rk4``) on :class:`~nhplan.dynamics.KinematicCarWithTrailers` (the
articulated ODE) at ``substeps`` steps per control period, behind the same actuators as the
car's simulation (:func:`nhplan.tracking.simulate`): steering-rate and acceleration limits, an
actuation delay with its predictor (here the articulated model), measurement noise and an
initial offset of the tractor (the trailers start in line behind it), all seeded.  The speed
follows the profile at the tractor's projection; each gear segment ends when the tractor stops
at its end.  A hitch angle beyond its limit (``max_hitch_angle``) is a jackknife: the run ends
there with status ``"jackknife"``.  Every integration step is checked for contact of every body
(the :class:`~nhplan.collision.CollisionChecker`, margin 0).

Examples
--------
>>> from nhplan.vehicles import vehicle
>>> from nhplan.trajectory import Trajectory
>>> truck = vehicle("truck-trailer")
>>> path = Trajectory.of(truck.in_line([[x, 0.0, 0.0] for x in np.linspace(0, 12, 241)]))
>>> r = simulate_articulated(path, truck, "lqr", SimulationConfig(offset=(0, 0.3, 0.0)))
>>> r.metrics["status"], r.metrics["final_position_error"] < 0.15
('completed', True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.dynamics import get_integrator
from nhplan.dynamics.trailers import KinematicCarWithTrailers
from nhplan.errors import InputError
from nhplan.geometry import wrap_angle
from nhplan.tracking import actuators as act
from nhplan.tracking.articulated_control import (
    ArticulatedController,
    ArticulatedObservation,
    make_articulated_controller,
)
from nhplan.tracking.articulated_model import ArticulatedSegment
from nhplan.tracking.profile import SpeedProfile
from nhplan.tracking.reference import gear_spans
from nhplan.tracking.simulate import SimulationConfig
from nhplan.trajectory import Trajectory
from nhplan.vehicles import CarWithTrailers
from nhplan.world import World

__all__ = ["ArticulatedTrackingResult", "simulate_articulated"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class ArticulatedTrackingResult:
    """One simulated drive of a car with trailers.

    Attributes
    ----------
    controller
        The controller's name.
    profile
        The timed reference.
    times
        ``(M,)`` simulated time (s) at every control step.
    states
        ``(M, 3 + k)`` true states.
    speeds, steers
        ``(M,)`` tractor speed (m/s, signed) and steering angle (rad).
    cross_track, cross_track_last
        ``(M,)`` the tractor's and the last trailer axle's cross-track errors (m).
    heading_error
        ``(M, k + 1)`` every body's heading error (rad).
    hitch_angles
        ``(M, k)`` hitch angles (rad).
    segment
        ``(M,)`` the gear segment driven.
    metrics
        ``status`` (``completed``, ``jackknife`` or ``timeout``), ``completed``, ``jackknife``,
        ``rms_cross_track``, ``max_cross_track`` (tractor), ``rms_cross_track_last``,
        ``max_cross_track_last`` (last trailer's axle), ``max_heading_error`` (any body),
        ``max_hitch_angle``, ``max_hitch_angle_error``, ``final_position_error``,
        ``final_heading_error`` (tractor), ``final_trailer_heading_error`` (the largest),
        ``final_last_position_error``, ``time``, ``profile_time``, ``contact``,
        ``contact_states``.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> v = vehicle("truck-trailer")
    >>> path = Trajectory.of(v.in_line([[x, 0, 0] for x in np.linspace(0, 6, 121)]))
    >>> r = simulate_articulated(path, v, "pure-pursuit")
    >>> r.states.shape[1], r.hitch_angles.shape[1], r.metrics["jackknife"]
    (4, 1, False)
    """

    controller: str
    profile: SpeedProfile
    times: FloatArray
    states: FloatArray
    speeds: FloatArray
    steers: FloatArray
    cross_track: FloatArray
    cross_track_last: FloatArray
    heading_error: FloatArray
    hitch_angles: FloatArray
    segment: NDArray[np.intp]
    metrics: dict[str, Any]
    config: SimulationConfig
    model: str = "kinematic"

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready record (``nhplan track --out``) without vehicle and map.

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> v = vehicle("car-trailer")
        >>> path = Trajectory.of(v.in_line([[x, 0, 0] for x in np.linspace(0, 4, 81)]))
        >>> d = simulate_articulated(path, v, "mpc").to_dict()
        >>> d["metrics"]["status"], len(d["states"][0])
        ('completed', 4)
        """
        c = self.config
        return {
            "controller": self.controller,
            "model": self.model,
            "config": act.config_record(c, "kinematic", c.integrator or "rk4"),
            "metrics": act.metric_record(self.metrics),
            "reference": act.reference_record(self.profile),
            "times": self.times.tolist(),
            "states": self.states.tolist(),
            "speeds": self.speeds.tolist(),
            "steers": self.steers.tolist(),
            "cross_track": self.cross_track.tolist(),
            "cross_track_last": self.cross_track_last.tolist(),
            "heading_error": self.heading_error[:, 0].tolist(),
            "trailer_heading_errors": self.heading_error[:, 1:].tolist(),
            "hitch_angles": self.hitch_angles.tolist(),
            "segment": self.segment.tolist(),
        }


def _segments(vehicle: CarWithTrailers, profile: SpeedProfile) -> list[ArticulatedSegment]:
    traj = profile.trajectory
    return [ArticulatedSegment(vehicle, traj.states[a : b + 1], int(traj.gears[a]),
                               profile.speeds[a : b + 1]) for a, b in gear_spans(profile)]


def _step(model: KinematicCarWithTrailers, step: Any, x: FloatArray, v: float, d: float,
          h: float) -> FloatArray:
    out = np.asarray(step(model, x, np.array([v, d]), h), dtype=float)
    out[2:] = wrap_angle(out[2:])
    return out


def simulate_articulated(
    path: Trajectory | SpeedProfile,
    vehicle: CarWithTrailers,
    controller: ArticulatedController | str,
    config: SimulationConfig | None = None,
    *,
    world: World | None = None,
    checker: Any = None,
) -> ArticulatedTrackingResult:
    """Drive the articulated ``path`` with ``controller`` in closed loop (module docs).

    Parameters
    ----------
    path
        States ``(n, 3 + k)`` of ``vehicle`` (time-parameterized here with
        ``config.limits``), or a ready profile of them.
    vehicle
        The car with trailers.
    controller
        An :class:`~nhplan.tracking.articulated_control.ArticulatedController` or its name.
    config
        :class:`~nhplan.tracking.SimulationConfig` (``model`` must be ``kinematic``).
    world, checker
        With a world (or a checker with ``is_valid``), every integration step is checked.

    Examples
    --------
    >>> from nhplan.vehicles import vehicle
    >>> tug = vehicle("tug-2")
    >>> out = tug.in_line([[x, 0.0, 0.0] for x in np.linspace(0, 6, 121)])
    >>> back = out[::-1].copy()
    >>> path = Trajectory.of(np.concatenate([out, back[1:]]))     # forward, then back
    >>> r = simulate_articulated(path, tug, "lqr", SimulationConfig(delay=0.05))
    >>> r.metrics["status"], sorted(set(r.segment.tolist()))
    ('completed', [0, 1])
    """
    cfg = config if config is not None else SimulationConfig()
    if not isinstance(vehicle, CarWithTrailers):
        raise InputError(f"expected a car with trailers, got {type(vehicle).__name__}",
                         field="vehicle")
    if cfg.model != "kinematic":
        raise InputError("cars with trailers are simulated with the kinematic model only",
                         field="model")
    ctl = make_articulated_controller(controller) if isinstance(controller, str) else controller
    k = vehicle.n_trailers
    L = float(vehicle.wheelbase)
    max_steer = float(cfg.max_steer if cfg.max_steer is not None else vehicle.max_steer)
    if not isinstance(path, SpeedProfile) and path.states.shape[1] != 3 + k:
        raise InputError(f"expected states with {3 + k} columns "
                         f"({', '.join(vehicle.state_names)}), got {path.states.shape[1]}",
                         field="states")
    profile = act.timed_profile(path, cfg.limits, cfg.max_steer_rate, L)
    segs = _segments(vehicle, profile)
    lim = profile.limits
    v_top = lim.max_speed * 1.2
    model = KinematicCarWithTrailers(vehicle, -v_top, v_top)
    step = get_integrator(cfg.integrator or "rk4")
    accel = 1.5 * max(lim.max_accel, lim.max_decel)
    rng = np.random.default_rng(cfg.seed)
    dt, n_sub = cfg.dt, cfg.substeps
    h = dt / n_sub
    first = profile.trajectory.states[0]
    dx, dy, dyaw = cfg.offset
    c0, s0 = math.cos(first[2]), math.sin(first[2])
    x = np.array(first, dtype=float)
    x[0] += c0 * dx - s0 * dy
    x[1] += s0 * dx + c0 * dy
    x[2] = float(wrap_angle(first[2] + dyaw))
    speed, steer = 0.0, 0.0
    limit = cfg.time_limit if cfg.time_limit is not None else (
        2.0 * profile.duration + 20.0 + 5.0 * len(segs))
    max_hitch = vehicle.max_hitch_angles
    line = act.DelayLine(cfg.delay)
    seg_i, hint, last_hint, waited, t = 0, 0, 0, 0.0, 0.0
    ctl.reset()
    rec: dict[str, list[Any]] = {n: [] for n in ("t", "x", "v", "d", "e", "el", "he", "k")}
    dense = [x.copy()]
    status = "timeout"
    sig = act.noise_sigma(cfg.noise, L, 1 + k)

    def advance(state: FloatArray, v: float, d: float, span: float) -> FloatArray:
        return _step(model, step, state, v, d, span)

    while True:
        seg = segs[seg_i]
        g = seg.gear
        meas = act.measure(x, rng, sig, cfg.noise)
        steer_now = line.applied[1]
        if cfg.compensate_delay and cfg.delay > 0:
            meas, steer_now = line.predict(meas, t, advance)
        proj = seg.tractor.project(float(meas[0]), float(meas[1]), hint)
        hint = proj.index
        rem = seg.length - proj.s
        if act.segment_done(rem, speed, cfg.stop_tolerance):
            if seg_i == len(segs) - 1:
                status = "completed"
            else:
                seg_i, hint, last_hint, waited = seg_i + 1, 0, 0, 0.0
                ctl.reset()
                continue
        # --- the record: true errors of the tractor and of the last trailer ---------------
        tp = seg.tractor.project(float(x[0]), float(x[1]), hint)
        ref = seg.reference(tp.s)
        axle = vehicle.body_poses(x)[0, -1]
        lp = seg.last.project(float(axle[0]), float(axle[1]), last_hint)
        last_hint = lp.index
        hitch = vehicle.hitch_angles(x)[0]
        rec["t"].append(t)
        rec["x"].append(x.copy())
        rec["v"].append(speed)
        rec["d"].append(steer)
        rec["e"].append(tp.cross_track)
        rec["el"].append(lp.cross_track)
        rec["he"].append(np.asarray(wrap_angle(x[2:] - ref[2:]), dtype=float))
        rec["k"].append(seg_i)
        if np.any(np.abs(hitch) > max_hitch):
            status = "jackknife"
        if status != "timeout" or t >= limit:
            break
        # --- control ------------------------------------------------------------------------
        obs = ArticulatedObservation(meas, speed,
                                     steer_now, seg, proj, vehicle, dt, max_steer,
                                     cfg.max_steer_rate)
        want = min(max(float(ctl.steer(obs)), -max_steer), max_steer)
        v_cmd = act.commanded_speed(seg.tractor.speed_at(proj.s), rem, lim.max_decel,
                                    cfg.stop_tolerance)
        if proj.s < 0.2 and abs(speed) < act.STOPPED:
            # turn the wheels at standstill before setting off (as the car's simulation does)
            path_steer = obs.feedforward(max(proj.s, 0.0) + 0.1)
            if act.waits_to_steer(steer, want, path_steer, waited, max_steer,
                                  cfg.max_steer_rate):
                v_cmd = 0.0
                waited += dt
        line.send(t, g * v_cmd, want)
        # --- integrate ------------------------------------------------------------------------
        for i in range(n_sub):
            speed, steer = act.actuate(speed, steer, line.at(t + i * h), max_steer,
                                       cfg.max_steer_rate, accel, h)
            x = _step(model, step, x, speed, steer, h)
            dense.append(x.copy())
        t += dt
    return _result(ctl, profile, vehicle, cfg, rec, np.array(dense), status, world, checker)


def _result(ctl: ArticulatedController, profile: SpeedProfile, vehicle: CarWithTrailers,
            cfg: SimulationConfig, rec: dict[str, list[Any]], dense: FloatArray, status: str,
            world: World | None, checker: Any) -> ArticulatedTrackingResult:
    states = np.array(rec["x"])
    v = np.array(rec["v"])
    e = np.array(rec["e"])
    el = np.array(rec["el"])
    he = np.array(rec["he"])
    hitch = np.asarray(vehicle.hitch_angles(states), dtype=float)
    ref_states = profile.trajectory.states
    # the reference's hitch angles where each record was: the tractor projection's state
    weights = np.abs(v) * cfg.dt
    last = ref_states[-1]
    final_yaw = np.abs(np.asarray(wrap_angle(states[-1, 2:] - last[2:]), dtype=float))
    lp_true = vehicle.body_poses(states[-1])[0, -1]
    lp_ref = vehicle.body_poses(last)[0, -1]
    hitch_err = np.abs(np.diff(-he, axis=1)) if he.shape[1] > 1 else np.zeros((len(he), 0))
    metrics: dict[str, Any] = {
        "status": status,
        "completed": status == "completed",
        "jackknife": status == "jackknife",
        "rms_cross_track": act.rms(e, weights),
        "max_cross_track": float(np.max(np.abs(e))),
        "rms_cross_track_last": act.rms(el, weights),
        "max_cross_track_last": float(np.max(np.abs(el))),
        "max_heading_error": float(np.max(np.abs(he))),
        "max_hitch_angle": float(np.max(np.abs(hitch))),
        "max_hitch_angle_error": float(np.max(hitch_err)) if hitch_err.size else 0.0,
        "final_position_error": float(math.hypot(states[-1, 0] - last[0],
                                                 states[-1, 1] - last[1])),
        "final_heading_error": float(final_yaw[0]),
        "final_trailer_heading_error": float(np.max(final_yaw[1:])),
        "final_last_position_error": float(math.hypot(lp_true[0] - lp_ref[0],
                                                      lp_true[1] - lp_ref[1])),
        "time": float(rec["t"][-1]),
        "profile_time": profile.duration,
        **act.contact_metrics(dense, vehicle, world, checker),
    }
    return ArticulatedTrackingResult(
        getattr(ctl, "name", type(ctl).__name__), profile, np.array(rec["t"]), states, v,
        np.array(rec["d"]), e, el, he, hitch, np.array(rec["k"], dtype=np.intp), metrics, cfg)
