"""``nhplan show MAP -o OUT.png|svg``: draw a world with its start and goal."""

from __future__ import annotations

import argparse

from nhplan_cli.common import (
    CELL_SIZE_HELP,
    VEHICLE_HELP,
    add_pose_options,
    check_output,
    epilog,
    load_problem,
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
        description="Draw the world (obstacles, unknown cells, bounds), the start and goal "
        "footprints of the vehicle with heading arrows, and a scale bar in metres. Exit status 0 "
        "when the picture is written.",
        epilog=epilog(
            "nhplan show maps/maze.yaml -o maze.png",
            "nhplan show data/maps/ros/turtlebot3/map.yaml --vehicle robot \\\n"
            "      --start -1.5,-0.5,0 --goal 1.5,0.5,90deg -o tb3.svg",
            "nhplan show bench.scen --problem 2 --cell-size 0.5 --vehicle robot -o p2.png",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("map", metavar="MAP", help="map file (any supported format)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png|svg", help="picture to write")
    add_pose_options(p)
    p.add_argument("--vehicle", metavar="NAME|FILE", help=VEHICLE_HELP)
    p.add_argument("--cell-size", type=positive_float, metavar="M", help=CELL_SIZE_HELP)
    p.add_argument("-v", "--verbose", action="store_true", help="print progress on stderr")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    say = progress(args.verbose)
    check_output(args.output, "--output", (".png", ".svg"))
    veh = resolve_vehicle(args.vehicle)
    world, unit = load_problem(args, args.map)
    say(f"read {args.map} ({world.format}, {len(world.obstacles)} obstacles)"
        + (f"; headings read in {unit}" if unit else ""))

    from nhplan.render import draw_world, save_figure

    ax = draw_world(world, veh)
    write_output(args.output, "--output", lambda path: save_figure(ax, path))
    print(f"wrote {args.output}")
    return 0
