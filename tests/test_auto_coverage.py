"""The default planner solves whatever a single nhplan planner solves (TPCAP 1-12, shipped maps,
Bench-MR's polygon worlds read by nhplan's SVG reader).

The SVG worlds have no start and goal: each gets a pair drawn with a fixed seed among the car
poses free by 0.3 m that lie at least 40 percent of the bounds' diagonal apart.

For every problem and seed, each geometric and curve-based planner that plans over
Reeds-Shepp for the problem's vehicle runs with the same time limit; any (problem, seed) one
of them solves, ``auto`` must solve too, with a path the independent verifier accepts.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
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


BENCH_MR = REPO / "data" / "scenarios" / "bench-mr" / "polygon_mazes_master"
#: Bench-MR's polygon worlds (car.svg and warehouse_robot.svg are robot outlines, not worlds).
SVG_WORLDS = ("parking1", "parking2", "parking3", "warehouse", "warehouse2")


def _problems() -> list[tuple[str, Path]]:
    tp = [(f"Case{k}", REPO / "data" / "scenarios" / "tpcap" / f"Case{k}.csv")
          for k in range(1, 13)]
    maps = [(p.stem, p) for p in sorted((REPO / "maps").glob("*.yaml"))]
    svgs = [(name, BENCH_MR / f"{name}.svg") for name in SVG_WORLDS]
    return tp + maps + svgs


def _with_ends(world: nhplan.World) -> nhplan.World:
    """``world`` with the car and, where it has none, a seeded free start and goal."""
    if world.start is not None and world.goal is not None:
        return world
    from nhplan.collision import CollisionChecker

    car = nhplan.vehicles.vehicle("car")
    checker = CollisionChecker(world, car, margin=0.3)
    b = world.bounds
    rng = np.random.default_rng(7)
    free: list[np.ndarray] = []
    while len(free) < 2:
        q = np.array([rng.uniform(b.xmin, b.xmax), rng.uniform(b.ymin, b.ymax),
                      rng.uniform(-np.pi, np.pi)])
        far = not free or np.hypot(*(q[:2] - free[0][:2])) >= 0.4 * np.hypot(
            b.xmax - b.xmin, b.ymax - b.ymin)
        if far and bool(np.asarray(checker.is_valid(q[None]))[0]):
            free.append(q)
    return replace(world, start=nhplan.Pose(*free[0]), goal=nhplan.Pose(*free[1]), vehicle=car)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "path"), _problems(), ids=[n for n, _ in _problems()])
def test_auto_solves_every_problem_some_single_planner_solves(name: str, path: Path) -> None:
    world = _with_ends(nhplan.load_world(path))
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
