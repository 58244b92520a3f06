"""Drop numba's cached kernels that are older than a source file they were compiled from.

numba's on-disk cache (``cache=True``) checks only the file that defines a function: a kernel
that calls a kernel of another module keeps its stale machine code when only the callee's file
changes (``dynamics/fused.py`` calls ``dynamics/screen.py``, which calls
``collision/separation.py``; the metric kernels call ``metrics/_fastmath.py``).  A developer
who edits a callee then runs the old code, and a test may pass or fail for the wrong reason.

:func:`stale_caches` finds, for every module of the package that compiles numba kernels, the
nhplan modules it imports, and the modules those import when they compile kernels too, and
calls the module's cache stale when any of them changed after the module's oldest cache index
was written; :func:`clear_stale` deletes those caches (index ``.nbi`` and data ``.nbc`` files)
so that numba compiles them again.  ``make warm`` (and so ``make test`` and ``make demo``)
runs ``python -m nhplan._kernel_cache`` before it compiles anything; a fresh clone has no
caches to drop.  Only the caches next to the sources are looked at (where numba writes them
whenever that directory is writable).
"""

from __future__ import annotations

import ast
import sys
from dataclasses import dataclass
from pathlib import Path

__all__ = ["KernelModule", "clear_stale", "kernel_modules", "stale_caches"]

#: What marks a module that compiles numba kernels with an on-disk cache.
_MARK = "cache=True"


@dataclass(frozen=True)
class KernelModule:
    """A module of the package with cached numba kernels.

    Attributes
    ----------
    name
        Dotted module name (``nhplan.metrics._rs_kernel``).
    path
        Its source file.
    imports
        The nhplan modules it imports (dotted names).
    """

    name: str
    path: Path
    imports: frozenset[str]

    def caches(self) -> list[Path]:
        """Its cache files next to the source (``__pycache__/<stem>.*.nbi`` and ``.nbc``)."""
        folder = self.path.parent / "__pycache__"
        stem = self.path.stem
        return sorted(p for ext in ("nbi", "nbc") for p in folder.glob(f"{stem}.*.{ext}"))


def _module_name(root: Path, path: Path) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(tree: ast.Module, name: str, root: Path) -> frozenset[str]:
    """The package's modules ``tree`` imports: for ``from a.b import c`` the module ``a.b.c``
    when ``c`` is one, else ``a.b`` (where the name ``c`` lives)."""
    package = root.name
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == package)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                base = name.split(".")[: -node.level]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != package:
                continue
            for alias in node.names:
                sub = f"{mod}.{alias.name}"
                out.add(sub if _source(root, sub) is not None else mod)
    return frozenset(out)


def kernel_modules(root: Path) -> dict[str, KernelModule]:
    """Every module under the package directory ``root`` whose source holds ``cache=True``.

    Examples
    --------
    >>> import nhplan
    >>> mods = kernel_modules(Path(nhplan.__file__).parent)
    >>> "nhplan.metrics._fastmath" in mods["nhplan.metrics._rs_kernel"].imports
    True
    """
    out: dict[str, KernelModule] = {}
    for path in sorted(root.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        text = path.read_text(encoding="utf-8")
        if _MARK not in text or path.name == Path(__file__).name:
            continue
        name = _module_name(root, path)
        out[name] = KernelModule(name, path, _imports(ast.parse(text), name, root))
    return out


def _source(root: Path, name: str) -> Path | None:
    base = root.parent.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None  # a name imported from a module, not a module


def _dependencies(mods: dict[str, KernelModule], root: Path, name: str) -> set[Path]:
    """Source files the kernels of ``name`` may have been compiled from, besides its own."""
    seen: set[str] = set()
    todo = [name]
    files: set[Path] = set()
    while todo:
        mod = mods[todo.pop()]
        for dep in mod.imports:
            if dep in seen or dep == name:
                continue
            seen.add(dep)
            path = _source(root, dep)
            if path is not None:
                files.add(path)
            if dep in mods:  # a kernel module's own imports are compiled in too
                todo.append(dep)
    return files


def stale_caches(root: Path) -> dict[str, list[Path]]:
    """Per kernel module whose caches are older than one of its dependencies, those caches.

    Examples
    --------
    >>> import nhplan
    >>> stale = stale_caches(Path(nhplan.__file__).parent)   # after ``make warm``: none
    >>> isinstance(stale, dict)
    True
    """
    mods = kernel_modules(root)
    out: dict[str, list[Path]] = {}
    for name, mod in mods.items():
        indexes = [p for p in mod.caches() if p.suffix == ".nbi"]
        if not indexes:
            continue
        written = min(p.stat().st_mtime for p in indexes)
        if any(p.stat().st_mtime > written for p in _dependencies(mods, root, name)):
            out[name] = mod.caches()
    return out


def clear_stale(root: Path) -> list[str]:
    """Delete the stale caches (:func:`stale_caches`); return the modules whose caches went.

    Examples
    --------
    >>> import nhplan
    >>> clear_stale(Path(nhplan.__file__).parent)   # after ``make warm``: nothing to drop
    []
    """
    gone = []
    for name, files in stale_caches(root).items():
        for path in files:
            path.unlink(missing_ok=True)
        gone.append(name)
    return gone


if __name__ == "__main__":
    package = Path(__file__).resolve().parent
    dropped = clear_stale(package)
    if dropped:
        print("nhplan: dropping compiled kernels older than a module they use: "
              + ", ".join(dropped), file=sys.stderr)
