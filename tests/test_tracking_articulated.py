"""Closed-loop tracking of cars with trailers: the articulated error model, the controllers
(pure pursuit, LQR, MPC) forward and in reverse, jackknife detection, and the files.

Quick problems built from exact states (no planning): a straight reverse from a 0.3 m / 5 degree
offset is the hard case (reversing with trailers is unstable).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nhplan import Trajectory
from nhplan.errors import InputError
from nhplan.tracking import SimulationConfig, simulate_articulated
from nhplan.tracking.articulated_control import (
    ArticulatedLQR,
    ArticulatedObservation,
    make_articulated_controller,
)
from nhplan.tracking.articulated_model import (
    ArticulatedSegment,
    discretize_zoh,
    error_model,
    last_axle_row,
    steady_hitch_angles,
)
from nhplan.vehicles import vehicle

PRESETS = ["car-trailer", "truck-trailer", "tug-2"]
OFFSET = (0.0, 0.3, math.radians(5.0))


def _reverse_line(name: str, length: float = 14.0) -> Trajectory:
    """The vehicle reversing along the x axis (facing +x, moving -x), trailers in line."""
    v = vehicle(name)
    xs = np.linspace(length, 0.0, int(length / 0.05) + 1)
    return Trajectory.of(v.in_line(np.stack([xs, np.zeros_like(xs), np.zeros_like(xs)], 1)))


class FeedForwardOnly:
    """Steers the path's curvature and ignores every error: open loop."""

    name = "open-loop"

    def reset(self) -> None:
        pass

    def steer(self, obs: ArticulatedObservation) -> float:
        return obs.feedforward()


@pytest.mark.parametrize("name", PRESETS)
def test_error_model_matches_the_simulated_vehicle(name: str) -> None:
    """The linear model predicts the error the real ODE produces over a short step."""
    v = vehicle(name)
    k = v.n_trailers
    ref = v.in_line([0.0, 0.0, 0.3])[0]
    ref[3:] += np.linspace(0.05, 0.1, k)        # bent a little
    speed, steer, dt = -1.0, 0.1, 0.01
    z0 = np.concatenate([[0.0], np.full(k + 1, 0.0)])
    z0[2] = 0.01                                 # trailer 1 a little off
    x0 = ref.copy()
    x0[3] += 0.01
    A, B = error_model(v, ref, speed, steer)
    d_true = (v.derivative(x0, [speed, steer])[0] - v.derivative(ref, [speed, steer])[0])[2:]
    d_model = (A @ z0)[1:]
    assert np.allclose(d_true, d_model, atol=1e-4)
    Ad, _ = discretize_zoh(A, B, dt)
    assert np.allclose(Ad, np.eye(2 + k) + A * dt, atol=1e-3)


@pytest.mark.parametrize("name", PRESETS)
def test_last_axle_row_is_the_derivative_of_the_last_axle(name: str) -> None:
    v = vehicle(name)
    ref = v.in_line([1.0, 2.0, 0.4])[0]
    ref[3:] -= 0.2
    row = last_axle_row(v, ref)
    base = v.body_poses(ref)[0, -1]
    n = np.array([-math.sin(base[2]), math.cos(base[2])])
    eps = 1e-6
    for j in range(2 + v.n_trailers):
        x = ref.copy()
        if j == 0:
            x[0] -= eps * math.sin(ref[2])
            x[1] += eps * math.cos(ref[2])
        else:
            x[1 + j] += eps
        moved = v.body_poses(x)[0, -1]
        assert (moved[:2] - base[:2]) @ n / eps == pytest.approx(row[j], abs=1e-4)


@pytest.mark.parametrize("name", PRESETS)
def test_steady_hitch_angles_hold_still(name: str) -> None:
    """At the solved angles and steering the hitch angles do not change and the last axle
    turns at the asked curvature."""
    v = vehicle(name)
    want = 0.04
    c0, phi = steady_hitch_angles(v, want, math.tan(v.max_steer) / v.wheelbase)
    state = np.concatenate([[0.0, 0.0, 0.0], -np.cumsum(phi)])
    d = v.derivative(state, [-1.0, math.atan(v.wheelbase * c0)])[0]
    assert np.allclose(np.diff(d[2:]), 0.0, atol=1e-9)   # every body turns at one rate
    # the last axle's speed: its yaw rate over its curvature
    poses = [v.body_poses(state + t * d)[0, -1] for t in (-1e-4, 1e-4)]
    speed = np.hypot(*(poses[1][:2] - poses[0][:2])) / 2e-4
    assert d[-1] / -speed == pytest.approx(want, rel=1e-4)


@pytest.mark.parametrize("name", PRESETS)
def test_lqr_stabilises_the_reversing_vehicle(name: str) -> None:
    """Open loop the reversing vehicle is unstable (an eigenvalue outside the unit circle);
    the LQR's closed loop is inside it."""
    v = vehicle(name)
    path = _reverse_line(name)
    seg = ArticulatedSegment(v, path.states, -1, np.ones(len(path)))
    obs = ArticulatedObservation.at(seg, path.states[50], speed=-1.0)
    lqr = ArticulatedLQR()
    from nhplan.tracking.articulated_model import discretize_zoh as zoh

    A, B = error_model(v, path.states[50], -1.0, 0.0)
    Ad, _ = zoh(A, B, 0.05)
    assert np.max(np.abs(np.linalg.eigvals(Ad))) > 1.0
    assert np.max(np.abs(lqr.closed_loop_eigenvalues(obs))) < 1.0


#: Pure pursuit in reverse with its default look-ahead (sized for the planned dock manoeuvres,
#: which start reversing on the path, slowly) jackknifes the semi-trailer and the two carts on
#: a 2 m/s straight reverse that starts off the path: a known limit, kept visible (strict).
PP_LIMIT = pytest.mark.xfail(strict=True, reason="pure pursuit reversing fast from an offset")


@pytest.mark.parametrize("controller", ["lqr", "mpc"])
@pytest.mark.parametrize("name", PRESETS)
def test_lqr_and_mpc_reverse_from_an_offset(name: str, controller: str) -> None:
    _reverse_and_check(name, controller, OFFSET)


@pytest.mark.parametrize("name", ["car-trailer",
                                  pytest.param("truck-trailer", marks=PP_LIMIT),
                                  pytest.param("tug-2", marks=PP_LIMIT)])
def test_pure_pursuit_reverses_from_an_offset(name: str) -> None:
    _reverse_and_check(name, "pure-pursuit", (0.0, 0.1, math.radians(2.0)))


def _reverse_and_check(name: str, controller: str, offset: tuple[float, float, float]) -> None:
    v = vehicle(name)
    cfg = SimulationConfig(offset=offset, delay=0.05, seed=1)
    r = simulate_articulated(_reverse_line(name), v, controller, cfg)
    m = r.metrics
    assert m["status"] == "completed", m
    assert m["final_position_error"] <= 0.15, m
    assert math.degrees(m["final_heading_error"]) <= 3.0, m
    assert math.degrees(m["final_trailer_heading_error"]) <= 3.0, m
    assert m["max_hitch_angle"] < float(np.min(v.max_hitch_angles)), m
    assert r.states.shape[1] == 3 + v.n_trailers
    assert r.hitch_angles.shape == (len(r.times), v.n_trailers)


def test_open_loop_reversing_jackknifes_and_the_run_says_so() -> None:
    v = vehicle("truck-trailer")
    cfg = SimulationConfig(offset=OFFSET, delay=0.05, seed=1)
    r = simulate_articulated(_reverse_line("truck-trailer", 30.0), v, FeedForwardOnly(), cfg)
    m = r.metrics
    assert m["status"] == "jackknife" and m["jackknife"] and not m["completed"], m
    assert m["max_hitch_angle"] > v.max_hitch_angles[0]
    assert r.times[-1] < r.profile.duration


def test_noise_and_seed_are_deterministic() -> None:
    v = vehicle("car-trailer")
    cfg = SimulationConfig(offset=OFFSET, noise=0.01, seed=3)
    a = simulate_articulated(_reverse_line("car-trailer", 6.0), v, "lqr", cfg)
    b = simulate_articulated(_reverse_line("car-trailer", 6.0), v, "lqr", cfg)
    assert np.array_equal(a.states, b.states)


def test_bad_input_is_one_clear_error() -> None:
    with pytest.raises(InputError, match=r"controller.*'stanley'.*trailers"):
        make_articulated_controller("stanley")
    with pytest.raises(InputError, match="car with trailers"):
        simulate_articulated(_reverse_line("car-trailer"), vehicle("car"), "lqr")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="5 columns"):
        simulate_articulated(_reverse_line("car-trailer"), vehicle("tug-2"), "lqr")
    with pytest.raises(InputError, match="kinematic"):
        simulate_articulated(_reverse_line("car-trailer"), vehicle("car-trailer"), "lqr",
                             SimulationConfig(model="second_order"))


def test_track_and_animate_read_an_articulated_path_json(tmp_path: Path) -> None:
    """``nhplan track`` drives a path JSON of a car with trailers (every body in the record and
    the picture), ``nhplan animate`` draws every body, a car-only controller is one error."""
    import json
    import subprocess
    import sys

    from PIL import Image

    from nhplan.planning.result import vehicle_dict

    v = vehicle("tug-2")
    path = _reverse_line("tug-2", 6.0)
    doc = {"status": "exact", "vehicle": vehicle_dict(v), "states": path.states.tolist()}
    src = tmp_path / "path.json"
    src.write_text(json.dumps(doc))

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "nhplan_cli", *args], capture_output=True,
                              text=True, timeout=300)

    out, img, gif = tmp_path / "t.json", tmp_path / "t.png", tmp_path / "a.gif"
    proc = run("track", str(src), "--controller", "lqr", "--offset", "0,0.1,0.02", "--delay",
               "0.05", "--out", str(out), "--image", str(img))
    assert proc.returncode == 0, proc.stderr
    assert "last trailer" in proc.stdout and "no map" in proc.stdout
    data = json.loads(out.read_text())
    assert data["kind"] == "track" and data["metrics"]["status"] == "completed"
    assert len(data["states"][0]) == 5 and len(data["hitch_angles"][0]) == 2
    assert len(data["body_poses"][0]) == 3
    with Image.open(img) as im:
        assert im.size[0] > 400 and im.size[1] > 400
    proc = run("animate", str(out), "-o", str(gif), "--max-frames", "4", "--quiet")
    assert proc.returncode == 0, proc.stderr
    with Image.open(gif) as im:
        assert im.n_frames == 4
    proc = run("track", str(src), "--controller", "stanley")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "--controller" in proc.stderr
