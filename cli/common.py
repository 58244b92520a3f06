"""Helpers shared by the subcommands: parsing pose text, vehicles, checking and writing outputs.

Everything here turns bad command-line input into :class:`nhplan.InputError`, which ``main``
prints as one line (exit code 2).  Nothing here plans or draws.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

from nhplan.errors import InputError
from nhplan.geometry import Pose
from nhplan.render.files import atomic_write
from nhplan.vehicles import Car, load_vehicle

__all__ = [
    "CMDLINE",
    "check_output",
    "for_cli",
    "parse_pose",
    "positive_float",
    "progress",
    "resolve_vehicle",
    "stdout_to_stderr",
    "write_bytes_atomic",
    "write_output",
]

#: ``source`` of errors in command-line arguments (rather than in a file).
CMDLINE = "command line"


def positive_float(text: str) -> float:
    """An argparse ``type``: a positive finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (v > 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text!r}")
    return v


def parse_pose(text: str, option: str) -> Pose:
    """Parse ``"X,Y,YAW"`` (metres, metres, radians) given to ``option``.

    >>> parse_pose("1, 2.5, -0.5", "--start")
    Pose(x=1.0, y=2.5, yaw=-0.5)
    """
    parts = [p.strip() for p in text.replace(" ", ",").split(",") if p.strip()]
    if len(parts) != 3:
        raise InputError(
            f"expected X,Y,YAW (three numbers: metres, metres, radians), got {text!r}",
            source=CMDLINE,
            field=option,
        )
    values = []
    for name, part in zip(("X", "Y", "YAW"), parts, strict=True):
        try:
            v = float(part)
        except ValueError:
            raise InputError(
                f"{name} is not a number: {part!r} (expected X,Y,YAW)",
                source=CMDLINE,
                field=option,
            ) from None
        if not math.isfinite(v):
            raise InputError(f"{name} must be finite, got {part!r}", source=CMDLINE, field=option)
        values.append(v)
    return Pose(*values)


#: Library keyword arguments -> the command-line options that set them.
_OPTIONS = {"cell_size": "--cell-size"}


def for_cli(err: InputError) -> InputError:
    """``err`` as the command line should say it: a library argument it names (``cell_size``)
    becomes the option that sets it (``--cell-size``)."""
    option = _OPTIONS.get(err.field or "")
    if option is None:
        return err
    return type(err)(
        err.message.replace(err.field or "", option),
        source=err.source,
        field=option,
        line=err.line,
        referenced=err.referenced,
    )


def resolve_vehicle(spec: str | None) -> Car | None:
    """The vehicle named by ``--vehicle`` (a preset name or a YAML file), or ``None``."""
    if spec is None:
        return None
    try:
        return load_vehicle(spec)
    except InputError as err:
        if err.source is None:
            raise InputError(err.message, source=CMDLINE, field="--vehicle") from None
        raise


def check_output(path: str, option: str, extensions: tuple[str, ...]) -> None:
    """Fail early (before any work) if ``path`` cannot be written or has the wrong extension."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise InputError("is a directory, not a file name", source=path, field=option)
    if p.suffix.lower() not in extensions:
        raise InputError(
            f"unsupported file type '{p.suffix or '(none)'}' (use {' or '.join(extensions)})",
            source=path,
            field=option,
        )
    if not folder.is_dir():
        raise InputError(f"cannot write: folder '{folder}' does not exist", source=path,
                         field=option)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"cannot write: folder '{folder}' is not writable", source=path,
                         field=option)


def write_output(path: str, option: str, write: Callable[[str], object]) -> None:
    """Run ``write(path)`` (an atomic writer) and report an :class:`OSError` as bad input."""
    try:
        write(path)
    except OSError as err:
        reason = err.strerror or str(err)
        raise InputError(f"cannot write: {reason}", source=path, field=option) from None


def write_bytes_atomic(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""

    def put(fh: BinaryIO) -> None:
        fh.write(data)

    atomic_write(path, put)


@contextlib.contextmanager
def stdout_to_stderr(enabled: bool) -> Iterator[None]:
    """While active (and ``enabled``), file descriptor 1 points at stderr, also for child
    processes and C++ code, so that progress logs never mix with the results on stdout."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def progress(enabled: bool) -> Callable[[str], None]:
    """A function that prints a progress line on stderr when ``enabled`` (``-v``)."""

    def say(message: str) -> None:
        if enabled:
            print(f"nhplan: {message}", file=sys.stderr, flush=True)

    return say
