"""Every agent on every real env id (PyBullet): short episodes, valid actions, clean snapshots."""

from __future__ import annotations

import numpy as np
import pytest

from agents import SB3Agent, SearchAgent, algo_class, make_agent
from tests.agents.conftest import REAL_IDS, make_real

pytestmark = pytest.mark.sim

_SHORT = 4  # steps per test episode (TimeLimit override)
_TINY_SEARCH = {"max_nodes": 3, "branching": 2}


def run_short_episode(env, agent, seed):
    obs, info = env.reset(seed=seed)
    agent.reset(seed)
    for key in ("action_mask", "slot_progress", "slot_names", "goal_distance", "is_success"):
        assert key in info, key
    steps, done = 0, False
    while not done:
        a = agent.act(obs, info)
        assert 0 <= a < env.action_space.n
        if info["action_mask"].any():
            assert info["action_mask"][a], f"{agent.name} chose masked slot {a}"
        obs, _, terminated, truncated, info = env.step(a)
        steps += 1
        done = terminated or truncated
    return steps


@pytest.mark.parametrize("env_id", REAL_IDS)
@pytest.mark.parametrize("name", ["random", "greedy", "search"])
def test_every_agent_runs_an_episode_on_every_real_env(env_id, name):
    env = make_real(env_id, max_episode_steps=_SHORT)
    agent = make_agent(name, env, seed=0, **(_TINY_SEARCH if name == "search" else {}))
    assert 1 <= run_short_episode(env, agent, seed=0) <= _SHORT
    agent.close()
    env.close()


@pytest.mark.parametrize("env_id", REAL_IDS)
def test_search_leaves_the_real_env_where_it_found_it(env_id):
    a = make_real(env_id, max_episode_steps=_SHORT)
    b = make_real(env_id, max_episode_steps=_SHORT)
    obs_a, info_a = a.reset(seed=1)
    obs_b, _ = b.reset(seed=1)
    agent = SearchAgent(a, **_TINY_SEARCH)
    for _ in range(2):
        action = agent.act(obs_a, info_a)
        obs_a, r_a, te_a, _, info_a = a.step(action)
        obs_b, r_b, te_b, _, info_b = b.step(action)
        np.testing.assert_allclose(obs_a, obs_b, atol=1e-6)
        assert r_a == pytest.approx(r_b, abs=1e-6)
        np.testing.assert_array_equal(info_a["action_mask"], info_b["action_mask"])
        if te_a:
            break
    agent.close()
    a.close()
    b.close()


@pytest.mark.rl
@pytest.mark.parametrize("env_id", REAL_IDS)
def test_tiny_maskable_ppo_on_every_real_env_saves_loads_and_repeats(env_id, tmp_path):
    env = make_real(env_id, max_episode_steps=_SHORT)
    model = algo_class("maskable_ppo")(
        "MlpPolicy", env, seed=0, device="cpu", n_steps=16, batch_size=16, n_epochs=1
    )
    model.learn(total_timesteps=16)
    model.save(tmp_path / "m.zip")
    loaded = make_agent(str(tmp_path / "m.zip"), env)
    obs, info = env.reset(seed=0)
    for _ in range(3):
        assert SB3Agent(model).act(obs, info) == loaded.act(obs, info)
        obs, _, terminated, truncated, info = env.step(loaded.act(obs, info))
        if terminated or truncated:
            break
    env.close()
