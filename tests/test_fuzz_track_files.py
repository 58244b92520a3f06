"""Fuzzing the path/track JSON reader of ``nhplan track`` and ``nhplan animate``
(:func:`nhplan.tracking.load_track_input`) with mutated copies of REAL files: a path written by
``nhplan plan --out`` and a drive written by ``nhplan track --out`` (both made here, by the
command line, from the shipped open-field map).  Only :class:`nhplan.InputError` may come
out, as one line naming the file; what loads must also time-parameterize and split into gear
segments (what both commands do next) without any other exception.

Mutations: truncation, byte flips, control and non-UTF-8 bytes, hostile tokens (NaN, huge
numbers, brackets), deleted and duplicated spans; structural ones on the parsed JSON (a value
replaced by one of the wrong type, two values swapped, a field deleted, a value nested deep).
Deterministic (``derandomize``); a few examples in the default suite, 2,000 per file kind in
the ``slow`` tier.
"""

from __future__ import annotations

import json
import math
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fuzz_helpers import get_at, set_at
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from nhplan_cli.main import main

from nhplan.errors import InputError
from nhplan.tracking import load_track_input, segments, speed_profile

#: Hypothesis warns that the strategies' repr (holding the 100 kB source files) is large.
pytestmark = pytest.mark.filterwarnings("ignore::hypothesis.errors.HypothesisWarning")

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "maps" / "open_field.yaml"

BASE = settings(max_examples=25, derandomize=True, deadline=None, database=None,
                print_blob=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])
SLOW = settings(BASE, max_examples=2000)

TOKENS = [b"NaN", b"Infinity", b"-Infinity", b"1e999", b"-1e400", b"9" * 400, b"9" * 5000,
          b"1e300", b"-0", b"0", b"true", b"null", b'""', b'"x"', b"[", b"]", b"{", b"}",
          b"[" * 60, b"[" * 5000, b"{\"a\":" * 3000, b",", b":", b"\"", b"\\", b"\\u0000",
          b"\xff", b"\xc3", b"\x00", b"\xef\xbb\xbf", b" ", b"\n"]

WRONG = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**30), 10**30)
    | st.sampled_from([1e308, -1e308, 1e-308, 0.0, -0.0, 1e10, 10**400, math.nan, math.inf])
    | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=12)
    | st.sampled_from(["car", "track", "path", "maps/maze.yaml", "\x00", "a" * 5000]),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=6), inner,
                                                              max_size=3),
    max_leaves=10,
)


@st.composite
def byte_mutation(draw: st.DrawFn, data: bytes) -> bytes:
    b = bytearray(data)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["truncate", "flip", "control", "token", "delete",
                                     "duplicate"]))
        if not b:
            b = bytearray(draw(st.sampled_from(TOKENS)))
            continue
        i = draw(st.integers(0, len(b) - 1))
        if kind == "truncate":
            b = b[:i]
        elif kind == "flip":
            b[i] ^= 1 << draw(st.integers(0, 7))
        elif kind == "control":
            b[i:i] = bytes([draw(st.sampled_from([*range(0, 32), 0x7F, 0x85, 0xA0, 0xFF]))])
        elif kind == "token":
            b[i:i] = draw(st.sampled_from(TOKENS))
        elif kind == "delete":
            del b[i : i + draw(st.integers(1, 60))]
        else:
            b[i:i] = b[i : min(len(b), i + draw(st.integers(1, 200)))]
    return bytes(b)


def _paths(value: Any, prefix: tuple[Any, ...] = (), depth: int = 0) -> Iterator[tuple[Any, ...]]:
    yield prefix
    if depth > 3:  # the state lists are long: sample fields and a few rows, not every number
        return
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, (*prefix, k), depth + 1)
    elif isinstance(value, list):
        for i in sorted({0, 1, len(value) // 2, len(value) - 1} & set(range(len(value)))):
            yield from _paths(value[i], (*prefix, i), depth + 1)


@st.composite
def json_mutation(draw: st.DrawFn, data: bytes) -> bytes:
    doc = json.loads(data)
    nests: list[tuple[str, int, Any]] = []  # deep nesting is written as text (json recurses)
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
                doc = set_at(set_at(doc, path, b), other, a)
        elif kind == "delete" and path:
            del get_at(doc, path[:-1])[path[-1]]
        elif kind == "nest":
            marker = f"@@nest{len(nests)}@@"
            nests.append((marker, draw(st.sampled_from([1, 2, 40, 3000])), get_at(doc, path)))
            doc = set_at(doc, path, marker)
    text = json.dumps(doc)
    for marker, depth, value in nests:
        try:
            inner = json.dumps(value)
        except ValueError:
            inner = "null"
        text = text.replace(json.dumps(marker), "[" * depth + inner + "]" * depth)
    return text.encode()


def only_input_errors(target: Path) -> None:
    """Read ``target`` as the commands do; only a one-line InputError naming it may come out."""
    try:
        got = load_track_input(target)
        profile = speed_profile(got.path, wheelbase=got.vehicle.wheelbase)
        assert np.isfinite(profile.duration)
        assert segments(profile)
    except InputError as err:
        text = str(err)
        assert "\n" not in text, text
        assert target.name in text, text


@pytest.fixture(scope="module")
def real_files() -> Iterator[tuple[Path, dict[str, bytes]]]:
    """A real path JSON and a real track JSON, written by the command line."""
    with tempfile.TemporaryDirectory(prefix="nhplan-fuzz-track-") as d:
        work = Path(d)
        path, track = work / "path.json", work / "track.json"
        assert main(["plan", str(MAP), "--seed", "1", "--time", "60", "--out", str(path)]) == 0
        code = main(["track", str(path), "--controller", "pure-pursuit", "--out", str(track)])
        assert code in (0, 1) and track.exists()
        yield work, {"path": path.read_bytes(), "track": track.read_bytes()}


def _fuzz(kind: str, real: tuple[Path, dict[str, bytes]], config: settings) -> None:
    work, blobs = real
    data = blobs[kind]
    target = work / f"fuzzed-{kind}.json"

    @config
    @given(blob=st.one_of(byte_mutation(data), json_mutation(data)))
    def check(blob: bytes) -> None:
        target.write_bytes(blob)
        only_input_errors(target)

    check()


def test_the_real_files_load(real_files: tuple[Path, dict[str, bytes]]) -> None:
    """The unmutated files are accepted, so mutations start from valid input."""
    work, blobs = real_files
    for kind, blob in blobs.items():
        p = work / f"real-{kind}.json"
        p.write_bytes(blob)
        got = load_track_input(p)
        assert got.kind == kind and len(got.path) > 10
        assert (got.driven is not None) == (kind == "track")


@pytest.mark.parametrize("kind", ["path", "track"])
def test_fuzz_track_reader(kind: str, real_files: tuple[Path, dict[str, bytes]]) -> None:
    _fuzz(kind, real_files, BASE)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["path", "track"])
def test_fuzz_track_reader_slow(kind: str, real_files: tuple[Path, dict[str, bytes]]) -> None:
    _fuzz(kind, real_files, SLOW)


@pytest.mark.parametrize(("text", "field"), [
    ('{"states": [[0, 0, 0], [1, 0, 0]], "times": [0, "x"]}', "times"),
    ('{"states": [[0, 0, 0], [1, 0, 0]], "times": [1, 0]}', "times"),
    ('{"states": [[0, 0, 0], [1e300, 0, 0]]}', "states"),
    ('{"states": [[0, 0, 0], [0, 0, 0]]}', "states"),
    ('{"states": [[0, 0, 0], [1, 0, 0]], "vehicle": {"wheelbase": 1e999, "length": 4, '
     '"width": 2, "rear_overhang": 1, "max_steer": 0.5}}', "vehicle"),
    ('{"states": [[0, 0, 0], [1, 0, 0]], "vehicle": {"name": ["car"]}}', "vehicle"),
    ('{"states": [[0, 0, 0], [1, 0, 0]], "map": "a\\u0000b"}', "map"),
    ('{"states": [[0, 0, 0], [1, 0, 0]], "x": ' + "9" * 5000 + "}", None),
    ("[" * 100000, None),
    ('{"states": [[0, 0, 0], [1, 0, 0]], "vehicle": {"wheelbase": ' + "9" * 400
     + ', "length": 4, "width": 2, "rear_overhang": 1, "max_steer": 0.5}}', "vehicle"),
    ('{"kind": "track", "reference": {"states": [[0, 0, 0], [1, 0, 0]]}, '
     '"states": [[0, 0, 0], [1, 0, 0]], "times": [0, "a"]}', "times"),
])
def test_hostile_values_found_by_fuzzing(tmp_path: Path, text: str, field: str | None) -> None:
    """Hostile values, kept as plain cases.  Before the fix the reader crashed on five of
    them (ValueError for non-numeric times and a 5,000-digit integer, RecursionError for deep
    nesting, OverflowError for a 400-digit wheelbase) and let four through (decreasing or
    non-numeric times ignored, 1e300 coordinates, a path of one repeated state, a NUL byte in
    the map name), which then failed later without naming the file."""
    p = tmp_path / "hostile.json"
    p.write_text(text)
    with pytest.raises(InputError) as info:
        load_track_input(p)
    assert "hostile.json" in str(info.value)
    if field is not None:
        assert info.value.field is not None and field in info.value.field
