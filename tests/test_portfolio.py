"""The ``portfolio`` planner: several planners in forked processes at once (real OMPL, FCL)."""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import nhplan
from nhplan import Planner
from nhplan.errors import InputError
from nhplan.planning.portfolio import MEMBERS, default_workers, members_for
from nhplan.planning.problem import PlannerConfig

REPO = Path(__file__).resolve().parents[1]
MAPS = REPO / "maps"


def new_children(before: set[str]) -> set[str]:
    """Child processes of this one that were not there ``before`` (other tests in this worker
    may keep helpers alive: a fork server, a browser)."""
    return set(_live_children()) - before


def _live_children() -> list[str]:
    me = str(os.getpid())
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[1] == me:
                out.append(entry.name)
    return out


def test_the_portfolio_names_its_members() -> None:
    world = nhplan.load_world(MAPS / "open_field.yaml")
    before = set(_live_children())
    r = nhplan.plan(world, planner="portfolio", seed=2, workers=2, time_limit=20.0,
                    planner_options={"stop": "first"})
    assert r.planner == "portfolio" and r.requested == "portfolio" and r.feasible
    s = r.stats
    assert s["workers"] == 2
    assert [m["planner"] for m in s["members"]] == list(MEMBERS["reeds_shepp"][:2])
    assert s["returned_member"] in MEMBERS["reeds_shepp"][:2]
    assert s["first_member"] in MEMBERS["reeds_shepp"][:2]
    lengths = [m["length"] for m in s["members"] if m["status"] == "exact"]
    assert r.length == pytest.approx(min(lengths), abs=1e-6)  # the shortest verified path
    assert s["first_solution_time"] == min(m["first_solution_time"] for m in s["members"]
                                           if m["first_solution_time"] is not None)
    assert json.loads(json.dumps(r.to_dict()))["stats"]["returned_member"] == s["returned_member"]
    assert not new_children(before)


def test_seeded_portfolio_runs_repeat_exactly() -> None:
    planner = Planner(nhplan.load_world(MAPS / "parallel_parking.yaml"), "car", planner="portfolio",
                      time_limit=30.0,
                      workers=2, planner_options={"stop": "first"})
    a, b = planner.plan(seed=4), planner.plan(seed=4)
    assert a.solved and a.stats["stopped_by"] != "time"
    assert np.array_equal(a.states, b.states)
    assert a.stats["returned_member"] == b.stats["returned_member"]
    # Picked by length and member order, never by arrival.
    assert [m["length"] for m in a.stats["members"]] == [m["length"] for m in b.stats["members"]]


def test_seeded_best_of_members_that_stop_by_themselves_repeats() -> None:
    planner = Planner(nhplan.load_world(MAPS / "open_field.yaml"), planner="portfolio",
                      time_limit=20.0, seed=1, workers=2,
                      planner_options={"members": ["rrtconnect", "rrt"]})
    a, b = planner.plan(), planner.plan()
    assert a.solved and a.stats["stopped_by"] != "time"
    assert all(m["status"] == "exact" for m in a.stats["members"])
    assert np.array_equal(a.states, b.states)


def test_unseeded_first_solution_stops_the_other_members() -> None:
    planner = Planner(nhplan.load_world(MAPS / "open_field.yaml"), planner="portfolio",
                      time_limit=20.0, workers=2,
                      planner_options={"members": ["rrtconnect", "bitstar"]}, simplify=False)
    before = set(_live_children())
    r = planner.plan()
    assert r.solved and r.feasible
    assert r.stats["returned_member"] == r.stats["first_member"]
    assert r.stats["wall_time"] < 15.0  # bitstar alone would use its whole budget
    assert not new_children(before)


def test_one_worker_is_the_first_member_alone() -> None:
    world = nhplan.load_world(MAPS / "parallel_parking.yaml")
    r = nhplan.plan(world, planner="portfolio", seed=1, workers=1, simplify=False,
                    time_limit=10.0)
    h = nhplan.plan(world, planner="hybrid-astar", seed=1, simplify=False, time_limit=10.0)
    assert r.stats["members"][0]["planner"] == "hybrid-astar" and r.stats["workers"] == 1
    assert np.array_equal(r.states, h.states)


def test_workers_and_members_are_checked() -> None:
    assert 1 <= default_workers() <= 4
    assert members_for(PlannerConfig(metric="dubins", workers=3)) == MEMBERS["dubins"][:3]
    world = nhplan.load_world(MAPS / "open_field.yaml")
    with pytest.raises(InputError) as err:
        Planner(world).resolved(planner="rrt", workers=2)
    assert err.value.field == "workers"
    for bad in (0, -1, 1.5, True):
        with pytest.raises(InputError, match="workers"):
            PlannerConfig(workers=bad)
    with pytest.raises(InputError, match="members"):
        nhplan.plan(world, planner="portfolio", planner_options={"members": ["aorrtc"]},
                    metric="dubins")
    with pytest.raises(InputError, match="stop"):
        nhplan.plan(world, planner="portfolio", planner_options={"stop": "soon"})


def test_cli_workers_option(tmp_path: Path) -> None:
    out = tmp_path / "r.json"
    proc = subprocess.run(
        [sys.executable, "-m", "nhplan_cli", "plan", str(MAPS / "open_field.yaml"), "--seed",
         "1", "--planner", "portfolio", "--workers", "1", "--time", "20", "--no-simplify",
         "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    d = json.loads(out.read_text())
    assert d["planner"] == "portfolio" and d["stats"]["workers"] == 1
    bad = subprocess.run(
        [sys.executable, "-m", "nhplan_cli", "plan", str(MAPS / "open_field.yaml"),
         "--planner", "portfolio", "--workers", "0"], capture_output=True, text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and "--workers" in bad.stderr


def test_auto_is_the_portfolio_with_hybrid_astar_in_this_process() -> None:
    world = nhplan.load_world(MAPS / "parallel_parking.yaml")
    before = set(_live_children())
    r = nhplan.plan(world, "car", seed=3, workers=2, time_limit=30.0, simplify=False)
    assert r.planner == "portfolio" and r.requested == "auto" and r.feasible
    s = r.stats
    assert [m["planner"] for m in s["members"]] == ["hybrid-astar", "aorrtc"]
    assert s["first_member"] in ("hybrid-astar", "aorrtc")
    assert s["returned_member"] in ("hybrid-astar", "aorrtc")
    assert r.length == pytest.approx(min(m["length"] for m in s["members"]
                                         if m["status"] == "exact"), abs=1e-6)
    d = json.loads(json.dumps(r.to_dict()))
    assert d["requested_planner"] == "auto" and d["stats"]["first_member"] == s["first_member"]
    assert not new_children(before)
    # the same seed and worker count give the same states
    again = nhplan.plan(world, "car", seed=3, workers=2, time_limit=30.0, simplify=False)
    assert s["stopped_by"] != "time", s["members"]
    assert np.array_equal(r.states, again.states)


def test_auto_on_one_worker_is_hybrid_astar_alone() -> None:
    world = nhplan.load_world(MAPS / "parallel_parking.yaml")
    one = nhplan.plan(world, "car", seed=1, workers=1, simplify=False, time_limit=10.0)
    alone = nhplan.plan(world, "car", planner="hybrid-astar", seed=1, simplify=False,
                        time_limit=10.0)
    assert one.planner == "hybrid-astar" and one.requested == "auto"
    assert np.array_equal(one.states, alone.states)
    spec, config = Planner(world, "car-trailer").resolved(workers=1)
    assert spec.name == "hybrid-astar" and config.workers is None
    assert Planner(world, "car").resolved(workers=2)[0].name == "portfolio"


def test_trailer_portfolio_deals_out_the_searches_and_repeats_with_a_seed() -> None:
    world = nhplan.load_world(MAPS / "tug_yard.yaml")
    tug = world.vehicle
    assert isinstance(tug, nhplan.CarWithTrailers)
    assert members_for(PlannerConfig(workers=2), tug) == ("hybrid-astar", "hybrid-astar")
    with pytest.raises(nhplan.InputError, match="members"):
        members_for(PlannerConfig(workers=2, planner_options={"members": ["aorrtc"]}), tug)
    lane = nhplan.load_world(MAPS / "trailer_lane.yaml")  # every search ends within seconds
    planner = Planner(lane, workers=2, time_limit=20.0)
    runs = [planner.plan(seed=4) for _ in range(2)]
    for r in runs:
        assert r.planner == "portfolio" and r.status is nhplan.Status.EXACT and r.feasible
        names = [m["planner"] for m in r.stats["members"]]
        assert names == ["hybrid-astar[1/2]", "hybrid-astar[2/2]"]
        assert r.stats["returned_member"] in names
    assert np.array_equal(runs[0].states, runs[1].states)
    # a share beyond the sequence (tug-2 runs 7 searches) is refused in one clear error
    alone = Planner(world, planner="hybrid-astar", time_limit=5.0)
    for share in ((7, 8), (2, 2), "0/2"):
        with pytest.raises(nhplan.InputError, match="articulated_share"):
            alone.plan(planner_options={"articulated_share": share})


def test_auto_hybrid_member_runs_in_this_process_and_the_time_reserve_is_reported() -> None:
    world = nhplan.load_world(MAPS / "open_field.yaml")
    planner = Planner(world, workers=2, time_limit=5.0)
    r = planner.plan(seed=2, simplify=False)
    assert r.solved
    assert r.stats["time_reserve"] > 0.0
    # the inline member began in this process (no fork between the call and its start), the
    # forked AORRTC member after its fork: both report when they started
    members = r.stats["members"]
    assert [m["planner"] for m in members] == ["hybrid-astar", "aorrtc"]
    assert min(m["started"] for m in members) >= 0.0


def test_cli_auto_takes_workers(tmp_path: Path) -> None:
    out = tmp_path / "r.json"
    proc = subprocess.run(
        [sys.executable, "-m", "nhplan_cli", "plan", str(MAPS / "open_field.yaml"), "--seed",
         "1", "--workers", "2", "--time", "20", "--no-simplify", "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    d = json.loads(out.read_text())
    assert d["planner"] == "portfolio" and d["requested_planner"] == "auto"
    assert d["stats"]["workers"] == 2 and d["stats"]["returned_member"] is not None


def _trailer_plan_in_daemon(queue: Any) -> None:
    world = nhplan.load_world(MAPS / "trailer_lane.yaml")
    r = Planner(world, workers=2, time_limit=20.0).plan(seed=1)
    queue.put((r.status.value, [m["planner"] for m in r.stats["members"]],
               len(r.stats["searches"])))


def test_in_a_daemonic_process_the_first_member_runs_alone_and_whole() -> None:
    # a daemonic process may not fork: a car with trailers then runs every search itself,
    # not only its share
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_trailer_plan_in_daemon, args=(queue,), daemon=True)
    proc.start()
    status, members, searches = queue.get(timeout=120)
    proc.join(30)
    assert status == "exact" and members == ["hybrid-astar"] and searches == 3
