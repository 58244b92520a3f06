"""``nhplan compare MAP... --planners ... --out DIR``: a planner comparison report.

Every (problem, planner, metric, seed) runs in its own process; a progress bar (done/total,
failures, ETA) is shown on stderr when it is a terminal, unless ``-q``.  Rerunning with the
same ``--out`` skips the runs already recorded.  Exit status 0 when every run ended without a
crash or error, 1 otherwise (the files are written either way), 2 for bad input.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from nhplan_cli.common import positive_float

__all__ = ["add_parser", "run"]

HELP = "compare planners on maps: OMPL benchmark log, SQLite, CSV and an HTML/Markdown report"


def _names(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("compare", help=HELP, description=HELP + ".")
    p.add_argument("maps", nargs="*", metavar="MAP", help="map or scenario files, or folders "
                   "of them (TPCAP cases)")
    p.add_argument("--planners", required=True, type=_names, metavar="A,B,...",
                   help="planner names; NAME:METRIC pairs one planner with one metric")
    p.add_argument("--metrics", type=_names, metavar="M,...",
                   help="reeds_shepp, dubins, se2 (each planner gets those it supports)")
    p.add_argument("--vehicle", metavar="NAME|FILE", help="preset name or vehicle YAML file")
    p.add_argument("--runs", type=_positive_int, default=10, metavar="N",
                   help="seeds 0..N-1 per problem and planner (default 10)")
    p.add_argument("--time", type=positive_float, default=1.0, metavar="S",
                   help="time limit per run in seconds (default 1)")
    p.add_argument("--workers", type=_positive_int, default=1, metavar="K",
                   help="runs at once (default 1)")
    p.add_argument("--executor", choices=("local", "dask"), default="local",
                   help="local processes (default) or a dask.distributed cluster")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler (default: a "
                   "LocalCluster on this machine)")
    p.add_argument("--scen", metavar="FILE", help="MovingAI .scen file to take problems from")
    p.add_argument("--problems", metavar="A:B", help="problem indices, e.g. 0:50 or 1,4,7")
    p.add_argument("--cell-size", type=positive_float, metavar="M", help="metres per cell")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(run=run)


class _Bar:
    """A rich progress bar on stderr: done/total, failures, ETA."""

    def __init__(self) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.progress = Progress(
            TextColumn("compare"), BarColumn(), MofNCompleteColumn(),
            TextColumn("[red]{task.fields[failures]} failed"), TimeElapsedColumn(),
            TextColumn("ETA"), TimeRemainingColumn(),
            console=Console(file=sys.stderr), transient=False,
        )
        self.task: Any = None

    def __enter__(self) -> _Bar:
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def __call__(self, done: int, total: int, failures: int, record: dict[str, Any]) -> None:
        if self.task is None:
            self.task = self.progress.add_task("runs", total=total, failures=0)
        self.progress.update(self.task, completed=done, failures=failures)


def run(args: argparse.Namespace) -> int:
    from contextlib import nullcontext

    from nhplan.compare import compare
    from nhplan.errors import InputError

    if not args.maps and not args.scen:
        raise InputError("give at least one MAP or --scen FILE", field="maps")
    bar = _Bar() if (not args.quiet and sys.stderr.isatty()) else None
    setup = "nhplan compare " + " ".join(sys.argv[2:]) if len(sys.argv) > 2 else None
    with bar if bar is not None else nullcontext():
        result = compare(
            args.maps, args.planners, args.metrics, out=args.out, runs=args.runs,
            time_limit=args.time, vehicle=args.vehicle, workers=args.workers,
            executor=args.executor, scheduler=args.scheduler, scen=args.scen,
            problems=args.problems, cell_size=args.cell_size, progress=bar, setup=setup,
        )
    counts = result.counts
    if not args.quiet:
        summary = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        print(f"{len(result.records)} runs ({summary}); wrote {args.out}/report.html, "
              "report.md, results.csv, results.log, results.db")
    return 1 if counts.get("crash") or counts.get("error") else 0
