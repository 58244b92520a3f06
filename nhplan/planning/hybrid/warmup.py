"""Compile (or load from numba's disk cache) the kernels Hybrid A* runs, before its clock.

Hybrid A* for a car runs four metric kernel groups (:data:`CAR_GROUPS`) and the collision
checker's separating-axis kernels (:func:`nhplan.collision.separation.warm_up`); for a car with
trailers it also integrates the trailer headings in
:mod:`nhplan.planning.hybrid._articulated_kernel` and builds the trailers' cost-to-go tables in
:mod:`nhplan.planning.hybrid._table_kernel`.  That kernel is compiled on first use and
cached next to its source; a cold compile takes several seconds, which before this module a
fresh checkout's first trailer plan spent inside its time limit (``maps/tug_yard.yaml`` ended
``timeout`` after 215 expansions).  ``make warm`` runs ``python -m
nhplan.planning.hybrid.warmup``; :class:`nhplan.Planner` calls :func:`warm_up` before a Hybrid
A* plan.  A compile prints one line on stderr; a warm load prints nothing.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from nhplan.collision.separation import warm_up as warm_separation
from nhplan.metrics._jit import is_cached
from nhplan.metrics.warmup import warm_groups

__all__ = ["CAR_GROUPS", "warm_up"]

#: The metric kernel groups (``nhplan.metrics._jit.GROUPS``) a Hybrid A* plan runs: batch
#: Reeds-Shepp distances (heuristic), shortest curves, and building and sampling them.
CAR_GROUPS = ("rs_batch", "rs_path", "path_build", "path_sample")

_DONE: set[str] = set()


def _articulated() -> None:
    from numba.core.dispatcher import Dispatcher

    from nhplan.planning.hybrid import _articulated_kernel as k
    from nhplan.planning.hybrid import _table_kernel as tk

    kernels = [v for mod in (k, tk) for v in vars(mod).values() if isinstance(v, Dispatcher)]
    if not all(is_cached(d) for d in kernels):
        print("nhplan: compiling the trailer kernels once (about 4 s) ...", file=sys.stderr,
              flush=True)
    offs, links = np.array([0.0]), np.array([8.0])
    k.arc_rows(np.zeros((1, 4)), np.array([1.0]), np.array([0.1]), np.array([2.0]), 4, offs,
               links)
    k.curve_ends(np.zeros((1, 4)), np.array([[0.1, 0.0]]), np.array([[1.0, 1.0]]), offs, links)
    blocked = tk.blocked_cells(np.ones((2, 2)), 1.0, 0.0, 0.0, 2, 2, 4, 1.0, np.zeros(2), 0.0,
                               0.5)
    tk.hop_distances(tk.move_targets(blocked, 0.0, 0.0, 1.0, np.array([0.5, 0.0, -0.5]), 1.5),
                     0, 1.5)


def warm_up(articulated: bool = False) -> float:
    """Load (or compile) the kernels of a Hybrid A* plan; return the seconds it took.

    Parameters
    ----------
    articulated
        Also the trailer-heading kernels of a car with trailers.

    Examples
    --------
    >>> seconds = warm_up(articulated=True)
    >>> warm_up(articulated=True) < 0.01
    True
    """
    start = time.perf_counter()
    warm_groups(CAR_GROUPS)
    warm_separation()  # once per process
    if articulated and "articulated" not in _DONE:
        _articulated()
        _DONE.add("articulated")
    return time.perf_counter() - start


if __name__ == "__main__":
    print(f"nhplan Hybrid A* kernels ready ({warm_up(articulated=True):.1f} s)")
