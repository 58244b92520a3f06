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
    >>> from nhplan.geometry import Pose
    >>> try:
    ...     Pose(0.0, float("nan"))
    ... except NhplanError as err:
    ...     print(type(err).__name__, err)
    InputError field 'y': must be finite, got nan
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

    Examples
    --------
    ``str(err)`` is the one-line message the CLI prints:

    >>> err = InputError("radius must be > 0, got -1", source="maps/bad.yaml",
    ...                  field="obstacles[2].circle.radius", line=7)
    >>> print(err)
    maps/bad.yaml:7: field 'obstacles[2].circle.radius': radius must be > 0, got -1
    >>> isinstance(err, ValueError)
    True
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        field: str | None = None,
        line: int | None = None,
    ) -> None:
        self.message = " ".join(str(message).split())
        self.source = source
        self.field = field
        self.line = line
        super().__init__(self._render())

    def _render(self) -> str:
        where = []
        if self.source is not None:
            where.append(str(self.source) if self.line is None else f"{self.source}:{self.line}")
        elif self.line is not None:
            where.append(f"line {self.line}")
        if self.field is not None:
            where.append(f"field '{self.field}'")
        return (": ".join(where) + ": " if where else "") + self.message

    def with_source(self, source: str) -> InputError:
        """Return a copy of this error that names ``source`` (if it named none).

        Examples
        --------
        >>> print(InputError("must be finite", field="x").with_source("start.yaml"))
        start.yaml: field 'x': must be finite
        >>> print(InputError("bad", source="a.yaml").with_source("b.yaml"))
        a.yaml: bad
        """
        if self.source is not None:
            return self
        return type(self)(self.message, source=source, field=self.field, line=self.line)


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
    """


class PlannerError(NhplanError, RuntimeError):
    """The planning backend failed in a way that is not a planning outcome (a bug or misuse).

    Examples
    --------
    Unlike :class:`InputError`, it is a :class:`RuntimeError` (the CLI exits with status 3):

    >>> err = PlannerError("the planning child died with signal 11")
    >>> isinstance(err, RuntimeError), isinstance(err, ValueError)
    (True, False)
    """
