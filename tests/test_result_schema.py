"""The JSON that `nhplan plan --out` writes matches docs/result.schema.json, for every status."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import jsonschema
import pytest

import nhplan

REPO = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((REPO / "docs" / "result.schema.json").read_text())


def check(data: dict[str, Any]) -> None:
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    jsonschema.validate(data, SCHEMA, cls=jsonschema.Draft202012Validator)


@pytest.mark.parametrize(
    ("planner", "kwargs", "status"),
    [
        ("hybrid-astar", {}, "exact"),
        ("auto", {"metric": "dubins"}, "exact"),
        ("rrtconnect", {}, "exact"),
        ("rrtconnect", {"start": (12.0, 20.0, 0.0)}, "invalid_start"),
        ("rrt", {"goal": (12.0, 20.0, 0.0)}, "invalid_goal"),
    ],
)
def test_library_results_match_the_schema(planner: str, kwargs: dict[str, Any],
                                          status: str) -> None:
    world = nhplan.load_world(REPO / "maps" / "open_field.yaml")
    r = nhplan.plan(world, planner=planner, seed=1, time_limit=5.0, **kwargs)
    assert r.status.value == status
    data = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    check(data)


def test_cli_json_without_a_path_matches_the_schema(tmp_path: Path) -> None:
    walled = tmp_path / "walled.yaml"
    walled.write_text(
        "bounds: [0, 0, 30, 20]\n"
        "obstacles:\n"
        "  - polygon: [[18, 4], [29, 4], [29, 16], [18, 16], [18, 15], [28, 15], [28, 5],"
        " [18, 5]]\n"
        "  - rectangle: {center: [18.5, 10], size: [1, 10]}\n"
        "start: [3, 10, 0]\ngoal: [22, 10, 0]\nvehicle: car\n"
    )
    out = tmp_path / "none.json"
    proc = subprocess.run([sys.executable, "-m", "nhplan_cli", "plan", str(walled), "--seed", "1",
                           "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr
    data = json.loads(out.read_text())
    assert data["status"] == "no_solution" and data["length"] is None
    check(data)
    data["status"] = "lost"
    with pytest.raises(jsonschema.ValidationError):
        check(data)
