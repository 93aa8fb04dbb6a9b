"""Greedy agent: the paper's ranking, argmax of ``info["slot_progress"]`` over the mask.

``slot_progress`` is the unit ranked twist of each slot's primitive (its certificate, or for
a mode without strict rows the projection of the slot's motion onto its velocity subspace)
dotted with the desired object twist towards the goal (env contract); AMP §8.3 ranks
primitives the same way.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from agents.base import (
    Agent,
    action_mask,
    allowed_slots,
    idle_action,
    n_actions_of,
    no_valid_action,
)

__all__ = ["GreedyAgent", "rank_slots"]


class GreedyAgent(Agent):
    """Executes the valid slot with the highest progress; ties go to the lowest index.

    Deterministic: the same ``info`` always gives the same action.

    Args:
        env: The env (only its ``Discrete`` action space is read).
        seed: Unused (the agent is deterministic); accepted for a uniform signature.
        slots: Only consider slots whose name matches one of these patterns (shell
            wildcards, e.g. ``["top*"]`` for press-pulls only); ``None``: every slot.
    """

    name: ClassVar[str] = "greedy"

    def __init__(
        self, env: gym.Env, seed: int | None = None, slots: Sequence[str] | None = None
    ) -> None:
        self.n_actions = n_actions_of(env)
        self.allowed = allowed_slots(env, slots)

    def act(self, obs: Any, info: Mapping[str, Any]) -> int:
        """The best-ranked valid slot (a no-op when no allowed slot is valid)."""
        return greedy_action(info, self.n_actions, self.allowed)

    def __repr__(self) -> str:
        return f"GreedyAgent(n_actions={self.n_actions})"


def greedy_action(
    info: Mapping[str, Any], n_actions: int, allowed: NDArray[np.bool_] | None = None
) -> int:
    """The best-ranked valid allowed slot, or a no-op when there is none.

    Args:
        info: An info dict of the env contract.
        n_actions: Number of slots ``n_slots``.
        allowed: Bool mask, shape ``(n_slots,)``, of the slots the agent may use; None: all.

    Returns:
        A slot index; the no-op is :func:`~agents.base.no_valid_action` without a
        restriction, else :func:`~agents.base.idle_action` (never a filled, disallowed slot).
    """
    order = rank_slots(info, n_actions, allowed)
    if order.size:
        return int(order[0])
    if allowed is None:
        return no_valid_action()
    return idle_action(action_mask(info, n_actions))


def rank_slots(
    info: Mapping[str, Any], n_actions: int, allowed: NDArray[np.bool_] | None = None
) -> NDArray[np.intp]:
    """Valid slots ordered by decreasing ``slot_progress`` (stable: ties by index).

    Args:
        info: An info dict of the env contract. Without ``slot_progress`` every valid
            slot ranks equal (index order).
        n_actions: Number of slots ``n_slots``.
        allowed: Bool mask, shape ``(n_slots,)``, of the slots the agent may use.

    Returns:
        Slot indices, shape ``(n_valid,)``.
    """
    mask = action_mask(info, n_actions)
    if allowed is not None:
        mask = mask & allowed
    progress = info.get("slot_progress")
    if progress is None:
        score = np.zeros(n_actions)
    else:
        score = np.asarray(progress, dtype=np.float64).reshape(-1)
        if score.shape != (n_actions,):
            raise ValueError(f'info["slot_progress"]: shape {score.shape}, expected ({n_actions},)')
        score = np.where(np.isnan(score), -np.inf, score)
    valid = np.flatnonzero(mask)
    return valid[np.argsort(-score[valid], kind="stable")]
