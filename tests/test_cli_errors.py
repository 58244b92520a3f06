"""Every bad input through the real ``nhplan`` command: exit code 2, exactly one line on stderr
naming the file (or the command line), the field (and line where known) and the problem, no
traceback, and nothing already written lost."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXTERNAL = Path(__file__).resolve().parents[1] / "data"
RANDOM_MAP = EXTERNAL / "maps" / "movingai" / "Kei18-pypibt" / "random-32-32-10.map"

GOOD_YAML = """\
name: ok
bounds: [0, 0, 20, 10]
obstacles:
  - rectangle: {center: [10, 5], size: [2, 1], yaw: 0.3}
start: [2, 5, 0]
goal: [17, 5, 0]
vehicle: car
"""


def nhplan(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "nhplan_cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=cwd,
    )


def bad(
    proc: subprocess.CompletedProcess[str],
    *,
    names: str,
    match: str,
    field: str | None = None,
    line: int | None = None,
) -> str:
    """Check the one-line error of a rejected run and return it."""
    assert "Traceback" not in proc.stderr, proc.stderr
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    msg = lines[0]
    assert names in msg, msg
    if field is not None:
        assert f"field '{field}'" in msg, msg
    if line is not None:
        assert f":{line}:" in msg, msg
    assert re.search(match, msg, flags=re.IGNORECASE), msg
    return msg


def write(tmp_path: Path, name: str, content: str | bytes) -> Path:
    p = tmp_path / name
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return p


# --- files, through `nhplan validate` (one line per bad file) ------------------------------
CASES: list[tuple[str, str | bytes, str, str | None, int | None]] = [
    # (file name, content, problem regex, field, line)
    ("empty.yaml", "", "empty", None, None),
    ("blank.map", "   \n\n", "empty", None, None),
    ("binary.yaml", bytes(range(256)) * 4, "binary|not UTF-8", None, None),
    ("syntax.yaml", "bounds: [0, 0, 10, 10]\nobstacles:\n  - circle: {center: [1, 2], radius: 1\n",
     "YAML syntax error", None, None),
    ("missing.yaml", "bounds: [0, 0, 10, 10]\nobstacles:\n  - circle: {center: [5, 5]}\n",
     "missing required key 'radius'", "obstacles[0].circle", 3),
    ("nonnum.yaml", "bounds: [0, 0, ten, 10]\n", "number", "bounds[2]", 1),
    ("nan.yaml", "bounds: [0, 0, 10, 10]\nstart: [1, .nan, 0]\n", "NaN|finite", "start[1]", 2),
    ("inf.yaml", "bounds: [0, 0, 10, 10]\nstart: [1, .inf, 0]\n", "finite|inf", "start[1]", 2),
    ("poly2.yaml", "bounds: [0, 0, 10, 10]\nobstacles:\n  - polygon: [[1, 1], [2, 2]]\n",
     "at least 3", "obstacles[0].polygon", 3),
    ("bowtie.yaml",
     "bounds: [0, 0, 10, 10]\nobstacles:\n  - polygon: [[1, 1], [3, 3], [3, 1], [1, 3]]\n",
     "self-intersect", "obstacles[0].polygon", 3),
    ("radius0.yaml",
     "bounds: [0, 0, 10, 10]\nobstacles:\n  - circle: {center: [5, 5], radius: 0}\n",
     "radius must be > 0", "obstacles[0].circle.radius", None),
    ("radiusneg.yaml",
     "bounds: [0, 0, 10, 10]\nobstacles:\n  - circle: {center: [5, 5], radius: -2}\n",
     "radius must be > 0", "obstacles[0].circle.radius", None),
    ("inverted.yaml", "name: x\nbounds: [10, 0, 0, 10]\n", "inverted", "bounds", 2),
    ("start_out.yaml", "bounds: [0, 0, 10, 10]\nstart: [12, 5, 0]\n", "outside the bounds",
     "start", 2),
    ("goal_out.yaml", "bounds: [0, 0, 10, 10]\ngoal: [5, -1, 0]\n", "outside the bounds",
     "goal", 2),
    ("preset.yaml", "bounds: [0, 0, 10, 10]\nvehicle: tractor\n",
     "unknown vehicle preset 'tractor'", "vehicle", 2),
    ("header.map", "type octile\nheight 4\nwidth 3\nmap\n...\n.@.\n...\n",
     "height 4 but the grid has 3 rows", "height", 2),
    ("width.map", "type octile\nheight 3\nwidth 3\nmap\n...\n.@..\n...\n", "width 3", "width",
     None),
    ("ros_missing.yaml",
     "image: absent.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
     "occupied_thresh: 0.65\nfree_thresh: 0.196\n", "not found", "image", 1),
]


@pytest.mark.parametrize(
    ("name", "content", "match", "field", "line"), CASES, ids=[c[0] for c in CASES]
)
def test_bad_file_is_one_line_with_exit_2(
    tmp_path: Path, name: str, content: str | bytes, match: str, field: str | None,
    line: int | None,
) -> None:
    p = write(tmp_path, name, content)
    proc = nhplan("validate", p)
    bad(proc, names=str(p), match=match, field=field, line=line)
    assert proc.stdout == ""


def test_missing_file(tmp_path: Path) -> None:
    p = tmp_path / "nowhere.yaml"
    bad(nhplan("validate", p), names=str(p), match="file not found")
    bad(nhplan("show", p, "-o", tmp_path / "x.png"), names=str(p), match="file not found")
    bad(nhplan("plan", p), names=str(p), match="file not found")


def test_directory_is_not_a_map(tmp_path: Path) -> None:
    bad(nhplan("validate", tmp_path), names=str(tmp_path), match="directory")


def test_plan_needs_a_vehicle_and_a_start(tmp_path: Path) -> None:
    ros = EXTERNAL / "maps" / "ros" / "nav2" / "TenByTen.yaml"
    bad(nhplan("plan", ros, "--start", "1,1,0", "--goal", "8,8,0"), names=str(ros),
        match="no vehicle; pass --vehicle", field="vehicle")
    bad(nhplan("plan", ros, "--vehicle", "robot"), names=str(ros),
        match="no start; pass --start", field="start")


def test_truncated_image(tmp_path: Path) -> None:
    write(tmp_path, "m.pgm", b"P5\n40 30\n255\n" + bytes(100))  # 1200 bytes announced
    p = write(
        tmp_path,
        "map.yaml",
        "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    bad(nhplan("validate", p), names="m.pgm", match="truncated")


def test_truncated_real_png(tmp_path: Path) -> None:
    real = EXTERNAL / "maps" / "ros" / "karlkurzer-path_planner" / "map_basic.png"
    data = real.read_bytes()
    write(tmp_path, "m.png", data[: len(data) // 2])
    p = write(
        tmp_path,
        "map.yaml",
        "image: m.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    bad(nhplan("validate", p), names="m.png", match="cannot read image|truncated")


def test_every_file_is_reported(tmp_path: Path) -> None:
    good = write(tmp_path, "good.yaml", GOOD_YAML)
    broken = write(tmp_path, "broken.yaml", "bounds: [10, 0, 0, 10]\n")
    proc = nhplan("validate", good, broken, RANDOM_MAP)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert [ln.split(":")[0] for ln in proc.stdout.splitlines()] == [str(good), str(RANDOM_MAP)]
    assert len(proc.stderr.strip().splitlines()) == 1 and str(broken) in proc.stderr


# --- command-line arguments --------------------------------------------------------------
@pytest.fixture()
def good_map(tmp_path: Path) -> Path:
    return write(tmp_path, "good.yaml", GOOD_YAML)


def test_unknown_vehicle_option(good_map: Path) -> None:
    bad(nhplan("validate", good_map, "--vehicle", "bus"), names="command line",
        match="unknown vehicle preset 'bus'", field="--vehicle")


def test_vehicle_file_with_bad_field(good_map: Path, tmp_path: Path) -> None:
    v = write(tmp_path, "veh.yaml", "wheelbase: -1\nlength: 4\nwidth: 2\nrear_overhang: 1\n"
              "max_steer: 0.5\n")
    bad(nhplan("validate", good_map, "--vehicle", v), names=str(v), match="> 0",
        field="wheelbase", line=1)


@pytest.mark.parametrize(
    ("option", "text", "match"),
    [
        ("--start", "1,2", "expected X,Y,YAW"),
        ("--start", "1;2;3", "expected X,Y,YAW"),
        ("--goal", "a,b,c", "X is not a number"),
        ("--goal", "1,2,nan", "YAW must be finite"),
        ("--start", "50,5,0", "outside the map's bounds"),
        ("--start", "-1,2,0", r"\(-1, 2\) lies outside the map's bounds"),  # parsed, not an option
    ],
)
def test_bad_pose_text(good_map: Path, option: str, text: str, match: str) -> None:
    bad(nhplan("plan", good_map, option, text, "--time", "0.5"), names="command line",
        match=match, field=option)


def test_unknown_planner_and_metric(good_map: Path) -> None:
    msg = bad(nhplan("plan", good_map, "--planner", "astar9"), names="command line",
              match="unknown name 'astar9'", field="--planner")
    assert "rrtstar" in msg  # lists the known ones
    bad(nhplan("plan", good_map, "--metric", "manhattan"), names="command line",
        match="unknown name 'manhattan'", field="--metric")


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("--time", "abc"), "argument --time: not a number"),
        (("--time", "-1"), "argument --time: must be a positive"),
        (("--seed", "x"), "argument --seed: not an integer"),
        (("--bogus",), "unrecognized arguments: --bogus"),
    ],
)
def test_bad_option_values(good_map: Path, args: tuple[str, ...], match: str) -> None:
    bad(nhplan("plan", good_map, *args), names="nhplan", match=match)


def test_missing_map_argument() -> None:
    bad(nhplan("show"), names="nhplan show", match="required")


# --- outputs -----------------------------------------------------------------------------
def test_unwritable_outputs(good_map: Path, tmp_path: Path) -> None:
    missing = tmp_path / "no" / "such" / "dir" / "out.png"
    bad(nhplan("show", good_map, "-o", missing), names=str(missing), match="does not exist",
        field="--output")
    bad(nhplan("show", good_map, "-o", tmp_path / "x.jpg"), names="x.jpg",
        match="unsupported file type '.jpg'", field="--output")
    bad(nhplan("show", good_map, "-o", tmp_path), names=str(tmp_path), match="directory",
        field="--output")
    under_file = good_map / "out.json"  # a 'folder' that is a file
    bad(nhplan("plan", good_map, "--out", under_file), names=str(under_file),
        match="cannot write", field="--out")
    bad(nhplan("plan", good_map, "--image", tmp_path / "p.gif"), names="p.gif",
        match="unsupported file type", field="--image")


def test_nothing_already_written_is_lost(good_map: Path, tmp_path: Path) -> None:
    old_png, old_json = tmp_path / "keep.png", tmp_path / "keep.json"
    old_png.write_bytes(b"old picture")
    old_json.write_text('{"old": true}')
    broken = write(tmp_path, "broken.yaml", "bounds: [0, 0, 10]\n")
    bad(nhplan("show", broken, "-o", old_png), names=str(broken), match="bounds")
    bad(nhplan("plan", broken, "--out", old_json, "--image", old_png), names=str(broken),
        match="bounds")
    bad(nhplan("plan", good_map, "--start", "x,0,0", "--out", old_json), names="command line",
        match="not a number")
    assert old_png.read_bytes() == b"old picture"
    assert old_json.read_text() == '{"old": true}'
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "broken.yaml", "good.yaml", "keep.json", "keep.png"
    ]
