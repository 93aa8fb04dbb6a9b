"""Vector envs of the real tasks: masks per sub-env, and the mask after an autoreset.

Gymnasium 1.x (``make_vec``, autoreset mode NEXT_STEP: the step after the last one of an
episode resets that sub-env and ignores its action) and SB3's ``SubprocVecEnv`` (resets in
the same step) both have to hand the agent the *new* episode's mask after a reset, which is
what MaskablePPO reads through ``env_method("action_masks")``. Each sub-env is compared
with a twin single env stepped with the same actions and reset the same way.
"""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401  (registers the ids)
from agents.rollout import make_env

pytestmark = pytest.mark.sim

ENV_ID = "amp_gym/PushBox-v1"
_STEPS = 2  # episode length of these tests (max_episode_steps), so that resets come fast


def _first_valid(masks: np.ndarray) -> np.ndarray:
    return np.array([int(np.flatnonzero(m)[0]) if m.any() else 0 for m in masks])


def test_make_vec_async_masks_per_sub_env_and_after_autoreset():
    assert gym.envs.registration.registry[ENV_ID].max_episode_steps > _STEPS
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="async", max_episode_steps=_STEPS)
    twins = [gym.make(ENV_ID, max_episode_steps=_STEPS) for _ in range(2)]
    try:
        assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
        obs, infos = envs.reset(seed=[11, 12])
        twin_obs = [t.reset(seed=s)[0] for t, s in zip(twins, (11, 12), strict=True)]
        masks = np.stack(envs.call("action_masks"))
        assert masks.shape == (2, envs.single_action_space.n)
        pending_reset = [False, False]
        n_autoresets = 0
        for _ in range(2 * _STEPS + 2):
            np.testing.assert_array_equal(masks, infos["action_mask"])
            for i, twin in enumerate(twins):
                np.testing.assert_array_equal(masks[i], twin.unwrapped.action_masks())
                np.testing.assert_array_equal(obs[i], twin_obs[i])
            actions = _first_valid(masks)
            obs, _, terminated, truncated, infos = envs.step(actions)
            for i, twin in enumerate(twins):
                if pending_reset[i]:  # NEXT_STEP: this step reset sub-env i, action ignored
                    twin_obs[i] = twin.reset()[0]
                    n_autoresets += 1
                    pending_reset[i] = False
                else:
                    twin_obs[i], _, te, tr, _ = twin.step(actions[i])
                    assert (te, tr) == (terminated[i], truncated[i])
                    pending_reset[i] = bool(te or tr)
            masks = np.stack(envs.call("action_masks"))
        assert n_autoresets >= 2  # both sub-envs went through an autoreset and were checked
    finally:
        envs.close()
        for twin in twins:
            twin.close()


@pytest.mark.rl
def test_sb3_subproc_vec_env_masks_after_reset_belong_to_the_new_episode():
    pytest.importorskip("sb3_contrib")
    from sb3_contrib.common.maskable.utils import get_action_masks
    from stable_baselines3.common.vec_env import SubprocVecEnv

    make = functools.partial(make_env, ENV_ID, {"max_episode_steps": _STEPS})
    vec = SubprocVecEnv([make, make])
    twins = [make(), make()]
    try:
        vec.seed(21)
        vec.reset()
        for i, twin in enumerate(twins):
            twin.reset(seed=21 + i)  # SB3 seeds sub-env i with seed + i
        n_resets = 0
        for _ in range(2 * _STEPS):
            masks = get_action_masks(vec)  # MaskablePPO's read: env_method("action_masks")
            for i, twin in enumerate(twins):
                np.testing.assert_array_equal(masks[i], twin.unwrapped.action_masks())
            actions = _first_valid(masks)
            _, _, dones, _ = vec.step(actions)
            for i, twin in enumerate(twins):
                _, _, te, tr, _ = twin.step(actions[i])
                assert bool(te or tr) == dones[i]
                if dones[i]:  # SB3 reset sub-env i within this step: twin does the same
                    twin.reset()
                    n_resets += 1
        np.testing.assert_array_equal(
            get_action_masks(vec), np.stack([t.unwrapped.action_masks() for t in twins])
        )
        assert n_resets >= 2
    finally:
        vec.close()
        for twin in twins:
            twin.close()
