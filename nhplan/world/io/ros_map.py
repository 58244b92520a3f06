"""ROS ``map_server`` maps: a YAML file (``image``, ``resolution``, ``origin``, ...) + PGM/PNG.

Interpretation follows map_server: the gray level of a pixel (the mean of its colour channels)
gives ``p = (255 - gray) / 255`` (``gray / 255`` with ``negate``); ``p > occupied_thresh`` is
occupied, ``p < free_thresh`` is free, anything between is unknown.  ``mode``:

* ``trinary`` (default): as above.
* ``scale``: as above, and a pixel with alpha < 255 is unknown.  Cells whose ``p`` lies between
  the thresholds (map_server gives them a scaled probability) count as unknown.
* ``raw``: the pixel value ``v`` is the occupancy in percent; ``v > 100`` is unknown, otherwise
  ``v / 100`` is compared with the thresholds as above.

Occupied *and* unknown cells are obstacles.  The image's top row is the highest y; the
:class:`~nhplan.world.OccupancyGrid` is flipped so that its row 0 is the lowest y.  16-bit images
are scaled to the 8-bit gray range.  ``origin`` is the lower-left pixel's corner; its yaw is
**ignored** (as most ROS consumers, e.g. costmap_2d, do) and a non-zero yaw is recorded in
``World.metadata["notes"]``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from struct import error as struct_error
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nhplan.errors import InputError, MapFormatError
from nhplan.limits import Limits, limit_error, resolve
from nhplan.world.io._common import YamlDoc, check_number, describe, read_bytes, read_yaml
from nhplan.world.io.cells import grid_to_boxes
from nhplan.world.model import Bounds, OccupancyGrid, World

__all__ = ["MODES", "image_occupancy", "load_ros_image", "read_ros_map"]

MODES = ("trinary", "scale", "raw")
_KNOWN = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")


def read_ros_map(
    path: Path, doc: YamlDoc | None = None, *, limits: Limits | None = None
) -> World:
    """Read a ROS map_server YAML file and its image.

    Raises
    ------
    MapFormatError
        A missing or invalid field (with its line), or a missing, truncated or unreadable image
        (named after the YAML's ``image`` field: ``map.yaml:1: field 'image' (m.pgm): ...``).

    Examples
    --------
    >>> world = read_ros_map(Path("data/maps/ros/nav2/TenByTen.yaml"))
    >>> world.name, world.format, world.bounds
    ('TenByTen', 'ros', Bounds(xmin=0.0, ymin=0.0, xmax=10.0, ymax=10.0))
    >>> world.metadata["occupied_cells"], world.metadata["unknown_cells"], len(world.obstacles)
    (20, 2, 5)
    >>> world.metadata["image"]
    'data/maps/ros/nav2/TenByTen.pgm'

    A broken image is reported from the YAML's ``image`` field, the image named in brackets:

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     pgm = Path("data/maps/ros/nav2/TenByTen.pgm").read_bytes()
    ...     _ = Path(tmp, "cut.pgm").write_bytes(pgm[:80])
    ...     yaml_text = "image: cut.pgm\\nresolution: 0.05\\norigin: [0, 0, 0]\\n"
    ...     _ = Path(tmp, "map.yaml").write_text(yaml_text)
    ...     read_ros_map(Path(tmp, "map.yaml"))
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: .../map.yaml:1: field 'image' (.../cut.pgm): truncated image ...
    """
    lim = resolve(limits)
    if doc is None:
        doc = read_yaml(path, limits=lim)
    data = doc.data
    if not isinstance(data, Mapping):
        doc.fail(f"a ROS map YAML must be a mapping, got {describe(data)}")
    for key in ("image", "resolution", "origin"):
        if key not in data:
            doc.fail(f"missing required key '{key}'")
    image = data["image"]
    if not isinstance(image, str) or not image.strip():
        doc.fail(f"must be an image file name, got {describe(image)}", ("image",))
    resolution = doc.number(("resolution",))
    if resolution <= 0:
        doc.fail(f"must be > 0 (metres per pixel), got {resolution:g}", ("resolution",))
    origin = doc.numbers(("origin",), (2, 3), "[x, y, yaw]")
    negate_raw = data.get("negate", 0)
    if negate_raw not in (0, 1, True, False):
        doc.fail(f"must be 0 or 1, got {describe(negate_raw)}", ("negate",))
    occ = doc.number(("occupied_thresh",)) if "occupied_thresh" in data else 0.65
    free = doc.number(("free_thresh",)) if "free_thresh" in data else 0.196
    for key, val in (("occupied_thresh", occ), ("free_thresh", free)):
        if not 0.0 <= val <= 1.0:
            doc.fail(f"must be between 0 and 1, got {val:g}", (key,))
    if free > occ:
        doc.fail(f"free_thresh {free:g} is above occupied_thresh {occ:g}", ("free_thresh",))
    mode = data.get("mode", "trinary")
    if mode not in MODES:
        doc.fail(f"unknown mode {describe(mode)} (known: {', '.join(MODES)})", ("mode",))
    if "\x00" in image:
        doc.fail("must be an image file name, got text with a NUL character", ("image",))
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = path.parent / image_path
    try:
        world = load_ros_image(
            image_path,
            resolution,
            origin,
            negate=bool(negate_raw),
            occupied_thresh=occ,
            free_thresh=free,
            mode=mode,
            name=path.stem,
            limits=lim,
        )
    except InputError as err:
        if err.source == str(image_path) and err.message == "file not found":
            doc.fail(f"image file not found: {image_path}", ("image",))
        doc.fail_referenced(err, ("image",))
    extra = sorted(str(k) for k in data if k not in _KNOWN)
    meta = dict(world.metadata, yaml=str(path), image=str(image_path))
    if extra:
        meta["ignored_keys"] = extra
    return World(
        bounds=world.bounds,
        obstacles=world.obstacles,
        grid=world.grid,
        source=str(path),
        format="ros",
        name=path.stem,
        metadata=meta,
    )


def load_ros_image(
    image: str | Path,
    resolution: float,
    origin: Sequence[float] = (0.0, 0.0, 0.0),
    *,
    negate: bool = False,
    occupied_thresh: float = 0.65,
    free_thresh: float = 0.196,
    mode: str = "trinary",
    name: str | None = None,
    limits: Limits | None = None,
) -> World:
    """A world from an occupancy image with map_server parameters given directly.

    Parameters
    ----------
    image
        A PGM or PNG file (8- or 16-bit, gray, RGB, with or without alpha, palette).
    resolution
        Metres per pixel.
    origin
        ``(x, y[, yaw])`` of the lower-left pixel's corner; yaw is ignored (noted in metadata).
    negate, occupied_thresh, free_thresh, mode
        As in the map_server YAML.
    name
        The world's name (default: the image's stem).
    limits
        The largest input accepted (default :class:`~nhplan.limits.Limits`).

    Returns
    -------
    World
        Bounds = the image extent; ``grid`` and ``obstacles`` (merged rectangles of the
        occupied and unknown cells); ``metadata`` has ``occupied_cells``, ``unknown_cells``.

    Examples
    --------
    The 10 x 10 pixel nav2 test map at 5 cm per pixel, its lower-left corner at (100, -2):

    >>> world = load_ros_image("data/maps/ros/nav2/TenByTen.pgm", 0.05, (100.0, -2.0, 0.3))
    >>> world.name, world.format, world.bounds
    ('TenByTen', 'ros-image', Bounds(xmin=100.0, ymin=-2.0, xmax=100.5, ymax=-1.5))
    >>> world.metadata["notes"]
    ['origin yaw 0.3 rad ignored (map kept axis-aligned)']
    >>> load_ros_image("data/maps/ros/nav2/TenByTen.pgm", 0.05, mode="binary")
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: data/maps/ros/nav2/TenByTen.pgm: field 'mode': unknown mode
    'binary' (known: trinary, scale, raw)
    """
    lim = resolve(limits)
    path = Path(image)
    src = str(path)
    res = check_number(resolution, lambda m: _bad(m, "resolution", src))
    if res <= 0:
        raise InputError(f"must be > 0, got {res:g}", source=src, field="resolution")
    org = [check_number(v, lambda m: _bad(m, "origin", src)) for v in origin]
    if len(org) not in (2, 3):
        raise InputError("must be [x, y] or [x, y, yaw]", source=src, field="origin")
    if mode not in MODES:
        raise InputError(
            f"unknown mode {mode!r} (known: {', '.join(MODES)})", source=src, field="mode"
        )
    occupied, unknown = image_occupancy(
        path,
        negate=negate,
        occupied_thresh=occupied_thresh,
        free_thresh=free_thresh,
        mode=mode,
        limits=lim,
    )
    blocked = np.flipud(occupied | unknown)  # row 0 = lowest y
    grid = OccupancyGrid(
        np.ascontiguousarray(blocked), res, (org[0], org[1]),
        unknown=np.ascontiguousarray(np.flipud(unknown)) if unknown.any() else None,
    )
    ext = grid.extent
    reach = max(abs(ext.xmin), abs(ext.ymin), abs(ext.xmax), abs(ext.ymax))
    if not reach <= lim.max_coordinate:
        raise limit_error(
            "map extent (origin + resolution x pixels, magnitude)", reach, "max_coordinate",
            lim, source=src, field="resolution", error=MapFormatError,
        )
    notes: list[str] = []
    if len(org) == 3 and org[2] != 0.0:
        notes.append(f"origin yaw {org[2]:g} rad ignored (map kept axis-aligned)")
    meta: dict[str, object] = {
        "occupied_cells": int(occupied.sum()),
        "unknown_cells": int(unknown.sum()),
        "mode": mode,
    }
    if notes:
        meta["notes"] = notes
    return World(
        bounds=Bounds(ext.xmin, ext.ymin, ext.xmax, ext.ymax),
        obstacles=grid_to_boxes(grid, limits=lim, source=src),
        grid=grid,
        source=src,
        format="ros-image",
        name=name or path.stem,
        metadata=meta,
    )


def _bad(message: str, field: str, src: str) -> Any:
    raise InputError(message, source=src, field=field)


def image_occupancy(
    path: Path,
    *,
    negate: bool = False,
    occupied_thresh: float = 0.65,
    free_thresh: float = 0.196,
    mode: str = "trinary",
    limits: Limits | None = None,
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """``(occupied, unknown)`` boolean arrays in image orientation (row 0 = top row).

    Parameters are those of :func:`load_ros_image`; the image size is checked against
    ``limits.max_grid_cells`` from its header, before the pixels are decoded.

    Examples
    --------
    >>> occupied, unknown = image_occupancy(Path("data/maps/ros/nav2/TenByTen.pgm"))
    >>> occupied.shape, int(occupied.sum()), int(unknown.sum())
    ((10, 10), 20, 2)
    >>> [(int(r), int(c)) for r, c in zip(*unknown.nonzero())]
    [(5, 0), (5, 1)]

    ``negate`` reads light pixels as occupied: the 78 white pixels and the two light gray ones
    (179, ``p`` = 0.70) become occupied, the two dark gray ones (51, ``p`` = 0.20) unknown:

    >>> occupied, unknown = image_occupancy(Path("data/maps/ros/nav2/TenByTen.pgm"), negate=True)
    >>> int(occupied.sum()), [(int(r), int(c)) for r, c in zip(*unknown.nonzero())]
    (80, [(3, 4), (4, 4)])
    """
    values, alpha = _read_pixels(path, resolve(limits))
    if mode == "raw":
        unknown = values > 100
        p = values / 100.0
    else:
        p = values / 255.0 if negate else (255.0 - values) / 255.0
        unknown = np.zeros(values.shape, dtype=bool)
    occupied = (p > occupied_thresh) & ~unknown
    free = (p < free_thresh) & ~unknown
    unknown = ~(occupied | free)
    if mode == "scale" and alpha is not None:
        transparent = alpha < 1.0
        occupied &= ~transparent
        unknown |= transparent
    return occupied, unknown


def _read_pixels(
    path: Path, limits: Limits
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """Gray values in [0, 255] (mean of the colour channels; 16-bit scaled) and alpha in [0, 1]."""
    import warnings

    from PIL import Image, UnidentifiedImageError

    src = str(path)
    read_bytes(path, limits)  # missing / empty / too large file -> MapFormatError
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                width, height = im.size
                if width * height > limits.max_grid_cells:
                    raise limit_error(
                        f"image size {width} x {height}: pixel count",
                        width * height,
                        "max_grid_cells",
                        limits,
                        source=src,
                        error=MapFormatError,
                    )
                im.load()
                img = im.copy()
    except InputError:
        raise
    except UnidentifiedImageError:
        raise MapFormatError("not a readable image (unknown format)", source=src) from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as err:
        raise MapFormatError(
            f"image too large for Pillow's decompression-bomb check ({err}); raise "
            f"PIL.Image.MAX_IMAGE_PIXELS (now {Image.MAX_IMAGE_PIXELS}) to read it",
            source=src,
        ) from None
    except (OSError, ValueError, SyntaxError, EOFError, MemoryError, struct_error) as err:
        msg = str(err) or type(err).__name__
        if "truncated" in msg or isinstance(err, EOFError):
            raise MapFormatError(f"truncated image ({msg})", source=src) from None
        raise MapFormatError(f"cannot read image: {msg}", source=src) from None
    m = img.mode
    if m == "P":
        img = img.convert("RGBA" if "transparency" in img.info else "RGB")
        m = img.mode
    elif m in ("1", "CMYK", "YCbCr", "LAB", "HSV"):
        img = img.convert("L" if m == "1" else "RGB")
        m = img.mode
    elif m == "PA":
        img = img.convert("RGBA")
        m = "RGBA"
    arr = np.asarray(img)
    alpha: NDArray[np.float64] | None = None
    if m in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        values = arr.astype(np.float64) * (255.0 / 65535.0)
    elif m == "F":
        values = np.clip(arr.astype(np.float64), 0.0, 1.0) * 255.0
    elif m == "L":
        values = arr.astype(np.float64)
    elif m == "LA":
        values = arr[..., 0].astype(np.float64)
        alpha = arr[..., 1].astype(np.float64) / 255.0
    elif m in ("RGB", "RGBA", "RGBX"):
        values = arr[..., :3].astype(np.float64).sum(axis=2) / 3.0
        if m == "RGBA":
            alpha = arr[..., 3].astype(np.float64) / 255.0
    else:
        raise MapFormatError(f"unsupported image mode {m}", source=src)
    if values.ndim != 2 or values.size == 0:
        raise MapFormatError(f"image has no pixels (shape {values.shape})", source=src)
    return values, alpha
