"""``nhplan show MAP -o OUT.png|svg``: draw a world with its start and goal."""

from __future__ import annotations

import argparse

from nhplan_cli.common import (
    check_output,
    positive_float,
    progress,
    resolve_vehicle,
    write_output,
)

__all__ = ["add_parser", "run"]

HELP = "draw a map with its start and goal footprints to a PNG or SVG"


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "show",
        help=HELP,
        description="Draw the world (obstacles, bounds), the start and goal footprints of the "
        "vehicle with heading arrows, and a scale bar in metres.",
    )
    p.add_argument("map", metavar="MAP", help="map file (any supported format)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png|svg", help="picture to write")
    p.add_argument("--vehicle", metavar="NAME|FILE", help="preset name or vehicle YAML file")
    p.add_argument("--cell-size", type=positive_float, metavar="M", help="metres per cell")
    p.add_argument("-v", "--verbose", action="store_true", help="print progress on stderr")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from nhplan.world.loader import load_world

    say = progress(args.verbose)
    check_output(args.output, "--output", (".png", ".svg"))
    veh = resolve_vehicle(args.vehicle)
    world = load_world(args.map, cell_size=args.cell_size)
    say(f"read {args.map} ({world.format}, {len(world.obstacles)} obstacles)")

    from nhplan.render import draw_world, save_figure

    ax = draw_world(world, veh)
    write_output(args.output, "--output", lambda path: save_figure(ax, path))
    print(f"wrote {args.output}")
    return 0
