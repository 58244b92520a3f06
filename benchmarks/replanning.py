"""Per-call overhead of re-planning with a kept :class:`nhplan.Planner` against fresh ``plan()``.

Vehicle software re-plans from where the car is now.  For each problem (TPCAP Case 1 and the
shipped ``open_field`` map) and planner (Hybrid A*'s raw search path, RRT-Connect), a first plan
gives a path; then ``--replans`` queries start from poses spaced along that path towards the
same goal.  The same queries go once through one kept ``Planner`` and (``--fresh`` of them)
through a fresh ``nhplan.plan()`` each, in the same run.  Overhead per call is reported two
ways: wall time minus ``planning_time`` (everything outside the planner's own work: collision
model, start/goal checks, the forked child, verification) and wall time minus the search alone
(``stats["search_time"]``; for these first-solution settings, set-up and polishing are small).
The target is an overhead of at most 20 ms per call with the kept planner.

Run: ``.venv/bin/python benchmarks/replanning.py [--replans 100] [--fresh 20]``.  The last line
of stdout is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

import nhplan

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = {
    "tpcap_case1": ROOT / "data" / "scenarios" / "tpcap" / "Case1.csv",
    "open_field": ROOT / "maps" / "open_field.yaml",
}
PLANNERS: dict[str, dict[str, Any]] = {
    "hybrid-astar": {"planner": "hybrid-astar", "simplify": False},
    "rrtconnect": {"planner": "rrtconnect", "simplify": False},
}


def _starts(world: nhplan.World, settings: dict[str, Any], n: int) -> list[np.ndarray]:
    """Start poses spaced along a first path (the car moving along its plan)."""
    first = nhplan.plan(world, seed=1, time_limit=10.0, **settings)
    if not first.solved:
        raise SystemExit(f"no first path for {world.name} with {settings['planner']}")
    states = first.states[: max(2, int(0.8 * len(first.states)))]
    idx = np.linspace(0, len(states) - 1, n).astype(int)
    return [states[i] for i in idx]


def _measure(results: list[tuple[float, nhplan.Result]]) -> dict[str, float]:
    walls = [w for w, _ in results]
    over_plan = [w - r.planning_time for w, r in results]
    over_search = [w - float(r.stats["search_time"] or 0.0) for w, r in results]
    return {
        "calls": len(results),
        "solved": sum(r.solved for _, r in results),
        "median_wall_ms": 1e3 * statistics.median(walls),
        "median_overhead_ms": 1e3 * statistics.median(over_plan),
        "p90_overhead_ms": 1e3 * float(np.percentile(over_plan, 90)),
        "median_wall_minus_search_ms": 1e3 * statistics.median(over_search),
    }


def run(replans: int, fresh: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for pname, path in PROBLEMS.items():
        world = nhplan.load_world(path)
        for name, settings in PLANNERS.items():
            starts = _starts(world, settings, replans)
            planner = nhplan.Planner(world, time_limit=10.0, **settings)
            kept = []
            for i, s in enumerate(starts):
                t = time.perf_counter()
                r = planner.plan(start=s, seed=i)
                kept.append((time.perf_counter() - t, r))
            new = []
            for i, s in enumerate(starts[:fresh]):
                t = time.perf_counter()
                r = nhplan.plan(world, start=s, seed=i, time_limit=10.0, **settings)
                new.append((time.perf_counter() - t, r))
            row = {"kept_planner": _measure(kept), "fresh_plan": _measure(new)}
            row["overhead_ratio_fresh_over_kept"] = (
                row["fresh_plan"]["median_overhead_ms"]
                / max(row["kept_planner"]["median_overhead_ms"], 1e-9)
            )
            key = f"{pname}/{name}"
            out[key] = row
            k, f = row["kept_planner"], row["fresh_plan"]
            print(f"{key:28s} kept: wall {k['median_wall_ms']:7.1f} ms, overhead "
                  f"{k['median_overhead_ms']:6.1f} ms (p90 {k['p90_overhead_ms']:6.1f}), "
                  f"wall-search {k['median_wall_minus_search_ms']:6.1f} ms, solved "
                  f"{k['solved']}/{k['calls']} | fresh plan(): overhead "
                  f"{f['median_overhead_ms']:6.1f} ms "
                  f"({row['overhead_ratio_fresh_over_kept']:.1f}x)")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--replans", type=int, default=100)
    ap.add_argument("--fresh", type=int, default=20)
    args = ap.parse_args()
    results = run(args.replans, args.fresh)
    worst = max(r["kept_planner"]["median_overhead_ms"] for r in results.values())
    print(json.dumps({"benchmark": "replanning", "replans": args.replans, "fresh": args.fresh,
                      "worst_median_overhead_ms": worst, "target_ms": 20.0,
                      "results": results}))


if __name__ == "__main__":
    main()
