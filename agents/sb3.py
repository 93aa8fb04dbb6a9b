"""Stable-Baselines3 agents: MaskablePPO (sb3-contrib, the default), PPO and DQN.

MaskablePPO sees the action mask (``env.action_masks()``, sb3-contrib's convention); PPO
and DQN do not, and learn from the env's invalid-action penalty instead (a masked slot is a
no-op with a negative reward, ``docs/env_contract.md``). torch and SB3 are imported only
when a model is built or loaded, so ``import agents`` works without them.
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from agents.base import Agent, action_mask, no_valid_action
from amp_gym.errors import DependencyNotInstalled, InvalidOption

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

__all__ = ["ALGOS", "SB3Agent", "algo_class", "detect_algo", "model_path"]

#: Algorithm names accepted by ``train.py --algo`` and :func:`algo_class`.
ALGOS = ("maskable_ppo", "ppo", "dqn")
_INSTALL = 'run `pip install "amp_gym[rl]"`'
# policy_class.__module__ in an SB3 zip's "data" → algorithm name.
_POLICY_MODULES = {
    "sb3_contrib.common.maskable.policies": "maskable_ppo",
    "stable_baselines3.common.policies": "ppo",
    "stable_baselines3.dqn.policies": "dqn",
}


def algo_class(algo: str) -> type[BaseAlgorithm]:
    """The SB3 class of an algorithm name.

    Args:
        algo: One of :data:`ALGOS`.

    Returns:
        ``sb3_contrib.MaskablePPO``, ``stable_baselines3.PPO`` or ``stable_baselines3.DQN``.

    Raises:
        InvalidOption: ``algo`` is not one of :data:`ALGOS`.
        DependencyNotInstalled: torch, stable-baselines3 or sb3-contrib is missing.
    """
    if algo not in ALGOS:
        raise InvalidOption(f"algo: expected one of {', '.join(ALGOS)}, got {algo!r}")
    try:
        if algo == "maskable_ppo":
            from sb3_contrib import MaskablePPO

            return MaskablePPO
        from stable_baselines3 import DQN, PPO
    except ImportError as exc:
        raise DependencyNotInstalled(
            f"{algo} needs torch, stable-baselines3 and sb3-contrib ({exc.name} is not "
            f"installed), {_INSTALL}"
        ) from exc
    return PPO if algo == "ppo" else DQN


def model_path(path: str | Path) -> Path:
    """The ``.zip`` file a model path names (SB3 adds ``.zip`` when it is missing).

    Raises:
        InvalidOption: Neither ``path`` nor ``path.zip`` is a file.
    """
    p = Path(path)
    for candidate in (p, p.with_name(p.name + ".zip")):
        if candidate.is_file():
            return candidate
    raise InvalidOption(f"agent: model file {str(p)!r} does not exist")


def detect_algo(path: str | Path) -> str:
    """The algorithm of a saved SB3 model, read from the zip (no torch needed).

    Raises:
        InvalidOption: The file is missing, not an SB3 zip, or of another algorithm.
    """
    p = model_path(path)
    try:
        with zipfile.ZipFile(p) as archive:
            data = json.loads(archive.read("data"))
        module = data["policy_class"]["__module__"]
    except (zipfile.BadZipFile, KeyError, ValueError, TypeError) as exc:
        raise InvalidOption(f"agent: {str(p)!r} is not a stable-baselines3 model zip") from exc
    if module not in _POLICY_MODULES:
        raise InvalidOption(
            f"agent: {str(p)!r} holds a policy from {module}; expected one of {', '.join(ALGOS)}"
        )
    return _POLICY_MODULES[module]


class SB3Agent(Agent):
    """Acts with a trained SB3 model; MaskablePPO is given ``info["action_mask"]``.

    A PPO model of a ``Box`` action space (the low-level control baseline) acts with its
    action array, shape the space's; every other model with a slot index.

    Args:
        model: A ``MaskablePPO``, ``PPO`` or ``DQN`` instance.
        deterministic: Greedy actions (``True``) or samples from the policy.
        n_actions: Number of slots (default: the model's action space; 0 for a ``Box``).
    """

    name: ClassVar[str] = "sb3"

    def __init__(
        self, model: Any, deterministic: bool = True, n_actions: int | None = None
    ) -> None:
        self.model = model
        self.deterministic = bool(deterministic)
        self.shape: tuple[int, ...] | None = None  # a Box action's shape, None for slots
        if n_actions is None and not hasattr(model.action_space, "n"):
            self.shape = tuple(model.action_space.shape)
        self.n_actions = int(getattr(model.action_space, "n", 0) if n_actions is None else n_actions)
        self.uses_masks = type(model).__name__ == "MaskablePPO"

    @classmethod
    def load(
        cls,
        path: str | Path,
        env: Any = None,
        seed: int | None = None,
        deterministic: bool = True,
        device: str = "cpu",
    ) -> SB3Agent:
        """Load a model saved by ``model.save(PATH)`` / ``train.py``.

        Args:
            path: The model file (``PATH.zip`` or ``PATH``).
            env: The env it will act in; its action space must match the model's.
            seed: Seed for stochastic actions (``deterministic=False``).
            deterministic: See the class.
            device: torch device.

        Raises:
            InvalidOption: Missing or foreign file, or an action space that does not match.
            DependencyNotInstalled: torch or SB3 is missing.
        """
        p = model_path(path)
        algo = detect_algo(p)
        model = algo_class(algo).load(p, device=device)
        if env is not None and model.action_space != env.action_space:
            raise InvalidOption(
                f"agent: {str(p)!r} was trained for action space {model.action_space}, "
                f"the env has {env.action_space}"
            )
        agent = cls(model, deterministic=deterministic)
        agent.name = f"{algo}:{p.name}"  # type: ignore[misc]
        agent.reset(seed)
        return agent

    def reset(self, seed: int | None = None) -> None:
        """Reseed torch (only matters for ``deterministic=False``)."""
        if seed is not None and not self.deterministic:
            self.model.set_random_seed(seed)

    def act(self, obs: Any, info: Mapping[str, Any]) -> Any:
        """The model's slot (MaskablePPO chooses among the valid ones), or its Box action."""
        if self.shape is not None:
            action, _ = self.model.predict(obs, deterministic=self.deterministic)
            return np.asarray(action, dtype=np.float32).reshape(self.shape)
        if self.uses_masks:
            mask = action_mask(info, self.n_actions)
            if not mask.any():  # an all-False mask has no distribution; the env no-ops
                return no_valid_action()
            action, _ = self.model.predict(obs, deterministic=self.deterministic, action_masks=mask)
        else:
            action, _ = self.model.predict(obs, deterministic=self.deterministic)
        return int(np.asarray(action).reshape(-1)[0])

    def __repr__(self) -> str:
        return f"SB3Agent({type(self.model).__name__}, deterministic={self.deterministic})"
