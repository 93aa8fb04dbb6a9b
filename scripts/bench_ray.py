"""Throughput with 1 and 2 Ray workers, side by side in one run: RLlib training and rollouts.

    python scripts/bench_ray.py                      # PushBox-v1, 5 rounds (about 10 min)
    python scripts/bench_ray.py --rounds 3 --json runs/bench_ray.json

Two measurements, each with 1 and with 2 workers, interleaved round by round (1, 2, 1, 2,
...) in one local Ray, so that both see the same machine load, by the benchmark timer
(:mod:`amp_gym.bench.timing`: one warm-up round first, not counted, the garbage collector
off in this process):

- **RLlib PPO training** (masked, :func:`agents.rllib.build_masked_ppo`): env steps sampled
  per second of ``algo.train()`` wall time, per iteration, with 1 and 2 env runners. The
  batch is the same for both, so 2 runners sample half of it each.
- **Rollouts** (:func:`agents.rollout.run_seeds_on_ray`, greedy agent): env steps per
  second of wall time for a batch of episodes split over 1 or 2 Ray tasks (each task makes
  its own env, which is part of the cost).

Prints a markdown table of the medians and the ratio (2 workers / 1 worker).
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from functools import partial
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.rllib import build_masked_ppo  # noqa: E402
from agents.rollout import run_seeds_on_ray  # noqa: E402
from amp_gym.bench.timing import interleaved_samples  # noqa: E402
from amp_gym.parallel import ray_session  # noqa: E402

_WORKERS = (1, 2)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table; returns the exit status."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="amp_gym/PushBox-v1")
    p.add_argument("--rounds", type=int, default=5, help="timed rounds per configuration")
    p.add_argument("--batch", type=int, default=128, help="PPO train batch (env steps/iter)")
    p.add_argument("--episodes", type=int, default=8, help="rollout episodes per round")
    p.add_argument("--agent", default="greedy", help="rollout agent")
    p.add_argument("--json", metavar="PATH", help="also write the measurements as JSON")
    args = p.parse_args(argv)
    if args.rounds < 1 or args.batch < 2 or args.episodes < 1:
        p.error("--rounds, --episodes must be >= 1 and --batch >= 2")

    hyper = {"train_batch_size_per_learner": args.batch, "minibatch_size": 32, "num_epochs": 1}
    t_start, load_start = time.perf_counter(), _load()
    # 1 + 2 env runners exist at once and keep their CPU reserved while idle (they use no
    # cycles then), and the rollout tasks need up to 2 more: 5 logical CPUs.
    with ray_session("bench_ray", num_cpus=sum(_WORKERS) + max(_WORKERS)):
        algos = {w: build_masked_ppo(args.env, workers=w, hyperparams=hyper) for w in _WORKERS}
        lifetime = dict.fromkeys(_WORKERS, 0)
        fns: dict[tuple[str, int], Callable[[], int]] = {}
        for w in _WORKERS:
            fns["train", w] = partial(_train_steps, algos[w], lifetime, w)
            fns["rollout", w] = partial(
                _rollout_steps, args.env, args.agent, args.episodes, w, itertools.count()
            )
        try:  # the warm-up round's first-iteration costs are not throughput
            samples = interleaved_samples(fns, args.rounds)
        finally:
            for algo in algos.values():
                algo.stop()
    train, rollout = (
        {w: [s.value / (s.wall_ms / 1e3) for s in samples[kind, w]] for w in _WORKERS}
        for kind in ("train", "rollout")
    )
    result = {
        "env": args.env,
        "rounds": args.rounds,
        "batch": args.batch,
        "episodes": args.episodes,
        "agent": args.agent,
        "train_env_steps_per_s": {str(w): v for w, v in train.items()},
        "rollout_env_steps_per_s": {str(w): v for w, v in rollout.items()},
        "wall_s": round(time.perf_counter() - t_start, 1),
        "load_average_1min": {"start": load_start, "end": _load()},  # of the whole machine
        "command": "python scripts/bench_ray.py " + " ".join(sys.argv[1:]),
    }
    print(format_table(result))
    print(f"load average (1 min) at start / end: {load_start} / {_load()}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    return 0


def format_table(result: dict[str, Any]) -> str:
    """Markdown: median env steps/s with 1 and 2 workers, and their ratio."""
    lines = [
        "| env steps/s (median of rounds) | 1 worker | 2 workers | ratio |",
        "|---|---:|---:|---:|",
    ]
    for label, key in (
        ("RLlib PPO training (env runners)", "train_env_steps_per_s"),
        (f"rollout, {result['agent']} agent (Ray tasks)", "rollout_env_steps_per_s"),
    ):
        one, two = (statistics.median(result[key][str(w)]) for w in _WORKERS)
        lines.append(f"| {label} | {one:.1f} | {two:.1f} | {two / one:.2f} |")
    return "\n".join(lines)


def _train_steps(algo: Any, lifetime: dict[int, int], key: int) -> int:
    """Env steps sampled by one ``algo.train()`` (difference of the lifetime counter)."""
    result = algo.train()
    total = int(result["env_runners"]["num_env_steps_sampled_lifetime"])
    steps, lifetime[key] = total - lifetime[key], total
    return steps


def _load() -> float | None:
    return round(os.getloadavg()[0], 1) if hasattr(os, "getloadavg") else None


def _rollout_steps(
    env_id: str, agent: str, n_episodes: int, workers: int, batch: Iterator[int]
) -> int:
    """Env steps of one batch of episodes on ``workers`` Ray tasks (seeds 1000 b, ...)."""
    first = 1000 * next(batch)
    seeds = range(first, first + n_episodes)
    episodes = run_seeds_on_ray(env_id, agent, seeds, None, None, seeds[0], workers)
    return sum(e.n_steps for e in episodes)


if __name__ == "__main__":
    raise SystemExit(main())
