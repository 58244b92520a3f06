"""The worlds shipped in maps/: all load, each has start, goal and vehicle, and both footprints
are free and inside the bounds (checked with shapely polygons of the footprint corners)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely

import nhplan
from nhplan.geometry import to_world
from nhplan.vehicles.car import pose_states

MAPS = Path(__file__).resolve().parents[1] / "maps"
REQUIRED = (
    "parallel_parking",
    "bay_parking",
    "narrow_corridor",
    "maze",
    "open_field",
    "loading_yard",
    "trailer_yard",
    "trailer_lane",
    "tug_yard",
)
#: The worlds whose vehicle pulls trailers, and the preset each names.
ARTICULATED = {"trailer_yard": "truck-trailer", "trailer_lane": "truck-trailer",
               "tug_yard": "tug-2"}
SHIPPED = sorted(MAPS.glob("*.yaml"))


def footprint(world: nhplan.World, pose: nhplan.Pose) -> shapely.Polygon:
    assert world.vehicle is not None
    polys = []
    poses = world.vehicle.body_poses(pose_states(world.vehicle, pose.as_array()))[0]
    for body, bpose in zip(world.vehicle.bodies, poses, strict=True):
        polys.append(shapely.Polygon(to_world(bpose[None], body.rectangle.corners())[0]))
    return shapely.union_all(polys)


def test_required_worlds_are_shipped() -> None:
    names = {p.stem for p in SHIPPED}
    assert set(REQUIRED) <= names
    assert len(SHIPPED) >= 9


def _width(vehicle: object) -> float:
    """The widest body (the car's width; for a car with trailers, its widest body)."""
    return max(b.rectangle.width for b in vehicle.bodies)  # type: ignore[attr-defined]


@pytest.mark.parametrize("name", sorted(ARTICULATED))
def test_trailer_worlds_name_their_vehicle(name: str) -> None:
    world = nhplan.load_world(MAPS / f"{name}.yaml")
    assert isinstance(world.vehicle, nhplan.CarWithTrailers)
    assert world.vehicle == nhplan.vehicle(ARTICULATED[name])


def test_trailer_yard_is_the_semi_trailer_dock() -> None:
    """The issue's dock: 12 m wide, 23 m deep, start 18 m to the side heading west, the goal
    facing out of the dock with the whole trailer inside it."""
    world = nhplan.load_world(MAPS / "trailer_yard.yaml")
    truck = world.vehicle
    assert isinstance(truck, nhplan.CarWithTrailers) and world.start and world.goal
    free = shapely.box(*world.bounds.as_list()).difference(world.obstacle_union)
    dock = free.intersection(shapely.box(-50, 0, 50, 22.99))  # below the yard (y > 23)
    assert dock.bounds == (-6.0, 0.0, 6.0, 22.99) and dock.area == pytest.approx(12 * 22.99)
    assert not free.contains(shapely.box(-6.01, 0.0, 6.0, 23.0))  # walls at x = +-6
    assert abs(world.start.x - world.goal.x) == 18.0
    assert np.cos(world.start.yaw) == pytest.approx(-1.0)  # west
    assert np.sin(world.goal.yaw) == pytest.approx(1.0)  # facing out (north)
    poses = truck.body_poses(pose_states(truck, world.goal.as_array()))[0]
    trailer = shapely.Polygon(to_world(poses[1][None], truck.bodies[1].rectangle.corners())[0])
    assert dock.contains(trailer) and trailer.bounds[1] < 5.0  # deep inside


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_world_is_valid(path: Path) -> None:
    world = nhplan.load_world(path)
    assert world.format == "nhplan-yaml" and world.name == path.stem
    assert world.start is not None and world.goal is not None and world.vehicle is not None
    assert world.metadata.get("description")
    assert len(world.obstacles) >= 3
    assert all(o.is_valid and o.area > 0 for o in world.obstacles)
    box = shapely.box(*world.bounds.as_list())
    for pose in (world.start, world.goal):
        fp = footprint(world, pose)
        assert box.contains(fp), f"{path.name}: footprint at {pose} leaves the bounds"
        assert not fp.intersects(world.obstacle_union), f"{path.name}: {pose} collides"
        # room for the planners' collision margin (a few centimetres) and then some
        assert fp.distance(world.obstacle_union) >= 0.3, f"{path.name}: {pose} too tight"
        assert box.buffer(-0.3).contains(fp)


def test_parallel_parking_gap_needs_a_manoeuvre() -> None:
    world = nhplan.load_world(MAPS / "parallel_parking.yaml")
    assert world.vehicle is not None and world.goal is not None
    fp = footprint(world, world.goal)
    # the cars in front of and behind the goal along the kerb
    lane = shapely.box(0, fp.bounds[1], 32, fp.bounds[3])
    xs = sorted(o.bounds for o in world.obstacles if o.intersects(lane) and o.area < 10)
    behind = max(b[2] for b in xs if b[2] <= fp.bounds[0])
    ahead = min(b[0] for b in xs if b[0] >= fp.bounds[2])
    gap = ahead - behind
    length = world.vehicle.length  # type: ignore[union-attr]
    # a real parallel-parking gap: longer than the car, much shorter than a drive-in gap
    assert 1.3 * length <= gap <= 1.7 * length, gap


def test_demo_map_is_parallel_parking() -> None:
    makefile = (MAPS.parent / "Makefile").read_text()
    assert "maps/parallel_parking.yaml" in makefile


def test_shipped_worlds_gaps_fit_the_car() -> None:
    """No passage the car must use is narrower than 1.3 x its width: the free space eroded by
    0.65 x width (half of 1.3 x width) still connects start and goal."""
    for name in REQUIRED:
        world = nhplan.load_world(MAPS / f"{name}.yaml")
        assert world.vehicle is not None and world.start is not None and world.goal is not None
        free = shapely.box(*world.bounds.as_list()).difference(world.obstacle_union)
        width = _width(world.vehicle)
        core = free.buffer(-0.65 * width)
        parts = list(getattr(core, "geoms", [core]))
        s = shapely.Point(world.start.x, world.start.y)
        g = shapely.Point(world.goal.x, world.goal.y)
        # the reference points sit inside the car, at least half a width from its sides, so
        # they lie in the eroded space; both must be in the same connected part
        ids = [
            next((i for i, p in enumerate(parts) if p.distance(q) < 0.7 * width), -1)
            for q in (s, g)
        ]
        assert ids[0] >= 0 and ids[0] == ids[1], name
        assert np.isfinite(core.area)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_world_start_goal_valid_for_fcl_checker(path: Path) -> None:
    """The collision engineer's FCL checker agrees: start and goal are valid, with room to spare
    for the planners' default margin, and the shapely clearance matches FCL's."""
    world = nhplan.load_world(path)
    assert world.vehicle is not None and world.start is not None and world.goal is not None
    checker = nhplan.CollisionChecker(world, world.vehicle, margin=0.1)
    ends = pose_states(world.vehicle, np.array([world.start.as_array(), world.goal.as_array()]))
    assert checker.is_valid(ends).all()
    exact = nhplan.CollisionChecker(world, world.vehicle)
    fcl_clear = exact.clearance(ends)
    box = shapely.box(*world.bounds.as_list())
    for pose, clear in zip((world.start, world.goal), fcl_clear, strict=True):
        fp = footprint(world, pose)
        expect = min(fp.distance(world.obstacle_union), fp.distance(box.exterior))
        assert clear == pytest.approx(expect, abs=1e-3)
