"""Env throughput: steps per second and where the time of a step goes (``amp-gym bench-env``).

Each step of the greedy policy (the filled slot with the largest ``slot_progress``) is
timed by stage from the env's ``timing_ms``: ``contacts`` (reading the scene and the free
placements), ``enumeration`` (contact modes, once per step), ``amp`` (Problem 7.1 and
the lattice walks for every free placement), ``slots`` (ranking and filling),
``shooting`` (closest-twist QP, single shooting, knot checks) and ``physics`` (fingertip
tracking, release and settling). Medians over the steps are reported.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

__all__ = ["bench_env", "format_table", "STAGES"]

STAGES = ("contacts", "enumeration", "amp", "slots", "shooting", "physics", "total")


def bench_env(
    env_id: str = "amp_gym/PushBox-v0", n_steps: int = 100, seed: int = 0, **options: Any
) -> dict[str, Any]:
    """Step an env with the greedy policy and time every stage.

    Args:
        env_id: Registered env id.
        n_steps: Env steps to time (episodes restart as needed; resets are not timed).
        seed: Seed of the first episode (then seed + 1, ...).
        **options: Env options (e.g. ``amp_cache=False``).

    Returns:
        ``{"env_id", "n_steps", "steps_per_s", "median_ms": {stage: ms}, "options"}``.
    """
    import gymnasium as gym

    import amp_gym  # noqa: F401  (registers the env ids)
    env = gym.make(env_id, **options)
    per_stage: dict[str, list[float]] = {s: [] for s in STAGES}
    try:
        episode = seed
        obs, info = env.reset(seed=episode)
        busy = 0.0
        for _ in range(n_steps):
            action = int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))
            t0 = time.perf_counter()
            obs, reward, terminated, truncated, info = env.step(action)
            busy += time.perf_counter() - t0
            timing = env.unwrapped.timing_ms
            for s in STAGES:
                per_stage[s].append(float(timing.get(s, 0.0)))
            if terminated or truncated:
                episode += 1
                obs, info = env.reset(seed=episode)
    finally:
        env.close()
    return {
        "env_id": env_id,
        "n_steps": n_steps,
        "steps_per_s": n_steps / busy if busy > 0 else float("inf"),
        "median_ms": {s: float(np.median(v)) for s, v in per_stage.items()},
        "mean_ms": {s: float(np.mean(v)) for s, v in per_stage.items()},
        "options": {k: repr(v) for k, v in options.items()},
    }


def format_table(result: dict[str, Any]) -> str:
    """A plain-text table of :func:`bench_env`'s result."""
    lines = [
        f"{result['env_id']}: {result['n_steps']} steps, {result['steps_per_s']:.1f} steps/s"
        + (f"  options {result['options']}" if result["options"] else ""),
        f"{'stage':<12} {'median ms':>10} {'mean ms':>10}",
    ]
    for s in STAGES:
        lines.append(f"{s:<12} {result['median_ms'][s]:>10.2f} {result['mean_ms'][s]:>10.2f}")
    return "\n".join(lines)
