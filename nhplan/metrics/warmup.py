"""Compile (or load from numba's on-disk cache) every metric kernel before it is needed.

The Dubins and Reeds-Shepp kernels are numba functions compiled on first use and cached next
to their sources.  A cold compile takes about a minute on a 2-core machine (the branch-free
batch Reeds-Shepp kernel is most of it); a warm load takes well under a second.  ``plan()``
calls :func:`warm_up` before its clock starts, so compile time never counts as planning time,
and ``make demo`` / ``make test`` run ``python -m nhplan.metrics.warmup`` once after installing.
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["warm_up"]

_DONE: set[str] = set()


def warm_up(kinds: tuple[str, ...] = ("dubins", "reeds_shepp")) -> float:
    """Run every kernel of the given metric kinds once; return the seconds it took.

    Parameters
    ----------
    kinds
        Any of ``"dubins"`` and ``"reeds_shepp"``; each is warmed once per process.

    Examples
    --------
    A kind that is already warm costs nothing the second time:

    >>> seconds = warm_up(("dubins",))
    >>> warm_up(("dubins",)) < 0.01
    True
    """
    from nhplan.metrics.dubins import dubins_distance, dubins_path
    from nhplan.metrics.reeds_shepp import reeds_shepp_distance, reeds_shepp_path

    kernels = {
        "dubins": (dubins_distance, dubins_path, "LSL"),
        "reeds_shepp": (reeds_shepp_distance, reeds_shepp_path, "L+S+L+"),
    }
    start = time.perf_counter()
    q0 = np.array([[0.0, 0.0, 0.0], [1.0, -2.0, 2.5]])
    q1 = np.array([[3.0, 1.0, 1.0], [-1.0, 1.0, -0.5]])
    for kind in kinds:
        if kind in _DONE:
            continue
        distance, path, word = kernels[kind]
        distance(q0, q1, 1.0)  # batch kernel
        distance(q0[0], q1[0], 1.0)  # single-pair kernel
        curve = path(q0[0], q1[0], 1.0)
        if curve is not None:
            curve.sample(0.1)
            curve.interpolate(np.array([0.0, 0.5 * curve.length]))
        path(q0[0], q1[0], 1.0, word=word)  # the fixed-word candidates
        _DONE.add(kind)
    return time.perf_counter() - start


if __name__ == "__main__":
    print(f"nhplan metric kernels ready ({warm_up():.1f} s)")
