"""The examples in the kinodynamic modules' docstrings run and print what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "nhplan.planning.kinodynamic.setup",
    "nhplan.planning.kinodynamic.tree",
    "nhplan.planning.kinodynamic.curve_rrt",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str, monkeypatch: pytest.MonkeyPatch, repo_dir) -> None:
    monkeypatch.chdir(repo_dir)
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
