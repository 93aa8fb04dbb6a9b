"""scripts/make_results.py on the fake env: tables, targets and a robustness variant."""

from __future__ import annotations

import importlib.util
import sys

import pytest

from tests.agents.conftest import FAKE_ID, REPO_ROOT

pytestmark = pytest.mark.rl


def load_script():
    spec = importlib.util.spec_from_file_location(
        "make_results", REPO_ROOT / "scripts" / "make_results.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["make_results"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_make_results_writes_the_report(tmp_path, monkeypatch):
    mr = load_script()
    monkeypatch.setattr(
        mr,
        "VARIANTS",
        (mr.Variant("wall", "Fig. X", FAKE_ID, {}, ("*+x*",), (("walled", {"wall": True}),), "w"),),
    )
    monkeypatch.setattr(mr, "SEARCH_KWARGS", {"max_nodes": 8})
    out = tmp_path / "docs" / "results.md"
    code = mr.main(
        ["--tasks", FAKE_ID, "--episodes", "3", "--timesteps", "256", "--n-envs", "1",
         "--runs", str(tmp_path / "runs"), "--out", str(out)]
    )  # fmt: skip
    assert code == 0
    text = out.read_text()
    assert "| `FakeReach` |" in text
    for agent in ("random", "greedy", "search", "maskable_ppo"):
        assert (tmp_path / "runs" / f"FakeReach_{agent}.json").is_file()
    assert "| wall (Fig. X) | nominal | search (*+x* only) |" in text
    assert "| wall (Fig. X) | walled `wall:True` | fixed plan |" in text
    assert (tmp_path / "docs" / "results" / "learning_curve_FakeReach.png").is_file()


def test_replay_agent_replays_the_plan_of_each_seed():
    mr = load_script()
    agent = mr.ReplayAgent({0: [3, 1], 1: [2]})
    agent.reset(0)
    assert [agent.act(None, {}) for _ in range(3)] == [3, 1, 0]
    agent.reset(1)
    assert agent.act(None, {}) == 2
