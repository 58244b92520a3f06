"""Bench-MR polygon worlds (``*.svg``), read as Bench-MR's own ``SvgPolygonLoader`` reads them.

Bench-MR (robot-motion/bench-mr, ``src/utils/SvgPolygonLoader.hpp``, ``Polygon::
loadFromSvgPathStr`` and ``PolygonMaze::loadFromSvg``) takes every ``<path>``'s vertices from
its ``M``/``m``, ``L``/``l``, ``H``/``h`` and ``V``/``v`` commands (``Z`` adds none), adds
the layer's ``translate(x, y)``, flips y (``y -> -y``, Inkscape's rendering), replaces a
polygon that is not convex by its convex hull, and multiplies every coordinate by
``env.polygon.scaling`` (default 1: SVG user units are metres).  Its bounds are the box around
the obstacles.  nhplan does the same, with a real SVG parser (svgelements) for the path data
and a safe XML parse (lxml, no DTD, entities or network):

- Each path is one obstacle: the convex hull of its vertices.  Bench-MR's collision check is
  separating-axis (SAT), which treats every polygon as convex, and it hulls the non-convex
  ones, so the hull is the region Bench-MR checks.  ``metadata["nonconvex_paths"]`` lists the
  paths Bench-MR hulls (the ids of those that fail its turn-sign convexity test).
- ``scaling`` (``load_world(..., cell_size=...)``, ``--cell-size``) is Bench-MR's
  ``env.polygon.scaling``.
- Bounds: Bench-MR's (the obstacles' box), widened by :data:`MARGIN` times the scaling on
  each side, so that a vehicle can drive around the outermost obstacles (Bench-MR's own
  benchmark starts lie on that box); ``metadata["bench_mr_bounds"]`` keeps Bench-MR's box.
- Refused with a one-line error, where Bench-MR would read something other than what the SVG
  draws: curves (``C S Q T A``: Bench-MR skips them and misplaces what follows), several
  subpaths in one path (Bench-MR merges them into one polygon), transforms other than one
  ``translate`` per path (Bench-MR reads only ``translate(``), and shapes other than
  ``<path>`` (Bench-MR ignores ``<rect>``, ``<circle>`` ...; convert them to paths).
  One deliberate difference: a translate applies to the group it is written on, as SVG says;
  Bench-MR's line-based reader keeps the last one seen for every later path.  In the files
  Bench-MR ships, each has one layer translate enclosing every path, so both agree.
- The world has no start, goal or vehicle (Bench-MR gives them in its benchmark settings).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from nhplan.errors import MapFormatError
from nhplan.limits import Limits, limit_error, resolve
from nhplan.world.io._common import read_bytes
from nhplan.world.io._xml import local_name as _local
from nhplan.world.io._xml import parse_xml
from nhplan.world.model import Bounds, World

if TYPE_CHECKING:  # lxml and svgelements load when a file is read (0.1 s off `import nhplan`)
    from lxml import etree

__all__ = ["MARGIN", "read_bench_mr_svg"]

#: SVG units added around the obstacles' box (times the scaling) to make the bounds.
MARGIN = 2.0

_SHAPES = ("rect", "circle", "ellipse", "line", "polyline", "polygon")
_TRANSLATE = re.compile(
    r"\s*translate\(\s*([-+.\deE]+)(?:\s*,?\s*([-+.\deE]+))?\s*\)\s*"
)
_PATH_CHARS = re.compile(r"[MmLlHhVvZz\d\s,.+\-eE]*")
_CURVES = set("CcSsQqTtAa")


def _name(el: etree._Element) -> str:
    ident = el.get("id")
    return f"path[id={ident}]" if ident else f"path (line {el.sourceline})"


def _offset(el: etree._Element, src: str, lim: Limits) -> tuple[float, float]:
    """The sum of the translates on ``el`` and its ancestors (one at most)."""
    found: list[tuple[etree._Element, str]] = []
    node: etree._Element | None = el
    while node is not None:
        text = node.get("transform")
        if text is not None and text.strip():
            found.append((node, text))
        node = node.getparent()
    if not found:
        return 0.0, 0.0
    node, text = found[0]
    field = f"{_local(node.tag)}[id={node.get('id')}].transform" if node.get("id") else "transform"
    if len(found) > 1 or not _TRANSLATE.fullmatch(text):
        why = "nested transforms" if len(found) > 1 else f"transform {text.strip()[:40]!r}"
        raise MapFormatError(
            f"{why}: Bench-MR's loader reads one translate(x, y) per path and nothing else",
            source=src, field=field, line=node.sourceline,
        )
    import svgelements

    m = svgelements.Matrix(text)
    dx, dy = float(m.e), float(m.f)
    for v in (dx, dy):
        if not math.isfinite(v):
            raise MapFormatError(f"translate must be finite, got {v}", source=src, field=field,
                                 line=node.sourceline)
        if abs(v) > lim.max_coordinate:
            raise limit_error("translate magnitude", abs(v), "max_coordinate", lim, source=src,
                              field=field, line=node.sourceline, error=MapFormatError)
    return dx, dy


def _vertices(el: etree._Element, src: str) -> list[tuple[float, float]]:
    """The path's vertices in SVG coordinates (before the translate and the flip)."""
    import svgelements

    data = el.get("d") or ""
    field = f"{_name(el)}.d"
    curves = sorted(_CURVES & set(data))
    if curves:
        raise MapFormatError(
            f"curve commands ({' '.join(curves)}) are not read by Bench-MR's loader (it takes "
            "the vertices of M/L/H/V only): make the path straight segments",
            source=src, field=field, line=el.sourceline,
        )
    if _PATH_CHARS.fullmatch(data) is None:
        pos = next(i for i, c in enumerate(data) if not _PATH_CHARS.fullmatch(c))
        raise MapFormatError(f"unexpected character {data[pos]!r} at offset {pos} of the path data",
                             source=src, field=field, line=el.sourceline)
    if not data.lstrip().startswith(("M", "m")):
        raise MapFormatError("path data must start with a moveto (M or m), as SVG requires",
                             source=src, field=field, line=el.sourceline)
    try:
        segments = list(svgelements.Path(data).segments())
    except (ValueError, IndexError, TypeError, OverflowError, AttributeError) as err:
        msg = f" ({err})" if str(err) else ""
        raise MapFormatError(f"invalid path data{msg}", source=src, field=field,
                             line=el.sourceline) from None
    moves = sum(isinstance(s, svgelements.Move) for s in segments)
    if moves > 1:
        raise MapFormatError(
            f"{moves} subpaths in one path: Bench-MR's loader merges them into one polygon; "
            "make each its own path", source=src, field=field, line=el.sourceline,
        )
    out = []
    for s in segments:
        if isinstance(s, (svgelements.Move, svgelements.Line)) and s.end is not None:
            out.append((float(s.end.x), float(s.end.y)))
    return out


def _bench_mr_convex(pts: np.ndarray) -> bool:
    """Bench-MR's test: every turn of the closed vertex loop has the same sign (or none)."""
    a, b, c = pts, np.roll(pts, -1, axis=0), np.roll(pts, -2, axis=0)
    ji, jk = a - b, c - b
    cross = ji[:, 0] * jk[:, 1] - ji[:, 1] * jk[:, 0]
    return not (bool((cross < 0).any()) and bool((cross > 0).any()))


def read_bench_mr_svg(
    path: Path, *, scaling: float = 1.0, limits: Limits | None = None
) -> World:
    """Read a Bench-MR polygon world.

    Parameters
    ----------
    path
        The SVG file (Inkscape-style, one ``<path>`` per obstacle).
    scaling
        Bench-MR's ``env.polygon.scaling``: metres per SVG unit (default 1).
    limits
        The largest input accepted (file size ``max_xml_bytes``, paths ``max_obstacles``,
        vertices ``max_vertices``, coordinates ``max_coordinate``).

    Raises
    ------
    MapFormatError
        The file is not a readable SVG, has no paths, a path Bench-MR would read differently
        than it is drawn (see the module notes), or is beyond ``limits``.

    Examples
    --------
    >>> world = read_bench_mr_svg(Path("data/scenarios/bench-mr/polygon_mazes_master/parking1.svg"))
    >>> world.format, len(world.obstacles), world.start
    ('bench-mr-svg', 13, None)
    >>> [round(v, 3) for v in world.metadata["bench_mr_bounds"]]
    [0.006, -14.406, 18.653, -0.006]
    >>> big = read_bench_mr_svg(
    ...     Path("data/scenarios/bench-mr/polygon_mazes_master/parking1.svg"), scaling=2.0)
    >>> round(big.obstacle_union.area / world.obstacle_union.area, 9)
    4.0
    """
    lim = resolve(limits)
    src = str(path)
    if not (isinstance(scaling, (int, float)) and math.isfinite(scaling) and scaling > 0):
        raise MapFormatError(f"scaling must be a positive number, got {scaling!r}", source=src,
                             field="cell_size")
    data = read_bytes(path, lim, max_name="max_xml_bytes")
    root = parse_xml(data, src, allow_external_doctype=True)
    if _local(root.tag) != "svg":
        raise MapFormatError(f"not an SVG file (root element <{_local(root.tag)}>, expected "
                             "<svg>)", source=src)
    for el in root.iter():
        if isinstance(el.tag, str) and _local(el.tag) in _SHAPES:
            raise MapFormatError(
                f"<{_local(el.tag)}> is not read by Bench-MR's loader (only <path>): convert it "
                "to a path (Inkscape: Path > Object to Path)",
                source=src, field=_local(el.tag), line=el.sourceline,
            )
    paths = [el for el in root.iter() if isinstance(el.tag, str) and _local(el.tag) == "path"
             and el.get("d") is not None]
    if not paths:
        raise MapFormatError("has no <path> with path data (d=...), so no obstacles",
                             source=src, field="path")
    if len(paths) > lim.max_obstacles:
        raise limit_error("obstacle count (paths)", len(paths), "max_obstacles", lim,
                          source=src, field="path", error=MapFormatError)
    obstacles: list[BaseGeometry] = []
    nonconvex: list[str] = []
    total = 0
    for el in paths:
        name = _name(el)
        verts = _vertices(el, src)
        total += len(verts)
        if total > lim.max_vertices:
            raise limit_error("polygon vertex count (all paths)", total, "max_vertices", lim,
                              source=src, field=f"{name}.d", line=el.sourceline,
                              error=MapFormatError)
        dx, dy = _offset(el, src, lim)
        pts = np.array(verts, dtype=float).reshape(-1, 2)
        pts = np.column_stack([pts[:, 0] + dx, -(pts[:, 1] + dy)]) * float(scaling)
        if not np.isfinite(pts).all() or (np.abs(pts) > lim.max_coordinate).any():
            raise limit_error("coordinate magnitude", float(np.nanmax(np.abs(pts))),
                              "max_coordinate", lim, source=src, field=f"{name}.d",
                              line=el.sourceline, error=MapFormatError)
        hull = shapely.MultiPoint(pts).convex_hull if len(pts) else shapely.Polygon()
        if not isinstance(hull, shapely.Polygon) or hull.area <= 0:
            raise MapFormatError(
                f"the path's {len(pts)} vertices enclose no area", source=src,
                field=f"{name}.d", line=el.sourceline,
            )
        if not _bench_mr_convex(pts):
            nonconvex.append(el.get("id") or f"line {el.sourceline}")
        obstacles.append(hull)
    xmin, ymin, xmax, ymax = (float(v) for v in shapely.total_bounds(obstacles))
    pad = MARGIN * float(scaling)
    return World(
        bounds=Bounds(xmin - pad, ymin - pad, xmax + pad, ymax + pad),
        obstacles=tuple(obstacles),
        source=src,
        format="bench-mr-svg",
        name=path.stem,
        metadata={
            "bench_mr_bounds": [xmin, ymin, xmax, ymax],
            "bounds_margin": pad,
            "scaling": float(scaling),
            "nonconvex_paths": nonconvex,
            "vertices": total,
        },
    )
