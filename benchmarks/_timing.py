"""Timing helper shared by the benchmarks."""
from __future__ import annotations

import time


def best_of(fn, repeat=3):
    """(shortest wall time in s, last result) of ``repeat`` calls of ``fn``."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out
