"""Env snapshots for search agents: what one holds, and the store of them by token."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from amp_gym.envs.slots import SlotFill
from amp_gym.errors import InvalidOption

__all__ = ["EnvSnapshot", "SnapshotStore"]


@dataclass(frozen=True, eq=False)
class EnvSnapshot:
    """Everything :meth:`~amp_gym.envs.base.PrimitiveEnv.restore_state` puts back.

    Attributes:
        world: The world's state id (:meth:`World.save_state <amp_gym.sim.World.save_state>`).
        n_steps: Steps of the episode so far.
        task: The task's episode state (:meth:`Task.get_state
            <amp_gym.envs.task.Task.get_state>`).
        rng: The state of the env's ``np_random`` bit generator (a copy).
        fills: What each slot held.
        obs: The observation, float32 (a copy).
        info: The info of the last step or reset (a copy).
        distance: The goal distance the next step's progress is measured from (m).
        holding: ``(placement name, fingertips)`` holding the object, or None.
    """

    world: int
    n_steps: int
    task: Mapping[str, Any]
    rng: Mapping[str, Any]
    fills: list[SlotFill] | None
    obs: np.ndarray
    info: Mapping[str, Any]
    distance: float
    holding: tuple[str, tuple[int, ...]] | None


class SnapshotStore:
    """Snapshots by token: tokens count up and are never reused within an env."""

    def __init__(self) -> None:
        self._snapshots: dict[int, EnvSnapshot] = {}
        self._next_token = 0

    def add(self, snapshot: EnvSnapshot) -> int:
        """Keep a snapshot; returns its token."""
        token = self._next_token
        self._next_token += 1
        self._snapshots[token] = snapshot
        return token

    def get(self, token: int) -> EnvSnapshot:
        """The snapshot of a token.

        Raises:
            InvalidOption: Unknown or removed token.
        """
        if token not in self._snapshots:
            raise InvalidOption(
                f"token: expected a token of save_state not removed since the last reset, "
                f"got {token!r}"
            )
        return self._snapshots[token]

    def pop(self, token: int) -> EnvSnapshot:
        """Forget a snapshot and return it (raises as :meth:`get`)."""
        snapshot = self.get(token)
        del self._snapshots[token]
        return snapshot

    def clear(self) -> list[EnvSnapshot]:
        """Forget every snapshot; returns them (their world states are the caller's)."""
        dropped = list(self._snapshots.values())
        self._snapshots.clear()
        return dropped
