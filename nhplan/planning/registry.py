"""Every planner by name, with the capabilities it declares and the settings it honours.

Plain data (no OMPL import), so the CLI can list planners without loading a backend.  A setting
of :class:`~nhplan.planning.PlannerConfig` that a planner does not honour, or a planner option
it does not know, raises :class:`~nhplan.errors.InputError` naming both: nothing is dropped in
silence.

Reproducibility: a seeded run of an anytime OMPL planner stops by a work budget (see
:mod:`nhplan.planning.ompl.geometric`); Hybrid A*'s phases are bounded by work.  Either repeats
exactly when ``stats["stopped_by"]`` is not ``"time"``.  PRM and PRM* are multi-threaded inside
OMPL and stop by the wall clock only, so their seeded runs are not guaranteed to repeat.
"""

from __future__ import annotations

import difflib
import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING

from nhplan.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from nhplan.planning.backend import Backend
    from nhplan.planning.problem import PlannerConfig

__all__ = [
    "ANYTIME_PLANNERS",
    "AUTO_PLANNERS",
    "DEFAULT_METRIC",
    "DEFAULT_PLANNER",
    "METRICS",
    "PLANNERS",
    "SPECS",
    "PlannerSpec",
    "check_config",
    "resolve",
]

#: Metric name -> one-line description.
METRICS: dict[str, str] = {
    "dubins": "Dubins curves: forward only, bounded curvature (the car's minimum turning radius)",
    "reeds_shepp": "Reeds-Shepp curves: forward and reverse with cusps, bounded curvature",
    "se2": "straight lines in (x, y, yaw), ignoring the car's constraints (lecture PRM baseline)",
}
DEFAULT_PLANNER = "auto"
DEFAULT_METRIC = "reeds_shepp"

#: What ``"auto"`` plans with, per metric.  For ``reeds_shepp`` the portfolio: Hybrid A* in the
#: calling process and AORRTC (then BIT*, RRT*) in forked children, one per further worker
#: (default: the cores, at most 4); for a car with trailers Hybrid A* in every worker, each
#: with its share of the searches; with one worker Hybrid A* alone (:func:`resolve`).  Hybrid
#: A* alone solves every TPCAP
#: case; the sampling member covers problems Hybrid A* misses within the limit (Bench-MR's
#: polygon worlds).  For ``dubins`` RRT* (AORRTC cannot use the asymmetric metric, and
#: RRT-Connect often fails to connect its two Dubins trees), for ``se2`` AORRTC (measured by
#: ``benchmarks/planning.py``).
AUTO_PLANNERS: dict[str, str] = {
    "reeds_shepp": "portfolio",
    "dubins": "rrtstar",
    "se2": "aorrtc",
}

_OMPL_SETTINGS = frozenset(
    {"metric", "resolution", "margin", "simplify", "max_checks", "motion_validation",
     "planner_options"}
)


@dataclass(frozen=True)
class PlannerSpec:
    """What a planner is and what it can do.

    Attributes
    ----------
    name, description
        The name users give and one line about it.
    family
        ``"ompl-geometric"``, ``"hybrid-astar"`` or ``"portfolio"`` (more to come: control,
        kinodynamic).
    kind
        ``"geometric"`` (steers with exact curves) or ``"kinodynamic"`` (integrates controls).
    metrics
        The metrics it plans with.
    anytime
        Keeps improving its path until the limit or its work budget.
    deterministic
        The same seed gives the same states (when ``stopped_by`` is not ``"time"``).
    symmetric_metric
        Needs ``d(a, b) == d(b, a)`` (bidirectional trees): refuses ``dubins``.
    vehicles
        Vehicle kinds it plans for: ``"car"`` (one body), ``"rigid"`` (several rigid bodies).
    settings
        :class:`~nhplan.planning.PlannerConfig` fields it honours beyond the universal ones.
    options
        ``planner_options`` names it knows (``None``: checked against the OMPL planner itself).
    backend
        ``"module:attribute"`` of the backend object, imported only when planning.
    isolated
        Runs in a forked child process (OMPL's RNG can be seeded only once per process).

    Examples
    --------
    >>> spec = SPECS["aorrtc"]
    >>> spec.family, spec.anytime, spec.symmetric_metric, "max_checks" in spec.settings
    ('ompl-geometric', True, True, True)
    """

    name: str
    description: str
    family: str
    kind: str
    metrics: tuple[str, ...]
    anytime: bool
    deterministic: bool
    symmetric_metric: bool
    vehicles: tuple[str, ...]
    settings: frozenset[str]
    options: frozenset[str] | None
    backend: str
    isolated: bool

    def load(self) -> Backend:
        """Import and return the backend object.

        Examples
        --------
        >>> type(SPECS["hybrid-astar"].load()).__name__
        'HybridAStar'
        """
        module, _, attr = self.backend.partition(":")
        backend: Backend = getattr(importlib.import_module(module), attr)
        return backend

    def capabilities(self) -> str:
        """One line of capabilities, as ``nhplan planners`` prints them.

        Examples
        --------
        >>> SPECS["rrtstar"].capabilities()
        'geometric; metrics dubins, reeds_shepp, se2; anytime; deterministic; vehicles car, rigid'
        """
        parts = [self.kind, "metrics " + ", ".join(self.metrics)]
        parts.append("anytime" if self.anytime else "first solution")
        parts.append("deterministic" if self.deterministic else "not deterministic")
        if self.symmetric_metric:
            parts.append("needs a symmetric metric")
        parts.append("vehicles " + ", ".join(self.vehicles))
        return "; ".join(parts)


def _ompl(name: str, description: str, *, anytime: bool = False,
          deterministic: bool = True, symmetric: bool = False) -> PlannerSpec:
    settings = _OMPL_SETTINGS | ({"improve_checks"} if anytime else frozenset())
    return PlannerSpec(
        name=name, description=description, family="ompl-geometric", kind="geometric",
        metrics=("reeds_shepp", "se2") if symmetric else ("dubins", "reeds_shepp", "se2"),
        anytime=anytime, deterministic=deterministic, symmetric_metric=symmetric,
        vehicles=("car", "rigid"), settings=frozenset(settings), options=None,
        backend="nhplan.planning.ompl.geometric:BACKEND", isolated=True,
    )


#: Every planner by name.
SPECS: dict[str, PlannerSpec] = {
    s.name: s
    for s in (
        _ompl("rrt", "RRT: one tree grown from the start towards random samples; not optimal"),
        _ompl("rrtconnect", "RRT-Connect: two trees that greedily connect; fastest first path"),
        _ompl("rrtstar", "RRT*: asymptotically optimal RRT that rewires its tree", anytime=True),
        _ompl("informed_rrtstar", "Informed RRT*: RRT* sampling only where a shorter path can "
              "lie", anytime=True),
        _ompl("prm", "PRM: multi-query roadmap of random samples; not optimal (wall clock only)",
              deterministic=False),
        _ompl("prmstar", "PRM*: PRM with the asymptotically optimal connection radius (wall "
              "clock only)", anytime=True, deterministic=False),
        _ompl("bitstar", "BIT*: batch-informed trees, anytime optimal search over sample "
              "batches", anytime=True),
        _ompl("fmt", "FMT*: fast marching tree over one fixed sample set, then stops"),
        _ompl("kpiece", "KPIECE: tree expanded through a grid projection; not optimal"),
        _ompl("aorrtc", "AORRTC: asymptotically optimal RRT-Connect: fast first path, then "
              "anytime shortening", anytime=True, symmetric=True),
        PlannerSpec(
            name="hybrid-astar",
            description="Hybrid A*: lattice search with RS analytic expansion and an "
            "obstacle-aware heuristic, then RS shortcuts; made for parking",
            family="hybrid-astar", kind="geometric", metrics=("reeds_shepp",), anytime=True,
            deterministic=True, symmetric_metric=False,
            vehicles=("car", "rigid", "articulated"),
            settings=frozenset({"metric", "resolution", "margin", "simplify",
                                "planner_options"}),
            options=frozenset({
                "check_step", "fine_check_step", "polish_tries", "final_polish_tries",
                "max_expansions", "weight", "xy_resolution", "yaw_bins", "portfolio",
                "hitch_resolution", "articulated_portfolio", "articulated_share",
                "retries", "graph_checks", "final_graph_checks", "graph_spacing", "cusp_cost",
                "perturb_tries", "final_perturb_tries",
            }),
            backend="nhplan.planning.hybrid.solver:BACKEND", isolated=False,
        ),
        PlannerSpec(
            name="portfolio",
            description="several planners at once, one process each (Hybrid A*, AORRTC, BIT*, "
            "RRT* for reeds_shepp; `workers` of them); the first or the shortest path wins",
            family="portfolio", kind="geometric", metrics=("dubins", "reeds_shepp", "se2"),
            anytime=True, deterministic=True, symmetric_metric=False,
            vehicles=("car", "rigid", "articulated"),
            settings=frozenset({"metric", "resolution", "margin", "simplify", "workers",
                                "planner_options"}),
            options=frozenset({"members", "stop"}),
            backend="nhplan.planning.portfolio:BACKEND", isolated=False,
        ),
    )
}

_KINO_SETTINGS = frozenset({
    "metric", "resolution", "margin", "planner_options", "dynamics", "integrator",
    "propagation_step", "control_duration", "control_samples", "tree_metric",
})
_MODEL_OPTIONS = frozenset({"v_max", "max_accel", "max_steer_rate", "goal_speed"})


def _control(name: str, description: str) -> PlannerSpec:
    return PlannerSpec(
        name=name, description=description, family="ompl-control", kind="kinodynamic",
        metrics=("reeds_shepp", "dubins"), anytime=False, deterministic=True,
        symmetric_metric=False, vehicles=("car",),
        # OMPL 2.0.1 cannot build a SimpleDirectedControlSampler (k controls per extension)
        # from Python, so control_samples is refused rather than ignored.
        settings=_KINO_SETTINGS - {"control_samples"},
        options=_MODEL_OPTIONS | {"goal_bias"},
        backend="nhplan.planning.ompl.control:BACKEND", isolated=True,
    )


def _curve_rrt(name: str, metric: str, description: str) -> PlannerSpec:
    return PlannerSpec(
        name=name, description=description, family="curve-rrt", kind="geometric",
        metrics=(metric,), anytime=False, deterministic=True, symmetric_metric=False,
        vehicles=("car", "rigid"), settings=frozenset({"metric", "resolution", "margin",
                                                       "planner_options"}),
        options=frozenset({"range", "goal_bias", "max_iterations"}),
        backend="nhplan.planning.kinodynamic.curve_rrt:BACKEND", isolated=False,
    )


SPECS.update({
    s.name: s
    for s in (
        _control("control-rrt", "OMPL's control RRT: one random control integrated from the "
                 "nearest node per extension, goal region; not optimal"),
        _control("control-est", "OMPL's control EST: expands sparse regions of its tree of "
                 "integrated controls"),
        _control("control-kpiece", "OMPL's control KPIECE: expands the tree's exterior cells of "
                 "a grid projection"),
        PlannerSpec(
            name="control-sst",
            description="nhplan's SST: best-near selection and witness pruning over batched "
            "propagation; anytime, asymptotically near-optimal",
            family="kinodynamic", kind="kinodynamic", metrics=("reeds_shepp", "dubins"),
            anytime=True, deterministic=True, symmetric_metric=False,
            vehicles=("car", "articulated"), settings=_KINO_SETTINGS,
            options=_MODEL_OPTIONS | {"delta_bn", "delta_s", "goal_bias", "batch",
                                      "max_iterations", "improve_iterations", "shoot_radius",
                                      "steer_fraction", "steer_reach", "polish_links",
                                      "guide_bias"},
            backend="nhplan.planning.kinodynamic.sst:BACKEND", isolated=False,
        ),
        _curve_rrt("dubins-rrt", "dubins", "RRT extending along exact Dubins curves for a "
                   "bounded length, exact connection to the goal"),
        _curve_rrt("rs-rrt", "reeds_shepp", "RRT extending along exact Reeds-Shepp curves for "
                   "a bounded length, exact connection to the goal"),
    )
})

#: Planner name -> one-line description (``auto`` first).
PLANNERS: dict[str, str] = {
    "auto": "the default: " + ", ".join(f"{p} for {m}" for m, p in AUTO_PLANNERS.items())
    + " (Hybrid A* alone with one worker; for trailers Hybrid A* searches share the workers)",
    **{name: spec.description for name, spec in SPECS.items()},
}

#: Planners that keep improving a solution until the time limit or work budget ends.
ANYTIME_PLANNERS: frozenset[str] = frozenset(n for n, s in SPECS.items() if s.anytime)


def _canonical(name: str) -> str:
    return name.strip().lower().replace("-", "_")


def _lookup(name: str, known: dict[str, str], field: str) -> str:
    """``name`` as registered, accepting case and ``-``/``_`` variants; else a suggestion."""
    if not isinstance(name, str):
        raise InputError(f"must be a name, got {name!r}", field=field)
    wanted = _canonical(name)
    for k in known:
        if _canonical(k) == wanted:
            return k
    close = difflib.get_close_matches(wanted, [_canonical(k) for k in known], n=1, cutoff=0.6)
    hint = ""
    if close:
        match = next(k for k in known if _canonical(k) == close[0])
        hint = f"; did you mean '{match}'?"
    raise InputError(f"unknown name '{name}'{hint} (known: {', '.join(known)})", field=field)


def resolve(planner: str, metric: str | None, *, vehicle_kind: str | None = None,
            workers: int | None = None) -> tuple[PlannerSpec, str]:
    """The planner spec and metric a request names (``auto`` resolved per metric).

    ``auto`` names the portfolio for ``reeds_shepp``, except with one worker (``workers``, or
    :func:`~nhplan.planning.portfolio.default_workers` when None) or for a ``vehicle_kind``
    the portfolio does not plan for: then its first member (Hybrid A*) alone.

    Examples
    --------
    >>> spec, metric = resolve("AUTO", None, workers=2)
    >>> spec.name, metric
    ('portfolio', 'reeds_shepp')
    >>> resolve("auto", None, workers=1)[0].name
    'hybrid-astar'
    >>> resolve("auto", None, vehicle_kind="articulated", workers=2)[0].name
    'portfolio'
    >>> resolve("hybrid_astar", "reeds_shepp")[0].name
    'hybrid-astar'
    """
    m = _lookup(metric, METRICS, "metric") if metric is not None else None
    name = _lookup(planner, PLANNERS, "planner")
    if name == "auto":
        name = AUTO_PLANNERS[m or DEFAULT_METRIC]
        if SPECS[name].family == "portfolio":
            from nhplan.planning.portfolio import MEMBERS, default_workers

            n = default_workers() if workers is None else int(workers)
            if n <= 1 or (vehicle_kind is not None and vehicle_kind not in SPECS[name].vehicles):
                name = MEMBERS[m or DEFAULT_METRIC][0]
    spec = SPECS[name]
    if m is None:
        m = DEFAULT_METRIC if DEFAULT_METRIC in spec.metrics else spec.metrics[0]
    if m not in spec.metrics:
        why = " (it needs a symmetric metric)" if spec.symmetric_metric and m == "dubins" else ""
        raise InputError(
            f"{spec.name} does not plan with {m}{why}; it takes {', '.join(spec.metrics)}",
            field="metric",
        )
    return spec, m


def check_config(spec: PlannerSpec, config: PlannerConfig) -> None:
    """Refuse every setting and planner option ``spec`` does not honour (one clear error).

    Examples
    --------
    >>> from nhplan.planning.problem import PlannerConfig
    >>> check_config(SPECS["hybrid-astar"], PlannerConfig(max_checks=10))
    Traceback (most recent call last):
    ...
    nhplan.errors.InputError: field 'max_checks': hybrid-astar does not honour max_checks ...
    """
    from nhplan.planning.problem import UNIVERSAL_SETTINGS

    for name in config.given():
        if name in UNIVERSAL_SETTINGS or name in spec.settings:
            continue
        honoured = sorted(spec.settings - {"planner_options"})
        raise InputError(
            f"{spec.name} does not honour {name} (it honours {', '.join(honoured)})", field=name
        )
    if spec.options is not None:
        for key in config.planner_options:
            if key not in spec.options:
                raise InputError(
                    f"{spec.name} has no option '{key}' (known: {', '.join(sorted(spec.options))})",
                    field=f"planner_options.{key}",
                )
