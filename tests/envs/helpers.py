"""Shared helpers of the env tests."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np


@contextlib.contextmanager
def reset_env(
    env_id: str, seed: int = 0, **kwargs: Any
) -> Iterator[tuple[gym.Env, np.ndarray, dict]]:
    """A new env (``gym.make(env_id, **kwargs)``) reset with ``seed``: ``(env, obs, info)``.

    The env is closed after the block, whatever happens in it.
    """
    env = gym.make(env_id, **kwargs)
    try:
        obs, info = env.reset(seed=seed)
        yield env, obs, info
    finally:
        env.close()
