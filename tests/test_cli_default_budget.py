"""``nhplan plan`` without ``--time``: the wall-clock default budget, its extensions, and the
shipped ``tug_yard`` map it must solve (real command, real planner; nothing here times itself).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from nhplan_cli import plan as plan_cmd
from nhplan_cli.budget import DEFAULT_BUDGET, EXIT_RESERVE, EXTENSIONS, MIN_PLAN, process_age
from nhplan_cli.main import main
from nhplan_cli.track import CONTROLLER_NAMES
from test_cli import nhplan as run_cli

import nhplan
from nhplan.planning.planner import Planner

REPO = Path(__file__).resolve().parents[1]
TUG = REPO / "maps" / "tug_yard.yaml"


def _check_tug(seed: int, tmp_path: Path) -> None:
    out = tmp_path / f"tug{seed}.json"
    proc = run_cli("plan", TUG, "--seed", str(seed), "--out", out, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    assert data["status"] == "exact" and data["planner"] in ("portfolio", "hybrid-astar")
    stats = data["stats"]
    if data["planner"] == "portfolio":  # on 2 cores: Hybrid A* searches share the workers
        # the shorter path wins: the reference lattice's (member 1) or, when its greedy search
        # ends within the budget, the finer lattice's (member 2; 40.1 m against 53.9 m)
        assert stats["returned_member"] in ("hybrid-astar[1/2]", "hybrid-astar[2/2]")
        assert stats["members"][0]["status"] == "exact"
    # the returned member's greedy first search finds the path itself (before, it spent
    # 2,200-2,400 expansions round the goal and the default ended timeout)
    assert stats["searches"][0]["ended"] == "found"
    assert stats["first_solution_expansions"] <= 1000
    budget = stats["default_budget"]
    assert budget["wall_seconds"] == DEFAULT_BUDGET and budget["extensions"] in (0, 1, 2)


def test_default_budget_solves_tug_yard(tmp_path: Path) -> None:
    _check_tug(1, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3])
def test_default_budget_solves_tug_yard_every_seed(seed: int, tmp_path: Path) -> None:
    _check_tug(seed, tmp_path)


def test_tug_first_search_is_short() -> None:
    """Deterministic: the articulated search does not depend on the seed or the clock."""
    world = nhplan.load_world(str(TUG))
    r = Planner(world, None, planner="hybrid-astar", simplify=False, time_limit=60).plan()
    assert r.status.value == "exact" and r.feasible
    assert r.stats["searches"] == [{"expansions": r.stats["expansions"], "ended": "found"}]
    assert r.stats["expansions"] < 600


def test_default_budget_counts_from_the_start(tmp_path: Path) -> None:
    out = tmp_path / "p.json"
    proc = run_cli("plan", REPO / "maps" / "parallel_parking.yaml", "--seed", "1",
                 "--workers", "1", "--out", out, timeout=120)
    assert proc.returncode == 0, proc.stderr
    budget = json.loads(out.read_text())["stats"]["default_budget"]
    # the planner got what the imports, the map and the kernels left of the budget (or the
    # floor): the limit was computed a moment before start_to_plan was read
    assert budget["start_to_plan"] > 0.0
    left = DEFAULT_BUDGET - EXIT_RESERVE - budget["start_to_plan"]
    assert budget["time_limit"] == MIN_PLAN or left <= budget["time_limit"] <= left + 0.05


def test_explicit_time_is_the_planner_limit(tmp_path: Path) -> None:
    out = tmp_path / "p.json"
    proc = run_cli("plan", REPO / "maps" / "parallel_parking.yaml", "--seed", "1", "--time", "3",
                 "--workers", "1", "--out", out, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "default_budget" not in json.loads(out.read_text())["stats"]


def test_a_default_budget_without_a_path_plans_again(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
) -> None:
    # a budget of a millisecond ends before Hybrid A* has even set up: the command plans again
    monkeypatch.setattr(plan_cmd, "time_left", lambda started: 1e-3)
    out = tmp_path / "p.json"
    code = main(["plan", str(REPO / "maps" / "parallel_parking.yaml"), "--seed", "1",
                 "--workers", "1", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert f"planning up to {EXTENSIONS[0]:g} s more" in err
    stats = json.loads(out.read_text())["stats"]
    assert stats["default_budget"]["extensions"] == 1 and stats["default_budget"]["time_limit"]


def test_process_age() -> None:
    age = process_age()
    assert age is not None and 0.0 < age < 3600  # this test process started before it


def test_plan_does_not_import_tracking(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "nhplan_cli", "plan", "--help"],
        capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    modules = {ln.split("|")[-1].strip() for ln in proc.stderr.splitlines() if "|" in ln}
    assert "nhplan.planning" in modules  # the importtime lines were parsed
    assert not {m for m in modules if m.startswith(("nhplan.tracking", "scipy.linalg"))}


def test_controller_names_match_the_controllers() -> None:
    from nhplan.tracking.controllers import CONTROLLERS

    assert tuple(CONTROLLERS) == CONTROLLER_NAMES
