"""The examples in nhplan.dynamics' docstrings run and print what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "nhplan.dynamics",
    "nhplan.dynamics.base",
    "nhplan.dynamics.models",
    "nhplan.dynamics.integrators",
    "nhplan.dynamics.propagate",
    "nhplan.dynamics.linearize",
    "nhplan.dynamics.warmup",
    "nhplan.dynamics.screen",
    "nhplan.collision.separation",
    "nhplan.dynamics.fused",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    assert result.attempted > 0


def test_every_public_function_and_class_has_an_example() -> None:
    import nhplan.dynamics as dyn

    missing = [
        name for name in dyn.__all__
        if callable(getattr(dyn, name)) and ">>>" not in (getattr(dyn, name).__doc__ or "")
    ]
    assert not missing, f"no example in the docstring of {missing}"
