"""``nhplan validate MAP...``: read each map and say what is in it, one line per file."""

from __future__ import annotations

import argparse
import sys

import numpy as np
from nhplan_cli.common import for_cli, positive_float, resolve_vehicle

from nhplan.errors import InputError, NhplanError
from nhplan.vehicles import Car
from nhplan.world import World

__all__ = ["add_parser", "run", "summary"]

HELP = "read map files and print one summary line per file"
DESCRIPTION = """\
Read each map file and print one line: its format, bounds, obstacle count, and whether the
start and goal poses are free or in collision for the vehicle (--vehicle, else the file's).
Exit status: 0 all files valid, 1 all files read but some start or goal is in collision,
2 some file could not be read (one error line per bad file on stderr; the others are still
reported)."""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("validate", help=HELP, description=DESCRIPTION)
    p.add_argument("maps", nargs="+", metavar="MAP", help="map files (any supported format)")
    p.add_argument("--vehicle", metavar="NAME|FILE", help="preset name or vehicle YAML file")
    p.add_argument(
        "--cell-size",
        type=positive_float,
        metavar="M",
        help="metres per cell for MovingAI maps and bare images (default: the reader's)",
    )
    p.set_defaults(run=run)


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def summary(world: World, vehicle: Car | None) -> tuple[str, bool]:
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
        free = np.asarray(checker.is_valid(np.array([p.as_array() for _, p in poses])))
        for (name, pose), is_free in zip(poses, free, strict=True):
            state = f"({_fmt(pose.x)}, {_fmt(pose.y)}, {pose.yaw:.3f})"
            parts.append(f"{name} {state} {'free' if is_free else 'in collision'}")
            ok = ok and bool(is_free)
    else:
        for name, pose in poses:
            parts.append(f"{name} ({_fmt(pose.x)}, {_fmt(pose.y)}, {pose.yaw:.3f}) not checked")
    missing = [n for n, p in (("start", world.start), ("goal", world.goal)) if p is None]
    if missing:
        parts.append(f"no {' or '.join(missing)}")
    return ", ".join(parts), ok


def run(args: argparse.Namespace) -> int:
    from nhplan.world.loader import load_world

    override = resolve_vehicle(args.vehicle)
    bad = in_collision = False
    for path in args.maps:
        try:
            world = load_world(path, cell_size=args.cell_size)
            line, free = summary(world, override if override is not None else world.vehicle)
        except NhplanError as err:
            print(str(for_cli(err) if isinstance(err, InputError) else err), file=sys.stderr,
                  flush=True)
            bad = True
            continue
        print(f"{path}: {line}", flush=True)
        in_collision = in_collision or not free
    return 2 if bad else (1 if in_collision else 0)
