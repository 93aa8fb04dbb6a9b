"""``make_agent``: an agent from a name (``random``, ``greedy``, ``search``) or a model path."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym

from agents.base import Agent
from agents.greedy import GreedyAgent
from agents.random_agent import RandomAgent
from agents.search import SearchAgent
from amp_gym.errors import InvalidOption, did_you_mean

__all__ = ["AGENTS", "make_agent"]

#: The agents known by name; anything else must be a saved SB3 model (``PATH.zip``).
AGENTS: dict[str, Callable[..., Agent]] = {
    "random": RandomAgent,
    "greedy": GreedyAgent,
    "search": SearchAgent,
}


def make_agent(
    name_or_path: str | Path, env: gym.Env, seed: int | None = None, **kwargs: Any
) -> Agent:
    """Build an agent for ``env``.

    Args:
        name_or_path: ``"random"``, ``"greedy"``, ``"search"``, or the path of a model saved
            by ``train.py`` (``PATH.zip``; MaskablePPO, PPO or DQN, detected from the file).
        env: The env the agent will act in (the search agent steps its snapshots).
        seed: Seed of the agent's own randomness.
        **kwargs: Passed to the agent's constructor (e.g. ``max_nodes=64`` for search,
            ``deterministic=False`` for a model).

    Returns:
        The agent, already ``reset(seed)``.

    Raises:
        InvalidOption: Unknown name (with a did-you-mean), missing or foreign model file,
            or keyword arguments the agent does not take.
        DependencyNotInstalled: A model path was given and SB3 is not installed.
    """
    name = str(name_or_path)
    if name in AGENTS:
        try:
            agent = AGENTS[name](env, seed=seed, **kwargs)
        except (TypeError, ValueError) as exc:
            raise InvalidOption(f"agent {name!r}: {exc}") from exc
        agent.reset(seed)
        return agent
    looks_like_path = name.endswith(".zip") or "/" in name or Path(name).exists()
    if looks_like_path or Path(name + ".zip").is_file():
        from agents.sb3 import SB3Agent

        return SB3Agent.load(name, env=env, seed=seed, **kwargs)
    hint = did_you_mean(name, AGENTS)
    raise InvalidOption(
        f"agent: unknown agent {name!r}{hint} (expected one of {', '.join(AGENTS)}, or PATH.zip)"
    )
