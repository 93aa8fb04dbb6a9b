"""bench: LP set-ups measured without shared state; non-exact paths reported per scene."""

from __future__ import annotations

from pathlib import Path

import pytest

from amp_gym.bench import BenchConfig, benchmark_scene, run_benchmark
from amp_gym.bench.runner import TABLE_COLUMNS, amp_columns, format_table, summary
from amp_gym.modes import enumerate_modes
from amp_gym.scene import load_scene

NOISY = Path(__file__).parents[1] / "modes" / "data" / "noisy_box_in_corner.json"


def test_amp_columns_share_no_solver_state_between_calls():
    scene = benchmark_scene("box_on_table")
    modes = enumerate_modes(scene)
    a = amp_columns(scene, modes, repeats=2)
    b = amp_columns(scene, modes, repeats=1)
    for setup in ("uncached", "cached", "bank"):
        for algorithm in ("amp", "full"):
            assert a[f"{algorithm}_{setup}_ms"] > 0.0
    assert a["feasible_agree"] and b["feasible_agree"]
    # A bank kept across calls would answer more LPs on the second call.
    assert a["full_bank_reused"] == b["full_bank_reused"] > 0
    assert a["full_bank_reused"] < a["full_lp_solves"]  # the first LP always needs HiGHS
    assert (a["amp_lp_solves"], a["full_lp_solves"]) == (b["amp_lp_solves"], b["full_lp_solves"])


def test_non_exact_paths_are_named_and_counted():
    config = BenchConfig(repeats=1, amp=False, brute_max_contacts=0, zonotope_max_contacts=0)
    scenes = [("box_on_table", benchmark_scene("box_on_table")), ("noisy", load_scene(NOISY))]
    exact, noisy = run_benchmark(scenes, config, progress=False)
    assert exact.non_exact == "" and exact.completion_lps == 0
    assert noisy.completion_lps > 0 and noisy.completion_ms > 0.0
    assert noisy.non_exact.startswith(f"hull+{noisy.completion_lps}LP")
    if noisy.colouring_warnings:
        assert noisy.non_exact.endswith(f"colour×{noisy.colouring_warnings}")
    stats = summary([exact, noisy])
    assert stats["non_exact_share"] == pytest.approx(0.5)
    assert stats["non_exact_ms"] == pytest.approx(noisy.completion_ms)
    table = format_table([exact, noisy], TABLE_COLUMNS)
    assert f"| {noisy.non_exact} |" in table and "| – |" in table
    assert "uncached/cached" in table and "uncached/bank" in table
