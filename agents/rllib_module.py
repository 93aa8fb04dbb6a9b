"""RLlib's PPO module with action masking, for observations made by ``DictActionMask``.

RLlib's new API stack builds its default encoder from the observation space, and has none
for a ``Dict`` (ray #44780). This module hands the default PPO module the inner
``"observations"`` space to build its networks from, and keeps the ``Dict`` as its own
space (the connectors batch the whole dict). Every forward pass (exploration, inference,
training) and the value function split the batch: the networks see ``"observations"``,
and the policy logits of the actions whose ``"action_mask"`` is 0 are replaced by the
smallest float, so sampling, the argmax, the log-probabilities and the entropy all treat
them as impossible. The batch is never modified in place (the example module pops keys
out of it, which breaks when the learner passes the same batch twice).

When no action is valid every logit is the same and the action is uniform: the env's
documented no-op for a masked action (``docs/env_contract.md``) takes it.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import torch
from ray.rllib.algorithms.ppo.torch.default_ppo_torch_rl_module import DefaultPPOTorchRLModule
from ray.rllib.core.columns import Columns

__all__ = ["MaskedPPOTorchRLModule", "split_masked_obs", "mask_logits"]

_OBS, _MASK = "observations", "action_mask"
_FLOAT_MIN = torch.finfo(torch.float32).min


class MaskedPPOTorchRLModule(DefaultPPOTorchRLModule):
    """PPO (torch) whose action distribution gives masked actions zero probability.

    Args:
        observation_space: ``Dict({"observations": Box, "action_mask": Box(0, 1, (n,))})``.
        action_space: ``Discrete(n)``.
        **kwargs: Passed to RLlib's ``DefaultPPOTorchRLModule`` (``model_config``, ...).

    Raises:
        ValueError: The observation space is not that ``Dict``.
    """

    def __init__(
        self,
        *,
        observation_space: gym.Space | None = None,
        action_space: gym.Space | None = None,
        **kwargs: Any,
    ) -> None:
        if not (
            isinstance(observation_space, gym.spaces.Dict)
            and set(observation_space.spaces) == {_OBS, _MASK}
        ):
            raise ValueError(
                "MaskedPPOTorchRLModule: expected a Dict observation space with keys "
                f"'observations' and 'action_mask' (wrap the env in DictActionMask), got "
                f"{observation_space}"
            )
        super().__init__(
            observation_space=observation_space[_OBS], action_space=action_space, **kwargs
        )
        self.observation_space = observation_space  # networks were built from the inner space

    def _forward(self, batch: dict[str, Any], **kwargs: Any) -> dict[str, Any]:
        mask, inner = split_masked_obs(batch)
        return mask_logits(super()._forward(inner, **kwargs), mask)

    def _forward_train(self, batch: dict[str, Any], **kwargs: Any) -> dict[str, Any]:
        mask, inner = split_masked_obs(batch)
        return mask_logits(super()._forward_train(inner, **kwargs), mask)

    def compute_values(self, batch: dict[str, Any], embeddings: Any | None = None) -> Any:
        """Value estimates, shape (batch,), from the ``"observations"`` part of the batch."""
        if embeddings is None:
            _, batch = split_masked_obs(batch)
        return super().compute_values(batch, embeddings)


def split_masked_obs(batch: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """``(mask, batch with obs = obs["observations"])``, a shallow copy (input untouched).

    Args:
        batch: An RLlib batch whose ``"obs"`` column is the ``DictActionMask`` dict; the mask
            has shape (batch, n), 1 = valid.

    Raises:
        ValueError: The ``"obs"`` column is not such a dict.
    """
    obs = batch[Columns.OBS]
    if not (isinstance(obs, dict) and _OBS in obs and _MASK in obs):
        raise ValueError(
            "MaskedPPOTorchRLModule: the batch's obs must be a dict with 'observations' and "
            "'action_mask' (the env must be wrapped in DictActionMask)"
        )
    return obs[_MASK], {**batch, Columns.OBS: obs[_OBS]}


def mask_logits(output: dict[str, Any], mask: Any) -> dict[str, Any]:
    """Replace the logits of masked actions (mask < 0.5) by the smallest float32.

    Args:
        output: A forward pass's output with ``"action_dist_inputs"``, shape (batch, n).
        mask: Shape (batch, n), 1 = valid.

    Returns:
        The same dict, with the masked logits.
    """
    logits = output[Columns.ACTION_DIST_INPUTS]
    valid = mask.to(device=logits.device, dtype=logits.dtype) > 0.5
    output[Columns.ACTION_DIST_INPUTS] = torch.where(
        valid, logits, torch.full_like(logits, _FLOAT_MIN)
    )
    return output
