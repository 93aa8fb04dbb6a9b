"""Every agent on the fake contract env: valid actions, determinism, snapshots left clean."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from agents import AGENTS, Agent, GreedyAgent, RandomAgent, SearchAgent, make_agent, rank_slots
from amp_gym.errors import InvalidOption
from tests.agents.conftest import FAKE_ID


def run_episode(env, agent, seed):
    obs, info = env.reset(seed=seed)
    agent.reset(seed)
    actions, done, ret = [], False, 0.0
    while not done:
        a = agent.act(obs, info)
        assert isinstance(a, int)
        if info["action_mask"].any():
            assert info["action_mask"][a], f"{agent.name} chose masked slot {a}"
        actions.append(a)
        obs, r, terminated, truncated, info = env.step(a)
        ret += r
        done = terminated or truncated
    return actions, bool(info["is_success"]), ret


@pytest.mark.parametrize("name", sorted(AGENTS))
def test_every_named_agent_runs_an_episode_with_valid_actions(fake, name):
    agent = make_agent(name, fake, seed=0)
    assert isinstance(agent, Agent) and agent.name == name
    actions, _, _ = run_episode(fake, agent, seed=3)
    assert actions
    agent.close()


@pytest.mark.parametrize("name", sorted(AGENTS))
def test_same_seed_gives_the_same_actions(name):
    runs = []
    for _ in range(2):
        env = gym.make(FAKE_ID)
        agent = make_agent(name, env, seed=7)
        runs.append(run_episode(env, agent, seed=7)[0])
        agent.close()
        env.close()
    assert runs[0] == runs[1]


def test_random_agent_is_uniform_over_the_mask(fake):
    agent = RandomAgent(fake, seed=0)
    mask = np.array([False, True, False, True, True, False, False, False])
    picks = [agent.act(None, {"action_mask": mask}) for _ in range(3000)]
    counts = np.bincount(picks, minlength=8)
    assert set(np.flatnonzero(counts)) == {1, 3, 4}
    assert counts[[1, 3, 4]].min() > 850  # each ≈ 1000
    assert agent.act(None, {"action_mask": np.zeros(8, bool)}) == 0


def test_random_agent_reseeds_on_reset(fake):
    agent = RandomAgent(fake)
    info = {"action_mask": np.ones(8, bool)}
    agent.reset(5)
    a = [agent.act(None, info) for _ in range(20)]
    agent.reset(5)
    assert a == [agent.act(None, info) for _ in range(20)]


def test_greedy_takes_the_argmax_of_slot_progress_over_the_mask(fake):
    agent = GreedyAgent(fake)
    progress = np.array([0.9, 0.5, -np.inf, 0.7, 0.7, 0.1, 0.0, -0.2], dtype=np.float32)
    mask = np.array([False, True, False, True, True, True, True, True])
    info = {"action_mask": mask, "slot_progress": progress}
    assert agent.act(None, info) == 3  # 0 is masked; 3 and 4 tie: lowest index
    assert list(rank_slots(info, 8)) == [3, 4, 1, 5, 6, 7]
    assert agent.act(None, {"action_mask": np.zeros(8, bool), "slot_progress": progress}) == 0


def test_greedy_rejects_a_misshapen_progress(fake):
    with pytest.raises(ValueError, match=r'slot_progress"\]: shape \(3,\), expected \(8,\)'):
        GreedyAgent(fake).act(None, {"action_mask": np.ones(8, bool), "slot_progress": np.zeros(3)})


def test_greedy_and_search_beat_random_on_the_fake_env():
    env = gym.make(FAKE_ID)
    success = {}
    for name in ("random", "greedy", "search"):
        agent = make_agent(name, env, seed=0)
        success[name] = sum(run_episode(env, agent, seed=s)[1] for s in range(10))
        agent.close()
    env.close()
    assert success["greedy"] >= 9 and success["search"] >= 9
    assert success["random"] <= 5


def test_search_restores_the_real_state_and_frees_its_snapshots():
    a, b = gym.make(FAKE_ID), gym.make(FAKE_ID)
    obs_a, info_a = a.reset(seed=11)
    obs_b, _ = b.reset(seed=11)
    agent = SearchAgent(a, max_nodes=20, branching=3)
    for _ in range(6):
        action = agent.act(obs_a, info_a)
        # the search stepped `a` many times; stepping it now must equal stepping untouched `b`
        obs_a, r_a, te_a, tr_a, info_a = a.step(action)
        obs_b, r_b, te_b, tr_b, info_b = b.step(action)
        np.testing.assert_array_equal(obs_a, obs_b)
        assert (r_a, te_a, tr_a) == (r_b, te_b, tr_b)
        np.testing.assert_array_equal(info_a["action_mask"], info_b["action_mask"])
        if te_a:
            break
    assert agent.stats.n_sim_steps > 0
    assert a.unwrapped.n_saved_states > 0  # the reused subtree
    agent.close()
    assert a.unwrapped.n_saved_states == 0
    a.close()
    b.close()


@pytest.mark.parametrize("reuse_tree", [True, False])
def test_search_respects_its_node_budget(fake, reuse_tree):
    obs, info = fake.reset(seed=2)
    agent = SearchAgent(fake, max_nodes=5, branching=2, reuse_tree=reuse_tree)
    agent.act(obs, info)
    assert agent.stats.n_sim_steps <= 5
    if not reuse_tree:
        assert fake.unwrapped.n_saved_states == 0
    agent.reset()
    assert fake.unwrapped.n_saved_states == 0


def test_search_replans_when_the_real_step_differs_from_the_plan(fake):
    obs, info = fake.reset(seed=4)
    agent = SearchAgent(fake, max_nodes=10)
    a = agent.act(obs, info)
    other = next(i for i in np.flatnonzero(info["action_mask"]) if i != a)
    obs, _, _, _, info = fake.step(int(other))  # not what the agent asked for
    agent.act(obs, info)
    assert agent.stats.n_replans == 1
    agent.close()
    assert fake.unwrapped.n_saved_states == 0


def test_search_finds_a_way_around_a_wall_where_greedy_gets_stuck():
    env = gym.make(FAKE_ID, wall=True, p_empty=0.0)
    # the wall is x = 0 for y < 0.5: straight at the goal is blocked, over the top is free
    where = {"start": (-0.25, 0.3), "goal": (0.25, 0.3)}
    results = {}
    for agent in (GreedyAgent(env), SearchAgent(env, max_nodes=20)):
        obs, info = env.reset(seed=0, options=where)
        agent.reset(0)
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
            done = terminated or truncated
        results[agent.name] = bool(info["is_success"])
        agent.close()
    env.close()
    assert results == {"greedy": False, "search": True}


def test_search_needs_snapshots():
    env = gym.make("CartPole-v1")
    with pytest.raises(TypeError, match="lacks save_state, restore_state, remove_state"):
        SearchAgent(env)


def test_make_agent_suggests_a_name(fake):
    with pytest.raises(InvalidOption, match="unknown agent 'gredy'; did you mean \"greedy\""):
        make_agent("gredy", fake)


def test_make_agent_reports_a_missing_model(fake, tmp_path):
    with pytest.raises(InvalidOption, match="does not exist"):
        make_agent(str(tmp_path / "nope.zip"), fake)


def test_make_agent_rejects_a_file_that_is_not_a_model(fake, tmp_path):
    path = tmp_path / "junk.zip"
    path.write_text("not a zip")
    with pytest.raises(InvalidOption, match="is not a stable-baselines3 model zip"):
        make_agent(str(path), fake)


def test_make_agent_wraps_bad_keyword_arguments(fake):
    with pytest.raises(InvalidOption, match="agent 'search'"):
        make_agent("search", fake, max_nodez=3)


@pytest.mark.parametrize("name", ["greedy", "search"])
def test_slot_patterns_restrict_the_agent(fake, name):
    agent = make_agent(name, fake, seed=0, slots=["west/*", "east/*"])  # ±x pushes only
    obs, info = fake.reset(seed=1)
    agent.reset(1)
    allowed = {i for i, n in enumerate(info["slot_names"]) if n.split("/")[0] in ("west", "east")}
    for _ in range(5):
        a = agent.act(obs, info)
        if (info["action_mask"] & agent.allowed).any():
            assert a in allowed
        obs, _, terminated, truncated, info = fake.step(a)
        if terminated or truncated:
            break
    agent.close()


def test_slot_patterns_that_match_nothing_are_refused(fake):
    with pytest.raises(InvalidOption, match="no slot matches"):
        make_agent("greedy", fake, slots=["grasp*"])
