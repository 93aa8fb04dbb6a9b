"""A planning error is a no-op, but not a silent one: counted in info and bench-env, warned once."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.errors import SolverError
from tests.envs.helpers import reset_env


def _failing_planner(*args, **kwargs):
    raise SolverError("HiGHS: planning LP infeasible (injected)\nsecond line")


def _greedy(info) -> int:
    return int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))


def test_planning_errors_are_counted_in_info_and_warned_once_per_env(monkeypatch):
    env = gym.make("amp_gym/PushBox-v1")
    try:
        _, info = env.reset(seed=0)
        info = env.step(_greedy(info))[4]  # a real step first
        assert info["n_planning_errors"] == 0 and info["execution_error"] == ""
        monkeypatch.setattr("amp_gym.envs.base.execute_primitive", _failing_planner)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            counts = []
            for _ in range(3):
                info = env.step(_greedy(info))[4]
                counts.append(info["n_planning_errors"])
                assert info["execution_error"] == "HiGHS: planning LP infeasible (injected)"
                assert not info["diverged"] and not info["invalid_action"]
            env.reset(seed=1)  # the counter is the env's, not the episode's
            info = env.step(_greedy(env.unwrapped._public_info()))[4]
        assert counts == [1, 2, 3] and info["n_planning_errors"] == 4
        assert env.unwrapped.n_planning_errors == 4
        messages = [str(w.message) for w in caught if "planning a step failed" in str(w.message)]
        assert len(messages) == 1 and "n_planning_errors" in messages[0]
        assert "injected" in messages[0]
    finally:
        env.close()


def test_an_invalid_action_is_not_a_planning_error():
    with reset_env("amp_gym/PushBox-v1") as (env, _, info):
        masked = np.flatnonzero(~info["action_mask"])
        info = env.step(int(masked[0]) if masked.size else env.unwrapped.n_slots)[4]
        assert info["invalid_action"] and info["n_planning_errors"] == 0


def test_bench_env_reports_planning_errors_per_configuration(monkeypatch):
    from amp_gym.bench.env import bench_env, format_table

    result = bench_env(n_steps=2)
    assert [c["planning_errors"] for c in result["configs"].values()] == [0, 0]
    monkeypatch.setattr("amp_gym.envs.base.execute_primitive", _failing_planner)
    with pytest.warns(UserWarning, match="planning a step failed"):
        result = bench_env(n_steps=2)
    assert [c["planning_errors"] for c in result["configs"].values()] == [2, 2]
    (line,) = [ln for ln in format_table(result).splitlines() if ln.startswith("planning errors")]
    assert line.split()[2:] == ["2", "2"]
