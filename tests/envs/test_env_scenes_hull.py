"""Alg. 1 equals the brute force on 100 scenes the envs produce (random agent, each task)."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.contact import scene_rows
from amp_gym.envs import ENV_IDS
from amp_gym.modes import enumerate_cs_modes
from amp_gym.scene import scene_to_dict

pytestmark = [pytest.mark.sim, pytest.mark.slow]

STEPS_PER_TASK = 24  # + the reset scene: 25 scenes per task, 100 in all


def _env_scenes(env_id: str, seed: int) -> list:
    """The snapped scenes AMP sees (``AmpRunner.read_scene``) over a random rollout."""
    rng = np.random.default_rng(seed)
    env = gym.make(env_id)
    try:
        _, info = env.reset(seed=seed)
        runner, world = env.unwrapped.runner, env.unwrapped.world
        scenes = [runner.read_scene(world)]
        for _ in range(STEPS_PER_TASK):
            allowed = np.flatnonzero(info["action_mask"])
            action = int(rng.choice(allowed)) if allowed.size else 0
            _, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                _, info = env.reset(seed=int(rng.integers(1 << 30)))
            scenes.append(runner.read_scene(world))
        assert runner.n_fallbacks == 0
    finally:
        env.close()
    return scenes


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_hull_equals_brute_on_env_scenes(env_id):
    scenes = _env_scenes(env_id, seed=0)
    assert len(scenes) == STEPS_PER_TASK + 1
    distinct = {json.dumps(scene_to_dict(s), sort_keys=True): s for s in scenes}
    for scene in distinct.values():
        if not scene.n_contacts:
            continue
        N = scene_rows(scene).N
        hull, brute = enumerate_cs_modes(N, "hull"), enumerate_cs_modes(N, "brute")
        assert dict(zip(hull.signs, hull.ranks, strict=True)) == dict(
            zip(brute.signs, brute.ranks, strict=True)
        ), scene_to_dict(scene)
