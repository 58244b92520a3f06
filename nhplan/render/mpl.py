"""Matplotlib drawing of worlds, vehicle footprints, search trees and planned paths.

This is the only module of nhplan that imports matplotlib.  It never touches ``pyplot``: figures
are plain :class:`matplotlib.figure.Figure` objects, so drawing works the same with or without a
display.  The whole pictures (:func:`~nhplan.render.pictures.draw_world`, ``draw_result``) are
composed from these primitives in :mod:`nhplan.render.pictures`.  Every drawing function takes
``ax=None`` (a new figure is made) and returns the axes.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, PathPatch
from matplotlib.patches import Rectangle as MplRectangle
from matplotlib.path import Path as MplPath
from matplotlib.transforms import offset_copy
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar
from numpy.typing import ArrayLike, NDArray
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from shapely.geometry.polygon import orient

from nhplan.errors import InputError
from nhplan.geometry import Pose, rectangle_corners
from nhplan.render.files import atomic_write
from nhplan.vehicles import Car, VehicleModel
from nhplan.world import Bounds, World

__all__ = [
    "COLORS",
    "draw_background",
    "draw_footprints",
    "draw_geometry",
    "draw_lines",
    "draw_markers",
    "draw_obstacles",
    "draw_polyline",
    "draw_pose",
    "figure_bytes",
    "finish_picture",
    "image_format",
    "legend",
    "legend_handle",
    "new_axes",
    "new_figure",
    "new_track_figure",
    "picture_metadata",
    "save_animation",
    "save_figure",
    "unknown_cells",
]

#: Colours used by every picture (hex RGB), so tests and users can rely on them.
COLORS: dict[str, str] = {
    "obstacle": "#404040",
    "free": "#ffffff",
    "bounds": "#000000",
    "start": "#2ca02c",
    "goal": "#9c27b0",
    "forward": "#1f77b4",
    "reverse": "#ff7f0e",
    "footprint": "#8c8c8c",
    "tree": "#8fb3d9",
    "cusp": "#000000",
    "violation": "#ff0000",
    "unknown": "#b0c4de",
    "overlap": "#8b0000",
}

IMAGE_FORMATS = ("png", "svg")

#: Anything with the vehicle contract (``bodies``, ``body_poses``, ``state_names``).
Vehicle = Car | VehicleModel


def new_axes(bounds: Bounds | None = None, *, width: float = 8.0) -> Axes:
    """A new figure (not registered with pyplot) with one axes sized for ``bounds``.

    The figure is ``width`` inches wide for wide maps; tall maps get a narrower figure (at most
    1.3 ``width`` high) instead of white bands beside the map.

    Examples
    --------
    >>> from nhplan import Bounds
    >>> new_axes(Bounds(0, 0, 20, 10)).figure.get_size_inches()
    array([8. , 5.5])
    >>> new_axes(Bounds(0, 0, 10, 40)).figure.get_size_inches()
    array([ 4.8, 10.4])
    """
    side, extra = 1.0, 2.0  # room for tick labels (left) and title, labels, legend (height)
    plot_w, plot_h = width - side, 0.7 * (width - side)
    if bounds is not None and bounds.width > 0:
        aspect = bounds.height / bounds.width
        plot_h = (width - side) * aspect
        max_h = 1.3 * width - extra
        if plot_h > max_h:
            plot_w, plot_h = max_h / aspect, max_h
    figsize = (max(plot_w + side, 0.6 * width), max(plot_h + extra, 3.5))
    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot()


def new_figure(nrows: int = 1, ncols: int = 1, *, size: tuple[float, float] = (8.0, 4.0),
               share_y: bool = False) -> tuple[Figure, list[Axes]]:
    """A new figure (not registered with pyplot) with a grid of axes, returned flat.

    Examples
    --------
    >>> fig, axes = new_figure(1, 3, size=(9, 3))
    >>> len(axes), fig.get_size_inches().tolist()
    (3, [9.0, 3.0])
    """
    fig = Figure(figsize=size, layout="constrained")
    grid = fig.subplots(nrows, ncols, squeeze=False, sharey=share_y)
    return fig, [ax for row in grid for ax in row]


def figure_bytes(fig: Figure | Axes, fmt: str = "png", *, dpi: int = 100) -> bytes:
    """The figure rendered as PNG or SVG bytes (for embedding in a report).

    Examples
    --------
    >>> fig, _ = new_figure()
    >>> figure_bytes(fig)[:4], figure_bytes(fig, "svg")[:5]
    (b'\x89PNG', b'<?xml')
    """
    import io

    figure = fig.get_figure(root=True) if isinstance(fig, Axes) else fig
    if not isinstance(figure, Figure):
        raise TypeError("figure_bytes needs a Figure or an Axes placed in one")
    if fmt not in IMAGE_FORMATS:
        raise InputError(f"unsupported image type '{fmt}' (use png or svg)", field="format")
    buf = io.BytesIO()
    figure.savefig(buf, format=fmt, dpi=dpi)
    return buf.getvalue()


def _axes(ax: Axes | None, bounds: Bounds | None) -> Axes:
    return new_axes(bounds) if ax is None else ax


# --- obstacles --------------------------------------------------------------------------------
def _polygons(geom: BaseGeometry) -> list[Polygon]:
    out: list[Polygon] = []
    for part in shapely.get_parts(geom):
        if isinstance(part, Polygon):
            if not part.is_empty:
                out.append(part)
        elif hasattr(part, "geoms"):
            out.extend(_polygons(part))
    return out


def _polygon_path(polygons: Sequence[Polygon]) -> MplPath:
    """One compound path of all polygons; holes are drawn as holes (opposite orientation)."""
    verts: list[NDArray[np.float64]] = []
    codes: list[NDArray[np.uint8]] = []
    for poly in polygons:
        poly = orient(poly, 1.0)
        for ring in (poly.exterior, *poly.interiors):
            xy = np.asarray(ring.coords, dtype=float)
            if len(xy) < 4:
                continue
            c = np.full(len(xy), MplPath.LINETO, dtype=np.uint8)
            c[0], c[-1] = MplPath.MOVETO, MplPath.CLOSEPOLY
            verts.append(xy)
            codes.append(c)
    if not verts:
        return MplPath(np.zeros((0, 2)))
    return MplPath(np.concatenate(verts), np.concatenate(codes))


def draw_obstacles(world: World, ax: Axes | None = None, *, color: str | None = None) -> Axes:
    """Draw the world's obstacles: an image of the grid for occupancy maps, else one patch.

    Occupancy maps are drawn with ``imshow`` of the grid (fast for any number of cells); vector
    worlds as a single compound patch of all obstacle polygons.

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> len(draw_obstacles(world).patches)
    1
    >>> from nhplan.world import load_world
    >>> draw_obstacles(load_world("data/maps/ros/nav2/TenByTen.yaml")).images[0].get_extent()
    [0.0, 10.0, 0.0, 10.0]
    """
    ax = _axes(ax, world.bounds)
    color = color or COLORS["obstacle"]
    if world.grid is not None:
        g = world.grid
        ext = g.extent
        cells = np.asarray(g.occupied, dtype=np.uint8)
        unknown = unknown_cells(world)
        if unknown is not None:
            cells = np.where(unknown, 2, cells).astype(np.uint8)
        cmap = ListedColormap([COLORS["free"], color, COLORS["unknown"]])
        ax.imshow(
            cells,
            cmap=cmap,
            vmin=0,
            vmax=2,
            origin="lower",
            extent=(ext.xmin, ext.xmax, ext.ymin, ext.ymax),
            interpolation="nearest",
            zorder=1,
        )
    else:
        polys = [p for geom in world.obstacles for p in _polygons(geom)]
        if polys:
            ax.add_patch(
                PathPatch(_polygon_path(polys), facecolor=color, edgecolor=color, lw=0.5, zorder=1)
            )
    return ax


def _draw_bounds(bounds: Bounds, ax: Axes) -> None:
    ax.add_patch(
        MplRectangle(
            (bounds.xmin, bounds.ymin),
            bounds.width,
            bounds.height,
            fill=False,
            edgecolor=COLORS["bounds"],
            lw=1.5,
            zorder=2,
        )
    )
    mx, my = 0.03 * bounds.width, 0.03 * bounds.height
    m = max(mx, my)
    ax.set_xlim(bounds.xmin - m, bounds.xmax + m)
    ax.set_ylim(bounds.ymin - m, bounds.ymax + m)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _nice_length(span: float) -> float:
    """A 1-2-5 length close to a fifth of ``span``."""
    target = max(span / 5.0, 1e-9)
    base = 10.0 ** math.floor(math.log10(target))
    for k in (5.0, 2.0, 1.0):
        if k * base <= target:
            return k * base
    return base


def _add_scale_bar(bounds: Bounds, ax: Axes) -> None:
    """A scale bar in metres just above the top-right corner of the axes (never over the map)."""
    length = _nice_length(bounds.width)
    bar = AnchoredSizeBar(
        ax.transData,
        length,
        f"{length:g} m",
        loc="lower right",
        bbox_to_anchor=(1.0, 1.0),
        bbox_transform=ax.transAxes,
        pad=0.1,
        borderpad=0.2,
        sep=2,
        frameon=False,
        size_vertical=max(bounds.height, bounds.width) / 300.0,
        color="black",
        label_top=True,
    )
    ax.add_artist(bar)


# --- vehicles ---------------------------------------------------------------------------------
def _footprint_polygons(vehicle: Vehicle, states: ArrayLike) -> NDArray[np.float64]:
    """``(N * n_bodies, 4, 2)`` world corners of every body at every state."""
    s = np.asarray(states, dtype=float).reshape(-1, len(vehicle.state_names))
    poses = np.asarray(vehicle.body_poses(s), dtype=float)
    parts = [
        rectangle_corners(poses[:, b], body.rectangle) for b, body in enumerate(vehicle.bodies)
    ]
    return np.concatenate(parts, axis=0) if parts else np.zeros((0, 4, 2))


def draw_footprints(
    vehicle: Vehicle,
    states: ArrayLike,
    ax: Axes | None = None,
    *,
    color: str | None = None,
    fill: bool = False,
    alpha: float = 1.0,
    lw: float = 0.8,
    zorder: float = 3,
) -> Axes:
    """Draw every body rectangle of ``vehicle`` at each of ``states`` (one collection).

    Examples
    --------
    >>> from nhplan import vehicle
    >>> ax = draw_footprints(vehicle("car"), [[2.0, 5.0, 0.0], [4.0, 5.0, 0.3]])
    >>> len(ax.collections), len(ax.collections[0].get_paths())
    (1, 2)
    """
    ax = _axes(ax, None)
    color = color or COLORS["footprint"]
    polys = _footprint_polygons(vehicle, states)
    ax.add_collection(
        PolyCollection(
            list(polys),
            closed=True,
            facecolors=color if fill else "none",
            edgecolors=color,
            linewidths=lw,
            alpha=alpha,
            zorder=zorder,
        )
    )
    return ax


def draw_pose(
    pose: Pose | ArrayLike,
    ax: Axes | None = None,
    *,
    vehicle: Vehicle | None = None,
    color: str = "black",
    arrow_length: float | None = None,
    state: ArrayLike | None = None,
) -> Axes:
    """Draw a pose: the vehicle's footprint (when given) and a heading arrow.

    ``state`` is the full vehicle state when it has more than ``(x, y, yaw)`` (trailers).

    Examples
    --------
    >>> from nhplan import vehicle
    >>> ax = draw_pose((2.0, 5.0, 0.0), vehicle=vehicle("car"), color="green")
    >>> len(ax.collections), len(ax.texts), len(ax.lines)  # footprint fill and edge, arrow, dot
    (2, 1, 1)
    """
    ax = _axes(ax, None)
    p = Pose.of(pose)
    if vehicle is not None:
        if state is None:  # further headings (trailers) default to the pose's: bodies in line
            st = np.full(len(vehicle.state_names), p.yaw)
            st[:3] = (p.x, p.y, p.yaw)
        else:
            st = np.asarray(state, dtype=float)
        draw_footprints(vehicle, st, ax, color=color, fill=True, alpha=0.3, lw=0, zorder=4)
        draw_footprints(vehicle, st, ax, color=color, lw=1.5, zorder=4)
        if arrow_length is None:
            rect = vehicle.bodies[0].rectangle
            arrow_length = 0.8 * rect.xmax if rect.xmax > 0 else 0.5 * rect.length
    if arrow_length is None:
        arrow_length = 1.0
    tip = (p.x + arrow_length * math.cos(p.yaw), p.y + arrow_length * math.sin(p.yaw))
    ax.annotate(
        "",
        xy=tip,
        xytext=(p.x, p.y),
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 2.0, "mutation_scale": 14},
        zorder=5,
    )
    ax.plot([p.x], [p.y], "o", color=color, ms=4, zorder=5)
    return ax


def unknown_cells(world: World) -> NDArray[np.bool_] | None:
    """The grid's unknown cells (row 0 = lowest y), or ``None`` when it marks none.

    Readers that know them (ROS maps) fill the grid's ``unknown`` array.  Unknown cells are
    also in ``occupied``: they are obstacles to the planner.

    Examples
    --------
    >>> import numpy as np
    >>> from nhplan import Bounds, OccupancyGrid, World
    >>> grid = OccupancyGrid(np.zeros((2, 2), bool), 1.0, (0.0, 0.0))
    >>> unknown_cells(World(Bounds(0, 0, 2, 2), (), grid=grid)) is None
    True
    """
    g = world.grid
    if g is None or g.unknown is None:
        return None
    arr = np.asarray(g.unknown, dtype=bool)
    if arr.shape != g.shape or not arr.any():
        return None
    return arr


def _problem_handles(world: World) -> list[Any]:
    handles: list[Any] = []
    if bool(world.obstacles) or world.grid is not None:
        handles.append(Patch(facecolor=COLORS["obstacle"], label="obstacle"))
    if unknown_cells(world) is not None:
        handles.append(Patch(facecolor=COLORS["unknown"], label="unknown (an obstacle)"))
    return handles


def legend(ax: Axes, handles: list[Any]) -> None:
    """The legend under the axes, below the x label (a fixed distance in inches, whatever the
    axes' size); replaces any legend the axes had.

    Examples
    --------
    >>> ax = new_axes()
    >>> legend(ax, [legend_handle("forward", COLORS["forward"])])
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['forward']
    """
    below = offset_copy(ax.transAxes, fig=ax.get_figure(root=True), y=-0.5, units="inches")
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        bbox_transform=below,
        ncol=min(len(handles), 5),
        frameon=False,
        fontsize="small",
    )


def _draw_problem(
    world: World,
    vehicle: Vehicle | None,
    start: Pose | None,
    goal: Pose | None,
    ax: Axes,
    states: tuple[ArrayLike | None, ArrayLike | None] = (None, None),
) -> None:
    arrow = None if vehicle is not None else 0.06 * max(world.bounds.width, world.bounds.height)
    if start is not None:
        draw_pose(start, ax, vehicle=vehicle, color=COLORS["start"], arrow_length=arrow,
                  state=states[0])
    if goal is not None:
        draw_pose(goal, ax, vehicle=vehicle, color=COLORS["goal"], arrow_length=arrow,
                  state=states[1])


# --- primitives used by the result picture (nhplan.render.pictures) ------------------------------
def draw_lines(
    segments: ArrayLike,
    ax: Axes,
    *,
    colors: str | Sequence[str],
    lw: float = 1.0,
    zorder: float = 2,
) -> Axes:
    """Draw ``(E, 2, 2)`` line segments as one collection (one colour or one per segment).

    Examples
    --------
    >>> ax = draw_lines([[[0, 0], [1, 1]], [[1, 1], [2, 0]]], new_axes(), colors=["red", "blue"])
    >>> len(ax.collections[0].get_segments())
    2
    """
    segs = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
    cols = colors if isinstance(colors, str) else list(colors)
    ax.add_collection(LineCollection(list(segs), colors=cols, linewidths=lw, zorder=zorder))
    return ax


def draw_polyline(
    xy: ArrayLike, ax: Axes, *, color: str, lw: float = 1.0, zorder: float = 4, ls: Any = "-"
) -> Axes:
    """Draw one connected line through the points ``(N, 2)`` (smooth joins, round caps).

    Examples
    --------
    >>> ax = draw_polyline([[0, 0], [1, 1], [2, 0]], new_axes(), color=COLORS["forward"])
    >>> ax.lines[0].get_xdata(), ax.lines[0].get_color()
    (array([0., 1., 2.]), '#1f77b4')
    """
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    ax.plot(pts[:, 0], pts[:, 1], color=color, lw=lw, zorder=zorder, solid_capstyle="round",
            solid_joinstyle="round", ls=ls)
    return ax


def draw_markers(
    xy: ArrayLike,
    ax: Axes,
    *,
    marker: str,
    color: str,
    size: float = 6.0,
    mew: float = 1.0,
    zorder: float = 6,
    face: str | None = None,
) -> Axes:
    """Draw a marker at each point of ``(N, 2)`` ``xy`` (filled with ``face``, default
    ``color``).

    Examples
    --------
    >>> ax = draw_markers([[0, 0], [1, 1]], new_axes(), marker="D", color=COLORS["cusp"])
    >>> ax.lines[0].get_marker(), len(ax.lines[0].get_xdata())
    ('D', 2)
    """
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    ax.plot(pts[:, 0], pts[:, 1], marker=marker, ls="", color=color, ms=size, mew=mew,
            zorder=zorder, markerfacecolor=face or color)
    return ax


def draw_geometry(
    geom: BaseGeometry, ax: Axes, *, color: str, hatch: str | None = None, zorder: float = 6
) -> Axes:
    """Draw the polygons of a shapely geometry as one patch (outlined, optionally hatched).

    Examples
    --------
    >>> import shapely
    >>> ax = draw_geometry(shapely.box(0, 0, 1, 1), new_axes(), color="red", hatch="xx")
    >>> ax.patches[0].get_hatch()
    'xx'
    """
    polys = _polygons(geom)
    if polys:
        ax.add_patch(PathPatch(_polygon_path(polys), facecolor="none", edgecolor=color,
                               hatch=hatch, lw=1.2, zorder=zorder))
    return ax


def legend_handle(label: str, color: str, kind: str = "line", **style: Any) -> Any:
    """A legend entry: ``kind`` is ``"line"``, ``"patch"`` or a marker such as ``"x"``.

    Examples
    --------
    >>> legend_handle("forward", COLORS["forward"]).get_label()
    'forward'
    >>> type(legend_handle("obstacle", COLORS["obstacle"], "patch")).__name__
    'Patch'
    >>> legend_handle("cusp", COLORS["cusp"], "D").get_marker()
    'D'
    """
    if kind == "patch":
        return Patch(facecolor=color, label=label, **style)
    if kind == "line":
        return Line2D([], [], color=color, label=label, **{"lw": 1.5, **style})
    return Line2D([], [], color=color, marker=kind, ls="", label=label, **style)


def draw_background(world: World, ax: Axes | None = None) -> tuple[Axes, list[Any]]:
    """Obstacles and bounds (equal aspect); returns the axes and the legend entries so far.

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> ax, handles = draw_background(world)
    >>> [h.get_label() for h in handles]
    ['obstacle']
    """
    ax = _axes(ax, world.bounds)
    draw_obstacles(world, ax)
    _draw_bounds(world.bounds, ax)
    return ax, _problem_handles(world)


def finish_picture(
    ax: Axes,
    world: World,
    vehicle: Vehicle | None,
    start: Pose | None,
    goal: Pose | None,
    title: str,
    handles: list[Any],
    states: tuple[ArrayLike | None, ArrayLike | None] = (None, None),
    view: Bounds | None = None,
) -> Axes:
    """Start and goal with arrows, scale bar, title and legend.

    ``states`` are the full vehicle states at start and goal when they hold more than
    ``(x, y, yaw)`` (e.g. hitch angles), so that every body is drawn where it is.  ``view`` is
    the region to show (a crop), by default the whole world.

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> from nhplan import Pose
    >>> ax, handles = draw_background(world)
    >>> ax = finish_picture(ax, world, vehicle("car"), Pose(2, 6), Pose(16, 6), "demo", handles)
    >>> ax.get_title(loc="left"), [t.get_text() for t in ax.get_legend().get_texts()]
    ('demo', ['obstacle', 'start', 'goal'])
    """
    _draw_problem(world, vehicle, start, goal, ax, states)
    first = [
        Patch(facecolor=COLORS[name], alpha=0.6, label=name)
        for name, pose in (("start", start), ("goal", goal))
        if pose is not None
    ]
    n = 0
    while n < len(handles) and handles[n].get_label() in ("obstacle", "unknown (an obstacle)"):
        n += 1
    handles = [*handles[:n], *first, *handles[n:]]
    if view is not None:
        ax.set_xlim(view.xmin, view.xmax)
        ax.set_ylim(view.ymin, view.ymax)
    _add_scale_bar(view if view is not None else world.bounds, ax)
    ax.set_title(title, loc="left", fontsize="medium", wrap=True)
    legend(ax, handles)
    return ax


# --- output -----------------------------------------------------------------------------------
def picture_metadata(figure: Figure) -> dict[str, str]:
    """``Title`` (the first axes' title) and ``Description`` (``"legend: a; b"``) of a figure.

    Examples
    --------
    >>> ax = new_axes()
    >>> _ = ax.set_title("demo", loc="left")
    >>> legend(ax, [legend_handle("forward", COLORS["forward"])])
    >>> picture_metadata(ax.get_figure(root=True))
    {'Title': 'demo', 'Description': 'legend: forward'}
    """
    meta: dict[str, str] = {}
    if figure.axes:
        ax = figure.axes[0]
        title = ax.get_title(loc="left") or ax.get_title()
        if title:
            meta["Title"] = title
        leg = ax.get_legend()
        if leg is not None:
            meta["Description"] = "legend: " + "; ".join(t.get_text() for t in leg.get_texts())
    return meta


def image_format(path: str | os.PathLike[str]) -> str:
    """The image format of ``path`` from its extension (``png`` or ``svg``).

    Examples
    --------
    >>> image_format("out/picture.SVG")
    'svg'
    >>> image_format("picture.jpg")
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: picture.jpg: unsupported image type '.jpg' (use .png or .svg)
    """
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in IMAGE_FORMATS:
        raise InputError(
            f"unsupported image type '{Path(path).suffix or '(none)'}' (use .png or .svg)",
            source=str(path),
        )
    return fmt


def save_figure(fig: Figure | Axes, path: str | os.PathLike[str], *, dpi: int = 120) -> Path:
    """Save a figure as PNG or SVG (chosen by the extension), atomically.

    The picture is written to a temporary file in the same folder and renamed over ``path``,
    so an existing file is never left half-written.  The first axes' title and legend entries
    are stored in the file's metadata (``Title``, ``Description``), so that programs can read
    what a picture shows (``PIL.Image.open(path).info["Title"]``).

    Raises
    ------
    InputError
        The extension is not ``.png`` or ``.svg``.
    OSError
        The folder does not exist or is not writable.

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> import pathlib, tempfile
    >>> ax = draw_obstacles(world)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = save_figure(ax, pathlib.Path(tmp, "world.png"))
    ...     path.name, path.read_bytes()[:4]
    ('world.png', b'\x89PNG')
    """
    figure = fig.get_figure(root=True) if isinstance(fig, Axes) else fig
    if not isinstance(figure, Figure):
        raise TypeError("save_figure needs a Figure or an Axes placed in one")
    fmt = image_format(path)

    meta = picture_metadata(figure)

    def write(fh: BinaryIO) -> None:
        figure.savefig(fh, format=fmt, dpi=dpi, metadata=meta)

    return atomic_write(path, write)


# --- tracking pictures and animations ---------------------------------------------------------
def new_track_figure(bounds: Bounds, *, width: float = 8.0) -> tuple[Axes, Axes, Axes]:
    """A figure with the map on top and two time plots (cross-track, heading error) below.

    Examples
    --------
    >>> from nhplan import Bounds
    >>> top, mid, low = new_track_figure(Bounds(0, 0, 20, 10))
    >>> top.figure is low.figure, mid.get_shared_x_axes().joined(mid, low)
    (True, True)
    """
    aspect = bounds.height / bounds.width if bounds.width > 0 else 0.7
    map_h = min(max((width - 1.0) * aspect, 2.5), 1.2 * width)
    fig = Figure(figsize=(width, map_h + 4.2), layout="constrained")
    grid = fig.add_gridspec(3, 1, height_ratios=[map_h, 1.6, 1.6])
    top = fig.add_subplot(grid[0])
    mid = fig.add_subplot(grid[1])
    low = fig.add_subplot(grid[2], sharex=mid)
    return top, mid, low


def save_animation(
    ax: Axes,
    update: Any,
    frames: int,
    path: str | os.PathLike[str],
    *,
    fps: int = 10,
    dpi: int = 80,
    progress: Any = None,
) -> Path:
    """Render ``frames`` frames of ``update(i)`` (which redraws ``ax``) to a GIF or MP4.

    GIF goes through matplotlib's Pillow writer; MP4 needs ``ffmpeg`` on the ``PATH`` (an
    :class:`~nhplan.errors.InputError` says so otherwise).  ``progress(i, n)`` is called after
    every frame.  The file is written beside ``path`` and renamed (atomic).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> ax = new_axes()
    >>> line, = ax.plot([], [])
    >>> def update(i):
    ...     line.set_data([0, i], [0, i])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = save_animation(ax, update, 3, pathlib.Path(tmp, "a.gif"))
    ...     out.read_bytes()[:3]
    b'GIF'
    """
    import secrets
    import shutil

    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    target = Path(path)
    ext = target.suffix.lower()
    writer: Any
    if ext == ".gif":
        writer = PillowWriter(fps=fps)
    elif ext == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise InputError("mp4 needs ffmpeg, which is not installed (write a .gif instead)",
                             source=str(path), field="-o")
        writer = FFMpegWriter(fps=fps)
    else:
        raise InputError(f"unsupported file type '{target.suffix or '(none)'}' (use .gif or .mp4)",
                         source=str(path), field="-o")
    figure = ax.get_figure(root=True)
    if not isinstance(figure, Figure):
        raise TypeError("save_animation needs an Axes placed in a Figure")
    anim = FuncAnimation(figure, lambda i: update(i) or [], frames=frames, blit=False,
                         repeat=False)
    tmp = target.parent / f".{target.stem}.{secrets.token_hex(4)}{ext}"
    try:
        anim.save(str(tmp), writer=writer, dpi=dpi,
                  progress_callback=(lambda i, n: progress(i + 1, n)) if progress else None)
        os.replace(tmp, target)
    except BaseException:
        if tmp.exists():
            tmp.unlink()
        raise
    return target
