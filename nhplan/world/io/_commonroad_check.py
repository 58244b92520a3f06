"""The safe first look at a CommonRoad file, before commonroad-io reads it: XML parsed by
:func:`~nhplan.world.io._xml.parse_xml` (DOCTYPEs refused), root and version, the obstacle
and point counts against :class:`~nhplan.limits.Limits`, every number field (finite, within
``max_coordinate``, positive sizes), repeated IDs, shape groups and goal lanelets that do not
exist, each named by its element path and line.  commonroad-io itself reports most of these as
bare ``AttributeError``/``ValueError`` without a place."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from nhplan.errors import MapFormatError
from nhplan.limits import Limits, limit_error
from nhplan.world.io._xml import element_path, parse_xml

if TYPE_CHECKING:
    from lxml import etree

__all__ = ["Screened", "screen"]

_OBSTACLE_TAGS = ("staticObstacle", "dynamicObstacle", "environmentObstacle", "phantomObstacle")
#: Leaf elements that hold one number, and whether it must be > 0.
_NUMBERS = {
    "x": False, "y": False, "length": True, "width": True, "radius": True, "exact": False,
    "intervalStart": False, "intervalEnd": False, "originXShift": False,
}


@dataclass(frozen=True)
class Screened:
    """Lines of the elements that later errors name: obstacles and planning problems by ID."""

    obstacles: dict[str, int | None]
    problems: dict[str, int | None]


def screen(data: bytes, src: str, lim: Limits) -> Screened:
    """Parse safely and check what commonroad-io would trip over or spend unbounded work on.

    Examples
    --------
    >>> from pathlib import Path
    >>> data = Path("data/scenarios/commonroad/ZAM_Tutorial-1_2_T-1.xml").read_bytes()
    >>> screen(data, "t.xml", Limits()).problems
    {'100': 6410}
    >>> screen(data.replace(b"<length>4.5", b"<length>-4.5", 1), "t.xml", Limits())
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: t.xml:4847: field
    'staticObstacle[id=43].shape.rectangle.length': must be > 0, got -4.5
    """
    root = parse_xml(data, src)
    if root.tag != "commonRoad":
        raise MapFormatError(
            f"not a CommonRoad scenario (root element <{root.tag}>, expected <commonRoad>)",
            source=src, line=root.sourceline,
        )
    from commonroad import SUPPORTED_COMMONROAD_VERSIONS

    version = root.get("commonRoadVersion")
    if version not in SUPPORTED_COMMONROAD_VERSIONS:
        known = ", ".join(sorted(SUPPORTED_COMMONROAD_VERSIONS))
        raise MapFormatError(
            f"CommonRoad version {version!r} cannot be read (commonroad-io reads {known}; "
            "newer scenarios come as protobuf files)",
            source=src, field="commonRoadVersion", line=root.sourceline,
        )
    _check_number(root, "timeStepSize", root.get("timeStepSize"), src, lim, positive=True)
    obstacles = [el for tag in _OBSTACLE_TAGS for el in root.iterchildren(tag)]
    if len(obstacles) > lim.max_obstacles:
        raise limit_error("obstacle count", len(obstacles), "max_obstacles", lim, source=src,
                          field=_OBSTACLE_TAGS[0], error=MapFormatError)
    points = sum(1 for _ in root.iter("point"))
    if points > lim.max_vertices:
        raise limit_error("point count (polygon vertices, lanelet boundaries)", points,
                          "max_vertices", lim, source=src, field="point", error=MapFormatError)
    for el in root.iter(*_NUMBERS):
        if len(el) == 0:  # a leaf; <x> with children would be the reader's business
            _check_number(el, None, el.text, src, lim, positive=_NUMBERS[str(el.tag)])
    seen: dict[str, int | None] = {}
    for el in obstacles:
        ident = el.get("id", "")
        if ident in seen:
            raise MapFormatError(f"obstacle ID {ident} appears twice", source=src,
                                 field=element_path(el), line=el.sourceline)
        seen[ident] = el.sourceline
        shape = el.find("shape")
        if el.tag == "staticObstacle" and shape is not None and len(shape) > 1:
            raise MapFormatError(
                f"a shape group ({len(shape)} shapes in one obstacle) is not read by "
                "commonroad-io 2026.1 (deprecated there): write each shape as its own obstacle",
                source=src, field=element_path(shape), line=shape.sourceline,
            )
    problems: dict[str, int | None] = {}
    for el in root.iterchildren("planningProblem"):
        if el.get("id", "") in problems:
            raise MapFormatError(f"planning problem ID {el.get('id')} appears twice",
                                 source=src, field=element_path(el), line=el.sourceline)
        problems[el.get("id", "")] = el.sourceline
    lanelets = {el.get("id") for el in root.iterchildren("lanelet")}
    for el in root.iterfind("planningProblem/goalState/position/lanelet"):
        if el.get("ref") not in lanelets:
            raise MapFormatError(f"the goal refers to lanelet {el.get('ref')!r}, which the file "
                                 "does not have", source=src, field=element_path(el) + ".ref",
                                 line=el.sourceline)
    if not problems:
        raise MapFormatError("has no <planningProblem>, so no start and goal", source=src,
                             field="planningProblem")
    return Screened(seen, problems)


def _check_number(
    el: etree._Element, attr: str | None, text: str | None, src: str, lim: Limits,
    *, positive: bool,
) -> None:
    field = element_path(el) + (f".{attr}" if attr else "")
    try:
        value = float((text or "").strip())
    except ValueError:
        shown = (text or "").strip()[:30]
        raise MapFormatError(f"must be a number, got {shown!r}", source=src, field=field,
                             line=el.sourceline) from None
    if not math.isfinite(value):
        raise MapFormatError(f"must be finite, got {value}", source=src, field=field,
                             line=el.sourceline)
    if abs(value) > lim.max_coordinate:
        raise limit_error("magnitude", abs(value), "max_coordinate", lim, source=src,
                          field=field, line=el.sourceline, error=MapFormatError)
    if positive and value <= 0:
        raise MapFormatError(f"must be > 0, got {value:g}", source=src, field=field,
                             line=el.sourceline)
