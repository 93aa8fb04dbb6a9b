"""Time two checkouts' env steps side by side in lockstep, and check they step alike.

Issue 13 asks for the ratio to the code before it "timed in one run". On a loaded machine
two separate ``amp-gym bench-env`` runs see different loads, so this script starts one
worker process per checkout (``PYTHONPATH`` set to it), steps both envs with the greedy
policy of ``bench-env`` (AMP every step, no memo), one step each in turn (the order
alternates), and reports per stage the median wall time (the env's ``timing_ms``) and the
median CPU time of the AMP stage (:func:`~amp_gym.amp.generate_libraries`, timed with
``time.process_time`` inside the worker), with their ratios new/old. It also checks that the
two envs take the same actions and see the same masks, slot progress and observations,
bit for bit::

    python scripts/bench_env_pair.py --old /work/base --new . --env amp_gym/PushBox-v1 --steps 30

Bad arguments: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

STAGES = ("contacts", "enumeration", "amp", "slots", "shooting", "physics", "total")


def worker(env_id: str, seed: int) -> None:
    """Step one env per line read from stdin; print each step's record as a JSON line."""
    import gymnasium as gym

    import amp_gym  # noqa: F401 -- registers the ids
    from amp_gym.envs import slots

    cpu = [0.0]
    real = slots.generate_libraries

    def timed(*args: Any, **kwargs: Any) -> Any:
        c0 = time.process_time()
        try:
            return real(*args, **kwargs)
        finally:
            cpu[0] += time.process_time() - c0

    slots.generate_libraries = timed
    env = gym.make(env_id, amp_cache=False)
    episode = seed
    obs, info = env.reset(seed=episode)
    print("ready", flush=True)
    for _ in sys.stdin:
        cpu[0] = 0.0
        action = int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))
        obs, _, terminated, truncated, info = env.step(action)
        record = {
            "amp_cpu_ms": 1e3 * cpu[0],
            "timing": {k: float(v) for k, v in env.unwrapped.timing_ms.items()},
            "same": [
                action,
                np.asarray(info["action_mask"]).astype(int).tolist(),
                np.asarray(info["slot_progress"], dtype=np.float64).tobytes().hex(),
                np.asarray(obs, dtype=np.float64).tobytes().hex(),
            ],
        }
        if terminated or truncated:
            episode += 1
            obs, info = env.reset(seed=episode)
        print(json.dumps(record), flush=True)


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments, run both workers in lockstep, print one line; 0 or 2."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", type=Path, required=False, help="the reference checkout")
    parser.add_argument("--new", type=Path, default=Path("."), help="the checkout timed")
    parser.add_argument("--env", default="amp_gym/PushBox-v1")
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        worker(args.env, args.seed)
        return 0
    if args.steps < 1:
        sys.stderr.write(f"--steps: expected a positive integer, got {args.steps}\n")
        return 2
    for name in ("old", "new"):
        path = getattr(args, name)
        if path is None or not (path / "amp_gym" / "__init__.py").is_file():
            sys.stderr.write(f"--{name}: not a checkout of amp_gym: {path}\n")
            return 2
    procs = {}
    for name in ("old", "new"):
        root = str(getattr(args, name).resolve())
        procs[name] = subprocess.Popen(
            [sys.executable, __file__, "--worker", "--env", args.env, "--seed", str(args.seed)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            cwd=root,
            env=dict(os.environ, PYTHONPATH=root),
        )
    for name, proc in procs.items():
        if proc.stdout.readline().strip() != "ready":
            sys.stderr.write(f"--{name}: the env did not start in that checkout\n")
            return 2
    records: dict[str, list[dict[str, Any]]] = {"old": [], "new": []}
    for i in range(args.steps):
        for name in ("old", "new") if i % 2 else ("new", "old"):
            procs[name].stdin.write("\n")
            procs[name].stdin.flush()
            records[name].append(json.loads(procs[name].stdout.readline()))
    for proc in procs.values():
        proc.stdin.close()
        proc.wait()
    same = all(o["same"] == n["same"] for o, n in zip(records["old"], records["new"], strict=True))

    def median(name: str, key: Any) -> float:
        return float(np.median([key(r) for r in records[name]]))

    old_cpu = median("old", lambda r: r["amp_cpu_ms"])
    new_cpu = median("new", lambda r: r["amp_cpu_ms"])
    parts = [
        f"{args.env}, {args.steps} steps in lockstep, same actions/masks/progress/obs: {same}",
        f"AMP CPU {old_cpu:.1f} -> {new_cpu:.1f} ms ({new_cpu / old_cpu:.2f})",
    ]
    for stage in STAGES:
        old = median("old", lambda r, s=stage: r["timing"].get(s, 0.0))
        new = median("new", lambda r, s=stage: r["timing"].get(s, 0.0))
        ratio = f" ({new / old:.2f})" if old > 0 else ""
        parts.append(f"{stage} {old:.1f} -> {new:.1f} ms{ratio}")
    print(" | ".join(parts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
