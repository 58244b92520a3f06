"""Records as an OMPL benchmark log: one experiment per map, one planner block per
(planner, metric), one line per run, in the format of ``ompl::tools::Benchmark`` logs.

OMPL's own reader (``ompl_benchmark_statistics.py``, which Planner Arena's databases come from)
reads these files into SQLite: the header lines are matched by their keywords (``Experiment``,
``Running on``, ``Starting at``, ``<<<|``/``|>>>`` blocks, ``... seconds per run`` ...), each
run property is a ``name TYPE`` line whose name becomes a column (words joined by ``_``), and
each run is one line of values each followed by ``"; "`` (an empty value is SQL ``NULL``).
OMPL's reader reads one experiment per file: ``logs/<map>.log`` holds each map's experiment and
``results.log`` all of them one after the other (the reader stops after the first).
The ``status`` enum keeps OMPL's ``PlannerStatus`` values and adds nhplan's ``no_solution`` and
``error``; :data:`STATUS_ENUM` maps nhplan's statuses to them.
"""

from __future__ import annotations

import datetime as dt
import math
import platform
import socket
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from nhplan.verify import VIOLATION_NAMES

__all__ = [
    "ENUM_VALUES", "PROPERTIES", "STATUS_ENUM", "format_log", "format_logs", "format_value",
]

#: The ``status`` enum: OMPL's ``PlannerStatus`` descriptions, then nhplan's two extra ones.
ENUM_VALUES: tuple[str, ...] = (
    "Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type", "Timeout",
    "Approximate solution", "Exact solution", "Crash", "Abort", "Infeasible",
    "No solution (search ended)", "Planner error",
)
#: nhplan status -> value of the ``status`` enum.
STATUS_ENUM: dict[str, int] = {
    "invalid_start": 1, "invalid_goal": 2, "timeout": 4, "approximate": 5, "exact": 6,
    "crash": 7, "no_solution": 10, "error": 11,
}

#: (log property "name TYPE", record field); SQLite columns are the names with ``_``.
PROPERTIES: tuple[tuple[str, str], ...] = (
    ("problem INTEGER", "problem"),
    ("seed INTEGER", "seed"),
    ("status ENUM", "status"),
    ("solved BOOLEAN", "exact"),
    ("approximate solution BOOLEAN", "approximate"),
    ("time REAL", "planning_time"),
    ("time to first solution REAL", "first_solution_time"),
    ("wall time REAL", "wall_time"),
    ("solution length REAL", "length"),
    ("max curvature REAL", "max_curvature"),
    ("normalized curvature REAL", "normalized_curvature"),
    ("angle over length REAL", "angle_over_length"),
    ("solution smoothness REAL", "smoothness"),
    ("solution clearance REAL", "min_clearance"),
    ("mean clearance REAL", "mean_clearance"),
    ("cusps INTEGER", "cusps"),
    ("correct solution BOOLEAN", "feasible"),
    *((f"violations {k} INTEGER", f"violation_{k}") for k in VIOLATION_NAMES),
    ("graph states INTEGER", "tree_vertices"),
    ("checker calls INTEGER", "checker_calls"),
)


def format_value(value: Any) -> str:
    """One value as the log (and the CSV) writes it: shortest round-trip floats, 0/1 booleans,
    an empty string for a missing or non-finite value.

    Examples
    --------
    >>> [format_value(v) for v in (0.1, True, 3, None, float("inf"), "exact")]
    ['0.1', '1', '3', '', '', 'exact']
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def _value(rec: dict[str, Any], field: str) -> str:
    if field == "status":
        return str(STATUS_ENUM.get(str(rec.get("status")), 0))
    if field == "approximate":
        return format_value(rec.get("status") == "approximate")
    return format_value(rec.get(field))


def _name(text: str) -> str:
    return "_".join(str(text).split()) or "unnamed"


def _experiment(name: str, records: Sequence[dict[str, Any]], setup: str, now: str) -> list[str]:
    by_planner: dict[str, list[dict[str, Any]]] = {}
    for rec in records:
        by_planner.setdefault(f"{rec['planner']}/{rec['metric']}", []).append(rec)
    seeds = sorted({int(r["seed"]) for r in records})
    limit = max((float(r["time_limit"]) for r in records), default=0.0)
    total = sum(float(r.get("wall_time") or 0.0) for r in records)
    runs = max((len(v) for v in by_planner.values()), default=0)
    lines = [
        f"nhplan version {_nhplan_version()}",
        f"Experiment {_name(name)}",
        "2 experiment properties",
        f"map TEXT = {records[0]['map'] if records else ''}",
        f"seeds TEXT = {','.join(str(s) for s in seeds)}",
        f"Running on {_name(socket.gethostname())}",
        f"Starting at {now}",
        "<<<|",
        *setup.splitlines(),
        "|>>>",
        "<<<|",
        f"{platform.machine()} {platform.processor() or platform.system()}",
        "|>>>",
        f"{seeds[0] if seeds else 0} is the random seed",
        f"{limit!r} seconds per run",
        "0 MB per run",
        f"{runs} runs per planner",
        f"{total!r} seconds spent to collect the data",
        "1 enum types",
        "status|" + "|".join(ENUM_VALUES),
        f"{len(by_planner)} planners",
    ]
    for planner, recs in by_planner.items():
        spec = recs[0]
        lines += [
            planner,
            "3 common properties",
            f"planner = {spec['planner']}",
            f"metric = {spec['metric']}",
            f"time limit = {float(spec['time_limit'])!r}",
            f"{len(PROPERTIES)} properties for each run",
            *(prop for prop, _ in PROPERTIES),
            f"{len(recs)} runs",
            *("".join(f"{_value(r, field)}; " for _, field in PROPERTIES) for r in recs),
            ".",
        ]
    return lines


def _nhplan_version() -> str:
    from nhplan import __version__

    return __version__


def format_logs(records: Iterable[dict[str, Any]], setup: str = "nhplan compare",
                now: dt.datetime | None = None) -> dict[str, str]:
    """One OMPL benchmark log per map (experiment name -> log text), in first-seen order.

    OMPL's reader takes one experiment per file, so each map's experiment is a file of its own
    (``logs/<name>.log``); :func:`format_log` is all of them, one after the other.

    Parameters
    ----------
    records
        Run records (:mod:`nhplan.compare.records`).
    setup
        Free text for each experiment's setup block (the command line, the vehicle).
    now
        The ``Starting at`` time (default: now, UTC).

    Examples
    --------
    >>> rec = {"map": "maps/maze.yaml", "problem": 0, "planner": "rrt", "metric": "se2",
    ...        "seed": 0, "time_limit": 1.0, "status": "exact", "exact": True, "length": 12.5}
    >>> logs = format_logs([rec, {**rec, "map": "maps/bay_parking.yaml"}])
    >>> list(logs), logs["maze"].splitlines()[1]
    (['maze', 'bay_parking'], 'Experiment maze')
    """
    stamp = (now or dt.datetime.now(dt.UTC)).strftime("%Y-%m-%d %H:%M:%S")
    groups: dict[str, list[dict[str, Any]]] = {}
    for rec in records:
        groups.setdefault(str(rec["map"]), []).append(rec)
    out: dict[str, str] = {}
    for m, recs in groups.items():
        stem = _name(Path(m).stem)
        name = stem if stem not in out else f"{stem}_{len(out)}"
        lines = _experiment(name, recs, setup.replace("|>>>", "| >>>"), stamp)
        out[name] = "\n".join(lines) + "\n"
    return out


def format_log(records: Iterable[dict[str, Any]], setup: str = "nhplan compare",
               now: dt.datetime | None = None) -> str:
    """Every map's experiment (:func:`format_logs`), one after the other, in one text.

    Examples
    --------
    >>> rec = {"map": "maps/maze.yaml", "problem": 0, "planner": "rrt", "metric": "se2",
    ...        "seed": 0, "time_limit": 1.0, "status": "exact", "exact": True, "length": 12.5}
    >>> log = format_log([rec])
    >>> log.splitlines()[1], "rrt/se2" in log, log.count("; ") == len(PROPERTIES)
    ('Experiment maze', True, True)
    """
    return "".join(format_logs(records, setup, now).values())
