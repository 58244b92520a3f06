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
    draw_lines,
    draw_markers,
    draw_polyline,
    finish_picture,
    legend_handle,
)
from nhplan.world import World

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.planning.result import Result
    from nhplan.render.mpl import Axes

__all__ = ["draw_result", "draw_world", "footprint_indices"]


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


def draw_result(
    result: Result,
    ax: Axes | None = None,
    tree: bool = False,
    *,
    footprint_every: float = 1.0,
    max_footprints: int = 150,
    title: str | None = None,
) -> Axes:
    """Draw a planning result over its world.

    Shows obstacles, bounds, the path coloured by gear (forward blue, reverse orange), the
    vehicle footprint about every ``footprint_every`` metres, start and goal with arrows, cusps
    (black diamonds), the states the verifier flagged (red x, about one per half metre of a
    flagged stretch) when the path is not feasible,
    optionally the search tree or roadmap, a title with planner, metric, status, length, cusps
    and planning time, and a legend.

    Parameters
    ----------
    result
        What :func:`nhplan.plan` returned (with or without a path).
    ax
        Axes to draw into; a new figure is made when ``None``.
    tree
        Also draw ``result.tree`` (recorded with ``plan(..., record_tree=True)``), if present.
    footprint_every
        Arc-length spacing of the drawn footprints (m); widened so that at most
        ``max_footprints`` are drawn.
    title
        Title text instead of the default.

    Returns
    -------
    Axes
        The axes drawn into.

    Examples
    --------

    A result is usually what :func:`nhplan.plan` returned; here one is made by hand, for a car
    that backs up 8 m in a straight line:

    >>> import numpy as np, shapely
    >>> from nhplan import Bounds, Pose, Result, Status, Trajectory, World, vehicle, verify
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> car, start, goal = vehicle("car"), Pose(12, 7), Pose(4, 7)
    >>> trajectory = Trajectory.of(np.column_stack([np.linspace(12, 4, 161), np.full(161, 7.0),
    ...                                             np.zeros(161)]))
    >>> check = verify(trajectory.states, trajectory.directions, world, car, start, goal)
    >>> result = Result(Status.EXACT, trajectory, 0.0, "by hand", "reeds_shepp", None, world, car,
    ...                 start, goal, verification=check)
    >>> ax = draw_result(result)
    >>> ax.get_title(loc="left")
    'by hand / reeds_shepp: exact, length 8.00 m, 0 cusps, 0.00 s'
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['obstacle', 'start', 'goal', 'footprint', 'forward', 'reverse']
    """
    world, vehicle = result.world, result.vehicle
    ax, handles = draw_background(world, ax)
    handles = list(handles)

    if tree and result.tree is not None and len(result.tree):
        edges = np.asarray(result.tree, dtype=float).reshape(-1, 2, 2)
        draw_lines(edges, ax, colors=COLORS["tree"], lw=0.7, zorder=2)
        handles.append(legend_handle(f"tree ({len(edges)} edges)", COLORS["tree"]))

    states = np.asarray(result.states, dtype=float)
    if len(states):
        handles.extend(_draw_path(result, states, ax, footprint_every, max_footprints))

    if title is None:
        title = (
            f"{result.planner} / {result.metric}: {result.status.value}, "
            f"length {result.length:.2f} m, {result.cusps} cusp{'' if result.cusps == 1 else 's'}, "
            f"{result.planning_time:.2f} s"
        )
        if len(states) and not result.feasible:
            title += ", NOT feasible"
    full: tuple[NDArray[np.float64] | None, NDArray[np.float64] | None] = (None, None)
    if len(states) and states.shape[1] > 3:  # trailers: draw every body at start and goal
        full = (states[0], states[-1] if result.solved else None)
    return finish_picture(
        ax, world, vehicle, result.start, result.goal, title, handles, states=full
    )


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
    draw_footprints(result.vehicle, states[footprint_indices(xy, step)], ax, lw=0.6)
    handles.append(legend_handle("footprint", COLORS["footprint"], lw=1.0))

    # One polyline per run of equal gear; a run ends at the state where the gear changes.
    change = np.flatnonzero(dirs[1:-1] != dirs[:-2]) + 1 if len(dirs) > 2 else np.zeros(0, int)
    bounds = [0, *change.tolist(), len(xy) - 1]
    for a, b in itertools.pairwise(bounds):
        color = COLORS["reverse"] if dirs[a] < 0 else COLORS["forward"]
        draw_polyline(xy[a : b + 1], ax, color=color, lw=2.2, zorder=4.5)
    handles.append(legend_handle("forward", COLORS["forward"], lw=2.2))
    if np.any(dirs < 0):
        handles.append(legend_handle("reverse", COLORS["reverse"], lw=2.2))

    cusp_idx = np.flatnonzero(dirs[1:] != dirs[:-1]) + 1
    if len(cusp_idx):
        draw_markers(xy[cusp_idx], ax, marker="D", color=COLORS["cusp"], size=6, zorder=8)
        handles.append(legend_handle(f"cusp ({len(cusp_idx)})", COLORS["cusp"], kind="D"))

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
