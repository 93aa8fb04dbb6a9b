"""Alg. 1's completion search: recorded in COMPLETION_STATS, bounded by its LP budget."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from amp_gym.contact import scene_rows
from amp_gym.modes import enumerate_cs_brute, enumerate_cs_hull
from amp_gym.modes.cs_hull import COMPLETION_STATS
from amp_gym.scene import load_scene, scene_from_dict
from tests.modes.conftest import box_in_corner

DATA = Path(__file__).parent / "data"


def _delta(before: dict[str, float]) -> dict[str, float]:
    after = COMPLETION_STATS.snapshot()
    return {k: after[k] - before[k] for k in after}


def test_an_exact_scene_takes_no_completion():
    N = scene_rows(scene_from_dict(box_in_corner())).N
    before = COMPLETION_STATS.snapshot()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        enumerate_cs_hull(N)
    change = _delta(before)
    assert change["n_calls"] == 1
    assert change["n_completions"] == change["n_lps"] == change["n_truncated"] == 0


def test_a_noisy_scene_completion_is_counted_and_its_faces_are_the_brute_ones():
    N = scene_rows(load_scene(DATA / "noisy_box_in_corner.json")).N
    before = COMPLETION_STATS.snapshot()
    hull = enumerate_cs_hull(N)
    change = _delta(before)
    assert change["n_calls"] == change["n_completions"] == 1
    assert change["n_lps"] > 0 and change["time_ms"] > 0.0 and change["n_truncated"] == 0
    assert set(hull.signs) == set(enumerate_cs_brute(N).signs)


def test_the_completion_stops_at_its_budget_with_a_warning():
    N = scene_rows(load_scene(DATA / "noisy_box_in_corner.json")).N
    full = enumerate_cs_hull(N)
    before = COMPLETION_STATS.snapshot()
    with pytest.warns(RuntimeWarning, match="budget of 3 existence LPs"):
        capped = enumerate_cs_hull(N, max_completion_lps=3)
    change = _delta(before)
    assert change["n_truncated"] == 1 and change["n_lps"] == 3
    assert set(capped.signs) <= set(full.signs)  # sound: only faces the rule accepts


def test_enumerate_modes_reports_the_completion_time():
    from amp_gym.modes import enumerate_modes

    exact = enumerate_modes(scene_from_dict(box_in_corner()))
    noisy = enumerate_modes(load_scene(DATA / "noisy_box_in_corner.json"))
    assert exact.timing_ms["cs_completion"] == 0.0
    assert 0.0 < noisy.timing_ms["cs_completion"] <= noisy.timing_ms["cs"]


def test_reset_zeroes_the_counters():
    enumerate_cs_hull(scene_rows(scene_from_dict(box_in_corner())).N)
    saved = COMPLETION_STATS.snapshot()
    try:
        COMPLETION_STATS.reset()
        assert all(v == 0 for v in COMPLETION_STATS.snapshot().values())
    finally:
        for k, v in saved.items():
            setattr(COMPLETION_STATS, k, v)
