"""``load_world`` and ``load_scenarios``: pick the reader for a map file and run it.

Detection, in order: ``.xml`` is a CommonRoad scenario, ``.svg`` a Bench-MR polygon world;
``.yaml``/``.yml`` files are parsed and sniffed (a ROS map_server YAML has
``image:``, an nhplan world has ``bounds:``); ``.map`` is a MovingAI grid, ``.scen`` a MovingAI
problem list, ``.csv`` a TPCAP case; ``.pgm``/``.png`` images load as occupancy images when a
``cell_size`` (metres per pixel) is given.  Any other name is sniffed from its first line.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from nhplan.errors import InputError, MapFormatError
from nhplan.limits import Limits, resolve
from nhplan.world.io._common import check_number, read_bytes, read_text, read_yaml
from nhplan.world.io.commonroad import read_commonroad, read_commonroad_problems
from nhplan.world.io.movingai import read_movingai_map, read_movingai_scen
from nhplan.world.io.nhplan_yaml import read_nhplan_yaml
from nhplan.world.io.ros_map import load_ros_image, read_ros_map
from nhplan.world.io.scenario import Scenario
from nhplan.world.io.svg import read_bench_mr_svg
from nhplan.world.io.tpcap import read_tpcap
from nhplan.world.model import World

__all__ = ["FORMATS", "detect_format", "is_commonroad", "load_scenarios", "load_world"]

#: Format names -> what they are.
FORMATS: dict[str, str] = {
    "nhplan-yaml": "nhplan YAML world (bounds, obstacles, start, goal, vehicle)",
    "ros": "ROS map_server YAML + PGM/PNG occupancy image",
    "ros-image": "a bare occupancy image (PGM/PNG) at a given cell size",
    "movingai": "MovingAI .map grid",
    "movingai-scen": "MovingAI .scen problem list (with its .map)",
    "tpcap": "TPCAP parking case (Case*.csv)",
    "commonroad": "CommonRoad scenario XML (static obstacles and planning problems)",
    "bench-mr-svg": "Bench-MR polygon world (SVG paths, as its SvgPolygonLoader reads them)",
}

_IMAGE_EXT = (".pgm", ".png")
_ROS_KEYS = {"resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"}
_NHPLAN_KEYS = {"obstacles", "start", "goal", "vehicle", "name", "description"}


def detect_format(path: str | Path, *, limits: Limits | None = None) -> str:
    """The format name (a key of :data:`FORMATS`) of a map file, from its name and content.

    Raises
    ------
    MapFormatError
        Missing, empty, or of no known format.

    Examples
    --------
    >>> detect_format("maps/maze.yaml"), detect_format("data/maps/ros/nav2/TenByTen.yaml")
    ('nhplan-yaml', 'ros')
    >>> detect_format("data/maps/movingai/Kei18-pypibt/random-32-32-10.map")
    'movingai'
    >>> detect_format("data/scenarios/tpcap/Case1.csv")
    'tpcap'
    >>> detect_format("data/maps/ros/nav2/TenByTen.pgm")
    'ros-image'

    Another name is sniffed from its content:

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp, "grid.txt")
    ...     _ = path.write_text("type octile\\nheight 1\\nwidth 2\\nmap\\n.@\\n")
    ...     detect_format(path)
    'movingai'
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp, "notes.txt")
    ...     _ = path.write_text("just some notes\\n")
    ...     detect_format(path)
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: .../notes.txt: unknown map format (extension .txt; known:
    .yaml/.yml, .map, .scen, .csv, .pgm/.png, .xml, .svg)
    """
    p = Path(path)
    return _detect(p, resolve(limits))[0]


def is_commonroad(path: str | Path) -> bool:
    """Whether ``path`` is read as a CommonRoad scenario (its name ends in ``.xml``), whose
    problems are chosen by planning problem ID rather than by position.

    Examples
    --------
    >>> is_commonroad("data/scenarios/commonroad/ZAM_Tutorial-1_2_T-1.xml"), is_commonroad("a.scen")
    (True, False)
    """
    return Path(path).suffix.lower() == ".xml"


def _detect(p: Path, limits: Limits) -> tuple[str, object]:
    src = str(p)
    ext = p.suffix.lower()
    if is_commonroad(p):  # the readers check size and content on a safe XML parse
        return "commonroad", None
    if ext == ".svg":
        return "bench-mr-svg", None
    if ext in _IMAGE_EXT:
        read_bytes(p, limits)
        return "ros-image", None
    text = read_text(p, limits)
    first = text.lstrip().split("\n", 1)[0].strip().lower()
    if ext == ".map" or (ext not in (".yaml", ".yml", ".csv") and first.startswith("type ")):
        return "movingai", None
    if ext == ".scen" or (ext not in (".yaml", ".yml", ".csv") and first.startswith("version")):
        return "movingai-scen", None
    if ext == ".csv":
        return "tpcap", None
    doc = read_yaml(p, text, limits)
    if isinstance(doc.data, Mapping):
        if "image" in doc.data:
            return "ros", doc
        if "bounds" in doc.data:
            return "nhplan-yaml", doc
        # no defining key: go by the other keys, so the reader names the missing one
        keys = {str(k) for k in doc.data}
        if keys & _ROS_KEYS:
            return "ros", doc
        if keys & _NHPLAN_KEYS:
            return "nhplan-yaml", doc
    if ext in (".yaml", ".yml"):
        raise MapFormatError(
            "neither an nhplan world (no 'bounds:') nor a ROS map YAML (no 'image:')",
            source=src,
        )
    raise MapFormatError(
        f"unknown map format (extension {ext or 'none'}; known: .yaml/.yml, .map, .scen, "
        ".csv, .pgm/.png, .xml, .svg)",
        source=src,
    )


def _cell_size(cell_size: float | None, fmt: str, src: str) -> float | None:
    if cell_size is None:
        return None
    value = check_number(cell_size, lambda m: _raise(m, src))
    if value <= 0:
        _raise(f"must be > 0, got {value:g}", src)
    if fmt not in ("movingai", "movingai-scen", "ros-image", "bench-mr-svg"):
        _raise(
            "applies only to MovingAI .map/.scen files, bare images and Bench-MR SVG worlds, "
            f"not to {FORMATS[fmt]}",
            src,
        )
    return value


def _raise(message: str, src: str) -> None:
    raise InputError(message, source=src, field="cell_size")


def load_world(
    path: str | Path,
    *,
    cell_size: float | None = None,
    limits: Limits | None = None,
    problem: int | str | None = None,
) -> World:
    """Read a world from a map file, choosing the reader from the file.

    Parameters
    ----------
    path
        An nhplan YAML world, a ROS map_server YAML, a MovingAI ``.map`` or ``.scen`` (the map
        with the first problem's start and goal), a TPCAP ``Case*.csv``, a CommonRoad
        scenario ``.xml`` (:mod:`nhplan.world.io.commonroad`), a Bench-MR polygon world
        ``.svg`` (:mod:`nhplan.world.io.svg`), or a bare PGM/PNG occupancy image (then
        ``cell_size`` is required).
    cell_size
        Metres per cell for MovingAI grids (default 1 m) and bare images; metres per SVG unit
        for Bench-MR worlds (its ``env.polygon.scaling``, default 1).
    limits
        The largest input accepted (:class:`~nhplan.limits.Limits`); default: its defaults,
        overridden by the ``NHPLAN_MAX_*`` environment variables.
    problem
        CommonRoad only: the ID of the planning problem (default: the first in the file).

    Returns
    -------
    World
        With ``start``, ``goal`` and ``vehicle`` set where the file gives them (else ``None``).

    Raises
    ------
    MapFormatError
        The file is missing, unreadable or invalid; the message names file, field and line.
    InputError
        ``cell_size`` is invalid or does not apply to the format, or ``limits`` is invalid.

    Examples
    --------
    >>> world = load_world("maps/maze.yaml")
    >>> world.format, world.name, world.vehicle.name, world.start
    ('nhplan-yaml', 'maze', 'car', Pose(x=2.6, y=4.0, yaw=0.0))
    >>> world = load_world("data/maps/ros/nav2/TenByTen.yaml")
    >>> world.format, world.bounds, world.start
    ('ros', Bounds(xmin=0.0, ymin=0.0, xmax=10.0, ymax=10.0), None)
    >>> load_world("data/maps/movingai/Kei18-pypibt/random-32-32-10.map", cell_size=0.25).bounds
    Bounds(xmin=0.0, ymin=0.0, xmax=8.0, ymax=8.0)
    >>> load_world("data/maps/ros/nav2/TenByTen.pgm", cell_size=0.05).bounds
    Bounds(xmin=0.0, ymin=0.0, xmax=0.5, ymax=0.5)

    A bare image needs ``cell_size``, and only grids take one:

    >>> load_world("data/maps/ros/nav2/TenByTen.pgm")
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: data/maps/ros/nav2/TenByTen.pgm: field 'cell_size': a bare
    image has no resolution: load its ROS map YAML, or give cell_size (metres per pixel)
    >>> load_world("maps/maze.yaml", cell_size=0.5)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: maps/maze.yaml: field 'cell_size': applies only to MovingAI
    .map/.scen files, bare images and Bench-MR SVG worlds, not to nhplan YAML world (bounds,
    obstacles, start, goal, vehicle)

    A CommonRoad file has planning problems, chosen by ID:

    >>> world = load_world("data/scenarios/commonroad/ZAM_Tutorial-1_2_T-1.xml", problem=100)
    >>> world.format, world.start, world.metadata["goal_region"]["heading_interval"]
    ('commonroad', Pose(x=15.0, y=0.0, yaw=0.0), (-1.0491, 0.95091))
    """
    lim = resolve(limits)
    p = Path(path)
    fmt, doc = _detect(p, lim)
    cell = _cell_size(cell_size, fmt, str(p))
    if problem is not None and fmt != "commonroad":
        raise InputError(
            f"applies only to CommonRoad scenarios (planning problem IDs), not to {FORMATS[fmt]}",
            source=str(p),
            field="problem",
        )
    if fmt == "commonroad":
        return read_commonroad(p, problem=problem, limits=lim)
    if fmt == "bench-mr-svg":
        return read_bench_mr_svg(p, scaling=cell or 1.0, limits=lim)
    if fmt == "nhplan-yaml":
        return read_nhplan_yaml(p, doc, limits=lim)  # type: ignore[arg-type]
    if fmt == "ros":
        return read_ros_map(p, doc, limits=lim)  # type: ignore[arg-type]
    if fmt == "movingai":
        return read_movingai_map(p, cell_size=cell or 1.0, limits=lim)
    if fmt == "movingai-scen":
        return read_movingai_scen(p, cell_size=cell or 1.0, limits=lim)[0].world
    if fmt == "tpcap":
        return read_tpcap(p, limits=lim)
    if cell is None:
        raise MapFormatError(
            "a bare image has no resolution: load its ROS map YAML, or give cell_size "
            "(metres per pixel)",
            source=str(p),
            field="cell_size",
        )
    return load_ros_image(p, cell, limits=lim)


def load_scenarios(
    path: str | Path, *, cell_size: float | None = None, limits: Limits | None = None
) -> list[Scenario]:
    """Read the planning problems of a file.

    A MovingAI ``.scen`` gives one :class:`Scenario` per line, a CommonRoad scenario one per
    planning problem (its ID in ``world.metadata["planning_problem_id"]``).  Any other map file
    that has a start and a goal (nhplan YAML, TPCAP) gives a single scenario; one without them
    is an error.

    Parameters
    ----------
    path
        The scenario or map file.
    cell_size
        Metres per cell for MovingAI files (default 1 m); it also scales ``optimal_length``.
    limits
        As for :func:`load_world`.

    Raises
    ------
    MapFormatError
        As :func:`load_world`, or the file holds no start and goal.

    Examples
    --------
    >>> problems = load_scenarios("data/maps/movingai/Kei18-pypibt/random-32-32-10-random-1.scen")
    >>> len(problems), problems[0].world.start
    (461, Pose(x=11.5, y=25.5, yaw=-1.892546881191539))
    >>> [(p.index, p.world.name, p.optimal_length) for p in load_scenarios("maps/maze.yaml")]
    [(0, 'maze', None)]
    >>> load_scenarios("data/maps/ros/nav2/TenByTen.yaml")
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: data/maps/ros/nav2/TenByTen.yaml: field 'start': has no start
    and goal, so no planning problem (give them in the file)
    """
    lim = resolve(limits)
    p = Path(path)
    fmt, _ = _detect(p, lim)
    cell = _cell_size(cell_size, fmt, str(p))
    if fmt == "movingai-scen":
        return read_movingai_scen(p, cell_size=cell or 1.0, limits=lim)
    if fmt == "commonroad":
        return [
            Scenario(world=w, index=i, source=str(p))
            for i, w in enumerate(read_commonroad_problems(p, limits=lim))
        ]
    world = load_world(p, cell_size=cell_size, limits=lim)
    if world.start is None or world.goal is None:
        raise MapFormatError(
            "has no start and goal, so no planning problem (give them in the file)",
            source=str(p),
            field="start" if world.start is None else "goal",
        )
    return [Scenario(world=world, index=0, bucket=0, optimal_length=None, source=str(p))]
