"""``nhplan animate PATH.json|TRACK.json -o OUT.gif|mp4``: the vehicle moving along a path."""

from __future__ import annotations

import argparse
import sys

from nhplan_cli.common import check_output, write_output

from nhplan.errors import InputError

__all__ = ["add_parser", "run_animate"]

DESCRIPTION = """\
Animate the vehicle (every body) along a planned path (PATH.json from `nhplan plan --out`,
timed by the default speed profile) or a simulated drive (TRACK.json from `nhplan track
--out`). GIF is written with Pillow; MP4 needs ffmpeg. A progress bar runs on stderr."""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("animate", help="animate a path or a drive as GIF or MP4",
                       description=DESCRIPTION)
    p.add_argument("path", metavar="PATH.json|TRACK.json")
    p.add_argument("-o", "--output", required=True, metavar="OUT.gif|mp4")
    p.add_argument("--map", metavar="MAP", help="map to draw (default: the JSON's)")
    p.add_argument("--fps", type=int, default=10, help="frames per second (10)")
    p.add_argument("--max-frames", type=int, default=150, help="at most this many frames (150)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run_animate)


def _bar(enabled: bool) -> object:
    def show(i: int, n: int) -> None:
        if not enabled:
            return
        width = 30
        done = int(width * i / max(n, 1))
        sys.stderr.write(f"\rrendering [{'#' * done}{'.' * (width - done)}] {i}/{n}")
        if i >= n:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def run_animate(args: argparse.Namespace) -> int:
    import shutil

    from nhplan.tracking import load_track_input, speed_profile

    check_output(args.output, "-o", (".gif", ".mp4"))
    if args.output.lower().endswith(".mp4") and shutil.which("ffmpeg") is None:
        raise InputError("mp4 needs ffmpeg, which is not installed (write a .gif instead)",
                         source=args.output, field="-o")
    if not 1 <= args.fps <= 60:
        raise InputError(f"must be in 1..60, got {args.fps}", source="command line",
                         field="--fps")
    if not 2 <= args.max_frames <= 5000:
        raise InputError(f"must be in 2..5000, got {args.max_frames}", source="command line",
                         field="--max-frames")
    given = load_track_input(args.path)
    world = None
    map_path = args.map if args.map is not None else given.map
    if map_path is not None:
        from nhplan.world.loader import load_world

        try:
            world = load_world(map_path)
        except InputError:
            if args.map is not None:
                raise
            world = None  # the path's map moved: animate without it
    ref = given.path
    if given.driven is not None:
        states, times = given.driven
    else:
        profile = speed_profile(ref)
        states, times = profile.trajectory.states, profile.times
    from nhplan.render import animate_drive

    title = f"{given.vehicle.name} ({given.kind})"
    show = _bar(not args.quiet)
    write_output(args.output, "-o", lambda path: animate_drive(
        ref.states, ref.directions, given.vehicle, states, times, path, world=world,
        fps=args.fps, max_frames=args.max_frames, progress=show, title=title))  # type: ignore[arg-type]
    print(f"wrote {args.output}")
    return 0
