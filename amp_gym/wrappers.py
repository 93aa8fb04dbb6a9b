"""Gymnasium wrappers for agents outside SB3: the action mask as part of the observation.

:class:`DictActionMask` follows RLlib's convention for action masking on its new API stack
(``ActionMaskingTorchRLModule``): the observation becomes a ``Dict`` with the env's own
observation under ``"observations"`` and the valid-action mask under ``"action_mask"``
(``Box(0, 1, (n,), float32)``, 1 = valid). The mask of an observation is the mask of that
very state (``env.action_masks()`` right after the ``reset`` or ``step`` that produced it),
so a policy that samples only where the mask is 1 never sends a masked action. The wrapper
counts the masked actions it is sent, which is how a test proves that.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

__all__ = ["DictActionMask"]


class DictActionMask(gym.Wrapper):
    """Observation ``obs`` → ``{"observations": obs, "action_mask": mask}``.

    The mask is read from ``env.unwrapped.action_masks()`` (the env contract's method) when
    the env has it, else from ``info["action_mask"]``; an env with neither is rejected.

    Args:
        env: An env with a ``Discrete(n)`` action space.

    Attributes:
        n_masked_actions: Actions received whose mask entry was 0 while some action was
            valid (a masking bug; always 0 for a correctly masked policy).
        n_no_valid_action: Actions received when no action was valid (the env's documented
            no-op; not the policy's fault).
        n_actions_received: All actions received since construction.

    Raises:
        TypeError: The action space is not ``Discrete``, or the observation space is a
            ``Dict`` already (nothing to wrap into).
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        if not isinstance(env.action_space, spaces.Discrete):
            raise TypeError(
                f"DictActionMask: needs a Discrete action space, got {env.action_space}"
            )
        if isinstance(env.observation_space, spaces.Dict):
            raise TypeError("DictActionMask: the observation space is a Dict already")
        self._n = int(env.action_space.n)
        self._start = int(env.action_space.start)
        self.observation_space = spaces.Dict(
            {
                "observations": env.observation_space,
                "action_mask": spaces.Box(0.0, 1.0, (self._n,), dtype=np.float32),
            }
        )
        self._mask = np.zeros(self._n, dtype=np.float32)
        self.n_masked_actions = 0
        self.n_no_valid_action = 0
        self.n_actions_received = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Reset the env; the observation carries the first state's mask."""
        obs, info = self.env.reset(seed=seed, options=options)
        return self._wrap(obs, info), info

    def step(
        self, action: Any
    ) -> tuple[dict[str, np.ndarray], SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the env, counting a masked action first; the observation carries the new mask."""
        self._count(action)
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._wrap(obs, info), reward, terminated, truncated, info

    def action_masks(self) -> NDArray[np.bool_]:
        """Bool, shape ``(n,)``: the mask of the last observation (MaskablePPO's hook)."""
        return self._mask > 0.5

    def _wrap(self, obs: Any, info: dict[str, Any]) -> dict[str, np.ndarray]:
        self._mask = self._read_mask(info)
        return {"observations": obs, "action_mask": self._mask.copy()}

    def _read_mask(self, info: dict[str, Any]) -> NDArray[np.float32]:
        read = getattr(self.env.unwrapped, "action_masks", None)
        if callable(read):
            mask = read()
        elif "action_mask" in info:
            mask = info["action_mask"]
        else:
            raise TypeError(
                "DictActionMask: the env has no action_masks() and no info['action_mask']"
            )
        mask = np.asarray(mask, dtype=np.float32).reshape(-1)
        if mask.shape != (self._n,):
            raise ValueError(
                f"DictActionMask: the mask has shape {mask.shape}, the action space {self._n}"
            )
        return mask

    def _count(self, action: Any) -> None:
        self.n_actions_received += 1
        if not self._mask.any():
            self.n_no_valid_action += 1
            return
        index = int(np.asarray(action).reshape(-1)[0]) - self._start
        if not 0 <= index < self._n or self._mask[index] < 0.5:
            self.n_masked_actions += 1
