"""Reaching into a parsed document by a path of keys and indices, for the mutation fuzzers."""

from __future__ import annotations

from typing import Any


def get_at(value: Any, path: tuple[Any, ...]) -> Any:
    """The element of ``value`` at ``path`` (dict keys and list indices)."""
    for p in path:
        value = value[p]
    return value


def set_at(value: Any, path: tuple[Any, ...], new: Any) -> Any:
    """``value`` with the element at ``path`` replaced by ``new`` (in place; the root is returned,
    or ``new`` itself for the empty path)."""
    if not path:
        return new
    get_at(value, path[:-1])[path[-1]] = new
    return value
