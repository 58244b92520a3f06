"""Atomic output files: write to a temporary file beside the target, then rename.

A crash or a failed write never leaves a half-written picture or JSON file, and never destroys
the file that was there before.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = ["atomic_write", "atomic_write_bytes", "atomic_write_text"]


def atomic_write(path: str | os.PathLike[str], write: Callable[[BinaryIO], None]) -> Path:
    """Call ``write(fh)`` on a temporary file in ``path``'s folder, then rename it to ``path``.

    The temporary file is created with the ordinary permissions (umask applies) and removed
    again if ``write`` raises.

    Parameters
    ----------
    path
        The file to create or replace.
    write
        Writes the content to the binary file object it is given.

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path`.

    Raises
    ------
    OSError
        The folder does not exist or is not writable, or the disk is full.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp, "out.bin")
    ...     _ = atomic_write(path, lambda fh: fh.write(b"new"))
    ...     def fail(fh):
    ...         fh.write(b"half")
    ...         raise OSError("disk full")
    ...     try:
    ...         atomic_write(path, fail)
    ...     except OSError as err:
    ...         print(err)
    ...     print(path.read_bytes(), sorted(p.name for p in pathlib.Path(tmp).iterdir()))
    disk full
    b'new' ['out.bin']
    """
    target = Path(path)
    folder = target.parent
    tmp = folder / f".{target.name}.{secrets.token_hex(4)}.tmp"
    try:
        with open(tmp, "xb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    return target


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_write`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     atomic_write_bytes(pathlib.Path(tmp, "a.bin"), b"PNG?").read_bytes()
    b'PNG?'
    """

    def write(fh: BinaryIO) -> None:
        fh.write(data)

    return atomic_write(path, write)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (see :func:`atomic_write`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     atomic_write_text(pathlib.Path(tmp, "a.json"), '{"km": 1}').read_text()
    '{"km": 1}'
    """
    return atomic_write_bytes(path, text.encode("utf-8"))
