"""nhplan's own YAML world format (documented in ``maps/README.md``).

.. code-block:: yaml

    name: example
    bounds: [0, 0, 30, 20]           # xmin, ymin, xmax, ymax (m)
    obstacles:
      - polygon: [[0, 0], [4, 0], [4, 2]]
      - rectangle: {center: [10, 5], size: [4.5, 1.8], yaw: 0.0}
      - circle: {center: [20, 10], radius: 1.5}
    start: [2, 10, 0.0]               # rear-axle centre x, y (m), yaw (rad)
    goal: [25, 10, 3.1416]
    vehicle: car                      # a preset name, a mapping of Car parameters,
                                      # or a vehicle YAML file (relative to this file)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import shapely
import shapely.affinity
from shapely.geometry.base import BaseGeometry
from shapely.validation import explain_validity

from nhplan.errors import InputError
from nhplan.geometry import Pose
from nhplan.limits import Limits, limit_error, resolve
from nhplan.vehicles import Vehicle, load_vehicle, vehicle
from nhplan.vehicles.presets import check_vehicle_numbers
from nhplan.vehicles.trailer_spec import parse_field
from nhplan.world.io._common import FieldPath, YamlDoc, describe, read_yaml
from nhplan.world.model import Bounds, World

__all__ = ["CIRCLE_SEGMENTS", "read_nhplan_yaml"]

#: Circles become regular polygons with this many sides, *circumscribing* the circle (so the
#: obstacle is never smaller than the one written in the file; at most 0.12 % larger).
CIRCLE_SEGMENTS = 64

_TOP_KEYS = ("name", "description", "bounds", "obstacles", "start", "goal", "vehicle")
_SHAPES = ("polygon", "rectangle", "circle")


def read_nhplan_yaml(
    path: Path, doc: YamlDoc | None = None, *, limits: Limits | None = None
) -> World:
    """Read an nhplan YAML world.

    Parameters
    ----------
    path
        The file.
    doc
        The already parsed document (the loader parses once to detect the format).
    limits
        The largest input accepted (default :class:`~nhplan.limits.Limits`).

    Raises
    ------
    MapFormatError
        Any problem, naming the file, the field and its line.

    Examples
    --------
    >>> world = read_nhplan_yaml(Path("maps/maze.yaml"))
    >>> world.name, len(world.obstacles), world.start, world.vehicle.name
    ('maze', 16, Pose(x=2.6, y=4.0, yaw=0.0), 'car')
    """
    lim = resolve(limits)
    if doc is None:
        doc = read_yaml(path, limits=lim)
    data = doc.data
    if not isinstance(data, Mapping):
        doc.fail(f"an nhplan world must be a YAML mapping, got {describe(data)}")
    unknown = [str(k) for k in data if k not in _TOP_KEYS]
    if unknown:
        doc.fail(f"unknown key '{unknown[0]}' (known: {', '.join(_TOP_KEYS)})", (unknown[0],))
    if "bounds" not in data:
        doc.fail("missing required key 'bounds' ([xmin, ymin, xmax, ymax])")
    xmin, ymin, xmax, ymax = doc.numbers(("bounds",), 4, "[xmin, ymin, xmax, ymax]")
    if not (xmax > xmin and ymax > ymin):
        doc.fail(
            f"bounds are inverted or empty (need xmin < xmax and ymin < ymax), "
            f"got [{xmin:g}, {ymin:g}, {xmax:g}, {ymax:g}]",
            ("bounds",),
        )
    bounds = Bounds(xmin, ymin, xmax, ymax)

    obstacles: list[BaseGeometry] = []
    raw_obs = data.get("obstacles")
    if raw_obs is not None:
        if not isinstance(raw_obs, Sequence) or isinstance(raw_obs, str):
            doc.fail(f"must be a list of obstacles, got {describe(raw_obs)}", ("obstacles",))
        if len(raw_obs) > lim.max_obstacles:
            raise limit_error(
                "obstacle count", len(raw_obs), "max_obstacles", lim, source=doc.source,
                field="obstacles", line=doc.line(("obstacles",)), error=doc.error,
            )
        vertices = 0
        for i, item in enumerate(raw_obs):
            obstacle = _obstacle(doc, i, item)
            vertices += len(obstacle.exterior.coords) - 1
            if vertices > lim.max_vertices:
                raise limit_error(
                    "polygon vertex count (all obstacles)", vertices, "max_vertices", lim,
                    source=doc.source, field=f"obstacles[{i}]",
                    line=doc.line(("obstacles", i)), error=doc.error,
                )
            obstacles.append(obstacle)

    start = _pose(doc, "start", bounds) if data.get("start") is not None else None
    goal = _pose(doc, "goal", bounds) if data.get("goal") is not None else None
    car = _vehicle(doc, lim) if data.get("vehicle") is not None else None

    name = data.get("name", path.stem)
    if not isinstance(name, (str, int, float)) or isinstance(name, bool):
        doc.fail(f"must be text, got {describe(name)}", ("name",))
    description = data.get("description")
    metadata: dict[str, object] = {}
    if description is not None:
        metadata["description"] = str(description)
    return World(
        bounds=bounds,
        obstacles=tuple(obstacles),
        start=start,
        goal=goal,
        vehicle=car,
        source=str(path),
        format="nhplan-yaml",
        name=str(name),
        metadata=metadata,
    )


def _obstacle(doc: YamlDoc, i: int, item: Any) -> BaseGeometry:
    path: FieldPath = ("obstacles", i)
    if not isinstance(item, Mapping) or len(item) != 1:
        doc.fail(
            "each obstacle must be a mapping with exactly one of "
            f"{', '.join(_SHAPES)}, got {describe(item)}",
            path,
        )
    (kind,) = item.keys()
    if kind not in _SHAPES:
        doc.fail(f"unknown obstacle kind '{kind}' (known: {', '.join(_SHAPES)})", path)
    path = (*path, kind)
    if kind == "polygon":
        return _polygon(doc, path, item[kind])
    spec = item[kind]
    if not isinstance(spec, Mapping):
        doc.fail(f"must be a mapping, got {describe(spec)}", path)
    allowed = ("center", "size", "yaw") if kind == "rectangle" else ("center", "radius")
    for key in spec:
        if key not in allowed:
            doc.fail(f"unknown key '{key}' (known: {', '.join(allowed)})", (*path, str(key)))
    for key in allowed[:2]:
        if key not in spec:
            doc.fail(f"missing required key '{key}'", path)
    cx, cy = doc.numbers((*path, "center"), 2, "[x, y]")
    if kind == "circle":
        r = doc.number((*path, "radius"))
        if r <= 0:
            doc.fail(f"radius must be > 0, got {r:g}", (*path, "radius"))
        scaled = r / math.cos(math.pi / CIRCLE_SEGMENTS)
        return shapely.Point(cx, cy).buffer(scaled, quad_segs=CIRCLE_SEGMENTS // 4)
    length, width = doc.numbers((*path, "size"), 2, "[length, width]")
    if length <= 0 or width <= 0:
        doc.fail(f"size must be > 0, got [{length:g}, {width:g}]", (*path, "size"))
    yaw = doc.number((*path, "yaw")) if "yaw" in spec else 0.0
    box = shapely.box(cx - length / 2, cy - width / 2, cx + length / 2, cy + width / 2)
    if yaw == 0.0:
        return box
    return shapely.affinity.rotate(box, yaw, origin=(cx, cy), use_radians=True)


def _polygon(doc: YamlDoc, path: FieldPath, pts: Any) -> BaseGeometry:
    if not isinstance(pts, Sequence) or isinstance(pts, str):
        doc.fail(f"must be a list of [x, y] points, got {describe(pts)}", path)
    coords = [tuple(doc.numbers((*path, j), 2, "[x, y]")) for j in range(len(pts))]
    distinct = set(coords)
    if len(coords) < 3 or len(distinct) < 3:
        doc.fail(f"a polygon needs at least 3 distinct points, got {len(distinct)}", path)
    poly = shapely.Polygon(coords)
    if not poly.is_valid:
        doc.fail(f"invalid polygon: {explain_validity(poly)}", path)
    if poly.area <= 0:
        doc.fail("polygon has zero area (collinear points)", path)
    return poly


def _pose(doc: YamlDoc, key: str, bounds: Bounds) -> Pose:
    x, y, yaw = doc.numbers((key,), 3, "[x, y, yaw] (m, m, rad)")
    if not bool(bounds.contains([[x, y]])[0]):
        doc.fail(
            f"({x:g}, {y:g}) is outside the bounds "
            f"[{bounds.xmin:g}, {bounds.ymin:g}, {bounds.xmax:g}, {bounds.ymax:g}]",
            (key,),
        )
    return Pose(x, y, yaw)


def _vehicle(doc: YamlDoc, limits: Limits) -> Vehicle:
    spec = doc.data["vehicle"]
    if not isinstance(spec, (str, Mapping)):
        doc.fail(f"must be a preset name or a mapping, got {describe(spec)}", ("vehicle",))
    if isinstance(spec, str) and spec.lower().endswith((".yaml", ".yml")):
        vpath = Path(spec).expanduser()
        if not vpath.is_absolute():
            vpath = Path(doc.source).parent / vpath
        if not vpath.is_file():
            doc.fail(f"vehicle file not found: {vpath}", ("vehicle",))
        try:
            return load_vehicle(vpath, limits=limits)
        except InputError as err:  # name this file and field, then the vehicle file's error
            doc.fail_referenced(err, ("vehicle",))
    if isinstance(spec, Mapping):
        check_vehicle_numbers(doc, spec, ("vehicle",))
    try:
        return vehicle(spec, source=doc.source)
    except InputError as err:
        sub: FieldPath = ("vehicle",)
        if err.field and err.field.startswith("vehicle.") and isinstance(spec, Mapping):
            sub = ("vehicle", *parse_field(err.field.split(".", 1)[1]))
        doc.fail(err.message, sub)
