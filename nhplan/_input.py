"""Shared helpers for the readers of input files: reading files within limits, YAML with line
numbers, checked fields.

Every reader reports bad input as :class:`~nhplan.errors.MapFormatError` (vehicle files: its
base :class:`~nhplan.errors.InputError`) naming the file, the field (as a dotted path such as
``obstacles[2].circle.radius``) and, for YAML, the line of the offending node.  Nothing raw
(``KeyError``, ``TypeError``, ``yaml.YAMLError``, ``RecursionError``) leaves a reader, and
every file is bounded by :class:`~nhplan.limits.Limits`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

import yaml

from nhplan.errors import InputError, MapFormatError
from nhplan.limits import Limits, limit_error, resolve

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

#: A path to a value inside a document: mapping keys and sequence indices.
FieldPath = tuple[str | int, ...]


def field_name(path: FieldPath) -> str | None:
    """Render ``("obstacles", 2, "circle")`` as ``"obstacles[2].circle"``.

    Examples
    --------
    >>> field_name(("obstacles", 2, "circle", "radius"))
    'obstacles[2].circle.radius'
    >>> field_name((3, "x")), field_name(())
    ('[3].x', None)
    """
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + part
    return out or None


def read_bytes(
    path: Path,
    limits: Limits | None = None,
    *,
    max_name: str = "max_file_bytes",
    error: type[InputError] = MapFormatError,
) -> bytes:
    """The bytes of ``path``; a missing, unreadable, empty or too large file is an ``error``.

    Examples
    --------
    >>> read_bytes(Path("data/maps/ros/nav2/TenByTen.pgm"))[:2]
    b'P5'
    >>> read_bytes(Path("maps/no_such.pgm"))
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: maps/no_such.pgm: file not found

    The size is checked (from the file system) before anything is read:

    >>> read_bytes(Path("maps/maze.yaml"), Limits(max_file_bytes=100))
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: maps/maze.yaml: file size (bytes) ... is over the limit
    max_file_bytes = 100 (raise it with Limits(max_file_bytes=...) or the environment variable
    NHPLAN_MAX_FILE_BYTES)
    """
    lim = resolve(limits)
    src = str(path)
    try:
        if not path.exists():
            raise error("file not found", source=src)
        if path.is_dir():
            raise error("is a directory, not a file", source=src)
        if not path.is_file():
            raise error("not a regular file (a device, pipe or socket)", source=src)
        cap = int(getattr(lim, max_name))
        if path.stat().st_size > cap:
            raise limit_error(
                "file size (bytes)", path.stat().st_size, max_name, lim, source=src, error=error
            )
        with path.open("rb") as fh:
            data = fh.read(cap + 1)
    except OSError as err:
        raise error(f"cannot read file ({err.strerror or err})", source=src) from None
    except ValueError as err:  # e.g. an embedded NUL byte in the path
        if isinstance(err, InputError):
            raise
        raise error(f"cannot read file ({err})", source=src) from None
    if len(data) > cap:  # it grew while being read
        raise limit_error("file size (bytes)", len(data), max_name, lim, source=src, error=error)
    if not data.strip():
        raise error("file is empty", source=src)
    return data


def read_text(
    path: Path,
    limits: Limits | None = None,
    *,
    max_name: str = "max_file_bytes",
    error: type[InputError] = MapFormatError,
) -> str:
    """The UTF-8 text of ``path``; binary content is an ``error``.

    Examples
    --------
    >>> read_text(Path("data/maps/movingai/Kei18-pypibt/random-32-32-10.map")).splitlines()[:3]
    ['type octile', 'height 32', 'width 32']
    >>> read_text(Path("data/maps/ros/nav2/TenByTen.pgm"), error=InputError)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: data/maps/ros/nav2/TenByTen.pgm: binary file, expected text
    """
    data = read_bytes(path, limits, max_name=max_name, error=error)
    if b"\x00" in data[:65536]:
        raise error("binary file, expected text", source=str(path))
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise error(
            f"not UTF-8 text (undecodable byte 0x{data[err.start]:02x} at offset {err.start})",
            source=str(path),
            line=line,
        ) from None


@dataclass(frozen=True, eq=False)
class YamlDoc:
    """A parsed YAML document together with its node tree, to report lines of fields.

    Made by :func:`read_yaml`; ``data`` is what ``yaml.safe_load`` would give, ``root`` the
    composed node tree (``None`` for an empty document), ``error`` the exception class its
    :meth:`fail` raises.

    Examples
    --------
    >>> doc = read_yaml(Path("w.yaml"), "bounds: [0, 0, 10, 5]\\nobstacles:\\n  - {radius: -1}\\n")
    >>> doc.source, doc.data
    ('w.yaml', {'bounds': [0, 0, 10, 5], 'obstacles': [{'radius': -1}]})
    >>> doc.line(("obstacles", 0, "radius")), doc.error.__name__
    (3, 'MapFormatError')
    """

    source: str
    data: Any
    root: yaml.Node | None
    error: type[InputError] = MapFormatError
    limits: Limits = field(default_factory=Limits)

    def line(self, path: FieldPath) -> int | None:
        """1-based line of the node at ``path``, or of its deepest existing ancestor.

        Examples
        --------
        >>> doc = read_yaml(Path("w.yaml"), "name: w\\nbounds:\\n  - 0\\n  - 0\\n  - 10\\n")
        >>> doc.line(("bounds", 2)), doc.line(("bounds",)), doc.line(())
        (5, 3, 1)

        A path that does not exist stops at the deepest node that does (here the list):

        >>> doc.line(("bounds", 7)), doc.line(("vehicle", "length"))
        (3, 1)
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
        """Raise a :class:`MapFormatError` (or this document's error) for the field at ``path``.

        Examples
        --------
        >>> doc = read_yaml(Path("w.yaml"), "name: w\\nobstacles:\\n  - {radius: -1}\\n")
        >>> doc.fail("must be > 0, got -1", ("obstacles", 0, "radius"))
        Traceback (most recent call last):
        ...
        nhplan.errors.MapFormatError: w.yaml:3: field 'obstacles[0].radius': must be > 0, got -1
        >>> read_yaml(Path("car.yaml"), "wheelbase: 0\\n", error=InputError).fail(
        ...     "must be > 0", ("wheelbase",))
        Traceback (most recent call last):
        ...
        nhplan.errors.InputError: car.yaml:1: field 'wheelbase': must be > 0
        """
        raise self.error(message, source=self.source, field=field_name(path), line=self.line(path))

    def fail_referenced(self, err: InputError, path: FieldPath) -> NoReturn:
        """Raise ``err``, found in the file that the field at ``path`` names, from this file.

        Examples
        --------
        >>> doc = read_yaml(Path("map.yaml"), "image: m.pgm\\nresolution: 0.05\\n")
        >>> doc.fail_referenced(MapFormatError("truncated image", source="m.pgm"), ("image",))
        Traceback (most recent call last):
        ...
        nhplan.errors.MapFormatError: map.yaml:1: field 'image' (m.pgm): truncated image
        """
        raise err.referenced_from(self.source, field_name(path), self.line(path)) from None

    # --- checked getters ------------------------------------------------------------------
    def get(self, path: FieldPath) -> Any:
        """The value at ``path`` (every step must exist; callers check presence first).

        Examples
        --------
        >>> doc = read_yaml(Path("w.yaml"), "obstacles:\\n  - circle: {center: [1, 2]}\\n")
        >>> doc.get(("obstacles", 0, "circle", "center"))
        [1, 2]
        >>> doc.get(("obstacles", 0, "circle", "center", 1))
        2
        """
        value = self.data
        for part in path:
            value = value[part]
        return value

    def number(self, path: FieldPath, value: Any = None, *, what: str = "a number") -> float:
        """A finite float at ``path`` (``value`` given, or looked up).

        Examples
        --------
        >>> text = "resolution: 5\\nnegate: yes\\nx: 5000000000\\n"
        >>> doc = read_yaml(Path("w.yaml"), text, Limits())
        >>> doc.number(("resolution",))
        5.0
        >>> doc.number(("negate",))
        Traceback (most recent call last):
        ...
        nhplan.errors.MapFormatError: w.yaml:2: field 'negate': must be a number,
        got the boolean True

        Magnitudes beyond ``limits.max_coordinate`` are refused too:

        >>> doc.number(("x",))
        Traceback (most recent call last):
        ...
        nhplan.errors.MapFormatError: w.yaml:3: field 'x': magnitude 5e+09 is over the limit
        max_coordinate = 1,000,000,000 (raise it with Limits(max_coordinate=...) or the
        environment variable NHPLAN_MAX_COORDINATE)
        """
        if value is None:
            value = self.get(path)
        f = check_number(value, lambda msg: self.fail(msg, path), what=what)
        if abs(f) > self.limits.max_coordinate:
            raise limit_error(
                "magnitude",
                abs(f),
                "max_coordinate",
                self.limits,
                source=self.source,
                field=field_name(path),
                line=self.line(path),
                error=self.error,
            )
        return f

    def numbers(self, path: FieldPath, count: int | tuple[int, ...], what: str) -> list[float]:
        """A list of ``count`` finite numbers at ``path``.

        ``what`` describes the expected list in the message, e.g. ``"[x, y, yaw]"``.

        Examples
        --------
        >>> doc = read_yaml(Path("map.yaml"), "origin: [-1, 2.5, 0]\\nsize: [3]\\n")
        >>> doc.numbers(("origin",), (2, 3), "[x, y, yaw]")
        [-1.0, 2.5, 0.0]
        >>> doc.numbers(("size",), 2, "[width, height]")
        Traceback (most recent call last):
        ...
        nhplan.errors.MapFormatError: map.yaml:2: field 'size': must be a list of 2 numbers
        [width, height], got 1 items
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
    """A short description of a value for error messages.

    Examples
    --------
    >>> describe(None), describe(True), describe([1, 2]), describe({"a": 1}), describe(2.5)
    ('nothing (null)', 'the boolean True', 'a list of 2 items', 'a mapping', '2.5')
    >>> describe("a very long piece of text, cut short")
    "the text 'a very long piece of text, ...'"
    """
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
    """``float(value)`` if it is a finite real number, else call ``fail(message)``.

    ``fail`` is expected to raise; it gets a message such as ``"must be finite, got inf"``.

    Examples
    --------
    >>> def fail(message):
    ...     raise InputError(message, field="resolution")
    >>> check_number(3, fail), check_number(0.05, fail)
    (3.0, 0.05)
    >>> check_number("0.05", fail)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'resolution': must be a number, got the text '0.05'
    >>> check_number(float("inf"), fail)
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'resolution': must be finite, got inf
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):  # numpy scalars too
        fail(f"must be {what}, got {describe(value)}")
    try:
        f = float(value)
    except OverflowError:
        fail(f"must be finite, got a whole number with {len(str(value))} digits")
    if math.isnan(f):
        fail("must be a number, got NaN")
    if not math.isfinite(f):
        fail(f"must be finite, got {f}")
    return f


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe loader that refuses, while composing and before constructing anything,
    collections nested deeper than ``max_yaml_depth``, more than ``max_yaml_nodes`` nodes with
    every alias expanded ("billion laughs"), and aliases of a collection inside itself."""

    def __init__(self, text: str, limits: Limits, src: str, error: type[InputError]) -> None:
        super().__init__(text)
        self._limits = limits
        self._src = src
        self._error = error
        self._depth = 0
        self._nodes = 0
        self._sizes: dict[int, int] = {}
        self.node_line: int | None = None  # of the node being constructed, for errors

    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        self.node_line = node.start_mark.line + 1
        return super().construct_object(node, deep)

    def _flow_start(self) -> None:
        # PyYAML's scanner looks ahead over unclosed brackets in quadratic time: stop early
        if self.flow_level >= self._limits.max_yaml_depth:
            mark = self.get_mark()
            raise limit_error(
                "YAML nesting depth",
                self.flow_level + 1,
                "max_yaml_depth",
                self._limits,
                source=self._src,
                line=mark.line + 1,
                error=self._error,
            )

    def fetch_flow_sequence_start(self) -> None:
        self._flow_start()
        super().fetch_flow_sequence_start()

    def fetch_flow_mapping_start(self) -> None:
        self._flow_start()
        super().fetch_flow_mapping_start()

    def _count(self, n: int, mark: Any) -> None:
        self._nodes += n
        if self._nodes > self._limits.max_yaml_nodes:
            raise limit_error(
                "YAML nodes (aliases expanded)",
                self._nodes,
                "max_yaml_nodes",
                self._limits,
                source=self._src,
                line=mark.line + 1 if mark is not None else None,
                error=self._error,
            )

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        event = self.peek_event()
        mark = event.start_mark
        if isinstance(event, yaml.AliasEvent):
            target = self.anchors.get(event.anchor)
            if target is not None:
                size = self._sizes.get(id(target))
                if size is None:
                    raise self._error(
                        f"alias *{event.anchor} refers to a collection that contains it "
                        "(recursive YAML is not accepted)",
                        source=self._src,
                        line=mark.line + 1,
                    )
                self._count(size, mark)
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > self._limits.max_yaml_depth:
            raise limit_error(
                "YAML nesting depth",
                self._depth,
                "max_yaml_depth",
                self._limits,
                source=self._src,
                line=mark.line + 1,
                error=self._error,
            )
        before = self._nodes
        self._count(1, mark)
        node = super().compose_node(parent, index)
        self._depth -= 1
        self._sizes[id(node)] = self._nodes - before
        return node


def _reader_error(
    err: yaml.reader.ReaderError, text: str, src: str, error: type[InputError]
) -> InputError:
    """A one-line error for a character YAML does not allow (control bytes and the like)."""
    pos = max(0, min(int(err.position), len(text)))
    line = text.count("\n", 0, pos) + 1
    column = pos - (text.rfind("\n", 0, pos) + 1) + 1
    char = err.character
    code = ord(char) if isinstance(char, str) else int(char)
    return error(
        f"character U+{code:04X} at column {column} is not allowed in YAML "
        "(control characters are not text)",
        source=src,
        line=line,
    )


def _construct(
    loader: _BoundedLoader, node: yaml.Node, src: str, error: type[InputError]
) -> Any:
    """Build the Python values of a composed document.  PyYAML's constructors have bugs on
    hostile scalars (``!!timestamp x`` raises AttributeError): any failure here is bad input."""
    try:
        return loader.construct_document(node)
    except (InputError, yaml.YAMLError, RecursionError):
        raise
    except Exception as err:
        where = loader.node_line
        msg = " ".join(str(err).split())[:60]
        raise error(
            f"YAML value error: a value cannot be read ({type(err).__name__}: {msg})",
            source=src,
            line=where,
        ) from None


def read_yaml(
    path: Path,
    text: str | None = None,
    limits: Limits | None = None,
    *,
    error: type[InputError] = MapFormatError,
) -> YamlDoc:
    """Parse a YAML file within ``limits``, keeping the node tree for line numbers.

    ``text``, if given, is parsed in place of the file's content (``path`` then only names the
    source).  Syntax errors, repeated keys, empty documents and documents beyond ``limits``
    (size, nesting depth, nodes with aliases expanded) are an ``error`` with the line.

    Examples
    --------
    >>> doc = read_yaml(Path("maps/maze.yaml"))
    >>> doc.data["name"], doc.source
    ('maze', 'maps/maze.yaml')
    >>> read_yaml(Path("w.yaml"), "bounds: [0, 0, 10, 5]\\nbounds: [0, 0, 1, 1]\\n")
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: w.yaml:2: field 'bounds': key appears twice in the same mapping
    >>> read_yaml(Path("w.yaml"), "a: [[[[1]]]]\\n", Limits(max_yaml_depth=3))
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: w.yaml:1: YAML nesting depth 4 is over the limit
    max_yaml_depth = 3 (raise it with Limits(max_yaml_depth=...) or the environment variable
    NHPLAN_MAX_YAML_DEPTH)
    """
    lim = resolve(limits)
    src = str(path)
    if text is None:
        text = read_text(path, lim, max_name="max_yaml_bytes", error=error)
    size = len(text.encode("utf-8", "surrogatepass"))
    if size > lim.max_yaml_bytes:
        raise limit_error("YAML file size (bytes)", size, "max_yaml_bytes", lim, source=src,
                          error=error)
    loader: _BoundedLoader | None = None
    try:
        loader = _BoundedLoader(text, lim, src, error)
        node = loader.get_single_node()
        if node is not None:
            _reject_duplicate_keys(node, src, error)
        data = _construct(loader, node, src, error) if node is not None else None
    except InputError:
        raise
    except yaml.reader.ReaderError as err:
        raise _reader_error(err, text, src, error) from None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = err.problem or err.context or "invalid YAML"
        raise error(f"YAML syntax error: {problem}", source=src, line=line) from None
    except yaml.YAMLError as err:
        msg = " ".join(str(err).split())[:120]
        raise error(f"YAML error: {msg}", source=src) from None
    except RecursionError:
        raise error("YAML nested too deeply to read", source=src) from None
    except (ValueError, TypeError, OverflowError, UnicodeError) as err:  # e.g. a bad !!timestamp
        msg = " ".join(str(err).split())[:80]
        raise error(f"YAML value error: {msg}", source=src) from None
    finally:
        if loader is not None:
            loader.dispose()
    if data is None:
        raise error("file is empty (no YAML content)", source=src)
    return YamlDoc(src, data, node, error, lim)


def _reject_duplicate_keys(
    root: yaml.Node | None, src: str, error: type[InputError] = MapFormatError
) -> None:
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
                        raise error(
                            "key appears twice in the same mapping",
                            source=src,
                            field=key.value,
                            line=key.start_mark.line + 1,
                        )
                    keys.add(key.value)
                stack.append(value)
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)
