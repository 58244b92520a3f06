"""MovingAI grid benchmark files: ``.map`` grids and ``.scen`` problem lists.

``.map``: a header ``type octile`` / ``height H`` / ``width W`` / ``map`` and then ``H`` rows of
``W`` characters; ``.`` and ``G`` are free, every other character is blocked; row 0 is the top.
Each cell is a ``cell_size`` square (default 1 m); the map spans ``[0, W*cell] x [0, H*cell]``.

``.scen``: ``version 1`` then tab-separated ``bucket map W H sx sy gx gy optimal_length`` lines;
the map path is relative to the ``.scen``'s folder.  Cell ``(x, y)`` (``x`` = column, ``y`` = row
from the top) becomes the point ``((x + 0.5) * cell, (H - y - 0.5) * cell)``.  The files give no
heading: start and goal both face from the start towards the goal (yaw 0 if they coincide).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from nhplan.errors import InputError, MapFormatError
from nhplan.geometry import Pose
from nhplan.limits import Limits, limit_error, resolve
from nhplan.world.io._common import read_text
from nhplan.world.io.cells import grid_to_boxes
from nhplan.world.io.scenario import Scenario
from nhplan.world.model import Bounds, OccupancyGrid, World

__all__ = ["FREE_CHARS", "read_movingai_map", "read_movingai_scen"]

FREE_CHARS = ".G"


def _header_int(src: str, lineno: int, line: str, key: str) -> int:
    parts = line.split()
    if len(parts) != 2 or parts[0].lower() != key:
        raise MapFormatError(
            f"expected '{key} <number>', got {line.strip()[:40]!r}",
            source=src,
            line=lineno,
            field=key,
        )
    try:
        value = int(parts[1])
    except ValueError:
        raise MapFormatError(
            f"must be a whole number, got {parts[1]!r}", source=src, line=lineno, field=key
        ) from None
    if value <= 0:
        raise MapFormatError(f"must be > 0, got {value}", source=src, line=lineno, field=key)
    return value


def _check_cell(cell_size: float, src: str) -> float:
    if isinstance(cell_size, bool) or not isinstance(cell_size, (int, float)):
        raise InputError(f"must be a number, got {cell_size!r}", source=src, field="cell_size")
    if not (math.isfinite(cell_size) and cell_size > 0):
        raise InputError(f"must be > 0 and finite, got {cell_size}", source=src, field="cell_size")
    return float(cell_size)


def read_movingai_map(
    path: Path, *, cell_size: float = 1.0, limits: Limits | None = None
) -> World:
    """Read a MovingAI ``.map`` file.

    Parameters
    ----------
    path
        The file.
    cell_size
        Side of a cell in metres.
    limits
        The largest input accepted (default :class:`~nhplan.limits.Limits`).

    Raises
    ------
    MapFormatError
        A bad header, or a grid whose rows or row lengths do not match ``height``/``width``.

    Examples
    --------
    >>> world = read_movingai_map(Path("data/maps/movingai/Kei18-pypibt/random-32-32-10.map"))
    >>> world.name, world.format, world.bounds
    ('random-32-32-10', 'movingai', Bounds(xmin=0.0, ymin=0.0, xmax=32.0, ymax=32.0))
    >>> world.grid.occupied.shape, world.metadata["occupied_cells"], len(world.obstacles)
    ((32, 32), 102, 81)

    ``cell_size`` scales the map; the cell count is checked against ``limits`` from the header:

    >>> path = Path("data/maps/movingai/Kei18-pypibt/random-32-32-10.map")
    >>> read_movingai_map(path, cell_size=0.5).bounds
    Bounds(xmin=0.0, ymin=0.0, xmax=16.0, ymax=16.0)
    >>> read_movingai_map(path, limits=Limits(max_grid_cells=1000))
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: data/maps/movingai/Kei18-pypibt/random-32-32-10.map:3:
    field 'width': map size 32 x 32: cell count 1,024 is over the limit max_grid_cells = 1,000
    (raise it with Limits(max_grid_cells=...) or the environment variable NHPLAN_MAX_GRID_CELLS)
    """
    lim = resolve(limits)
    src = str(path)
    cell_size = _check_cell(cell_size, src)
    lines = read_text(path, lim).splitlines()
    if len(lines) < 4:
        raise MapFormatError(
            "too short for a MovingAI map (needs type, height, width, map lines)", source=src
        )
    first = lines[0].split()
    if len(first) != 2 or first[0].lower() != "type":
        raise MapFormatError(
            f"expected 'type octile', got {lines[0].strip()[:40]!r}",
            source=src,
            line=1,
            field="type",
        )
    height = _header_int(src, 2, lines[1], "height")
    width = _header_int(src, 3, lines[2], "width")
    if width * height > lim.max_grid_cells:
        raise limit_error(
            f"map size {width} x {height}: cell count",
            width * height,
            "max_grid_cells",
            lim,
            source=src,
            field="width",
            line=3,
            error=MapFormatError,
        )
    if max(width, height) * cell_size > lim.max_coordinate:
        raise limit_error(
            "map extent (cells x cell_size, metres)", max(width, height) * cell_size,
            "max_coordinate", lim, source=src, field="cell_size", error=MapFormatError,
        )
    if lines[3].strip().lower() != "map":
        raise MapFormatError(
            f"expected 'map', got {lines[3].strip()[:40]!r}", source=src, line=4, field="map"
        )
    rows = [r.rstrip() for r in lines[4:]]
    while rows and not rows[-1]:
        rows.pop()
    if len(rows) != height:
        raise MapFormatError(
            f"header says height {height} but the grid has {len(rows)} rows",
            source=src,
            line=2,
            field="height",
        )
    for i, row in enumerate(rows):
        if len(row) != width:
            raise MapFormatError(
                f"header says width {width} but grid row {i} has {len(row)} characters",
                source=src,
                line=5 + i,
                field="width",
            )
    chars = np.frombuffer("".join(rows).encode("utf-8", "replace"), dtype=np.uint8)
    if chars.size != width * height:  # a non-ASCII character somewhere
        raise MapFormatError("grid contains non-ASCII characters", source=src, field="map")
    top_down = chars.reshape(height, width)
    free = np.isin(top_down, np.frombuffer(FREE_CHARS.encode(), dtype=np.uint8))
    grid = OccupancyGrid(np.ascontiguousarray(np.flipud(~free)), float(cell_size), (0.0, 0.0))
    return World(
        bounds=Bounds(0.0, 0.0, width * cell_size, height * cell_size),
        obstacles=grid_to_boxes(grid, limits=lim, source=src),
        grid=grid,
        source=src,
        format="movingai",
        name=path.name.removesuffix(".map"),
        metadata={
            "type": first[1],
            "width": width,
            "height": height,
            "cell_size": float(cell_size),
            "occupied_cells": int((~free).sum()),
        },
    )


def cell_center(col: int, row: int, height: int, cell_size: float) -> tuple[float, float]:
    """Metres of the centre of MovingAI cell ``(col, row)`` (row counted from the top)."""
    return ((col + 0.5) * cell_size, (height - row - 0.5) * cell_size)


def read_movingai_scen(
    path: Path, *, cell_size: float = 1.0, limits: Limits | None = None
) -> list[Scenario]:
    """Read a MovingAI ``.scen`` file and the maps it names.

    Raises
    ------
    MapFormatError
        A bad version line, a line without 9 tab-separated fields, a missing or invalid map
        (named after the line's ``map`` field: ``x.scen:2: field 'map' (a.map:3, ...): ...``),
        a size that does not match the map, or a cell outside the map.

    Examples
    --------
    >>> path = Path("data/maps/movingai/Kei18-pypibt/random-32-32-10-random-1.scen")
    >>> problems = read_movingai_scen(path)
    >>> len(problems), problems[0].bucket, problems[0].optimal_length
    (461, 3, 13.65685425)
    >>> first = problems[0].world
    >>> first.name, first.start.x, first.start.y, first.goal.x, first.goal.y
    ('random-32-32-10', 11.5, 25.5, 7.5, 13.5)

    Start and goal face from the start towards the goal; the map is read once for all lines:

    >>> round(first.start.yaw, 4) == round(first.goal.yaw, 4) == -1.8925
    True
    >>> problems[1].world.grid is first.grid
    True

    An error in the map is reported from the ``.scen`` line that names it:

    >>> read_movingai_scen(path, limits=Limits(max_grid_cells=1000))
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: data/maps/movingai/Kei18-pypibt/random-32-32-10-random-1.scen:2:
    field 'map' (data/maps/movingai/Kei18-pypibt/random-32-32-10.map:3, field 'width'): map size
    32 x 32: cell count 1,024 is over the limit max_grid_cells = 1,000 (raise it with
    Limits(max_grid_cells=...) or the environment variable NHPLAN_MAX_GRID_CELLS)
    """
    lim = resolve(limits)
    src = str(path)
    cell_size = _check_cell(cell_size, src)
    lines = read_text(path, lim).splitlines()
    head = lines[0].split()
    if len(head) != 2 or head[0].lower() != "version":
        raise MapFormatError(
            f"expected 'version 1', got {lines[0].strip()[:40]!r}",
            source=src,
            line=1,
            field="version",
        )
    maps: dict[str, World] = {}
    out: list[Scenario] = []
    for lineno, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        parts = line.split("\t")
        if len(parts) != 9:
            parts = line.split()
        if len(parts) != 9:
            raise MapFormatError(
                "expected 9 tab-separated fields (bucket map W H sx sy gx gy optimal_length), "
                f"got {len(parts)}",
                source=src,
                line=lineno,
            )
        names = ("bucket", "map", "width", "height", "sx", "sy", "gx", "gy", "optimal_length")
        ints: dict[str, int] = {}
        for key, raw in zip(names, parts, strict=True):
            if key in ("map", "optimal_length"):
                continue
            try:
                ints[key] = int(raw)
            except ValueError:
                raise MapFormatError(
                    f"must be a whole number, got {raw.strip()!r}",
                    source=src,
                    line=lineno,
                    field=key,
                ) from None
        try:
            optimal = float(parts[8])
        except ValueError:
            raise MapFormatError(
                f"must be a number, got {parts[8].strip()!r}",
                source=src,
                line=lineno,
                field="optimal_length",
            ) from None
        if not math.isfinite(optimal) or optimal < 0:
            raise MapFormatError(
                f"must be a finite number >= 0, got {optimal}",
                source=src,
                line=lineno,
                field="optimal_length",
            )
        map_name = parts[1].strip()
        if map_name not in maps:
            if not map_name or "\x00" in map_name:
                raise MapFormatError(
                    f"must be a map file name, got {map_name!r}"[:80],
                    source=src,
                    line=lineno,
                    field="map",
                )
            map_path = path.parent / map_name
            try:
                found = map_path.is_file()
            except OSError:
                found = False
            if not found:
                raise MapFormatError(
                    f"map file not found: {map_path}", source=src, line=lineno, field="map"
                )
            try:
                maps[map_name] = read_movingai_map(map_path, cell_size=cell_size, limits=lim)
            except InputError as err:  # this line's field names the map, the map the problem
                raise err.referenced_from(src, "map", lineno) from None
        world = maps[map_name]
        w, h = int(world.metadata["width"]), int(world.metadata["height"])  # type: ignore[call-overload]
        if (ints["width"], ints["height"]) != (w, h):
            raise MapFormatError(
                f"says the map is {ints['width']} x {ints['height']} but {map_name} is {w} x {h}",
                source=src,
                line=lineno,
                field="width",
            )
        for cx, cy in (("sx", "sy"), ("gx", "gy")):
            if not (0 <= ints[cx] < w and 0 <= ints[cy] < h):
                raise MapFormatError(
                    f"cell ({ints[cx]}, {ints[cy]}) is outside the {w} x {h} map",
                    source=src,
                    line=lineno,
                    field=cx,
                )
        sx, sy = cell_center(ints["sx"], ints["sy"], h, cell_size)
        gx, gy = cell_center(ints["gx"], ints["gy"], h, cell_size)
        yaw = math.atan2(gy - sy, gx - sx) if (gx, gy) != (sx, sy) else 0.0
        out.append(
            Scenario(
                world=world.with_problem(Pose(sx, sy, yaw), Pose(gx, gy, yaw)),
                index=len(out),
                bucket=ints["bucket"],
                optimal_length=optimal * cell_size,
                source=src,
            )
        )
    if not out:
        raise MapFormatError("no problems in the scenario file", source=src)
    return out
