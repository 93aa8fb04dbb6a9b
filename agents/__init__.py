"""Agents that sequence amp_gym primitives: random, greedy (the paper's ranking), search, SB3.

Every agent implements :class:`Agent` (``reset(seed)``, ``act(obs, info) -> int``) and sees
the env only through the Gymnasium API and ``docs/env_contract.md``. Importing this package
does not import torch or Stable-Baselines3; :class:`SB3Agent` loads them when a model is
built or loaded.
"""

from __future__ import annotations

from agents.base import Agent
from agents.greedy import GreedyAgent, rank_slots
from agents.random_agent import RandomAgent
from agents.registry import AGENTS, make_agent
from agents.sb3 import ALGOS, SB3Agent, algo_class, detect_algo
from agents.search import SearchAgent, SearchStats

__all__ = [
    # interface
    "Agent",
    "make_agent",
    "AGENTS",
    # agents
    "RandomAgent",
    "GreedyAgent",
    "SearchAgent",
    "SearchStats",
    "SB3Agent",
    # helpers
    "rank_slots",
    "ALGOS",
    "algo_class",
    "detect_algo",
]
