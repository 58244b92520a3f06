"""Comparison runner speed: 2 workers against 1 on a fixed set of runs, the overhead per run,
and how long the tables and the report of a 1,000-run comparison take to build.

- ``speedup``: wall time of the fixed runs with 1 worker divided by that with 2 (target >= 1.7
  on a 2-core machine).  The runs are work-bound (seeded RRT-Connect stops at its first
  solution), so a loaded core cannot hide behind a clock that keeps running.
- ``overhead_per_run_s``: per run, the parent's wall time for the whole run (process start from
  the fork server, map load, collision set-up, verification, metrics, hand-back) minus the
  planner's own ``planning_time``; mean over the runs of the 1-worker pass (target < 0.3 s).
- ``report_1000_s``: ``write_tables`` (CSV, OMPL log, SQLite through OMPL's reader) plus
  ``build_report`` over 1,000 synthetic records on two maps (target < 10 s).

Prints one line per measurement, then one JSON line last.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from nhplan.compare.records import RunSpec  # noqa: E402
from nhplan.compare.report import build_report  # noqa: E402
from nhplan.compare.runner import run_one, run_specs  # noqa: E402
from nhplan.compare.store import write_tables  # noqa: E402
from nhplan.verify import VIOLATION_NAMES  # noqa: E402

#: Work-bound runs: seeded RRT-Connect stops at its first solution, not at the clock (each run's
#: ``stopped_by`` is checked to be "planner"), so a slower core cannot be hidden by a clock.
RUNS = [
    RunSpec(str(REPO / f"maps/{m}.yaml"), 0, "rrtconnect", "reeds_shepp", s, 20.0)
    for m in ("parallel_parking", "bay_parking", "narrow_corridor") for s in range(4)
]


#: Mean seconds per run of each part of the overhead (filled by scaling()).
PARTS: dict[str, float] = {}


def scaling() -> tuple[float, float, float, float]:
    with tempfile.TemporaryDirectory() as d:
        run_specs(RUNS[:1], Path(d) / "warm")  # start the fork server (imports, kernels) once
        over = []
        parts: dict[str, list[float]] = {"process_start": [], "load": [], "verify": [],
                                         "plan_call_beyond_planning": []}
        t0 = time.perf_counter()
        for spec in RUNS:
            t = time.perf_counter()
            rec = run_one(spec)
            assert rec is not None and rec["stopped_by"] == "planner", rec["stopped_by"]
            plan = float(rec["planning_time"] or 0.0)
            over.append(time.perf_counter() - t - plan)
            parts["process_start"].append(float(rec["process_start_time"]))
            parts["load"].append(float(rec["load_time"]))
            parts["verify"].append(float(rec["verify_time"] or 0.0))
            parts["plan_call_beyond_planning"].append(float(rec["plan_call_time"]) - plan)
        PARTS.update({k: round(float(np.mean(v)), 4) for k, v in parts.items()})
        one = time.perf_counter() - t0
        t0 = time.perf_counter()
        run_specs(RUNS, Path(d) / "two", workers=2)
        two = time.perf_counter() - t0
    return one, two, one / two, float(np.mean(over))


def synthetic(n: int = 1000) -> list[dict[str, object]]:
    rng = np.random.default_rng(0)
    maps = [str(REPO / "maps/parallel_parking.yaml"), str(REPO / "maps/maze.yaml")]
    planners = [("hybrid-astar", "reeds_shepp"), ("rrtstar", "reeds_shepp"),
                ("bitstar", "reeds_shepp"), ("rrtconnect", "dubins"), ("prm", "se2")]
    out: list[dict[str, object]] = []
    per = n // (len(maps) * len(planners))
    for m in maps:
        for p, metric in planners:
            for seed in range(per):
                exact = bool(rng.random() < 0.8)
                k = 60
                xy = np.column_stack([np.linspace(2, 18, k), 5 + rng.normal(0, 0.3, k)])
                rec: dict[str, object] = {
                    "map": m, "problem": 0, "planner": p, "metric": metric, "seed": seed,
                    "time_limit": 1.0, "status": "exact" if exact else "timeout",
                    "exact": exact, "planning_time": float(rng.uniform(0.05, 1.0)),
                    "first_solution_time": float(rng.uniform(0.01, 0.5)),
                    "wall_time": float(rng.uniform(0.1, 1.2)),
                    "length": float(rng.uniform(15, 30)) if exact else None,
                    "max_curvature": float(rng.uniform(0.1, 0.3)),
                    "normalized_curvature": 1.0, "angle_over_length": 0.1, "smoothness": 0.5,
                    "min_clearance": 0.3, "mean_clearance": 1.0, "cusps": int(rng.integers(3)),
                    "feasible": exact and metric != "se2",
                    **{f"violation_{v}": 0 for v in VIOLATION_NAMES},
                    "tree_vertices": 100, "checker_calls": 1000, "stopped_by": "planner",
                    "violations": {"sideways": 5} if metric == "se2" else {},
                    "path": {"xy": xy.tolist(), "gear": [1] * k,
                             "bad": [bool(metric == "se2" and 20 < i < 30) for i in range(k)]}
                    if exact else None,
                    "spec": {"vehicle": None, "cell_size": None},
                }
                out.append(rec)
    return out


def report_time() -> float:
    recs = synthetic()
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        write_tables(recs, d)
        build_report(recs, d)
        return time.perf_counter() - t0


def _load() -> float:
    try:
        return float(Path("/proc/loadavg").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return float("nan")


def main() -> None:
    load = _load()  # other work on the machine takes cores from both passes
    one, two, speedup, overhead = scaling()
    print(f"{len(RUNS)} runs: 1 worker {one:.2f} s, 2 workers {two:.2f} s, speedup "
          f"{speedup:.2f}x (target >= 1.7)")
    print(f"overhead per run {overhead:.3f} s (target < 0.3); mean parts: "
          + ", ".join(f"{k} {v:.3f} s" for k, v in PARTS.items()))
    rep = report_time()
    print(f"1,000-run tables and report {rep:.2f} s (target < 10)")
    print(json.dumps({
        "benchmark": "compare_scaling", "runs": len(RUNS), "one_worker_s": round(one, 3),
        "two_workers_s": round(two, 3), "speedup": round(speedup, 3),
        "overhead_per_run_s": round(overhead, 4), "overhead_parts_s": PARTS,
        "report_1000_s": round(rep, 3),
        "cores": len(os.sched_getaffinity(0)), "load_average_1min_before": load,
        "ok": bool(speedup >= 1.7 and overhead < 0.3 and rep < 10),
    }))


if __name__ == "__main__":
    main()
