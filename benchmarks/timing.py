"""Wall-clock timing for the benchmark scripts: medians, never a single run."""

from __future__ import annotations

import statistics
import time

__all__ = ["median_time"]


def median_time(fn, repeats):
    """Median wall time in seconds of ``fn()`` over ``repeats`` calls."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)
