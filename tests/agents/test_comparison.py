"""The action-space comparison (issue 12): its cells, training the baselines, the report section."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from agents import experiments as ex
from agents import harness, report
from agents.rollout import RolloutReport, run_rollouts, wilson_interval
from amp_gym.cli import check_env_id
from amp_gym.errors import InvalidOption
from amp_gym.provenance import provenance
from tests.agents.conftest import FAKE_ID
from tests.agents.test_make_results import load_script, repo  # noqa: F401  (fixture)

#: The comparison of the fake task: AMP = FakeReach with masks, the baselines from
#: tests/agents/fake_baselines.py (the ids SPACES makes for the task "FakeReach").
FAKE_SPACES = {**ex.SPACES, "amp": ("tests.agents.fake_env:{task}-v1", "maskable_ppo")}
TINY = {"timesteps": 64, "n_envs": 1, "eval_freq": 32, "eval_episodes": 2}


def _config(**kw):
    base = dict(tasks=(FAKE_ID,), agents=("search", "maskable_ppo"), n_episodes=2,
                train_seeds=(0, 1), ppo=dict(TINY), variants=(), spaces=FAKE_SPACES)  # fmt: skip
    return ex.Config(**{**base, **kw})


# ----------------------------------------------------------------------------- cells


def test_comparison_env_ids_follow_the_spaces():
    assert ex.comparison_env_id("PushBox", "amp") == "amp_gym/PushBox-v1"
    assert ex.comparison_env_id("PivotBlock", "handwritten") == "amp_gym/PivotBlockHandWritten-v1"
    assert ex.comparison_env_id("FlipBlock", "lowlevel") == "amp_gym/FlipBlockLowLevel-v1"
    assert {algo for _, algo in ex.SPACES.values()} == {"maskable_ppo", "ppo"}
    assert set(ex.SPACE_USES) == set(ex.SPACES) and len(ex.COMPARISON_TASKS) == 3
    with pytest.raises(ValueError, match="action space 'raw': expected one of amp, handwritten"):
        ex.comparison_env_id("PushBox", "raw")


def test_the_comparisons_amp_cells_are_the_tables_and_every_learner_has_the_same_budget():
    table, _ = ex.plan_cells(_config())
    both, notes = ex.plan_cells(_config(comparison=("FakeReach",)))
    alone, _ = ex.plan_cells(_config(comparison=("FakeReach",), table=False))
    names = [c.name for c in both]
    assert len(names) == len(set(names))  # the AMP learners are not planned twice
    assert both[: len(table)] == table
    by_name = {c.name: c for c in table if c.agent in ("maskable_ppo", "search")}
    assert {c.name: c for c in alone if c.group == "table"} == by_name
    train = [c for c in both if c.kind == "train"]
    assert [c.name for c in train] == [
        "train/FakeReach/s0", "train/FakeReach/s1",
        "compare/FakeReach/handwritten/s0", "compare/FakeReach/handwritten/s1",
        "compare/FakeReach/lowlevel/s0", "compare/FakeReach/lowlevel/s1",
    ]  # fmt: skip
    assert {json.dumps(dict(c.train)) for c in train} == {json.dumps(TINY)}
    assert [c.agent for c in train] == ["maskable_ppo"] * 2 + ["ppo"] * 4
    assert {c.train_seed for c in train if "lowlevel" in c.name} == {0, 1}
    for c in both:
        assert all(names.index(n) < names.index(c.name) for n in c.needs)
        if c.kind == "rollout":
            assert c.seeds == ex.heldout_seeds(2)
    held = next(c for c in both if c.name == "compare/FakeReach/lowlevel/s1_heldout")
    assert (held.agent, held.needs, held.env_id) == (
        "ppo",
        ("compare/FakeReach/lowlevel/s1",),
        "amp_gym/FakeReachLowLevel-v1",
    )
    assert "compare/FakeReach/handwritten/search" in names and "table/FakeReach/search" in names
    assert notes == [
        f"comparison: `{i}` is not registered at this commit (its cells cannot run)"
        for i in ("amp_gym/FakeReachHandWritten-v1", "amp_gym/FakeReachLowLevel-v1")
    ]


def test_registered_baselines_leave_no_note(baseline_ids):
    _, notes = ex.plan_cells(_config(comparison=("FakeReach",)))
    assert notes == []


def test_plan_lists_the_comparison_cells_only_when_asked(tmp_path, capsys):
    mr = load_script()
    common = ["--plan", "--tasks", FAKE_ID, "--episodes", "2", "--runs", str(tmp_path)]
    assert mr.main([*common, "--agents", "greedy"]) == 0
    assert "compare/" not in capsys.readouterr().out
    assert mr.main([*common, "--only-comparison", "--comparison-tasks", "PushBox"]) == 0
    out = capsys.readouterr().out
    for space in ("handwritten", "lowlevel"):
        for s in ex.TRAIN_SEEDS:
            assert f"compare/PushBox/{space}/s{s} " in out
            assert f"compare/PushBox/{space}/s{s}_heldout " in out
    assert "train/PushBox/s0 " in out and "table/PushBox/maskable_ppo_s2 " in out
    assert "table/PushBox/search " in out and "compare/PushBox/handwritten/search " in out
    assert "table/FakeReach" not in out and "robust/" not in out  # only the comparison


# ----------------------------------------------------------------------------- training


def test_maskable_ppo_is_refused_on_an_env_without_masks_in_one_line(baseline_ids, capsys):
    import train

    for env_id in baseline_ids.values():
        assert check_env_id(env_id) == env_id  # PPO may train it
        with pytest.raises(InvalidOption, match="has no action masks.*--algo ppo"):
            check_env_id(env_id, masks=True)
        assert train.main(["--env", env_id, "--no-progress", "-f", "unused"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "which MaskablePPO needs" in err
    with pytest.raises(InvalidOption, match="not an amp_gym env"):
        check_env_id("CartPole-v1")  # PPO or not: only amp_gym envs
    assert check_env_id(FAKE_ID, masks=True) == FAKE_ID


@pytest.mark.rl
@pytest.mark.sim
def test_maskable_ppo_is_refused_on_the_low_level_box_action_space_in_one_line(capsys):
    import train

    assert train.main(["--env", "amp_gym/PushBoxLowLevel-v1", "--no-progress", "-f", "x"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Box(" in err and "train it with --algo ppo" in err


@pytest.mark.rl
def test_the_baselines_train_with_ppo_and_their_models_are_evaluated(tmp_path, repo,  # noqa: F811
                                                                     baseline_ids):  # fmt: skip
    cells, _ = ex.plan_cells(_config(comparison=("FakeReach",), table=False, train_seeds=(0,)))
    cells = [c for c in cells if c.group == "comparison" and c.agent == "ppo"]
    records = harness.run_cells(cells, tmp_path, progress=False, repo=repo)
    now = provenance(repo)
    for space in ("handwritten", "lowlevel"):
        rec = records[f"compare/FakeReach/{space}/s0"]
        res = rec["result"]
        assert res["summary"]["algo"] == "ppo" and res["summary"]["timesteps"] >= TINY["timesteps"]
        assert (
            res["model"]
            == f"models/FakeReach{'HandWritten' if space == 'handwritten' else 'LowLevel'}_s0.zip"
        )
        assert (tmp_path / res["model"]).is_file()
        assert res["eval_curve"]["timesteps"] and len(res["eval_curve"]["wall_s"]) == len(
            res["eval_curve"]["success"]
        )
        held = RolloutReport.from_dict(records[f"compare/FakeReach/{space}/s0_heldout"]["result"])
        assert held.n_episodes == 2 and held.env_id == baseline_ids[space]
        assert held.agent == "ppo" and all(e.n_steps > 0 for e in held.episodes)
        assert harness.check_record(cells[0], tmp_path, now, repo)[0] is not None
    low = records["compare/FakeReach/lowlevel/s0_heldout"]["result"]["episodes"]
    assert all(e["actions"] == [] for e in low)  # Box actions are not recorded as slots
    hand = records["compare/FakeReach/handwritten/s0_heldout"]["result"]["episodes"]
    assert all(len(e["actions"]) == e["n_steps"] for e in hand)


@pytest.mark.rl
def test_an_sb3_agent_of_a_box_action_space_acts_with_arrays(baseline_ids):
    from stable_baselines3 import PPO

    from agents import SB3Agent

    env = gym.make(baseline_ids["lowlevel"])
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=16, device="cpu", seed=0)
    agent = SB3Agent(model)
    obs, info = env.reset(seed=3)
    action = agent.act(obs, info)
    assert isinstance(action, np.ndarray) and action.shape == (2,) and agent.n_actions == 0
    assert np.array_equal(action, agent.act(obs, info))  # deterministic
    r = run_rollouts(env, agent, n_episodes=2, seed=5)
    assert r.n_episodes == 2 and r.slots == {} and all(e.actions == () for e in r.episodes)
    env.close()


# ----------------------------------------------------------------------------- report


@pytest.mark.parametrize(
    ("low", "amp", "expected"),
    [
        ([1000, 3000], [100, 100], (20.0, "=")),
        ([None, 3000], [100, 300], (20.0, "≥")),  # the unreached seed counts as the budget
        ([None, None], [500, 500], (10.0, "≥")),
        ([1000], [None], (None, "AMP did not reach the level on every seed")),
        ([], [100], (None, "no runs")),
    ],
)
def test_steps_ratio_is_exact_or_a_lower_bound(low, amp, expected):
    assert report.steps_ratio(low, amp, budget=5000) == expected


def test_steps_ratio_bound_never_exceeds_a_ratio_made_with_a_larger_budget():
    rng = np.random.default_rng(0)
    for _ in range(100):
        amp = rng.integers(1, 1000, size=3).tolist()
        low = [None if rng.random() < 0.5 else int(x) for x in rng.integers(1, 5000, size=3)]
        bound, how = report.steps_ratio(low, amp, budget=5000)
        truth = [5000 + int(rng.integers(0, 5000)) if x is None else x for x in low]
        exact, _ = report.steps_ratio(truth, amp, budget=5000)
        assert bound <= exact + 1e-12 and (how == "≥") == (None in low)


def _curve(success, step=100):
    n = len(success)
    return {"timesteps": [step * (i + 1) for i in range(n)], "success": success,
            "wall_s": [10.0 * (i + 1) for i in range(n)]}  # fmt: skip


def _records(cells, held_rates, curves):
    """Hand-made records: per training cell its curve, per held-out cell its success rate."""
    out = {}
    for c in cells:
        if c.kind == "train":
            cur = curves[c.name]
            out[c.name] = {"cell": c.spec(), "provenance": {"commit": "c" * 40},
                           "result": {"summary": {"timesteps": 300, "train_time_s": 30.0,
                                                  "env_steps_per_s": 10.0},
                                      "eval_curve": cur,
                                      "to_level": harness.steps_to_level(cur, ex.SUCCESS_LEVEL)}}  # fmt: skip
        elif c.name in held_rates:
            k = held_rates[c.name]
            eps = [{"seed": s, "success": i < k, "episode_return": 0.0, "n_steps": 3,
                    "agent_s": 0.0, "env_s": 0.003, "n_invalid": 0, "final_goal_distance": 0.0}
                   for i, s in enumerate(c.seeds)]  # fmt: skip
            n = len(eps)
            out[c.name] = {"cell": c.spec(), "provenance": {"commit": "c" * 40}, "result": {
                "env_id": c.env_id, "agent": c.agent, "n_episodes": n, "seed": c.seeds[0],
                "n_successes": k, "success_rate": k / n, "success_ci95": list(wilson_interval(k, n)),
                "mean_return": 0.0, "std_return": 0.0, "mean_steps": 3.0, "time_per_step_ms": 1.0,
                "agent_ms_per_step": 0.0, "env_ms_per_step": 1.0, "n_invalid_actions": 0,
                "primitives": {}, "slots": {}, "env_kwargs": {}, "gif": None, "episodes": eps}}  # fmt: skip
    return out


def test_the_comparison_section_states_steps_wall_clock_success_and_the_finding(tmp_path):
    cells, _ = ex.plan_cells(_config(comparison=("FakeReach",), table=False, n_episodes=4))
    fast, slow, never = _curve([0.5, 0.9, 1.0]), _curve([0.0, 0.5, 0.8]), _curve([0.0, 0.1, 0.2])
    curves = {"train/FakeReach/s0": fast, "train/FakeReach/s1": fast,
              "compare/FakeReach/handwritten/s0": slow, "compare/FakeReach/handwritten/s1": never,
              "compare/FakeReach/lowlevel/s0": never, "compare/FakeReach/lowlevel/s1": never}  # fmt: skip
    held = {"table/FakeReach/maskable_ppo_s0": 4, "table/FakeReach/maskable_ppo_s1": 2,
            "compare/FakeReach/handwritten/s0_heldout": 1,
            "compare/FakeReach/handwritten/s1_heldout": 1,
            "compare/FakeReach/lowlevel/s0_heldout": 0, "compare/FakeReach/lowlevel/s1_heldout": 0,
            "table/FakeReach/search": 4, "compare/FakeReach/handwritten/search": 3}  # fmt: skip
    records = _records(cells, held, curves)
    [t] = report.comparison_summary(cells, records, FAKE_SPACES)
    assert t["task"] == "FakeReach" and list(t["spaces"]) == ["amp", "handwritten", "lowlevel"]
    assert [r["heldout"] for r in t["spaces"]["amp"]["runs"]] == [1.0, 0.5]
    assert [r["to_level"]["env_steps"] for r in t["spaces"]["handwritten"]["runs"]] == [300, None]
    assert {s: r.n_successes for s, r in t["search"].items()} == {"amp": 4, "handwritten": 3}
    png = tmp_path / "docs" / "results" / "comparison.png"
    text = "\n".join(report.render_comparison([t], png, tmp_path / "docs", ["comparison: x"]))
    assert png.stat().st_size > 0 and "![comparison](results/comparison.png)" in text
    assert (
        "| `FakeReach` | amp | maskable_ppo | 2 | 200 (200, 200) | 20 s (20 s, 20 s) "
        "| 75% ± 35% (50%–100%) |" in text
    )
    assert "| handwritten | ppo | 2 | 1 of 2 seeds (300, –; – not reached in 300 steps) " in text
    assert (
        "| lowlevel | ppo | 2 | not reached in 300 steps | not reached in 300 steps "
        "| 0% ± 0% (0%–0%) |" in text
    )
    # low-level never reached 80%: its runs count as the 300-step budget, a lower bound
    assert "low-level / AMP env steps to 80%: at least 1.5× (goal ≥ 10×: **undetermined**" in text
    assert "AMP beats hand-written primitives in held-out success (75% vs 25%" in text
    assert (
        "AMP beats hand-written primitives on 1 of 1 tasks (goal: at least 2: **missed**)" in text
    )
    assert "| `FakeReach` | handwritten | 3/4 |" in text and "- **Not run**: x." in text
    for space, sentence in ex.SPACE_USES.items():
        assert f"- **{space}**: {sentence}" in text


def test_the_report_has_the_comparison_only_when_planned(tmp_path, repo):  # noqa: F811
    cells, notes = ex.plan_cells(_config(comparison=("FakeReach",), agents=("search",)))
    out = tmp_path / "docs" / "results.md"
    args = ("cmd", provenance(repo), tmp_path / "figs", out)
    text = report.render_report(cells, {}, *args, notes, (), "results/", FAKE_SPACES)
    assert "## What the action space buys a learner" in text and "## Robustness" not in text
    assert "FakeReachLowLevel-v1` is not registered" in text and "not run" in text
    plain = [c for c in cells if c.group != "comparison"]
    assert "buys a learner" not in report.render_report(plain, {}, *args, (), ())
