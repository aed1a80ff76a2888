"""A unit of time that moves with the machine: a fixed pure-numpy workload.

Speed targets here are stated in units rather than seconds, so that a figure measured on a loaded or
a slower machine can be compared with one measured on an idle or a faster one.  One unit is the
median time of :func:`workload` over a few runs, timed in the same process as what it measures
(before and after it, so that a change of load shows as a spread).  On the project's 2-core VM a
unit is about 0.13-0.20 s.
"""

from __future__ import annotations

import statistics
import time

import numpy as np


def workload() -> float:
    """Run the fixed workload once: dense products, sorts and elementwise maths on fixed data.

    Returns
    -------
    float
        A checksum of the results, so that nothing is optimised away.
    """
    rng = np.random.default_rng(20261221)
    matrix = rng.standard_normal((160, 160))
    values = rng.standard_normal(200_000)
    total = 0.0
    for _ in range(12):
        product = matrix @ matrix.T
        total += float(np.trace(product))
        total += float(np.sort(values)[1000])
        total += float(np.sum(np.sin(values) * np.exp(-np.abs(values))))
    return total


def unit_seconds(runs: int = 5) -> float:
    """The median wall time of ``runs`` runs of :func:`workload`, in seconds (one unit)."""
    workload()  # warm-up: allocations, BLAS threads
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        workload()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


if __name__ == "__main__":
    print(f"one unit: {unit_seconds():.3f} s")
