"""Hostile and broken input: control characters, errors inside referenced files, and every
input limit of :class:`nhplan.world.Limits`, through the library and the real ``nhplan``
command.  Crafted files are written to ``tmp_path``."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

import nhplan
from nhplan.errors import InputError
from nhplan.world import Limits

ROOT = Path(__file__).resolve().parents[1]
MAPS = ROOT / "maps"
DATA = ROOT / "data"
TEN = DATA / "maps" / "ros" / "nav2" / "TenByTen.pgm"
RANDOM_MAP = DATA / "maps" / "movingai" / "Kei18-pypibt" / "random-32-32-10.map"
RANDOM_SCEN = DATA / "maps" / "movingai" / "Kei18-pypibt" / "random-32-32-10-random-1.scen"
CASE1 = DATA / "scenarios" / "tpcap" / "Case1.csv"


def cli(*args: str | Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "nhplan_cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, **(env or {})},
    )


def one_line_exit_2(proc: subprocess.CompletedProcess[str], *needles: str) -> str:
    assert "Traceback" not in proc.stderr, proc.stderr
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def refused(path: Path, pattern: str, **kwargs: object) -> InputError:
    with pytest.raises(InputError) as info:
        nhplan.load_world(path, **kwargs)  # type: ignore[arg-type]
    text = str(info.value)
    assert "\n" not in text and path.name in text, text
    assert re.search(pattern, text), text
    return info.value


def ros_yaml(folder: Path, image: str = "m.pgm", name: str = "map.yaml") -> Path:
    p = folder / name
    p.write_text(f"image: {image}\nresolution: 0.05\norigin: [0, 0, 0]\n", encoding="utf-8")
    return p


# --- 1. control characters in YAML (PyYAML's ReaderError escaped the readers) --------------
CONTROL = [0x03, 0x0B, 0x11, 0x12, 0x7F]


def _with_control(src: Path, folder: Path, byte: int) -> Path:
    data = bytearray(src.read_bytes())
    pos = data.index(b"\n", len(data) // 2) - 1  # the middle of a line in the file's middle
    data[pos:pos] = bytes([byte])
    out = folder / src.name
    out.write_bytes(bytes(data))
    return out


@pytest.mark.parametrize("byte", CONTROL)
def test_control_character_in_world_yaml_library(tmp_path: Path, byte: int) -> None:
    p = _with_control(MAPS / "parallel_parking.yaml", tmp_path, byte)
    err = refused(p, rf"character U\+{byte:04X} at column \d+ is not allowed in YAML")
    assert err.line is not None and err.line > 1


@pytest.mark.parametrize("byte", [0x03, 0x7F])
def test_control_character_in_world_yaml_cli(tmp_path: Path, byte: int) -> None:
    p = _with_control(MAPS / "maze.yaml", tmp_path, byte)
    one_line_exit_2(cli("validate", p), str(p), f"U+{byte:04X}")


def test_control_character_in_ros_yaml_and_vehicle_yaml(tmp_path: Path) -> None:
    shutil.copy(TEN, tmp_path / "m.pgm")
    p = tmp_path / "map.yaml"
    p.write_bytes(b"image: m.pgm\nresolution: 0.05\x0b\norigin: [0, 0, 0]\n")
    refused(p, r"map\.yaml:2: character U\+000B")
    v = tmp_path / "van.yaml"
    v.write_bytes(b"wheelbase: 3\nlength: 5\x11\nwidth: 2\nrear_overhang: 1\nmax_steer: 0.5\n")
    with pytest.raises(InputError, match=r"van\.yaml:2: character U\+0011"):
        nhplan.load_vehicle(v)
    world = tmp_path / "w.yaml"
    world.write_text("bounds: [0, 0, 20, 10]\nvehicle: van.yaml\n", encoding="utf-8")
    refused(world, r"w\.yaml:2: field 'vehicle' \(.*van\.yaml:2\): character U\+0011")
    one_line_exit_2(cli("validate", MAPS / "maze.yaml", "--vehicle", v), "van.yaml:2", "U+0011")


def test_undecodable_and_recursive_yaml(tmp_path: Path) -> None:
    p = tmp_path / "w.yaml"
    p.write_bytes(b"bounds: [0, 0, 10, 10]\nname: \xff\xfe\n")
    refused(p, r"w\.yaml:2: not UTF-8 text")
    p.write_text("bounds: &b [0, 0, 10, *b]\n", encoding="utf-8")
    refused(p, "recursive YAML is not accepted")
    p.write_text("bounds: [0, 0, 10, 10]\nstart: [1, 1, " + "9" * 400 + "]\n", encoding="utf-8")
    refused(p, r"field 'start\[2\]': must be finite")


# --- 2. an error in a referenced file names both files -------------------------------------
def test_truncated_image_names_yaml_field_and_image(tmp_path: Path) -> None:
    (tmp_path / "trunc.pgm").write_bytes(b"P5\n40 30\n255\n" + bytes(100))
    p = ros_yaml(tmp_path, image="trunc.pgm")
    refused(p, r"map\.yaml:1: field 'image' \(.*trunc\.pgm\): truncated image")
    one_line_exit_2(
        cli("validate", p), "map.yaml:1: field 'image' (", "trunc.pgm): truncated image"
    )


def test_scen_names_its_broken_map(tmp_path: Path) -> None:
    lines = RANDOM_MAP.read_text().splitlines()
    lines[7] = lines[7][:-1]  # grid row 3 one character short
    (tmp_path / RANDOM_MAP.name).write_text("\n".join(lines) + "\n")
    scen = tmp_path / "r.scen"
    scen.write_text(RANDOM_SCEN.read_text())
    err = refused(scen, r"r\.scen:2: field 'map' \(.*random-32-32-10\.map:8, field 'width'\): ")
    assert err.referenced is not None
    one_line_exit_2(cli("validate", scen), "r.scen:2: field 'map' (", ".map:8, field 'width')")


def test_world_names_its_broken_vehicle_file(tmp_path: Path) -> None:
    (tmp_path / "van.yaml").write_text("vehicle:\n  wheelbase: -3\n  length: 5\n  width: 2\n"
                                       "  rear_overhang: 1\n  max_steer: 0.5\n")
    w = tmp_path / "w.yaml"
    w.write_text("bounds: [0, 0, 20, 10]\n\nvehicle: van.yaml\n")
    refused(w, r"w\.yaml:3: field 'vehicle' \(.*van\.yaml:2, field 'vehicle\.wheelbase'\): "
               r"must be > 0")


# --- 3. limits ----------------------------------------------------------------------------
def test_limits_defaults_and_validation() -> None:
    lim = Limits()
    assert lim.max_grid_cells == 25_000_000 and lim.max_yaml_depth == 50
    with pytest.raises(InputError, match=r"Limits\.max_obstacles"):
        Limits(max_obstacles=0)
    env = {"NHPLAN_MAX_OBSTACLES": "7"}
    assert Limits.from_env(env).max_obstacles == 7
    with pytest.raises(InputError, match="environment: field 'NHPLAN_MAX_VERTICES'"):
        Limits.from_env({"NHPLAN_MAX_VERTICES": "lots"})
    with pytest.raises(InputError, match="field 'limits'"):
        nhplan.load_world(MAPS / "maze.yaml", limits={"max_obstacles": 1})  # type: ignore[arg-type]


def _names_limit(err: InputError, name: str) -> None:
    text = str(err)
    assert f"over the limit {name} = " in text, text
    assert f"Limits({name}=...)" in text and f"NHPLAN_{name.upper()}" in text, text


def test_limit_file_size(tmp_path: Path) -> None:
    p = tmp_path / "r.map"
    shutil.copy(RANDOM_MAP, p)
    _names_limit(refused(p, "file size", limits=Limits(max_file_bytes=500)), "max_file_bytes")


def test_limit_yaml_size(tmp_path: Path) -> None:
    p = tmp_path / "w.yaml"
    shutil.copy(MAPS / "maze.yaml", p)
    err = refused(p, "YAML file size", limits=Limits(max_yaml_bytes=1000))
    _names_limit(err, "max_yaml_bytes")


def test_limit_yaml_depth(tmp_path: Path) -> None:
    p = tmp_path / "w.yaml"
    p.write_text("bounds: [0, 0, 10, 10]\ndescription: " + "[" * 100_000 + "\n")
    start = time.perf_counter()
    _names_limit(refused(p, "YAML nesting depth 51"), "max_yaml_depth")
    assert time.perf_counter() - start < 5
    p.write_text("bounds: [0, 0, 10, 10]\n" + "".join(" " * i + f"k{i}:\n" for i in range(60)))
    _names_limit(refused(p, "YAML nesting depth"), "max_yaml_depth")


def test_limit_yaml_alias_expansion_billion_laughs(tmp_path: Path) -> None:
    lol = ["bounds: [0, 0, 10, 10]", "a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lol += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    p = tmp_path / "w.yaml"
    p.write_text("\n".join(lol) + "\ndescription: *a9\n")  # 9**10 items if expanded
    start = time.perf_counter()
    _names_limit(refused(p, r"YAML nodes \(aliases expanded\)"), "max_yaml_nodes")
    assert time.perf_counter() - start < 5
    merges = ["bounds: [0, 0, 10, 10]", "a0: &a0 {x: 1}"]
    merges += [f"a{i}: &a{i} {{<<: [*a{i - 1}, *a{i - 1}], k{i}: 1}}" for i in range(1, 40)]
    p.write_text("\n".join(merges) + "\n")
    _names_limit(refused(p, "aliases expanded"), "max_yaml_nodes")


def test_limit_image_pixels(tmp_path: Path) -> None:
    # a 20-byte file that claims 6000 x 5000 pixels: refused from the header, nothing decoded
    (tmp_path / "big.pgm").write_bytes(b"P5\n6000 5000\n255\n" + bytes(10))
    err = refused(ros_yaml(tmp_path, image="big.pgm"), r"image size 6000 x 5000: pixel count")
    _names_limit(err, "max_grid_cells")
    assert "field 'image'" in str(err)
    shutil.copy(TEN, tmp_path / "m.pgm")
    err = refused(ros_yaml(tmp_path), "pixel count", limits=Limits(max_grid_cells=99))
    _names_limit(err, "max_grid_cells")
    assert nhplan.load_world(ros_yaml(tmp_path), limits=Limits(max_grid_cells=100)).grid


def test_pillow_decompression_bomb_is_an_input_error(tmp_path: Path) -> None:
    from PIL import Image

    (tmp_path / "bomb.pgm").write_bytes(b"P5\n20000 10000\n255\n" + bytes(10))  # 2e8 pixels
    big = Limits(max_grid_cells=10**9)
    refused(ros_yaml(tmp_path, image="bomb.pgm"), r"decompression-bomb.*MAX_IMAGE_PIXELS",
            limits=big)
    # Pillow's warning (between its limit and twice it) is refused too
    assert Image.MAX_IMAGE_PIXELS is not None
    (tmp_path / "warn.pgm").write_bytes(b"P5\n10000 10000\n255\n" + bytes(10))  # 1e8 pixels
    refused(ros_yaml(tmp_path, image="warn.pgm"), "decompression-bomb", limits=big)


def test_limit_obstacles_and_vertices_yaml(tmp_path: Path) -> None:
    p = tmp_path / "w.yaml"
    shutil.copy(MAPS / "open_field.yaml", p)
    err = refused(p, "obstacle count 14", limits=Limits(max_obstacles=10))
    _names_limit(err, "max_obstacles")
    assert err.field == "obstacles"
    err = refused(p, "polygon vertex count", limits=Limits(max_vertices=100))
    _names_limit(err, "max_vertices")


def test_limit_obstacles_grid(tmp_path: Path) -> None:
    p = tmp_path / "r.map"
    shutil.copy(RANDOM_MAP, p)
    err = refused(p, r"obstacle count \(merged rectangles", limits=Limits(max_obstacles=50))
    _names_limit(err, "max_obstacles")


def test_limit_movingai_dimensions(tmp_path: Path) -> None:
    p = tmp_path / "huge.map"
    p.write_text("type octile\nheight 100000\nwidth 100000\nmap\n....\n")
    err = refused(p, r"huge\.map:3: field 'width': map size 100000 x 100000: cell count")
    _names_limit(err, "max_grid_cells")


def test_limit_tpcap_counts(tmp_path: Path) -> None:
    p = tmp_path / "Case1.csv"
    p.write_text("0,0,0,5,5,0,1000000000,3\n")
    _names_limit(refused(p, "obstacle count 1,000,000,000"), "max_obstacles")
    p.write_text("0,0,0,5,5,0,2,600000,600000\n")
    err = refused(p, r"field 'n_1..n_N': polygon vertex count \(all obstacles\) 1,200,000")
    _names_limit(err, "max_vertices")
    shutil.copy(CASE1, p)
    refused(p, "vertex count", limits=Limits(max_vertices=5))


def test_limits_from_the_environment_in_the_cli(tmp_path: Path) -> None:
    p = tmp_path / "w.yaml"
    shutil.copy(MAPS / "open_field.yaml", p)
    one_line_exit_2(cli("validate", p, env={"NHPLAN_MAX_OBSTACLES": "3"}),
                    "obstacle count 14 is over the limit max_obstacles = 3",
                    "NHPLAN_MAX_OBSTACLES")
    one_line_exit_2(cli("validate", p, env={"NHPLAN_MAX_OBSTACLES": "-3"}),
                    "environment: field 'NHPLAN_MAX_OBSTACLES'")


# --- 4. messages --------------------------------------------------------------------------
def test_bare_image_names_the_argument_or_the_option(tmp_path: Path) -> None:
    shutil.copy(TEN, tmp_path / "m.pgm")
    err = refused(tmp_path / "m.pgm", "give cell_size")
    assert err.field == "cell_size"
    msg = one_line_exit_2(cli("validate", tmp_path / "m.pgm"), "m.pgm", "give --cell-size")
    assert "field '--cell-size'" in msg and "cell_size" not in msg
    msg = one_line_exit_2(cli("validate", MAPS / "maze.yaml", "--cell-size", "2"), "maze.yaml")
    assert "field '--cell-size'" in msg


def test_vehicle_file_errors_have_lines_and_every_known_key(tmp_path: Path) -> None:
    v = tmp_path / "van.yaml"
    v.write_text("wheelbase: 3\nlength: 5\nwidth: 2\nrear_overhang: 1\nmax_stear: 0.5\n")
    with pytest.raises(InputError) as info:
        nhplan.load_vehicle(v)
    err = info.value
    assert err.line == 5 and err.field == "max_stear", str(err)
    for key in ("preset", "max_steer_deg", "min_turning_radius", "max_speed", "name"):
        assert key in str(err)
    v.write_text("preset: car\nwidth: [2]\n")
    with pytest.raises(InputError, match=r"van\.yaml:2: field 'width': must be a number"):
        nhplan.load_vehicle(v)
    v.write_text("- 1\n- 2\n")
    with pytest.raises(InputError, match="must be a mapping of Car fields"):
        nhplan.load_vehicle(v)
    v.write_text("preset: car\nmax_steer: 0.5\nmax_steer_deg: 30\n")
    with pytest.raises(InputError, match=r"van\.yaml:3: field 'max_steer_deg'"):
        nhplan.load_vehicle(v)


def test_limit_coordinates(tmp_path: Path) -> None:
    # bounds of 1e300 m used to reach the collision checker and fail there with a traceback
    p = tmp_path / "w.yaml"
    p.write_text("bounds: [0, 0, 1.0e+300, 1.0e+300]\nstart: [2, 10, 0]\ngoal: [25, 10, 0]\n"
                 "vehicle: car\n")
    err = refused(p, r"w\.yaml:1: field 'bounds\[2\]': magnitude 1e\+300")
    _names_limit(err, "max_coordinate")
    one_line_exit_2(cli("validate", p), "w.yaml:1", "max_coordinate")
    p.write_text("bounds: [0, 0, 30, 20]\nvehicle: {preset: car, width: 1.0e+200}\n")
    refused(p, r"w\.yaml:2: field 'vehicle\.width': magnitude")
    c = tmp_path / "Case1.csv"
    c.write_text("1e12," + CASE1.read_text().split(",", 1)[1])
    _names_limit(refused(c, "magnitude"), "max_coordinate")
    m = tmp_path / "r.map"
    shutil.copy(RANDOM_MAP, m)
    refused(m, r"field 'cell_size': map extent", cell_size=1e8)
    shutil.copy(TEN, tmp_path / "m.pgm")
    y = tmp_path / "map.yaml"
    y.write_text("image: m.pgm\nresolution: 1.0e+9\norigin: [0, 0, 0]\n")
    refused(y, r"map\.yaml:1: field 'image' \(.*m\.pgm, field 'resolution'\): map extent")


def test_pyyaml_constructor_bug_is_an_input_error(tmp_path: Path) -> None:
    # found by the fuzzer: PyYAML's timestamp constructor raises AttributeError on this
    p = tmp_path / "w.yaml"
    p.write_text("bounds: [0, 0, 10, 10]\nname: !!timestamp x\n")
    refused(p, r"w\.yaml:2: YAML value error")
    one_line_exit_2(cli("validate", p), "w.yaml:2")


def test_vehicle_mapping_accepts_numpy_numbers_but_not_text() -> None:
    import numpy as np

    assert nhplan.vehicle({"preset": "car", "wheelbase": np.int64(3)}).wheelbase == 3.0
    with pytest.raises(InputError, match=r"field 'vehicle\.width': must be a number"):
        nhplan.vehicle({"preset": "car", "width": "2"})
