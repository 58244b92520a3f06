"""``nhplan track`` for a path of a car with trailers (pure-pursuit, lqr or mpc)."""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Any

from nhplan_cli.common import CMDLINE
from nhplan_cli.track import contact_word, write_drive

from nhplan.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.render.mpl import Axes

__all__ = ["run_articulated"]


def run_articulated(args: argparse.Namespace, given: Any, world: Any, map_path: str | None,
                    config: Any) -> int:
    """Drive ``given`` (a :class:`~nhplan.tracking.files.TrackInput` of a car with trailers)
    and report as ``nhplan track`` does; exit 0 completed without contact or jackknife."""
    from nhplan.tracking.articulated_control import make_articulated_controller
    from nhplan.tracking.articulated_sim import simulate_articulated

    try:
        controller = make_articulated_controller(args.controller)
    except InputError as err:
        raise InputError(err.message, source=CMDLINE, field="--controller") from None
    if args.model != "kinematic":
        raise InputError("a car with trailers is simulated with the kinematic model only",
                         source=CMDLINE, field="--model")
    vehicle = given.vehicle
    result = simulate_articulated(given.path, vehicle, controller, config, world=world)
    m = result.metrics
    contact = contact_word(m)
    print(
        f"{result.controller}: RMS cross-track tractor {m['rms_cross_track']:.3f} m, last "
        f"trailer {m['rms_cross_track_last']:.3f} m, max {m['max_cross_track']:.3f} / "
        f"{m['max_cross_track_last']:.3f} m, max hitch angle "
        f"{math.degrees(m['max_hitch_angle']):.1f} deg, final {m['final_position_error']:.3f} m"
        f" / {math.degrees(m['final_heading_error']):.2f} deg (trailers "
        f"{math.degrees(m['final_trailer_heading_error']):.2f} deg), {m['time']:.1f} s "
        f"(profile {m['profile_time']:.1f} s), {contact}"
        + ("" if m["completed"] else f", {m['status'].upper()}")
    )

    def draw() -> Axes:
        from nhplan.render.tracking_articulated import draw_articulated_tracking

        return draw_articulated_tracking(result, world, vehicle)

    write_drive(args, map_path, vehicle, result, draw)
    return 0 if m["completed"] and not m["contact"] else 1
