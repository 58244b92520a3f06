"""``load_world`` and ``load_scenarios``: pick the reader for a map file and run it.

Detection, in order: ``.yaml``/``.yml`` files are parsed and sniffed (a ROS map_server YAML has
``image:``, an nhplan world has ``bounds:``); ``.map`` is a MovingAI grid, ``.scen`` a MovingAI
problem list, ``.csv`` a TPCAP case; ``.pgm``/``.png`` images load as occupancy images when a
``cell_size`` (metres per pixel) is given.  Any other name is sniffed from its first line.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from nhplan.errors import InputError, MapFormatError
from nhplan.world.io._common import check_number, read_bytes, read_text, read_yaml
from nhplan.world.io.movingai import read_movingai_map, read_movingai_scen
from nhplan.world.io.nhplan_yaml import read_nhplan_yaml
from nhplan.world.io.ros_map import load_ros_image, read_ros_map
from nhplan.world.io.scenario import Scenario
from nhplan.world.io.tpcap import read_tpcap
from nhplan.world.model import World

__all__ = ["FORMATS", "detect_format", "load_scenarios", "load_world"]

#: Format names -> what they are.
FORMATS: dict[str, str] = {
    "nhplan-yaml": "nhplan YAML world (bounds, obstacles, start, goal, vehicle)",
    "ros": "ROS map_server YAML + PGM/PNG occupancy image",
    "ros-image": "a bare occupancy image (PGM/PNG) at a given cell size",
    "movingai": "MovingAI .map grid",
    "movingai-scen": "MovingAI .scen problem list (with its .map)",
    "tpcap": "TPCAP parking case (Case*.csv)",
}

_IMAGE_EXT = (".pgm", ".png")
_ROS_KEYS = {"resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"}
_NHPLAN_KEYS = {"obstacles", "start", "goal", "vehicle", "name", "description"}


def detect_format(path: str | Path) -> str:
    """The format name (a key of :data:`FORMATS`) of a map file, from its name and content.

    Raises
    ------
    MapFormatError
        Missing, empty, or of no known format.

    Examples
    --------
    >>> detect_format("maps/maze.yaml"), detect_format("data/maps/ros/nav2/TenByTen.yaml")
    ('nhplan-yaml', 'ros')
    >>> detect_format("data/scenarios/tpcap/Case1.csv")
    'tpcap'
    >>> detect_format("maps/missing.yaml")
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: maps/missing.yaml: file not found
    """
    p = Path(path)
    return _detect(p)[0]


def _detect(p: Path) -> tuple[str, object]:
    src = str(p)
    ext = p.suffix.lower()
    if ext in _IMAGE_EXT:
        read_bytes(p)
        return "ros-image", None
    text = read_text(p)
    first = text.lstrip().split("\n", 1)[0].strip().lower()
    if ext == ".map" or (ext not in (".yaml", ".yml", ".csv") and first.startswith("type ")):
        return "movingai", None
    if ext == ".scen" or (ext not in (".yaml", ".yml", ".csv") and first.startswith("version")):
        return "movingai-scen", None
    if ext == ".csv":
        return "tpcap", None
    doc = read_yaml(p, text)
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
        ".csv, .pgm/.png)",
        source=src,
    )


def _cell_size(cell_size: float | None, fmt: str, src: str) -> float | None:
    if cell_size is None:
        return None
    value = check_number(cell_size, lambda m: _raise(m, src))
    if value <= 0:
        _raise(f"must be > 0, got {value:g}", src)
    if fmt not in ("movingai", "movingai-scen", "ros-image"):
        _raise(
            f"applies only to MovingAI .map/.scen files and bare images, not to {FORMATS[fmt]}",
            src,
        )
    return value


def _raise(message: str, src: str) -> None:
    raise InputError(message, source=src, field="cell_size")


def load_world(path: str | Path, *, cell_size: float | None = None) -> World:
    """Read a world from a map file, choosing the reader from the file.

    Parameters
    ----------
    path
        An nhplan YAML world, a ROS map_server YAML, a MovingAI ``.map`` or ``.scen`` (the map
        with the first problem's start and goal), a TPCAP ``Case*.csv``, or a bare PGM/PNG
        occupancy image (then ``cell_size`` is required).
    cell_size
        Metres per cell for MovingAI grids (default 1 m) and bare images.

    Returns
    -------
    World
        With ``start``, ``goal`` and ``vehicle`` set where the file gives them (else ``None``).

    Raises
    ------
    MapFormatError
        The file is missing, unreadable or invalid; the message names file, field and line.
    InputError
        ``cell_size`` is invalid or does not apply to the format.

    Examples
    --------
    >>> world = load_world("maps/parallel_parking.yaml")
    >>> world
    World(name='parallel_parking', format='nhplan-yaml', bounds=[0.0, 0.0, 32.0, 12.0],
          obstacles=<7>, start=Pose(x=2.5, y=5.5, yaw=0.0), goal=Pose(x=11.6, y=1.75, yaw=0.0),
          vehicle='car', grid=None, source='maps/parallel_parking.yaml')
    >>> grid = load_world("data/maps/movingai/Kei18-pypibt/random-32-32-10.map", cell_size=0.5)
    >>> grid.format, grid.bounds.as_list(), grid.grid.shape
    ('movingai', [0.0, 0.0, 16.0, 16.0], (32, 32))
    >>> load_world("maps/maze.yaml", cell_size=0.5)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: maps/maze.yaml: field 'cell_size': applies only to MovingAI
    .map/.scen files and bare images, not to nhplan YAML world (bounds, obstacles, start, goal,
    vehicle)
    """
    p = Path(path)
    fmt, doc = _detect(p)
    cell = _cell_size(cell_size, fmt, str(p))
    if fmt == "nhplan-yaml":
        return read_nhplan_yaml(p, doc)  # type: ignore[arg-type]
    if fmt == "ros":
        return read_ros_map(p, doc)  # type: ignore[arg-type]
    if fmt == "movingai":
        return read_movingai_map(p, cell_size=cell or 1.0)
    if fmt == "movingai-scen":
        return read_movingai_scen(p, cell_size=cell or 1.0)[0].world
    if fmt == "tpcap":
        return read_tpcap(p)
    if cell is None:
        raise MapFormatError(
            "a bare image has no resolution: load its ROS map YAML, or give cell_size "
            "(metres per pixel)",
            source=str(p),
        )
    return load_ros_image(p, cell)


def load_scenarios(path: str | Path, *, cell_size: float | None = None) -> list[Scenario]:
    """Read the planning problems of a file.

    A MovingAI ``.scen`` gives one :class:`Scenario` per line.  Any other map file that has a
    start and a goal (nhplan YAML, TPCAP) gives a single scenario; one without them is an error.

    Parameters
    ----------
    path
        The scenario or map file.
    cell_size
        Metres per cell for MovingAI files (default 1 m); it also scales ``optimal_length``.

    Raises
    ------
    MapFormatError
        As :func:`load_world`, or the file holds no start and goal.

    Examples
    --------
    >>> scens = load_scenarios("data/maps/movingai/Kei18-pypibt/random-32-32-10-random-1.scen")
    >>> len(scens), scens[0]
    (461, Scenario(index=0, bucket=3, world='random-32-32-10', start=Pose(x=11.5, y=25.5,
    yaw=-1.892546881191539), goal=Pose(x=7.5, y=13.5, yaw=-1.892546881191539),
    optimal_length=13.65685425))
    >>> [s.world.name for s in load_scenarios("maps/parallel_parking.yaml")]
    ['parallel_parking']
    """
    p = Path(path)
    fmt, _ = _detect(p)
    cell = _cell_size(cell_size, fmt, str(p))
    if fmt == "movingai-scen":
        return read_movingai_scen(p, cell_size=cell or 1.0)
    world = load_world(p, cell_size=cell_size)
    if world.start is None or world.goal is None:
        raise MapFormatError(
            "has no start and goal, so no planning problem (give them in the file)",
            source=str(p),
            field="start" if world.start is None else "goal",
        )
    return [Scenario(world=world, index=0, bucket=0, optimal_length=None, source=str(p))]
