"""The comparison's tables on disk: ``results.csv``, ``results.log`` and ``results.db``.

``results.db`` is made by OMPL's own log reader (``ompl_benchmark_statistics``, run as a
separate process so that nhplan imports OMPL only in its planning adapter), exactly as a user
would make a Planner Arena database from the log.  Every file is written to a temporary name
and renamed, so an interrupted write never leaves a half file.
"""

from __future__ import annotations

import csv
import io
import os
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from nhplan.compare.ompl_log import format_logs, format_value
from nhplan.compare.records import FIELDS
from nhplan.errors import NhplanError
from nhplan.render.files import atomic_write_text

__all__ = ["csv_text", "write_database", "write_tables"]


def csv_text(records: Sequence[dict[str, Any]]) -> str:
    """``results.csv``: a header of :data:`~nhplan.compare.records.FIELDS`, one row per run.

    Examples
    --------
    >>> text = csv_text([{"map": "m.yaml", "planner": "rrt", "status": "exact", "length": 2.5}])
    >>> text.splitlines()[0].split(",")[:4], text.splitlines()[1].split(",")[11]
    (['map', 'problem', 'planner', 'metric'], '2.5')
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(FIELDS)
    for rec in records:
        w.writerow([format_value(rec.get(f)) for f in FIELDS])
    return buf.getvalue()


def write_database(log_paths: str | Path | Sequence[str | Path], db_path: str | Path) -> Path:
    """Turn OMPL benchmark logs (one experiment each) into SQLite with OMPL's reader
    (``ompl_benchmark_statistics``), written to a temporary file and renamed.

    Raises
    ------
    NhplanError
        When OMPL's reader fails on the log (its message is included).

    Examples
    --------
    >>> import tempfile, sqlite3
    >>> from nhplan.compare.ompl_log import format_log
    >>> rec = {"map": "maps/maze.yaml", "problem": 0, "planner": "rrt", "metric": "se2",
    ...        "seed": 0, "time_limit": 1.0, "status": "exact", "exact": True, "length": 12.5}
    >>> with tempfile.TemporaryDirectory() as d:
    ...     _ = open(f"{d}/r.log", "w").write(format_log([rec]))
    ...     db = write_database(f"{d}/r.log", f"{d}/r.db")
    ...     sqlite3.connect(db).execute("SELECT solution_length FROM runs").fetchall()
    [(12.5,)]
    """
    db = Path(db_path)
    tmp = db.with_name(f".{db.name}.{os.getpid()}.tmp")
    tmp.unlink(missing_ok=True)
    logs = [str(log_paths)] if isinstance(log_paths, (str, Path)) else [str(p) for p in log_paths]
    proc = subprocess.run(
        [sys.executable, "-m", "ompl.ompl_benchmark_statistics", *logs, "-d", str(tmp)],
        capture_output=True, text=True, check=False,
    )
    if proc.returncode != 0 or not tmp.exists():
        tmp.unlink(missing_ok=True)
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise NhplanError(f"OMPL's benchmark reader failed on {', '.join(logs)}: {last}")
    os.replace(tmp, db)
    return db


def write_tables(records: Sequence[dict[str, Any]], out_dir: str | Path,
                 setup: str = "nhplan compare", database: bool = True) -> dict[str, Path]:
    """Write ``results.csv``, ``logs/<map>.log`` (one OMPL experiment per map and file),
    ``results.log`` (all of them one after the other) and (with ``database``) ``results.db``
    (OMPL's reader over the per-map logs).

    Examples
    --------
    >>> import tempfile
    >>> rec = {"map": "maps/maze.yaml", "problem": 0, "planner": "rrt", "metric": "se2",
    ...        "seed": 0, "time_limit": 1.0, "status": "timeout"}
    >>> with tempfile.TemporaryDirectory() as d:
    ...     sorted(write_tables([rec], d, database=False)), os.listdir(f"{d}/logs")
    (['csv', 'log'], ['maze.log'])
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    logs = format_logs(records, setup)
    (out / "logs").mkdir(exist_ok=True)
    per_map = [atomic_write_text(out / "logs" / f"{name}.log", text) for name, text in
               logs.items()]
    paths = {
        "csv": atomic_write_text(out / "results.csv", csv_text(records)),
        "log": atomic_write_text(out / "results.log", "".join(logs.values())),
    }
    if database:
        paths["db"] = write_database(per_map, out / "results.db")
    return paths
