"""Cars with trailers from presets, vehicle YAML files, world files and --vehicle."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

import nhplan
from nhplan.errors import InputError
from nhplan.vehicles import CarWithTrailers, load_vehicle, vehicle

REPO = Path(__file__).resolve().parents[1]
MAPS = REPO / "maps"

RIG = """\
vehicle:
  name: rig
  tractor: {preset: car, width: 1.9}
  hitch_offset: -1.0
  trailers:
    - {length: 2.3, width: 1.6, front: 1.2, rear: 1.2, hitch_offset: -1.5,
       max_hitch_angle_deg: 60}
    - {length: 2.0, width: 1.5, front: 1.0, rear: 1.0, max_hitch_angle: 1.0}
"""


def cli(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "nhplan_cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120, check=False)


def test_presets_by_name_and_spelling() -> None:
    assert vehicle("truck_trailer") is vehicle("truck-trailer") is load_vehicle("Truck-Trailer")
    with pytest.raises(InputError, match="did you mean 'tug-2'"):
        vehicle("tug2x")


def test_vehicle_file_with_trailers(tmp_path: Path) -> None:
    path = tmp_path / "rig.yaml"
    path.write_text(RIG)
    rig = load_vehicle(path)
    assert isinstance(rig, CarWithTrailers)
    assert rig.name == "rig" and rig.n_trailers == 2 and rig.tractor.width == 1.9
    assert rig.trailers[0].max_hitch_angle == pytest.approx(math.radians(60))
    assert rig.offsets == (-1.0, -1.5)
    # a preset with a change is named after the file
    path2 = tmp_path / "long_hitch.yaml"
    path2.write_text("preset: truck-trailer\nhitch_offset: -0.4\n")
    truck = load_vehicle(path2)
    assert isinstance(truck, CarWithTrailers)
    assert truck.name == "long_hitch" and truck.hitch_offset == -0.4
    assert truck.trailers == vehicle("truck-trailer").trailers  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("preset: tug-2\ntrailers:\n  - {length: 0, width: 1, front: 1, rear: 1, "
         "max_hitch_angle: 1}\n", ":3: field 'trailers[0].length': must be > 0, got 0.0"),
        ("preset: tug-2\ntrailers:\n  - {length: 2, width: 1, front: 1, rear: 1}\n",
         ":3: field 'trailers[0]': missing trailer field(s) max_hitch_angle"),
        ("preset: tug-2\ntrailers:\n  - {length: 2, width: 1, front: 1, rear: 1, "
         "max_hitch_angle: 1, tyre: 3}\n", ":3: field 'trailers[0].tyre': unknown trailer field"),
        ("preset: tug-2\ntrailers:\n  - {length: yes, width: 1, front: 1, rear: 1, "
         "max_hitch_angle: 1}\n", ":3: field 'trailers[0].length': must be a number"),
        ("preset: truck-trailer\ntrailers: []\n",
         ":2: field 'trailers': must be a list of 1 to 3 trailers"),
        ("tractor: car\n", "field 'trailers': give the trailers"),
        ("tractor: {wheelbase: -2, length: 4, width: 2, rear_overhang: 1, max_steer: 0.5}\n"
         "trailers: []\n", ":1: field 'tractor.wheelbase': must be > 0"),
        ("preset: car\ntrailers: [{length: 2, width: 1, front: 1, rear: 1, max_hitch_angle: 1}]\n",
         ":1: field 'preset': 'car' is not a vehicle with trailers"),
        ("preset: truck-trailer\nhitch_offset: .inf\n", ":2: field 'hitch_offset'"),
        ("preset: truck-trailer\nwheelbase: 3\n",
         ":2: field 'wheelbase': unknown field(s) wheelbase of a vehicle with trailers"),
        ("preset: tug-2\ntrailers:\n  - {length: 2, width: 1, front: 1, rear: 1, "
         "max_hitch_angle: 4}\n", ":3: field 'trailers[0].max_hitch_angle': must be in (0, pi)"),
    ],
)
def test_bad_trailer_files_are_one_line_errors(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_vehicle(path)
    line = str(info.value)
    assert "\n" not in line and str(path) in line and message in line, line


def test_world_names_a_trailer_vehicle(tmp_path: Path) -> None:
    world_file = tmp_path / "yard.yaml"
    world_file.write_text(
        "bounds: [0, 0, 60, 30]\nobstacles:\n  - rectangle: {center: [50, 25], size: [2, 2]}\n"
        "start: [20, 10, 0]\ngoal: [40, 10, 0]\nvehicle:\n  preset: car-trailer\n"
        "  trailers:\n    - {length: 3, width: 1.6, front: 1.0, rear: 1.5, max_hitch_angle: 0.9}\n"
    )
    world = nhplan.load_world(world_file)
    assert isinstance(world.vehicle, CarWithTrailers)
    assert world.vehicle.trailers[0].length == 3.0
    world_file.write_text(world_file.read_text().replace("length: 3,", "length: -3,"))
    with pytest.raises(InputError, match=r"yard.yaml:9: field 'vehicle.trailers\[0\].length'"):
        nhplan.load_world(world_file)


def test_problem_start_and_goal_as_poses_mean_in_line() -> None:
    world = nhplan.load_world(MAPS / "trailer_yard.yaml")
    p = nhplan.Problem.create(world)
    assert p.vehicle is world.vehicle
    truck = world.vehicle
    assert isinstance(truck, CarWithTrailers)
    cc = nhplan.CollisionChecker(world, truck)
    ends = truck.in_line([p.start.as_array(), p.goal.pose.as_array()])
    assert cc.is_valid(ends).all()


def test_cli_validate_trailer_worlds_and_vehicle_option(tmp_path: Path) -> None:
    worlds = [MAPS / "trailer_yard.yaml", MAPS / "trailer_lane.yaml", MAPS / "tug_yard.yaml"]
    proc = cli("validate", *worlds)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert "vehicle truck-trailer" in lines[0] and "vehicle tug-2" in lines[2]
    assert all("start (" in ln and " free" in ln and "collision" not in ln for ln in lines)
    proc = cli("validate", MAPS / "trailer_yard.yaml", "--vehicle", "car-trailer")
    assert proc.returncode == 0 and "vehicle car-trailer" in proc.stdout, proc.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("preset: tug-2\nhitch_offset: [1]\n")
    proc = cli("validate", MAPS / "open_field.yaml", "--vehicle", bad)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert f"{bad}:2: field 'hitch_offset'" in proc.stderr
