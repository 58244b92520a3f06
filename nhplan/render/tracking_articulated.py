"""The picture of a tracked drive of a car with trailers: every body's reference and driven
path over the map, the tractor's and the last trailer's cross-track errors and the hitch
angles over time.

Matplotlib is reached only through :mod:`nhplan.render.mpl`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from nhplan.render.mpl import draw_footprints, draw_polyline, legend_handle
from nhplan.render.tracking import (
    DRIVEN,
    _reference,
    finish_track_map,
    label_error_axes,
    reference_handles,
    track_figure,
)
from nhplan.vehicles import CarWithTrailers
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.render.mpl import Axes
    from nhplan.tracking.articulated_sim import ArticulatedTrackingResult

__all__ = ["draw_articulated_tracking"]

#: Driven paths of the trailers (the tractor's is :data:`~nhplan.render.tracking.DRIVEN`).
TRAILER_DRIVEN = ("#9467bd", "#8c564b", "#e377c2")


def draw_articulated_tracking(result: ArticulatedTrackingResult, world: World | None,
                              vehicle: CarWithTrailers, title: str = "") -> Axes:
    """The map with every body's reference (thin, by gear) and driven path (the tractor's rear
    axle red, each trailer's axle its own colour), the final pose's bodies, and below the
    cross-track errors of the tractor and the last trailer and the hitch angles over time.

    Examples
    --------
    >>> from nhplan import Trajectory
    >>> from nhplan.vehicles import vehicle
    >>> from nhplan.tracking.articulated_sim import simulate_articulated
    >>> truck = vehicle("truck-trailer")
    >>> path = Trajectory.of(truck.in_line([[x, 0, 0] for x in np.linspace(0, 8, 161)]))
    >>> r = simulate_articulated(path, truck, "lqr")
    >>> ax = draw_articulated_tracking(r, None, truck)
    >>> len(ax.figure.axes), len(ax.lines) >= 4
    (3, True)
    """
    ref = result.profile.trajectory
    ref_poses = np.asarray(vehicle.body_poses(ref.states))
    driven = np.asarray(vehicle.body_poses(result.states))
    top, mid, low, handles = track_figure(world, ref_poses.reshape(-1, 3),
                                          driven.reshape(-1, 3))
    for b in range(ref_poses.shape[1]):
        _reference(top, ref_poses[:, b], ref.directions)
    draw_polyline(driven[:, 0, :2], top, color=DRIVEN, lw=1.0, zorder=5)
    for b in range(1, driven.shape[1]):
        color = TRAILER_DRIVEN[(b - 1) % len(TRAILER_DRIVEN)]
        draw_polyline(driven[:, b, :2], top, color=color, lw=1.0, zorder=5)
    draw_footprints(vehicle, result.states[-1:], top, color=DRIVEN, lw=1.0)
    handles += [*reference_handles(), legend_handle("driven: tractor", DRIVEN)]
    handles += [legend_handle(f"driven: trailer {b}", TRAILER_DRIVEN[(b - 1) % 3])
                for b in range(1, driven.shape[1])]
    m = result.metrics
    text = title or result.controller
    text += (f": RMS {m['rms_cross_track']:.3f} m (last trailer "
             f"{m['rms_cross_track_last']:.3f} m), final {m['final_position_error']:.3f} m / "
             f"{math.degrees(m['final_heading_error']):.1f} deg")
    if m.get("contact"):
        text += ", CONTACT"
    if m.get("jackknife"):
        text += ", JACKKNIFE"
    finish_track_map(top, world, vehicle, ref.states, text, handles)
    mid.plot(result.times, result.cross_track, color=DRIVEN, lw=1.0, label="tractor")
    mid.plot(result.times, result.cross_track_last, color=TRAILER_DRIVEN[0], lw=1.0,
             label="last trailer")
    for i in range(result.hitch_angles.shape[1]):
        low.plot(result.times, np.degrees(result.hitch_angles[:, i]),
                 color=TRAILER_DRIVEN[i % 3], lw=1.0, label=f"hitch {i + 1}")
    label_error_axes(mid, low, "hitch angle (deg)")
    mid.legend(loc="best", fontsize="small")
    low.legend(loc="best", fontsize="small")
    return top
