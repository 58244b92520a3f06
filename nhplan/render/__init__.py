"""Pictures of worlds, footprints, search trees and planned paths (matplotlib).

``draw_world(world, vehicle=None, ax=None)``, ``draw_result(result, ax=None, tree=False)`` and
``save_figure(fig, path)`` (PNG or SVG by extension, written atomically) are re-exported here
and imported on first use, so ``import nhplan.render`` (and ``import nhplan``) does not load
matplotlib.  Only :mod:`nhplan.render.mpl` imports matplotlib.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from nhplan.render.files import atomic_write, atomic_write_bytes, atomic_write_text

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.render.mpl import (
        COLORS,
        draw_footprints,
        draw_obstacles,
        draw_pose,
        image_format,
        new_axes,
        save_figure,
    )
    from nhplan.render.pictures import draw_result, draw_world
    from nhplan.render.tracking import animate_drive, draw_tracking

_LAZY = {
    "COLORS": "nhplan.render.mpl",
    "draw_footprints": "nhplan.render.mpl",
    "draw_obstacles": "nhplan.render.mpl",
    "draw_pose": "nhplan.render.mpl",
    "image_format": "nhplan.render.mpl",
    "new_axes": "nhplan.render.mpl",
    "save_figure": "nhplan.render.mpl",
    "draw_result": "nhplan.render.pictures",
    "draw_world": "nhplan.render.pictures",
    "animate_drive": "nhplan.render.tracking",
    "draw_tracking": "nhplan.render.tracking",
}

__all__ = [
    "COLORS",
    "animate_drive",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "draw_footprints",
    "draw_obstacles",
    "draw_pose",
    "draw_result",
    "draw_tracking",
    "draw_world",
    "image_format",
    "new_axes",
    "save_figure",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'nhplan.render' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
