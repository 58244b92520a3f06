"""``compare()``: the library call behind ``nhplan compare``.

It expands maps, scenario files and TPCAP case folders into problems, pairs every planner with
every requested metric it plans with (``"prm:se2"`` pairs one planner with one metric), runs
every (problem, planner, metric, seed) in its own process (:mod:`nhplan.compare.runner`), and
writes ``results.csv``, ``results.log``, ``results.db``, ``report.html`` and ``report.md``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nhplan.compare.records import RunSpec
from nhplan.compare.runner import KILL_AFTER, Progress, run_specs
from nhplan.errors import InputError

__all__ = ["Comparison", "build_specs", "compare", "expand_maps", "parse_problems"]

_MAP_SUFFIXES = (".yaml", ".yml", ".map", ".scen", ".csv", ".pgm", ".png")


@dataclass(frozen=True)
class Comparison:
    """What :func:`compare` did: its records (one per run, in run order) and its files.

    Examples
    --------
    >>> c = Comparison(records=[{"status": "exact"}, {"status": "crash"}], files={})
    >>> c.counts
    {'exact': 1, 'crash': 1}
    """

    records: list[dict[str, Any]]
    files: dict[str, Path]

    @property
    def counts(self) -> dict[str, int]:
        """Runs per status.

        Examples
        --------
        >>> Comparison([{"status": "timeout"}], {}).counts
        {'timeout': 1}
        """
        out: dict[str, int] = {}
        for r in self.records:
            out[r["status"]] = out.get(r["status"], 0) + 1
        return out


def parse_problems(text: str | None) -> list[int] | None:
    """``"0:50"`` (a range, end excluded), ``"3"`` or ``"1,4,7"`` as problem indices.

    Examples
    --------
    >>> parse_problems("0:3"), parse_problems("2,5"), parse_problems(None)
    ([0, 1, 2], [2, 5], None)
    """
    if text is None:
        return None
    out: list[int] = []
    try:
        for part in str(text).split(","):
            if ":" in part:
                a, b = part.split(":", 1)
                out.extend(range(int(a or 0), int(b)))
            else:
                out.append(int(part))
    except ValueError:
        raise InputError(f"must be like 0:50 or 1,4,7, got {text!r}", field="problems") from None
    if not out or min(out) < 0:
        raise InputError(f"must name problems 0 or above, got {text!r}", field="problems")
    return out


def expand_maps(maps: Sequence[str | Path]) -> list[str]:
    """Map files as given; a folder (e.g. TPCAP cases) stands for its map files, sorted.

    Examples
    --------
    >>> expand_maps(["data/scenarios/tpcap"])[:2]
    ['data/scenarios/tpcap/Case1.csv', 'data/scenarios/tpcap/Case2.csv']
    """
    import re

    def natural(p: Path) -> list[Any]:
        return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", p.name)]

    out: list[str] = []
    for m in maps:
        p = Path(m)
        if p.is_dir():
            files = sorted((f for f in p.iterdir() if f.suffix.lower() in _MAP_SUFFIXES),
                           key=natural)
            if not files:
                raise InputError("folder holds no map files", source=str(p))
            out.extend(str(f) for f in files)
        else:
            out.append(str(m))
    return out


def _pairs(planners: Sequence[str], metrics: Sequence[str] | None) -> list[tuple[str, str]]:
    from nhplan.planning.registry import resolve

    pairs: list[tuple[str, str]] = []
    for item in planners:
        name, _, fixed = str(item).partition(":")
        if fixed:
            spec, metric = resolve(name, fixed)
            pairs.append((name, metric))
            continue
        if metrics is None:
            spec, metric = resolve(name, None)
            pairs.append((name, metric))
            continue
        spec, _ = resolve(name, None)
        chosen = [m for m in metrics if resolve("rrt", m)[1] in spec.metrics]
        if not chosen:
            raise InputError(f"{spec.name} plans with none of {', '.join(metrics)} (it takes "
                             f"{', '.join(spec.metrics)})", field="metrics")
        pairs.extend((name, resolve(name, m)[1]) for m in chosen)
    seen: set[tuple[str, str]] = set()
    return [p for p in pairs if not (p in seen or seen.add(p))]  # type: ignore[func-returns-value]


def build_specs(
    maps: Sequence[str | Path],
    planners: Sequence[str],
    metrics: Sequence[str] | None = None,
    *,
    runs: int = 10,
    time_limit: float = 1.0,
    vehicle: str | None = None,
    scen: str | Path | None = None,
    problems: str | Sequence[int] | None = None,
    cell_size: float | None = None,
) -> list[RunSpec]:
    """The runs of a comparison: problems x (planner, metric) x seeds ``0 .. runs-1``.

    Examples
    --------
    >>> specs = build_specs(["maps/maze.yaml"], ["rrtstar", "prm:se2"], ["reeds_shepp"], runs=2)
    >>> [(s.planner, s.metric, s.seed) for s in specs]  # doctest: +NORMALIZE_WHITESPACE
    [('rrtstar', 'reeds_shepp', 0), ('rrtstar', 'reeds_shepp', 1),
     ('prm', 'se2', 0), ('prm', 'se2', 1)]
    """
    if runs < 1:
        raise InputError(f"must be at least 1, got {runs}", field="runs")
    if not time_limit > 0:
        raise InputError(f"must be > 0, got {time_limit}", field="time")
    pairs = _pairs(planners, metrics)
    indices = parse_problems(problems) if isinstance(problems, str) or problems is None \
        else [int(i) for i in problems]
    problem_list: list[tuple[str, int]] = [(m, 0) for m in expand_maps(maps)]
    if scen is not None:
        problem_list += [(str(scen), i) for i in (indices or [0])]
    elif indices is not None:
        problem_list = [(m, i) for m, _ in problem_list for i in indices]
    if not problem_list:
        raise InputError("no map or scenario given", field="maps")
    return [
        RunSpec(m, i, planner, metric, seed, float(time_limit), vehicle, cell_size)
        for m, i in problem_list
        for planner, metric in pairs
        for seed in range(runs)
    ]


def _output_folder(out: str | Path) -> Path:
    """``out`` created if need be, refused (before any run) when it cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     _output_folder(pathlib.Path(d, "a", "b")).is_dir()
    True
    """
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot create the output folder: {err.strerror or err}",
                         source=str(folder), field="out") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError("cannot write: the output folder is not writable",
                         source=str(folder), field="out")
    return folder


def compare(
    maps: Sequence[str | Path],
    planners: Sequence[str],
    metrics: Sequence[str] | None = None,
    *,
    out: str | Path,
    runs: int = 10,
    time_limit: float = 1.0,
    vehicle: str | None = None,
    workers: int = 1,
    executor: str = "local",
    scheduler: str | None = None,
    scen: str | Path | None = None,
    problems: str | Sequence[int] | None = None,
    cell_size: float | None = None,
    kill_after: float = KILL_AFTER,
    progress: Progress | None = None,
    report: bool = True,
    setup: str | None = None,
) -> Comparison:
    """Compare planners on maps: run everything, write the tables and the report into ``out``.

    Rerunning with the same ``out`` skips the runs already recorded there.

    Parameters
    ----------
    maps
        Map files, scenario files or folders of them (TPCAP cases).
    planners
        Planner names; ``"name:metric"`` pairs a planner with one metric.
    metrics
        Metrics to plan with; each planner gets those it supports (``None``: its default).
    out
        Output folder (created).
    runs
        Seeds ``0 .. runs-1`` per (problem, planner, metric).
    time_limit
        Seconds per run.
    vehicle
        Preset name or vehicle file (default: each map's own vehicle, else ``car``).
    workers, executor, scheduler
        Runs at once; ``"local"`` or ``"dask"``; a Dask scheduler address.
    scen, problems
        A MovingAI ``.scen`` file and the problem indices to take from it (``"0:50"``).
    cell_size
        Metres per cell of MovingAI grids and bare images.
    kill_after
        Seconds past the time limit before a run's process is killed (status ``timeout``).
    progress
        ``progress(done, total, failures, record)`` after every run.
    report
        Also write ``report.html`` and ``report.md``.
    setup
        The text recorded in the log's setup block and the report (default: a summary).

    Returns
    -------
    Comparison
        The records and the files written.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     c = compare(["maps/open_field.yaml"], ["hybrid-astar"], out=d, runs=1,
    ...                 time_limit=1.0, report=False)
    ...     c.counts, sorted(c.files)
    ({'exact': 1}, ['csv', 'db', 'log'])
    """
    from nhplan.compare.store import write_tables

    specs = build_specs(maps, planners, metrics, runs=runs, time_limit=time_limit,
                        vehicle=vehicle, scen=scen, problems=problems, cell_size=cell_size)
    outdir = _output_folder(out)
    records = run_specs(specs, outdir, workers=workers, executor=executor, scheduler=scheduler,
                        kill_after=kill_after, progress=progress)
    text = setup or (f"planners {', '.join(planners)}; metrics "
                     f"{', '.join(metrics) if metrics else 'default'}; {runs} runs; "
                     f"{time_limit:g} s; vehicle {vehicle or 'per map'}")
    files = write_tables(records, outdir, setup=text)
    if report:
        from nhplan.compare.report import build_report

        files.update(build_report(records, outdir, setup=text))
    return Comparison(records=records, files=files)
