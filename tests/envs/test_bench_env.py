"""bench-env: the non-exact paths of every step, per configuration."""

from __future__ import annotations

import warnings

import pytest

from amp_gym.bench import env as be


def test_non_exact_step_record_counts_each_path_and_passes_other_warnings_on():
    before = (be.COMPLETION_STATS.snapshot(), 3)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warnings.warn("ss arrangement: 1 insertion coloured it inconsistently", stacklevel=1)
        warnings.warn("something else", stacklevel=1)
    with pytest.warns(UserWarning, match="something else"):
        paths = be._non_exact(before, 4, caught)
    assert paths["any"] and paths["fallbacks"] == 1 and paths["colouring_warnings"] == 1
    assert paths["completions"] == 0
    paths["where"], paths["enumeration_ms"] = "episode 0 step 7", 2.5
    summary = be._non_exact_summary([paths], n_steps=4)
    assert summary["share"] == 0.25 and summary["n_steps"] == 1
    assert summary["steps"] == ["episode 0 step 7: fallback×1 colour×1"]


@pytest.mark.sim
def test_bench_env_reports_non_exact_paths_per_configuration():
    result = be.bench_env("amp_gym/PushBox-v1", n_steps=2)
    for config in result["configs"].values():
        ne = config["non_exact"]
        assert 0.0 <= ne["share"] <= 1.0 and len(ne["steps"]) == ne["n_steps"]
    assert "non-exact paths" in be.format_table(result)
