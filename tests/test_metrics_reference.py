"""Every row of data/reference_paths/*.csv, within the row's own tolerance.

(data/ holds copies of the shared external set, with its MANIFEST.)

The rows come from independent implementations' test suites (Dubins-Curves, pydubins,
Dubins.jl, rsplan): shortest lengths and words, fixed-word rows (segments in radius units) and
words that must be infeasible.
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path
from typing import Any

import pytest

from nhplan.metrics import dubins_path, reeds_shepp_path

REF = Path(__file__).resolve().parents[1] / "data" / "reference_paths"


def _tolerance(text: str, expected: float) -> float:
    """Absolute tolerance for a row, from its ``tolerance`` column."""
    m = re.search(r"abs\s+([0-9.eE+-]+)", text)
    if m:
        return float(m.group(1))
    if text.startswith("ASSERT_DOUBLE_EQ"):  # 4 ulps in the source; allow a little rounding
        return 1e-12 * max(1.0, abs(expected))
    m = re.search(r"\((\d+) decimals\)", text)
    if m:
        return 0.5 * 10.0 ** -int(m.group(1))
    m = re.search(r"round\(\.,\s*(\d+)\)", text)
    if m:
        return 0.5 * 10.0 ** -int(m.group(1))
    raise AssertionError(f"unknown tolerance {text!r}")


def _rows() -> list[Any]:
    files = sorted(REF.glob("*.csv"))
    assert files, f"no reference CSVs under {REF}"
    out = []
    for f in files:
        with f.open(newline="") as fh:
            for i, row in enumerate(csv.DictReader(fh), start=2):
                out.append(pytest.param(row, id=f"{f.stem}:{i}"))
    return out


ROWS = _rows()


def test_reference_rows_present() -> None:
    assert len(ROWS) >= 270
    kinds = {p.values[0]["kind"] for p in ROWS}
    modes = {p.values[0]["mode"] for p in ROWS}
    assert kinds == {"dubins", "reeds_shepp"}
    assert {"shortest", "fixed_word", "derived_shortest"} <= modes


@pytest.mark.parametrize("row", ROWS)
def test_reference_row(row: dict[str, str]) -> None:
    q0 = tuple(float(row[k]) for k in ("x0", "y0", "th0"))
    q1 = tuple(float(row[k]) for k in ("x1", "y1", "th1"))
    r = float(row["radius"])
    steer = dubins_path if row["kind"] == "dubins" else reeds_shepp_path
    fixed = row["mode"] == "fixed_word"
    path = steer(q0, q1, r, row["expected_word"] if fixed else None)
    words = [w for w in row["expected_word"].split("|") if w]
    if row["expected_length"] == "":
        if fixed:
            assert path is None, f"word {row['expected_word']} must be infeasible, got {path}"
            return
        # a shortest path with only its word asserted (or nothing: must simply not raise)
        assert path is not None
        if words:
            assert path.word in words
        return
    assert path is not None
    expected = float(row["expected_length"])
    tol = _tolerance(row["tolerance"], expected)
    assert abs(path.length - expected) <= tol, (path.length, expected, tol)
    if words:
        assert path.word in words, (path.word, words)
    if row["expected_segments"]:
        want = [(s[0], float(s[1:])) for s in row["expected_segments"].split(";")]
        got = [(k, d / r) for k, d in zip(path.kinds, path.segments, strict=True)]
        assert [k for k, _ in got] == [k for k, _ in want]
        for (_, g), (_, w) in zip(got, want, strict=True):
            assert abs(g - w) <= tol, (got, want)
    # and the path really gets there
    end = path.end
    assert math.hypot(end[0] - q1[0], end[1] - q1[1]) <= 1e-9 * max(1.0, path.length)
