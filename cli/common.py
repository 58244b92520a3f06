"""Helpers shared by the subcommands: parsing pose text, vehicles, checking and writing outputs.

Everything here turns bad command-line input into :class:`nhplan.InputError`, which ``main``
prints as one line (exit code 2).  Nothing here plans or draws.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, BinaryIO

from nhplan.errors import InputError
from nhplan.geometry import Pose
from nhplan.render.files import atomic_write
from nhplan.vehicles import Vehicle, load_vehicle

__all__ = [
    "CMDLINE",
    "EXIT_CODES",
    "add_pose_options",
    "apply_poses",
    "check_output",
    "epilog",
    "for_cli",
    "load_problem",
    "parse_pose",
    "parse_problems",
    "positive_float",
    "progress",
    "read_pose",
    "resolve_vehicle",
    "select_problem",
    "split_trailers",
    "stdout_to_stderr",
    "write_bytes_atomic",
    "write_output",
]

#: ``source`` of errors in command-line arguments (rather than in a file).
CMDLINE = "command line"


def positive_float(text: str) -> float:
    """An argparse ``type``: a positive finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (v > 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text!r}")
    return v


def parse_pose(text: str, option: str, *, degrees: bool = False) -> Pose:
    """Parse ``"X,Y,YAW"`` (metres, metres, radians) given to ``option``.

    The yaw is in degrees with ``degrees=True`` (``--degrees``) or when it ends in ``deg``
    (``90deg``); ``rad`` after it forces radians.

    >>> parse_pose("1, 2.5, -0.5", "--start")
    Pose(x=1.0, y=2.5, yaw=-0.5)
    >>> parse_pose("1,2,90deg", "--goal").yaw == math.pi / 2
    True
    """
    return read_pose(text, option, degrees=degrees)[0]


def split_trailers(text: str | None, option: str, *,
                   degrees: bool = False) -> tuple[str | None, tuple[float, ...]]:
    """Split ``"X,Y,YAW,YAW_1,..."`` into the pose's text and the trailers' headings (rad).

    Each heading is read like the pose's yaw (degrees with ``degrees=True`` or a ``deg``
    suffix).

    >>> split_trailers("1,2,0,90deg", "--goal")
    ('1,2,0', (1.5707963267948966,))
    >>> split_trailers("1,2,0", "--goal")
    ('1,2,0', ())
    """
    if text is None:
        return None, ()
    parts = [p.strip() for p in text.replace(" ", ",").split(",") if p.strip()]
    if len(parts) <= 3:
        return text, ()
    heads = []
    for i, part in enumerate(parts[3:], start=1):
        low, unit = part.lower(), "degrees" if degrees else "radians"
        for suffix, name in (("degrees", "degrees"), ("deg", "degrees"), ("°", "degrees"),
                             ("radians", "radians"), ("rad", "radians")):
            if low.endswith(suffix) and low != suffix:
                low, unit = low[: -len(suffix)].strip(), name
                break
        try:
            v = float(low)
        except ValueError:
            raise InputError(f"YAW_{i} is not a number: {part!r} (expected X,Y,YAW,YAW_1,...)",
                             source=CMDLINE, field=option) from None
        if not math.isfinite(v) or abs(v) > 1e6:
            raise InputError(f"YAW_{i} must be finite, got {part!r}", source=CMDLINE,
                             field=option)
        heads.append(math.radians(v) if unit == "degrees" else v)
    return ",".join(parts[:3]), tuple(heads)


def read_pose(text: str, option: str, *, degrees: bool = False) -> tuple[Pose, str]:
    """Parse a pose as :func:`parse_pose` and also say which unit its yaw was read in.

    >>> read_pose("0,0,180", "--start", degrees=True)
    (Pose(x=0.0, y=0.0, yaw=-3.141592653589793), 'degrees')
    >>> read_pose("0,0,1.5", "--start")[1]
    'radians'
    """
    parts = [p.strip() for p in text.replace(" ", ",").split(",") if p.strip()]
    unit = "degrees" if degrees else "radians"
    if len(parts) != 3:
        raise InputError(
            f"expected X,Y,YAW (three numbers: metres, metres, {unit}; or a yaw like 90deg), "
            f"got {text!r}",
            source=CMDLINE,
            field=option,
        )
    yaw_text = parts[2].lower()
    for suffix, name in (("degrees", "degrees"), ("deg", "degrees"), ("°", "degrees"),
                         ("radians", "radians"), ("rad", "radians")):
        if yaw_text.endswith(suffix) and yaw_text != suffix:
            parts[2], unit = yaw_text[: -len(suffix)].strip(), name
            break
    values = []
    for name, part in zip(("X", "Y", "YAW"), parts, strict=True):
        try:
            v = float(part)
        except ValueError:
            raise InputError(
                f"{name} is not a number: {part!r} (expected X,Y,YAW)",
                source=CMDLINE,
                field=option,
            ) from None
        if not math.isfinite(v):
            raise InputError(f"{name} must be finite, got {part!r}", source=CMDLINE, field=option)
        values.append(v)
    if unit == "degrees":
        if abs(values[2]) > 1e6:
            raise InputError(f"YAW must be within ±1e6 degrees, got {parts[2]!r}",
                             source=CMDLINE, field=option)
        values[2] = math.radians(values[2])
    return Pose(*values), unit


#: What every subcommand's help says about exit codes.
EXIT_CODES = """exit status:
  0    success (plan: an exact path that the verifier accepts)
  1    ran but did not succeed: no exact path in time, an exact path that is not drivable
       (the verifier rejects it, e.g. --metric se2), or a start or goal in collision
  2    bad input: one line on stderr naming the file or option, the field and the problem
  3    the planning backend itself failed (e.g. OMPL crashed)
  130  interrupted (Ctrl-C); 141 the output pipe closed early (| head)"""


def presets_text() -> str:
    """One line per vehicle preset, for the help texts.

    >>> presets_text().splitlines()[0].split()[0]
    'car'
    """
    from nhplan.vehicles import PRESETS

    return "\n".join(
        f"  {name:<6} {car.length:g} m x {car.width:g} m, wheelbase {car.wheelbase:g} m, "
        f"min turning radius {car.min_turning_radius:.3g} m"
        for name, car in PRESETS.items()
    )


def epilog(*examples: str, presets: bool = True) -> str:
    """The end of a subcommand's ``--help``: examples, the vehicle presets, the exit codes.

    >>> print(epilog("nhplan show maps/maze.yaml -o maze.png", presets=False).splitlines()[1])
      nhplan show maps/maze.yaml -o maze.png
    """
    text = "examples:\n" + "\n".join(f"  {e}" for e in examples)
    if presets:
        text += "\n\nvehicle presets (--vehicle NAME; or a YAML file of Car fields):\n"
        text += presets_text()
    return text + "\n\n" + EXIT_CODES


VEHICLE_HELP = ("preset name (car, tpcap, robot; listed below) or vehicle YAML file; "
                "default: the map's vehicle")
CELL_SIZE_HELP = ("metres per cell of MovingAI maps (default 1) and of bare PGM/PNG images "
                  "(required for those); metres per unit of Bench-MR SVG worlds (default 1)")


def add_pose_options(p: argparse.ArgumentParser, *, problem_range: bool = False) -> None:
    """``--start``, ``--goal``, ``--degrees`` and ``--problem`` for a subcommand."""
    p.add_argument("--start", metavar="X,Y,YAW",
                   help="start pose (m, m, rad; a yaw like 90deg is in degrees); "
                        "default: the map's")
    p.add_argument("--goal", metavar="X,Y,YAW", help="goal pose, as --start; default: the map's"
                   " (plan: a car with trailers takes X,Y,YAW,YAW_1,... for the trailers' "
                   "headings, in line without them; --start too)")
    p.add_argument("--degrees", action="store_true",
                   help="read the yaw of --start and --goal in degrees (default: radians)")
    if problem_range:
        p.add_argument("--problem", metavar="N|A-B|ID",
                       help="problems of a MovingAI .scen file to check: one (0 = the first) "
                            "or a range A-B (both included); default: the first. For a "
                            "CommonRoad .xml: a planning problem ID (default: every problem)")
    else:
        p.add_argument("--problem", metavar="N|ID",
                       help="which problem of a MovingAI .scen file (0 = the first; "
                            "default: 0), or the planning problem ID of a CommonRoad .xml "
                            "(default: its first)")


def parse_problems(text: str | None, *, allow_range: bool) -> range | None:
    """The problem indices that ``--problem`` names (``None`` when it is not given).

    >>> parse_problems("3", allow_range=False), parse_problems("2-4", allow_range=True)
    (range(3, 4), range(2, 5))
    """
    if text is None:
        return None
    t = text.strip()
    head, sep, tail = t.partition("-") if allow_range else (t, "", "")
    try:
        a = int(head)
        b = int(tail) if sep else a
    except ValueError:
        want = "N or A-B (0 = the first problem)" if allow_range else "N (0 = the first problem)"
        raise InputError(f"expected {want}, got {text!r}", source=CMDLINE,
                         field="--problem") from None
    if a < 0 or b < a:
        raise InputError(f"must be 0 or more (and A <= B), got {text!r}", source=CMDLINE,
                         field="--problem")
    return range(a, b + 1)


def select_problem(path: str, cell_size: float | None, problem: int) -> Any:
    """The world of problem ``problem`` of a scenario file, with its start and goal."""
    from nhplan.world.loader import load_scenarios

    scenarios = load_scenarios(path, cell_size=cell_size)
    if problem >= len(scenarios):
        raise InputError(
            f"the file has {len(scenarios)} problem{'s' if len(scenarios) != 1 else ''} "
            f"(0 to {len(scenarios) - 1}), got {problem}",
            source=CMDLINE,
            field="--problem",
        )
    return scenarios[problem].world


def load_problem(args: argparse.Namespace, path: str) -> tuple[Any, str | None]:
    """The world of ``path`` with the problem the options name (``--problem``, ``--start``,
    ``--goal``, ``--degrees``), and the unit the poses' yaws were read in (``None``: from the
    file)."""
    from nhplan.world.loader import is_commonroad, load_world

    cell = getattr(args, "cell_size", None)
    if is_commonroad(path):  # --problem is a planning problem ID there
        return apply_poses(load_world(path, cell_size=cell, problem=getattr(args, "problem", None)),
                           args)
    chosen = parse_problems(getattr(args, "problem", None), allow_range=False)
    world = load_world(path, cell_size=cell) if chosen is None else select_problem(
        path, cell, chosen.start
    )
    return apply_poses(world, args)


def apply_poses(world: Any, args: argparse.Namespace) -> tuple[Any, str | None]:
    """``world`` with the poses of ``--start``/``--goal`` (checked to lie inside its bounds), and
    the unit their yaws were read in (``None`` when neither is given)."""
    units: list[str] = []
    poses: dict[str, Pose] = {}
    for which in ("start", "goal"):
        text = getattr(args, which, None)
        if text is None:
            continue
        option = f"--{which}"
        pose, unit = read_pose(text, option, degrees=bool(getattr(args, "degrees", False)))
        if not bool(world.bounds.contains([[pose.x, pose.y]])[0]):
            b = world.bounds
            raise InputError(
                f"({pose.x:g}, {pose.y:g}) lies outside the map's bounds "
                f"[{b.xmin:g}, {b.ymin:g}, {b.xmax:g}, {b.ymax:g}]",
                source=CMDLINE,
                field=option,
            )
        poses[which] = pose
        units.append(unit)
    if not poses:
        return world, None
    return world.with_problem(poses.get("start"), poses.get("goal")), "/".join(sorted(set(units)))


#: Library keyword arguments -> the command-line options that set them.
_OPTIONS = {"cell_size": "--cell-size", "problem": "--problem"}


def for_cli(err: InputError) -> InputError:
    """``err`` as the command line should say it: a library argument it names (``cell_size``)
    becomes the option that sets it (``--cell-size``)."""
    option = _OPTIONS.get(err.field or "")
    if option is None:
        return err
    return type(err)(
        err.message.replace(err.field or "", option),
        source=err.source,
        field=option,
        line=err.line,
        referenced=err.referenced,
    )


def resolve_vehicle(spec: str | None) -> Vehicle | None:
    """The vehicle named by ``--vehicle`` (a preset name or a YAML file), or ``None``."""
    if spec is None:
        return None
    try:
        return load_vehicle(spec)
    except InputError as err:
        if err.source is None:
            raise InputError(err.message, source=CMDLINE, field="--vehicle") from None
        raise


def check_output(path: str, option: str, extensions: tuple[str, ...]) -> None:
    """Fail early (before any work) if ``path`` cannot be written or has the wrong extension."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise InputError("is a directory, not a file name", source=path, field=option)
    if p.suffix.lower() not in extensions:
        raise InputError(
            f"unsupported file type '{p.suffix or '(none)'}' (use {' or '.join(extensions)})",
            source=path,
            field=option,
        )
    if not folder.is_dir():
        raise InputError(f"cannot write: folder '{folder}' does not exist", source=path,
                         field=option)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"cannot write: folder '{folder}' is not writable", source=path,
                         field=option)


def write_output(path: str, option: str, write: Callable[[str], object]) -> None:
    """Run ``write(path)`` (an atomic writer) and report an :class:`OSError` as bad input."""
    try:
        write(path)
    except OSError as err:
        reason = err.strerror or str(err)
        raise InputError(f"cannot write: {reason}", source=path, field=option) from None


def write_bytes_atomic(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""

    def put(fh: BinaryIO) -> None:
        fh.write(data)

    atomic_write(path, put)


@contextlib.contextmanager
def stdout_to_stderr(enabled: bool) -> Iterator[None]:
    """While active (and ``enabled``), file descriptor 1 points at stderr, also for child
    processes and C++ code, so that progress logs never mix with the results on stdout."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def progress(enabled: bool) -> Callable[[str], None]:
    """A function that prints a progress line on stderr when ``enabled`` (``-v``)."""

    def say(message: str) -> None:
        if enabled:
            print(f"nhplan: {message}", file=sys.stderr, flush=True)

    return say
