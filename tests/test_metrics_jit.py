"""The compile notice and the cache location of the metric kernels (nhplan.metrics._jit).

Whether a call must compile is decided from numba's on-disk cache index; these tests check that
decision against a warm cache (the one ``make warm`` fills) and an empty one without compiling
anything, and check the one-line notice.  One slow test does a real cold compile.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nhplan.metrics import _jit, dubins_distance
from nhplan.metrics.warmup import KIND_GROUPS

REPO = Path(__file__).resolve().parents[1]
ALL_GROUPS = sorted(_jit.GROUPS)


def _run(code: str, env: dict[str, str], cwd: Path | None = None) -> subprocess.CompletedProcess:
    full = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    full.update(env)
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=full, cwd=cwd,
        timeout=600,
    )


def test_notice_is_one_line_naming_the_kernels_and_the_time() -> None:
    line = _jit.notice(["rs_batch", "path_sample"])
    assert "\n" not in line
    assert line.startswith("nhplan: compiling Reeds-Shepp and path kernels once (about ")
    assert line.endswith(" s) ...")
    assert _jit.notice(["dubins_pair"]) == "nhplan: compiling Dubins kernels once (about 3 s) ..."


def test_every_group_names_existing_dispatchers() -> None:
    for mod_name, entries, label, seconds in _jit.GROUPS.values():
        mod = __import__(f"nhplan.metrics.{mod_name}", fromlist=["_"])
        for entry in entries:
            assert hasattr(getattr(mod, entry), "signatures"), (mod_name, entry)
        assert label in ("Dubins", "Reeds-Shepp", "path") and seconds > 0
    for groups in KIND_GROUPS.values():
        assert set(groups) <= set(_jit.GROUPS)


def test_need_prints_once_then_nothing(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(_jit, "READY", set())
    monkeypatch.setattr(_jit, "_on_disk", lambda d: False)  # as if the cache were empty
    monkeypatch.setattr(_jit, "_module", lambda name: type("M", (), {
        e: type("D", (), {"signatures": []})() for e in _jit.GROUPS["rs_batch"][1]
    }))
    _jit.need("rs_batch")
    _jit.need("rs_batch")
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("nhplan: compiling Reeds-Shepp kernels")


def test_loaded_kernels_need_no_compile() -> None:
    dubins_distance(np.zeros((2, 3)), np.ones((2, 3)), 1.0)
    assert _jit.compile_needed(["dubins_batch"]) == []


def test_decision_reads_the_cache_index(tmp_path: Path) -> None:
    code = (
        "from nhplan.metrics import _jit; "
        f"print(','.join(_jit.compile_needed({ALL_GROUPS!r})))"
    )
    empty = _run(code, {"NUMBA_CACHE_DIR": str(tmp_path / "empty")})
    assert empty.returncode == 0, empty.stderr
    assert empty.stdout.strip().split(",") == ALL_GROUPS  # nothing there: everything compiles
    # The cache that `make warm` (python -m nhplan.metrics.warmup) filled: nothing to compile.
    warm_groups = sorted({g for gs in KIND_GROUPS.values() for g in gs} | {
        "path_build", "path_sample", "path_evaluate"})
    code = (
        "from nhplan.metrics import _jit; from nhplan.metrics.warmup import warm_up; warm_up(); "
        f"_jit.READY.clear(); print(','.join(_jit.compile_needed({warm_groups!r})))"
    )
    warm = _run(code, {})
    assert warm.returncode == 0, warm.stderr
    assert warm.stdout.strip() == ""


def test_unwritable_package_and_user_cache_fall_back_to_tmp(tmp_path: Path) -> None:
    # A copy of the package whose __pycache__ cannot be created (a file is in the way) and a
    # user cache directory below a file: numba itself then refuses cache=True functions.
    skip = shutil.ignore_patterns("__pycache__")
    shutil.copytree(REPO / "nhplan", tmp_path / "nhplan", ignore=skip)
    (tmp_path / "nhplan" / "metrics" / "__pycache__").write_text("not a directory")
    (tmp_path / "blocker").write_text("")
    env = {
        "PYTHONPATH": str(tmp_path),
        "PYTHONDONTWRITEBYTECODE": "1",
        "XDG_CACHE_HOME": str(tmp_path / "blocker" / "cache"),
        "HOME": str(tmp_path / "blocker"),
        "TMPDIR": str(tmp_path / "tmp"),
    }
    (tmp_path / "tmp").mkdir()
    # numba's own behaviour, for reference: a module there cannot define a cached function
    probe = tmp_path / "nhplan" / "metrics" / "probe.py"
    probe.write_text("from numba import njit\n@njit(cache=True)\ndef f(x):\n    return x\n")
    numba_alone = _run("import probe", env, cwd=probe.parent)
    assert numba_alone.returncode != 0 and "no locator available" in numba_alone.stderr
    code = (
        "import nhplan.metrics, numba.core.config as c; "
        "from nhplan.metrics.path import SteeringPath; "
        "p = SteeringPath.build((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 1.0, 'S+', ('S',), (1.0,)); "
        "print(nhplan.metrics.__file__, c.CACHE_DIR, p.end)"
    )
    ours = _run(code, env, cwd=tmp_path)
    assert ours.returncode == 0, ours.stderr
    where, cache_dir, _ = ours.stdout.split(" ", 2)
    assert where.startswith(str(tmp_path))
    assert cache_dir.startswith(str(tmp_path / "tmp" / "nhplan-numba-cache-"))
    assert any(Path(cache_dir).rglob("*.nbi"))  # the kernel was cached there


@pytest.mark.slow
def test_cold_call_prints_one_line_then_nothing_when_warm(tmp_path: Path) -> None:
    code = (
        "import numpy as np; from nhplan.metrics import reeds_shepp_distance as d; "
        "print(d(np.zeros((4, 3)), np.ones((4, 3)), 1.0)[0])"
    )
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    cold = _run(code, env)
    assert cold.returncode == 0, cold.stderr
    lines = cold.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("nhplan: compiling Reeds-Shepp kernels once")
    warm = _run(code, env)
    assert warm.returncode == 0 and warm.stderr == ""
    assert warm.stdout == cold.stdout
