"""The default planner solves whatever a single nhplan planner solves (TPCAP 1-12, shipped maps).

For every problem and seed, each geometric and curve-based planner that plans over
Reeds-Shepp for the problem's vehicle runs with the same time limit; any (problem, seed) one
of them solves, ``auto`` must solve too, with a path the independent verifier accepts.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import nhplan
from nhplan.planning.registry import SPECS

REPO = Path(__file__).resolve().parents[1]
TIME = 3.0
SEEDS = (1, 2, 3)
#: Every single planner over Reeds-Shepp except the default and the portfolio themselves;
#: the control-based planners are left out: they do not plan to an exact goal pose.
SINGLE = sorted(n for n, s in SPECS.items() if "reeds_shepp" in s.metrics
                and s.family in ("ompl-geometric", "hybrid-astar", "curve-rrt"))


def _problems() -> list[tuple[str, Path]]:
    tp = [(f"Case{k}", REPO / "data" / "scenarios" / "tpcap" / f"Case{k}.csv")
          for k in range(1, 13)]
    maps = [(p.stem, p) for p in sorted((REPO / "maps").glob("*.yaml"))]
    return tp + maps


@pytest.mark.slow
@pytest.mark.parametrize(("name", "path"), _problems(), ids=[n for n, _ in _problems()])
def test_auto_solves_every_problem_some_single_planner_solves(name: str, path: Path) -> None:
    world = nhplan.load_world(path)
    if world.start is None or world.goal is None or not isinstance(world.vehicle, nhplan.Car):
        pytest.skip("no car problem in this map")
    for seed in SEEDS:
        auto = nhplan.plan(world, seed=seed, time_limit=TIME)
        if auto.solved:
            assert auto.feasible, (name, seed)
            continue
        solvers = []
        for planner in SINGLE:
            r = nhplan.plan(world, planner=planner, seed=seed, time_limit=TIME)
            if r.solved and r.feasible:
                solvers.append(planner)
        assert not solvers, f"{name} seed {seed}: auto {auto.status.value}, solved by {solvers}"
