"""Benchmarks of AMP §8.1–8.2: the 32 benchmark scenes, the runner, tables and plots."""

from __future__ import annotations

from amp_gym.bench.builders import scaling_scene
from amp_gym.bench.runner import (
    BenchConfig,
    BenchRow,
    bench_scene,
    format_table,
    run_benchmark,
    write_results,
)
from amp_gym.bench.scenes import BENCHMARK_SCENES, benchmark_scene, write_benchmark_scenes

__all__ = [
    "BENCHMARK_SCENES",
    "benchmark_scene",
    "scaling_scene",
    "write_benchmark_scenes",
    "BenchConfig",
    "BenchRow",
    "bench_scene",
    "run_benchmark",
    "format_table",
    "write_results",
]
