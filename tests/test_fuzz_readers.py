"""Fuzzing every reader with mutated copies of REAL files (maps/ and data/): only
:class:`nhplan.InputError` may come out, as one line naming the file that was read.

Mutations: truncation, byte flips, control and non-UTF-8 bytes, hostile tokens (NaN, huge
numbers, brackets, anchors, tags), deleted, duplicated and swapped lines and fields, deep
nesting; for YAML also structural ones (a value replaced by one of the wrong type, two
values swapped) dumped back to text.  Deterministic (``derandomize``) so CI is stable.

The default run is a moderate number of examples per reader; ``make test-slow`` (marker
``slow``) runs 2,000 examples per reader.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from fuzz_helpers import get_at, set_at
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree
from nhplan_cli.validate import summary

import nhplan
from nhplan.errors import InputError
from nhplan.world.io.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
MAPS = ROOT / "maps"
DATA = ROOT / "data"
ROS = DATA / "maps" / "ros"
KEI = DATA / "maps" / "movingai" / "Kei18-pypibt"
TPCAP = DATA / "scenarios" / "tpcap"
COMMONROAD = DATA / "scenarios" / "commonroad" / "ZAM_Tutorial-1_2_T-1.xml"
BENCH_MR = DATA / "scenarios" / "bench-mr" / "polygon_mazes_master"

settings.register_profile(
    "fuzz",
    max_examples=60,
    derandomize=True,
    deadline=None,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
SLOW_EXAMPLES = 2000
FAST = settings(settings.get_profile("fuzz"))
SLOW = settings(settings.get_profile("fuzz"), max_examples=SLOW_EXAMPLES)

# --- byte-level mutations ------------------------------------------------------------------
TOKENS = [
    b"nan", b".nan", b"-.inf", b"1e999", b"1.0e+999", b"-1", b"0", b"9" * 40, b"9" * 400,
    b"1.0e+300", b"0x7fffffff", b"[", b"]", b"{", b"}", b"[" * 60, b"- " * 30, b"&a ", b"*a",
    b"*b", b"<<: ", b"!!binary ", b"!!python/object/apply:os.system ['true']", b"!!set ",
    b"!!timestamp x", b"? ", b": ", b"- ", b",", b",,", b"\t", b"\n", b"\n  ", b"~", b"null",
    b"true", b"'", b'"', b"#", b"%YAML 1.1\n", b"---\n", b"...\n", b"\xef\xbb\xbf",
    "\u2028".encode(), "\u00e9".encode(), b"\xff", b"\xc3", b"\x00", b"\x03", b"\x0b", b"\x11",
    b"\x12", b"\x1b", b"\x7f", b"\r", b"P5\n", b"65535", b"-0", b"1_000", b" ", b"x",
]


@st.composite
def byte_mutation(draw: st.DrawFn, data: bytes) -> bytes:
    b = bytearray(data)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(
            ["truncate", "flip", "control", "token", "delete", "duplicate", "swap_lines"]
        ))
        n = len(b)
        if n == 0:
            b = bytearray(draw(st.sampled_from(TOKENS)))
            continue
        i = draw(st.integers(0, n - 1))
        if kind == "truncate":
            b = b[:i]
        elif kind == "flip":
            b[i] ^= 1 << draw(st.integers(0, 7))
        elif kind == "control":
            b[i:i] = bytes([draw(st.sampled_from([*range(0, 32), 0x7F, 0x85, 0xA0, 0xFF]))])
        elif kind == "token":
            b[i:i] = draw(st.sampled_from(TOKENS))
        elif kind == "delete":
            del b[i : i + draw(st.integers(1, 40))]
        elif kind == "duplicate":
            j = min(n, i + draw(st.integers(1, 80)))
            b[i:i] = b[i:j]
        else:
            lines = bytes(b).split(b"\n")
            if len(lines) > 1:
                x = draw(st.integers(0, len(lines) - 1))
                y = draw(st.integers(0, len(lines) - 1))
                lines[x], lines[y] = lines[y], lines[x]
            b = bytearray(b"\n".join(lines))
    return bytes(b)


# --- token-level mutations for the line/comma formats --------------------------------------
HOSTILE_NUMBERS = [
    "nan", "NaN", "inf", "-inf", "1e400", "-1e400", "1e308", "1e15", "-1", "0", "-0", "3.5",
    "99999999999999999999", "9" * 5000, "", " ", "x", "0x10", "1_0", "1e-320", "2147483648",
]


@st.composite
def token_mutation(draw: st.DrawFn, data: bytes, sep: bytes) -> bytes:
    lines = data.split(b"\n")
    for _ in range(draw(st.integers(1, 3))):
        li = draw(st.integers(0, len(lines) - 1))
        toks = lines[li].split(sep)
        kind = draw(st.sampled_from(["replace", "swap", "drop", "repeat", "swap_lines"]))
        ti = draw(st.integers(0, len(toks) - 1))
        if kind == "replace":
            toks[ti] = draw(st.sampled_from(HOSTILE_NUMBERS)).encode()
        elif kind == "swap":
            tj = draw(st.integers(0, len(toks) - 1))
            toks[ti], toks[tj] = toks[tj], toks[ti]
        elif kind == "drop":
            del toks[ti]
        elif kind == "repeat":
            toks[ti:ti] = [toks[ti]] * draw(st.integers(1, 5))
        else:
            lj = draw(st.integers(0, len(lines) - 1))
            lines[li], lines[lj] = lines[lj], lines[li]
            continue
        lines[li] = sep.join(toks)
    return b"\n".join(lines)


# --- structural YAML mutations ---------------------------------------------------------------
WRONG = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**30), 10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from([1e308, -1e308, 1e-308, 0.0, -0.0, 1e9, 1e10, 10**400])
    | st.text(max_size=20)
    | st.sampled_from(["car", "robot", "m.pgm", "nope.yaml", "raw", "trinary"]),
    lambda inner: st.lists(inner, max_size=6) | st.dictionaries(st.text(max_size=8), inner,
                                                              max_size=4),
    max_leaves=12,
)


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _paths(v, (*prefix, i))


@st.composite
def yaml_mutation(draw: st.DrawFn, data: bytes) -> bytes:
    doc = yaml.safe_load(data)
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        path = draw(st.sampled_from(paths))
        kind = draw(st.sampled_from(["wrong", "swap", "delete", "nest"]))
        if kind == "wrong":
            doc = set_at(doc, path, draw(WRONG))
        elif kind == "swap":
            other = draw(st.sampled_from(paths))
            if path and other and path[: len(other)] != other and other[: len(path)] != path:
                a, b = get_at(doc, path), get_at(doc, other)
                doc = set_at(doc, path, b)
                doc = set_at(doc, other, a)
        elif kind == "delete" and path:
            parent = get_at(doc, path[:-1])
            del parent[path[-1]]
        elif kind == "nest":
            depth = draw(st.integers(1, 80))
            new: Any = get_at(doc, path)
            for _ in range(depth):
                new = [new]
            doc = set_at(doc, path, new)
    try:
        text = yaml.safe_dump(doc, sort_keys=False, width=10**6)
    except (yaml.YAMLError, RecursionError, ValueError):
        text = repr(doc)
    return text.encode("utf-8", "surrogatepass")


# --- structural XML mutations (CommonRoad, SVG) ------------------------------------------------
XML_VALUES = [*HOSTILE_NUMBERS, "<", "&amp;", "2020a", "2099z", "m", "M 1", "z", "c 1 2", "q",
              "translate(1e400,0)", "rotate(30)", "translate(5,5) scale(2)", "1,2 3"]
SVG_TOKENS = [*HOSTILE_NUMBERS, "m", "M", "l", "L", "h", "H", "v", "V", "z", "Z", "c", "a",
              "1,2", "1e999,0", ",", "-", "."]


@st.composite
def xml_mutation(draw: st.DrawFn, data: bytes, focus: tuple[str, ...]) -> bytes:
    """Change texts and attributes, delete, duplicate, swap and nest elements; half of the
    picks fall inside the elements named by ``focus`` (the parts a reader maps)."""
    root = etree.fromstring(data)
    for _ in range(draw(st.integers(1, 3))):
        scopes = [root, *(e for tag in focus for e in root.iter(tag))]
        scope = scopes[draw(st.integers(0, len(scopes) - 1))] if draw(st.booleans()) else root
        elements = [e for e in scope.iter() if isinstance(e.tag, str)]
        el = elements[draw(st.integers(0, len(elements) - 1))]
        parent = el.getparent()
        kind = draw(st.sampled_from(["text", "attr", "delete", "duplicate", "swap", "nest",
                                     "tokens"]))
        if kind == "text":
            el.text = draw(st.sampled_from(XML_VALUES))
        elif kind == "attr":
            key = draw(st.sampled_from(sorted(map(str, el.attrib)) or ["id"]))
            el.set(key, draw(st.sampled_from(XML_VALUES)))
        elif kind == "delete" and parent is not None:
            parent.remove(el)
        elif kind == "duplicate" and parent is not None:
            el.addnext(copy.deepcopy(el))
        elif kind == "swap":
            other = elements[draw(st.integers(0, len(elements) - 1))]
            el.text, other.text = other.text, el.text
        elif kind == "nest":
            inner = copy.deepcopy(el)
            for _ in range(draw(st.integers(1, 30))):
                wrapper = etree.Element(el.tag)
                wrapper.append(inner)
                inner = wrapper
            el.append(inner)
        elif kind == "tokens" and el.get("d") is not None:  # SVG path data, token by token
            toks = el.get("d", "").split()
            for _ in range(draw(st.integers(1, 4))):
                i = draw(st.integers(0, max(0, len(toks) - 1)))
                toks[i:i + 1] = [draw(st.sampled_from(SVG_TOKENS))]
            el.set("d", " ".join(toks))
    return bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8"))


def xml_any(data: bytes, focus: tuple[str, ...]) -> st.SearchStrategy[bytes]:
    return st.one_of(byte_mutation(data), xml_mutation(data, focus))


def yaml_any(data: bytes) -> st.SearchStrategy[bytes]:
    return st.one_of(byte_mutation(data), yaml_mutation(data))


def lines_any(data: bytes, sep: bytes) -> st.SearchStrategy[bytes]:
    return st.one_of(byte_mutation(data), token_mutation(data, sep))


# --- the check -----------------------------------------------------------------------------
def only_input_errors(load: Callable[[], object], named: Path) -> None:
    """``load()`` succeeds or raises an InputError whose one line names ``named``.  A world
    that loads also goes through what ``nhplan validate`` does with it (the summary line, with
    the collision check of its start and goal), which must not fail either."""
    try:
        result = load()
        worlds = [s.world for s in result] if isinstance(result, list) else [result]
        for world in worlds[:1]:
            if isinstance(world, nhplan.World):
                summary(world, world.vehicle)
    except InputError as err:
        text = str(err)
        assert "\n" not in text, text
        assert named.name in text, text


@pytest.fixture(scope="module")
def work() -> Iterator[Path]:
    with tempfile.TemporaryDirectory(prefix="nhplan-fuzz-") as d:
        yield Path(d)


SHIPPED = sorted(MAPS.glob("*.yaml"))
ROS_MAPS = [ROS / "nav2" / "TenByTen.yaml", ROS / "karlkurzer-path_planner" / "map.yaml"]
VEHICLE = (
    b"# the car preset, written out as a vehicle file\n"
    b"vehicle:\n  name: car\n  wheelbase: 2.7\n  length: 4.5\n  width: 1.8\n"
    b"  rear_overhang: 0.85\n  max_steer_deg: 34.4\n  max_speed: 2.0\n"
)
VEHICLE_PRESET = b"preset: tpcap\nmin_turning_radius: 3.2\nname: tpcap-wide\n"
VEHICLE_TRAILERS = (
    b"# a car with two trailers, written out\n"
    b"vehicle:\n  name: rig\n  tractor: {preset: car, width: 1.9}\n  hitch_offset: -1.0\n"
    b"  trailers:\n    - {length: 2.3, width: 1.6, front: 1.2, rear: 1.2, hitch_offset: -1.5,"
    b" max_hitch_angle_deg: 60}\n"
    b"    - {length: 2.0, width: 1.5, front: 1.0, rear: 1.0, max_hitch_angle: 1.0}\n"
)
VEHICLE_TRAILER_PRESET = b"preset: truck-trailer\nhitch_offset: -0.4\n"


def _world_yaml(work: Path, index: int, blob: bytes) -> None:
    p = work / SHIPPED[index % len(SHIPPED)].name
    p.write_bytes(blob)
    only_input_errors(lambda: nhplan.load_world(p), p)


def _ros(work: Path, which: int, blob: bytes, image_blob: bytes | None) -> None:
    src = ROS_MAPS[which % len(ROS_MAPS)]
    folder = work / f"ros{which % len(ROS_MAPS)}"
    folder.mkdir(exist_ok=True)
    meta = yaml.safe_load(src.read_bytes())
    image = src.parent / meta["image"]
    (folder / image.name).write_bytes(image.read_bytes() if image_blob is None else image_blob)
    p = folder / src.name
    p.write_bytes(blob)
    only_input_errors(lambda: nhplan.load_world(p), p)


def _movingai(work: Path, blob: bytes) -> None:
    p = work / "random-32-32-10.map"
    p.write_bytes(blob)
    only_input_errors(lambda: nhplan.load_world(p), p)


def _scen(work: Path, blob: bytes, map_blob: bytes | None) -> None:
    folder = work / "scen"
    folder.mkdir(exist_ok=True)
    real_map = (KEI / "random-32-32-10.map").read_bytes()
    (folder / "random-32-32-10.map").write_bytes(real_map if map_blob is None else map_blob)
    p = folder / "random-32-32-10-random-1.scen"
    p.write_bytes(blob)
    only_input_errors(lambda: nhplan.load_scenarios(p), p)


def _tpcap(work: Path, blob: bytes) -> None:
    p = work / "Case1.csv"
    p.write_bytes(blob)
    only_input_errors(lambda: nhplan.load_world(p), p)


def _vehicle(work: Path, blob: bytes) -> None:
    p = work / "van.yaml"
    p.write_bytes(blob)
    only_input_errors(lambda: nhplan.load_vehicle(p), p)
    # and referenced from a world: the world names the file
    w = work / "with_vehicle.yaml"
    w.write_text("bounds: [0, 0, 30, 20]\nstart: [5, 10, 0]\nvehicle: van.yaml\n")
    only_input_errors(lambda: nhplan.load_world(w), w)


def _commonroad(work: Path, blob: bytes) -> None:
    p = work / COMMONROAD.name
    p.write_bytes(blob)

    def load() -> list[Scenario]:  # every problem, its start and goal checked with a car
        car = nhplan.vehicle("car")
        return [dataclasses.replace(s, world=dataclasses.replace(s.world, vehicle=car))
                for s in nhplan.load_scenarios(p)]

    only_input_errors(load, p)


def _bench_mr(work: Path, blob: bytes) -> None:
    p = work / "parking1.svg"
    p.write_bytes(blob)
    only_input_errors(lambda: nhplan.load_world(p), p)


SHIPPED_BYTES = [p.read_bytes() for p in SHIPPED]
ROS_BYTES = [p.read_bytes() for p in ROS_MAPS]
TEN_PGM = (ROS / "nav2" / "TenByTen.pgm").read_bytes()
KARL_PGM = (ROS / "karlkurzer-path_planner" / "map.pgm").read_bytes()
MAP_BYTES = (KEI / "random-32-32-10.map").read_bytes()
SCEN_BYTES = (KEI / "random-32-32-10-random-1.scen").read_bytes()
TPCAP_BYTES = [(TPCAP / f"Case{i}.csv").read_bytes() for i in (1, 2, 3)]

world_case = st.integers(0, len(SHIPPED) - 1).flatmap(
    lambda i: st.tuples(st.just(i), yaml_any(SHIPPED_BYTES[i]))
)
ros_case = st.integers(0, 1).flatmap(
    lambda i: st.tuples(
        st.just(i),
        st.one_of(st.just(ROS_BYTES[i]), yaml_any(ROS_BYTES[i])),
        st.one_of(st.none(), byte_mutation(TEN_PGM if i == 0 else KARL_PGM)),
    )
)
map_case = lines_any(MAP_BYTES, b" ")
scen_case = st.tuples(
    lines_any(SCEN_BYTES, b"\t"), st.one_of(st.none(), st.none(), lines_any(MAP_BYTES, b" "))
)
tpcap_case = st.sampled_from(TPCAP_BYTES).flatmap(lambda d: lines_any(d, b","))
vehicle_case = st.sampled_from(
    [VEHICLE, VEHICLE_PRESET, VEHICLE_TRAILERS, VEHICLE_TRAILER_PRESET]).flatmap(yaml_any)
COMMONROAD_BYTES = COMMONROAD.read_bytes()
commonroad_case = xml_any(COMMONROAD_BYTES, ("staticObstacle", "planningProblem"))
SVG_BYTES = [(BENCH_MR / f"{n}.svg").read_bytes() for n in ("parking1", "parking3", "car")]
svg_case = st.sampled_from(SVG_BYTES).flatmap(lambda d: xml_any(d, ("{*}path", "{*}g")))


def _run_world(work: Path, case: tuple[int, bytes]) -> None:
    _world_yaml(work, *case)


def _run_ros(work: Path, case: tuple[int, bytes, bytes | None]) -> None:
    _ros(work, *case)


def _run_scen(work: Path, case: tuple[bytes, bytes | None]) -> None:
    _scen(work, *case)


READERS: dict[str, tuple[st.SearchStrategy[Any], Callable[[Path, Any], None]]] = {
    "nhplan-yaml": (world_case, _run_world),
    "ros": (ros_case, _run_ros),
    "movingai-map": (map_case, _movingai),
    "movingai-scen": (scen_case, _run_scen),
    "tpcap": (tpcap_case, _tpcap),
    "vehicle-yaml": (vehicle_case, _vehicle),
    "commonroad": (commonroad_case, _commonroad),
    "bench-mr-svg": (svg_case, _bench_mr),
}
#: Examples in the default run where 60 would be slow (a CommonRoad read is about 0.1 s).
FAST_EXAMPLES = {"commonroad": 25}


def _fuzz(reader: str, work: Path, config: settings) -> None:
    strategy, run = READERS[reader]

    @config
    @given(case=strategy)
    def check(case: Any) -> None:
        run(work, case)

    check()


@pytest.mark.parametrize("reader", sorted(READERS))
def test_fuzz_reader(reader: str, work: Path) -> None:
    fast = FAST_EXAMPLES.get(reader)
    _fuzz(reader, work, FAST if fast is None else settings(FAST, max_examples=fast))


@pytest.mark.slow
@pytest.mark.parametrize("reader", sorted(READERS))
def test_fuzz_reader_slow(reader: str, work: Path) -> None:
    _fuzz(reader, work, SLOW)


def test_the_real_files_load(work: Path) -> None:
    """The unmutated inputs are valid, so mutations start from real, accepted files."""
    for p in SHIPPED:
        assert nhplan.load_world(p).vehicle is not None
    for p in ROS_MAPS:
        assert nhplan.load_world(p).grid is not None
    assert len(nhplan.load_scenarios(KEI / "random-32-32-10-random-1.scen")) > 1
    assert nhplan.load_world(TPCAP / "Case1.csv").start is not None
    assert len(nhplan.load_scenarios(COMMONROAD)) == 1
    assert all(len(nhplan.load_world(BENCH_MR / f"{n}.svg").obstacles) > 0
               for n in ("parking1", "parking3", "car"))
    for blob in (VEHICLE, VEHICLE_PRESET, VEHICLE_TRAILERS, VEHICLE_TRAILER_PRESET):
        p = work / "van.yaml"
        p.write_bytes(blob)
        car = nhplan.load_vehicle(p)
        assert math.isfinite(car.min_turning_radius)
