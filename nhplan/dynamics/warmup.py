"""Compile (or load from numba's disk cache) the dynamics chunk kernels before they are needed.

``python -m nhplan.dynamics.warmup`` runs every kernel once; ``make warm`` does it after
installing, so neither tests nor benchmarks pay the few seconds of a cold compile.
"""

from __future__ import annotations

import time

import numpy as np

from nhplan.dynamics.integrators import INTEGRATORS
from nhplan.dynamics.models import KinematicCar, SecondOrderCar

__all__ = ["warm_up"]


def warm_up() -> float:
    """Run every compiled chunk kernel once; return the seconds it took.

    Examples
    --------
    >>> warm_up() >= 0.0
    True
    """
    from nhplan.dynamics._kernels import chunk_kernel

    start = time.perf_counter()
    models = (KinematicCar(2.0, 0.5, -1.0, 1.0), SecondOrderCar(2.0, 0.5, -1.0, 1.0, 1.0, 1.0))
    for model in models:
        n = len(model.state_names)
        for step in set(INTEGRATORS.values()):
            kernel = chunk_kernel(model, step)
            if kernel is not None:
                kernel(np.zeros((2, n)), np.zeros((2, 2)), np.ones(2), 0.1, 2)
    return time.perf_counter() - start


if __name__ == "__main__":
    print(f"nhplan dynamics kernels ready ({warm_up():.1f} s)")
