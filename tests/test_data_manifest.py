"""The copied external data matches its MANIFEST (sources, licences, sha256) and stays inside."""

from __future__ import annotations

import csv
import hashlib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data"


def test_every_manifest_row_is_present_with_its_hash_and_licence() -> None:
    with (DATA / "MANIFEST.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) > 50
    for row in rows:
        path = DATA / row["path"]
        assert path.is_file(), row["path"]
        assert hashlib.sha256(path.read_bytes()).hexdigest() == row["sha256"], row["path"]
        assert row["license"].strip(), row["path"]
        assert row["source_repo"].strip(), row["path"]


def test_nothing_in_the_project_reads_outside_the_repository() -> None:
    sibling = "sh" + "ared"  # spelled apart so this very check does not match itself
    needle = sibling + '" / "external'
    for folder in ("nhplan", "cli", "tests", "benchmarks"):
        for py in (REPO / folder).rglob("*.py"):
            text = py.read_text()
            assert needle not in text, py
            assert "../" + sibling not in text, py
