"""Every bad input of issue 2 is rejected by the library with a one-line MapFormatError/InputError
that names the file, the field (and YAML line where known) and the problem."""

from __future__ import annotations

import random
import re
import shutil
from pathlib import Path

import pytest

import nhplan
from nhplan.errors import InputError, MapFormatError

EXTERNAL = Path(__file__).resolve().parents[1] / "data"
ROS = EXTERNAL / "maps" / "ros"
MOVINGAI = EXTERNAL / "maps" / "movingai"
TPCAP = EXTERNAL / "scenarios" / "tpcap"

GOOD_YAML = """\
name: ok
bounds: [0, 0, 20, 10]
obstacles:
  - rectangle: {center: [10, 5], size: [2, 1], yaw: 0.3}
start: [2, 5, 0]
goal: [17, 5, 0]
vehicle: car
"""


def write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text, encoding="utf-8")
    return p


def rejected(
    path: Path,
    *,
    field: str | None = None,
    line: int | None = None,
    match: str = "",
    exc: type[InputError] = MapFormatError,
    **kwargs: object,
) -> InputError:
    """Load ``path`` and check the error: type, one line, file named, field, line, message."""
    with pytest.raises(exc) as info:
        nhplan.load_world(path, **kwargs)  # type: ignore[arg-type]
    err = info.value
    text = str(err)
    assert "\n" not in text, text
    assert err.source is not None and Path(err.source).name in text, text
    if field is not None:
        assert err.field == field, text
        assert f"field '{field}'" in text
    if line is not None:
        assert err.line == line, text
        assert f":{line}:" in text
    assert re.search(match, text, flags=re.IGNORECASE), text
    return err


def yaml_with(tmp_path: Path, text: str) -> Path:
    return write(tmp_path, "world.yaml", text)


# --- files ---------------------------------------------------------------------------------
def test_good_yaml_loads(tmp_path: Path) -> None:
    w = nhplan.load_world(yaml_with(tmp_path, GOOD_YAML))
    assert w.format == "nhplan-yaml" and len(w.obstacles) == 1


@pytest.mark.parametrize("name", ["none.yaml", "none.map", "none.scen", "Case99.csv", "x.pgm"])
def test_missing_file(tmp_path: Path, name: str) -> None:
    err = rejected(tmp_path / name, match="file not found")
    assert err.source == str(tmp_path / name)


def test_directory_is_not_a_map(tmp_path: Path) -> None:
    rejected(tmp_path, match="directory")


@pytest.mark.parametrize("name", ["empty.yaml", "empty.map", "empty.scen", "Case0.csv", "e.png"])
@pytest.mark.parametrize("content", ["", "  \n\n"])
def test_empty_file(tmp_path: Path, name: str, content: str) -> None:
    rejected(write(tmp_path, name, content), match="empty")


def test_yaml_with_only_comments_is_empty(tmp_path: Path) -> None:
    rejected(yaml_with(tmp_path, "# nothing here\n"), match="empty")


@pytest.mark.parametrize("name", ["bin.yaml", "bin.map", "bin.scen", "Case1.csv", "bin.dat"])
def test_binary_file(tmp_path: Path, name: str) -> None:
    data = bytes(range(256)) * 4
    rejected(write(tmp_path, name, data), match="binary|not UTF-8")


def test_non_utf8_text(tmp_path: Path) -> None:
    rejected(write(tmp_path, "latin.yaml", "name: caf\xe9\n".encode("latin-1")), match="UTF-8")


def test_unknown_format(tmp_path: Path) -> None:
    rejected(write(tmp_path, "world.txt", "hello world\n"), match="unknown map format")


def test_yaml_that_is_neither_format(tmp_path: Path) -> None:
    rejected(yaml_with(tmp_path, "foo: 1\n"), match="bounds.*image|neither")


# --- YAML syntax and structure -------------------------------------------------------------
def test_yaml_syntax_error_names_line(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "name: x\nbounds: [0, 0, 10\nobstacles: []\n")
    rejected(p, line=3, match="YAML syntax error")


def test_yaml_bad_indentation(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\n  obstacles:\n - x\n")
    rejected(p, match="YAML syntax error")


def test_top_level_not_a_mapping(tmp_path: Path) -> None:
    rejected(yaml_with(tmp_path, "- bounds\n- 1\n"), match="neither|mapping")


def test_unknown_top_level_key(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, GOOD_YAML + "obstacle: []\n")
    rejected(p, field="obstacle", line=8, match="unknown key")


# --- missing / non-numeric / non-finite fields --------------------------------------------
def test_missing_bounds(tmp_path: Path) -> None:
    rejected(yaml_with(tmp_path, "name: x\nbounds:\n"), field="bounds", line=2)


def test_missing_circle_radius(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nobstacles:\n  - circle: {center: [1, 1]}\n")
    rejected(p, field="obstacles[0].circle", line=3, match="missing required key 'radius'")


def test_missing_rectangle_size(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nobstacles:\n  - rectangle: {center: [1, 1]}\n")
    rejected(p, field="obstacles[0].rectangle", match="missing required key 'size'")


@pytest.mark.parametrize(
    ("text", "field", "line"),
    [
        ("bounds: [0, 0, ten, 10]\n", "bounds[2]", 1),
        ("bounds: [0, 0, 10, true]\n", "bounds[3]", 1),
        ("bounds: [0, 0, 10]\n", "bounds", 1),
        ("bounds: 10\n", "bounds", 1),
        ("bounds: [0, 0, 10, 10]\nstart: [1, x, 0]\n", "start[1]", 2),
        ("bounds: [0, 0, 10, 10]\ngoal: [1, 1]\n", "goal", 2),
        (
            "bounds: [0, 0, 10, 10]\nobstacles:\n  - circle:\n      center: [1, 1]\n"
            "      radius: big\n",
            "obstacles[0].circle.radius",
            5,
        ),
        (
            "bounds: [0, 0, 10, 10]\nobstacles:\n  - rectangle:\n      center: [5, 5]\n"
            "      size: [2, 1]\n      yaw: north\n",
            "obstacles[0].rectangle.yaw",
            6,
        ),
        (
            "bounds: [0, 0, 10, 10]\nobstacles:\n  - polygon: [[0, 0], [1, a], [1, 1]]\n",
            "obstacles[0].polygon[1][1]",
            3,
        ),
    ],
)
def test_non_numeric_field(tmp_path: Path, text: str, field: str, line: int) -> None:
    rejected(yaml_with(tmp_path, text), field=field, line=line)


@pytest.mark.parametrize("bad", [".nan", ".NaN", ".inf", "-.inf", "1e999"])
def test_nan_or_infinite_number(tmp_path: Path, bad: str) -> None:
    p = yaml_with(tmp_path, f"bounds: [0, 0, 10, 10]\nstart: [1, {bad}, 0]\n")
    rejected(p, field="start[1]", line=2, match="NaN|finite")


def test_nan_in_circle_center(tmp_path: Path) -> None:
    p = yaml_with(
        tmp_path, "bounds: [0, 0, 10, 10]\nobstacles:\n  - circle: {center: [.nan, 1], radius: 1}\n"
    )
    rejected(p, field="obstacles[0].circle.center[0]", line=3, match="NaN")


# --- geometry ------------------------------------------------------------------------------
@pytest.mark.parametrize("pts", ["[[0, 0], [1, 1]]", "[[0, 0], [1, 1], [0, 0]]", "[]"])
def test_polygon_with_fewer_than_3_points(tmp_path: Path, pts: str) -> None:
    p = yaml_with(tmp_path, f"bounds: [0, 0, 10, 10]\nobstacles:\n  - polygon: {pts}\n")
    rejected(p, field="obstacles[0].polygon", line=3, match="at least 3")


def test_self_intersecting_polygon(tmp_path: Path) -> None:
    p = yaml_with(
        tmp_path,
        "bounds: [0, 0, 10, 10]\nobstacles:\n  - circle: {center: [5, 5], radius: 1}\n"
        "  - polygon: [[0, 0], [2, 2], [2, 0], [0, 2]]\n",
    )
    rejected(p, field="obstacles[1].polygon", line=4, match="self-intersection")


def test_collinear_polygon(tmp_path: Path) -> None:
    p = yaml_with(
        tmp_path, "bounds: [0, 0, 10, 10]\nobstacles:\n  - polygon: [[0,0],[1,1],[2,2]]\n"
    )
    rejected(p, field="obstacles[0].polygon", match="invalid|zero area")


@pytest.mark.parametrize("radius", ["0", "-1.5"])
def test_circle_radius_not_positive(tmp_path: Path, radius: str) -> None:
    p = yaml_with(
        tmp_path,
        f"bounds: [0, 0, 10, 10]\nobstacles:\n  - circle:\n      center: [1, 1]\n"
        f"      radius: {radius}\n",
    )
    rejected(p, field="obstacles[0].circle.radius", line=5, match="radius must be > 0")


def test_rectangle_size_not_positive(tmp_path: Path) -> None:
    p = yaml_with(
        tmp_path,
        "bounds: [0, 0, 10, 10]\nobstacles:\n  - rectangle: {center: [1, 1], size: [0, 1]}\n",
    )
    rejected(p, field="obstacles[0].rectangle.size", line=3, match="> 0")


def test_unknown_obstacle_kind(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nobstacles:\n  - triangle: [1, 2, 3]\n")
    rejected(p, field="obstacles[0]", line=3, match="unknown obstacle kind 'triangle'")


@pytest.mark.parametrize("bounds", ["[10, 0, 0, 10]", "[0, 10, 10, 0]", "[0, 0, 0, 10]"])
def test_inverted_bounds(tmp_path: Path, bounds: str) -> None:
    p = yaml_with(tmp_path, f"name: inverted\nbounds: {bounds}\n")
    rejected(p, field="bounds", line=2, match="inverted")


@pytest.mark.parametrize(("key", "pose"), [("start", "[-1, 5, 0]"), ("goal", "[5, 10.5, 1]")])
def test_start_or_goal_outside_bounds(tmp_path: Path, key: str, pose: str) -> None:
    p = yaml_with(tmp_path, f"bounds: [0, 0, 10, 10]\n{key}: {pose}\n")
    rejected(p, field=key, line=2, match="outside the bounds")


# --- vehicle -------------------------------------------------------------------------------
def test_unknown_vehicle_preset(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\n\nvehicle: tractor\n")
    rejected(p, field="vehicle", line=3, match="unknown vehicle preset 'tractor'")


def test_unknown_vehicle_preset_in_mapping(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nvehicle:\n  preset: bus\n")
    rejected(p, field="vehicle", match="unknown vehicle preset 'bus'")


def test_invalid_vehicle_parameter(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nvehicle:\n  preset: car\n  wheelbase: -2\n")
    rejected(p, field="vehicle.wheelbase", line=4, match="> 0")


def test_vehicle_mapping_is_used(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nvehicle: {preset: car, max_steer: 0.5}\n")
    car = nhplan.load_world(p).vehicle
    assert car is not None and car.max_steer == 0.5 and car.wheelbase == 2.7


# --- ROS map_server ------------------------------------------------------------------------
def ros_yaml(tmp_path: Path, image: str = "m.pgm", **over: str) -> Path:
    fields = {
        "image": image,
        "resolution": "0.05",
        "origin": "[0.0, 0.0, 0.0]",
        "negate": "0",
        "occupied_thresh": "0.65",
        "free_thresh": "0.196",
    }
    fields.update(over)
    text = "".join(f"{k}: {v}\n" for k, v in fields.items() if v != "DROP")
    return write(tmp_path, "map.yaml", text)


def pgm(
    tmp_path: Path, name: str = "m.pgm", w: int = 4, h: int = 3, data: bytes | None = None
) -> Path:
    body = data if data is not None else bytes([255, 0, 205, 254] * (w * h // 4))
    return write(tmp_path, name, f"P5\n{w} {h}\n255\n".encode() + body)


def test_ros_missing_image(tmp_path: Path) -> None:
    rejected(ros_yaml(tmp_path, image="absent.pgm"), field="image", line=1, match="not found")


def test_ros_truncated_image(tmp_path: Path) -> None:
    pgm(tmp_path, w=40, h=30, data=bytes(100))
    rejected(ros_yaml(tmp_path), match="truncated")


def test_ros_truncated_real_png(tmp_path: Path) -> None:
    src = ROS / "karlkurzer-path_planner" / "map_demo.png"
    write(tmp_path, "m.png", src.read_bytes()[: src.stat().st_size // 2])
    err = rejected(ros_yaml(tmp_path, image="m.png", resolution="1"), field="image", line=1,
                   match=r"map\.yaml:1: field 'image' \(.*m\.png\): truncated image")
    assert err.referenced is not None and err.referenced.endswith("m.png")


def test_ros_image_not_an_image(tmp_path: Path) -> None:
    write(tmp_path, "m.pgm", "this is not an image\n")
    err = rejected(ros_yaml(tmp_path), field="image", match="not a readable image")
    assert err.source is not None and err.source.endswith("map.yaml")
    assert err.referenced is not None and err.referenced.endswith("m.pgm")


def test_ros_empty_image(tmp_path: Path) -> None:
    write(tmp_path, "m.pgm", b"")
    rejected(ros_yaml(tmp_path), match="empty")


@pytest.mark.parametrize(
    ("over", "field", "match"),
    [
        ({"resolution": "DROP"}, None, "missing required key 'resolution'"),
        ({"resolution": "fine"}, "resolution", "must be a number"),
        ({"resolution": "-0.05"}, "resolution", "> 0"),
        ({"resolution": ".nan"}, "resolution", "NaN"),
        ({"origin": "[0, 0, .inf]"}, "origin[2]", "finite"),
        ({"origin": "[0]"}, "origin", "2 or 3"),
        ({"occupied_thresh": "1.5"}, "occupied_thresh", "between 0 and 1"),
        ({"free_thresh": "0.9"}, "free_thresh", "above occupied_thresh"),
        ({"negate": "2"}, "negate", "0 or 1"),
        ({"mode": "fancy"}, "mode", "unknown mode"),
        ({"image": "[1, 2]"}, "image", "image file name"),
    ],
)
def test_ros_bad_fields(
    tmp_path: Path, over: dict[str, str], field: str | None, match: str
) -> None:
    pgm(tmp_path)
    rejected(ros_yaml(tmp_path, **over), field=field, match=match)


def test_ros_good_small_map(tmp_path: Path) -> None:
    pgm(tmp_path)
    w = nhplan.load_world(ros_yaml(tmp_path))
    assert w.format == "ros" and w.grid is not None and w.grid.shape == (3, 4)


def test_bare_image_needs_cell_size(tmp_path: Path) -> None:
    p = pgm(tmp_path)
    rejected(p, match="cell_size")
    assert nhplan.load_world(p, cell_size=0.5).bounds.as_list() == [0.0, 0.0, 2.0, 1.5]


def test_cell_size_rejected_for_vector_formats(tmp_path: Path) -> None:
    rejected(yaml_with(tmp_path, GOOD_YAML), exc=InputError, field="cell_size", cell_size=2.0)


@pytest.mark.parametrize("cell", [0.0, -1.0, float("nan")])
def test_cell_size_must_be_positive(tmp_path: Path, cell: float) -> None:
    shutil.copy(MOVINGAI / "Kei18-pypibt" / "random-32-32-10.map", tmp_path / "r.map")
    rejected(tmp_path / "r.map", exc=InputError, field="cell_size", cell_size=cell)


# --- MovingAI ------------------------------------------------------------------------------
def mai(tmp_path: Path, header: str, rows: list[str], name: str = "g.map") -> Path:
    return write(tmp_path, name, header + "map\n" + "\n".join(rows) + "\n")


def test_movingai_height_mismatch(tmp_path: Path) -> None:
    p = mai(tmp_path, "type octile\nheight 4\nwidth 3\n", ["...", ".@.", "..."])
    rejected(p, field="height", line=2, match="height 4 but the grid has 3 rows")


def test_movingai_width_mismatch(tmp_path: Path) -> None:
    p = mai(tmp_path, "type octile\nheight 3\nwidth 3\n", ["...", ".@..", "..."])
    rejected(p, field="width", line=6, match="width 3 but grid row 1 has 4")


@pytest.mark.parametrize(
    ("header", "field", "line"),
    [
        ("kind octile\nheight 3\nwidth 3\n", "type", 1),
        ("type octile\nheight three\nwidth 3\n", "height", 2),
        ("type octile\nheight 3\nwide 3\n", "width", 3),
        ("type octile\nheight 0\nwidth 3\n", "height", 2),
    ],
)
def test_movingai_bad_header(tmp_path: Path, header: str, field: str, line: int) -> None:
    rejected(mai(tmp_path, header, ["...", "...", "..."]), field=field, line=line)


def test_movingai_missing_map_line(tmp_path: Path) -> None:
    p = write(tmp_path, "g.map", "type octile\nheight 1\nwidth 3\ngrid\n...\n")
    rejected(p, field="map", line=4)


def test_scen_size_mismatch(tmp_path: Path) -> None:
    mai(tmp_path, "type octile\nheight 3\nwidth 3\n", ["...", ".@.", "..."])
    p = write(
        tmp_path,
        "g.scen",
        "version 1\n0\tg.map\t3\t3\t0\t0\t2\t2\t2.8\n0\tg.map\t4\t3\t0\t0\t2\t2\t2.8\n",
    )
    rejected(p, field="width", line=3, match="4 x 3")


def test_scen_bad_fields(tmp_path: Path) -> None:
    mai(tmp_path, "type octile\nheight 3\nwidth 3\n", ["...", ".@.", "..."])
    rejected(
        write(tmp_path, "a.scen", "version 1\n0\tg.map\t3\t3\t0\t9\t2\t2\t2.8\n"),
        field="sx",
        line=2,
        match="outside",
    )
    rejected(
        write(tmp_path, "b.scen", "version 1\n0\tg.map\t3\t3\tx\t0\t2\t2\t2.8\n"),
        field="sx",
        line=2,
        match="whole number",
    )
    rejected(write(tmp_path, "c.scen", "version 1\n0\tg.map\t3\t3\n"), line=2, match="9 tab")
    rejected(
        write(tmp_path, "d.scen", "version 1\n0\tnone.map\t3\t3\t0\t0\t2\t2\t2.8\n"),
        field="map",
        line=2,
        match="not found",
    )
    rejected(write(tmp_path, "e.scen", "versio 1\n"), field="version", line=1)
    rejected(
        write(tmp_path, "f.scen", "version 1\n0\tg.map\t3\t3\t0\t0\t2\t2\tnan\n"),
        field="optimal_length",
        line=2,
    )


# --- TPCAP ---------------------------------------------------------------------------------
def test_tpcap_bad_values(tmp_path: Path) -> None:
    good = "0,0,0,5,0,0,1,3,1,1,2,1,2,2"
    assert len(nhplan.load_world(write(tmp_path, "Case0.csv", good)).obstacles) == 1
    rejected(
        write(tmp_path, "Case1.csv", good.replace("5,", "five,", 1)),
        field="xf",
        line=1,
        match="must be a number",
    )
    rejected(
        write(tmp_path, "Case2.csv", good.replace("5,", "nan,", 1)), field="xf", match="finite"
    )
    rejected(write(tmp_path, "Case3.csv", good + ",3"), match="expected 14 values")
    rejected(
        write(tmp_path, "Case4.csv", "0,0,0,5,0,0,1,2,1,1,2,1"), field="n_1", match="vertex count"
    )
    rejected(
        write(tmp_path, "Case5.csv", "0,0,0,5,0,0,1,4,0,0,2,2,2,0,0,2"),
        field="obstacle 1",
        match="self-intersection",
    )
    rejected(write(tmp_path, "Case6.csv", "0,0,0,5"), match="at least 7")
    rejected(write(tmp_path, "Case7.csv", good + "\n" + good), match="one row")


# --- nothing raw escapes ------------------------------------------------------------------
def _mutations(data: bytes, rng: random.Random, n: int) -> list[bytes]:
    out = []
    for _ in range(n):
        b = bytearray(data)
        kind = rng.randrange(3)
        if kind == 0 and len(b) > 1:
            b = b[: rng.randrange(1, len(b))]
        elif kind == 1 and b:
            for _ in range(rng.randrange(1, 4)):
                b[rng.randrange(len(b))] = rng.choice(b"-.,:[]{}\t\n x9@#")
        else:
            i = rng.randrange(len(b) + 1)
            b[i:i] = rng.choice([b"\x00", b"[", b":", b"- ", b",,", b"1e999", b"\n  "])
        out.append(bytes(b))
    return out


@pytest.mark.parametrize(
    ("src", "name"),
    [
        (None, "world.yaml"),
        (MOVINGAI / "Kei18-pypibt" / "random-32-32-10.map", "r.map"),
        (TPCAP / "Case1.csv", "Case1.csv"),
        (ROS / "nav2" / "TenByTen.yaml", "map.yaml"),
    ],
)
def test_mutated_files_raise_only_input_errors(tmp_path: Path, src: Path | None, name: str) -> None:
    """Random corruptions of valid files either load or raise an InputError: never raw ones."""
    data = GOOD_YAML.encode() if src is None else src.read_bytes()
    shutil.copy(ROS / "nav2" / "TenByTen.pgm", tmp_path / "TenByTen.pgm")
    rng = random.Random(7)
    for i, blob in enumerate(_mutations(data, rng, 60)):
        p = write(tmp_path, name, blob)
        try:
            nhplan.load_world(p)
        except InputError as err:
            assert "\n" not in str(err) and p.name in str(err), (i, str(err))


def test_mutated_images_raise_only_input_errors(tmp_path: Path) -> None:
    data = (ROS / "nav2" / "TenByTen.pgm").read_bytes()
    rng = random.Random(3)
    yaml_path = ros_yaml(tmp_path, image="TenByTen.pgm", resolution="1")
    for blob in _mutations(data, rng, 40):
        write(tmp_path, "TenByTen.pgm", blob)
        try:
            nhplan.load_world(yaml_path)
        except InputError as err:
            assert "\n" not in str(err) and "TenByTen.pgm" in str(err), str(err)


def test_duplicate_key_is_reported(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nstart: [1, 1, 0]\nstart: [2, 2, 0]\n")
    rejected(p, field="start", line=3, match="twice")


def test_vehicle_from_a_yaml_file(tmp_path: Path) -> None:
    write(
        tmp_path,
        "van.yaml",
        "wheelbase: 3.0\nlength: 5.0\nwidth: 2.0\nrear_overhang: 1.0\nmax_steer: 0.5\nname: van\n",
    )
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nvehicle: van.yaml\n")
    car = nhplan.load_world(p).vehicle
    assert car is not None and car.name == "van" and car.wheelbase == 3.0
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\n\nvehicle: bus.yaml\n")
    rejected(p, field="vehicle", line=3, match="vehicle file not found")
    write(tmp_path, "bad.yaml", "wheelbase: -3\nlength: 5\nwidth: 2\nrear_overhang: 1\n")
    p = yaml_with(tmp_path, "bounds: [0, 0, 10, 10]\nvehicle: bad.yaml\n")
    with pytest.raises(InputError, match=r"bad\.yaml.*wheelbase"):
        nhplan.load_world(p)


def test_missing_bounds_key_is_named(tmp_path: Path) -> None:
    p = yaml_with(tmp_path, "name: x\nobstacles: []\nstart: [1, 1, 0]\n")
    err = rejected(p, match="missing required key 'bounds'")
    assert err.source == str(p)


def test_ros_yaml_missing_image_key(tmp_path: Path) -> None:
    p = write(tmp_path, "map.yaml", "resolution: 0.05\norigin: [0, 0, 0]\n")
    rejected(p, match="missing required key 'image'")
