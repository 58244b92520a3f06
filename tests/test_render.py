"""Pictures are real: the written PNG is opened and its pixels are checked where things are."""

from __future__ import annotations

import math
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import shapely
from PIL import Image

from nhplan import Body, Bounds, OccupancyGrid, Pose, Rectangle, World, vehicle
from nhplan.errors import InputError
from nhplan.planning.result import Result, Status
from nhplan.render import COLORS, draw_result, draw_world, save_figure
from nhplan.trajectory import Trajectory
from nhplan.verify import verify

DPI = 100


def _rgb(hex_color: str) -> tuple[int, int, int]:
    h = hex_color.lstrip("#")
    return (int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16))


def _png(ax, path: Path) -> np.ndarray:  # type: ignore[no-untyped-def]
    save_figure(ax, path, dpi=DPI)
    with Image.open(path) as im:
        assert im.format == "PNG"
        return np.asarray(im.convert("RGB"))


def _pixel(ax, img: np.ndarray, x: float, y: float) -> tuple[int, int, int]:  # type: ignore[no-untyped-def]
    """The colour of the saved picture at data point (x, y)."""
    fig = ax.get_figure(root=True)
    dx, dy = ax.transData.transform((x, y)) * (DPI / fig.dpi)
    row = round(img.shape[0] - dy)
    col = round(dx)
    return tuple(int(v) for v in img[row, col])  # type: ignore[return-value]


def _count(img: np.ndarray, color: str, tol: int = 8) -> int:
    return int(np.sum(np.all(np.abs(img.astype(int) - _rgb(color)) <= tol, axis=-1)))


@pytest.fixture()
def world() -> World:
    return World(
        Bounds(0.0, 0.0, 30.0, 15.0),
        (
            shapely.box(5, 0, 9, 2),
            shapely.Point(20, 8).buffer(2.0),
            shapely.box(10, 10, 14, 14).difference(shapely.box(11, 11, 13, 13)),
        ),
        start=Pose(2.0, 5.0, 0.0),
        goal=Pose(25.0, 4.0, math.pi / 2),
        vehicle=vehicle("car"),
        name="three_obstacles",
    )


def test_world_png_shows_obstacles_free_space_and_footprints(world: World, tmp_path: Path) -> None:
    ax = draw_world(world)
    img = _png(ax, tmp_path / "w.png")
    w_in, h_in = ax.get_figure(root=True).get_size_inches()
    assert img.shape[:2] == (round(h_in * DPI), round(w_in * DPI))
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20, "picture is (nearly) blank"
    obstacle = _rgb(COLORS["obstacle"])
    assert _pixel(ax, img, 7.0, 1.0) == obstacle  # inside the box
    assert _pixel(ax, img, 20.0, 8.0) == obstacle  # centre of the circle
    assert _pixel(ax, img, 10.5, 12.0) == obstacle  # the frame around the hole
    assert _pixel(ax, img, 12.0, 12.0) == (255, 255, 255)  # the hole is free
    assert _pixel(ax, img, 15.0, 6.0) == (255, 255, 255)  # open space
    # Start footprint (car: rear axle at x=2, body from x=1.15 to 5.65) is tinted green.
    r, g, b = _pixel(ax, img, 4.8, 5.4)
    assert g > r + 25 and g > b + 25
    assert _count(img, COLORS["goal"]) > 50  # goal outline and arrow
    assert ax.get_aspect() == 1.0
    assert "three_obstacles" in ax.get_title(loc="left")


def test_svg_parses_as_xml(world: World, tmp_path: Path) -> None:
    out = tmp_path / "w.svg"
    save_figure(draw_world(world), out)
    root = ET.parse(out).getroot()
    assert root.tag.endswith("svg")
    assert len(list(root.iter())) > 50


def test_occupancy_grid_is_drawn_as_one_image(tmp_path: Path) -> None:
    occ = np.zeros((100, 200), dtype=bool)
    occ[40:60, 50:80] = True  # x 5..8, y 4..6 at 0.1 m
    grid = OccupancyGrid(occ, 0.1, (0.0, 0.0))
    cells = tuple(shapely.box(5, 4, 8, 6) for _ in range(1))
    w = World(Bounds(0, 0, 20, 10), cells, start=Pose(2, 5, 0), goal=Pose(15, 5, 0),
              vehicle=vehicle("robot"), grid=grid, format="ros")
    ax = draw_world(w)
    assert len(ax.images) == 1 and len(ax.patches) < 10
    img = _png(ax, tmp_path / "g.png")
    assert _pixel(ax, img, 6.5, 5.0) == _rgb(COLORS["obstacle"])
    assert _pixel(ax, img, 10.0, 2.0) == (255, 255, 255)


@dataclass(frozen=True)
class _CarWithTrailer:
    """A two-body vehicle (the contract trailers will use): the trailer sits 3 m behind."""

    name: str = "two_bodies"

    @property
    def state_names(self) -> tuple[str, ...]:
        return ("x", "y", "yaw")

    @property
    def bodies(self) -> tuple[Body, ...]:
        return (
            Body("car", Rectangle(-0.5, -0.8, 2.5, 0.8)),
            Body("trailer", Rectangle(-1, -0.7, 1, 0.7)),
        )

    @property
    def min_turning_radius(self) -> float:
        return 4.0

    def body_poses(self, states: np.ndarray) -> np.ndarray:
        s = np.asarray(states, dtype=float).reshape(-1, 3)
        trailer = s - np.stack([3 * np.cos(s[:, 2]), 3 * np.sin(s[:, 2]), 0 * s[:, 2]], axis=1)
        return np.stack([s, trailer], axis=1)


def test_every_body_of_the_vehicle_is_drawn(world: World, tmp_path: Path) -> None:
    veh = _CarWithTrailer()
    ax = draw_world(world, veh, start=Pose(15.0, 5.0, 0.0))  # type: ignore[arg-type]
    img = _png(ax, tmp_path / "t.png")
    for x in (16.0, 12.0):  # inside the car, inside the trailer
        r, g, b = _pixel(ax, img, x, 5.4)
        assert g > r + 25 and g > b + 25, x
    assert _pixel(ax, img, 13.5, 5.0) != _pixel(ax, img, 12.0, 5.4)  # gap between the bodies


def _hand_result(world: World) -> Result:
    """A path with a reverse leg and a sideways jump, judged by the real verifier."""
    veh = vehicle("car")
    fwd = np.stack([np.linspace(2, 12, 201), np.full(201, 5.0), np.zeros(201)], axis=1)
    rev = np.stack([np.linspace(12, 9, 61), np.full(61, 5.0), np.zeros(61)], axis=1)[1:]
    side = np.stack([np.full(60, 9.0), np.linspace(5.0, 8.0, 60), np.zeros(60)], axis=1)[1:]
    states = np.concatenate([fwd, rev, side])
    dirs = np.concatenate([np.ones(200), -np.ones(60), np.ones(60)]).astype(np.int8)
    ver = verify(states, dirs, world, veh, start=states[0], goal=states[-1])
    traj = Trajectory(states, dirs[:-1].copy(), 16.0)
    return Result(
        status=Status.EXACT, trajectory=traj,
        planning_time=0.25, planner="prm", metric="se2", seed=1, world=world, vehicle=veh,
        start=Pose.of(states[0]), goal=Pose.of(states[-1]), verification=ver,
        tree=np.array([[[2.0, 12.0], [8.0, 13.5]], [[8.0, 13.5], [16.0, 13.0]]]),
    )


def test_result_picture_shows_gears_cusps_violations_tree(world: World, tmp_path: Path) -> None:
    res = _hand_result(world)
    assert not res.feasible and res.violations["sideways"] > 0
    ax = draw_result(res, tree=True).axes[0]
    img = _png(ax, tmp_path / "r.png")
    assert _count(img, COLORS["forward"]) > 100
    assert _count(img, COLORS["reverse"]) > 20
    assert _count(img, COLORS["violation"], tol=30) > 30  # red x on the sideways states
    assert _count(img, COLORS["tree"], tol=20) > 50
    title = ax.get_title(loc="left")
    assert "prm" in title and "se2" in title and "16.00 m" in title and "0.25 s" in title
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "forward" in labels and "reverse" in labels
    assert any(lb.startswith("cusp") for lb in labels)
    assert any(lb.startswith("violation") and "sideways" in lb for lb in labels)


def test_result_without_a_path_still_draws(world: World, tmp_path: Path) -> None:
    res = Result(
        status=Status.TIMEOUT, trajectory=Trajectory.empty(), planning_time=1.0, planner="rrt",
        metric="dubins", seed=None,
        world=world, vehicle=vehicle("car"), start=world.start, goal=world.goal,  # type: ignore[arg-type]
    )
    ax = draw_result(res).axes[0]
    img = _png(ax, tmp_path / "none.png")
    title = ax.get_title(loc="left")
    assert "no path (timeout" in title and "inf" not in title and "0.00 m" not in title
    assert "three_obstacles" in title and "vehicle car" in title
    assert _pixel(ax, img, 7.0, 1.0) == _rgb(COLORS["obstacle"])


def test_save_is_atomic_and_rejects_unknown_types(world: World, tmp_path: Path) -> None:
    out = tmp_path / "keep.png"
    out.write_bytes(b"old")
    ax = draw_world(world)
    with pytest.raises(InputError, match="unsupported image type"):
        save_figure(ax, tmp_path / "x.jpg")
    fig = ax.get_figure(root=True)

    def boom(*args: object, **kwargs: object) -> None:
        raise RuntimeError("disk on fire")

    fig.savefig = boom  # type: ignore[method-assign]
    with pytest.raises(RuntimeError):
        save_figure(fig, out)
    assert out.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.png"]  # no temp file left
    with pytest.raises(OSError):
        save_figure(draw_world(world), tmp_path / "missing" / "x.png")


def test_import_render_does_not_load_matplotlib() -> None:
    import subprocess

    code = "import sys, nhplan.render; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
