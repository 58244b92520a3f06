"""``nhplan validate MAP...``: read each map and say what is in it, one line per file."""

from __future__ import annotations

import argparse
import sys

import numpy as np
from nhplan_cli.common import (
    CELL_SIZE_HELP,
    VEHICLE_HELP,
    add_pose_options,
    apply_poses,
    epilog,
    for_cli,
    parse_problems,
    positive_float,
    resolve_vehicle,
)

from nhplan.errors import InputError, NhplanError
from nhplan.vehicles import Vehicle
from nhplan.world import World

__all__ = ["add_parser", "run", "summary"]

HELP = "read map files and print one summary line per file"
DESCRIPTION = """\
Read each map file and print one line: its format, bounds, obstacle count, and whether the
start and goal poses are free or in collision for the vehicle (--vehicle, else the file's), and
if not, what they collide with. Exit status: 0 all files valid, 1 all files read but some
start or goal is in collision, 2 some file could not be read (one error line per bad file on
stderr; the others are still reported)."""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "validate", help=HELP, description=DESCRIPTION,
        epilog=epilog(
            "nhplan validate maps/*.yaml",
            "nhplan validate data/maps/ros/turtlebot3/map.yaml --vehicle robot \\\n"
            "      --start -1.5,-0.5,0 --goal 1.5,0.5,90deg",
            "nhplan validate bench.scen --problem 0-9 --cell-size 0.5 --vehicle robot",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("maps", nargs="+", metavar="MAP", help="map files (any supported format)")
    add_pose_options(p, problem_range=True)
    p.add_argument("--vehicle", metavar="NAME|FILE", help=VEHICLE_HELP)
    p.add_argument("--cell-size", type=positive_float, metavar="M", help=CELL_SIZE_HELP)
    p.set_defaults(run=run)


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def summary(world: World, vehicle: Vehicle | None) -> tuple[str, bool]:
    """One summary line for ``world`` and whether its start and goal (if any) are free."""
    b = world.bounds
    parts = [
        world.format,
        f"bounds [{', '.join(_fmt(v) for v in b.as_list())}] m",
        f"{len(world.obstacles)} obstacle{'s' if len(world.obstacles) != 1 else ''}",
    ]
    if world.grid is not None:
        rows, cols = world.grid.shape
        parts.append(f"grid {cols}x{rows} cells of {_fmt(world.grid.resolution)} m")
    poses = [(n, p) for n, p in (("start", world.start), ("goal", world.goal)) if p is not None]
    ok = True
    if vehicle is None:
        parts.append("no vehicle")
    else:
        parts.append(f"vehicle {vehicle.name}")
    if poses and vehicle is not None:
        from nhplan.collision import CollisionChecker

        checker = CollisionChecker(world, vehicle)
        from nhplan.vehicles.car import pose_states

        states = pose_states(vehicle, np.array([p.as_array() for _, p in poses]))
        free = np.asarray(checker.is_valid(states))
        for (name, pose), is_free in zip(poses, free, strict=True):
            state = f"({_fmt(pose.x)}, {_fmt(pose.y)}, {pose.yaw:.3f})"
            if is_free:
                parts.append(f"{name} {state} free")
            else:
                from nhplan.world.clearance import describe_conflicts, footprint_conflicts

                why = describe_conflicts(footprint_conflicts(world, vehicle, pose))
                parts.append(f"{name} {state} in collision: {why}")
            ok = ok and bool(is_free)
    else:
        for name, pose in poses:
            parts.append(f"{name} ({_fmt(pose.x)}, {_fmt(pose.y)}, {pose.yaw:.3f}) not checked")
    missing = [n for n, p in (("start", world.start), ("goal", world.goal)) if p is None]
    if missing:
        parts.append(f"no {' or '.join(missing)}")
    return ", ".join(parts), ok


def run(args: argparse.Namespace) -> int:
    from nhplan.world.loader import load_scenarios, load_world

    override = resolve_vehicle(args.vehicle)
    problems = parse_problems(args.problem, allow_range=True)
    bad = in_collision = False
    for path in args.maps:
        try:
            if problems is None:
                worlds = [(path, load_world(path, cell_size=args.cell_size))]
            else:
                scen = load_scenarios(path, cell_size=args.cell_size)
                if problems.stop > len(scen):
                    raise InputError(
                        f"{path} has {len(scen)} problem{'s' if len(scen) != 1 else ''} "
                        f"(0 to {len(scen) - 1}), got {args.problem}",
                        source="command line", field="--problem",
                    )
                worlds = [(f"{path} problem {i}", scen[i].world) for i in problems]
            lines = []
            for label, world in worlds:
                world, unit = apply_poses(world, args)
                line, free = summary(world, override if override is not None else world.vehicle)
                if unit:
                    line += f", headings read in {unit}"
                lines.append((label, line, free))
        except NhplanError as err:
            print(str(for_cli(err) if isinstance(err, InputError) else err), file=sys.stderr,
                  flush=True)
            bad = True
            continue
        for label, line, free in lines:
            print(f"{label}: {line}", flush=True)
            in_collision = in_collision or not free
    return 2 if bad else (1 if in_collision else 0)
