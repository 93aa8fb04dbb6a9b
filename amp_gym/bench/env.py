"""Env throughput: steps per second and where the time of a step goes (``amp-gym bench-env``).

Several configurations of one env are stepped in lockstep with the greedy policy and each
step is timed by stage from the env's ``timing_ms`` (contacts, enumeration, amp, slots,
shooting, physics; medians, wall and CPU time, by :mod:`amp_gym.bench.timing`'s rules);
each step's scene is also checked for the paths that are not exact by construction
(docs/tooling.md#bench-env).
"""

from __future__ import annotations

import os
import platform
import warnings
from collections.abc import Mapping
from functools import partial
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from amp_gym.bench.timing import gc_paused, measure
from amp_gym.modes.cs_hull import COMPLETION_STATS

if TYPE_CHECKING:
    from amp_gym.envs.base import PrimitiveEnv

__all__ = ["bench_env", "format_table", "STAGES", "DEFAULT_CONFIGS"]

STAGES = ("contacts", "enumeration", "amp", "slots", "shooting", "physics", "total")

#: Configuration name -> env options, timed side by side.
DEFAULT_CONFIGS: Mapping[str, Mapping[str, Any]] = {
    "AMP every step": {"amp_cache": False},
    "exact memo": {"amp_cache": True},
}


def bench_env(
    env_id: str = "amp_gym/PushBox-v1",
    n_steps: int = 100,
    seed: int = 0,
    configs: Mapping[str, Mapping[str, Any]] | None = None,
    **options: Any,
) -> dict[str, Any]:
    """Step one env per configuration in lockstep with the greedy policy; time every stage.

    Args:
        env_id: Registered env id.
        n_steps: Env steps to time per configuration (episodes restart as needed, with
            seed, seed + 1, ...; resets are not timed).
        seed: Seed of the first episode.
        configs: Configuration name -> env options (merged over ``options``); default
            :data:`DEFAULT_CONFIGS`.
        **options: Env options common to every configuration.

    Returns:
        ``{"env_id", "n_steps", "machine", "options", "same_trajectory", "configs":
        {name: {"steps_per_s", "cpu_steps_per_s", "median_ms": {stage: ms},
        "mean_ms": {stage: ms}, "cpu_median_ms", "options", "non_exact",
        "planning_errors"}}}``; ``steps_per_s`` is wall time, ``cpu_steps_per_s`` the
        inverse of the mean CPU time per step; ``non_exact`` is ``{"share", "n_steps",
        "completion_lps", "completion_ms", "fallbacks", "colouring_warnings",
        "enumeration_ms", "steps"}``: the fraction and number of steps that took a
        non-exact path, their totals, the enumeration time of those steps (ms), and
        ``"episode <seed> step <i>: <paths>"`` for each such step; ``planning_errors`` the
        steps whose planning failed (no-ops).
    """
    import gymnasium as gym

    import amp_gym  # noqa: F401  (registers the env ids)

    configs = dict(DEFAULT_CONFIGS if configs is None else configs)
    envs = {name: gym.make(env_id, **{**options, **cfg}) for name, cfg in configs.items()}
    stages: dict[str, dict[str, list[float]]] = {name: {s: [] for s in STAGES} for name in configs}
    wall: dict[str, list[float]] = {name: [] for name in configs}
    cpu: dict[str, list[float]] = {name: [] for name in configs}
    odd: dict[str, list[dict[str, Any]]] = {name: [] for name in configs}
    same = True
    try:
        _warm_up(env_id, options, configs, seed)
        with gc_paused():
            episode = seed
            step_in_episode = 0
            infos = {name: env.reset(seed=episode)[1] for name, env in envs.items()}
            for _ in range(n_steps):
                ends = []
                actions = []
                for name, env in envs.items():
                    info = infos[name]
                    action = _greedy(info)
                    actions.append(action)
                    unwrapped = cast("PrimitiveEnv", env.unwrapped)
                    runner = unwrapped.runner
                    before = (COMPLETION_STATS.snapshot(), runner.n_fallbacks)
                    with warnings.catch_warnings(record=True) as caught:
                        warnings.simplefilter("always")
                        sample = measure(partial(env.step, action))
                    _, _, terminated, truncated, infos[name] = sample.value
                    cpu[name].append(sample.cpu_ms)
                    wall[name].append(sample.wall_ms)
                    timing = unwrapped.timing_ms
                    for s in STAGES:
                        stages[name][s].append(float(timing.get(s, 0.0)))
                    paths = _non_exact(before, runner.n_fallbacks, caught)
                    if paths["any"]:
                        paths["where"] = f"episode {episode} step {step_in_episode}"
                        paths["enumeration_ms"] = float(timing.get("enumeration", 0.0))
                        odd[name].append(paths)
                    ends.append(terminated or truncated)
                same = same and len(set(actions)) == 1 and len(set(ends)) == 1
                step_in_episode += 1
                if any(ends):
                    episode += 1
                    step_in_episode = 0
                    infos = {name: env.reset(seed=episode)[1] for name, env in envs.items()}
        # steps whose planning failed (executed as no-ops; the env warns once)
        errors = {
            name: int(cast("PrimitiveEnv", env.unwrapped).n_planning_errors)
            for name, env in envs.items()
        }
    finally:
        for env in envs.values():
            env.close()
    results = {}
    for name in configs:
        results[name] = {
            "steps_per_s": _per_s(n_steps, wall[name]),
            "cpu_steps_per_s": _per_s(n_steps, cpu[name]),
            "cpu_median_ms": float(np.median(cpu[name])),
            "median_ms": {s: float(np.median(v)) for s, v in stages[name].items()},
            "mean_ms": {s: float(np.mean(v)) for s, v in stages[name].items()},
            "options": {k: repr(v) for k, v in configs[name].items()},
            "non_exact": _non_exact_summary(odd[name], n_steps),
            "planning_errors": errors[name],
        }
    return {
        "env_id": env_id,
        "n_steps": n_steps,
        "machine": _machine(),
        "options": {k: repr(v) for k, v in options.items()},
        "same_trajectory": same,
        "configs": results,
    }


def format_table(result: dict[str, Any]) -> str:
    """A plain-text table of :func:`bench_env`'s result: stages × configurations, ratios."""
    names = list(result["configs"])
    cfgs = [result["configs"][n] for n in names]
    width = max(12, *(len(n) for n in names))
    ratio = len(names) == 2
    lines = [
        f"{result['env_id']}: {result['n_steps']} steps per configuration, timed in "
        f"lockstep; {result['machine']}",
        f"{'':<14}"
        + "".join(f"{n:>{width + 2}}" for n in names)
        + (f"{'ratio 1st/2nd':>15}" if ratio else ""),
    ]

    def row(label: str, values: list[float], fmt: str) -> str:
        text = f"{label:<14}" + "".join(f"{v:>{width + 2}{fmt}}" for v in values)
        if ratio and values[1] > 0:
            text += f"{values[0] / values[1]:>14.2f}x"
        return text

    lines.append(row("steps/s wall", [c["steps_per_s"] for c in cfgs], ".1f"))
    lines.append(row("steps/s CPU", [c["cpu_steps_per_s"] for c in cfgs], ".1f"))
    lines.append("median ms per step, by stage (wall):")
    for s in STAGES:
        lines.append(row(f"  {s}", [c["median_ms"][s] for c in cfgs], ".2f"))
    lines.append(row("  CPU total", [c["cpu_median_ms"] for c in cfgs], ".2f"))
    lines.append(
        f"{'planning errors':<14}" + "".join(f"{c['planning_errors']:>{width + 2}d}" for c in cfgs)
    )
    if not result["same_trajectory"]:
        lines.append("note: the configurations took different actions (not the same trajectory)")
    lines.append("non-exact paths (hull completion, brute-force fallback, colouring warning):")
    for name, c in zip(names, cfgs, strict=True):
        ne = c["non_exact"]
        text = f"  {name}: {ne['n_steps']}/{result['n_steps']} steps ({100 * ne['share']:.0f}%)"
        if ne["n_steps"]:
            text += (
                f", completion {ne['completion_lps']} LPs {ne['completion_ms']:.1f} ms, "
                f"{ne['fallbacks']} fallbacks, {ne['colouring_warnings']} colouring warnings, "
                f"enumeration {ne['enumeration_ms']:.1f} ms in those steps; "
                + "; ".join(ne["steps"][:_LISTED_STEPS])
                + (" ..." if len(ne["steps"]) > _LISTED_STEPS else "")
            )
        lines.append(text)
    return "\n".join(lines)


#: Non-exact steps the table names per configuration (the JSON lists all of them).
_LISTED_STEPS = 5


def _warm_up(
    env_id: str, options: Mapping[str, Any], configs: Mapping[str, Mapping[str, Any]], seed: int
) -> None:
    """One untimed greedy step per configuration, on an env of its own (then closed)."""
    import gymnasium as gym

    for cfg in configs.values():
        env = gym.make(env_id, **{**options, **cfg})
        try:
            _, info = env.reset(seed=seed)
            env.step(_greedy(info))
        finally:
            env.close()


def _greedy(info: Mapping[str, Any]) -> int:
    """The filled slot with the largest ``slot_progress``."""
    return int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))


def _per_s(n_steps: int, ms: list[float]) -> float:
    """Steps per second of ``n_steps`` steps that took ``ms`` milliseconds in all."""
    total_s = sum(ms) / 1e3
    return n_steps / total_s if total_s > 0 else float("inf")


def _non_exact(
    before: tuple[dict[str, float], int], fallbacks: int, caught: list[warnings.WarningMessage]
) -> dict[str, Any]:
    """The non-exact paths one step took (and re-issue the warnings it did not account for)."""
    stats, fallbacks_before = before
    now = COMPLETION_STATS.snapshot()
    colouring = 0
    for w in caught:
        if "colour" in str(w.message).lower():
            colouring += 1
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    out = {
        "completion_lps": int(now["n_lps"] - stats["n_lps"]),
        "completion_ms": float(now["time_ms"] - stats["time_ms"]),
        "completions": int(now["n_completions"] - stats["n_completions"]),
        "fallbacks": int(fallbacks - fallbacks_before),
        "colouring_warnings": colouring,
    }
    out["any"] = bool(out["completions"] or out["fallbacks"] or colouring)
    return out


def _non_exact_summary(steps: list[dict[str, Any]], n_steps: int) -> dict[str, Any]:
    def total(key: str) -> Any:
        return sum(s[key] for s in steps)

    def label(s: dict[str, Any]) -> str:
        parts = [
            f"hull+{s['completion_lps']}LP" if s["completions"] else "",
            f"fallback×{s['fallbacks']}" if s["fallbacks"] else "",
            f"colour×{s['colouring_warnings']}" if s["colouring_warnings"] else "",
        ]
        return f"{s['where']}: " + " ".join(p for p in parts if p)

    return {
        "share": len(steps) / n_steps if n_steps else 0.0,
        "n_steps": len(steps),
        "completion_lps": total("completion_lps"),
        "completion_ms": float(total("completion_ms")),
        "fallbacks": total("fallbacks"),
        "colouring_warnings": total("colouring_warnings"),
        "enumeration_ms": float(total("enumeration_ms")),
        "steps": [label(s) for s in steps],
    }


def _machine() -> str:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{platform.machine()}, {os.cpu_count()} CPUs, load average {load:.2f}"
