"""scripts/make_results.py on the fake env: tables, targets and a robustness variant."""

from __future__ import annotations

import importlib.util
import json
import sys

import numpy as np
import pytest

from agents import Agent, SearchAgent
from amp_gym.rollout import make_env, run_rollouts, wilson_interval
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
    # --reuse --skip-train --rerender: the same report from the saved JSON, no rollouts
    monkeypatch.setattr(mr, "run_rollouts", _no_rollouts)
    out.unlink()
    code = mr.main(
        ["--tasks", FAKE_ID, "--episodes", "3", "--reuse", "--skip-train", "--rerender",
         "--runs", str(tmp_path / "runs"), "--out", str(out)]
    )  # fmt: skip
    assert code == 0
    again = out.read_text()
    assert "| `FakeReach` |" in again and "| wall (Fig. X) | nominal |" in again


def _no_rollouts(*args, **kwargs):
    raise AssertionError("--reuse must not run rollouts")


def test_replay_agent_replays_the_plan_of_each_seed():
    mr = load_script()
    agent = mr.ReplayAgent({0: [3, 1], 1: [2]})
    agent.reset(0)
    assert [agent.act(None, {}) for _ in range(2)] == [3, 1]
    agent.reset(1)
    assert agent.act(None, {}) == 2
    agent.reset(0)  # a new episode starts the plan again
    assert agent.act(None, {}) == 3


def test_replay_agent_replays_masked_slots_as_planned():
    """Open loop: the plan is not adapted to the changed world's mask."""
    mr = load_script()
    agent = mr.ReplayAgent({0: [3]})
    agent.reset(0)
    mask = np.array([True, True, True, False])
    assert agent.act(None, {"action_mask": mask}) == 3


def test_replay_agent_idles_with_a_no_op_after_the_plan():
    mr = load_script()
    agent = mr.ReplayAgent({0: [3], 5: []})
    agent.reset(0)
    agent.act(None, {})
    # slot 0 is filled: the agent must not take it (it could move the object)
    assert agent.act(None, {"action_mask": np.array([True, True, False, True])}) == 2
    assert agent.act(None, {"action_mask": np.ones(4, dtype=bool)}) == 4  # out of range
    assert agent.act(None, {}) == -1
    agent.reset(7)  # no plan for this seed
    assert agent.act(None, {"action_mask": np.array([True, False])}) == 1


def test_replay_agent_idling_is_a_no_op_in_the_env(fake):
    mr = load_script()
    agent = mr.ReplayAgent({0: []})
    obs, info = fake.reset(seed=0)
    agent.reset(0)
    before = fake.unwrapped.goal_distance()
    for _ in range(5):
        obs, _, _, _, info = fake.step(agent.act(obs, info))
        assert info["invalid_action"]
    assert fake.unwrapped.goal_distance() == before


class _Scripted(Agent):
    name = "scripted"

    def __init__(self):
        self.seeds = []
        self.closed = False

    def reset(self, seed=None):
        self.seeds.append(seed)

    def act(self, obs, info):
        return 10 * self.seeds[-1] + int(info.get("k", 0))

    def close(self):
        self.closed = True


def test_recording_agent_records_each_seed_and_delegates():
    mr = load_script()
    inner = _Scripted()
    rec = mr._RecordingAgent(inner)
    assert rec.name == "scripted"
    rec.reset(1)
    assert [rec.act(None, {"k": k}) for k in range(3)] == [10, 11, 12]
    rec.reset(2)
    rec.act(None, {})
    rec.reset(1)  # the same seed again: its old record is replaced
    rec.act(None, {"k": 5})
    assert rec.actions == {1: [15], 2: [20]}
    assert inner.seeds == [1, 2, 1]
    rec.close()
    assert inner.closed


def test_recorded_search_replays_to_the_same_episodes_in_the_same_world():
    """Recording, then replaying in the unchanged world, reproduces every episode."""
    mr = load_script()
    env = make_env(FAKE_ID, {})
    rec = mr._RecordingAgent(SearchAgent(env, max_nodes=8))
    planned = run_rollouts(env, rec, n_episodes=3, seed=0)
    rec.close()
    env.close()
    replayed = run_rollouts(FAKE_ID, mr.ReplayAgent(rec.actions), n_episodes=3, seed=0)
    for a, b in zip(planned.episodes, replayed.episodes, strict=True):
        assert b.actions[: len(a.actions)] == a.actions
        assert (a.success, a.episode_return) == (b.success, b.episode_return)


def _fake_variants(mr):
    return (
        mr.Variant(
            "same", "Fig. A", FAKE_ID, {"p_empty": 0.1}, ("*",),
            (("unchanged", {"p_empty": 0.1}),), "s",
        ),
        mr.Variant(
            "wall", "Fig. B", FAKE_ID, {}, ("west/*", "south/*"),
            (("walled", {"wall": True}), ("slow", {"step_size": 0.02})), "w",
        ),
    )  # fmt: skip


def test_robustness_rows_plan_in_the_nominal_world_and_replay_in_each_world(tmp_path, monkeypatch):
    mr = load_script()
    monkeypatch.setattr(mr, "SEARCH_KWARGS", {"max_nodes": 8})
    same, wall = _fake_variants(mr)
    item = mr._robustness(same, 3, tmp_path / "r")
    rows = item["rows"]
    assert [(r["world"], r["report"].agent) for r in rows] == [
        ("nominal", "search (* only)"),
        ("unchanged", "fixed plan"),
        ("unchanged", "greedy"),
        ("unchanged", "search"),
    ]
    nominal, fixed = rows[0]["report"], rows[1]["report"]
    # the unchanged world: the fixed plan does exactly what the search did
    assert [e.success for e in fixed.episodes] == [e.success for e in nominal.episodes]
    assert rows[1]["of_planned"] == (nominal.n_successes, nominal.n_successes)
    assert rows[1]["report"].env_kwargs == {"p_empty": 0.1}
    assert len(list((tmp_path / "r").glob("robust_same_*.json"))) == 4

    item = mr._robustness(wall, 2, tmp_path / "r")
    rows = item["rows"]
    assert [r["world"] for r in rows] == ["nominal"] + ["walled"] * 3 + ["slow"] * 3
    assert rows[0]["report"].agent == "search (west/*, south/* only)"
    assert set(rows[0]["report"].slots) <= {"west/+x", "south/+y"}  # the plan's restriction
    assert rows[4]["report"].env_kwargs == {"step_size": 0.02}
    # the closed-loop agents are not restricted to the plan's slots
    assert all("of_planned" not in r for r in rows if r["report"].agent != "fixed plan")


def test_only_variants_writes_json_markdown_and_figure(tmp_path, monkeypatch):
    mr = load_script()
    monkeypatch.setattr(mr, "VARIANTS", _fake_variants(mr))
    monkeypatch.setattr(mr, "SEARCH_KWARGS", {"max_nodes": 8})
    called = []
    monkeypatch.setattr(mr, "_train", lambda *a, **k: called.append(a))
    out = tmp_path / "docs" / "results.md"
    runs = tmp_path / "runs"
    code = mr.main(
        ["--only-variants", "--tasks", FAKE_ID, "--episodes", "2", "--runs", str(runs),
         "--out", str(out), "--variants", "wall"]
    )  # fmt: skip
    assert code == 0
    assert not called and not out.exists()  # no training, no full report
    assert not list(runs.glob("FakeReach_*.json"))  # no task × agent table
    text = (runs / "robustness.md").read_text()
    assert text.startswith("## Robustness to model errors")
    assert '--only-variants --episodes 2 --variants "wall"' in text
    assert "| wall (Fig. B) | walled `wall:True` | fixed plan | " in text
    assert "| same (Fig. A)" not in text  # filtered out
    assert "![robustness](" in text
    assert (tmp_path / "docs" / "results" / "robustness.png").stat().st_size > 0
    summary = json.loads((runs / "robustness" / "summary.json").read_text())
    assert [v["variant"] for v in summary] == ["wall"]
    rows = summary[0]["rows"]
    assert [(r["world"], r["agent"]) for r in rows][:2] == [
        ("nominal", "search (west/*, south/* only)"),
        ("walled", "fixed plan"),
    ]
    assert all(0 <= r["n_successes"] <= r["n_episodes"] == 2 for r in rows)
    assert rows[1]["of_planned"][1] == rows[0]["n_successes"]
    assert len(list((runs / "robustness").glob("robust_wall_*.json"))) == 7


def test_rerender_rebuilds_the_section_from_the_json_without_rollouts(tmp_path, monkeypatch):
    mr = load_script()
    monkeypatch.setattr(mr, "VARIANTS", _fake_variants(mr))
    monkeypatch.setattr(mr, "SEARCH_KWARGS", {"max_nodes": 8})
    argv = ["--only-variants", "--tasks", FAKE_ID, "--episodes", "2",
            "--runs", str(tmp_path / "runs"), "--out", str(tmp_path / "docs" / "results.md")]  # fmt: skip
    assert mr.main(argv) == 0
    first = (tmp_path / "runs" / "robustness.md").read_text()

    def no_rollouts(*args, **kwargs):
        raise AssertionError("--rerender ran rollouts")

    monkeypatch.setattr(mr, "_robustness", no_rollouts)
    variants = list(mr.VARIANTS)
    variants[1] = mr.Variant(*[getattr(variants[1], f) for f in ("name", "figure", "env_id",
                             "nominal", "plan_slots", "worlds", "story")], note="new note")  # fmt: skip
    monkeypatch.setattr(mr, "VARIANTS", tuple(variants))
    assert mr.main([*argv, "--rerender"]) == 0
    second = (tmp_path / "runs" / "robustness.md").read_text()
    assert "Here: new note." in second and "Here: new note." not in first
    table = [line for line in first.splitlines() if line.startswith("| ")]
    assert table == [line for line in second.splitlines() if line.startswith("| ")]


def _row(world, agent, k, n=20):
    return {"world": world, "agent": agent, "n_successes": k, "n_episodes": n,
            "success_ci95": list(wilson_interval(k, n))}  # fmt: skip


@pytest.mark.parametrize(
    ("fixed", "best", "word"),
    [
        (0, 20, "**reproduced**"),
        (0, 2, "no agent recovers"),
        (19, 20, "the fixed plan does not fail"),
    ],
)
def test_verdicts_compare_the_intervals(fixed, best, word):
    mr = load_script()
    v = {"rows": [_row("nominal", "search", 20), _row("w", "fixed plan", fixed),
                  _row("w", "greedy", 0), _row("w", "search", best)]}  # fmt: skip
    [(world, text)] = mr.verdicts(v)
    assert world == "w" and word in text
    assert f"fixed plan {fixed}/20 (nominal 20/20)" in text


def test_verdicts_where_the_plan_should_still_work_and_where_amp_refuses_it():
    mr = load_script()
    rows = [_row("nominal", "search", 20), _row("w", "fixed plan", 20), _row("w", "search", 20)]
    [(_, text)] = mr.verdicts({"rows": rows, "plan_should_fail": False})
    assert "**as in the paper**" in text
    rows[1] = {**_row("w", "fixed plan", 0), "slots": {}}
    [(_, text)] = mr.verdicts({"rows": rows})
    assert "**reproduced**" in text and "the plan never executes" in text


def test_unknown_variant_names_are_refused(tmp_path, capsys):
    mr = load_script()
    with pytest.raises(SystemExit) as exc:
        mr.main(["--only-variants", "--variants", "heavy bx", "--runs", str(tmp_path)])
    assert exc.value.code == 2
    assert "unknown ['heavy bx']" in capsys.readouterr().err


def test_the_variants_are_well_formed():
    mr = load_script()
    names = [v.name for v in mr.VARIANTS]
    assert len(set(names)) == len(names)
    for v in mr.VARIANTS:
        assert v.env_id in mr.TASKS and v.worlds
        for _, kwargs in v.worlds:
            assert kwargs != v.nominal
    # the rhomboid is exercised both ways, with the search's pivot and the paper's
    rhomboid = [v for v in mr.VARIANTS if "rhomboid" in v.name]
    sides = {(v.nominal["goal_side"], v.plan_slots) for v in rhomboid}
    assert sides == {(1, None), (-1, None), (1, ("top_edge*",)), (-1, ("top_edge*",))}
    for v in rhomboid:
        assert all(k["object_shape"] == "rhomboid" for _, k in v.worlds)
        assert all(k["goal_side"] == v.nominal["goal_side"] for _, k in v.worlds)
