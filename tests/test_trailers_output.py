"""Articulated results as JSON (schema, hitch geometry an outside program can check) and
pictures that draw every body."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import jsonschema
import numpy as np
from PIL import Image

import nhplan
from nhplan import Pose, Status, Trajectory
from nhplan.planning.result import Result
from nhplan.render import save_figure
from nhplan.vehicles import CarWithTrailers

REPO = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((REPO / "docs" / "result.schema.json").read_text())


def _result() -> Result:
    """A truck path in trailer_yard (integrated here, not planned): 12 m west, then a bend."""
    world = nhplan.load_world(REPO / "maps" / "trailer_yard.yaml")
    truck = world.vehicle
    assert isinstance(truck, CarWithTrailers) and world.start is not None
    s0 = truck.in_line(world.start.as_array())
    a = truck.integrate_arc(s0, 1, 0.0, 6.0, 0.05)[:, 0]
    b = truck.integrate_arc(a[-1:], 1, 0.05, 6.0, 0.05)[1:, 0]
    states = np.vstack([a, b])
    traj = Trajectory.of(states)
    v = nhplan.verify(states, np.ones(len(states)), world, truck, states[0], states[-1],
                      check_step=0.01)
    stats = {"setup_time": 0.0, "search_time": 0.1, "first_solution_time": 0.1,
             "polish_time": 0.0, "stopped_by": "planner", "checker_calls": 0,
             "verify_time": 0.0, "wall_time": 0.1}
    return Result(Status.EXACT, traj, 0.1, "test", "reeds_shepp", 1, world, truck,
                  Pose.of(states[0, :3]), Pose.of(states[-1, :3]), stats=stats, verification=v)


def _place(pose: list[float], point: list[float]) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([pose[0] + c * point[0] - s * point[1], pose[1] + s * point[0] + c * point[1]])


def test_json_matches_schema_and_an_outside_program_can_check_the_hitch() -> None:
    r = _result()
    assert r.feasible
    data = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    jsonschema.validate(data, SCHEMA, cls=jsonschema.Draft202012Validator)
    assert data["state_names"] == ["x", "y", "yaw", "yaw_1"]
    assert len(data["states"][0]) == 4 and len(data["hitch_angles"]) == len(data["states"])
    bodies = data["vehicle"]["bodies"]
    assert [b["name"] for b in bodies] == ["tractor", "trailer_1"]
    # what an outside program does with the file alone
    worst = 0.0
    for state, poses, angles in zip(data["states"], data["body_poses"], data["hitch_angles"],
                                    strict=True):
        for i, body in enumerate(bodies[1:], start=1):
            tower = poses[body["towed_by"]]
            gap = _place(tower, body["hitch_on_tower"]) - _place(poses[i], body["hitch_on_body"])
            worst = max(worst, float(np.hypot(*gap)))
            assert abs(angles[i - 1]) <= body["max_hitch_angle"]
            turn = (state[2 + i - 1] - state[2 + i] + math.pi) % (2 * math.pi) - math.pi
            assert math.isclose(turn, angles[i - 1], abs_tol=1e-12)
    assert worst <= 1e-6


def test_picture_draws_every_body(tmp_path: Path) -> None:
    from nhplan.render.pictures import draw_result

    r = _result()
    fig = draw_result(r, crop=False)
    out = tmp_path / "truck.png"
    save_figure(fig, out)
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape[0] > 100 and img.std() > 0
    # the trailer's footprints are drawn: polygons with the trailer's size among the artists
    ax = fig.axes[0]
    sizes = set()
    for coll in ax.collections:
        for path in getattr(coll, "get_paths", list)():
            v = path.vertices
            if len(v) >= 4:
                sizes.add(round(float(np.hypot(*(v[1] - v[0]))), 2))
    assert 10.0 in sizes and 5.5 in sizes  # the semi-trailer's 10 m body, the tractor's 5.5 m


def test_cli_show_draws_the_trailers(tmp_path: Path) -> None:
    out = tmp_path / "yard.png"
    proc = subprocess.run([sys.executable, "-m", "nhplan_cli", "show",
                           str(REPO / "maps" / "tug_yard.yaml"), "-o", str(out)],
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    img = Image.open(out)
    assert img.size[0] > 100
