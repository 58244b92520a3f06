"""Shared helpers for the map readers (they live in :mod:`nhplan._input`, which the vehicle
YAML reader uses too)."""

from nhplan._input import (
    FieldPath,
    YamlDoc,
    check_number,
    describe,
    field_name,
    read_bytes,
    read_text,
    read_yaml,
)

__all__ = [
    "FieldPath",
    "YamlDoc",
    "check_number",
    "describe",
    "field_name",
    "read_bytes",
    "read_text",
    "read_yaml",
]
