"""Slot restriction of the agents (``slots=`` → ``agents.base.allowed_slots``) and the
``--agent-kwargs`` flag of ``amp-gym rollout`` that carries it from the command line."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from agents import GreedyAgent, SearchAgent, make_agent
from agents.base import allowed_slots, idle_action
from agents.rollout import parse_env_kwargs, run_rollouts
from amp_gym.cli import main
from amp_gym.errors import InvalidOption
from tests.agents.conftest import FAKE_ID

# The fake env's slots, in action order (tests/agents/fake_env.py).
NAMES = (
    "west/+x",
    "southwest/+x+y",
    "south/+y",
    "southeast/-x+y",
    "east/-x",
    "northeast/-x-y",
    "north/-y",
    "northwest/+x-y",
)


def test_fake_env_slot_names_are_the_ones_these_tests_assume(fake):
    assert tuple(fake.unwrapped.slot_names) == NAMES


# -- allowed_slots ---------------------------------------------------------------------


def test_no_patterns_means_no_restriction(fake):
    assert allowed_slots(fake, None) is None


@pytest.mark.parametrize(
    ("patterns", "expected"),
    [
        (["west/*"], [0]),
        (["*west/*"], [0, 1, 7]),  # shell wildcards, not prefixes
        (["west/*", "east/*"], [0, 4]),  # a union of patterns
        (["*/+x"], [0]),  # the motion half of the name
        (["south*/+?"], [2]),  # "?" is one character
        (["*/*+y"], [1, 2, 3]),  # "*" also matches nothing
        (["north/-y", "north/-y"], [6]),  # repeats change nothing
    ],
)
def test_patterns_select_exactly_the_matching_slots(fake, patterns, expected):
    mask = allowed_slots(fake, patterns)
    assert mask.dtype == bool and mask.shape == (len(NAMES),)
    assert list(np.flatnonzero(mask)) == expected


def test_a_single_string_is_one_pattern_not_its_characters(fake):
    # iterating "west/*" would give the patterns "w", "e", ..., "*": every slot
    assert list(np.flatnonzero(allowed_slots(fake, "west/*"))) == [0]


def test_matching_is_case_sensitive(fake):
    with pytest.raises(ValueError, match="no slot matches"):
        allowed_slots(fake, ["WEST/*"])


def test_no_match_names_the_patterns_and_the_slots(fake):
    with pytest.raises(ValueError, match=r"no slot matches \['grasp\*'\]; slots are \['west/\+x'"):
        allowed_slots(fake, ["grasp*"])


def test_an_env_without_slot_names_is_refused():
    env = gym.make("CartPole-v1")
    with pytest.raises(ValueError, match="has no slot_names"):
        allowed_slots(env, ["*"])
    env.close()


# -- greedy and search honour the restriction -----------------------------------------


def _info(progress, mask=None):
    n = len(progress)
    return {
        "action_mask": np.ones(n, dtype=bool) if mask is None else np.asarray(mask, dtype=bool),
        "slot_progress": np.asarray(progress, dtype=np.float64),
    }


def test_greedy_takes_the_best_allowed_slot_not_the_best_slot(fake):
    agent = GreedyAgent(fake, slots=["south/*", "north/*"])  # slots 2 and 6
    progress = [0.9, 0.8, 0.1, 0.7, 0.6, 0.5, 0.3, 0.95]
    assert agent.act(None, _info(progress)) == 6
    assert GreedyAgent(fake).act(None, _info(progress)) == 7  # unrestricted: the best


def test_greedy_skips_an_allowed_slot_that_is_masked(fake):
    agent = GreedyAgent(fake, slots=["south/*", "north/*"])
    progress = [0.9, 0.8, 0.1, 0.7, 0.6, 0.5, 0.3, 0.95]
    mask = [True] * 6 + [False, True]  # slot 6 empty
    assert agent.act(None, _info(progress, mask)) == 2


def test_greedy_with_no_allowed_valid_slot_idles_instead_of_taking_slot_0(fake):
    agent = GreedyAgent(fake, slots=["south/*"])
    mask = [True, True, False, True, True, True, True, True]  # slot 0 filled, slot 2 not
    assert agent.act(None, _info([0.5] * 8, mask)) == 2  # an empty slot: a no-op
    assert agent.act(None, _info([0.5] * 8, [True] * 8)) == 2  # allowed and valid
    agent = GreedyAgent(fake, slots=["south/*"])
    full_but_south = [True, True, False, True, True, True, True, True]
    assert agent.act(None, _info([0.5] * 8, full_but_south)) != 0


def test_idle_action_is_an_empty_slot_or_out_of_range():
    assert idle_action(np.array([True, False, False])) == 1
    assert idle_action(np.ones(3, dtype=bool)) == 3


def test_an_unrestricted_agent_with_no_valid_slot_keeps_slot_0(fake):
    assert GreedyAgent(fake).act(None, _info([0.5] * 8, [False] * 8)) == 0


def _restricted_episode(name):
    """Greedy or search restricted to ``north/*`` on the fake env, where it is often empty."""
    env = gym.make(FAKE_ID, p_empty=0.6)
    agent = make_agent(name, env, seed=0, slots=["north/*"])
    executed = []
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        agent.reset(seed)
        for _ in range(10):
            obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
            if not info["invalid_action"]:
                executed.append(info["placement"])
            if terminated or truncated:
                break
    agent.close()
    env.close()
    return executed


def test_restricted_greedy_never_executes_a_disallowed_slot():
    executed = _restricted_episode("greedy")
    assert executed and set(executed) == {"north"}


def test_restricted_search_never_executes_a_disallowed_slot():
    executed = _restricted_episode("search")
    assert executed and set(executed) == {"north"}


class _StepLog(gym.Wrapper):
    """Records every action stepped on the unwrapped env (the search's simulations too)."""

    def __init__(self, env):
        super().__init__(env)
        self.stepped: list[int] = []
        base = env.unwrapped
        inner = base.step

        def step(action):
            self.stepped.append(int(action))
            return inner(action)

        base.step = step


def test_search_never_simulates_a_slot_outside_the_restriction():
    env = _StepLog(gym.make(FAKE_ID, p_empty=0.0))
    agent = SearchAgent(env, max_nodes=16, slots=["west/*", "south/*"])
    obs, info = env.reset(seed=3)
    agent.reset(3)
    for _ in range(6):
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        if terminated or truncated:
            break
    assert len(env.stepped) > 6  # the search simulated children, not only the real steps
    assert set(env.stepped) <= {0, 2}
    agent.close()
    env.close()


def test_unrestricted_search_does_use_other_slots():
    """The control of the test above: without ``slots`` the same search uses more slots."""
    env = _StepLog(gym.make(FAKE_ID, p_empty=0.0))
    agent = SearchAgent(env, max_nodes=16)
    obs, info = env.reset(seed=3)
    agent.reset(3)
    env.step(agent.act(obs, info))
    assert not set(env.stepped) <= {0, 2}
    agent.close()
    env.close()


def test_the_restriction_reaches_the_agent_through_make_agent(fake):
    agent = make_agent("search", fake, slots=["east/*"])
    assert list(np.flatnonzero(agent.allowed)) == [4]
    agent.close()


# -- --agent-kwargs ---------------------------------------------------------------------


def test_agent_kwargs_values_are_python_literals():
    got = parse_env_kwargs(
        ["max_nodes:5", "reuse_tree:False", "slots:['west/*', 'south/*']", "slots_word:west/*"],
        flag="--agent-kwargs",
    )
    assert got == {
        "max_nodes": 5,
        "reuse_tree": False,
        "slots": ["west/*", "south/*"],
        "slots_word": "west/*",  # not a literal: kept as a string
    }


def test_agent_kwargs_errors_name_the_flag():
    with pytest.raises(InvalidOption, match="--agent-kwargs: expected key:value, got 'oops'"):
        parse_env_kwargs(["oops"], flag="--agent-kwargs")


def test_run_rollouts_passes_agent_kwargs_to_the_agent():
    report = run_rollouts(
        FAKE_ID, "greedy", n_episodes=3, seed=0, agent_kwargs={"slots": ["west/*", "south/*"]}
    )
    assert report.slots and set(report.slots) <= {"west/+x", "south/+y"}


@pytest.mark.parametrize("value", ["west/*", "['west/*']"])
def test_rollout_cli_agent_kwargs_restrict_the_slots(capsys, value):
    code = main(
        ["rollout", "--env", FAKE_ID, "--agent", "greedy", "--episodes", "3", "--quiet",
         "--agent-kwargs", f"slots:{value}"]
    )  # fmt: skip
    captured = capsys.readouterr()
    assert code == 0, captured.err
    data = json.loads(captured.out)
    assert data["slots"] and set(data["slots"]) == {"west/+x"}
    unrestricted = run_rollouts(FAKE_ID, "greedy", n_episodes=3, seed=0)
    assert set(unrestricted.slots) != {"west/+x"}  # so the flag made the difference


def test_rollout_cli_agent_kwargs_reach_the_search_budget(capsys, monkeypatch):
    import agents

    seen = {}
    real = agents.make_agent

    def spy(name, env, seed=None, **kwargs):
        seen.update(kwargs)
        return real(name, env, seed=seed, **kwargs)

    monkeypatch.setattr(agents, "make_agent", spy)
    code = main(
        ["rollout", "--env", FAKE_ID, "--agent", "search", "--episodes", "1", "--quiet",
         "--agent-kwargs", "max_nodes:3", "branching:2", "slots:['west/*','east/*']"]
    )  # fmt: skip
    assert code == 0, capsys.readouterr().err
    assert seen == {"max_nodes": 3, "branching": 2, "slots": ["west/*", "east/*"]}


def test_rollout_cli_agent_kwargs_with_a_pattern_that_matches_nothing_exit_2(capsys):
    code = main(
        ["rollout", "--env", FAKE_ID, "--agent", "greedy", "--agent-kwargs", "slots:grasp*"]
    )
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert "no slot matches ['grasp*']" in captured.err
