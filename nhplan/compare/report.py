"""``report.html`` (one self-contained file) and ``report.md`` from a comparison's records.

Per map: a table per (planner, metric) with success rate, medians and quartiles of planning
time and length, curvature, clearance, cusps, the feasible share and the verifier's violation
counts; box plots of time and length; success-over-time curves; the best path of each planner
drawn over the map side by side.  Planners run in ``se2`` (straight lines in (x, y, yaw), which
ignore the car's curvature bound and its inability to slide sideways) get a section of their
own: their flagged stretches are drawn red, and the length they "save" against the best
constrained planner is stated next to how many of their paths a car could not drive.

The HTML embeds every figure as a base64 PNG and loads nothing from the network; the Markdown
file links the same PNGs, written under ``figures/``.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from nhplan.render.files import atomic_write_bytes, atomic_write_text
from nhplan.verify import VIOLATION_NAMES

__all__ = ["build_report", "summarize"]

_CSS = """body{font-family:system-ui,sans-serif;margin:2em;max-width:1200px;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}
th,td{border:1px solid #ccc;padding:0.3em 0.6em;text-align:right}
th:first-child,td:first-child{text-align:left}
th{background:#f0f0f0}img{max-width:100%;display:block;margin:0.5em 0}
.cheat{background:#fff3f3;border-left:4px solid #d00;padding:0.5em 1em}"""


def _finite(values: Sequence[Any]) -> list[float]:
    return [float(v) for v in values
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)]


def _quart(values: Sequence[Any], digits: int = 2) -> str:
    v = _finite(values)
    if not v:
        return "-"
    q1, q2, q3 = np.percentile(v, [25, 50, 75])
    return f"{q2:.{digits}f} [{q1:.{digits}f}, {q3:.{digits}f}]"


def _median(values: Sequence[Any], digits: int = 2) -> str:
    v = _finite(values)
    return f"{float(np.median(v)):.{digits}f}" if v else "-"


def _share(part: int, whole: int) -> str:
    return f"{100 * part / whole:.0f}%" if whole else "-"


def _label(rec: dict[str, Any]) -> str:
    return f"{rec['planner']}/{rec['metric']}"


def summarize(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One summary row per (planner, metric) of ``records`` (all of one map), in first-seen order.

    Examples
    --------
    >>> recs = [{"planner": "rrt", "metric": "se2", "status": "exact", "exact": True,
    ...          "planning_time": 0.1, "length": 10.0, "feasible": False,
    ...          "violations": {"sideways": 4}},
    ...         {"planner": "rrt", "metric": "se2", "status": "timeout", "exact": False}]
    >>> row = summarize(recs)[0]
    >>> row["planner"], row["runs"], row["success"], row["feasible"], row["violations"]
    ('rrt/se2', 2, '50%', '0%', 'sideways 4')
    """
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault(_label(r), []).append(r)
    rows = []
    for name, recs in groups.items():
        exact = [r for r in recs if r.get("exact")]
        with_path = [r for r in recs if isinstance(r.get("length"), (int, float))]
        viol: dict[str, int] = {}
        for r in recs:
            for k, v in (r.get("violations") or {}).items():
                viol[k] = viol.get(k, 0) + int(v)
        faults = sum(1 for r in recs if r.get("status") in {"crash", "error"})
        rows.append({
            "planner": name,
            "runs": len(recs),
            "success": f"{100 * len(exact) / len(recs):.0f}%",
            "time_s": _quart([r.get("planning_time") for r in exact]),
            "length_m": _quart([r.get("length") for r in exact]),
            "max_curvature": _median([r.get("max_curvature") for r in exact], 3),
            "min_clearance_m": _median([r.get("min_clearance") for r in exact]),
            "cusps": _median([r.get("cusps") for r in exact], 1),
            "feasible": _share(sum(bool(r.get("feasible")) for r in with_path), len(with_path)),
            "violations": ", ".join(f"{k} {viol[k]}" for k in VIOLATION_NAMES if viol.get(k))
            or "none",
            "crash_error": faults,
        })
    return rows


_COLUMNS = (
    ("planner", "planner/metric"), ("runs", "runs"), ("success", "exact"),
    ("time_s", "time s, median [q1, q3]"), ("length_m", "length m, median [q1, q3]"),
    ("max_curvature", "max curv. 1/m"), ("min_clearance_m", "min clear. m"),
    ("cusps", "cusps"), ("feasible", "feasible"), ("violations", "violations"),
    ("crash_error", "crash/error"),
)


def _best(recs: Sequence[dict[str, Any]]) -> dict[str, Any] | None:
    cands = [r for r in recs if r.get("exact") and r.get("path")]
    if not cands:
        return None
    return min(cands, key=lambda r: (not r.get("feasible"), float(r["length"])))


def _cheat_text(label: str, recs: Sequence[dict[str, Any]],
                groups: dict[str, list[dict[str, Any]]]) -> str | None:
    exact = [r for r in recs if r.get("exact") and isinstance(r.get("length"), (int, float))]
    if not exact:
        return f"{label} found no exact path, so there is nothing to compare."
    bad = [r for r in exact if not r.get("feasible")]
    viol: dict[str, int] = {}
    for r in exact:
        for k, v in (r.get("violations") or {}).items():
            viol[k] = viol.get(k, 0) + int(v)
    counts = ", ".join(f"{k} {v}" for k, v in viol.items() if v) or "none"
    med = float(np.median([float(r["length"]) for r in exact]))
    text = (f"{label} ignores the car's constraints: {len(bad)} of its {len(exact)} exact paths "
            f"are not drivable (violations: {counts}). Its median length is {med:.2f} m")
    ref = []
    for name, other in groups.items():
        if name.endswith("/se2"):
            continue
        ok = [float(r["length"]) for r in other if r.get("exact") and r.get("feasible")]
        if ok:
            ref.append((float(np.median(ok)), name))
    if not ref:
        return text + "; no constrained planner found a feasible path to compare with."
    best_len, best_name = min(ref)
    saved = best_len - med
    verb = "shorter" if saved > 0 else "longer"
    return (text + f", {abs(saved):.2f} m ({100 * abs(saved) / best_len:.0f}%) {verb} than the "
            f"best constrained planner ({best_name}, median of its feasible paths "
            f"{best_len:.2f} m): the length it \"saves\" by cheating.")


def _world(rec: dict[str, Any], cache: dict[tuple[str, int], Any]) -> tuple[Any, Any]:
    from nhplan.vehicles import load_vehicle, vehicle
    from nhplan.world import load_scenarios

    spec = rec.get("spec") or {}
    key = (str(rec["map"]), int(rec.get("problem") or 0))
    if key not in cache:
        scen = load_scenarios(key[0], cell_size=spec.get("cell_size"))
        cache[key] = scen[key[1]].world
    world = cache[key]
    if spec.get("vehicle"):
        car = load_vehicle(spec["vehicle"])
    else:
        car = world.vehicle if world.vehicle is not None else vehicle("car")
    return world, car


def build_report(records: Sequence[dict[str, Any]], out_dir: str | Path,
                 title: str = "nhplan planner comparison", setup: str = "",
                 draw_paths: bool = True) -> dict[str, Path]:
    """Write ``report.html``, ``report.md`` and ``figures/*.png`` under ``out_dir``.

    Parameters
    ----------
    records
        Run records (any order within a map; maps appear in first-seen order).
    out_dir
        The comparison's folder.
    title, setup
        Heading and a line describing the comparison (the command line).
    draw_paths
        Draw the best path of each planner over the map (loads each map once).

    Returns
    -------
    dict
        ``{"html": path, "md": path}``.

    Examples
    --------
    >>> import tempfile
    >>> rec = {"map": "maps/open_field.yaml", "problem": 0, "planner": "rrt", "metric": "se2",
    ...        "seed": 0, "time_limit": 1.0, "status": "timeout", "exact": False}
    >>> with tempfile.TemporaryDirectory() as d:
    ...     paths = build_report([rec], d)
    ...     "<img" in paths["html"].read_text(), paths["md"].read_text().startswith("# ")
    (True, True)
    """
    from nhplan.render.mpl import figure_bytes
    from nhplan.render.report_figures import (
        best_paths_figure,
        box_plots_figure,
        success_figure,
    )

    out = Path(out_dir)
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    by_map: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        by_map.setdefault(str(r["map"]), []).append(r)
    h: list[str] = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>"
                    f"{html.escape(title)}</title><style>{_CSS}</style></head><body>",
                    f"<h1>{html.escape(title)}</h1>"]
    md: list[str] = [f"# {title}", ""]
    if setup:
        h.append(f"<p><code>{html.escape(setup)}</code></p>")
        md += [f"`{setup}`", ""]
    h.append(f"<p>{len(records)} runs on {len(by_map)} map(s). Time and length are over exact "
             "runs; 'feasible' is the verifier's verdict over runs with a path.</p>")
    md += [f"{len(records)} runs on {len(by_map)} map(s). Time and length are over exact runs; "
           "'feasible' is the verifier's verdict over runs with a path.", ""]
    cache: dict[tuple[str, int], Any] = {}
    used: set[str] = set()
    for m, recs in by_map.items():
        stem = Path(m).stem
        slug = stem if stem not in used else f"{stem}-{len(used)}"
        used.add(slug)
        groups: dict[str, list[dict[str, Any]]] = {}
        for r in recs:
            groups.setdefault(_label(r), []).append(r)
        h.append(f"<h2>{html.escape(stem)}</h2><p><code>{html.escape(m)}</code></p>")
        md += [f"## {stem}", "", f"`{m}`", ""]
        rows = summarize(recs)
        h.append("<table><tr>" + "".join(f"<th>{html.escape(t)}</th>" for _, t in _COLUMNS)
                 + "</tr>")
        for row in rows:
            h.append("<tr>" + "".join(f"<td>{html.escape(str(row[k]))}</td>" for k, _ in _COLUMNS)
                     + "</tr>")
        h.append("</table>")
        md.append("| " + " | ".join(t for _, t in _COLUMNS) + " |")
        md.append("|" + "---|" * len(_COLUMNS))
        for row in rows:
            md.append("| " + " | ".join(str(row[k]) for k, _ in _COLUMNS) + " |")
        md.append("")
        for label in groups:
            if label.endswith("/se2"):
                text = _cheat_text(label, groups[label], groups)
                if text:
                    h.append(f"<p class='cheat'>{html.escape(text)}</p>")
                    md += [f"> {text}", ""]
        limit = max(float(r.get("time_limit") or 0.0) for r in recs)
        figures = [("box", "time and length", box_plots_figure(groups, f"{stem}: exact runs")),
                   ("success", "success over time",
                    success_figure(groups, limit, f"{stem}: runs solved by time t"))]
        if draw_paths:
            first = min(int(r.get("problem") or 0) for r in recs)
            world, car = _world(next(r for r in recs if int(r.get("problem") or 0) == first),
                                cache)
            best = {label: _best([r for r in g if int(r.get("problem") or 0) == first])
                    for label, g in groups.items()}
            figures.append(("paths", "best path of each planner",
                            best_paths_figure(world, car, best,
                                              f"{stem}: best path of each planner (problem "
                                              f"{first}; red: not drivable)")))
        for kind, caption, fig in figures:
            data = figure_bytes(fig, "png", dpi=90)
            name = f"{slug}-{kind}.png"
            atomic_write_bytes(figdir / name, data)
            b64 = base64.b64encode(data).decode("ascii")
            h.append(f"<figure><img alt='{html.escape(stem)}: {caption}' "
                     f"src='data:image/png;base64,{b64}'><figcaption>{html.escape(caption)}"
                     "</figcaption></figure>")
            md += [f"![{stem}: {caption}](figures/{name})", ""]
    h.append("</body></html>")
    return {
        "html": atomic_write_text(out / "report.html", "\n".join(h) + "\n"),
        "md": atomic_write_text(out / "report.md", "\n".join(md) + "\n"),
    }
