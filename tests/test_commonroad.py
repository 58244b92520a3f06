"""CommonRoad scenarios: the shipped tutorial scenario read through commonroad-io and planned,
crafted files with every obstacle and goal shape and several planning problems (library and
``--problem`` on the command line), bad files, and every input limit that applies.

Expected geometry is derived from the XML itself (read here with lxml), not from the reader."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import shapely
from lxml import etree

import nhplan
from nhplan.errors import InputError
from nhplan.world import Limits

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "data" / "scenarios" / "commonroad" / "ZAM_Tutorial-1_2_T-1.xml"


def cli(*args: str | Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "nhplan_cli", *map(str, args)],
        capture_output=True, text=True, timeout=120, env={**os.environ, **(env or {})},
    )


def one_line_exit_2(proc: subprocess.CompletedProcess[str], *needles: str) -> str:
    assert "Traceback" not in proc.stderr, proc.stderr
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def refused(path: Path, *needles: str, **kwargs: object) -> str:
    with pytest.raises(InputError) as info:
        nhplan.load_world(path, **kwargs)  # type: ignore[arg-type]
    text = str(info.value)
    assert "\n" not in text and path.name in text, text
    for needle in needles:
        assert needle in text, text
    return text


def _names_limit(text: str, name: str) -> None:
    assert f"over the limit {name} = " in text, text
    assert f"Limits({name}=...)" in text and f"NHPLAN_{name.upper()}" in text, text


# --- crafted scenarios, built from the tutorial with lxml -------------------------------------
def _el(tag: str, text: str | None = None, **attrs: str) -> etree._Element:
    e = etree.Element(tag, **attrs)
    if text is not None:
        e.text = text
    return e


def _sub(parent: etree._Element, tag: str, text: str | None = None) -> etree._Element:
    e = etree.SubElement(parent, tag)
    if text is not None:
        e.text = text
    return e


def _point(parent: etree._Element, x: float, y: float) -> None:
    p = _sub(parent, "point")
    _sub(p, "x", repr(x))
    _sub(p, "y", repr(y))


def _state(parent: etree._Element, tag: str, x: float, y: float, yaw: float) -> None:
    s = _sub(parent, tag)
    _point(_sub(s, "position"), x, y)
    _sub(_sub(s, "orientation"), "exact", repr(yaw))
    _sub(_sub(s, "time"), "exact", "0")
    if tag == "initialState":
        for name in ("velocity", "yawRate", "slipAngle"):
            _sub(_sub(s, name), "exact", "0.0")


def _static(root: etree._Element, ident: int, x: float, y: float, yaw: float,
            shape: etree._Element) -> None:
    obs = _el("staticObstacle", id=str(ident))
    _sub(obs, "type", "parkedVehicle")
    _sub(obs, "shape").append(shape)
    _state(obs, "initialState", x, y, yaw)
    root.insert(list(root).index(root.find("planningProblem")), obs)


def _circle(radius: float, center: tuple[float, float] | None = None) -> etree._Element:
    c = _el("circle")
    _sub(c, "radius", repr(radius))
    if center is not None:
        cc = _sub(c, "center")
        _sub(cc, "x", repr(center[0]))
        _sub(cc, "y", repr(center[1]))
    return c


def _rectangle(length: float, width: float, center: tuple[float, float] | None = None,
               yaw: float | None = None) -> etree._Element:
    r = _el("rectangle")
    _sub(r, "length", repr(length))
    _sub(r, "width", repr(width))
    if yaw is not None:
        _sub(r, "orientation", repr(yaw))
    if center is not None:
        cc = _sub(r, "center")
        _sub(cc, "x", repr(center[0]))
        _sub(cc, "y", repr(center[1]))
    return r


def _polygon(points: list[tuple[float, float]]) -> etree._Element:
    p = _el("polygon")
    for x, y in points:
        _point(p, x, y)
    return p


def _problem(root: etree._Element, ident: int, start: tuple[float, float, float],
             goal: list[etree._Element], interval: tuple[float, float] | None,
             time_only: bool = False) -> None:
    pp = _el("planningProblem", id=str(ident))
    _state(pp, "initialState", *start)
    g = _sub(pp, "goalState")
    if not time_only:
        pos = _sub(g, "position")
        for shape in goal:
            pos.append(shape)
    if interval is not None:
        o = _sub(g, "orientation")
        _sub(o, "intervalStart", repr(interval[0]))
        _sub(o, "intervalEnd", repr(interval[1]))
    t = _sub(g, "time")
    _sub(t, "intervalStart", "0")
    _sub(t, "intervalEnd", "50")
    root.append(pp)


def _tutorial() -> etree._Element:
    return etree.parse(str(TUTORIAL)).getroot()


def _write(root: etree._Element, path: Path) -> Path:
    path.write_bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8"))
    return path


TRIANGLE = [(-1.0, -1.0), (2.0, -1.0), (0.0, 1.5)]


@pytest.fixture(scope="module")
def crafted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tutorial plus a circle and a polygon obstacle and two more planning problems."""
    root = _tutorial()
    _static(root, 501, 60.0, -3.5, 0.0, _circle(1.5))
    _static(root, 502, 80.0, 4.0, math.pi / 2, _polygon(TRIANGLE))
    _problem(root, 101, (20.0, -3.5, 0.1), [_rectangle(10.0, 3.0, (150.0, 0.0), 0.0)],
             (-0.2, 0.2))
    _problem(root, 102, (10.0, 0.0, 0.0),
             [_circle(2.0, (120.0, -3.5)), _rectangle(4.0, 2.0, (130.0, -3.5), 0.0)], None)
    return _write(root, tmp_path_factory.mktemp("cr") / "crafted.xml")


# --- the shipped scenario -----------------------------------------------------------------
def test_tutorial_loads_as_its_xml_says() -> None:
    t0 = time.perf_counter()
    world = nhplan.load_world(TUTORIAL)
    assert time.perf_counter() - t0 < 30  # loose: a hung reader fails, a busy machine does not
    xml = _tutorial()
    assert world.format == "commonroad" and world.vehicle is None
    assert world.metadata["planning_problems"] == ["100"]
    assert world.metadata["dynamic_obstacles"] == len(xml.findall("dynamicObstacle")) == 2
    assert world.metadata["lanelets"] == len(xml.findall("lanelet")) == 3
    # start: the initial state's point and orientation
    init = xml.find("planningProblem/initialState")
    assert world.start == nhplan.Pose(float(init.findtext("position/point/x")),
                                      float(init.findtext("position/point/y")),
                                      float(init.findtext("orientation/exact")))
    # the one static obstacle: a 4.5 m x 2 m rectangle at its initial pose
    (obs_el,) = xml.findall("staticObstacle")
    length = float(obs_el.findtext("shape/rectangle/length"))
    width = float(obs_el.findtext("shape/rectangle/width"))
    cx = float(obs_el.findtext("initialState/position/point/x"))
    cy = float(obs_el.findtext("initialState/position/point/y"))
    yaw = float(obs_el.findtext("initialState/orientation/exact"))
    u = np.array([math.cos(yaw), math.sin(yaw)])
    v = np.array([-math.sin(yaw), math.cos(yaw)])
    corners = [np.array([cx, cy]) + a * length / 2 * u + b * width / 2 * v
               for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
    expected = shapely.Polygon(corners)
    (obstacle,) = world.obstacles
    assert obstacle.symmetric_difference(expected).area < 1e-9
    # the goal: lanelet 1 (left bound, then the right bound backwards) and the interval
    goal_el = xml.find("planningProblem/goalState")
    ref = goal_el.find("position/lanelet").get("ref")
    lanelet = next(e for e in xml.findall("lanelet") if e.get("id") == ref)
    left = [(float(p.findtext("x")), float(p.findtext("y")))
            for p in lanelet.findall("leftBound/point")]
    right = [(float(p.findtext("x")), float(p.findtext("y")))
             for p in lanelet.findall("rightBound/point")]
    lane = shapely.Polygon(left + right[::-1])
    region = world.metadata["goal_region"]
    assert region["polygon"].symmetric_difference(lane).area < 1e-9
    lo = float(goal_el.findtext("orientation/intervalStart"))
    hi = float(goal_el.findtext("orientation/intervalEnd"))
    assert region["heading_interval"] == (lo, hi)
    assert world.metadata["goal_time_interval"] == (35.0, 40.0)
    assert lane.contains(shapely.Point(world.goal.x, world.goal.y))
    assert lo <= world.goal.yaw <= hi
    # bounds: obstacles, start and goal shapes plus the margin
    xs = [*obstacle.exterior.xy[0], *lane.exterior.xy[0], world.start.x]
    ys = [*obstacle.exterior.xy[1], *lane.exterior.xy[1], world.start.y]
    m = world.metadata["bounds_margin"]
    assert world.bounds.as_list() == pytest.approx(
        [min(xs) - m, min(ys) - m, max(xs) + m, max(ys) + m])


def test_tutorial_is_planned_into_its_goal_region_and_verified() -> None:
    world = nhplan.load_world(TUTORIAL)
    result = nhplan.plan(world, "car", seed=1, time_limit=20.0, simplify=False)
    assert result.status == nhplan.Status.EXACT, result.message
    assert result.feasible
    # the goal region came from the file, and the path ends inside it (checked here again)
    region = result.goal_region
    assert region is not None and region.polygon is not None
    lane = world.metadata["goal_region"]["polygon"]
    assert region.polygon.equals(lane)
    states = result.trajectory.states
    end = states[-1]
    assert lane.contains(shapely.Point(end[0], end[1]))
    lo, hi = world.metadata["goal_region"]["heading_interval"]
    assert lo - 1e-9 <= math.remainder(end[2], 2 * math.pi) <= hi + 1e-9
    again = nhplan.verify(states, result.trajectory.directions, world, nhplan.vehicle("car"),
                          world.start, None, goal_polygon=lane, goal_heading_interval=(lo, hi))
    assert again.feasible, again.violations


# --- crafted files: every shape, several problems -------------------------------------------
def test_circle_polygon_obstacles_and_problems_by_id(crafted: Path) -> None:
    worlds = [s.world for s in nhplan.load_scenarios(crafted)]
    assert [w.metadata["planning_problem_id"] for w in worlds] == ["100", "101", "102"]
    first = nhplan.load_world(crafted)
    assert first.metadata["planning_problem_id"] == "100"
    assert len(first.obstacles) == 3 and all(w.bounds == first.bounds for w in worlds)
    circle, triangle = first.obstacles[1], first.obstacles[2]
    # the circle is circumscribed: it holds the true circle and is at most 0.2 % larger
    true_circle = shapely.Point(60.0, -3.5).buffer(1.5, quad_segs=512)
    assert circle.buffer(1e-9).contains(true_circle)
    assert math.pi * 1.5**2 < circle.area < 1.002 * math.pi * 1.5**2
    # the triangle is placed at its initial state (rotated by 90 degrees about (80, 4))
    moved = shapely.Polygon([(80.0 - y, 4.0 + x) for x, y in TRIANGLE])
    assert triangle.symmetric_difference(moved).area < 1e-9
    w101 = nhplan.load_world(crafted, problem=101)
    assert nhplan.load_world(crafted, problem="101").start == w101.start
    assert w101.start == nhplan.Pose(20.0, -3.5, 0.1)
    box = shapely.box(145.0, -1.5, 155.0, 1.5)
    assert w101.metadata["goal_region"]["polygon"].symmetric_difference(box).area < 1e-9
    assert w101.metadata["goal_region"]["heading_interval"] == (-0.2, 0.2)
    assert (w101.goal.x, w101.goal.y, w101.goal.yaw) == pytest.approx((150.0, 0.0, 0.0))
    # two goal shapes are one region; a circle goal is inscribed; no interval: any heading
    w102 = nhplan.load_world(crafted, problem=102)
    region = w102.metadata["goal_region"]
    assert region["heading_interval"] is None and region["heading_tolerance"] == math.pi
    true_goal = shapely.Point(120.0, -3.5).buffer(2.0, quad_segs=512)
    assert true_goal.buffer(1e-9).contains(region["polygon"].intersection(
        shapely.box(117.0, -6.0, 121.0, -1.0)))
    assert region["polygon"].contains(shapely.Point(130.0, -3.5))
    assert region["polygon"].contains(shapely.Point(w102.goal.x, w102.goal.y))


def test_problem_option_on_the_command_line(crafted: Path, tmp_path: Path) -> None:
    proc = cli("validate", crafted, "--vehicle", "car")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert [line.split(":")[0].rsplit(" ", 1)[1] for line in lines] == ["100", "101", "102"]
    assert "start (20, -3.5, 0.100) free" in lines[1], lines
    one_line_exit_2(cli("validate", crafted, "--problem", "7"),
                    crafted.name, "field '--problem'", "IDs in the file: 100, 101, 102")
    png = tmp_path / "p101.png"
    proc = cli("show", crafted, "--problem", "101", "--vehicle", "car", "-o", png)
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    one_line_exit_2(cli("plan", TUTORIAL, "--problem", "101", "--vehicle", "car"),
                    "field '--problem'", "IDs in the file: 100")


@pytest.mark.slow
def test_plan_on_the_command_line_plans_into_the_files_goal_region(
    crafted: Path, tmp_path: Path
) -> None:
    out = tmp_path / "p100.json"
    proc = cli("plan", crafted, "--problem", "100", "--vehicle", "car", "--no-simplify",
               "--seed", "1", "--time", "30", "--out", out)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    goal = data["goal_tolerance"]  # the file's goal region (lanelet 1), not a pose
    lane = nhplan.load_world(crafted).metadata["goal_region"]["polygon"]
    assert shapely.Polygon(goal["polygon"]).symmetric_difference(lane).area < 1e-9
    assert goal["heading_interval"] == [-1.0491, 0.95091]
    x, y, yaw = data["states"][-1][:3]
    assert lane.contains(shapely.Point(x, y)) and -1.0491 <= yaw <= 0.95091
    assert data["start"][:3] == pytest.approx([15.0, 0.0, 0.0])


def test_library_problem_argument_is_checked(crafted: Path) -> None:
    refused(crafted, "field 'problem'", "no <planningProblem> has ID 9", problem=9)
    with pytest.raises(InputError, match="applies only to CommonRoad"):
        nhplan.load_world(ROOT / "maps" / "maze.yaml", problem=1)


# --- what commonroad-io does not model, and bad files --------------------------------------
def test_goal_without_position_and_shape_groups_are_one_line(tmp_path: Path) -> None:
    root = _tutorial()
    _problem(root, 103, (10.0, 0.0, 0.0), [], (-0.2, 0.2), time_only=True)
    refused(_write(root, tmp_path / "timed.xml"), "planningProblem[id=103].goalState[0].position",
            "the goal has no position", problem=103)
    root = _tutorial()
    group = _el("rectangle")
    _static(root, 601, 50.0, 0.0, 0.0, _circle(1.0))
    root.find("staticObstacle[@id='601']/shape").append(group)
    text = refused(_write(root, tmp_path / "group.xml"), "shape group")
    assert "staticObstacle[id=601].shape" in text
    root = _tutorial()
    _problem(root, 104, (10.0, 0.0, 0.0), [_rectangle(4.0, 2.0, (130.0, -3.5), 0.0)], None)
    _problem(root, 105, (10.0, 0.0, 0.0), [_rectangle(4.0, 2.0, (130.0, -3.5), 0.0)], None)
    root.find("planningProblem[@id='105']/goalState").addnext(
        etree.fromstring("<goalState><position><rectangle><length>2</length><width>2</width>"
                         "<center><x>10</x><y>0</y></center></rectangle></position>"
                         "<orientation><intervalStart>0</intervalStart><intervalEnd>1"
                         "</intervalEnd></orientation><time><intervalStart>0</intervalStart>"
                         "<intervalEnd>9</intervalEnd></time></goalState>"))
    refused(_write(root, tmp_path / "alternatives.xml"), "different orientation intervals")


@pytest.mark.parametrize(
    ("edit", "needles"),
    [
        (lambda r: r.find("staticObstacle/shape/rectangle/length").__setattr__("text", "long"),
         ("field 'staticObstacle[id=43].shape.rectangle.length'", "must be a number, got 'long'")),
        (lambda r: r.find("staticObstacle/shape/rectangle/width").__setattr__("text", "-2"),
         ("rectangle.width'", "must be > 0")),
        (lambda r: r.find("planningProblem/initialState/position/point/x").__setattr__(
            "text", "nan"), ("initialState.position.point.x'", "must be finite")),
        (lambda r: r.set("commonRoadVersion", "2099z"), ("field 'commonRoadVersion'",)),
        (lambda r: r.remove(r.find("planningProblem")), ("has no <planningProblem>",)),
        (lambda r: r.find("planningProblem/goalState/position/lanelet").set("ref", "77"),
         ("field 'planningProblem[id=100].goalState.position.lanelet.ref'", "lanelet '77'")),
        (lambda r: r.append(__import__("copy").deepcopy(r.find("planningProblem"))),
         ("planning problem ID 100 appears twice",)),
        (lambda r: r.find("staticObstacle/shape/rectangle").remove(
            r.find("staticObstacle/shape/rectangle/width")), ("commonroad-io cannot read it",)),
    ],
)
def test_bad_fields_are_one_line_naming_file_and_field(
    tmp_path: Path, edit: object, needles: tuple[str, ...]
) -> None:
    root = _tutorial()
    edit(root)  # type: ignore[operator]
    p = _write(root, tmp_path / "bad.xml")
    refused(p, *needles)
    if "length" in needles[0]:  # the command line says the same, once
        one_line_exit_2(cli("validate", p), p.name, needles[0])


def test_not_xml_not_commonroad_truncated(tmp_path: Path) -> None:
    p = tmp_path / "trunc.xml"
    p.write_bytes(TUTORIAL.read_bytes()[:5000])
    refused(p, "XML syntax error")
    p = tmp_path / "other.xml"
    p.write_text("<?xml version='1.0'?><osm version='0.6'/>")
    refused(p, "not a CommonRoad scenario (root element <osm>")
    one_line_exit_2(cli("plan", p, "--vehicle", "car"), "other.xml", "not a CommonRoad")


# --- bounded input --------------------------------------------------------------------------
def test_limit_xml_size(tmp_path: Path) -> None:
    p = tmp_path / "big.xml"
    p.write_bytes(TUTORIAL.read_bytes())
    _names_limit(refused(p, "file size (bytes) 120,195", limits=Limits(max_xml_bytes=100_000)),
                 "max_xml_bytes")
    one_line_exit_2(cli("validate", p, env={"NHPLAN_MAX_XML_BYTES": "100000"}),
                    "over the limit max_xml_bytes = 100,000", "NHPLAN_MAX_XML_BYTES")


def test_limit_obstacles_and_points(crafted: Path) -> None:
    # 3 static + 2 dynamic obstacles; 1,000-odd points (lanelet bounds, shapes, positions)
    _names_limit(refused(crafted, "obstacle count 5", limits=Limits(max_obstacles=4)),
                 "max_obstacles")
    assert len(nhplan.load_world(crafted, limits=Limits(max_obstacles=5)).obstacles) == 3
    points = sum(1 for _ in etree.parse(str(crafted)).iter("point"))
    text = refused(crafted, "point count", limits=Limits(max_vertices=points - 1))
    _names_limit(text, "max_vertices")
    assert f"point count (polygon vertices, lanelet boundaries) {points:,}" in text
    nhplan.load_world(crafted, limits=Limits(max_vertices=points))


def test_limit_coordinates(tmp_path: Path) -> None:
    root = _tutorial()
    root.find("staticObstacle/initialState/position/point/x").text = "5e9"
    _names_limit(refused(_write(root, tmp_path / "far.xml"), "magnitude 5e+09",
                         "staticObstacle[id=43].initialState.position.point.x"),
                 "max_coordinate")


BILLION_LAUGHS = b"""<?xml version="1.0"?>
<!DOCTYPE commonRoad [
 <!ENTITY a "lol">
 <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
 <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
 <!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">
 <!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;">
 <!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">
 <!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;">
 <!ENTITY h "&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;">
 <!ENTITY i "&h;&h;&h;&h;&h;&h;&h;&h;&h;&h;">
]>
<commonRoad commonRoadVersion="2020a" timeStepSize="0.1" benchmarkID="&i;"/>
"""


def test_entity_expansion_and_external_entities_are_refused(tmp_path: Path) -> None:
    p = tmp_path / "laughs.xml"
    p.write_bytes(BILLION_LAUGHS)
    t0 = time.perf_counter()
    refused(p, "document type declarations (<!DOCTYPE ...>) are refused", "billion laughs")
    assert time.perf_counter() - t0 < 10  # 10^9 "lol"s would take far longer and GBs
    secret = tmp_path / "secret.txt"
    secret.write_text("do-not-read-me")
    xxe = TUTORIAL.read_bytes().replace(
        b"<commonRoad ",
        f'<!DOCTYPE commonRoad [<!ENTITY s SYSTEM "file://{secret}">]>\n<commonRoad '.encode(), 1,
    ).replace(b'author="Max Mustermann"', b'author="&s;"', 1)
    p = tmp_path / "xxe.xml"
    p.write_bytes(xxe)
    text = refused(p, "document type declarations")
    assert "do-not-read-me" not in text
    one_line_exit_2(cli("validate", p), "xxe.xml", "document type declarations")
