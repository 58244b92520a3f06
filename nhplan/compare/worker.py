"""One comparison run inside its own process: load the problem, plan, measure, return a record.

:func:`measure` is what a run's process executes; the runner (:mod:`nhplan.compare.runner`)
starts one process per run from a fork server that has already imported this module (and with
it nhplan, OMPL, FCL and the compiled metric kernels), so a run pays a fork, not the imports.
"""

from __future__ import annotations

import math
import time
import traceback
from typing import Any

import numpy as np

from nhplan.compare.metrics import path_metrics
from nhplan.compare.records import RunSpec
from nhplan.verify import VIOLATION_NAMES

__all__ = ["MAX_PATH_POINTS", "empty_record", "measure", "preload"]

#: The most path points a record keeps for the report's pictures.
MAX_PATH_POINTS = 400
#: The most states whose clearance is measured (evenly spread along the path).
MAX_CLEARANCE_STATES = 600


def preload() -> None:
    """Import and warm everything a run needs (done once, in the fork server).

    Examples
    --------
    >>> preload()  # idempotent; the kernels load from the on-disk cache
    """
    import nhplan.collision.fcl_model
    import nhplan.planning.hybrid.solver
    import nhplan.planning.ompl.geometric  # noqa: F401
    from nhplan.metrics.warmup import warm_up

    warm_up()


def _problem(spec: RunSpec) -> Any:
    from nhplan.world import load_scenarios

    scenarios = load_scenarios(spec.map, cell_size=spec.cell_size)
    if not 0 <= spec.problem < len(scenarios):
        from nhplan.errors import InputError

        raise InputError(f"problem {spec.problem} not in 0..{len(scenarios) - 1}",
                         source=spec.map, field="problems")
    return scenarios[spec.problem].world


def _vehicle(spec: RunSpec, world: Any) -> Any:
    from nhplan.vehicles import load_vehicle, vehicle

    if spec.vehicle is not None:
        return load_vehicle(spec.vehicle)
    return world.vehicle if world.vehicle is not None else vehicle("car")


def _thin_path(result: Any) -> dict[str, Any]:
    states = np.asarray(result.states, dtype=float)
    dirs = np.asarray(result.directions).reshape(-1)
    n = len(states)
    bad = np.zeros(n, dtype=bool)
    ver = result.verification
    if ver is not None:
        for idx in ver.violation_indices.values():
            ii = np.asarray(list(idx), dtype=int)
            bad[ii[(ii >= 0) & (ii < n)]] = True
    stride = max(1, math.ceil(n / MAX_PATH_POINTS))
    keep = np.arange(0, n, stride)
    if n and keep[-1] != n - 1:
        keep = np.append(keep, n - 1)
    # a thinned point is flagged when any state it stands for was flagged
    flagged = [bool(bad[k : k + stride].any()) for k in keep.tolist()]
    return {
        "xy": np.round(states[keep, :2], 4).tolist(),
        "yaw": np.round(states[keep, 2], 5).tolist(),
        "gear": [int(d) for d in dirs[keep]] if len(dirs) == n else [1] * len(keep),
        "bad": flagged,
    }


def _clearance(planner: Any, result: Any) -> tuple[float, float]:
    states = np.asarray(result.states, dtype=float)
    if len(states) == 0:
        return math.nan, math.nan
    checker = planner.checker(0.0)
    dx = result.world.bounds.xmin - checker.world.bounds.xmin
    dy = result.world.bounds.ymin - checker.world.bounds.ymin
    idx = np.unique(np.linspace(0, len(states) - 1, min(len(states), MAX_CLEARANCE_STATES))
                    .round().astype(int))
    local = states[idx].copy()
    local[:, 0] -= dx
    local[:, 1] -= dy
    d = checker.clearance(local)
    return float(d.min()), float(d.mean())


def empty_record(spec: RunSpec) -> dict[str, Any]:
    """A record of ``spec`` with status ``error`` and no measurements (filled in by runs).

    Examples
    --------
    >>> rec = empty_record(RunSpec("maps/maze.yaml", 0, "rrt", "se2", 0, 1.0))
    >>> rec["status"], rec["length"], rec["exact"]
    ('error', None, False)
    """
    return {
        "map": spec.map, "problem": spec.problem, "planner": spec.planner, "metric": spec.metric,
        "seed": spec.seed, "time_limit": spec.time_limit, "status": "error", "exact": False,
        "planning_time": None, "first_solution_time": None, "wall_time": None,
        "length": None, "max_curvature": None, "normalized_curvature": None,
        "angle_over_length": None, "smoothness": None, "min_clearance": None,
        "mean_clearance": None, "cusps": None, "feasible": False,
        **{f"violation_{k}": None for k in VIOLATION_NAMES},
        "tree_vertices": None, "checker_calls": None, "stopped_by": None, "error": None,
        "violations": {}, "path": None, "resolved_planner": None,
        # where a run's time goes (not CSV columns): map and vehicle loading, the whole plan()
        # call (checkers, the planning child, verification), the verifier alone
        "load_time": None, "plan_call_time": None, "verify_time": None,
    }


def measure(spec: RunSpec) -> dict[str, Any]:
    """Run ``spec`` in this process and return its record (never raises).

    Parameters
    ----------
    spec
        The run.

    Returns
    -------
    dict
        The :data:`~nhplan.compare.records.FIELDS` values, ``violations`` and ``path``; a run
        that raised has status ``error`` and the message in ``error``.

    Examples
    --------
    >>> rec = measure(RunSpec("maps/open_field.yaml", 0, "hybrid-astar", "reeds_shepp", 1, 2.0))
    >>> rec["status"], rec["feasible"], rec["length"] > 0, rec["min_clearance"] > 0
    ('exact', True, True, True)
    """
    import nhplan

    t0 = time.perf_counter()
    rec = empty_record(spec)
    try:
        world = _problem(spec)
        car = _vehicle(spec, world)
        planner = nhplan.Planner(world, car, planner=spec.planner, metric=spec.metric,
                                 time_limit=spec.time_limit, seed=spec.seed)
        rec["load_time"] = time.perf_counter() - t0
        t_plan = time.perf_counter()
        result = planner.plan()
        rec["plan_call_time"] = time.perf_counter() - t_plan
        st = result.stats
        rec.update(
            status=result.status.value, exact=result.solved,
            planning_time=result.planning_time,
            first_solution_time=st.get("first_solution_time"),
            tree_vertices=st.get("tree_vertices"), checker_calls=st.get("checker_calls"),
            stopped_by=st.get("stopped_by"), error=st.get("error"),
            resolved_planner=result.planner, feasible=result.feasible,
        )
        if len(result.states):
            m = path_metrics(result.states, result.directions)
            m["cusps"] = int(result.cusps)
            rec.update(m)
            rec["min_clearance"], rec["mean_clearance"] = _clearance(planner, result)
            rec["violations"] = {k: int(v) for k, v in result.violations.items()}
            for k in VIOLATION_NAMES:
                rec[f"violation_{k}"] = int(result.violations.get(k, 0))
            rec["path"] = _thin_path(result)
        rec["verify_time"] = st.get("verify_time")
    except Exception as err:  # a record says what went wrong; the comparison goes on
        rec["status"] = "error"
        rec["error"] = f"{type(err).__name__}: {err}"
        rec["traceback"] = traceback.format_exc(limit=8)
    rec["wall_time"] = time.perf_counter() - t0
    return rec
