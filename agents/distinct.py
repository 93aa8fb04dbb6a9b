"""How many different problems a set of seeds poses: distinct initial conditions and plans.

A success rate over seeds means something only if the seeds pose different problems. For
each env id and seeds, :func:`count_distinct` counts

* the distinct **initial conditions**: the rounded tuple of the episode's drawn
  quantities (``env.unwrapped.parameters``), the object's start pose and the goal;
* the distinct **greedy action sequences**: the actions of the greedy agent
  (:func:`agents.greedy.greedy_action`, argmax of ``slot_progress`` over the mask) over
  the whole episode, which differ only when the problems call for different primitives.

It lives in ``agents`` because it runs an agent; the env package never imports agents.
``scripts/count_distinct.py`` is its command line.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np

from agents.greedy import GreedyAgent

if TYPE_CHECKING:
    from amp_gym.envs.base import PrimitiveEnv

__all__ = [
    "DistinctCount",
    "initial_condition",
    "greedy_sequence",
    "count_distinct",
    "format_table",
]

#: Decimals of the rounding that makes an initial condition a hashable key (m, rad, kg,
#: factors): 0.1 mm, 0.1 mrad.
DECIMALS = 4


@dataclass(frozen=True)
class DistinctCount:
    """The counts of one env id.

    Attributes:
        env_id: The env id.
        n_seeds: Seeds whose initial condition was read.
        n_initial_conditions: Distinct initial conditions among them.
        n_greedy_seeds: Seeds with a greedy episode (the first ones).
        n_greedy_sequences: Distinct greedy action sequences among them.
        n_greedy_successes: Greedy episodes that reached the goal.
    """

    env_id: str
    n_seeds: int
    n_initial_conditions: int
    n_greedy_seeds: int
    n_greedy_sequences: int
    n_greedy_successes: int


def initial_condition(env: gym.Env, decimals: int = DECIMALS) -> tuple[float, ...]:
    """The current episode's initial condition as a rounded tuple (call right after reset).

    Args:
        env: An amp_gym env (wrapped or not), just reset.
        decimals: Rounding (decimal places) of every number.

    Returns:
        The drawn quantities (``parameters``, in their order), the object's position (3,)
        and quaternion (4,), then the goal's arrays (by key name), flattened and rounded.
    """
    u = cast("PrimitiveEnv", env.unwrapped)
    position, quaternion = u.world.object_pose()
    goal = u.task.goal
    values = [
        *u.parameters.values(),
        *np.asarray(position).ravel(),
        *np.asarray(quaternion).ravel(),
        *(x for key in sorted(goal) for x in np.asarray(goal[key], dtype=np.float64).ravel()),
    ]
    # + 0.0 turns -0.0 into 0.0 so that both round to the same key
    return tuple(round(float(v), decimals) + 0.0 for v in values)


def greedy_sequence(
    env: gym.Env, obs: Any, info: Mapping[str, Any]
) -> tuple[tuple[int, ...], bool]:
    """Run the greedy agent from a reset to the episode's end.

    Args:
        env: The env, just reset (with its ``TimeLimit``, or the episode must end by
            itself).
        obs: The reset observation.
        info: The reset info.

    Returns:
        ``(actions, success)``: the slot indices taken, and whether the last step's
        ``info["is_success"]`` was true.
    """
    agent = GreedyAgent(env)
    actions: list[int] = []
    success = bool(info.get("is_success", False))
    done = success
    while not done:
        action = agent.act(obs, info)
        actions.append(int(action))
        obs, _, terminated, truncated, info = env.step(action)
        success = bool(info.get("is_success", False))
        done = terminated or truncated
    return tuple(actions), success


def count_distinct(
    env_id: str,
    seeds: Iterable[int],
    n_greedy: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    decimals: int = DECIMALS,
) -> DistinctCount:
    """Count distinct initial conditions and greedy action sequences over seeds.

    Args:
        env_id: A registered amp_gym env id.
        seeds: The ``reset`` seeds.
        n_greedy: Run the greedy agent on the first ``n_greedy`` seeds only (None: all;
            0: none). Greedy episodes run AMP every step and cost most of the time.
        env_kwargs: Options of ``gym.make``.
        decimals: Rounding of :func:`initial_condition`.

    Returns:
        The counts.
    """
    seeds = [int(s) for s in seeds]
    n_greedy = len(seeds) if n_greedy is None else max(0, min(int(n_greedy), len(seeds)))
    env = gym.make(env_id, **dict(env_kwargs or {}))
    conditions, sequences, successes = set(), set(), 0
    try:
        for i, seed in enumerate(seeds):
            obs, info = env.reset(seed=seed)
            conditions.add(initial_condition(env, decimals))
            if i < n_greedy:
                actions, success = greedy_sequence(env, obs, info)
                sequences.add(actions)
                successes += int(success)
    finally:
        env.close()
    return DistinctCount(
        env_id=env_id,
        n_seeds=len(seeds),
        n_initial_conditions=len(conditions),
        n_greedy_seeds=n_greedy,
        n_greedy_sequences=len(sequences),
        n_greedy_successes=successes,
    )


def format_table(counts: Iterable[DistinctCount]) -> str:
    """A markdown table of counts, one row per env id."""
    lines = [
        "| env id | seeds | distinct initial conditions | greedy seeds "
        "| distinct greedy sequences | greedy successes |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for c in counts:
        lines.append(
            f"| {c.env_id} | {c.n_seeds} | {c.n_initial_conditions} | {c.n_greedy_seeds} "
            f"| {c.n_greedy_sequences} | {c.n_greedy_successes} |"
        )
    return "\n".join(lines)
