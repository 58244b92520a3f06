"""The planning child process never outlives the process that asked for the plan."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split()[2]
    except FileNotFoundError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and prctl")
def test_killing_the_caller_ends_its_planning_child() -> None:
    code = (
        "import nhplan; w = nhplan.load_world('maps/maze.yaml'); "
        "nhplan.plan(w, planner='rrtstar', time_limit=60)"
    )
    parent = subprocess.Popen([sys.executable, "-c", code], cwd=REPO)
    try:
        children: list[int] = []
        for _ in range(300):  # the child is forked once the checker is built
            out = subprocess.run(["pgrep", "-P", str(parent.pid)], capture_output=True, text=True)
            children = [int(p) for p in out.stdout.split()]
            if children:
                break
            time.sleep(0.1)
        assert children, "no planning child appeared"
    finally:
        parent.kill()
        parent.wait()
    deadline = time.monotonic() + 10
    while any(_alive(c) for c in children) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [c for c in children if _alive(c)]
    for c in left:
        os.kill(c, 9)
    assert not left, f"planning child {left} outlived its killed parent"
