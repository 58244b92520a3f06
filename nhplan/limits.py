"""Bounds on the size of input files, so hostile or broken input fails fast with a clear error.

Every reader (maps, images, scenario files, vehicle YAML) checks these limits and refuses
anything beyond them with an :class:`~nhplan.errors.InputError` that names the limit and how
to raise it.  Give your own with ``load_world(path, limits=Limits(max_grid_cells=10**8))``, or
set an environment variable (``NHPLAN_MAX_GRID_CELLS=100000000``) to change the defaults of
every call that passes no ``limits``, the command line included.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass

from nhplan.errors import InputError

__all__ = ["ENV_PREFIX", "Limits", "limit_error"]

#: Environment variables ``NHPLAN_<FIELD IN CAPITALS>`` override the defaults.
ENV_PREFIX = "NHPLAN_"


@dataclass(frozen=True)
class Limits:
    """The largest input the readers accept (all positive whole numbers).

    A reader given no ``limits`` uses :meth:`from_env`: these defaults, each overridden by
    its ``NHPLAN_<NAME>`` environment variable.

    Attributes
    ----------
    max_file_bytes
        Size of any map, image or scenario file: 100 MB.
    max_yaml_bytes
        Size of a YAML file (world, ROS map, vehicle): 2 MB.  PyYAML parses about 0.1 MB/s on
        a busy 2-core machine, so this bounds the parse to about 20 s (shipped worlds are 2 kB).
    max_yaml_depth
        Nesting depth of YAML collections: 50 (a world needs 5).
    max_yaml_nodes
        YAML nodes counted with every alias expanded: 1,000,000.  This refuses "billion laughs"
        documents (aliases of aliases that expand exponentially) before anything is built.
    max_xml_bytes
        Size of an XML file (CommonRoad scenario, Bench-MR SVG world): 10 MB.  commonroad-io
        builds Python objects for every lanelet and trajectory state: 0.8 to 2.4 s per MB
        measured here (a 5.9 MB file of 302 dynamic obstacles, load average 8 to 9 on 2
        cores; ``benchmarks/readers.py``), so this bounds a read to about 8 to 25 s.
        Document type declarations (``<!DOCTYPE``, where XML entities live) are refused
        outright, whatever the size: entity expansion ("billion laughs") and external
        entities are never needed.
    max_grid_cells
        Pixels of an occupancy image, cells of a MovingAI map: 25,000,000 (5000 x 5000).
        Pillow's own decompression-bomb limit (``PIL.Image.MAX_IMAGE_PIXELS``, about 89 M
        pixels) applies on top of this one.
    max_obstacles
        Obstacles of one world (YAML items, TPCAP polygons, SVG paths, merged rectangles of a
        grid; in a CommonRoad file every static, dynamic and environment obstacle): 200,000.
    max_vertices
        Polygon vertices of one world, summed over its obstacles (in a CommonRoad file every
        ``<point>``, lanelet boundaries included): 1,000,000.
    max_coordinate
        Magnitude of any number in a map or vehicle file, and of the extent of a grid, in
        metres (radians for angles): 1,000,000,000 (1e9; UTM coordinates are below 1e7).
        Beyond it, float arithmetic in collision checking loses its precision.

    Examples
    --------
    >>> Limits().max_grid_cells
    25000000
    >>> big = Limits(max_grid_cells=10**8)
    >>> big.max_grid_cells, big.max_obstacles
    (100000000, 200000)
    >>> Limits(max_obstacles=0)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'Limits.max_obstacles': must be a positive whole number,
    got 0
    """

    max_file_bytes: int = 100_000_000
    max_yaml_bytes: int = 2_000_000
    max_yaml_depth: int = 50
    max_yaml_nodes: int = 1_000_000
    max_xml_bytes: int = 10_000_000
    max_grid_cells: int = 25_000_000
    max_obstacles: int = 200_000
    max_vertices: int = 1_000_000
    max_coordinate: int = 1_000_000_000

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
                raise InputError(
                    f"must be a positive whole number, got {value!r}", field=f"Limits.{f.name}"
                )

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None) -> Limits:
        """The defaults, each overridden by its environment variable ``NHPLAN_<NAME>`` if set.

        ``environ`` stands for ``os.environ`` (the default); ``_`` may group digits.

        Examples
        --------
        >>> Limits.from_env({"NHPLAN_MAX_GRID_CELLS": "100_000_000"}).max_grid_cells
        100000000
        >>> Limits.from_env({}) == Limits()
        True
        >>> Limits.from_env({"NHPLAN_MAX_GRID_CELLS": "lots"})
        Traceback (most recent call last):
        ...
        nhplan.errors.InputError: environment: field 'NHPLAN_MAX_GRID_CELLS': must be a positive
        whole number, got 'lots'
        """
        env = os.environ if environ is None else environ
        values: dict[str, int] = {}
        for f in dataclasses.fields(cls):
            var = ENV_PREFIX + f.name.upper()
            text = env.get(var)
            if text is None or not text.strip():
                continue
            try:
                value = int(text.strip().replace("_", ""))
            except ValueError:
                value = 0
            if value <= 0:
                raise InputError(
                    f"must be a positive whole number, got {text!r}",
                    source="environment",
                    field=var,
                )
            values[f.name] = value
        return cls(**values)


def resolve(limits: Limits | None) -> Limits:
    """``limits``, or the defaults with the environment's overrides when ``None``."""
    if limits is None:
        return Limits.from_env()
    if not isinstance(limits, Limits):
        raise InputError(
            f"must be an nhplan.world.Limits, got {type(limits).__name__}", field="limits"
        )
    return limits


def limit_error(
    what: str,
    value: float,
    name: str,
    limits: Limits,
    *,
    source: str | None,
    field: str | None = None,
    line: int | None = None,
    error: type[InputError] = InputError,
) -> InputError:
    """The error for ``value`` (of ``what``) above the limit ``name``: says how to raise it.

    The error is returned, for the caller to raise; ``error`` is its class.

    Examples
    --------
    >>> from nhplan.errors import MapFormatError
    >>> err = limit_error("obstacle count", 300_000, "max_obstacles", Limits(),
    ...                   source="w.yaml", field="obstacles", line=4, error=MapFormatError)
    >>> type(err).__name__
    'MapFormatError'
    >>> print(err)
    w.yaml:4: field 'obstacles': obstacle count 300,000 is over the limit max_obstacles = 200,000
    (raise it with Limits(max_obstacles=...) or the environment variable NHPLAN_MAX_OBSTACLES)
    """
    limit = getattr(limits, name)
    shown = f"{value:,}" if isinstance(value, int) else f"{value:g}"
    return error(
        f"{what} {shown} is over the limit {name} = {limit:,} (raise it with "
        f"Limits({name}=...) or the environment variable {ENV_PREFIX}{name.upper()})",
        source=source,
        field=field,
        line=line,
    )
