"""Bench-MR polygon worlds (SVG): every shipped file loads with the obstacles, areas and bounds
that Bench-MR's ``SvgPolygonLoader`` gives, one is planned and verified, and bad SVG is one line.

The expected numbers come from the raw text, read here the way Bench-MR's C++ reads it (line
by line: the last ``transform="translate(`` line gives the offset, each ``d=`` line's tokens
give vertices for m/l/M/L/h/v/H/V, y flipped), not from nhplan's reader (lxml + svgelements)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import shapely

import nhplan
from nhplan.errors import InputError
from nhplan.world import Limits

ROOT = Path(__file__).resolve().parents[1]
SVG_DIR = ROOT / "data" / "scenarios" / "bench-mr" / "polygon_mazes_master"
SHIPPED = sorted(SVG_DIR.glob("*.svg"))
PARKING1 = SVG_DIR / "parking1.svg"


def _number(token: str) -> float | None:
    """C++ ``stod`` on a token: the longest leading number, or ``None``."""
    for end in range(len(token), 0, -1):
        try:
            return float(token[:end])
        except ValueError:
            continue
    return None


def bench_mr_polygons(path: Path) -> list[list[tuple[float, float]]]:
    """Vertices per ``d=`` line, as Bench-MR's loader computes them (before its hull)."""
    polygons = []
    ox = oy = 0.0
    for raw in path.read_text().splitlines():
        line = raw.strip()
        if line.startswith('transform="translate('):
            a, b = line[len('transform="translate('):].split(")")[0].split(",")
            ox, oy = float(a), float(b)
        elif line.startswith("d="):
            tokens = line[3:].replace(",", " ").split()
            x = y = 0.0
            pts = []
            n = len(tokens)
            i = 0
            while i < n:
                t = tokens[i]
                if t in ("m", "l", "M", "L"):  # pairs while the first of each is a number
                    j = i + 1
                    while j < n - 1 and (a := _number(tokens[j])) is not None:
                        b = _number(tokens[j + 1])
                        assert b is not None, "Bench-MR's stod would throw here"
                        x, y = (x + a, y - b) if t in ("m", "l") else (a, -b)
                        pts.append((x, y))
                        j += 2
                        i += 2
                elif t in ("h", "v", "H", "V"):
                    j = i + 1
                    while j < n and (v := _number(tokens[j])) is not None:
                        if t == "h":
                            x += v
                        elif t == "v":
                            y -= v
                        elif t == "H":
                            x = v
                        else:
                            y = -v
                        pts.append((x, y))
                        j += 1
                        i += 1
                i += 1
            polygons.append([(px + ox, py - oy) for px, py in pts])
    return polygons


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_svg_loads_as_bench_mr_reads_it(path: Path) -> None:
    world = nhplan.load_world(path)
    expected = bench_mr_polygons(path)
    assert world.format == "bench-mr-svg" and world.start is None
    assert len(world.obstacles) == len(expected) > 0
    for obstacle, pts in zip(world.obstacles, expected, strict=True):
        hull = shapely.MultiPoint(pts).convex_hull
        assert obstacle.symmetric_difference(hull).area < 1e-9
        assert obstacle.area == pytest.approx(hull.area, rel=1e-12)
    xs = [x for pts in expected for x, _ in pts]
    ys = [y for pts in expected for _, y in pts]
    bench_bounds = [min(xs), min(ys), max(xs), max(ys)]
    assert world.metadata["bench_mr_bounds"] == pytest.approx(bench_bounds, abs=1e-12)
    pad = world.metadata["bounds_margin"]
    assert world.bounds.as_list() == pytest.approx(
        [bench_bounds[0] - pad, bench_bounds[1] - pad, bench_bounds[2] + pad,
         bench_bounds[3] + pad])
    assert world.metadata["vertices"] == sum(len(p) for p in expected)


def test_shipped_counts_and_scaling() -> None:
    counts = {p.stem: len(nhplan.load_world(p).obstacles) for p in SHIPPED}
    assert counts == {"car": 1, "parking1": 13, "parking2": 16, "parking3": 18,
                      "warehouse": 88, "warehouse2": 80, "warehouse_robot": 1}
    one = nhplan.load_world(PARKING1)
    half = nhplan.load_world(PARKING1, cell_size=0.5)  # Bench-MR's env.polygon.scaling
    assert half.obstacle_union.area == pytest.approx(one.obstacle_union.area / 4)
    assert half.metadata["bench_mr_bounds"] == pytest.approx(
        [v / 2 for v in one.metadata["bench_mr_bounds"]])


def test_parking1_is_planned_into_a_bay_and_verified() -> None:
    world = nhplan.load_world(PARKING1)
    start, goal = (1.5, -7.2, 0.0), (4.0, -2.5, math.pi / 2)  # the aisle; the top-row gap
    result = nhplan.plan(world, "car", start, goal, seed=1, time_limit=20.0, simplify=False)
    assert result.status == nhplan.Status.EXACT, result.message
    assert result.feasible
    states = result.trajectory.states
    again = nhplan.verify(states, result.trajectory.directions, world, nhplan.vehicle("car"),
                          nhplan.Pose(*start), nhplan.Pose(*goal))
    assert again.feasible, again.violations


# --- bad SVG ---------------------------------------------------------------------------------
HEAD = ('<?xml version="1.0"?>\n<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">\n'
        '<g id="layer1" transform="translate(-1,-2)">\n')
TAIL = "</g>\n</svg>\n"


def _svg(tmp_path: Path, body: str, name: str = "w.svg", head: str = HEAD) -> Path:
    p = tmp_path / name
    p.write_text(head + body + TAIL)
    return p


def refused(path: Path, *needles: str, **kwargs: object) -> str:
    with pytest.raises(InputError) as info:
        nhplan.load_world(path, **kwargs)  # type: ignore[arg-type]
    text = str(info.value)
    assert "\n" not in text and path.name in text, text
    for needle in needles:
        assert needle in text, text
    return text


SQUARE = '<path id="sq" d="m 2,3 1,0 0,1 -1,0 z"/>\n'


def test_a_crafted_square(tmp_path: Path) -> None:
    world = nhplan.load_world(_svg(tmp_path, SQUARE))
    # (2,3) + translate (-1,-2) = (1,1), y flipped: the unit square [1,2] x [-2,-1]
    assert world.obstacles[0].symmetric_difference(shapely.box(1, -2, 2, -1)).area < 1e-12
    # an editor's external DOCTYPE line is accepted (its DTD is never fetched)
    public = HEAD.replace("<svg ", '<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" '
                          '"http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">\n<svg ', 1)
    again = nhplan.load_world(_svg(tmp_path, SQUARE, name="public.svg", head=public))
    assert again.obstacles[0].equals(world.obstacles[0])


@pytest.mark.parametrize(
    ("body", "needles"),
    [
        ('<path id="c" d="m 1,1 c 1,1 2,2 3,3 z"/>',
         ("field 'path[id=c].d'", "curve commands (c)")),
        ('<rect id="r" x="1" y="1" width="2" height="2"/>', ("<rect> is not read",)),
        ('<path id="s" d="M 1,1 2,1 2,2 Z M 5,5 6,5 6,6 Z"/>', ("2 subpaths in one path",)),
        ('<path id="x" d="m 1,1 2,0 0,2 q"/>', ("curve commands (q)",)),
        ('<path id="g" d="m 1,1 2,0 0,2 #"/>', ("unexpected character '#'",)),
        ('<path id="n" d="m 1,1 2"/>', ("field 'path[id=n].d'", "invalid path data")),
        ('<path id="h" d="h 1 v 1 h -1 z"/>', ("must start with a moveto",)),
        ('<path id="l" d="m 1,1 2,2 4,4 z"/>', ("enclose no area",)),
        ('<path id="t" transform="rotate(30)" d="m 1,1 2,0 0,2 z"/>', ("nested transforms",)),
        ('<path id="big" d="m 1e300,1 1e300,0 0,2 z"/>',
         ("coordinate magnitude 2e+300 is over the limit max_coordinate",)),
        ('<path id="e" d="m 1,1 1e999,0 0,2 z"/>', ("max_coordinate",)),
    ],
)
def test_bad_paths_are_one_line(tmp_path: Path, body: str, needles: tuple[str, ...]) -> None:
    refused(_svg(tmp_path, body + "\n"), *needles)


def test_bad_files_are_one_line(tmp_path: Path) -> None:
    refused(_svg(tmp_path, "", name="empty.svg"), "has no <path>")
    p = tmp_path / "trunc.svg"
    p.write_bytes(PARKING1.read_bytes()[:3000])
    refused(p, "XML syntax error")
    p = tmp_path / "html.svg"
    p.write_text("<html><body/></html>")
    refused(p, "not an SVG file (root element <html>")
    rotated = HEAD.replace("translate(-1,-2)", "matrix(0,1,-1,0,0,0)")
    refused(_svg(tmp_path, SQUARE, name="rot.svg", head=rotated), "g[id=layer1].transform",
            "Bench-MR's loader reads one translate(x, y)")
    laughs = ('<?xml version="1.0"?>\n<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa">'
              + "".join(f'<!ENTITY {c} "{("&" + p + ";") * 10}">'
                        for p, c in zip("abcdefgh", "bcdefghi", strict=True))
              + ']>\n<svg xmlns="http://www.w3.org/2000/svg"><path id="&i;" d="m 0,0 1,0 0,1 z"/>'
              "</svg>\n")
    p = tmp_path / "laughs.svg"
    p.write_text(laughs)
    refused(p)  # lxml's entity amplification guard or the DTD refusal: one line either way
    p = tmp_path / "w.svg"
    p.write_text(PARKING1.read_text().replace('d="m 168.54641', 'd="m 168.5464x1', 1))
    proc = subprocess.run([sys.executable, "-m", "nhplan_cli", "validate", str(p)],
                          capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "w.svg" in proc.stderr, proc.stderr
    assert "field 'path[id=path815].d'" in proc.stderr, proc.stderr


def _names_limit(text: str, name: str) -> None:
    assert f"over the limit {name} = " in text, text
    assert f"Limits({name}=...)" in text and f"NHPLAN_{name.upper()}" in text, text


def test_limits(tmp_path: Path) -> None:
    p = tmp_path / "parking1.svg"
    p.write_bytes(PARKING1.read_bytes())
    _names_limit(refused(p, "file size", limits=Limits(max_xml_bytes=5000)), "max_xml_bytes")
    _names_limit(refused(p, "obstacle count (paths) 13", limits=Limits(max_obstacles=12)),
                 "max_obstacles")
    _names_limit(refused(p, "polygon vertex count", limits=Limits(max_vertices=100)),
                 "max_vertices")
    _names_limit(refused(p, "translate magnitude 165.589", limits=Limits(max_coordinate=10)),
                 "max_coordinate")
    nhplan.load_world(p, limits=Limits(max_obstacles=13, max_vertices=230, max_xml_bytes=8889))
