"""Shared test fixtures: where the repository, its maps and the shared external data are."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

REPO = Path(__file__).resolve().parents[1]
MAPS = REPO / "maps"
#: data/ in the repository: external maps and scenarios with their MANIFEST (sources, licences).
EXTERNAL = REPO / "data"


@pytest.fixture(scope="session")
def repo_dir() -> Path:
    return REPO


@pytest.fixture(scope="session")
def maps_dir() -> Path:
    return MAPS


@pytest.fixture(scope="session")
def external_dir() -> Path:
    if not EXTERNAL.is_dir():
        pytest.fail(f"external data not found at {EXTERNAL}")
    return EXTERNAL
