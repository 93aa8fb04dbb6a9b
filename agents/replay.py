"""The *fixed plan* of the robustness experiments: a recorded slot sequence replayed open loop."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

from agents.base import Agent, idle_action

__all__ = ["ReplayAgent"]


class ReplayAgent(Agent):
    """Replays a fixed slot sequence per seed, open loop (the mask is not consulted).

    Once the plan is used up the agent idles: it returns a slot that is empty now (the
    env's documented no-op), or ``n_slots`` (out of range, the same no-op) when every slot
    is filled -- never a slot that could move the object after the plan has ended.

    Args:
        plans: Reset seed → the slots to execute, in order (an unknown seed gets none).
    """

    name: ClassVar[str] = "fixed plan"

    def __init__(self, plans: Mapping[int, Sequence[int]]) -> None:
        self.plans = {int(k): list(v) for k, v in plans.items()}
        self._plan: list[int] = []
        self._i = 0

    def reset(self, seed: int | None = None) -> None:
        """Start the plan recorded for this seed (an empty plan for an unknown seed)."""
        self._plan = self.plans.get(int(seed or 0), [])
        self._i = 0

    def act(self, obs: Any, info: Mapping[str, Any]) -> int:
        """The next planned slot, or a no-op once the plan is used up."""
        i, self._i = self._i, self._i + 1
        if i < len(self._plan):
            return int(self._plan[i])
        mask = info.get("action_mask")
        return -1 if mask is None else idle_action(mask)  # -1: out of range, a no-op
