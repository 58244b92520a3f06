"""The ``nhplan`` command end to end: validate, show, plan and planners on real map files."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from nhplan_cli.main import main
from PIL import Image

from nhplan.planning.registry import METRICS, PLANNERS
from nhplan.render import COLORS

REPO = Path(__file__).resolve().parents[1]
MAPS = REPO / "maps"
EXTERNAL = REPO / "data"
ROS = EXTERNAL / "maps" / "ros"
MOVINGAI = EXTERNAL / "maps" / "movingai"
TPCAP = EXTERNAL / "scenarios" / "tpcap"

OPEN_YAML = """\
name: open
bounds: [0, 0, 20, 10]
obstacles:
  - rectangle: {center: [10, 5], size: [2, 1], yaw: 0.3}
start: [2, 5, 0]
goal: [15, 5, 0]
vehicle: car
"""

#: The goal lies inside a closed box: no path exists.
WALLED_YAML = """\
name: walled
bounds: [0, 0, 30, 20]
obstacles:
  - polygon: [[18, 4], [29, 4], [29, 16], [18, 16], [18, 15], [28, 15], [28, 5], [18, 5]]
  - rectangle: {center: [18.5, 10], size: [1, 10]}
start: [3, 10, 0]
goal: [22, 10, 0]
vehicle: car
"""


def nhplan(*args: str | Path, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    """Run the real command in its own process group; on a timeout kill the whole group (the
    planner runs in a forked child that would otherwise outlive its parent)."""
    cmd = [sys.executable, "-m", "nhplan_cli", *map(str, args)]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def _rgb(hex_color: str) -> np.ndarray:
    h = hex_color.lstrip("#")
    return np.array([int(h[i : i + 2], 16) for i in (0, 2, 4)])


def _count(img: np.ndarray, color: str, tol: int = 8) -> int:
    return int(np.sum(np.all(np.abs(img.astype(int) - _rgb(color)) <= tol, axis=-1)))


def _open_png(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        assert im.format == "PNG" and im.width >= 400 and im.height >= 300
        img = np.asarray(im.convert("RGB"))
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20, "blank picture"
    return img


@pytest.fixture()
def open_map(tmp_path: Path) -> Path:
    p = tmp_path / "open.yaml"
    p.write_text(OPEN_YAML)
    return p


# --- validate ----------------------------------------------------------------------------
def test_validate_every_shipped_map() -> None:
    maps = sorted(MAPS.glob("*.yaml"))
    assert len(maps) >= 6, maps
    proc = nhplan("validate", *maps)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stderr == ""
    lines = proc.stdout.splitlines()
    assert len(lines) == len(maps)
    for path, line in zip(maps, lines, strict=True):
        assert line.startswith(f"{path}: nhplan-yaml, bounds [")
        assert "obstacle" in line and " free" in line and "collision" not in line, line
        assert "start (" in line and "goal (" in line


def test_validate_external_formats() -> None:
    files = [
        ROS / "nav2" / "tb3_sandbox.yaml",
        MOVINGAI / "bench-mr" / "Berlin_0_256.map",
        TPCAP / "Case1.csv",
        TPCAP / "Case7.csv",
    ]
    proc = nhplan("validate", *files)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith(f"{files[0]}: ros, bounds [-10, -10, 9.2, 9.2] m")
    assert "grid 384x384 cells of 0.05 m" in lines[0]
    assert lines[1].startswith(f"{files[1]}: movingai, bounds [0, 0, 256, 256] m")
    for line in lines[2:]:
        assert ": tpcap, " in line and "vehicle tpcap" in line
        assert "start (" in line and "goal (" in line and "collision" not in line


def test_validate_cell_size_and_vehicle_override(tmp_path: Path) -> None:
    proc = nhplan("validate", MOVINGAI / "bench-mr" / "Berlin_0_256.map", "--cell-size", "0.5")
    assert proc.returncode == 0 and "bounds [0, 0, 128, 128] m" in proc.stdout
    veh = tmp_path / "veh.yaml"
    veh.write_text("name: tiny\nwheelbase: 0.3\nlength: 0.5\nwidth: 0.3\nrear_overhang: 0.1\n"
                   "max_steer: 0.5\n")
    world = tmp_path / "w.yaml"
    world.write_text(OPEN_YAML)
    proc = nhplan("validate", world, "--vehicle", veh)
    assert proc.returncode == 0 and "vehicle tiny" in proc.stdout


def test_validate_reports_a_start_in_collision(tmp_path: Path) -> None:
    p = tmp_path / "hit.yaml"
    p.write_text(OPEN_YAML.replace("start: [2, 5, 0]", "start: [9, 5, 0]"))
    proc = nhplan("validate", p)
    assert proc.returncode == 1
    assert "start (9, 5, 0.000) in collision" in proc.stdout
    assert "goal (15, 5, 0.000) free" in proc.stdout
    assert "Traceback" not in proc.stderr


def _imported(*args: str | Path) -> set[str]:
    """Top-level modules imported by running ``nhplan *args`` (from ``-X importtime``)."""
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "nhplan_cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    modules = {ln.split("|")[-1].strip().split(".")[0] for ln in proc.stderr.splitlines()}
    assert "nhplan" in modules and "yaml" in modules  # importtime output really was parsed
    return modules


def test_start_up_does_not_import_heavy_parts(open_map: Path, tmp_path: Path) -> None:
    assert not _imported("validate", open_map) & {"ompl", "matplotlib"}
    show = _imported("show", open_map, "-o", tmp_path / "w.png")
    assert "matplotlib" in show and "ompl" not in show
    assert not _imported("planners") & {"ompl", "matplotlib", "fcl"}


# --- show --------------------------------------------------------------------------------
def test_show_png_and_svg(open_map: Path, tmp_path: Path) -> None:
    png, svg = tmp_path / "w.png", tmp_path / "w.svg"
    proc = nhplan("show", open_map, "-o", png)
    assert proc.returncode == 0 and proc.stderr == "" and f"wrote {png}" in proc.stdout
    img = _open_png(png)
    assert _count(img, COLORS["obstacle"]) > 200
    assert _count(img, COLORS["start"]) > 50 and _count(img, COLORS["goal"]) > 50
    assert nhplan("show", open_map, "--vehicle", "robot", "-o", svg).returncode == 0
    assert ET.parse(svg).getroot().tag.endswith("svg")


def test_show_occupancy_map(tmp_path: Path) -> None:
    out = tmp_path / "tb3.png"
    proc = nhplan("show", ROS / "nav2" / "tb3_sandbox.yaml", "--vehicle", "robot", "-o", out)
    assert proc.returncode == 0, proc.stderr
    assert _count(_open_png(out), COLORS["obstacle"]) > 1000


def test_show_replaces_an_existing_picture(open_map: Path, tmp_path: Path) -> None:
    out = tmp_path / "w.png"
    out.write_bytes(b"old")
    assert nhplan("show", open_map, "-o", out).returncode == 0
    _open_png(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["open.yaml", "w.png"]


# --- plan --------------------------------------------------------------------------------
def test_plan_exact_writes_json_and_picture(open_map: Path, tmp_path: Path) -> None:
    out, png = tmp_path / "p.json", tmp_path / "p.png"
    proc = nhplan("plan", open_map, "--planner", "rrtstar", "--seed", "3", "--time", "1",
                  "--out", out, "--image", png, "--tree")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stderr == "", proc.stderr  # quiet: no OMPL log, no nanobind "leaked" lines
    assert proc.stdout.startswith("exact: length ")
    assert proc.stdout.splitlines()[0].endswith("[rrtstar, reeds_shepp]")
    data = json.loads(out.read_text())
    keys = {"status", "planner", "metric", "seed", "planning_time", "length", "cusps",
            "feasible", "violations", "map", "vehicle", "state_names", "states", "directions",
            "body_poses"}
    assert keys <= set(data)
    assert data["status"] == "exact" and data["planner"] == "rrtstar"
    assert data["metric"] == "reeds_shepp" and data["seed"] == 3 and data["feasible"] is True
    assert data["map"] == str(open_map) and data["state_names"] == ["x", "y", "yaw"]
    assert set(data["vehicle"]) >= {"name", "wheelbase", "length", "width", "rear_overhang",
                                    "min_turning_radius", "bodies"}
    assert data["vehicle"]["bodies"][0]["rectangle"] == [-0.85, -0.9, 3.65, 0.9]
    states = np.array(data["states"])
    assert states.shape[1] == 3 and len(data["directions"]) == len(states)
    assert np.allclose(states[0], [2, 5, 0], atol=1e-6)
    assert np.allclose(states[-1][:2], [15, 5], atol=1e-3)
    assert np.max(np.hypot(*np.diff(states[:, :2], axis=0).T)) <= 0.05 + 1e-9
    assert np.array(data["body_poses"]).shape == (len(states), 1, 3)
    img = _open_png(png)
    assert _count(img, COLORS["forward"]) + _count(img, COLORS["reverse"]) > 100
    assert _count(img, COLORS["tree"], tol=20) > 100


def test_plan_with_a_seed_is_repeatable(open_map: Path, tmp_path: Path) -> None:
    runs = []
    for i in range(2):
        out = tmp_path / f"run{i}.json"
        proc = nhplan("plan", open_map, "--planner", "rrtstar", "--seed", "5", "--time", "20",
                      "--out", out)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        runs.append(json.loads(out.read_text()))
    assert runs[0]["states"] == runs[1]["states"] and runs[0]["length"] == runs[1]["length"]


def test_plan_with_options_on_the_command_line(open_map: Path, tmp_path: Path) -> None:
    out = tmp_path / "p.json"
    proc = nhplan("plan", open_map, "--start", "2,2,0", "--goal", "14,8,1.57", "--planner",
                  "rrtconnect", "--metric", "dubins", "--vehicle", "robot", "--time", "1",
                  "--seed", "1", "--no-simplify", "--out", out)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    assert data["planner"] == "rrtconnect" and data["metric"] == "dubins"
    assert data["vehicle"]["name"] == "robot"
    assert all(d == 1 for d in data["directions"])  # Dubins: forward only
    assert np.allclose(data["states"][-1], [14, 8, 1.57], atol=1e-3)


def test_plan_without_a_solution_exits_1_and_still_writes(tmp_path: Path) -> None:
    walled = tmp_path / "walled.yaml"
    walled.write_text(WALLED_YAML)
    out, png = tmp_path / "none.json", tmp_path / "none.png"
    proc = nhplan("plan", walled, "--time", "0.5", "--seed", "1", "--out", out, "--image", png)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert proc.stderr == ""
    data = json.loads(out.read_text())
    assert data["status"] in ("no_solution", "timeout", "approximate")
    assert data["feasible"] is False
    _open_png(png)


def test_plan_start_in_collision_is_a_status(open_map: Path, tmp_path: Path) -> None:
    out = tmp_path / "bad.json"
    proc = nhplan("plan", open_map, "--start", "9,5,0", "--time", "0.5", "--out", out)
    assert proc.returncode == 1 and proc.stdout.startswith("invalid_start")
    assert json.loads(out.read_text())["status"] == "invalid_start"


def test_plan_se2_prm_is_marked_infeasible(open_map: Path, tmp_path: Path) -> None:
    out, png = tmp_path / "prm.json", tmp_path / "prm.png"
    proc = nhplan("plan", open_map, "--planner", "prm", "--metric", "se2", "--time", "1",
                  "--seed", "2", "--no-simplify", "--out", out, "--image", png)
    data = json.loads(out.read_text())
    assert data["states"], proc.stdout
    assert data["feasible"] is False and sum(data["violations"].values()) > 0
    assert "NOT drivable" in proc.stdout and proc.returncode == 1
    assert "the path is not drivable" in proc.stderr
    assert _count(_open_png(png), COLORS["violation"], tol=30) > 10


def test_verbose_shows_progress(open_map: Path) -> None:
    proc = nhplan("plan", open_map, "--planner", "rrtconnect", "--time", "5", "--seed", "1", "-v")
    assert proc.returncode == 0
    assert "planning with rrtconnect over reeds_shepp " in proc.stderr
    assert proc.stdout.startswith("exact: ")


def test_planners_lists_the_registry() -> None:
    proc = nhplan("planners")
    assert proc.returncode == 0 and proc.stderr == ""
    lines = proc.stdout.splitlines()
    for name in (*PLANNERS, *METRICS):
        assert sum(1 for ln in lines if ln.split()[0] == name) == 1, name
    from nhplan.planning.registry import AUTO_PLANNERS, SPECS

    assert len(lines) == len(PLANNERS) + len(SPECS) + len(METRICS) + 3 + len(AUTO_PLANNERS)
    assert "what auto (the default --planner) picks, per metric:" in lines
    for metric, planner in AUTO_PLANNERS.items():  # stated plainly, one line per metric
        assert any(ln.split() == ["--metric", metric, "->", planner] for ln in lines), metric
    assert AUTO_PLANNERS == {"reeds_shepp": "portfolio", "dubins": "rrtstar", "se2": "aorrtc"}
    assert sum("deterministic" in ln for ln in lines) == len(SPECS)


def test_closed_output_pipe_is_not_an_error(tmp_path: Path) -> None:
    world = tmp_path / ("w" * 200 + ".yaml")  # long lines: the output overflows the pipe
    world.write_text("bounds: [0, 0, 10, 10]\n")
    proc = subprocess.Popen(
        [sys.executable, "-m", "nhplan_cli", "validate", *[str(world)] * 400],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None
    proc.stdout.readline()
    proc.stdout.close()  # like `| head -1`
    _, err = proc.communicate(timeout=60)
    assert "Traceback" not in err and proc.returncode == 141


def test_readme_commands_and_example_are_real(tmp_path: Path) -> None:
    readme = (REPO / "README.md").read_text()
    assert "make demo" in readme and "make test" in readme and "docs/demo.png" in readme
    assert (REPO / "docs" / "demo.png").is_file()
    code = readme.split("```python\n", 1)[1].split("```", 1)[0]
    svg = tmp_path / "parking.svg"
    code = code.replace('"parking.svg"', repr(str(svg)))
    proc = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                          timeout=180)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("exact ") and proc.stdout.strip().endswith("True")
    assert ET.parse(svg).getroot().tag.endswith("svg")


def test_main_runs_in_process(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["planners"]) == 0
    assert "rrtstar" in capsys.readouterr().out
    assert main(["validate", str(TPCAP / "Case2.csv")]) == 0
    assert main([]) == 2
