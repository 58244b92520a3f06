"""CommonRoad scenario XML (``*.xml``, versions 2018b and 2020a), read through commonroad-io.

What becomes of a scenario:

- **Obstacles**: every static obstacle (rectangle, circle, polygon, truck shapes) at its
  initial state, and every environment obstacle (buildings).  Circles become regular
  64-gons *circumscribing* the circle, as in nhplan YAML (commonroad-io 2026.1's own circle
  polygon has half the radius, so it is not used).  Dynamic obstacles move: they are not
  obstacles of a static world; ``metadata["dynamic_obstacles"]`` counts them.  Lanelets are
  the road, not obstacles: nhplan plans in the plane among the obstacles and does not keep
  the vehicle on the lanes (``metadata["lanelets"]`` counts them).  An obstacle ``<shape>``
  holding several shapes (a "shape group") is refused: commonroad-io 2026.1 no longer reads
  them ("deprecated"); write each shape as its own obstacle.
- **Planning problems**: each ``<planningProblem>`` is a problem; ``load_world(path,
  problem=ID)`` picks one by its ID (default: the first in the file), ``load_scenarios``
  gives them all.  The initial state's position and orientation are the start (nhplan's
  reference point, the rear-axle centre, as in CommonRoad's kinematic single-track model).
  The goal's position shapes (rectangles, circles, polygons, or lanelets, which commonroad-io
  turns into the lanelet's polygon), united over the goal's alternative states, and its
  orientation interval become an :class:`nhplan.GoalRegion` (``world.metadata["goal_region"]``,
  which :func:`nhplan.plan` uses when it is given no goal); ``world.goal`` is a pose inside
  it (the polygon's centroid, or a point inside when the centroid is not; the middle of the
  heading interval).  Goal circles become 64-gons *inscribed* in the circle, so a path that
  ends inside nhplan's region ends inside CommonRoad's.  A goal without a position (only a
  time or velocity interval) is refused: nhplan plans to a place.  Alternative goal states
  with different orientation intervals are refused (one region has one interval).  Times and
  velocities of the goal are not planned for: ``metadata["goal_time_interval"]`` keeps them.
- **Bounds**: the box around every obstacle and every problem's start and goal shapes,
  widened by :data:`MARGIN` on each side (the same for every problem of a file).

Bounded input: the file's size (``max_xml_bytes``), its obstacle count (``max_obstacles``,
static, dynamic and environment ones) and its points (``max_vertices``, every ``<point>``)
are checked on a safe parse (lxml without DTD loading, entity resolution or network) before
commonroad-io sees the bytes; any document type declaration is refused (entity expansion,
"billion laughs", and external entities need one; CommonRoad files have none).
"""

from __future__ import annotations

import logging
import math
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import shapely
from shapely.geometry.base import BaseGeometry
from shapely.validation import explain_validity

from nhplan.errors import InputError, MapFormatError
from nhplan.geometry import Pose
from nhplan.limits import Limits, limit_error, resolve
from nhplan.world.io._common import read_bytes
from nhplan.world.io._commonroad_check import Screened, screen
from nhplan.world.io.nhplan_yaml import CIRCLE_SEGMENTS
from nhplan.world.model import Bounds, World

__all__ = ["MARGIN", "read_commonroad", "read_commonroad_problems"]

#: Metres added around obstacles, starts and goal shapes to make the bounds.
MARGIN = 10.0

class _Notes(logging.Handler):
    """Collects what commonroad-io logs while reading, for ``metadata["notes"]``."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(" ".join(record.getMessage().split())[:200])


@contextmanager
def _collect_notes() -> Iterator[list[str]]:
    """commonroad-io's log warnings and Python warnings go to a list, not to stderr (the
    command line prints one line per error)."""
    log = logging.getLogger("commonroad")
    handler = _Notes()
    log.addHandler(handler)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield handler.lines
        handler.lines.extend(" ".join(str(w.message).split())[:200] for w in caught)
    finally:
        log.removeHandler(handler)


def _parse(path: Path, lim: Limits) -> tuple[object, object, Screened, list[str]]:
    src = str(path)
    data = read_bytes(path, lim, max_name="max_xml_bytes")
    screened = screen(data, src, lim)
    from commonroad.common.file_reader import CommonRoadFileReader

    with _collect_notes() as notes:
        try:  # the bytes already screened, not the file again
            scenario, problems = CommonRoadFileReader(data).open()
        except InputError:
            raise
        except Exception as err:  # commonroad-io raises anything, down to AttributeError
            msg = " ".join(str(err).split())[:100] or "no message"
            raise MapFormatError(
                f"commonroad-io cannot read it ({type(err).__name__}: {msg})", source=src
            ) from None
    return scenario, problems, screened, list(notes)


def _circle(x: float, y: float, r: float, *, outside: bool) -> BaseGeometry:
    scaled = r / math.cos(math.pi / CIRCLE_SEGMENTS) if outside else r
    return shapely.Point(x, y).buffer(scaled, quad_segs=CIRCLE_SEGMENTS // 4)


def _geometry(occupancy: object, *, outside: bool) -> BaseGeometry:
    """The region of a commonroad-io occupancy (groups united; circles as 64-gons)."""
    from commonroad.geometry.occupancy.circle_occupancy import CircleOccupancy
    from commonroad.geometry.occupancy.occupancy_group import OccupancyGroup

    if isinstance(occupancy, CircleOccupancy):
        c = occupancy.circle_center
        return _circle(float(c.x), float(c.y), float(occupancy.radius), outside=outside)
    if isinstance(occupancy, OccupancyGroup):
        parts = [_geometry(o, outside=outside) for o in occupancy.occupancies]
        return shapely.union_all(parts) if parts else shapely.Polygon()
    geom = getattr(occupancy, "shapely_object", None)
    if not isinstance(geom, BaseGeometry):
        raise TypeError(f"no shape in {type(occupancy).__name__}")
    return geom


def _obstacles(scenario: object, screened: Screened, src: str) -> list[BaseGeometry]:
    out: list[BaseGeometry] = []
    items = [(o, o.occupancy_at_time(0)) for o in scenario.static_obstacles]  # type: ignore[attr-defined]
    items += [(o, o.occupancy) for o in scenario.environment_obstacle]  # type: ignore[attr-defined]
    for obstacle, occupancy in items:
        ident = str(obstacle.obstacle_id)
        field = f"obstacle[id={ident}]"
        try:
            geom = _geometry(occupancy, outside=True)
        except Exception as err:
            raise MapFormatError(f"obstacle shape cannot be read ({err})", source=src,
                                 field=field, line=screened.obstacles.get(ident)) from None
        if not geom.is_valid:
            raise MapFormatError(f"invalid obstacle shape: {explain_validity(geom)}", source=src,
                                 field=field, line=screened.obstacles.get(ident))
        if geom.is_empty or geom.area <= 0:
            raise MapFormatError("obstacle shape has zero area", source=src, field=field,
                                 line=screened.obstacles.get(ident))
        out.append(geom)
    return out


@dataclass(frozen=True)
class _Problem:
    ident: str
    start: Pose
    region: BaseGeometry
    heading_interval: tuple[float, float] | None
    times: tuple[float, float] | None


def _problem(ident: str, pp: object, src: str, line: int | None) -> _Problem:
    field = f"planningProblem[id={ident}]"

    def fail(message: str, sub: str) -> MapFormatError:
        return MapFormatError(message, source=src, field=f"{field}.{sub}", line=line)

    init = pp.initial_state  # type: ignore[attr-defined]
    pos = getattr(init, "position", None)
    yaw = getattr(init, "orientation", None)
    try:
        x, y = (float(v) for v in pos)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise fail("the start position must be a point", "initialState.position") from None
    if not isinstance(yaw, (int, float)) or not math.isfinite(float(yaw)):
        raise fail("the start orientation must be one exact number", "initialState.orientation")
    states = list(pp.goal.state_list)  # type: ignore[attr-defined]
    if not states:
        raise fail("the goal has no state", "goalState")
    shapes: list[BaseGeometry] = []
    intervals: set[tuple[float, float] | None] = set()
    times: tuple[float, float] | None = None
    for i, state in enumerate(states):
        where = f"goalState[{i}]"
        position = getattr(state, "position", None)
        if position is None:
            given = ", ".join(a for a in ("time_step", "velocity", "orientation")
                              if getattr(state, a, None) is not None) or "nothing"
            raise fail(f"the goal has no position (it gives {given}): nhplan plans to a place; "
                       "give a position shape or a lanelet", f"{where}.position")
        try:
            shape = _geometry(position, outside=False)
        except Exception as err:
            raise fail(f"the goal position is not a shape ({err})", f"{where}.position") from None
        if not shape.is_valid or shape.is_empty or shape.area <= 0:
            why = explain_validity(shape) if not shape.is_valid else "zero area"
            raise fail(f"the goal position is not a region with area ({why})",
                       f"{where}.position")
        shapes.append(shape)
        orient = getattr(state, "orientation", None)
        if orient is None:
            intervals.add(None)
        else:
            intervals.add((float(orient.start), float(orient.end)))
        step = getattr(state, "time_step", None)
        if step is not None and hasattr(step, "start"):
            times = (float(step.start), float(step.end))
    if len(intervals) > 1:
        raise fail(f"the goal's {len(states)} alternative states have different orientation "
                   "intervals; nhplan's goal region has one", "goalState")
    region = shapely.union_all(shapes)
    return _Problem(ident, Pose(x, y, float(yaw)), region, intervals.pop(), times)


def _goal_pose(p: _Problem) -> Pose:
    point = p.region.centroid
    if not p.region.contains(point):
        point = p.region.representative_point()
    if p.heading_interval is None:
        yaw = p.start.yaw
    else:
        lo, hi = p.heading_interval
        yaw = lo + 0.5 * ((hi - lo) % (2 * math.pi))
    return Pose(float(point.x) + 0.0, float(point.y) + 0.0, yaw)  # no -0.0


def _read(path: Path, limits: Limits | None) -> list[World]:
    lim = resolve(limits)
    src = str(path)
    scenario, pps, screened, notes = _parse(path, lim)
    obstacles = _obstacles(scenario, screened, src)
    problems = [
        _problem(str(pid), pp, src, screened.problems.get(str(pid)))
        for pid, pp in pps.planning_problem_dict.items()  # type: ignore[attr-defined]
    ]
    geoms = [*obstacles, *(p.region for p in problems),
             *(shapely.Point(p.start.x, p.start.y) for p in problems)]
    xmin, ymin, xmax, ymax = shapely.total_bounds(geoms)
    for value in (xmin, ymin, xmax, ymax):
        if abs(value) > lim.max_coordinate:
            raise limit_error("magnitude", abs(float(value)), "max_coordinate", lim,
                              source=src, field="bounds", error=MapFormatError)
    bounds = Bounds(float(xmin) - MARGIN, float(ymin) - MARGIN, float(xmax) + MARGIN,
                    float(ymax) + MARGIN)
    ids = [p.ident for p in problems]
    common: dict[str, object] = {
        "scenario_id": str(scenario.scenario_id),  # type: ignore[attr-defined]
        "planning_problems": ids,
        "dynamic_obstacles": len(scenario.dynamic_obstacles),  # type: ignore[attr-defined]
        "lanelets": len(scenario.lanelet_network.lanelets),  # type: ignore[attr-defined]
        "bounds_margin": MARGIN,
        "notes": notes,
    }
    worlds = []
    for p in problems:
        meta = dict(common)
        meta["planning_problem_id"] = p.ident
        goal = _goal_pose(p)
        meta["goal_region"] = {  # nhplan.plan's default goal while world.goal is this pose
            "pose": goal,
            "polygon": p.region,
            "heading_interval": p.heading_interval,
            "heading_tolerance": math.pi if p.heading_interval is None else 0.0,
        }
        if p.times is not None:
            meta["goal_time_interval"] = p.times
        worlds.append(World(
            bounds=bounds, obstacles=tuple(obstacles), start=p.start, goal=goal,
            vehicle=None, source=src, format="commonroad", name=path.stem, metadata=meta,
        ))
    return worlds


def read_commonroad_problems(path: Path, *, limits: Limits | None = None) -> list[World]:
    """One world per planning problem of a CommonRoad file, in file order.

    Every world has the same bounds and obstacles; ``start``, ``goal`` and
    ``metadata["goal_region"]`` differ.

    Raises
    ------
    MapFormatError
        The file cannot be read, is beyond ``limits``, or a problem cannot be mapped.

    Examples
    --------
    >>> worlds = read_commonroad_problems(
    ...     Path("data/scenarios/commonroad/ZAM_Tutorial-1_2_T-1.xml"))
    >>> [w.metadata["planning_problem_id"] for w in worlds], worlds[0].start
    (['100'], Pose(x=15.0, y=0.0, yaw=0.0))
    """
    return _read(path, limits)


def read_commonroad(
    path: Path, *, problem: int | str | None = None, limits: Limits | None = None
) -> World:
    """Read a CommonRoad scenario with one of its planning problems.

    Parameters
    ----------
    path
        The scenario XML.
    problem
        The planning problem's ID (``<planningProblem id="...">``); default: the first.
    limits
        The largest input accepted (default :class:`~nhplan.limits.Limits`).

    Raises
    ------
    MapFormatError
        As :func:`read_commonroad_problems`.
    InputError
        No planning problem has the ID ``problem`` (field ``problem``).

    Examples
    --------
    >>> world = read_commonroad(Path("data/scenarios/commonroad/ZAM_Tutorial-1_2_T-1.xml"))
    >>> world.format, len(world.obstacles), world.metadata["dynamic_obstacles"]
    ('commonroad', 1, 2)
    >>> region = world.metadata["goal_region"]
    >>> region["polygon"].bounds, region["heading_interval"]
    ((0.0, -1.75, 199.0, 1.75), (-1.0491, 0.95091))
    >>> world.bounds  # obstacles, start and goal shapes, plus MARGIN
    Bounds(xmin=-10.0, ymin=-11.75, xmax=209.0, ymax=14.5...)
    >>> read_commonroad(Path("data/scenarios/commonroad/ZAM_Tutorial-1_2_T-1.xml"), problem=7)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: data/scenarios/commonroad/ZAM_Tutorial-1_2_T-1.xml: field
    'problem': no <planningProblem> has ID 7 (IDs in the file: 100)
    """
    worlds = _read(path, limits)
    if problem is None:
        return worlds[0]
    wanted = str(problem).strip()
    for world in worlds:
        if world.metadata["planning_problem_id"] == wanted:
            return world
    ids = ", ".join(str(w.metadata["planning_problem_id"]) for w in worlds)
    raise InputError(f"no <planningProblem> has ID {wanted} (IDs in the file: {ids})",
                     source=str(path), field="problem")
