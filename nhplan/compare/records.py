"""What one comparison run is (:class:`RunSpec`) and what it measured (a record dict).

A run is one (problem, planner, metric, seed) with a time limit and a vehicle.  Its record is a
plain JSON dict with the fields of :data:`FIELDS` (the CSV columns, in order) plus ``path``
(a thinned copy of the states, gears and the states the verifier flagged, for the report's
pictures) and ``violations`` (count per kind).  Records are written atomically, one file per
run under ``DIR/runs/``, so an interrupted comparison leaves only whole records behind and a
rerun skips them.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from nhplan.render.files import atomic_write_text
from nhplan.verify import VIOLATION_NAMES

__all__ = [
    "FIELDS",
    "STATUSES",
    "TIMING_FIELDS",
    "RunSpec",
    "load_record",
    "record_path",
    "save_record",
]

#: Every status a run can end with: the planner's own, plus ``crash`` (the run's process died).
STATUSES: tuple[str, ...] = (
    "exact",
    "approximate",
    "timeout",
    "no_solution",
    "invalid_start",
    "invalid_goal",
    "error",
    "crash",
)

#: The CSV columns, in order (``violation_<kind>`` for every verifier kind).
FIELDS: tuple[str, ...] = (
    "map",
    "problem",
    "planner",
    "metric",
    "seed",
    "time_limit",
    "status",
    "exact",
    "planning_time",
    "first_solution_time",
    "wall_time",
    "length",
    "max_curvature",
    "normalized_curvature",
    "angle_over_length",
    "smoothness",
    "min_clearance",
    "mean_clearance",
    "cusps",
    "feasible",
    *(f"violation_{k}" for k in VIOLATION_NAMES),
    "tree_vertices",
    "checker_calls",
    "stopped_by",
    "error",
)

#: Columns that measure time: they differ between two runs of the same seed.
TIMING_FIELDS: frozenset[str] = frozenset({"planning_time", "first_solution_time", "wall_time"})


@dataclass(frozen=True)
class RunSpec:
    """One run of a comparison: a problem, a planner, a metric and a seed.

    Attributes
    ----------
    map
        The map or scenario file, as given.
    problem
        The problem index in that file (0 for a map with one start and goal).
    planner, metric
        The planner name and metric (as :func:`nhplan.planning.registry.resolve` accepts).
    seed
        The run's seed.
    time_limit
        Seconds of planning.
    vehicle
        A preset name or vehicle file; ``None`` uses the map's own vehicle (else ``car``).
    cell_size
        Metres per cell for MovingAI grids and bare images (``None``: the reader's default).

    Examples
    --------
    >>> spec = RunSpec("maps/maze.yaml", 0, "rrtstar", "dubins", 3, 0.5)
    >>> spec.label
    'maze-p0-rrtstar-dubins-s3'
    >>> len(spec.key)
    10
    """

    map: str
    problem: int
    planner: str
    metric: str
    seed: int
    time_limit: float
    vehicle: str | None = None
    cell_size: float | None = None

    @property
    def label(self) -> str:
        """A readable name: map stem, problem, planner, metric and seed.

        Examples
        --------
        >>> RunSpec("maps/maze.yaml", 2, "prm", "se2", 0, 1.0).label
        'maze-p2-prm-se2-s0'
        """
        return f"{Path(self.map).stem}-p{self.problem}-{self.planner}-{self.metric}-s{self.seed}"

    @property
    def key(self) -> str:
        """A short hash of every field: a record is reused only for the very same run.

        Examples
        --------
        >>> a = RunSpec("maps/maze.yaml", 0, "rrt", "se2", 0, 1.0)
        >>> b = RunSpec("maps/maze.yaml", 0, "rrt", "se2", 0, 2.0)
        >>> a.key != b.key
        True
        """
        text = json.dumps(asdict(self), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:10]

    def to_dict(self) -> dict[str, Any]:
        """The fields as a dict (what a record stores under ``"spec"``).

        Examples
        --------
        >>> RunSpec("m.yaml", 0, "rrt", "se2", 1, 0.5).to_dict()["planner"]
        'rrt'
        """
        return asdict(self)


def record_path(out_dir: str | Path, spec: RunSpec) -> Path:
    """Where the record of ``spec`` lives under ``out_dir``.

    Examples
    --------
    >>> record_path("out", RunSpec("maps/maze.yaml", 0, "rrt", "se2", 0, 1.0)).parent.name
    'runs'
    """
    return Path(out_dir) / "runs" / f"{spec.label}-{spec.key}.json"


def _clean(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value


def save_record(out_dir: str | Path, spec: RunSpec, record: dict[str, Any]) -> Path:
    """Write ``record`` atomically (temporary file, then rename) and return its path.

    Non-finite floats are stored as ``null``.

    Examples
    --------
    >>> import tempfile
    >>> spec = RunSpec("maps/maze.yaml", 0, "rrt", "se2", 0, 1.0)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = save_record(d, spec, {"status": "timeout", "length": float("inf")})
    ...     load_record(p)["length"] is None
    True
    """
    path = record_path(out_dir, spec)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = {**_clean(record), "spec": spec.to_dict(), "key": spec.key}
    atomic_write_text(path, json.dumps(data, sort_keys=True, allow_nan=False) + "\n")
    return path


def load_record(path: str | Path) -> dict[str, Any] | None:
    """The record in ``path``, or ``None`` when it is missing or not a whole record.

    Examples
    --------
    >>> load_record("no/such/record.json") is None
    True
    """
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and "status" in data else None
