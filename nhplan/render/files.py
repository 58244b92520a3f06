"""Atomic output files: write to a temporary file beside the target, then rename.

A crash or a failed write never leaves a half-written picture or JSON file, and never destroys
the file that was there before.  On Linux the temporary file has no name until it is complete
(``O_TMPFILE``), so not even a writer killed mid-write leaves a partial file behind.
"""

from __future__ import annotations

import contextlib
import ctypes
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
    anonymous = _anonymous_file(folder)
    try:
        named = anonymous is None
        if anonymous is not None:
            # Linux: an unnamed file in the folder gets its name only once it is complete, so
            # even a writer killed by SIGKILL leaves nothing behind.
            with os.fdopen(anonymous, "wb") as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
                named = not _link(fh.fileno(), tmp)
        if named:  # no unnamed files here: a named temporary file (write again if need be)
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


def _link(fd: int, name: Path) -> bool:
    """Give the unnamed file ``fd`` the name ``name`` (``linkat`` through ``/proc``)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        at_fdcwd, at_symlink_follow = -100, 0x400
        done = libc.linkat(at_fdcwd, f"/proc/self/fd/{fd}".encode(), at_fdcwd,
                           os.fsencode(name), at_symlink_follow)
    except (OSError, AttributeError):
        return False
    return bool(done == 0)


def _anonymous_file(folder: Path) -> int | None:
    """A descriptor of an unnamed file in ``folder`` (``O_TMPFILE``), or ``None`` where the
    system or the file system has none (then a named temporary file is used)."""
    flag = getattr(os, "O_TMPFILE", None)
    if flag is None or not os.path.isdir("/proc/self/fd"):
        return None
    try:
        return os.open(folder if str(folder) else ".", flag | os.O_WRONLY, 0o666)
    except OSError:
        return None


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
