"""The one interface every agent implements: ``reset(seed)`` and ``act(obs, info) -> int``.

Agents see the env only through the Gymnasium API and the env ↔ agent contract
(``docs/env_contract.md``): the ``info`` keys of every ``reset`` and ``step``, and, for
search, ``save_state``/``restore_state``/``remove_state`` on ``env.unwrapped``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from fnmatch import fnmatchcase
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "Agent",
    "action_mask",
    "allowed_slots",
    "idle_action",
    "n_actions_of",
    "no_valid_action",
]


class Agent(ABC):
    """A policy over the slots of an amp_gym ``Discrete(n_slots)`` action space.

    The rollout loop is::

        obs, info = env.reset(seed=s)
        agent.reset(seed=s)
        while not done:
            action = agent.act(obs, info)
            obs, reward, terminated, truncated, info = env.step(action)

    Attributes:
        name: Short name used in tables and on the command line (``"greedy"``).
    """

    name: ClassVar[str] = "agent"

    def reset(self, seed: int | None = None) -> None:  # noqa: B027 (optional hook)
        """Start a new episode.

        Args:
            seed: Reseeds the agent's own ``np.random.Generator`` when given; ``None``
                continues the current stream.
        """

    @abstractmethod
    def act(self, obs: Any, info: Mapping[str, Any]) -> int:
        """The slot to execute next.

        Args:
            obs: The observation returned by the last ``reset`` or ``step``.
            info: The info dict returned with it (env contract keys).

        Returns:
            An action in ``range(n_slots)``. When no slot is valid the agent still returns
            an action; the env turns it into a documented no-op.
        """

    def close(self) -> None:  # noqa: B027 (optional hook)
        """Release what the agent holds (snapshots, models); the default holds nothing."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


def action_mask(info: Mapping[str, Any], n_actions: int) -> NDArray[np.bool_]:
    """The valid-slot mask of an info dict.

    Args:
        info: An info dict of the env contract; ``info["action_mask"]`` is used when
            present, else every slot counts as valid.
        n_actions: Number of slots ``n_slots``.

    Returns:
        Bool mask, shape ``(n_slots,)``.

    Raises:
        ValueError: The mask in ``info`` does not have shape ``(n_slots,)``.
    """
    mask = info.get("action_mask")
    if mask is None:
        return np.ones(n_actions, dtype=bool)
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != (n_actions,):
        raise ValueError(
            f'info["action_mask"]: shape {mask.shape}, expected ({n_actions},) '
            f"for Discrete({n_actions})"
        )
    return mask


def no_valid_action() -> int:
    """The action returned when the mask is empty: slot 0 (the env makes it a no-op)."""
    return 0


def idle_action(mask: NDArray[np.bool_]) -> int:
    """A no-op for an agent that may not use any of the valid slots (a ``slots=`` restriction).

    :func:`no_valid_action` (slot 0) is a no-op only when slot 0 is empty; a restricted
    agent whose allowed slots are all empty must not execute slot 0 when it is filled.

    Args:
        mask: The valid-slot mask, shape ``(n_slots,)``.

    Returns:
        The first empty slot, or ``n_slots`` (out of range) when every slot is filled: the
        env contract makes both a no-op with ``info["invalid_action"] = True``.
    """
    empty = np.flatnonzero(~np.asarray(mask, dtype=bool))
    return int(empty[0]) if empty.size else int(np.size(mask))


def n_actions_of(env: gym.Env) -> int:
    """Number of slots of an env's ``Discrete(n_slots)`` action space.

    Raises:
        TypeError: The action space is not ``Discrete``.
    """
    space = env.action_space
    if not isinstance(space, gym.spaces.Discrete):
        raise TypeError(f"agents need a Discrete(n_slots) action space, got {space}")
    return int(space.n)


def allowed_slots(env: gym.Env, patterns: Sequence[str] | None) -> NDArray[np.bool_] | None:
    """Slots whose name matches one of ``patterns`` (shell wildcards, e.g. ``"top*"``).

    Args:
        env: The env; its ``unwrapped.slot_names`` (``"<placement>/<motion>"``) are matched.
        patterns: Patterns, or ``None`` for every slot.

    Returns:
        Bool mask, shape ``(n_slots,)``, or ``None`` when ``patterns`` is ``None``.

    Raises:
        ValueError: The env has no ``slot_names``, or no slot matches.
    """
    if patterns is None:
        return None
    if isinstance(patterns, str):
        patterns = [patterns]
    names = getattr(env.unwrapped, "slot_names", None)
    if names is None:
        raise ValueError("allowed slots: env.unwrapped has no slot_names")
    mask = np.array([any(fnmatchcase(n, p) for p in patterns) for n in names], dtype=bool)
    if not mask.any():
        raise ValueError(
            f"allowed slots: no slot matches {list(patterns)}; slots are {list(names)}"
        )
    return mask
