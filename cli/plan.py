"""``nhplan plan MAP ...`` and ``nhplan planners``: plan a path, write its JSON and picture."""

from __future__ import annotations

import argparse
import json
import time

from nhplan_cli.common import (
    CMDLINE,
    check_output,
    parse_pose,
    positive_float,
    progress,
    resolve_vehicle,
    stdout_to_stderr,
    write_bytes_atomic,
    write_output,
)

from nhplan.errors import InputError
from nhplan.geometry import Pose
from nhplan.world import World

__all__ = ["add_parsers", "run_plan", "run_planners"]

PLAN_DESCRIPTION = """\
Plan a path for the vehicle from start to goal over the map and print a one-line summary.
--out writes the path as JSON, --image draws it. Exit status: 0 an exact solution was found,
1 none was found in time (the JSON is still written, with its status), 2 bad input."""


def _seed(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {v}")
    return v


def add_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("plan", help="plan a path over a map", description=PLAN_DESCRIPTION)
    p.add_argument("map", metavar="MAP", help="map file (any supported format)")
    p.add_argument("--start", metavar="X,Y,YAW", help="start pose (m, m, rad); default: the map's")
    p.add_argument("--goal", metavar="X,Y,YAW", help="goal pose (m, m, rad); default: the map's")
    p.add_argument("--vehicle", metavar="NAME|FILE", help="preset name or vehicle YAML file")
    p.add_argument("--planner", default=None, metavar="NAME", help="see `nhplan planners`")
    p.add_argument("--metric", default=None, metavar="NAME", help="dubins, reeds_shepp or se2")
    p.add_argument(
        "--time", type=positive_float, default=2.0, metavar="SECONDS", help="time limit (2 s)"
    )
    p.add_argument("--seed", type=_seed, default=None, metavar="N", help="random seed")
    p.add_argument("--cell-size", type=positive_float, metavar="M", help="metres per cell")
    p.add_argument("--out", metavar="PATH.json", help="write the result as JSON")
    p.add_argument("--image", metavar="PATH.png|svg", help="draw the result")
    p.add_argument("--tree", action="store_true", help="also draw the search tree or roadmap")
    p.add_argument(
        "--no-simplify", action="store_true", help="keep the raw planner path (no shortcutting)"
    )
    p.add_argument("-v", "--verbose", action="store_true", help="print progress on stderr")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="planners auto runs at once, one process each (default: cores, <= 4)")
    p.set_defaults(run=run_plan)

    q = sub.add_parser("planners", help="list the planners and metrics, one line each")
    q.set_defaults(run=run_planners)


def run_planners(args: argparse.Namespace) -> int:
    from nhplan.planning.registry import (
        AUTO_PLANNERS,
        DEFAULT_METRIC,
        DEFAULT_PLANNER,
        METRICS,
        PLANNERS,
        SPECS,
    )

    width = max(len(n) for n in (*PLANNERS, *METRICS))
    print("planners (--planner):")
    for name, text in PLANNERS.items():
        mark = " (default)" if name == DEFAULT_PLANNER else ""
        print(f"  {name:<{width}}  {text}{mark}")
        if name in SPECS:
            print(f"  {'':<{width}}    {SPECS[name].capabilities()}")
    picks = ", ".join(f"{metric} -> {planner}" for metric, planner in AUTO_PLANNERS.items())
    print(f"what auto picks, per metric: {picks}")
    print("metrics (--metric):")
    for name, text in METRICS.items():
        mark = " (default)" if name == DEFAULT_METRIC else ""
        print(f"  {name:<{width}}  {text}{mark}")
    return 0


#: Library setting -> the command-line option that sets it.
_OPTIONS = {
    "planner": "--planner",
    "metric": "--metric",
    "time_limit": "--time",
    "seed": "--seed",
    "simplify": "--no-simplify",
    "record_tree": "--tree",
    "workers": "--workers",
}


def _as_option(err: InputError) -> InputError:
    """A library error about a setting, re-worded to name the command-line option."""
    option = _OPTIONS.get(err.field or "")
    if option is None or err.source is not None:
        return err
    return InputError(err.message, source=CMDLINE, field=option)


def _pose(text: str | None, world: World, which: str, map_path: str) -> Pose:
    option = f"--{which}"
    if text is None:
        pose = world.start if which == "start" else world.goal
        if pose is None:
            raise InputError(
                f"the map gives no {which}; pass {option} X,Y,YAW", source=map_path, field=which
            )
        return pose
    pose = parse_pose(text, option)
    if not bool(world.bounds.contains([[pose.x, pose.y]])[0]):
        b = world.bounds
        raise InputError(
            f"({pose.x:g}, {pose.y:g}) lies outside the map's bounds "
            f"[{b.xmin:g}, {b.ymin:g}, {b.xmax:g}, {b.ymax:g}]",
            source=CMDLINE,
            field=option,
        )
    return pose


def run_plan(args: argparse.Namespace) -> int:
    from nhplan.planning.planner import Planner
    from nhplan.planning.problem import PlannerConfig

    say = progress(args.verbose)
    try:
        config = PlannerConfig(
            planner=args.planner or "auto",
            metric=args.metric,
            time_limit=args.time,
            seed=args.seed,
            simplify=False if args.no_simplify else None,
            record_tree=args.tree,
            verbose=args.verbose,
            workers=args.workers,
        )
    except InputError as err:
        raise _as_option(err) from None
    if args.out is not None:
        check_output(args.out, "--out", (".json",))
    if args.image is not None:
        check_output(args.image, "--image", (".png", ".svg"))
    vehicle = resolve_vehicle(args.vehicle)

    from nhplan.world.loader import load_world

    t0 = time.perf_counter()
    world = load_world(args.map, cell_size=args.cell_size)
    say(f"read {args.map} ({world.format}, {len(world.obstacles)} obstacles) "
        f"in {time.perf_counter() - t0:.2f} s")
    start = _pose(args.start, world, "start", args.map)
    goal = _pose(args.goal, world, "goal", args.map)
    vehicle = vehicle if vehicle is not None else world.vehicle
    if vehicle is None:
        raise InputError(
            "the map names no vehicle; pass --vehicle NAME|FILE", source=args.map, field="vehicle"
        )

    try:
        planner = Planner(world, vehicle, config)
        spec, resolved = planner.resolved()
    except InputError as err:
        raise _as_option(err) from None
    say(f"planning with {spec.name} over {resolved.metric} for up to {args.time:g} s "
        f"(seed {args.seed}, vehicle {vehicle.name}, r_min {vehicle.min_turning_radius:.3g} m)")
    with stdout_to_stderr(args.verbose):  # OMPL's progress log goes to stdout otherwise
        result = planner.plan(start, goal)
    if args.verbose:
        stats = ", ".join(
            f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in result.stats.items()
        )
        say(f"stats: {stats}")

    feasible = "feasible" if result.feasible else "NOT feasible"
    if len(result.states):
        viol = ", ".join(f"{k} {v}" for k, v in result.violations.items() if v)
        print(
            f"{result.status.value}: length {result.length:.2f} m, "
            f"{result.cusps} cusp{'' if result.cusps == 1 else 's'}, "
            f"{len(result.states)} states, {result.planning_time:.2f} s, {feasible}"
            + (f" ({viol})" if viol else "")
            + f" [{result.planner}, {result.metric}]"
        )
    else:
        print(
            f"{result.status.value}: no path ({result.planning_time:.2f} s) "
            f"[{result.planner}, {result.metric}]"
        )

    if args.out is not None:
        data = json.dumps(result.to_dict(args.map), allow_nan=False).encode("utf-8") + b"\n"
        write_output(args.out, "--out", lambda path: write_bytes_atomic(path, data))
        print(f"wrote {args.out}")
    if args.image is not None:
        from nhplan.render import draw_result, save_figure

        ax = draw_result(result, tree=args.tree)
        write_output(args.image, "--image", lambda path: save_figure(ax, path))
        print(f"wrote {args.image}")

    return 0 if result.solved else 1
