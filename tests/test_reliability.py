"""Reliability: a small soak, planning children killed mid-plan, Ctrl-C, and threads."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import nhplan
from nhplan import Status

REPO = Path(__file__).resolve().parents[1]
MAZE = REPO / "maps" / "maze.yaml"


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            out.append(int(entry))
    return out


def _as_from_a_terminal() -> None:
    """Run in the child before exec: Ctrl-C's default action, as a terminal's foreground job has.

    A job started in the background by a non-interactive shell (``make test &``, ``nohup``)
    inherits SIGINT *ignored*, and a Python started like that never installs its
    KeyboardInterrupt handler, so it would rightly ignore the Ctrl-C these tests send.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_a_small_soak_leaves_nothing_behind() -> None:
    proc = subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / "soak.py"), "--plans", "30", "--warmup", "10",
         "--seed", "3"],
        capture_output=True, text=True, timeout=600, cwd=REPO,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    assert data["crashes"] == 0, data["crash_examples"]
    assert data["plans"] >= 25
    assert data["exact_verified_share"] in (None, 1.0)
    assert data["children_left"] == 0 and data["fds_left"] == 0
    assert "Traceback" not in proc.stderr and "leaked" not in proc.stderr


def test_a_planning_child_killed_mid_plan_is_an_error_status() -> None:
    world = nhplan.load_world(MAZE)
    for sig in (signal.SIGKILL, signal.SIGSEGV):
        box: dict[str, nhplan.Result] = {}

        def work(box: dict[str, nhplan.Result] = box) -> None:
            box["r"] = nhplan.plan(world, planner="rrtstar", time_limit=20.0)

        t = threading.Thread(target=work)
        before = set(_children(os.getpid()))  # other tests' helpers (a fork server, a browser)
        t0 = time.perf_counter()
        t.start()
        kids: list[int] = []
        while not kids and time.perf_counter() - t0 < 30:
            time.sleep(0.05)
            kids = [k for k in _children(os.getpid()) if k not in before]
        assert kids, "no planning child appeared"
        time.sleep(0.3)
        for kid in kids:
            os.kill(kid, sig)
        t.join(timeout=30)
        assert not t.is_alive()
        r = box["r"]
        assert r.status is Status.ERROR and sig.name in r.stats["error"]
        assert time.perf_counter() - t0 < 20.0
    after = nhplan.plan(world, planner="rrtconnect", seed=1, time_limit=10.0)
    assert after.solved and set(_children(os.getpid())) <= before


def test_a_real_ompl_crash_is_an_error_status_and_the_next_plan_works() -> None:
    # Found by benchmarks/soak.py (seed 1, plan 1050): OMPL 2.0.1's BIT* dies of SIGSEGV inside
    # solve() on this problem, every time (an OMPL bug of the kind reported in ompl/ompl#1317).
    # The isolation must turn it into a Result naming the signal, and the process must go on.
    world = nhplan.load_world(REPO / "maps" / "narrow_corridor.yaml")
    start = (32.900750291472114, 11.257369760460076, 0.016285622551791334)
    goal = (31.40271127546637, 10.780118761116753, 2.825485325908542)
    r = nhplan.plan(world, "car", start, goal, planner="bitstar", metric="reeds_shepp",
                    time_limit=1.0, seed=958)
    if r.status is Status.ERROR:  # the crash: reported, not raised
        assert "SIGSEGV" in r.stats["error"], r.stats["error"]
    else:  # an OMPL without the bug: then the path must be a real one
        assert r.status in (Status.EXACT, Status.APPROXIMATE, Status.TIMEOUT)
        assert not r.solved or r.feasible
    after = nhplan.plan(world, "car", start, goal, planner="rrtconnect", metric="reeds_shepp",
                        time_limit=5.0, seed=1)
    assert after.status is Status.EXACT and after.feasible


def test_ctrl_c_during_plan_exits_130_quickly_without_orphans() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "nhplan_cli", "plan", str(MAZE), "--planner", "rrtstar",
         "--time", "60"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_as_from_a_terminal,
    )
    t0 = time.perf_counter()
    kids: list[int] = []
    while not kids and time.perf_counter() - t0 < 60:
        time.sleep(0.05)
        kids = _children(proc.pid)
    assert kids, "the planning child never started"
    time.sleep(0.5)
    t_int = time.perf_counter()
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
    _, err = proc.communicate(timeout=10)
    assert time.perf_counter() - t_int < 1.5
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    time.sleep(0.2)
    for kid in kids:
        assert not os.path.exists(f"/proc/{kid}") or _zombie(kid), kid


def _descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        kids = _children(todo.pop())
        out.extend(kids)
        todo.extend(kids)
    return out


@pytest.mark.parametrize("phase", ["importing", "planning"])
def test_ctrl_c_during_compare_exits_130_quickly_without_orphans(tmp_path: Path,
                                                                 phase: str) -> None:
    # "importing": Ctrl-C while the fork server still imports nhplan, OMPL and the kernels
    # (it used to print a KeyboardInterrupt traceback); "planning": while two runs plan.
    proc = subprocess.Popen(
        [sys.executable, "-m", "nhplan_cli", "compare", str(MAZE), "--planners",
         "rrtstar,bitstar", "--runs", "8", "--time", "30", "--workers", "2", "--out",
         str(tmp_path / "cmp"), "-q"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_as_from_a_terminal,
        cwd=REPO,
    )
    want = 1 if phase == "importing" else 4  # the fork server, its resource tracker, 2 runs
    t0 = time.perf_counter()
    kids: list[int] = []
    while len(kids) < want and time.perf_counter() - t0 < 120:
        time.sleep(0.02)
        kids = _descendants(proc.pid)
    assert len(kids) >= want, f"only {len(kids)} processes started"
    time.sleep(0.1 if phase == "importing" else 1.0)
    kids = _descendants(proc.pid)
    t_int = time.perf_counter()
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
    _, err = proc.communicate(timeout=10)
    assert time.perf_counter() - t_int < 1.5
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert err.strip() == "nhplan: interrupted", err
    deadline = time.perf_counter() + 1.0  # an exiting child may take a moment to be reaped
    while time.perf_counter() < deadline and not all(_gone(k) for k in kids):
        time.sleep(0.05)
    assert all(_gone(k) for k in kids), [k for k in kids if not _gone(k)]


def _gone(pid: int) -> bool:
    return not os.path.exists(f"/proc/{pid}") or _zombie(pid)


def _zombie(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


def test_plan_from_four_threads_keeps_results_apart() -> None:
    world = nhplan.load_world(REPO / "maps" / "open_field.yaml")
    seeds = [1, 2, 3, 4]
    alone = {s: nhplan.plan(world, planner="rrtconnect", seed=s, time_limit=10.0) for s in seeds}
    together: dict[int, nhplan.Result] = {}
    errors: list[BaseException] = []

    def work(seed: int) -> None:
        try:
            together[seed] = nhplan.plan(world, planner="rrtconnect", seed=seed, time_limit=10.0)
        except BaseException as err:
            errors.append(err)

    threads = [threading.Thread(target=work, args=(s,)) for s in seeds]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not errors
    for s in seeds:
        assert together[s].seed == s and together[s].solved
        assert np.array_equal(together[s].states, alone[s].states)


WRITER = """
import sys, time
from nhplan.render.files import atomic_write

def slow(fh):
    for _ in range(200):
        fh.write(b"x" * 4096)
        fh.flush()
        time.sleep(0.01)

print("writing", flush=True)
atomic_write(sys.argv[1], slow)
"""


def test_a_writer_killed_mid_write_leaves_the_old_file_and_nothing_else(tmp_path: Path) -> None:
    out = tmp_path / "path.json"
    out.write_text('{"old": true}')
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(out)], stdout=subprocess.PIPE,
                            text=True, cwd=REPO)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "writing"
    time.sleep(0.5)  # well inside the 2 s of writing
    proc.kill()
    proc.wait(timeout=10)
    assert out.read_text() == '{"old": true}'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.json"]


def test_planner_objects_from_four_threads_work_or_refuse_clearly() -> None:
    world = nhplan.load_world(REPO / "maps" / "open_field.yaml")
    seeds = [1, 2, 3, 4]
    alone = {s: nhplan.Planner(world, planner="rrtconnect", time_limit=10.0).plan(seed=s)
             for s in seeds}
    shared = nhplan.Planner(world, planner="rrtconnect", time_limit=10.0)
    own: dict[int, nhplan.Result] = {}
    on_shared: dict[int, nhplan.Result] = {}
    refused: list[nhplan.InputError] = []
    other: list[BaseException] = []
    gate = threading.Barrier(4)

    def work(seed: int) -> None:
        try:
            mine = nhplan.Planner(world, planner="rrtconnect", time_limit=10.0)
            gate.wait(timeout=60)
            own[seed] = mine.plan(seed=seed)  # one planner per thread: all four work
            gate.wait(timeout=120)
            try:  # one planner shared by four threads at once: one works, three are refused
                on_shared[seed] = shared.plan(seed=seed)
            except nhplan.InputError as err:
                refused.append(err)
        except BaseException as err:
            other.append(err)

    threads = [threading.Thread(target=work, args=(s,)) for s in seeds]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert not other, other
    for s in seeds:
        assert own[s].seed == s and own[s].solved
        assert np.array_equal(own[s].states, alone[s].states)
    assert len(on_shared) == 1 and len(refused) == 3
    assert all("not thread-safe: create one per thread" in str(e) for e in refused)
    (s, r), = on_shared.items()
    assert r.seed == s and np.array_equal(r.states, alone[s].states)


def _cli(*args: str | Path) -> list[str]:
    return [sys.executable, "-m", "nhplan_cli", *map(str, args)]


def test_an_unwritable_output_is_refused_before_any_planning(tmp_path: Path) -> None:
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder")
    cases = [
        ("plan", "--out", tmp_path / "no" / "such" / "p.json"),
        ("plan", "--image", tmp_path / "no" / "such" / "p.png"),
        ("plan", "--out", a_file / "p.json"),
        ("compare", "--out", a_file / "cmp"),
    ]
    for command, option, target in cases:
        extra = ["--planners", "rrtstar", "--runs", "2"] if command == "compare" else [
            "--planner", "rrtstar"]
        t0 = time.perf_counter()
        proc = subprocess.run(_cli(command, MAZE, *extra, "--time", "60", option, target),
                              capture_output=True, text=True, timeout=120, cwd=REPO)
        # 60 s of planning were asked for: the refusal comes before any of it
        assert time.perf_counter() - t0 < 30.0, (command, option)
        assert proc.returncode == 2, (command, option, proc.stderr)
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
        assert str(target.parent) in lines[0] or target.name in lines[0], lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder_is_refused_before_any_planning(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        for option, name in (("--out", "p.json"), ("--image", "p.png")):
            t0 = time.perf_counter()
            proc = subprocess.run(_cli("plan", MAZE, "--planner", "rrtstar", "--time", "60",
                                       option, ro / name),
                                  capture_output=True, text=True, timeout=120, cwd=REPO)
            assert time.perf_counter() - t0 < 30.0
            assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
            assert "Traceback" not in proc.stderr and str(ro) in proc.stderr
        assert not list(ro.iterdir())
    finally:
        ro.chmod(0o755)


def test_nhplan_plan_killed_while_writing_leaves_old_or_whole_files(tmp_path: Path) -> None:
    from PIL import Image

    out, image = tmp_path / "p.json", tmp_path / "p.png"
    args = _cli("plan", REPO / "maps" / "parallel_parking.yaml", "--planner", "hybrid-astar",
                "--out", out, "--image", image)
    t0 = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True, timeout=300, cwd=REPO)
    whole = time.perf_counter() - t0  # the time to the end of both writes
    new_keys = json.loads(out.read_text()).keys()
    # SIGKILL at points spread over the last part of a run, where the writes are
    for frac in (0.6, 0.75, 0.85, 0.92, 0.97, 1.0):
        out.write_text('{"old": true}')
        image.write_bytes(b"old picture")
        proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                cwd=REPO)
        time.sleep(frac * whole)
        proc.kill()
        proc.wait(timeout=30)
        text = out.read_text()
        assert text == '{"old": true}' or json.loads(text).keys() == new_keys  # old, or whole
        if image.read_bytes() != b"old picture":
            with Image.open(image) as im:
                im.load()  # a whole PNG (a partial one fails to decode)
        assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json", "p.png"], frac
