"""Speed of nhplan's Dubins / Reeds-Shepp metrics against OMPL's, measured in the same run.

Times batches of 100,000 random pairs (serial and on all cores) and single pairs, and OMPL's
``DubinsStateSpace`` / ``ReedsSheppStateSpace`` ``distance()`` called per pair from Python, both
with the states set beforehand and including setting the six coordinates.  Each figure is the
median of several repetitions (the machine is shared).  The last line of stdout is one JSON
object with ns per pair and the ratios (OMPL time / nhplan time: > 1 means nhplan is faster).

Run: ``.venv/bin/python benchmarks/metrics.py [--pairs 100000] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from collections.abc import Callable

import numpy as np

from nhplan.metrics import (
    dubins_distance,
    dubins_path,
    reeds_shepp_distance,
    reeds_shepp_path,
)

RADIUS = 1.5


def _median_ns(fn: Callable[[], object], n_items: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) / n_items * 1e9


def _pairs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q0 = np.column_stack([rng.uniform(-10, 10, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    q1 = np.column_stack([rng.uniform(-10, 10, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    return q0, q1


def _ompl(space_name: str, q0: np.ndarray, q1: np.ndarray, repeats: int) -> dict[str, float]:
    from ompl import base as ob

    space = getattr(ob, space_name)(RADIUS)
    n = q0.shape[0]
    a_states = [space.allocState() for _ in range(n)]
    b_states = [space.allocState() for _ in range(n)]
    for i in range(n):
        a_states[i].setX(q0[i, 0])
        a_states[i].setY(q0[i, 1])
        a_states[i].setYaw(q0[i, 2])
        b_states[i].setX(q1[i, 0])
        b_states[i].setY(q1[i, 1])
        b_states[i].setYaw(q1[i, 2])
    dist = space.distance
    pairs = list(zip(a_states, b_states, strict=True))

    def preset() -> None:
        for a, b in pairs:
            dist(a, b)

    a = space.allocState()
    b = space.allocState()
    rows = [(*map(float, q0[i]), *map(float, q1[i])) for i in range(n)]

    def with_set() -> None:
        for x0, y0, t0, x1, y1, t1 in rows:
            a.setX(x0)
            a.setY(y0)
            a.setYaw(t0)
            b.setX(x1)
            b.setY(y1)
            b.setYaw(t1)
            dist(a, b)

    out = {
        "preset_ns": _median_ns(preset, n, repeats),
        "with_set_ns": _median_ns(with_set, n, repeats),
    }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=100_000)
    ap.add_argument("--ompl-pairs", type=int, default=20_000)
    ap.add_argument("--single", type=int, default=5_000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    q0, q1 = _pairs(args.pairs, 1)
    # compile (or load the cached kernels) outside the timing
    for f in (dubins_distance, reeds_shepp_distance):
        f(q0[:10], q1[:10], RADIUS)
        f(q0[:10], q1[:10], RADIUS, parallel=True)
        f(q0[0], q1[0], RADIUS)
    reeds_shepp_path(q0[0], q1[0], RADIUS).sample(0.05)  # type: ignore[union-attr]
    dubins_path(q0[0], q1[0], RADIUS).sample(0.05)  # type: ignore[union-attr]

    from nhplan.metrics import _dubins_kernel, _rs_kernel

    kernels = {"dubins": _dubins_kernel, "reeds_shepp": _rs_kernel}
    res: dict[str, object] = {"radius": RADIUS, "pairs": args.pairs, "repeats": args.repeats}
    singles = [
        (tuple(map(float, a)), tuple(map(float, b)))
        for a, b in zip(q0[: args.single], q1[: args.single], strict=True)
    ]
    for name, dist, steer, space in (
        ("dubins", dubins_distance, dubins_path, "DubinsStateSpace"),
        ("reeds_shepp", reeds_shepp_distance, reeds_shepp_path, "ReedsSheppStateSpace"),
    ):
        n, rep = args.pairs, args.repeats
        batch = _median_ns(lambda d=dist: d(q0, q1, RADIUS), n, rep)
        par = _median_ns(lambda d=dist: d(q0, q1, RADIUS, parallel=True), n, rep)
        kern = kernels[name]
        out = np.empty(n)
        scalar = _median_ns(lambda k=kern, o=out: k.distances(q0, q1, RADIUS, o), n, rep)

        def single_dist(d: Callable = dist) -> None:
            for a, b in singles:
                d(a, b, RADIUS)

        def single_path(s: Callable = steer) -> None:
            for a, b in singles:
                s(a, b, RADIUS)

        def single_sample(s: Callable = steer) -> None:
            for a, b in singles:
                s(a, b, RADIUS).sample(0.05)

        n1 = len(singles)
        om = _ompl(space, q0[: args.ompl_pairs], q1[: args.ompl_pairs], max(3, args.repeats // 2))
        sd = _median_ns(single_dist, n1, args.repeats)
        entry = {
            "batch_ns_per_pair": batch,
            "batch_parallel_ns_per_pair": par,
            "batch_scalar_kernel_ns_per_pair": scalar,
            "single_distance_us": sd / 1e3,
            "single_path_us": _median_ns(single_path, n1, args.repeats) / 1e3,
            "single_path_sample_0.05_us": _median_ns(single_sample, n1, args.repeats) / 1e3,
            "ompl_preset_ns_per_pair": om["preset_ns"],
            "ompl_with_set_ns_per_pair": om["with_set_ns"],
            "ratio_ompl_preset_over_batch": om["preset_ns"] / batch,
            "ratio_ompl_with_set_over_batch": om["with_set_ns"] / batch,
            "ratio_ompl_with_set_over_single_distance": om["with_set_ns"] / sd,
        }
        res[name] = entry
        print(name, json.dumps(entry, indent=1))
    print(json.dumps(res))


if __name__ == "__main__":
    main()
