"""Planner comparisons end to end: runs in their own processes, OMPL's log reader, the HTML report
in a real headless Chromium, crash/timeout records, resuming after a kill, Dask = local.

Comparisons here are tiny (short time limits, open maps) so that the suite stays light.
"""

from __future__ import annotations

import csv
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from nhplan.compare import STATUSES, RunSpec, compare
from nhplan.compare.ompl_log import STATUS_ENUM
from nhplan.compare.records import FIELDS, TIMING_FIELDS
from nhplan.compare.runner import run_specs

REPO = Path(__file__).resolve().parents[1]
MAPS = [str(REPO / "maps/parallel_parking.yaml"), str(REPO / "maps/bay_parking.yaml")]
PLANNERS = ["hybrid-astar", "rrtconnect", "prm:se2"]


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    out = tmp_path_factory.mktemp("compare")
    result = compare(MAPS, PLANNERS, ["reeds_shepp"], out=out, runs=3, time_limit=1.0,
                     workers=2)
    return out, result


def _csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_small_comparison_writes_every_output(small: tuple[Path, Any]) -> None:
    out, result = small
    for name in ("results.csv", "results.log", "results.db", "report.html", "report.md"):
        assert (out / name).stat().st_size > 0, name
    rows = _csv(out / "results.csv")
    assert len(rows) == 2 * 3 * 3 == len(result.records)
    assert list(rows[0]) == list(FIELDS)
    assert {r["status"] for r in rows} <= set(STATUSES)
    assert {(r["planner"], r["metric"]) for r in rows} == {
        ("hybrid-astar", "reeds_shepp"), ("rrtconnect", "reeds_shepp"), ("prm", "se2")}
    exact = [r for r in rows if r["status"] == "exact"]
    assert exact, "some run must solve these open maps"
    for r in exact:
        assert float(r["length"]) > 0 and float(r["min_clearance"]) >= 0
        assert float(r["max_curvature"]) >= 0 and r["feasible"] in {"0", "1"}


def test_ompl_reader_loads_the_log_and_matches_the_csv(small: tuple[Path, Any],
                                                       tmp_path: Path) -> None:
    from ompl._benchmark_statistics import readBenchmarkLog

    out, _ = small
    db = tmp_path / "mine.db"
    logs = sorted((out / "logs").glob("*.log"))
    assert [p.stem for p in logs] == ["bay_parking", "parallel_parking"]
    # results.log is the per-map experiments one after the other (OMPL's reader: one per file)
    text = (out / "results.log").read_text()
    assert sorted(text.split("nhplan version")[1:]) == sorted(
        p.read_text().split("nhplan version")[1] for p in logs)
    readBenchmarkLog(str(db), [str(p) for p in logs], False)
    first = tmp_path / "first.db"
    readBenchmarkLog(str(first), [str(out / "results.log")], False)
    rows = _csv(out / "results.csv")
    n_first = sum(1 for r in rows if r["map"] == MAPS[0])
    assert sqlite3.connect(first).execute("SELECT COUNT(*) FROM runs").fetchone()[0] == n_first
    for path in (db, out / "results.db"):
        con = sqlite3.connect(path)
        assert con.execute("SELECT COUNT(*) FROM experiments").fetchone()[0] == 2
        assert con.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == len(rows)
        got = con.execute(
            "SELECT e.name, p.name, r.problem, r.seed, r.status, r.solved, r.time, "
            "r.solution_length, r.max_curvature, r.solution_clearance, r.cusps, "
            "r.correct_solution, r.violations_curvature, r.graph_states FROM runs r "
            "JOIN experiments e ON r.experimentid = e.id JOIN plannerConfigs p "
            "ON r.plannerid = p.id").fetchall()
        by_key = {(g[0], g[1], g[2], g[3]): g for g in got}
        assert len(by_key) == len(rows)
        for r in rows:
            g = by_key[(Path(r["map"]).stem, f"{r['planner']}/{r['metric']}", int(r["problem"]),
                        int(r["seed"]))]
            assert g[4] == STATUS_ENUM[r["status"]]
            assert g[5] == int(r["exact"])
            for value, col in zip(g[6:], ("planning_time", "length", "max_curvature",
                                          "min_clearance", "cusps", "feasible",
                                          "violation_curvature", "tree_vertices"), strict=True):
                if r[col] == "":
                    assert value is None, col
                else:
                    assert value == pytest.approx(float(r[col]), rel=1e-12), col
        enum = con.execute("SELECT description FROM enums WHERE name='status' ORDER BY value")
        assert [e[0] for e in enum][6] == "Exact solution"


def test_report_has_every_section(small: tuple[Path, Any]) -> None:
    out, _ = small
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    for stem in ("parallel_parking", "bay_parking"):
        assert f"## {stem}" in md
        for kind in ("box", "success", "paths"):
            assert f"figures/{stem}-{kind}.png" in md
            assert (out / "figures" / f"{stem}-{kind}.png").read_bytes()[:4] == b"\x89PNG"
    assert "prm/se2 ignores the car's constraints" in md
    assert "http://" not in html and "https://" not in html
    assert html.count("data:image/png;base64,") == 6


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_opens_in_headless_chromium(small: tuple[Path, Any]) -> None:
    exe = _chromium()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing (make test installs Debian's chromium package)")
        pytest.skip("no chromium here (make test installs it)")
    from playwright.sync_api import sync_playwright

    out, _ = small
    errors: list[str] = []
    requests: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, headless=True,
                                     args=["--no-sandbox", "--disable-gpu"])
        try:
            page = browser.new_page()
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("request", lambda r: requests.append(r.url))
            page.goto((out / "report.html").resolve().as_uri(), wait_until="load")
            images = page.eval_on_selector_all(
                "img", "els => els.map(e => [e.complete, e.naturalWidth, e.naturalHeight])")
        finally:
            browser.close()
    assert len(images) == 6
    assert all(done and w > 100 and h > 100 for done, w, h in images), images
    assert errors == []
    assert all(u.startswith(("file:", "data:")) for u in requests), requests


def crashing_target(spec: RunSpec) -> dict[str, Any]:
    """A run target for the fault test: seed 0 segfaults, seed 1 hangs, seed 2 works."""
    if spec.seed == 0:
        os.kill(os.getpid(), signal.SIGSEGV)
    if spec.seed == 1:
        time.sleep(60)
    from nhplan.compare.worker import empty_record

    return {**empty_record(spec), "status": "exact", "exact": True}


def test_crash_and_overrun_become_records(tmp_path: Path) -> None:
    specs = [RunSpec("maps/open_field.yaml", 0, "rrt", "se2", s, 0.1) for s in range(3)]
    t0 = time.perf_counter()
    recs = run_specs(specs, tmp_path, workers=3, kill_after=1.0, target=crashing_target)
    assert time.perf_counter() - t0 < 15
    assert [r["status"] for r in recs] == ["crash", "timeout", "exact"]
    assert "SIGSEGV" in recs[0]["error"] and "killed" in recs[1]["error"]
    assert len(list((tmp_path / "runs").glob("*.json"))) == 3


# RRT-Connect stops on its own (not by the clock) here, so its seeded runs repeat exactly.
DET = ["--planners", "rrtconnect", "--metrics", "reeds_shepp", "--runs", "4", "--time", "5",
       "--workers", "2", "-q"]


def _cli(out: Path, *extra: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "nhplan_cli", "compare", MAPS[0], *DET, *extra, "--out", str(out)],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _stable(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in rows]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, str]]:
    whole = tmp_path_factory.mktemp("whole")
    assert _cli(whole).wait(timeout=120) == 0
    return _csv(whole / "results.csv")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_killed_comparison_resumes_to_the_same_csv(tmp_path: Path, sig: signal.Signals,
                                                   uninterrupted: list[dict[str, str]]) -> None:
    cut = tmp_path / "cut"
    proc = _cli(cut)
    deadline = time.time() + 60
    while time.time() < deadline and not list((cut / "runs").glob("*.json")):
        time.sleep(0.05)
    proc.send_signal(sig)
    proc.wait(timeout=30)
    kept = {p.name: p.read_bytes() for p in (cut / "runs").glob("*.json")}
    assert len(kept) > 0
    for p in (cut / "runs").iterdir():  # only whole records, no temporary files
        assert p.suffix == ".json" and p.read_bytes().endswith(b"}\n")
    assert _cli(cut).wait(timeout=120) == 0
    for name, data in kept.items():  # finished runs were not run again
        assert (cut / "runs" / name).read_bytes() == data
    a, b = uninterrupted, _csv(cut / "results.csv")
    assert len(a) == len(b) == 4
    assert _stable(a) == _stable(b)


def test_dask_executor_gives_the_local_records(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    specs = [RunSpec(MAPS[0], 0, "rrtconnect", "reeds_shepp", s, 5.0) for s in range(3)]
    local = run_specs(specs, tmp_path / "local", workers=2)
    dask = run_specs(specs, tmp_path / "dask", workers=2, executor="dask")
    def same(rec: dict[str, Any]) -> dict[str, Any]:  # every field but the measured times
        return {k: v for k, v in rec.items() if k not in TIMING_FIELDS and not k.endswith("_time")}

    assert all(r["status"] == "exact" for r in local)
    assert [same(a) for a in local] == [same(b) for b in dask]


def test_cli_without_terminal_shows_no_bar(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "nhplan_cli", "compare", MAPS[0], "--planners", "rrtconnect",
         "--runs", "1", "--time", "5", "--out", str(tmp_path)],
        cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert proc.stdout.startswith("1 runs (exact 1); wrote")


def test_cli_refuses_a_metric_no_planner_takes(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "nhplan_cli", "compare", MAPS[0], "--planners", "hybrid-astar",
         "--metrics", "dubins", "--out", str(tmp_path)],
        cwd=REPO, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "hybrid-astar plans with none of dubins" in proc.stderr


def test_cli_on_a_terminal_shows_the_progress_bar(tmp_path: Path) -> None:
    import pty

    master, slave = pty.openpty()
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "nhplan_cli", "compare", MAPS[0], "--planners", "rrtconnect",
             "--runs", "2", "--time", "5", "--out", str(tmp_path)],
            cwd=REPO, stdout=subprocess.PIPE, stderr=slave, timeout=120,
            env={**os.environ, "COLUMNS": "120", "TERM": "xterm"})
        os.close(slave)
        slave = -1
        chunks = []
        while True:
            try:
                data = os.read(master, 65536)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
    finally:
        if slave >= 0:
            os.close(slave)
        os.close(master)
    bar = b"".join(chunks).decode(errors="replace")
    assert proc.returncode == 0
    assert "2/2" in bar and "0 failed" in bar and "ETA" in bar
