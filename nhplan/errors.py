"""Exceptions raised by nhplan.

Misuse and bad input raise exceptions; a planning failure is a :class:`~nhplan.planning.Status`
value, never an exception.  Every exception here renders as a single line that names the file,
the field (and the line, where known) and the problem, so the CLI can print ``str(err)`` as is.
"""

from __future__ import annotations

__all__ = ["InputError", "MapFormatError", "NhplanError", "PlannerError"]


class NhplanError(Exception):
    """Root of every exception nhplan raises on purpose.

    Examples
    --------
    Catching it catches every error nhplan raises on purpose, and nothing else:

    >>> issubclass(MapFormatError, NhplanError), issubclass(PlannerError, NhplanError)
    (True, True)
    >>> try:
    ...     raise InputError("must be > 0", field="cell_size")
    ... except NhplanError as err:
    ...     print(err)
    field 'cell_size': must be > 0
    """


class InputError(NhplanError, ValueError):
    """An argument, parameter or file content is invalid.

    Parameters
    ----------
    message
        What is wrong, in a few words.
    source
        The file (or other origin) the bad value came from, if any.
    field
        The field, key or argument name that holds the bad value, if known.
    line
        1-based line number in ``source``, if known.
    referenced
        Where the problem lies when ``field`` refers to another file (an image, a map, a
        vehicle file): that file's location, e.g. ``"maps/m.pgm"`` or ``"a.map:7, field 'width'"``.
        Rendered after the field: ``map.yaml:1: field 'image' (maps/m.pgm): truncated image``.

    Examples
    --------
    ``str(err)`` is the one line the CLI prints: file, line, field, then the problem.

    >>> err = InputError("must be > 0, got -2", source="a.map", field="width", line=3)
    >>> str(err)
    "a.map:3: field 'width': must be > 0, got -2"
    >>> err.message, err.source, err.field, err.line
    ('must be > 0, got -2', 'a.map', 'width', 3)

    It is a ``ValueError`` too, and whitespace in the message is folded to one line:

    >>> isinstance(err, ValueError)
    True
    >>> str(InputError("two\\n   lines"))
    'two lines'
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        field: str | None = None,
        line: int | None = None,
        referenced: str | None = None,
    ) -> None:
        self.message = " ".join(str(message).split())
        self.source = source
        self.field = field
        self.line = line
        self.referenced = " ".join(referenced.split()) if referenced is not None else None
        super().__init__(self._render())

    def location(self) -> str:
        """Where the problem is, without the message: ``"a.map:7, field 'width'"``.

        Examples
        --------
        >>> InputError("must be > 0", source="a.map", line=7, field="width").location()
        "a.map:7, field 'width'"
        >>> InputError("must be > 0", line=7).location()
        'line 7'
        >>> InputError("must be > 0").location()
        ''
        """
        return ", ".join(self._where())

    def _where(self) -> list[str]:
        where = []
        if self.source is not None:
            where.append(str(self.source) if self.line is None else f"{self.source}:{self.line}")
        elif self.line is not None:
            where.append(f"line {self.line}")
        if self.field is not None:
            where.append(f"field '{self.field}'")
        if self.referenced is not None:
            if where:
                where[-1] += f" ({self.referenced})"
            else:
                where.append(f"({self.referenced})")
        return where

    def _render(self) -> str:
        where = self._where()
        return (": ".join(where) + ": " if where else "") + self.message

    def with_source(self, source: str) -> InputError:
        """Return a copy of this error that names ``source`` (if it named none).

        Examples
        --------
        >>> str(InputError("must be > 0", field="wheelbase").with_source("car.yaml"))
        "car.yaml: field 'wheelbase': must be > 0"

        An error that already names its file keeps it:

        >>> str(InputError("file is empty", source="a.yaml").with_source("b.yaml"))
        'a.yaml: file is empty'
        """
        if self.source is not None:
            return self
        return type(self)(
            self.message,
            source=source,
            field=self.field,
            line=self.line,
            referenced=self.referenced,
        )

    def referenced_from(
        self, source: str, field: str | None, line: int | None = None
    ) -> InputError:
        """This error, found in a file that ``field`` of ``source`` refers to, reported from
        ``source``: ``map.yaml:1: field 'image' (m.pgm): truncated image``.

        Examples
        --------
        A bad map named on line 2 of a ``.scen`` file is reported from the ``.scen``, with the
        map's own location in brackets:

        >>> inner = InputError("must be > 0, got 0", source="a.map", line=3, field="width")
        >>> outer = inner.referenced_from("x.scen", "map", 2)
        >>> str(outer)
        "x.scen:2: field 'map' (a.map:3, field 'width'): must be > 0, got 0"
        >>> outer.source, outer.field, outer.line, outer.referenced
        ('x.scen', 'map', 2, "a.map:3, field 'width'")
        """
        inner = self.location() or None
        return type(self)(self.message, source=source, field=field, line=line, referenced=inner)


class MapFormatError(InputError):
    """A map or scenario file cannot be read or its content is invalid.

    Examples
    --------
    >>> from nhplan.world import load_world
    >>> try:
    ...     load_world("maps/no_such_map.yaml")
    ... except MapFormatError as err:
    ...     print(err)
    maps/no_such_map.yaml: file not found
    >>> issubclass(MapFormatError, InputError)
    True
    """


class PlannerError(NhplanError, RuntimeError):
    """The planning backend failed in a way that is not a planning outcome (a bug or misuse).

    Examples
    --------
    It is a ``RuntimeError``, not an ``InputError``: the input was fine, nhplan was not.

    >>> err = PlannerError("backend returned no states for an exact solution")
    >>> isinstance(err, RuntimeError), isinstance(err, InputError)
    (True, False)
    >>> str(err)
    'backend returned no states for an exact solution'
    """
