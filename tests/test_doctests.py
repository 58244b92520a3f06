"""Every module's docstring examples run, and every public name has an example to run.

Two checks per module under ``nhplan/`` (found by walking the package, none skipped):

- ``doctest.testmod`` over the module passes, run from the repository root so that examples
  can read ``maps/*.yaml`` and ``data/``;
- in every public module (no part of its dotted name starts with ``_``), every function and
  class in its ``__all__``, and every public method and property that nhplan defines on those
  classes, has a docstring with an example (``Examples`` or ``>>>``).

A failure of the second check lists the names still without an example.  This generalises
``tests/test_dynamics_doctests.py`` to the whole package.
"""

from __future__ import annotations

import doctest
import functools
import importlib
import inspect
import pkgutil
import types
from collections.abc import Iterator
from pathlib import Path

import pytest

import nhplan

REPO = Path(__file__).resolve().parents[1]


def _module_names() -> list[str]:
    names = [nhplan.__name__]
    for info in pkgutil.walk_packages(nhplan.__path__, prefix=f"{nhplan.__name__}."):
        names.append(info.name)
    return sorted(names)


MODULES = _module_names()


def _has_example(doc: str | None) -> bool:
    return doc is not None and ("Examples" in doc or ">>>" in doc)


def _is_public(name: str) -> bool:
    return not name.startswith("_")


_PROPERTIES = (property, functools.cached_property)


def _is_type_alias(obj: object) -> bool:
    """``tuple[str, ...]``, ``int | None``, ``Callable[..., X]``: callable, but no docstring."""
    if isinstance(obj, (types.GenericAlias, types.UnionType)):
        return True
    return not inspect.isclass(obj) and type(obj).__module__ == "typing"  # Protocols are classes


def _members(cls: type) -> Iterator[tuple[str, object]]:
    """Public methods and properties that nhplan defines on `cls` or on its nhplan bases."""
    seen: set[str] = set()
    for klass in cls.__mro__:
        if not klass.__module__.startswith(f"{nhplan.__name__}."):
            continue
        for name, value in vars(klass).items():
            if name in seen or not _is_public(name):
                continue
            seen.add(name)
            if isinstance(value, (staticmethod, classmethod)):
                value = value.__func__
            if inspect.isfunction(value) or isinstance(value, _PROPERTIES):
                yield f"{klass.__qualname__}.{name}", value


def _documented_objects(module: types.ModuleType) -> Iterator[tuple[str, object]]:
    """(name, object) for every function and class in `module.__all__` and their members.

    Constants (numbers, tuples, dicts, type aliases) are left out: they cannot carry their own
    docstring.  Compiled (numba) functions count as functions.
    """
    for name in getattr(module, "__all__", ()):
        obj = getattr(module, name)
        if _is_type_alias(obj):
            continue
        if inspect.isclass(obj):
            yield name, obj
            yield from _members(obj)
        elif inspect.isroutine(obj) or callable(obj):
            yield name, obj


def test_every_module_is_found() -> None:
    # The walk sees the subpackages and their private modules, not just the top level.
    assert {"nhplan.geometry", "nhplan.world.io.tpcap", "nhplan.metrics._rs_kernel"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)
    module = importlib.import_module(name)
    result = doctest.testmod(
        module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, report=True
    )
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"


def _is_public_module(name: str) -> bool:
    """``nhplan.metrics._rs_kernel`` is private (a part named ``_...``): not public API."""
    return not any(part.startswith("_") for part in name.split("."))


@pytest.mark.parametrize("name", [m for m in MODULES if _is_public_module(m)])
def test_public_names_have_examples(name: str) -> None:
    module = importlib.import_module(name)
    missing = sorted(
        {
            label
            for label, obj in _documented_objects(module)
            if not _has_example(inspect.getdoc(obj))
        }
    )
    assert not missing, f"{name}: no example in the docstring of {', '.join(missing)}"
