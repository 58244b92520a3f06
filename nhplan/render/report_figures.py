"""The figures of a comparison report: box plots, success over time, best paths side by side.

Each function takes plain data (record dicts of :mod:`nhplan.compare.records`, grouped by the
caller) and returns a :class:`matplotlib.figure.Figure` made with the helpers of
:mod:`nhplan.render.mpl` (the only module importing matplotlib);
:func:`nhplan.render.mpl.figure_bytes` turns it into PNG or SVG bytes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from nhplan.render.mpl import (
    COLORS,
    draw_background,
    draw_markers,
    draw_polyline,
    draw_pose,
    legend_handle,
    new_figure,
)
from nhplan.vehicles import VehicleModel
from nhplan.world import World

__all__ = ["best_paths_figure", "box_plots_figure", "success_figure"]

Groups = Mapping[str, Sequence[dict[str, Any]]]


def _values(recs: Sequence[dict[str, Any]], field: str) -> list[float]:
    out = []
    for r in recs:
        v = r.get(field)
        if r.get("exact") and isinstance(v, (int, float)) and math.isfinite(float(v)):
            out.append(float(v))
    return out


def box_plots_figure(groups: Groups, title: str = "") -> Any:
    """Box plots of planning time and path length (exact runs) per planner.

    Examples
    --------
    >>> recs = [{"exact": True, "planning_time": t, "length": 10 + t} for t in (0.1, 0.2, 0.4)]
    >>> fig = box_plots_figure({"rrt/se2": recs, "prm/se2": []})
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['planning time (s)', 'path length (m)']
    """
    names = list(groups)
    width = max(7.0, 1.3 * len(names) + 3)
    fig, axes = new_figure(1, 2, size=(width, 3.6))
    for ax, field, label in zip(axes, ("planning_time", "length"),
                                ("planning time (s)", "path length (m)"), strict=True):
        data = [_values(groups[n], field) for n in names]
        pos = [i + 1 for i, d in enumerate(data) if d]
        if pos:
            ax.boxplot([d for d in data if d], positions=pos, widths=0.6)
        ax.set_xticks(range(1, len(names) + 1), names, rotation=30, ha="right",
                      fontsize="small")
        ax.set_xlim(0.4, len(names) + 0.6)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    if title:
        fig.suptitle(title, fontsize="medium")
    return fig


def success_figure(groups: Groups, time_limit: float, title: str = "") -> Any:
    """Share of runs with an exact solution by time ``t`` (time to first solution), per planner.

    Examples
    --------
    >>> recs = [{"exact": True, "first_solution_time": 0.2}, {"exact": False}]
    >>> fig = success_figure({"rrt/se2": recs}, 1.0)
    >>> line = fig.axes[0].lines[0]
    >>> float(line.get_ydata()[-1])
    50.0
    """
    fig, axes = new_figure(1, 1, size=(6.5, 3.6))
    ax = axes[0]
    limit = max(float(time_limit), 1e-3)
    for name, recs in groups.items():
        times = []
        for r in recs:
            if not r.get("exact"):
                continue
            t = r.get("first_solution_time")
            if not isinstance(t, (int, float)) or not math.isfinite(float(t)):
                t = r.get("planning_time")
            times.append(min(float(t or 0.0), limit))
        n = max(len(recs), 1)
        ts = np.sort(np.asarray(times, dtype=float))
        xs = np.concatenate([[0.0], ts, [limit]])
        ys = np.concatenate([[0.0], np.arange(1, len(ts) + 1) / n * 100, [len(ts) / n * 100]])
        ax.step(xs, ys, where="post", label=name, lw=1.6)
    ax.set_xlim(0, limit)
    ax.set_ylim(0, 102)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("runs solved (%)")
    ax.grid(alpha=0.3)
    if groups:
        ax.legend(fontsize="small", loc="lower right")
    if title:
        ax.set_title(title, fontsize="medium", loc="left")
    return fig


def _draw_record_path(ax: Any, path: Mapping[str, Any]) -> int:
    xy = np.asarray(path.get("xy") or [], dtype=float).reshape(-1, 2)
    gear = np.asarray(path.get("gear") or [1] * len(xy)).reshape(-1)
    bad = np.asarray(path.get("bad") or [False] * len(xy), dtype=bool).reshape(-1)
    if len(xy) < 2:
        return 0
    start = 0
    for i in range(1, len(xy) + 1):
        if i == len(xy) or gear[i] != gear[start] or bad[i] != bad[start]:
            seg = xy[start : min(i + 1, len(xy))]
            if bad[start]:
                color = COLORS["violation"]
            else:
                color = COLORS["reverse"] if gear[start] < 0 else COLORS["forward"]
            draw_polyline(seg, ax, color=color, lw=3.0 if bad[start] else 2.0, zorder=5)
            start = i
    if bad.any():
        draw_markers(xy[bad][:: max(1, int(bad.sum()) // 25)], ax, marker="x",
                     color=COLORS["violation"], size=5, mew=1.2, zorder=7)
    return int(bad.sum())


def best_paths_figure(world: World, vehicle: VehicleModel | None,
                      best: Mapping[str, dict[str, Any] | None], title: str = "") -> Any:
    """The best path of each planner drawn over the map, side by side.

    ``best`` maps a planner label to its best record (with a ``path``) or ``None``.  Stretches
    the verifier flagged (collisions, curvature, sideways motion: what a car cannot drive) are
    drawn red with crosses.

    Examples
    --------
    >>> import shapely
    >>> from nhplan import Bounds, World, vehicle
    >>> world = World(Bounds(0, 0, 20, 10), (shapely.box(9, 0, 11, 4),))
    >>> rec = {"length": 16.0, "feasible": False, "violations": {"sideways": 3},
    ...        "path": {"xy": [[2, 6], [10, 6], [18, 6]], "gear": [1, 1, 1],
    ...                 "bad": [False, True, False]}}
    >>> fig = best_paths_figure(world, vehicle("car"), {"prm/se2": rec, "rrt/se2": None})
    >>> [ax.get_title(loc="left").split(":")[0] for ax in fig.axes]
    ['prm/se2', 'rrt/se2']
    """
    names = list(best)
    n = max(len(names), 1)
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    b = world.bounds
    aspect = b.height / b.width if b.width > 0 else 1.0
    panel_w = 4.2
    fig, axes = new_figure(nrows, ncols,
                           size=(panel_w * ncols, max(2.5, panel_w * aspect + 1.0) * nrows))
    for ax in axes[len(names):]:
        ax.set_axis_off()
    for ax, name in zip(axes, names, strict=False):
        draw_background(world, ax)
        rec = best[name]
        if world.start is not None:
            draw_pose(world.start, ax, vehicle=vehicle, color=COLORS["start"])
        if world.goal is not None:
            draw_pose(world.goal, ax, vehicle=vehicle, color=COLORS["goal"])
        if rec is None or not rec.get("path"):
            ax.set_title(f"{name}: no path", loc="left", fontsize="small")
            continue
        flagged = _draw_record_path(ax, rec["path"])
        verdict = "feasible" if rec.get("feasible") else "NOT feasible"
        ax.set_title(f"{name}: {float(rec['length']):.1f} m, {verdict}", loc="left",
                     fontsize="small")
        if flagged:
            counts = ", ".join(f"{k} {v}" for k, v in (rec.get("violations") or {}).items() if v)
            ax.legend(handles=[legend_handle(f"infeasible ({counts})", COLORS["violation"])],
                      fontsize="x-small", loc="upper right")
    if title:
        fig.suptitle(title, fontsize="medium")
    return fig
