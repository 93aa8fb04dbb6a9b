"""Timing helpers for benchmarks: medians over repeats, interleaved so methods share noise."""

from __future__ import annotations

import importlib.metadata
import os
import platform
import statistics
import time
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["median_ms", "interleaved_medians_ms", "machine_info"]


def median_ms(fn: Callable[[], Any], repeats: int) -> float:
    """Median wall time of ``fn()`` over ``repeats`` calls, in milliseconds."""
    times = []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn()
        times.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(times)


def interleaved_medians_ms(fns: Mapping[str, Callable[[], Any]], repeats: int) -> dict[str, float]:
    """Median wall time of each function, run round-robin so they see the same machine load.

    Args:
        fns: Name -> zero-argument callable.
        repeats: Rounds; each round calls every function once.

    Returns:
        Name -> median milliseconds.
    """
    samples: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(max(1, repeats)):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            samples[name].append(1e3 * (time.perf_counter() - t0))
    return {name: statistics.median(v) for name, v in samples.items()}


def machine_info() -> dict[str, str]:
    """CPU, Python and numeric-library versions, for benchmark headers."""
    import numpy
    import scipy

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        cores = str(len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        cores = str(os.cpu_count())
    return {
        "cpu": cpu,
        "cores": cores,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "highspy": importlib.metadata.version("highspy"),
    }
