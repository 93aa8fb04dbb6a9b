"""Uniformly random agent over the valid slots: the baseline every other agent must beat."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from agents.base import Agent, action_mask, n_actions_of, no_valid_action

__all__ = ["RandomAgent"]


class RandomAgent(Agent):
    """Picks a slot uniformly among those ``info["action_mask"]`` marks valid.

    Args:
        env: The env (only its ``Discrete`` action space is read).
        seed: Seed of the agent's own ``np.random.Generator``.
    """

    name: ClassVar[str] = "random"

    def __init__(self, env: gym.Env, seed: int | None = None) -> None:
        self.n_actions = n_actions_of(env)
        self.rng = np.random.default_rng(seed)

    def reset(self, seed: int | None = None) -> None:
        """Reseed the generator when ``seed`` is given."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)

    def act(self, obs: Any, info: Mapping[str, Any]) -> int:
        """A uniformly random valid slot (slot 0 when none is valid)."""
        valid = np.flatnonzero(action_mask(info, self.n_actions))
        if valid.size == 0:
            return no_valid_action()
        return int(self.rng.choice(valid))

    def __repr__(self) -> str:
        return f"RandomAgent(n_actions={self.n_actions})"
