"""What ``nhplan plan`` prints and exports: the summary line, the ``-v`` table, why a start or
goal is invalid, why a path is not drivable, and the CSV and GeoJSON files.

CSV columns (one row per state, in path order; ``docs/result.schema.json`` has the same per-state
arrays in the JSON):

=============  ==================================================================================
``x``, ``y``   rear-axle centre (m)
``yaw``        heading (rad, counter-clockwise from +x, in [-pi, pi))
``gear``       ``1`` forward, ``-1`` reverse: the gear of the motion leaving the state
``s``          arc length from the start (m)
``curvature``  signed steering curvature of the motion leaving the state (1/m; positive = wheels
               turned left)
=============  ==================================================================================

A GeoJSON file (``.geojson``) is a ``FeatureCollection`` in the map's own metric coordinates (no
geographic reference system): one ``LineString`` feature per gear segment (properties
``gear``, ``start``, ``end``, ``length``), a ``Point`` per cusp, and the start and goal points;
the collection's ``properties`` hold status, planner, metric, length, cusps and vehicle name.
"""

from __future__ import annotations

import csv
import io
import json
import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.planning.result import Result

__all__ = [
    "CSV_COLUMNS",
    "OUT_TYPES",
    "encode_result",
    "invalid_reason",
    "not_drivable_reason",
    "stats_table",
    "summary_line",
    "to_csv",
    "to_geojson",
]

#: Columns of ``--out path.csv``.
CSV_COLUMNS = ("x", "y", "yaw", "gear", "s", "curvature")

#: What each verifier violation means, for a newcomer.
_MEANING = {
    "collision": "footprint overlaps an obstacle",
    "out_of_bounds": "footprint leaves the map's bounds",
    "curvature": "turns tighter than the vehicle's minimum turning radius",
    "sideways": "moves sideways, which a car cannot",
    "gear": "changes gear in the middle of a motion",
    "gap": "consecutive states too far apart",
    "start": "does not begin at the start",
    "goal": "does not end at the goal",
}


def summary_line(result: Result, unit: str | None = None) -> str:
    """The one line ``nhplan plan`` prints: outcome, length, cusps, states, time, verdict,
    planner and metric, and the unit the command line's headings were read in.

    Examples
    --------
    >>> from nhplan.planning.result import _example_result
    >>> print(summary_line(_example_result([[0, 0, 0], [1, 0, 0]]), "degrees"))
    ... # doctest: +NORMALIZE_WHITESPACE
    exact: length 1.00 m, 0 cusps, 2 states, 0.00 s, not verified,
    headings read in degrees [example, reeds_shepp]
    """
    unit_text = f"headings read in {unit}" if unit else "headings from the map file"
    tail = f"{unit_text} [{result.planner}, {result.metric}]"
    if len(result.states) == 0:
        return f"{result.status.value}: no path ({result.planning_time:.2f} s), {tail}"
    if result.verification is None:
        verdict = "not verified"
    elif result.feasible:
        verdict = "drivable (verified)"
    else:
        viol = ", ".join(f"{k} {v}" for k, v in result.violations.items() if v)
        verdict = f"NOT drivable ({viol})"
    return (
        f"{result.status.value}: length {result.length:.2f} m, "
        f"{result.cusps} cusp{'' if result.cusps == 1 else 's'}, "
        f"{len(result.states)} states, {result.planning_time:.2f} s, {verdict}, {tail}"
    )


def not_drivable_reason(result: Result) -> str:
    """Why the verifier rejected a path, one phrase per violation kind.

    Examples
    --------
    >>> from types import SimpleNamespace as N
    >>> print(not_drivable_reason(N(violations={"sideways": 845, "collision": 0})))
    sideways at 845 states (moves sideways, which a car cannot)
    """
    parts = [
        f"{k} at {v} state{'s' if v != 1 else ''} ({_MEANING.get(k, k)})"
        for k, v in result.violations.items()
        if v
    ]
    return "; ".join(parts) or "the verifier rejected it"


def invalid_reason(result: Result) -> str | None:
    """For an ``invalid_start`` or ``invalid_goal`` result: what the footprint collides with.

    Examples
    --------
    >>> from types import SimpleNamespace as N
    >>> invalid_reason(N(status=N(value="exact"))) is None
    True
    """
    which = {"invalid_start": "start", "invalid_goal": "goal"}.get(result.status.value)
    if which is None:
        return None
    from nhplan.world.clearance import describe_conflicts, footprint_conflicts

    pose = result.start if which == "start" else result.goal
    conflicts = footprint_conflicts(result.world, result.vehicle, pose)
    return (
        f"the {which} ({pose.x:.4g}, {pose.y:.4g}, {pose.yaw:.3f} rad) footprint of "
        f"{result.vehicle.name} {describe_conflicts(conflicts)}"
    )


def _value(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return "-" if not math.isfinite(v) else f"{v:.4g}"
    if isinstance(v, (list, tuple, dict)):
        text = json.dumps(v, default=str)
        return text if len(text) <= 60 else text[:57] + "..."
    return str(v)


def stats_table(stats: dict[str, Any]) -> list[str]:
    """``stats`` as aligned ``name  value`` lines (times in s), long values shortened: the
    full stats are in the JSON.

    Examples
    --------
    >>> for line in stats_table({"setup_time": 0.01234, "stopped_by": "planner"}):
    ...     print(line)
      setup_time  0.01234 s
      stopped_by  planner
    """
    if not stats:
        return []
    width = max(len(str(k)) for k in stats)
    lines = []
    for k, v in stats.items():
        unit = " s" if str(k).endswith("_time") and isinstance(v, (int, float)) else ""
        lines.append(f"  {k!s:<{width}}  {_value(v)}{unit}")
    return lines


#: File types ``--out`` writes, by extension.
OUT_TYPES = (".json", ".csv", ".geojson")


def encode_result(result: Result, path: str, map_path: str | None = None) -> bytes:
    """The bytes of ``--out path``: JSON (the schema), CSV or GeoJSON by the extension.

    Examples
    --------
    >>> from nhplan.planning.result import _example_result
    >>> encode_result(_example_result([[0, 0, 0], [1, 0, 0]]), "p.csv").splitlines()[0]
    b'x,y,yaw,gear,s,curvature'
    """
    ext = path[path.rfind("."):].lower() if "." in path else ""
    if ext == ".csv":
        return to_csv(result).encode("utf-8")
    data = to_geojson(result) if ext == ".geojson" else result.to_dict(map_path)
    return json.dumps(data, allow_nan=False).encode("utf-8") + b"\n"


def to_csv(result: Result) -> str:
    """The path as CSV text with the :data:`CSV_COLUMNS` (only a header without a path).

    Examples
    --------
    >>> from nhplan.planning.result import _example_result
    >>> print(to_csv(_example_result([[0, 0, 0], [1, 0, 0]])), end="")
    x,y,yaw,gear,s,curvature
    0,0,0,1,0,0
    1,0,0,1,1,0
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    st, dirs, s, k = result.states, result.directions, result.s, result.curvature
    for i in range(len(st)):
        w.writerow([f"{st[i, 0]:.10g}", f"{st[i, 1]:.10g}", f"{st[i, 2]:.10g}", int(dirs[i]),
                    f"{s[i]:.10g}", f"{k[i]:.10g}"])
    return buf.getvalue()


def to_geojson(result: Result) -> dict[str, Any]:
    """The path as a GeoJSON ``FeatureCollection`` (map coordinates, metres).

    Examples
    --------
    >>> from nhplan.planning.result import _example_result
    >>> g = to_geojson(_example_result([[0, 0, 0], [1, 0, 0], [0, 0, 0]]))
    >>> [f["properties"]["kind"] for f in g["features"]]
    ['forward', 'reverse', 'cusp', 'start', 'goal']
    """
    xy = [[float(x), float(y)] for x, y in result.states[:, :2]] if len(result.states) else []
    features: list[dict[str, Any]] = []
    for seg in result.segments:
        features.append({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": xy[seg.start : seg.end + 1]},
            "properties": {"kind": "forward" if seg.gear > 0 else "reverse", **seg.to_dict()},
        })
    for n, i in enumerate(result.cusp_indices.tolist()):
        features.append({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": xy[i]},
            "properties": {"kind": "cusp", "index": i, "number": n + 1},
        })
    for kind, pose in (("start", result.start), ("goal", result.goal)):
        features.append({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [pose.x, pose.y]},
            "properties": {"kind": kind, "yaw": pose.yaw},
        })
    length = result.length
    return {
        "type": "FeatureCollection",
        "properties": {
            "status": result.status.value,
            "planner": result.planner,
            "metric": result.metric,
            "length": length if math.isfinite(length) else None,
            "cusps": int(result.cusps),
            "vehicle": result.vehicle.name,
            "units": "metres, map coordinates (no geographic reference)",
        },
        "features": features,
    }
