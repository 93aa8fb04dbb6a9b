"""SB3 agents (SB3 tiny budgets): train, save, load, same actions; algorithm detection."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from agents import SB3Agent, algo_class, detect_algo, make_agent
from amp_gym.errors import InvalidOption
from tests.agents.conftest import FAKE_ID

pytestmark = pytest.mark.rl

_TINY = {
    "maskable_ppo": {"n_steps": 64, "batch_size": 32, "n_epochs": 2},
    "ppo": {"n_steps": 64, "batch_size": 32, "n_epochs": 2},
    "dqn": {"learning_starts": 32, "buffer_size": 500, "train_freq": 4},
}


def tiny_model(env, algo="maskable_ppo"):
    """An untrained SB3 model with the tiny budget's settings."""
    return algo_class(algo)("MlpPolicy", env, seed=0, device="cpu", **_TINY[algo])


def actions_of(agent, seed, n_episodes=2):
    env = gym.make(FAKE_ID)
    out = []
    for i in range(n_episodes):
        obs, info = env.reset(seed=seed + i)
        agent.reset(seed + i)
        done = False
        while not done:
            a = agent.act(obs, info)
            out.append(a)
            obs, _, terminated, truncated, info = env.step(a)
            done = terminated or truncated
    env.close()
    return out


@pytest.mark.parametrize("algo", ["maskable_ppo", "ppo", "dqn"])
def test_tiny_model_saves_loads_and_gives_the_same_actions(tmp_path, algo):
    env = gym.make(FAKE_ID)
    model = tiny_model(env, algo)
    model.learn(total_timesteps=128)
    path = tmp_path / f"{algo}.zip"
    model.save(path)
    assert detect_algo(path) == algo

    original = SB3Agent(model)
    loaded = make_agent(str(path), env, seed=0)
    assert isinstance(loaded, SB3Agent) and loaded.uses_masks == (algo == "maskable_ppo")
    assert actions_of(original, seed=5) == actions_of(loaded, seed=5)
    again = make_agent(str(path), env, seed=0)
    assert actions_of(loaded, seed=5) == actions_of(again, seed=5)
    env.close()


def test_stochastic_actions_repeat_for_the_same_seed(tmp_path):
    env = gym.make(FAKE_ID)
    model = tiny_model(env)
    model.save(tmp_path / "m")
    a = make_agent(str(tmp_path / "m.zip"), env, deterministic=False)
    b = make_agent(str(tmp_path / "m"), env, deterministic=False)  # SB3 adds the .zip
    assert actions_of(a, seed=3) == actions_of(b, seed=3)
    env.close()


def test_maskable_agent_only_picks_valid_slots_and_noops_on_an_empty_mask(tmp_path):
    env = gym.make(FAKE_ID)
    model = tiny_model(env)
    agent = SB3Agent(model)
    obs, info = env.reset(seed=0)
    for _ in range(20):
        mask = np.zeros(8, dtype=bool)
        mask[np.random.default_rng(0).integers(8)] = True
        a = agent.act(obs, {**info, "action_mask": mask})
        assert mask[a]
    assert agent.act(obs, {**info, "action_mask": np.zeros(8, dtype=bool)}) == 0
    env.close()


def test_a_model_for_another_action_space_is_refused(tmp_path):
    model = algo_class("ppo")("MlpPolicy", "CartPole-v1", device="cpu", n_steps=64, batch_size=32)
    model.save(tmp_path / "cartpole.zip")
    env = gym.make(FAKE_ID)
    with pytest.raises(InvalidOption, match="was trained for action space Discrete\\(2\\)"):
        make_agent(str(tmp_path / "cartpole.zip"), env)
    env.close()


def test_unknown_algo_names_the_choices():
    with pytest.raises(InvalidOption, match="expected one of maskable_ppo, ppo, dqn, got 'a2c'"):
        algo_class("a2c")
