"""FakeReach in the comparison's two baseline action spaces: hand-written slots, low-level control.

Stand-ins for ``amp_gym/<Task>HandWritten-v1`` and ``amp_gym/<Task>LowLevel-v1`` (issue 12)
so that the comparison's cells can be trained and evaluated in seconds. The
:func:`registered` fixture helper registers them as ``amp_gym/FakeReachHandWritten-v1`` and
``amp_gym/FakeReachLowLevel-v1`` (the ids :data:`agents.experiments.SPACES` makes for the task
``FakeReach``) and removes them afterwards, so the registry of other tests is untouched.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from tests.agents.fake_env import MAX_EPISODE_STEPS, FakeReachEnv

__all__ = ["IDS", "FakeReachHandWrittenEnv", "FakeReachLowLevelEnv", "registered"]

IDS = {
    "handwritten": "amp_gym/FakeReachHandWritten-v1",
    "lowlevel": "amp_gym/FakeReachLowLevel-v1",
}


class FakeReachHandWrittenEnv(gym.Env):
    """FakeReach's slots, every one always executed (no mask, ``p_empty=0``).

    The observation, reward and snapshots are FakeReach's; ``info`` has no
    ``action_mask`` and the class no ``action_masks()``. A move that would leave the arena
    is still a no-op (the arena's wall stops it).
    """

    metadata = FakeReachEnv.metadata

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        self._env = FakeReachEnv(render_mode, p_empty=0.0, **kwargs)
        self.render_mode = render_mode
        self.action_space = self._env.action_space
        self.observation_space = self._env.observation_space
        self.slot_names = self._env.slot_names

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        obs, info = self._env.reset(seed=seed, options=options)
        return obs, _unmasked(info)

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self._env.step(action)
        return obs, reward, terminated, truncated, _unmasked(info)

    def render(self) -> np.ndarray | None:
        return self._env.render()

    def save_state(self) -> int:
        """FakeReach's snapshot."""
        return self._env.save_state()

    def restore_state(self, token: int) -> None:
        """Back to a snapshot."""
        self._env.restore_state(token)

    def remove_state(self, token: int) -> None:
        """Forget a snapshot."""
        self._env.remove_state(token)


class FakeReachLowLevelEnv(gym.Env):
    """The point of FakeReach driven by a velocity: ``Box(-1, 1, (2,))`` times ``step_size``.

    Observation (float32, shape ``(4,)``): point / arena, (goal - point) / (2 arena). Dense
    reward ``10 × progress (m) - 0.01`` per step, ``+10`` on success (within
    ``goal_tolerance``), which terminates. It renders nothing.
    """

    metadata = {"render_modes": [], "render_fps": 4}

    def __init__(self, render_mode: str | None = None, step_size: float = 0.1,
                 goal_tolerance: float = 0.1, arena: float = 1.0) -> None:  # fmt: skip
        self.render_mode = render_mode
        self.step_size, self.goal_tolerance, self.arena = step_size, goal_tolerance, arena
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self._pos = np.zeros(2)
        self._goal = np.zeros(2)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        lim = 0.5 * self.arena
        self._pos = self.np_random.uniform(-lim, lim, size=2)
        self._goal = self.np_random.uniform(-lim, lim, size=2)
        return self._obs(), self._info()

    def step(self, action: Any):
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(2), -1.0, 1.0)
        before = self._distance()
        self._pos = np.clip(self._pos + self.step_size * a, -self.arena, self.arena)
        info = self._info()
        reward = 10.0 * (before - self._distance()) - 0.01 + (10.0 if info["is_success"] else 0.0)
        return self._obs(), float(reward), bool(info["is_success"]), False, info

    def render(self) -> None:
        return None

    def _distance(self) -> float:
        return float(np.linalg.norm(self._goal - self._pos))

    def _obs(self) -> np.ndarray:
        rel = (self._goal - self._pos) / (2.0 * self.arena)
        return np.clip(np.concatenate([self._pos / self.arena, rel]), -1, 1).astype(np.float32)

    def _info(self) -> dict[str, Any]:
        d = self._distance()
        return {"goal_distance": d, "is_success": d <= self.goal_tolerance}


def _unmasked(info: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in info.items() if k != "action_mask"}


@contextlib.contextmanager
def registered() -> Iterator[dict[str, str]]:
    """Register :data:`IDS` for the duration of a test; yields them."""
    from gymnasium.envs.registration import registry

    classes = {"handwritten": FakeReachHandWrittenEnv, "lowlevel": FakeReachLowLevelEnv}
    for space, env_id in IDS.items():
        gym.register(env_id, entry_point=classes[space], max_episode_steps=MAX_EPISODE_STEPS)
    try:
        yield dict(IDS)
    finally:
        for env_id in IDS.values():
            registry.pop(env_id, None)
