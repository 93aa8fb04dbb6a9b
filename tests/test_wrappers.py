"""DictActionMask: RLlib's {"observations", "action_mask"} convention, and its counters."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from amp_gym.wrappers import DictActionMask
from tests.agents.conftest import FAKE_ID


def _wrapped(**kwargs) -> DictActionMask:
    return DictActionMask(gym.make(FAKE_ID, **kwargs))


def test_observation_is_the_dict_of_the_env_observation_and_the_current_mask():
    env = _wrapped()
    space = env.observation_space
    assert set(space.spaces) == {"observations", "action_mask"}
    assert space["action_mask"] == gym.spaces.Box(0.0, 1.0, (env.action_space.n,), np.float32)
    obs, info = env.reset(seed=3)
    assert space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(25):  # the mask changes every step: each obs must carry its own state's
        np.testing.assert_array_equal(obs["action_mask"], env.unwrapped.action_masks())
        np.testing.assert_array_equal(obs["action_mask"] > 0.5, info["action_mask"])
        np.testing.assert_array_equal(env.action_masks(), env.unwrapped.action_masks())
        inner = env.unwrapped._obs()
        np.testing.assert_array_equal(obs["observations"], inner)
        obs, _, terminated, truncated, info = env.step(int(rng.integers(env.action_space.n)))
        assert space.contains(obs)
        if terminated or truncated:
            obs, info = env.reset()


def test_counts_masked_actions_only_when_a_valid_action_existed():
    env = _wrapped()
    obs, _ = env.reset(seed=1)
    n_masked = n_valid = 0
    rng = np.random.default_rng(1)
    for _ in range(40):
        mask = obs["action_mask"] > 0.5
        action = int(rng.integers(env.action_space.n))
        if mask.any():
            n_masked += not mask[action]
            n_valid += bool(mask[action])
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            obs, _ = env.reset()
    assert env.n_masked_actions == n_masked > 0
    assert env.n_actions_received == 40
    assert env.n_no_valid_action == 40 - n_masked - n_valid


def test_an_empty_mask_counts_as_no_valid_action_not_as_a_masked_action():
    env = _wrapped(p_empty=1.0)
    obs, _ = env.reset(seed=0)
    assert not obs["action_mask"].any()
    env.step(0)
    assert (env.n_masked_actions, env.n_no_valid_action) == (0, 1)


def test_rejects_what_it_cannot_wrap():
    with pytest.raises(TypeError, match="Discrete"):
        DictActionMask(gym.make("Pendulum-v1"))
    with pytest.raises(TypeError, match="action_masks"):
        env = DictActionMask(gym.make("CartPole-v1"))
        env.reset(seed=0)
