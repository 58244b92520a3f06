"""The ``portfolio`` planner: several planners run at once, one forked process each.

For each metric, :data:`MEMBERS` lists the planners in order of preference (Hybrid A* first
for Reeds-Shepp curves, then AORRTC, BIT* and RRT*); a run with ``workers`` N starts the first
N of them at the same moment: a first member that needs no isolation (Hybrid A*) in the
calling process, started right after the other members are forked (so no fork waits for its
search and its first solution), every other member in its own child process forked from the
caller (the children inherit the collision checkers the :class:`~nhplan.Planner` built, as in
:mod:`nhplan.planning.isolation`, and OMPL members seed OMPL's RNG in their child).  With one
worker the first member runs alone, as a single planner would.  This is what ``auto`` plans
with for Reeds-Shepp curves.  In ``"first"`` mode the member in this process cannot be
interrupted: a child's earlier first path is returned once it ends.

A car with trailers has one planner here, Hybrid A*, which runs a sequence of searches (a
greedy one for a fast first path, then finer ones).  The portfolio deals that sequence out
(``hybrid-astar[k/n]`` runs the k-th search of every n): with two workers the second search
starts at once on the second core instead of after the first (maps/tug_yard.yaml: the search
that finds its 40.1 m path starts at 0 s, not after the one that finds 53.9 m).

How it stops (``planner_options["stop"]``):

* ``"best"`` (the default): every member keeps improving until the time limit or its own work
  budget; the shortest exact path that :func:`nhplan.verify` accepts wins (ties: the member
  listed first).
* ``"first"`` (the default when ``simplify=False``): members look for a first path only
  (Hybrid A* without improvement, anytime OMPL planners with ``improve_checks=0``); without a
  seed the first exact path to arrive is returned and the other members are killed at once.

Every member runs at the caller's priority.  Members after the first used to run niced (+5),
to keep the preferred member fast on a machine busier than its cores; but there the niced
member starved exactly where it is needed.  With two busy processes beside it on 2 cores and
3 s limits: on Bench-MR's ``warehouse`` (seed 1; Hybrid A* alone ends ``timeout``, AORRTC
alone solves it) ``auto`` solved 0 of 3 runs niced and 3 of 3 without; on ``warehouse2``
(seed 2; Hybrid A* alone needs 2.2 s at that load) 3 of 3 niced and 2 of 3 without; the median
first solution over TPCAP 1-12 went from 0.083 to 0.091 s.  With idle cores nothing changes.

A member that proves no path exists (Hybrid A*: the goal is unreachable in its obstacle-aware
2D distance field) ends the run at once with status ``no_solution``.

Repeatability.  A seeded run gives every member the run's seed; members stop by their own work
budgets (Hybrid A*'s phases, the OMPL work budget), and the portfolio waits for all of them and
picks by length and member order, never by arrival: the same seed and worker count give the
same states whenever no member was stopped by the clock (``stats["stopped_by"]`` is not
``"time"``).  This holds for ``"first"`` too (a seeded first-solution run returns the shortest
first path once every member has its own), so a seeded ``"first"`` run waits for the slowest
member.

``stats`` of the result are those of the member whose path was returned, plus ``members`` (one
entry per member: planner, status, length, first-solution time from the start of the portfolio,
planning time, stopped_by), ``first_member`` (who found the first exact path), ``returned_member``
and ``workers``.
"""

from __future__ import annotations

import contextlib
import gc
import math
import multiprocessing as mp
import os
import select
import signal
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from nhplan.errors import InputError
from nhplan.planning.backend import Backend, CheckerSource, Outcome
from nhplan.planning.isolation import _child, decode, run_isolated
from nhplan.planning.problem import PlannerConfig, Problem, goal_state, start_state
from nhplan.trajectory import Trajectory
from nhplan.vehicles import CarWithTrailers, VehicleModel

__all__ = ["BACKEND", "DEFAULT_RESOLUTION", "MAX_WORKERS", "MEMBERS", "Portfolio",
           "default_workers", "members_for"]

#: Planners of the portfolio per metric, in order of preference (``workers`` N runs the first N).
#: For Reeds-Shepp AORRTC comes second: on TPCAP it solved 33/36 runs to BIT*'s 30/36, and on
#: Bench-MR's polygon worlds it solved every run that the portfolio with BIT* missed.
MEMBERS: dict[str, tuple[str, ...]] = {
    "reeds_shepp": ("hybrid-astar", "aorrtc", "bitstar", "rrtstar"),
    "dubins": ("rrtstar", "bitstar", "informed_rrtstar", "rrtconnect"),
    "se2": ("aorrtc", "bitstar", "rrtstar", "rrtconnect"),
}

#: Most members run at once by default.
MAX_WORKERS = 4

#: Check step (m) the :class:`~nhplan.Planner` halves when an end lies closer to an obstacle
#: than the first member's check margin (Hybrid A*'s fine step: the finest of the members).
DEFAULT_RESOLUTION = 0.02

_STOPS = ("best", "first")
_MIN_RESOLUTION = 1e-3


def default_workers() -> int:
    """The cores this process may use, at most :data:`MAX_WORKERS`.

    Examples
    --------
    >>> 1 <= default_workers() <= MAX_WORKERS
    True
    """
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(MAX_WORKERS, cores))


def members_for(config: PlannerConfig, vehicle: VehicleModel | None = None) -> tuple[str, ...]:
    """The planners a portfolio run with ``config`` starts.

    ``planner_options["members"]`` replaces :data:`MEMBERS` for the metric; ``workers``
    (default :func:`default_workers`) takes the first ones.  For a car with trailers every
    member is Hybrid A* (the sampling members plan cars only), each running its share of the
    articulated searches (:func:`~nhplan.planning.hybrid.articulated_solver.search_count`):
    as many members as workers, at most one per search.

    Examples
    --------
    >>> members_for(PlannerConfig(metric="reeds_shepp", workers=2))
    ('hybrid-astar', 'aorrtc')
    >>> members_for(PlannerConfig(metric="se2", workers=1))
    ('aorrtc',)
    >>> from nhplan.vehicles import vehicle
    >>> members_for(PlannerConfig(workers=4), vehicle("truck-trailer"))
    ('hybrid-astar', 'hybrid-astar', 'hybrid-astar')
    """
    from nhplan.planning.registry import SPECS

    workers = config.workers if config.workers is not None else default_workers()
    if isinstance(vehicle, CarWithTrailers):
        from nhplan.planning.hybrid.articulated_solver import search_count

        if "members" in config.planner_options:
            raise InputError("a car with trailers is planned by Hybrid A* in every member; "
                             "members names the planners of a car",
                             field="planner_options.members")
        return ("hybrid-astar",) * max(1, min(int(workers), search_count(config, vehicle)))
    metric = config.metric or "reeds_shepp"
    names = config.planner_options.get("members", MEMBERS[metric])
    if isinstance(names, str) or not isinstance(names, (tuple, list)) or not names:
        raise InputError("must be a non-empty list of planner names",
                         field="planner_options.members")
    for name in names:
        if name not in SPECS or SPECS[name].family == "portfolio":
            raise InputError(f"unknown member planner {name!r}", field="planner_options.members")
        if metric not in SPECS[name].metrics:
            raise InputError(f"{name} does not plan with {metric}",
                             field="planner_options.members")
    return tuple(names)[: max(1, int(workers))]


def _can_fork() -> bool:
    """Whether members can run in forked children here (not inside a daemonic process, which
    may not have children, nor where ``fork`` does not exist)."""
    return not mp.current_process().daemon and hasattr(os, "fork")


def _stop(config: PlannerConfig) -> str:
    stop = config.planner_options.get("stop", "first" if config.simplify is False else "best")
    if stop not in _STOPS:
        raise InputError(f"must be 'best' or 'first', got {stop!r}",
                         field="planner_options.stop")
    return str(stop)


class _Member:
    def __init__(self, name: str, backend: Backend, config: PlannerConfig, isolated: bool):
        self.name = name
        self.backend = backend
        self.config = config
        self.isolated = isolated


class Portfolio:
    """Several planners at once in forked processes; the first or the shortest path wins.

    Examples
    --------
    >>> import nhplan
    >>> world = nhplan.load_world("maps/open_field.yaml")
    >>> r = nhplan.plan(world, planner="portfolio", seed=1, workers=2, simplify=False,
    ...                 time_limit=20)
    >>> r.planner, [m["planner"] for m in r.stats["members"]], r.feasible
    ('portfolio', ['hybrid-astar', 'aorrtc'], True)
    """

    def _members(self, config: PlannerConfig, vehicle: VehicleModel) -> list[_Member]:
        from nhplan.planning.registry import SPECS

        stop = _stop(config)
        out = []
        names = members_for(config, vehicle)
        if not _can_fork():  # the first member alone (for a car with trailers: all its searches)
            names = names[:1]
        shared = isinstance(vehicle, CarWithTrailers) and len(names) > 1
        for k, name in enumerate(names):
            spec = SPECS[name]
            options = {"articulated_share": (k, len(names))} if shared else {}
            mc = replace(config, planner=name, workers=None, planner_options=options)
            if shared:
                name = f"{name}[{k + 1}/{len(names)}]"
            if stop == "first":
                if spec.family == "hybrid-astar":
                    mc = replace(mc, simplify=False)
                elif spec.anytime:
                    mc = replace(mc, improve_checks=0)
            out.append(_Member(name, spec.load(), mc, spec.isolated))
        return out

    def margins(self, vehicle: VehicleModel, config: PlannerConfig) -> tuple[float, ...]:
        """The first member's margins (start and goal must clear its first one), then those of
        the other members (built before forking, so every child inherits its checkers).

        Examples
        --------
        >>> from nhplan.vehicles import vehicle
        >>> m = BACKEND.margins(vehicle("tpcap"), PlannerConfig(metric="reeds_shepp", workers=2))
        >>> len(m), m[0] < m[1]  # Hybrid A*'s fine and coarse margins, then AORRTC's
        (3, True)
        """
        margins: list[float] = []
        for member in self._members(config, vehicle):
            for m in member.backend.margins(vehicle, member.config):  # type: ignore[attr-defined]
                if m not in margins:
                    margins.append(m)
        return tuple(margins)

    def _clear(self, member: _Member, problem: Problem, checkers: CheckerSource) -> bool:
        """Whether ``member`` can start: its check margin clears both ends, after halving its
        check step (as the :class:`~nhplan.Planner` does) where an end lies close to an obstacle."""
        import sys

        ends = np.array([start_state(problem), goal_state(problem)])
        margins_of = member.backend.margins  # type: ignore[attr-defined]
        while True:
            margins = margins_of(problem.vehicle, member.config)
            if np.asarray(checkers.checker(margins[0]).is_valid(ends), dtype=bool).all():
                for m in margins[1:]:
                    checkers.checker(m)
                return True
            module = sys.modules[type(member.backend).__module__]
            step = member.config.resolution or float(module.DEFAULT_RESOLUTION)
            if step / 2 < _MIN_RESOLUTION:
                return False
            member.config = replace(member.config, resolution=step / 2)

    def solve(
        self,
        problem: Problem,
        checkers: CheckerSource,
        config: PlannerConfig,
        deadline: float,
    ) -> Outcome:
        """Run the members (see the module notes) until ``deadline`` at the latest.

        Examples
        --------
        >>> import time, nhplan
        >>> planner = nhplan.Planner(nhplan.load_world("maps/open_field.yaml"),
        ...                          planner="portfolio", workers=2)
        >>> spec, config = planner.resolved(seed=1, planner_options={"stop": "first"})
        >>> problem = planner._to_local(nhplan.Problem.create(planner.world, planner.vehicle))
        >>> out = BACKEND.solve(problem, planner, config, time.perf_counter() + 20)
        >>> out.status, out.stats["workers"]
        ('exact', 2)
        """
        t0 = time.perf_counter()
        stop = _stop(config)
        members = [m for m in self._members(config, problem.vehicle)
                   if self._clear(m, problem, checkers)]
        if not members:
            return Outcome("no_solution", Trajectory.empty(), time.perf_counter() - t0,
                           {"error": "no member can prove a motion from the ends free",
                            "stopped_by": "planner"})
        works = [_work(m, problem, checkers, deadline) for m in members]
        seeded = config.seed is not None
        if len(members) == 1:
            m = members[0]
            outcomes: list[Outcome | None] = [
                run_isolated(works[0], deadline) if m.isolated else works[0]()
            ]
        else:
            outcomes = _run_all(works, deadline, early=stop == "first" and not seeded,
                                inline_first=not members[0].isolated)
        return _pick(members, outcomes, problem, config, t0)


#: Seconds a forked member may overrun the deadline before it is stopped (its outcome is then
#: a timeout): time_limit bounds the whole call, and the other members have answered by then.
MEMBER_GRACE = 1.0


def _work(member: _Member, problem: Problem, checkers: CheckerSource,
          deadline: float) -> Callable[[], Outcome]:
    def work() -> Outcome:
        t_begin = time.perf_counter()
        out = member.backend.solve(problem, checkers, member.config, deadline)
        out.stats["_t_begin"] = t_begin
        return out

    return work


def _spawn(work: Callable[[], Outcome]) -> tuple[int, int]:
    read_fd, write_fd = os.pipe()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - runs in the child
        os.close(read_fd)
        _child(write_fd, work, parent)
    os.close(write_fd)
    return pid, read_fd


def _kill(pid: int) -> None:
    with contextlib.suppress(ProcessLookupError):  # already gone
        os.kill(pid, signal.SIGKILL)


def _failed(message: str, status: str = "error") -> Outcome:
    return Outcome(status, Trajectory.empty(), 0.0, {"error": message})


def _run_all(works: list[Callable[[], Outcome]], deadline: float, early: bool,
             inline_first: bool = False) -> list[Outcome | None]:
    """Fork one child per work (with ``inline_first``, every work but the first, which then
    runs in this process while the children run); collect every outcome (or, with ``early``,
    stop all at the first exact one; the others stay ``None``)."""
    outcomes: list[Outcome | None] = [None] * len(works)
    running: dict[int, tuple[int, int]] = {}  # fd -> (index, pid)
    chunks: dict[int, list[bytes]] = {}

    def collect(wait: float) -> bool:
        """Read what the children sent within ``wait`` s; whether the run is decided."""
        ready, _, _ = select.select(list(running), [], [], wait)
        done = False
        for fd in ready:
            chunk = os.read(fd, 1 << 20)
            if chunk:
                chunks[fd].append(chunk)
                continue
            i, pid = running.pop(fd)
            os.close(fd)
            _, status = os.waitpid(pid, 0)
            out = decode(chunks.pop(fd), status, raise_errors=False)
            outcomes[i] = out
            if (early and out.status == "exact") or _unreachable(out):
                done = True
        return done

    # Objects that exist now stay out of the collector's passes while the children run: a
    # pass writes to every tracked object, which after a fork copies their pages (in this
    # process, during the inline member's search)
    gc.freeze()
    try:
        for i, work in enumerate(works):
            if i == 0 and inline_first:
                continue
            pid, fd = _spawn(work)
            running[fd] = (i, pid)
            chunks[fd] = []
        if inline_first:
            first = works[0]()
            outcomes[0] = first
            if (early and first.status == "exact") or _unreachable(first):
                # what already arrived counts (an earlier first solution wins by its time)
                while running and not collect(0.0):
                    if not select.select(list(running), [], [], 0.0)[0]:
                        break
                return outcomes
        while running:
            wait = deadline + MEMBER_GRACE - time.perf_counter()
            if wait <= 0:
                for fd, (i, pid) in list(running.items()):
                    _kill(pid)
                    os.waitpid(pid, 0)
                    os.close(fd)
                    out = _failed(f"the member overran its time limit by {MEMBER_GRACE:g} s "
                                  "and was stopped", "timeout")
                    outcomes[i] = out
                running.clear()
                break
            if collect(wait):
                break
    finally:  # early stop, Ctrl-C or an error: no child outlives the call
        for fd, (_, pid) in running.items():
            _kill(pid)
            os.waitpid(pid, 0)
            os.close(fd)
        gc.unfreeze()
    return outcomes


def _unreachable(out: Outcome) -> bool:
    """Whether a member proved that no path exists (Hybrid A*: the goal is not reachable in its
    obstacle-aware 2D distance field); no other member can then succeed."""
    searches = out.stats.get("searches") or ()
    return out.status == "no_solution" and any(
        isinstance(s, dict) and s.get("ended") == "unreachable" for s in searches)


def _verified(traj: Trajectory, problem: Problem, config: PlannerConfig) -> bool:
    from nhplan.verify import verify

    g = problem.goal
    states = traj.states.copy()
    states[0, :3] = problem.start.as_array()
    if g.is_pose:
        states[-1, :3] = g.pose.as_array()
    v = verify(states, traj.directions, problem.world, problem.vehicle, problem.start, g.pose,
               goal_tolerance=(g.position_tolerance, g.heading_tolerance),
               goal_polygon=g.polygon, goal_heading_interval=g.heading_interval,
               margin=config.margin or 0.0)
    return bool(v.feasible)


def _pick(members: list[_Member], outcomes: list[Outcome | None], problem: Problem,
          config: PlannerConfig, t0: float) -> Outcome:
    """The shortest verified exact path (ties: member order); else the most telling failure."""
    summary: list[dict[str, Any]] = []
    first_at, first_member = math.inf, None
    for m, out in zip(members, outcomes, strict=True):
        entry: dict[str, Any] = {"planner": m.name, "status": "stopped"}
        if out is not None:
            begin = out.stats.pop("_t_begin", t0)
            fst = out.stats.get("first_solution_time")
            at = None if fst is None or out.status != "exact" else begin - t0 + float(fst)
            entry.update(status=out.status, length=out.trajectory.length if len(out.trajectory)
                         else None, first_solution_time=at, planning_time=out.planning_time,
                         stopped_by=out.stats.get("stopped_by"), started=begin - t0)
            if "error" in out.stats:
                entry["error"] = out.stats["error"]
            if at is not None and at < first_at:
                first_at, first_member = at, m.name
        summary.append(entry)
    exact = sorted(
        (i for i, o in enumerate(outcomes) if o is not None and o.status == "exact"
         and len(o.trajectory)),
        key=lambda i: (outcomes[i].trajectory.length, i),  # type: ignore[union-attr]
    )
    t_pick = time.perf_counter()
    chosen = exact[0] if len(exact) == 1 else None  # alone: the Planner's verification judges
    for i in exact if chosen is None else ():
        if _verified(outcomes[i].trajectory, problem, config):  # type: ignore[union-attr]
            chosen = i
            break
    if chosen is None and exact:
        chosen = exact[0]  # none passes: the Planner's verification reports why
    if chosen is None:
        order = ("approximate", "timeout", "no_solution", "error")
        ranked = [(-1 if _unreachable(o) else order.index(o.status) if o.status in order
                   else len(order), i) for i, o in enumerate(outcomes) if o is not None]
        chosen = min(ranked)[1] if ranked else None
    t_end = time.perf_counter()
    if chosen is None:  # pragma: no cover - every member was stopped without an outcome
        return Outcome("error", Trajectory.empty(), t_end - t0,
                       {"error": "no member reported", "members": summary})
    out = outcomes[chosen]
    assert out is not None
    stats = dict(out.stats)
    ended = [o.stats.get("stopped_by") for o in outcomes if o is not None]
    stopped = "time" if "time" in ended else "budget" if "budget" in ended else "planner"
    stats.update(
        pick_time=t_end - t_pick,
        members=summary,
        workers=len(members),
        first_member=first_member,
        returned_member=members[chosen].name if out.status == "exact" else None,
        first_solution_time=None if first_member is None else first_at,
        stopped_by=stats.get("stopped_by") if len(members) == 1 else stopped,
    )
    return Outcome(out.status, out.trajectory, t_end - t0, stats, out.tree)


#: The backend object the registry names.
BACKEND = Portfolio()
