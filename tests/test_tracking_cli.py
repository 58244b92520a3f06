"""``nhplan track`` and ``nhplan animate`` through the real command: outputs and bad input."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nhplan import Trajectory, vehicle
from nhplan.planning.result import vehicle_dict

REPO = Path(__file__).resolve().parents[1]


def nhplan(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "nhplan_cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120, cwd=cwd or REPO)


def _bad(proc: subprocess.CompletedProcess[str], *needles: str) -> None:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    for n in needles:
        assert n in lines[0], lines[0]


@pytest.fixture(scope="module")
def path_json(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A path JSON in the ``nhplan plan --out`` format over the open field (there and back)."""
    xs = np.linspace(0.0, 8.0, 161)
    out = Trajectory.of(np.stack([3.0 + xs, np.full(161, 25.0), np.zeros(161)], 1))
    path = Trajectory.join([out, out.reversed()])
    d = {"status": "exact", "map": str(REPO / "maps" / "open_field.yaml"),
         "vehicle": vehicle_dict(vehicle("car")), "states": path.states.tolist(),
         "directions": path.directions.tolist()}
    p = tmp_path_factory.mktemp("track") / "path.json"
    p.write_text(json.dumps(d))
    return p


def test_track_writes_json_and_picture(path_json: Path, tmp_path: Path) -> None:
    out, img = tmp_path / "t.json", tmp_path / "t.png"
    proc = nhplan("track", path_json, "--controller", "mpc", "--offset", "0,-0.3,0.05",
                  "--delay", "0.05", "--noise", "0.01", "--out", out, "--image", img)
    assert proc.returncode == 0, proc.stderr
    assert "mpc: RMS cross-track" in proc.stdout and "no contact" in proc.stdout
    data = json.loads(out.read_text())
    assert data["kind"] == "track" and data["controller"] == "mpc"
    ref = data["reference"]
    assert len(ref["times"]) == len(ref["states"]) == len(ref["speeds"])
    assert ref["speeds"][0] == 0.0 and ref["speeds"][-1] == 0.0
    assert min(ref["speeds"]) < 0 < max(ref["speeds"])
    assert data["metrics"]["completed"] is True
    assert img.read_bytes()[:4] == b"\x89PNG"
    gif = tmp_path / "t.gif"
    proc = nhplan("animate", out, "-o", gif, "--max-frames", "8")
    assert proc.returncode == 0, proc.stderr
    assert gif.read_bytes()[:3] == b"GIF"
    assert "rendering [" in proc.stderr and "8/8" in proc.stderr


def test_animate_a_path_json(path_json: Path, tmp_path: Path) -> None:
    gif = tmp_path / "p.gif"
    proc = nhplan("animate", path_json, "-o", gif, "--max-frames", "5", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert gif.read_bytes()[:3] == b"GIF"


def test_path_json_without_states(tmp_path: Path) -> None:
    p = tmp_path / "nostates.json"
    p.write_text(json.dumps({"status": "exact", "vehicle": {"name": "car"}}))
    _bad(nhplan("track", p), "nostates.json", "'states'")
    _bad(nhplan("animate", p, "-o", tmp_path / "a.gif"), "nostates.json", "'states'")


def test_not_json(tmp_path: Path) -> None:
    p = tmp_path / "garbage.json"
    p.write_text("{not json")
    _bad(nhplan("track", p), "garbage.json", "not a JSON file")


def test_unknown_controller(path_json: Path) -> None:
    _bad(nhplan("track", path_json, "--controller", "pd"), "--controller", "unknown controller",
         "pure-pursuit")


@pytest.mark.parametrize("option", ["--delay", "--max-steer-rate"])
def test_negative_limits(path_json: Path, option: str) -> None:
    _bad(nhplan("track", path_json, option, "-1"), option)


def test_bad_offset(path_json: Path) -> None:
    _bad(nhplan("track", path_json, "--offset", "1,2"), "--offset", "DX,DY,DYAW")


def test_existing_output_survives_a_failed_run(path_json: Path, tmp_path: Path) -> None:
    out = tmp_path / "keep.json"
    out.write_text("old")
    _bad(nhplan("track", path_json, "--controller", "nope", "--out", out), "--controller")
    assert out.read_text() == "old"


def test_mp4_without_ffmpeg_is_one_clear_line(path_json: Path, tmp_path: Path) -> None:
    if shutil.which("ffmpeg") is not None:
        pytest.skip("ffmpeg is installed here")
    _bad(nhplan("animate", path_json, "-o", tmp_path / "a.mp4"), "a.mp4", "ffmpeg")


def test_animate_refuses_other_extensions(path_json: Path, tmp_path: Path) -> None:
    _bad(nhplan("animate", path_json, "-o", tmp_path / "a.avi"), "a.avi", "-o")
