"""Stale numba caches: a kernel module's caches go when a module its kernels use changed."""

from __future__ import annotations

import os
from pathlib import Path

from nhplan._kernel_cache import clear_stale, kernel_modules, stale_caches

KERNEL = "import numba\n\n@numba.njit(cache=True)\ndef f(x):\n    return x\n"


def _package(tmp_path: Path) -> Path:
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "__init__.py").write_text("")
    (root / "sub" / "__init__.py").write_text("")
    (root / "helpers.py").write_text("def g(x):\n    return x\n")  # no kernels of its own
    (root / "sub" / "callee.py").write_text("from pkg.helpers import g\n" + KERNEL)
    (root / "caller.py").write_text("from pkg.sub import callee\n" + KERNEL)
    (root / "sub" / "sibling.py").write_text("from .callee import f as h\n" + KERNEL)
    (root / "plain.py").write_text("from pkg.caller import f\n")  # not a kernel module
    for mod, folder in (("caller", root), ("callee", root / "sub"), ("sibling", root / "sub")):
        cache = folder / "__pycache__"
        cache.mkdir(exist_ok=True)
        for ext in ("nbi", "nbc"):
            (cache / f"{mod}.f-3.py311.{ext}").write_text("")
    for path in root.rglob("*"):
        os.utime(path, (100.0, 100.0))  # sources and caches all written at t = 100
    return root


def _touch(path: Path, t: float) -> None:
    os.utime(path, (t, t))


def test_dependencies_follow_imports_through_kernel_modules(tmp_path: Path) -> None:
    root = _package(tmp_path)
    mods = kernel_modules(root)
    assert set(mods) == {"pkg.caller", "pkg.sub.callee", "pkg.sub.sibling"}
    assert mods["pkg.caller"].imports == {"pkg.sub.callee"}  # a module, not its package
    assert mods["pkg.sub.sibling"].imports == {"pkg.sub.callee"}  # relative import
    assert stale_caches(root) == {}
    # the helper changes: the callee and, through it, both modules calling it are stale
    _touch(root / "helpers.py", 200.0)
    assert set(stale_caches(root)) == {"pkg.caller", "pkg.sub.callee", "pkg.sub.sibling"}


def test_only_the_modules_older_than_what_they_use_are_cleared(tmp_path: Path) -> None:
    root = _package(tmp_path)
    _touch(root / "sub" / "callee.py", 200.0)  # numba itself sees the callee's own change
    assert set(stale_caches(root)) == {"pkg.caller", "pkg.sub.sibling"}
    assert sorted(clear_stale(root)) == ["pkg.caller", "pkg.sub.sibling"]
    assert not list((root / "__pycache__").glob("caller.*"))
    assert len(list((root / "sub" / "__pycache__").glob("callee.*"))) == 2  # kept
    assert stale_caches(root) == {} and clear_stale(root) == []
    # caches written after the change are not stale
    _touch(root / "plain.py", 300.0)  # nothing compiled uses it
    assert stale_caches(root) == {}


def test_the_package_itself_has_no_stale_cache_after_warm_up() -> None:
    import nhplan

    root = Path(nhplan.__file__).parent
    mods = kernel_modules(root)
    assert "nhplan.collision.separation" in mods["nhplan.dynamics.screen"].imports
    assert "nhplan.dynamics.screen" in mods["nhplan.dynamics.fused"].imports
    assert stale_caches(root) == {}
