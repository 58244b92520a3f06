"""The two pictures nhplan makes: a world with its problem, and a planning result over it.

Composed from the primitives of :mod:`nhplan.render.mpl` (this module does not import
matplotlib itself).
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from nhplan.geometry import Pose
from nhplan.render.mpl import (
    COLORS,
    Vehicle,
    draw_background,
    draw_footprints,
    draw_geometry,
    draw_lines,
    draw_markers,
    draw_obstacles,
    draw_polyline,
    finish_picture,
    legend,
    legend_handle,
    new_axes,
)
from nhplan.world import Bounds, World

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.planning.result import Result
    from nhplan.render.mpl import Axes

__all__ = ["AUTO_CROP_SHARE", "crop_view", "draw_result", "draw_world", "footprint_indices",
           "plan_title"]


def draw_world(
    world: World,
    vehicle: Vehicle | None = None,
    ax: Axes | None = None,
    *,
    start: Pose | None = None,
    goal: Pose | None = None,
    title: str | None = None,
) -> Axes:
    """Draw a world: obstacles, bounds, start and goal footprints (every body of the vehicle)
    with heading arrows, a scale bar in metres, a title and a legend, with equal aspect.

    Parameters
    ----------
    world
        The world to draw.  Occupancy maps are drawn as an image of their grid.
    vehicle
        Whose footprints to draw at start and goal (default: the world's vehicle; without any
        vehicle only arrows are drawn).
    ax
        Axes to draw into; a new figure is made when ``None``.
    start, goal
        Poses to draw instead of the world's.
    title
        Title text (default: the world's name, format, size and vehicle).

    Returns
    -------
    Axes
        The axes drawn into (``ax.figure`` is the figure to save with
        :func:`~nhplan.render.save_figure`).

    Examples
    --------
    >>> from nhplan import load_world
    >>> ax = draw_world(load_world("maps/parallel_parking.yaml"))
    >>> ax.get_title(loc="left")
    'parallel_parking (nhplan-yaml), 32 m x 12 m, vehicle car'
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['obstacle', 'start', 'goal']
    """
    veh = vehicle if vehicle is not None else world.vehicle
    ax, handles = draw_background(world, ax)
    if title is None:
        b = world.bounds
        title = f"{world.name} ({world.format}), {b.width:.4g} m x {b.height:.4g} m"
        if veh is not None:
            title += f", vehicle {veh.name}"
    return finish_picture(
        ax,
        world,
        veh,
        start if start is not None else world.start,
        goal if goal is not None else world.goal,
        title,
        handles,
    )


def footprint_indices(xy: NDArray[np.float64], step: float) -> NDArray[np.intp]:
    """Indices of the states about ``step`` metres of arc length apart (first and last in).

    Examples
    --------
    >>> footprint_indices(np.array([[0.0, 0], [0.5, 0], [1.0, 0], [1.5, 0]]), 1.0).tolist()
    [0, 2, 3]
    """
    if len(xy) == 0:
        return np.zeros(0, dtype=np.intp)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    marks = np.arange(0.0, s[-1], step) if s[-1] > 0 else np.zeros(1)
    idx = np.clip(np.searchsorted(s, marks), 0, len(xy) - 1)
    return np.unique(np.concatenate([idx, [len(xy) - 1]])).astype(np.intp)


def _violation_indices(result: Result, n: int) -> NDArray[np.intp]:
    ver = result.verification
    if ver is None:
        return np.zeros(0, dtype=np.intp)
    arrays = [np.asarray(v, dtype=np.intp).reshape(-1) for v in ver.violation_indices.values()]
    if not arrays:
        return np.zeros(0, dtype=np.intp)
    bad = np.unique(np.concatenate(arrays))
    return bad[(bad >= 0) & (bad < n)]


def _spread(xy: NDArray[np.float64], idx: NDArray[np.intp], spacing: float) -> NDArray[np.intp]:
    """The subset of ``idx`` at least ``spacing`` metres of arc length apart (the first kept), so
    that a long run of flagged states shows as a row of marks and the path stays visible."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    keep: list[int] = []
    last = -math.inf
    for i in idx:
        if s[i] - last >= spacing:
            keep.append(int(i))
            last = s[i]
    return np.asarray(keep, dtype=np.intp)


def plan_title(result: Result) -> str:
    """The title of a result picture: map and vehicle, then planner, metric and the outcome.

    Examples
    --------
    >>> from nhplan.planning.result import _example_result
    >>> print(plan_title(_example_result([[0, 0, 0], [1, 0, 0]])))
    world, vehicle car
    example / reeds_shepp: exact, length 1.00 m, 0 cusps, 0.00 s
    """
    head = (f"{result.world.name}, vehicle {result.vehicle.name}\n"
            f"{result.planner} / {result.metric}: ")
    status = result.status.value
    if status in ("invalid_start", "invalid_goal"):
        which = status.split("_")[1]
        return head + f"INVALID {which} (in collision, red): no path"
    if len(result.states) == 0:
        return head + f"no path ({status}, {result.planning_time:.2f} s)"
    text = (
        f"{status}, length {result.length:.2f} m, "
        f"{result.cusps} cusp{'' if result.cusps == 1 else 's'}, {result.planning_time:.2f} s"
    )
    if result.verification is not None and not result.feasible:
        text += ", NOT drivable (verifier)"
    return head + text


def crop_view(result: Result, margin: float | None = None) -> Bounds:
    """The region around start, goal and path, ``margin`` metres wider on every side (default:
    1.5 vehicle lengths, at least 1 m), kept within the world's bounds.

    Examples
    --------
    >>> from nhplan.planning.result import _example_result
    >>> crop_view(_example_result([[0, 0, 0], [1, 0, 0]]), margin=1.0).as_list()
    [-1.0, -1.0, 2.0, 1.0]
    """
    pts = [(result.start.x, result.start.y), (result.goal.x, result.goal.y)]
    xy = np.asarray(result.states, dtype=float)[:, :2] if len(result.states) else np.zeros((0, 2))
    allpts = np.vstack([np.asarray(pts, dtype=float), xy])
    if margin is None:
        margin = max(1.5 * _vehicle_length(result.vehicle), 1.0)
    lo, hi = allpts.min(axis=0) - margin, allpts.max(axis=0) + margin
    b = result.world.bounds
    return Bounds(max(lo[0], b.xmin), max(lo[1], b.ymin), min(hi[0], b.xmax), min(hi[1], b.ymax))


#: ``crop=None`` crops when the region of start, goal and path is less than this share of the map.
AUTO_CROP_SHARE = 0.25


def _vehicle_length(vehicle: Vehicle) -> float:
    rects = [b.rectangle for b in vehicle.bodies]
    return max((r.length for r in rects), default=1.0)


def _view(result: Result, crop: bool | float | None) -> Bounds | None:
    if crop is False:
        return None
    margin = None if crop is None or crop is True else float(crop)
    view = crop_view(result, margin)
    if crop is None:
        b = result.world.bounds
        if view.width * view.height >= AUTO_CROP_SHARE * b.width * b.height:
            return None
    return view


def draw_result(
    result: Result,
    ax: Axes | None = None,
    tree: bool = False,
    *,
    footprint_every: float | None = None,
    max_footprints: int = 150,
    title: str | None = None,
    crop: bool | float | None = None,
) -> Any:
    """Draw a planning result over its world.

    Shows obstacles (unknown cells of an occupancy map apart), bounds, the path coloured by
    gear (forward solid blue, reverse dashed orange), the vehicle footprint about one vehicle
    length apart and at every cusp, start and goal with arrows, the cusps as numbered
    diamonds, the states the verifier flagged (red x) when the path is not drivable, a start or
    goal in collision in red with the overlap hatched, optionally the search tree or roadmap,
    a title (map, vehicle, planner, metric, outcome) and a legend.

    Parameters
    ----------
    result
        What :func:`nhplan.plan` returned (with or without a path).
    ax
        Axes to draw into; a new figure is made when ``None``.
    tree
        Also draw ``result.tree`` (recorded with ``plan(..., record_tree=True)``), if present.
    footprint_every
        Arc-length spacing of the drawn footprints (m; default: the vehicle's length); widened
        so that at most ``max_footprints`` are drawn.
    title
        Title text instead of :func:`plan_title`'s.
    crop
        Show only the region of start, goal and path: ``True`` (margin: 1.5 vehicle lengths),
        a margin in metres, ``False`` (never), or ``None`` (the default: crop when that region
        is less than a quarter of the map).

    Returns
    -------
    Figure or list of Artist
        Without ``ax``, the new :class:`matplotlib.figure.Figure` (save it with
        :func:`~nhplan.render.save_figure`); with ``ax``, the artists added to it, as
        shapely's ``plot_polygon`` does.

    Examples
    --------

    A result is usually what :func:`nhplan.plan` returned; here one is made by hand, for a car
    that backs up 8 m in a straight line:

    >>> import numpy as np, shapely
    >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle, verify
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),), name="yard")
    >>> car, start, goal = vehicle("car"), Pose(12, 7), Pose(4, 7)
    >>> trajectory = Trajectory.of(np.column_stack([np.linspace(12, 4, 161), np.full(161, 7.0),
    ...                                             np.zeros(161)]))
    >>> check = verify(trajectory.states, trajectory.directions, world, car, start, goal)
    >>> result = Result(Status.EXACT, trajectory, 0.0, "by hand", "reeds_shepp", None, world, car,
    ...                 start, goal, verification=check)
    >>> fig = draw_result(result)
    >>> print(fig.axes[0].get_title(loc="left"))
    yard, vehicle car
    by hand / reeds_shepp: exact, length 8.00 m, 0 cusps, 0.00 s
    >>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    ['obstacle', 'start', 'goal', 'footprint', 'reverse']

    Into axes of your own, getting the artists back:

    >>> from nhplan.render import new_axes
    >>> artists = draw_result(result, ax=new_axes(world.bounds))
    >>> len(artists) > 5
    True
    """
    world, vehicle = result.world, result.vehicle
    own = ax is None
    view = _view(result, crop)
    if ax is None:
        ax = new_axes(view if view is not None else world.bounds)
    before = set(ax.get_children())
    ax, handles = draw_background(world, ax)
    handles = list(handles)

    if tree and result.tree is not None and len(result.tree):
        edges = np.asarray(result.tree, dtype=float).reshape(-1, 2, 2)
        draw_lines(edges, ax, colors=COLORS["tree"], lw=0.7, zorder=2)
        handles.append(legend_handle(f"tree ({len(edges)} edges)", COLORS["tree"]))

    states = np.asarray(result.states, dtype=float)
    if len(states):
        every = footprint_every if footprint_every is not None else _vehicle_length(vehicle)
        handles.extend(_draw_path(result, states, ax, every, max_footprints))

    full: tuple[NDArray[np.float64] | None, NDArray[np.float64] | None] = (None, None)
    if len(states) and states.shape[1] > 3:  # trailers: draw every body at start and goal
        full = (states[0], states[-1] if result.solved else None)
    finish_picture(
        ax, world, vehicle, result.start, result.goal,
        title if title is not None else plan_title(result), handles, states=full, view=view,
    )
    invalid = {"invalid_start": result.start, "invalid_goal": result.goal}.get(
        result.status.value
    )
    if invalid is not None:
        _draw_invalid(result, invalid, ax)
    if own:
        return ax.get_figure(root=True)
    return [a for a in ax.get_children() if a not in before]


def _draw_invalid(result: Result, pose: Pose, ax: Axes) -> None:
    """A start or goal in collision: its footprint in red, the overlap hatched dark red."""
    from nhplan.world.clearance import footprint_conflicts

    which = "start" if result.status.value == "invalid_start" else "goal"
    state = np.full(len(result.vehicle.state_names), pose.yaw)  # trailers in line
    state[:3] = (pose.x, pose.y, pose.yaw)
    draw_footprints(result.vehicle, state, ax,
                    color=COLORS["violation"], fill=True, alpha=0.45, lw=0, zorder=6)
    draw_footprints(result.vehicle, state, ax, color=COLORS["violation"], lw=2.0, zorder=6)
    conflicts = footprint_conflicts(result.world, result.vehicle, pose)
    for c in conflicts:
        draw_geometry(c.overlap, ax, color=COLORS["overlap"], hatch="xxxx", zorder=7)
    old = ax.get_legend()
    handles = [h for h in (old.legend_handles if old is not None else [])
               if h is not None and h.get_label() != which]
    handles.append(legend_handle(f"{which} in collision", COLORS["violation"], "patch"))
    if conflicts:
        handles.append(legend_handle("overlap", COLORS["overlap"], "patch", hatch="xxxx"))
    legend(ax, handles)


def _draw_gears(xy: NDArray[np.float64], dirs: NDArray[Any], cusp_idx: NDArray[np.intp],
                ax: Axes, *, numbers: bool = True) -> None:
    """One polyline per run of equal gear (forward solid, reverse dashed, so that they stay
    apart over the same ground), and the cusps as white diamonds numbered in order."""
    change = np.flatnonzero(dirs[1:-1] != dirs[:-2]) + 1 if len(dirs) > 2 else np.zeros(0, int)
    cuts = [0, *change.tolist(), len(xy) - 1]
    for a, b in itertools.pairwise(cuts):
        if dirs[a] < 0:
            draw_polyline(xy[a : b + 1], ax, color=COLORS["reverse"], lw=2.0, zorder=4.6,
                          ls=(0, (3, 1.5)))
        else:
            draw_polyline(xy[a : b + 1], ax, color=COLORS["forward"], lw=2.2, zorder=4.5)
    if len(cusp_idx):
        draw_markers(xy[cusp_idx], ax, marker="D", color=COLORS["cusp"], size=7, zorder=8,
                     face="white", mew=1.4)
        if numbers and len(cusp_idx) <= 40:
            for n, i in enumerate(cusp_idx, start=1):
                ax.annotate(str(n), xy[i], xytext=(4, 4), textcoords="offset points",
                            fontsize=6.5, zorder=9, color=COLORS["cusp"])


def _tight_region(xy: NDArray[np.float64], cusp_idx: NDArray[np.intp],
                  result: Result) -> Bounds | None:
    """The box of a tight manoeuvre (3 or more cusps within a vehicle length or so), with a
    margin, when it is small against the picture; else ``None``."""
    if len(cusp_idx) < 3:
        return None
    pts = xy[cusp_idx[0] - 1 if cusp_idx[0] > 0 else 0 : cusp_idx[-1] + 1]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = float(max(hi - lo))
    b = result.world.bounds
    if span > 0.15 * max(b.width, b.height) or span > _vehicle_length(result.vehicle):
        return None
    pad = max(0.15 * span, 0.05)
    half = 0.5 * span + pad
    c = 0.5 * (lo + hi)
    return Bounds(c[0] - half, c[1] - half, c[0] + half, c[1] + half)


def _draw_inset(result: Result, xy: NDArray[np.float64], dirs: NDArray[Any],
                cusp_idx: NDArray[np.intp], zoom: Bounds, ax: Axes) -> None:
    """A zoomed inset of a tight manoeuvre, in the picture's corner farthest from it."""
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    cx = (0.5 * (zoom.xmin + zoom.xmax) - x0) / (x1 - x0)
    cy = (0.5 * (zoom.ymin + zoom.ymax) - y0) / (y1 - y0)
    size = 0.36
    left = 0.02 if cx > 0.5 else 0.98 - size
    bottom = 0.02 if cy > 0.5 else 0.98 - size
    inset = ax.inset_axes((left, bottom, size, size))
    draw_obstacles(result.world, inset)
    _draw_gears(xy, dirs, cusp_idx, inset)
    inset.set_xlim(zoom.xmin, zoom.xmax)
    inset.set_ylim(zoom.ymin, zoom.ymax)
    inset.set_aspect("equal", adjustable="box")
    inset.set_xticks([])
    inset.set_yticks([])
    inset.text(0.02, 0.02, f"zoom, {zoom.width:.2g} m wide", transform=inset.transAxes,
               fontsize="x-small", va="bottom")
    ax.indicate_inset_zoom(inset, edgecolor="black")


def _draw_path(
    result: Result,
    states: NDArray[np.float64],
    ax: Axes,
    footprint_every: float,
    max_footprints: int,
) -> list[Any]:
    handles: list[Any] = []
    xy = states[:, :2]
    dirs = np.asarray(result.directions).reshape(-1)
    if len(dirs) != len(xy):
        dirs = np.ones(len(xy), dtype=int)
    length = float(result.length) if math.isfinite(result.length) else 0.0
    step = max(footprint_every, length / max(max_footprints, 1))
    cusp_idx = np.flatnonzero(dirs[1:] != dirs[:-1]) + 1
    draw_footprints(result.vehicle, states[footprint_indices(xy, step)], ax, lw=0.6)
    handles.append(legend_handle("footprint", COLORS["footprint"], lw=1.0))

    _draw_gears(xy, dirs, cusp_idx, ax)
    if np.any(dirs > 0):
        handles.append(legend_handle("forward", COLORS["forward"], lw=2.2))
    if np.any(dirs < 0):
        handles.append(legend_handle("reverse", COLORS["reverse"], lw=2.0, ls=(0, (3, 1.5))))
    if len(cusp_idx):
        handles.append(legend_handle(f"cusp ({len(cusp_idx)}, numbered in order)",
                                     COLORS["cusp"], kind="D", markerfacecolor="white"))
        zoom = _tight_region(xy, cusp_idx, result)
        if zoom is not None:
            _draw_inset(result, xy, dirs, cusp_idx, zoom, ax)

    ver = result.verification
    if ver is not None and not ver.feasible:
        bad = _violation_indices(result, len(xy))
        if len(bad):
            b = result.world.bounds
            spacing = max(0.5, math.hypot(b.width, b.height) / 100.0)
            shown = _spread(xy, bad, spacing)
            draw_markers(
                xy[shown], ax, marker="x", color=COLORS["violation"], size=7, mew=1.8, zorder=7
            )
        counts = ", ".join(f"{k} {v}" for k, v in ver.violations.items() if v)
        label = f"violation ({counts})" if counts else "violation"
        handles.append(legend_handle(label, COLORS["violation"], kind="x", mew=1.8))
    return handles
