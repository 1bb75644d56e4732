"""Timing helper shared by the bench scripts (run as ``python bench/<script>.py``, so
this folder is on sys.path): the median wall time of repeated calls."""
import statistics
import time

__all__ = ["median_seconds"]


def median_seconds(fn, repeat: int, *, warmup: bool = False):
    """(median wall time in s of ``repeat`` calls of ``fn()``, the last call's result);
    ``warmup`` makes one untimed call first (JIT compilation, caches)."""
    if warmup:
        fn()
    times, out = [], None
    for _ in range(int(repeat)):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out
