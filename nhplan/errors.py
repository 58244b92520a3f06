"""Exceptions raised by nhplan.

Misuse and bad input raise exceptions; a planning failure is a :class:`~nhplan.planning.Status`
value, never an exception.  Every exception here renders as a single line that names the file,
the field (and the line, where known) and the problem, so the CLI can print ``str(err)`` as is.
"""

from __future__ import annotations

__all__ = ["InputError", "MapFormatError", "NhplanError", "PlannerError"]


class NhplanError(Exception):
    """Root of every exception nhplan raises on purpose."""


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
        """Where the problem is, without the message: ``"a.map:7, field 'width'"``."""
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
        """Return a copy of this error that names ``source`` (if it named none)."""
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
        ``source``: ``map.yaml:1: field 'image' (m.pgm): truncated image``."""
        inner = self.location() or None
        return type(self)(self.message, source=source, field=field, line=line, referenced=inner)


class MapFormatError(InputError):
    """A map or scenario file cannot be read or its content is invalid."""


class PlannerError(NhplanError, RuntimeError):
    """The planning backend failed in a way that is not a planning outcome (a bug or misuse)."""
