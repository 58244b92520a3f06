"""The package layout the brief asks for: every subpackage installed, adapters isolated."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject() -> None:
    listed = set(
        tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        ".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "nhplan").rglob("__init__.py")
    }
    found |= {"nhplan_cli"}
    assert found <= listed, f"add to pyproject packages: {sorted(found - listed)}"


def test_import_nhplan_does_not_load_heavy_adapters() -> None:
    code = (
        "import sys, nhplan; "
        "print(','.join(m for m in ('ompl', 'fcl', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_adapters_are_imported_in_one_module_each() -> None:
    owners = {
        "ompl": {"nhplan/planning/ompl/geometric.py", "nhplan/planning/ompl/control.py"},
        "fcl": {"nhplan/collision/fcl_model.py"},
        "matplotlib": {"nhplan/render/mpl.py"},
    }
    for lib, allowed in owners.items():
        importers = set()
        for path in (REPO / "nhplan").rglob("*.py"):
            for line in path.read_text().splitlines():
                s = line.strip()
                if s.startswith((f"import {lib}", f"from {lib} ", f"from {lib}.")):
                    importers.add(str(path.relative_to(REPO)))
        assert importers <= allowed, f"{lib} imported outside its adapter: {importers - allowed}"


def test_library_never_imports_cli() -> None:
    for path in (REPO / "nhplan").rglob("*.py"):
        text = path.read_text()
        assert "nhplan_cli" not in text and "from cli" not in text, path
