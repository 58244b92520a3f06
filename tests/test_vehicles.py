"""Car parameters, presets and validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

import nhplan
from nhplan import Car, InputError, Pose, vehicle
from nhplan.geometry import to_world, wrap_angle


def test_tpcap_preset_matches_competition_vehicle() -> None:
    car = vehicle("tpcap")
    assert car.wheelbase == 2.8
    assert car.front_overhang == pytest.approx(0.96)
    assert car.rear_overhang == 0.929
    assert car.width == 1.942
    assert car.min_turning_radius == pytest.approx(2.8 / math.tan(0.75))
    fp = car.footprint
    assert (fp.xmin, fp.xmax) == pytest.approx((-0.929, 2.8 + 0.96))
    assert (fp.ymin, fp.ymax) == pytest.approx((-0.971, 0.971))


def test_turning_radius_and_steer_are_two_views_of_one_limit() -> None:
    a = Car(wheelbase=2.0, length=3.0, width=1.5, rear_overhang=0.5, max_steer=0.5)
    b = Car(
        wheelbase=2.0,
        length=3.0,
        width=1.5,
        rear_overhang=0.5,
        min_turning_radius=a.min_turning_radius,
    )
    assert b.max_steer == pytest.approx(0.5)
    with pytest.raises(InputError, match="disagrees"):
        Car(
            wheelbase=2.0,
            length=3.0,
            width=1.5,
            rear_overhang=0.5,
            max_steer=0.5,
            min_turning_radius=1.0,
        )


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("wheelbase", -1.0),
        ("wheelbase", float("nan")),
        ("width", 0.0),
        ("length", float("inf")),
        ("rear_overhang", -0.1),
        ("rear_overhang", 5.0),
        ("max_steer", math.pi / 2),
        ("max_steer", 2.0),
        ("max_steer", -0.3),
    ],
)
def test_invalid_parameters_raise_input_error(field: str, value: float) -> None:
    params = {"wheelbase": 2.0, "length": 3.0, "width": 1.5, "rear_overhang": 0.5, "max_steer": 0.5}
    params[field] = value
    with pytest.raises(InputError) as err:
        Car(**params)  # type: ignore[arg-type]
    assert field in str(err.value)
    assert isinstance(err.value, ValueError)


def test_vehicle_from_mapping_and_unknown_preset() -> None:
    car = vehicle({"preset": "car", "width": 2.0})
    assert car.width == 2.0 and car.wheelbase == nhplan.PRESETS["car"].wheelbase
    car = vehicle(
        {"wheelbase": 1, "length": 2, "width": 1, "rear_overhang": 0.2, "max_steer_deg": 30}
    )
    assert car.max_steer == pytest.approx(math.radians(30))
    with pytest.raises(InputError, match="unknown vehicle preset 'bus'"):
        vehicle("bus")
    with pytest.raises(InputError, match="unknown vehicle field"):
        vehicle({"preset": "car", "wheel_base": 3})


def test_load_vehicle_from_yaml(tmp_path) -> None:  # type: ignore[no-untyped-def]
    f = tmp_path / "van.yaml"
    f.write_text(
        "name: van\nwheelbase: 3.2\nlength: 5.1\nwidth: 2.0\nrear_overhang: 0.9\nmax_steer: 0.55\n"
    )
    car = nhplan.load_vehicle(f)
    assert car.name == "van" and car.wheelbase == 3.2
    bad = tmp_path / "bad.yaml"
    bad.write_text("wheelbase: [3\n")
    with pytest.raises(InputError, match=r"bad\.yaml:\d+: YAML syntax error"):
        nhplan.load_vehicle(bad)


def test_kinematics_follow_the_bicycle_model() -> None:
    car = vehicle("car")
    d = car.derivative([0.0, 0.0, math.pi / 2], [2.0, 0.3])
    assert d == pytest.approx([0.0, 2.0, 2.0 / car.wheelbase * math.tan(0.3)], abs=1e-12)


def test_pose_wraps_and_validates() -> None:
    assert Pose(0, 0, math.pi).yaw == -math.pi
    assert Pose(0, 0, 3 * math.pi / 2).yaw == pytest.approx(-math.pi / 2)
    with pytest.raises(InputError, match="yaw"):
        Pose(0, 0, float("nan"))
    w = wrap_angle(np.array([-math.pi, math.pi, 7.0, -1e-17]))
    assert np.all((w >= -math.pi) & (w < math.pi))


def test_body_frame_transform() -> None:
    pts = to_world([[1.0, 2.0, math.pi / 2]], [[1.0, 0.0], [0.0, 1.0]])
    assert pts[0] == pytest.approx(np.array([[1.0, 3.0], [0.0, 2.0]]))
