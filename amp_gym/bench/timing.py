"""The benchmark timer: warm-up, garbage collector off, interleaved repeats, medians.

Every timing of ``amp_gym/bench`` and ``scripts/`` goes through this module: warm-up calls,
the garbage collector off while the clocks run, round-robin calls, medians over the rounds,
wall and CPU time; it uses only the standard library, so a script can load it by path to
time another checkout (docs/tooling.md#bench-timing).
"""

from __future__ import annotations

import gc
import importlib.metadata
import os
import platform
import statistics
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, NamedTuple, TypeVar

__all__ = [
    "Sample",
    "gc_paused",
    "measure",
    "interleaved_samples",
    "interleaved_medians_ms",
    "median_of",
    "machine_info",
]

_K = TypeVar("_K")


class Sample(NamedTuple):
    """One timed call.

    Attributes:
        wall_ms: Wall time of the call (ms).
        cpu_ms: CPU time of this process during the call (ms).
        value: What the call returned.
    """

    wall_ms: float
    cpu_ms: float
    value: Any = None


@contextmanager
def gc_paused() -> Iterator[None]:
    """Collect garbage, then keep the cyclic collector off inside the block (restored after)."""
    enabled = gc.isenabled()
    gc.collect()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def measure(fn: Callable[[], Any]) -> Sample:
    """Call ``fn()`` once; its wall and CPU time and its return value.

    The caller pauses the garbage collector (:func:`gc_paused`) around a series of these.
    """
    w0, c0 = time.perf_counter(), time.process_time()
    value = fn()
    c1, w1 = time.process_time(), time.perf_counter()
    return Sample(1e3 * (w1 - w0), 1e3 * (c1 - c0), value)


def interleaved_samples(
    fns: Mapping[_K, Callable[[], Any]],
    repeats: int,
    *,
    warmup: int = 1,
    budget_ms: float | None = None,
) -> dict[_K, list[Sample]]:
    """Time each function round-robin, after a warm-up, with the garbage collector off.

    Args:
        fns: Key -> zero-argument callable; a round calls each once, in this order.
        repeats: Timed rounds (at least 1).
        warmup: Untimed rounds first (0: none).
        budget_ms: A function whose call takes longer than this (wall ms) is not called
            again; if that was a warm-up call, it is the function's one sample. None: no
            budget.

    Returns:
        Key -> its samples, one per timed round it took part in (at least one).
    """
    active = dict(fns)
    samples: dict[_K, list[Sample]] = {key: [] for key in fns}
    with gc_paused():
        for i in range(max(0, warmup) + max(1, repeats)):
            for key, fn in list(active.items()):
                sample = measure(fn)
                over = budget_ms is not None and sample.wall_ms > budget_ms
                if i >= warmup or over:  # a warm-up call over budget is the only sample
                    samples[key].append(sample)
                if over:
                    del active[key]
    return samples


def median_of(samples: list[Sample], clock: str = "wall") -> float:
    """Median milliseconds of samples on one clock, ``"wall"`` or ``"cpu"``."""
    if clock not in ("wall", "cpu"):
        raise ValueError(f'clock: expected "wall" or "cpu", got {clock!r}')
    return statistics.median(s.wall_ms if clock == "wall" else s.cpu_ms for s in samples)


def interleaved_medians_ms(
    fns: Mapping[_K, Callable[[], Any]], repeats: int, *, warmup: int = 1, clock: str = "wall"
) -> dict[_K, float]:
    """Median time of each function, timed by :func:`interleaved_samples`.

    Args:
        fns: Key -> zero-argument callable.
        repeats: Timed rounds; each round calls every function once.
        warmup: Untimed rounds first.
        clock: ``"wall"`` or ``"cpu"`` (see :class:`Sample`).

    Returns:
        Key -> median milliseconds.
    """
    samples = interleaved_samples(fns, repeats, warmup=warmup)
    return {key: median_of(v, clock) for key, v in samples.items()}


def machine_info() -> dict[str, str]:
    """CPU, cores, Python and numeric-library versions, for benchmark headers."""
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
