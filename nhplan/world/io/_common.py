"""Shared helpers for the map readers: reading files, YAML with line numbers, checked fields.

Every reader reports bad input as :class:`~nhplan.errors.MapFormatError` naming the file, the
field (as a dotted path such as ``obstacles[2].circle.radius``) and, for YAML, the line of the
offending node.  Nothing raw (``KeyError``, ``TypeError``, ``yaml.YAMLError``) leaves a reader.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

import yaml

from nhplan.errors import MapFormatError

__all__ = ["FieldPath", "YamlDoc", "field_name", "read_bytes", "read_text", "read_yaml"]

#: A path to a value inside a document: mapping keys and sequence indices, e.g.
#: ``("obstacles", 2, "circle", "radius")`` (see :func:`field_name`).
FieldPath = tuple[str | int, ...]


def field_name(path: FieldPath) -> str | None:
    """Render ``("obstacles", 2, "circle")`` as ``"obstacles[2].circle"``.

    Examples
    --------
    >>> field_name(("obstacles", 2, "circle", "radius"))
    'obstacles[2].circle.radius'
    >>> field_name(()) is None
    True
    """
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + part
    return out or None


def read_bytes(path: Path) -> bytes:
    """The bytes of ``path``; a missing, unreadable or empty file is a :class:`MapFormatError`.

    Examples
    --------
    >>> read_bytes(Path("data/maps/ros/nav2/TenByTen.pgm"))[:2]
    b'P5'
    >>> read_bytes(Path("maps"))
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: maps: is a directory, not a file
    """
    src = str(path)
    if not path.exists():
        raise MapFormatError("file not found", source=src)
    if path.is_dir():
        raise MapFormatError("is a directory, not a file", source=src)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise MapFormatError(f"cannot read file ({err.strerror or err})", source=src) from None
    if not data.strip():
        raise MapFormatError("file is empty", source=src)
    return data


def read_text(path: Path) -> str:
    """The UTF-8 text of ``path``; binary content is a :class:`MapFormatError`.

    Examples
    --------
    >>> read_text(Path("maps/maze.yaml")).splitlines()[3]
    'name: maze'
    >>> read_text(Path("data/maps/ros/nav2/TenByTen.pgm"))
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: data/maps/ros/nav2/TenByTen.pgm: ...
    """
    data = read_bytes(path)
    if b"\x00" in data[:65536]:
        raise MapFormatError("binary file, expected text", source=str(path))
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise MapFormatError(
            f"not UTF-8 text (undecodable byte at offset {err.start})", source=str(path)
        ) from None


@dataclass(frozen=True, eq=False)
class YamlDoc:
    """A parsed YAML document together with its node tree, to report lines of fields.

    Examples
    --------
    >>> doc = read_yaml(Path("maps/maze.yaml"))
    >>> doc.source, doc.data["name"], doc.line(("name",))
    ('maps/maze.yaml', 'maze', 4)
    """

    source: str
    data: Any
    root: yaml.Node | None

    def line(self, path: FieldPath) -> int | None:
        """1-based line of the node at ``path``, or of its deepest existing ancestor.

        Examples
        --------
        >>> doc = read_yaml(Path("maps/maze.yaml"))
        >>> doc.line(("obstacles", 2)), doc.line(("obstacles", 2, "no_such_key"))
        (12, 12)
        """
        node = self.root
        if node is None:
            return None
        for part in path:
            child: yaml.Node | None = None
            if isinstance(node, yaml.MappingNode) and isinstance(part, str):
                for key, value in node.value:
                    if isinstance(key, yaml.ScalarNode) and key.value == part:
                        child = value
                        break
            elif (
                isinstance(node, yaml.SequenceNode)
                and isinstance(part, int)
                and 0 <= part < len(node.value)
            ):
                child = node.value[part]
            if child is None:
                break
            node = child
        return int(node.start_mark.line) + 1

    def fail(self, message: str, path: FieldPath = ()) -> NoReturn:
        """Raise a :class:`MapFormatError` for the field at ``path``.

        Examples
        --------
        >>> doc = read_yaml(Path("maps/maze.yaml"))
        >>> doc.fail("must be a square", ("bounds",))
        Traceback (most recent call last):
        ...
        nhplan.errors.MapFormatError: maps/maze.yaml:7: field 'bounds': must be a square
        """
        raise MapFormatError(
            message, source=self.source, field=field_name(path), line=self.line(path)
        )

    # --- checked getters ------------------------------------------------------------------
    def get(self, path: FieldPath) -> Any:
        """The value at ``path`` (every step must exist; callers check presence first).

        Examples
        --------
        >>> doc = read_yaml(Path("maps/maze.yaml"))
        >>> doc.get(("obstacles", 2, "rectangle"))
        {'center': [8, 28], 'size': [0.5, 8.5]}
        """
        value = self.data
        for part in path:
            value = value[part]
        return value

    def number(self, path: FieldPath, value: Any = None, *, what: str = "a number") -> float:
        """A finite float at ``path`` (``value`` given, or looked up).

        Examples
        --------
        >>> doc = read_yaml(Path("maps/maze.yaml"))
        >>> doc.number(("bounds", 2))
        40.0
        >>> doc.number(("name",))
        Traceback (most recent call last):
        ...
        nhplan.errors.MapFormatError: maps/maze.yaml:4: field 'name': must be a number, got the
        text 'maze'
        """
        if value is None:
            value = self.get(path)
        return check_number(value, lambda msg: self.fail(msg, path), what=what)

    def numbers(self, path: FieldPath, count: int | tuple[int, ...], what: str) -> list[float]:
        """A list of ``count`` finite numbers at ``path``.

        Examples
        --------
        >>> doc = read_yaml(Path("maps/maze.yaml"))
        >>> doc.numbers(("start",), (2, 3), "(x, y[, yaw])")
        [2.6, 4.0, 0.0]
        >>> doc.numbers(("bounds",), 3, "(x, y, yaw)")
        Traceback (most recent call last):
        ...
        nhplan.errors.MapFormatError: maps/maze.yaml:7: field 'bounds': must be a list of 3 numbers
        (x, y, yaw), got 4 items
        """
        value = self.get(path)
        counts = (count,) if isinstance(count, int) else count
        if not isinstance(value, Sequence) or isinstance(value, str):
            self.fail(f"must be a list {what}, got {describe(value)}", path)
        if len(value) not in counts:
            n = " or ".join(str(c) for c in counts)
            self.fail(f"must be a list of {n} numbers {what}, got {len(value)} items", path)
        return [self.number((*path, i), v) for i, v in enumerate(value)]


def describe(value: Any) -> str:
    """A short description of a value for error messages."""
    if value is None:
        return "nothing (null)"
    if isinstance(value, str):
        text = value if len(value) <= 30 else value[:27] + "..."
        return f"the text {text!r}"
    if isinstance(value, bool):
        return f"the boolean {value}"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, Sequence):
        return f"a list of {len(value)} items"
    return repr(value)


def check_number(value: Any, fail: Any, *, what: str = "a number") -> float:
    """``float(value)`` if it is a finite real number, else call ``fail(message)``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail(f"must be {what}, got {describe(value)}")
    f = float(value)
    if math.isnan(f):
        fail("must be a number, got NaN")
    if not math.isfinite(f):
        fail(f"must be finite, got {f}")
    return f


def read_yaml(path: Path, text: str | None = None) -> YamlDoc:
    """Parse a YAML file, keeping the node tree for line numbers.

    A syntax error, an empty document or a key repeated in one mapping is a
    :class:`MapFormatError` with the line.

    Examples
    --------
    >>> doc = read_yaml(Path("maps/maze.yaml"))
    >>> doc.data["bounds"], doc.line(("bounds",))
    ([0, 0, 40, 40], 7)
    """
    src = str(path)
    if text is None:
        text = read_text(path)
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = err.problem or err.context or "invalid YAML"
        raise MapFormatError(f"YAML syntax error: {problem}", source=src, line=line) from None
    except yaml.YAMLError as err:
        msg = " ".join(str(err).split())
        raise MapFormatError(f"YAML error: {msg}", source=src) from None
    except (ValueError, TypeError, OverflowError) as err:  # e.g. a bad !!timestamp
        msg = " ".join(str(err).split())[:80]
        raise MapFormatError(f"YAML value error: {msg}", source=src) from None
    finally:
        loader.dispose()
    if data is None:
        raise MapFormatError("file is empty (no YAML content)", source=src)
    _reject_duplicate_keys(node, src)
    return YamlDoc(src, data, node)


def _reject_duplicate_keys(root: yaml.Node | None, src: str) -> None:
    """PyYAML keeps the last of repeated keys silently; a repeated key is a mistake: report it."""
    stack = [root] if root is not None else []
    seen_nodes: set[int] = set()
    while stack:
        node = stack.pop()
        if id(node) in seen_nodes:  # aliases share nodes
            continue
        seen_nodes.add(id(node))
        if isinstance(node, yaml.MappingNode):
            keys: set[str] = set()
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode):
                    if key.value in keys and key.value != "<<":
                        raise MapFormatError(
                            "key appears twice in the same mapping",
                            source=src,
                            field=key.value,
                            line=key.start_mark.line + 1,
                        )
                    keys.add(key.value)
                stack.append(value)
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)
