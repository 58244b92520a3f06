"""The articulated vehicle model: its ODE against the exact hitch geometry, presets, arcs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import nhplan
from nhplan.errors import InputError
from nhplan.vehicles import CarWithTrailers, Trailer, vehicle
from nhplan.vehicles.car import Car

TRAILER_PRESETS = ("car-trailer", "truck-trailer", "tug-2")


def _off_axle_3() -> CarWithTrailers:
    """Three trailers, hitches ahead of, behind and on the towing axles."""
    car = Car(name="t", wheelbase=2.5, length=4.0, width=1.8, rear_overhang=0.8, max_steer=0.6)
    return CarWithTrailers(
        tractor=car,
        hitch_offset=-1.1,
        trailers=(
            Trailer(length=2.0, width=1.5, front=1.0, rear=1.0, hitch_offset=0.7,
                    max_hitch_angle=1.2),
            Trailer(length=3.0, width=1.5, front=1.2, rear=1.4, hitch_offset=-1.9,
                    max_hitch_angle=1.0),
            Trailer(length=1.5, width=1.2, front=0.5, rear=0.9, max_hitch_angle=1.4),
        ),
    )


def _geometry(model: CarWithTrailers, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axle positions ``(n, k+1, 2)`` and hitch gaps, written out here from the definitions
    (hitch = tower axle + h e(tower yaw); trailer axle = hitch - d e(trailer yaw))."""
    n, k = states.shape[0], model.n_trailers
    axles = np.empty((n, k + 1, 2))
    axles[:, 0] = states[:, :2]
    hitch_offsets = [model.hitch_offset] + [t.hitch_offset for t in model.trailers]
    for i, t in enumerate(model.trailers):
        tower_yaw, yaw = states[:, 2 + i], states[:, 3 + i]
        hitch = axles[:, i] + hitch_offsets[i] * np.stack([np.cos(tower_yaw),
                                                           np.sin(tower_yaw)], axis=1)
        axles[:, i + 1] = hitch - t.length * np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    return axles, states[:, 2:]


@pytest.mark.parametrize("name", [*TRAILER_PRESETS, "off-axle-3"])
def test_ode_matches_finite_difference_of_exact_geometry(name: str) -> None:
    model = _off_axle_3() if name == "off-axle-3" else vehicle(name)
    assert isinstance(model, CarWithTrailers)
    rng = np.random.default_rng(7)
    n, k = 200, model.n_trailers
    states = np.empty((n, 3 + k))
    states[:, :2] = rng.uniform(-20, 20, (n, 2))
    states[:, 2] = rng.uniform(-math.pi, math.pi, n)
    for i in range(k):
        states[:, 3 + i] = states[:, 2 + i] - rng.uniform(-1.2, 1.2, n)
    controls = np.stack([rng.uniform(-2, 2, n),
                         rng.uniform(-model.max_steer, model.max_steer, n)], axis=1)
    f = model.derivative(states, controls)
    assert f.shape == (n, 3 + k)
    eps = 1e-5
    ahead, _ = _geometry(model, states + eps * f)
    behind, _ = _geometry(model, states - eps * f)
    velocity = (ahead - behind) / (2 * eps)  # (n, k+1, 2) axle velocities
    yaws = states[:, 2:]
    normal = np.stack([-np.sin(yaws), np.cos(yaws)], axis=2)
    along = np.stack([np.cos(yaws), np.sin(yaws)], axis=2)
    slip = np.sum(velocity * normal, axis=2)
    assert np.max(np.abs(slip)) < 1e-6  # no axle slides sideways
    # the tractor's own axle moves at v along its heading and turns at v tan(steer) / L
    assert np.allclose(np.sum(velocity[:, 0] * along[:, 0], axis=1), controls[:, 0], atol=1e-6)
    expected_w = controls[:, 0] * np.tan(controls[:, 1]) / model.wheelbase
    assert np.allclose(f[:, 2], expected_w, atol=1e-12)


def test_on_axle_matches_lavalle_formula() -> None:
    car = Car(name="t", wheelbase=2.5, length=4.0, width=1.8, rear_overhang=0.8, max_steer=0.6)
    lengths = (2.0, 3.0, 1.5)
    model = CarWithTrailers(
        tractor=car, hitch_offset=0.0,
        trailers=tuple(Trailer(length=d, width=1.0, front=0.5, rear=0.5, max_hitch_angle=1.5)
                       for d in lengths),
    )
    rng = np.random.default_rng(3)
    states = rng.uniform(-1.5, 1.5, (50, 6))
    v = rng.uniform(-2, 2, 50)
    f = model.derivative(states, np.stack([v, np.full(50, 0.3)], axis=1))
    th = states[:, 2:]
    for i in range(1, 4):
        prod = np.prod([np.cos(th[:, j - 1] - th[:, j]) for j in range(1, i)], axis=0)
        lavalle = v / lengths[i - 1] * prod * np.sin(th[:, i - 1] - th[:, i])
        assert np.allclose(f[:, 2 + i], lavalle, atol=1e-12)


@pytest.mark.parametrize("name", TRAILER_PRESETS)
def test_hitch_points_coincide_and_poses(name: str) -> None:
    model = vehicle(name)
    assert isinstance(model, CarWithTrailers)
    rng = np.random.default_rng(1)
    states = rng.uniform(-3, 3, (100, 3 + model.n_trailers))
    hp = model.hitch_points(states)
    assert hp.shape == (100, model.n_trailers, 2, 2)
    assert np.max(np.abs(hp[:, :, 0] - hp[:, :, 1])) < 1e-12
    axles, _ = _geometry(model, states)
    assert np.allclose(model.body_poses(states)[:, :, :2], axles, atol=1e-12)
    assert len(model.bodies) == model.n_trailers + 1
    assert model.body_poses(states).shape == (100, model.n_trailers + 1, 3)


def test_presets_geometry_from_issue() -> None:
    truck = vehicle("truck-trailer")
    assert isinstance(truck, CarWithTrailers)
    tractor = truck.tractor
    assert (tractor.wheelbase, tractor.width, tractor.max_steer) == (3.5, 3.0, 0.6)
    assert tractor.footprint.as_list() == [-1.0, -1.5, 4.5, 1.5]
    assert truck.hitch_offset == 0.0
    (semi,) = truck.trailers
    # in line at the origin heading east: the kingpin at 0, body from +1 to -9, axle at -8
    rect = semi.rectangle
    axle_x = truck.body_poses([0.0, 0.0, 0.0, 0.0])[0, 1, 0]
    assert axle_x == -8.0
    assert (axle_x + rect.xmax, axle_x + rect.xmin, rect.ymax - rect.ymin) == (1.0, -9.0, 3.0)
    assert vehicle("tug-2").n_trailers == 2 and vehicle("car-trailer").n_trailers == 1
    assert nhplan.CarWithTrailers is CarWithTrailers and nhplan.Trailer is Trailer


def test_in_line_limits_and_angles() -> None:
    tug = vehicle("tug-2")
    assert isinstance(tug, CarWithTrailers)
    s = tug.in_line([[1.0, 2.0, 3.1], [0.0, 0.0, -3.1]])
    assert np.all(tug.hitch_angles(s) == 0) and tug.within_limits(s).all()
    # hitch angles are wrapped: -3.1 vs 3.1 differ by 0.083 rad, not 6.2
    wrapped = tug.hitch_angles([0.0, 0.0, 3.1, -3.1, -3.1])
    assert np.allclose(wrapped, [[6.2 - 2 * math.pi, 0.0]])
    limit = tug.trailers[1].max_hitch_angle
    ok = tug.within_limits([[0, 0, 0, 0, limit - 1e-9], [0, 0, 0, 0, limit + 1e-9]])
    assert ok.tolist() == [True, False]


@pytest.mark.parametrize("v_sign", [1, -1])
@pytest.mark.parametrize("kappa", [0.0, 0.15, -0.19])
def test_integrate_arc_exact_tractor_and_converged_trailers(v_sign: int, kappa: float) -> None:
    truck = vehicle("tug-2")
    assert isinstance(truck, CarWithTrailers)
    start = np.array([[1.0, -2.0, 0.4, 0.6, 0.1], [0.0, 0.0, 0.0, 0.0, 0.0]])
    out = truck.integrate_arc(start, v_sign, kappa, 7.3, 0.5)
    assert out.shape == (16, 2, 5)
    assert np.array_equal(out[0], start)
    # tractor exactly on its arc
    s = v_sign * np.linspace(0, 7.3, 16)
    yaw = 0.4 + kappa * s
    if kappa:
        x = 1.0 + (np.sin(yaw) - math.sin(0.4)) / kappa
        y = -2.0 - (np.cos(yaw) - math.cos(0.4)) / kappa
    else:
        x, y = 1.0 + s * math.cos(0.4), -2.0 + s * math.sin(0.4)
    assert np.allclose(out[:, 0, 0], x, atol=1e-12) and np.allclose(out[:, 0, 1], y, atol=1e-12)
    # trailer headings converged: a 10x finer integration agrees to 1e-7 (even jackknifing)
    fine = truck.integrate_arc(start, v_sign, kappa, 7.3, 0.5, max_substep=0.005)
    assert np.max(np.abs(nhplan.wrap_angle(out[..., 3:] - fine[..., 3:]))) < 1e-7


def test_integrate_arc_has_no_slip() -> None:
    truck = vehicle("truck-trailer")
    assert isinstance(truck, CarWithTrailers)
    out = truck.integrate_arc(truck.in_line([0.0, 0.0, 0.0]), -1, 0.18, 12.0, 0.001)[:, 0]
    poses = truck.body_poses(out)
    d = np.diff(poses[:, 1, :2], axis=0)
    mid = poses[:-1, 1, 2] + 0.5 * nhplan.wrap_angle(np.diff(poses[:, 1, 2]))
    sideways = -d[:, 0] * np.sin(mid) + d[:, 1] * np.cos(mid)
    assert np.max(np.abs(sideways)) < 1e-9  # per mm of tractor arc
    assert abs(truck.hitch_angles(out[-1])[0, 0]) > 0.3  # reversing on a curve folds the hitch


def test_invalid_parameters_are_input_errors() -> None:
    car = vehicle("car")
    assert isinstance(car, Car)
    t = Trailer(length=2.0, width=1.5, front=1.0, rear=1.0, max_hitch_angle=1.0)
    with pytest.raises(InputError, match="max_hitch_angle"):
        Trailer(length=2.0, width=1.5, front=1.0, rear=1.0, max_hitch_angle=math.pi)
    with pytest.raises(InputError, match="front"):
        Trailer(length=2.0, width=1.5, front=-1.0, rear=1.0, max_hitch_angle=1.0)
    with pytest.raises(InputError, match="trailers"):
        CarWithTrailers(tractor=car, hitch_offset=0.0, trailers=())
    with pytest.raises(InputError, match="trailers"):
        CarWithTrailers(tractor=car, hitch_offset=0.0, trailers=(t,) * 4)
    model = CarWithTrailers(tractor=car, hitch_offset=0.0, trailers=(t,))
    with pytest.raises(InputError, match="states"):
        model.body_poses([0.0, 0.0, 0.0])


def test_to_dict_lets_an_outside_program_check_the_hitch() -> None:
    model = _off_axle_3()
    d = model.to_dict()
    state = np.array([0.5, 1.0, 0.2, -0.3, 0.4, 0.1])
    poses = model.body_poses(state)[0]
    bodies = d["bodies"]
    assert isinstance(bodies, list) and len(bodies) == 4
    for i, body in enumerate(bodies[1:], start=1):
        tower = poses[body["towed_by"]]
        own = poses[i]

        def place(pose: np.ndarray, p: list[float]) -> np.ndarray:
            c, s = math.cos(pose[2]), math.sin(pose[2])
            return np.array([pose[0] + c * p[0] - s * p[1], pose[1] + s * p[0] + c * p[1]])

        gap = place(tower, body["hitch_on_tower"]) - place(own, body["hitch_on_body"])
        assert np.hypot(*gap) < 1e-12
