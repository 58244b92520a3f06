"""Pictures and animations of tracked drives: reference against driven path, errors over time.

Matplotlib is reached only through :mod:`nhplan.render.mpl`.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from nhplan.render.mpl import (
    COLORS,
    Vehicle,
    _footprint_polygons,
    draw_background,
    draw_footprints,
    draw_polyline,
    finish_picture,
    legend_handle,
    new_axes,
    new_track_figure,
    save_animation,
)
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.render.mpl import Axes
    from nhplan.tracking import TrackingResult

__all__ = ["animate_drive", "draw_tracking"]

DRIVEN = "#d62728"


def _reference(ax: Axes, states: np.ndarray, directions: np.ndarray) -> None:
    """The reference path, blue forward and orange in reverse."""
    d = np.asarray(directions)
    cuts = [0, *(np.flatnonzero(np.diff(d) != 0) + 1).tolist(), len(states) - 1]
    for a, b in itertools.pairwise(cuts):
        color = COLORS["forward"] if d[a] > 0 else COLORS["reverse"]
        draw_polyline(states[a : b + 1, :2], ax, color=color, lw=1.2, zorder=4)


def draw_tracking(result: TrackingResult, world: World | None, vehicle: Vehicle,
                  title: str = "") -> Axes:
    """The map with the reference and the driven path, and both errors over time.

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan import Trajectory, load_world
    >>> from nhplan.tracking import make_controller, simulate
    >>> world = load_world("maps/open_field.yaml")
    >>> path = Trajectory.of([[5 + x, 10, 0] for x in np.linspace(0, 6, 121)])
    >>> r = simulate(path, world.vehicle, make_controller("lqr"))
    >>> ax = draw_tracking(r, world, world.vehicle, "lqr")
    >>> len(ax.figure.axes)
    3
    """
    ref = result.profile.trajectory
    top, mid, low, handles = track_figure(world, ref.states, result.states)
    _reference(top, ref.states, ref.directions)
    draw_polyline(result.states[:, :2], top, color=DRIVEN, lw=1.0, zorder=5)
    draw_footprints(vehicle, result.states[-1:], top, color=DRIVEN, lw=1.0)
    handles += [*reference_handles(), legend_handle("driven", DRIVEN)]
    m = result.metrics
    text = title or result.controller
    text += (f": RMS {m['rms_cross_track']:.3f} m, max {m['max_cross_track']:.3f} m, "
             f"final {m['final_position_error']:.3f} m / "
             f"{math.degrees(m['final_heading_error']):.1f} deg")
    if m.get("contact"):
        text += ", CONTACT"
    finish_track_map(top, world, vehicle, ref.states, text, handles)
    mid.plot(result.times, result.cross_track, color=DRIVEN, lw=1.0)
    low.plot(result.times, np.degrees(result.heading_error), color=DRIVEN, lw=1.0)
    label_error_axes(mid, low, "heading (deg)")
    return top


def track_figure(world: World | None, *points: np.ndarray) -> tuple[Axes, Axes, Axes, list[Any]]:
    """The map, cross-track and lower axes of a drive's picture, with the world drawn (or the
    frame around ``points``, rows ``(x, y, ...)``), and the world's legend handles."""
    if world is not None:
        top, mid, low = new_track_figure(world.bounds)
        top, handles = draw_background(world, top)
        return top, mid, low, handles
    top, mid, low = new_track_figure(_bounds_of(*points))
    top.set_aspect("equal")
    return top, mid, low, []


def reference_handles() -> list[Any]:
    """Legend handles of the reference by gear."""
    return [legend_handle("reference forward", COLORS["forward"]),
            legend_handle("reference reverse", COLORS["reverse"])]


def finish_track_map(top: Axes, world: World | None, vehicle: Vehicle, reference: np.ndarray,
                     text: str, handles: list[Any]) -> None:
    """Title and legend of the map (with the world: its start and goal poses of ``reference``
    marked as every picture marks them)."""
    if world is not None:
        from nhplan.geometry import Pose

        s0, s1 = reference[0], reference[-1]
        finish_picture(top, world, vehicle, Pose(*s0[:3]), Pose(*s1[:3]), text, handles)
    else:
        top.set_title(text, loc="left", fontsize="medium")
        top.legend(handles=handles, loc="best", fontsize="small")


def label_error_axes(mid: Axes, low: Axes, low_label: str) -> None:
    """The cross-track axes' and the lower axes' labels and zero lines."""
    mid.set_ylabel("cross-track (m)")
    mid.axhline(0.0, color="#888888", lw=0.6)
    low.set_ylabel(low_label)
    low.set_xlabel("time (s)")
    low.axhline(0.0, color="#888888", lw=0.6)


def _bounds_of(*arrays: np.ndarray) -> Any:
    from nhplan.world import Bounds

    pts = np.concatenate([np.asarray(a)[:, :2] for a in arrays])
    lo, hi = pts.min(axis=0) - 3.0, pts.max(axis=0) + 3.0
    return Bounds(float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def animate_drive(
    reference: ArrayLike,
    directions: ArrayLike,
    vehicle: Vehicle,
    states: ArrayLike,
    times: ArrayLike,
    path: str | os.PathLike[str],
    *,
    world: World | None = None,
    fps: int = 10,
    max_frames: int = 150,
    progress: Callable[[int, int], None] | None = None,
    title: str = "",
) -> Path:
    """Animate the vehicle (every body) driving ``states`` at ``times`` over the reference.

    Time is resampled to ``fps`` frames per second, played faster when that would make more
    than ``max_frames`` frames.  GIF or MP4 by extension
    (:func:`~nhplan.render.mpl.save_animation`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from nhplan import vehicle
    >>> xs = np.linspace(0, 4, 41)
    >>> st = np.stack([xs, np.zeros(41), np.zeros(41)], 1)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = animate_drive(st, np.ones(41), vehicle("car"), st, xs, pathlib.Path(tmp, "a.gif"),
    ...                         max_frames=5)
    ...     out.read_bytes()[:3]
    b'GIF'
    """
    ref = np.asarray(reference, dtype=float)
    st = np.asarray(states, dtype=float)
    t = np.asarray(times, dtype=float)
    if world is not None:
        ax = new_axes(world.bounds)
        ax, _ = draw_background(world, ax)
    else:
        ax = new_axes(_bounds_of(ref, st))
        ax.set_aspect("equal")
        b = _bounds_of(ref, st)
        ax.set_xlim(b.xmin, b.xmax)
        ax.set_ylim(b.ymin, b.ymax)
    _reference(ax, ref, np.asarray(directions))
    if ref.shape[1] > 3:  # a car with trailers: every trailer axle's reference path too
        poses = np.asarray(vehicle.body_poses(ref))
        for b in range(1, poses.shape[1]):
            _reference(ax, poses[:, b], np.asarray(directions))
    duration = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    n = max(2, min(max_frames, int(duration * fps) + 1))
    frame_t = np.linspace(float(t[0]), float(t[-1]) if len(t) else 0.0, n)
    idx = np.clip(np.searchsorted(t, frame_t, side="right") - 1, 0, len(st) - 1)
    draw_footprints(vehicle, st[:1], ax, color=DRIVEN, fill=True, alpha=0.5, lw=1.0, zorder=6)
    bodies: Any = ax.collections[-1]   # the PolyCollection draw_footprints added
    (trail,) = ax.plot([], [], color=DRIVEN, lw=1.0, zorder=5)
    label = ax.set_title(title, loc="left", fontsize="medium")

    def update(i: int) -> None:
        j = int(idx[i])
        bodies.set_verts(list(_footprint_polygons(vehicle, st[j : j + 1])))
        trail.set_data(st[: j + 1, 0], st[: j + 1, 1])
        label.set_text(f"{title}  t = {frame_t[i]:.1f} s".strip())

    return save_animation(ax, update, n, path, fps=fps, progress=progress)
