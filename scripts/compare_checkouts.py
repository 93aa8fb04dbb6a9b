"""Run two checkouts of amp_gym on the same seeds and actions; compare trajectories and stage times.

A speed change must not change what the envs do. This script records, for each task and
seed, an episode of random masked actions (the action drawn from ``default_rng(seed)``
among the legal ones) in *this* checkout and in a baseline checkout (each in its own
subprocess, ``PYTHONPATH`` set to the checkout), alternating the two runs, and compares
every step: action, observation, reward, termination, info, object pose and simulated
time (with ``--no-cache`` AMP runs afresh on every step, as in ``amp-gym bench-env
--no-cache``). Floats agree when within ``--rtol`` (default 1e-9: round-off); anything else is a
difference. It also prints the median time per step of every stage of both checkouts and their ratio (new / baseline), measured side by side::

    python scripts/compare_checkouts.py --baseline /work/base
    python scripts/compare_checkouts.py --baseline ../old --tasks PushBox --seeds 0,1,2 --steps 20
    python scripts/compare_checkouts.py --baseline /work/base --rounds 2 --cpu  # CPU time
    python scripts/compare_checkouts.py --baseline ../old --no-cache --cpu --steps 30  # issue 13

Exit status: 0 when the trajectories agree, 1 when they differ, 2 on bad arguments (one
line on stderr).
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import runpy
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

REPO = Path(__file__).resolve().parents[1]
TASKS = ("PushBox", "PivotBlock", "PickUpBook", "RetrieveBottle")
STAGES = ("contacts", "enumeration", "amp", "slots", "shooting", "physics", "total")


def record(
    tasks: list[str], seeds: list[int], n_steps: int, cpu: bool = False, no_cache: bool = False
) -> dict[str, Any]:
    """Episodes of random masked actions in the amp_gym found on ``sys.path``.

    Per task, one step of a throwaway env first (first-call costs, not recorded), then
    the episodes with the garbage collector off (``amp_gym/bench/timing.py`` of this
    checkout, loaded by path). ``cpu``: the env's stage clocks read this process's CPU time
    instead of wall time (``time`` as the executor and the env see it is replaced, in this
    process only): on a loaded machine wall time mostly measures waiting. ``no_cache``: AMP runs afresh on
    every step (``amp_cache=False``, as ``amp-gym bench-env --no-cache``).

    Returns:
        ``{"amp_gym": path, "runs": [{"task", "seed", "steps": [...]}]}``; each step holds
        ``a, obs, r, term, trunc, pos, q, t, info`` (JSON values) and ``timing`` (ms).
    """
    import gymnasium as gym

    import amp_gym
    import amp_gym.envs

    if cpu:  # every env module that times a stage (AmpRunner's moved from slots to amp_runner)
        clock = SimpleNamespace(perf_counter=time.process_time, process_time=time.process_time)
        for name in ("base", "executor", "slots", "amp_runner"):
            try:
                module = importlib.import_module(f"amp_gym.envs.{name}")
            except ImportError:
                continue
            if getattr(module, "time", None) is time:
                module.time = clock  # type: ignore[attr-defined]
    # this checkout's benchmark timer, loaded by path (amp_gym is the recorded checkout's)
    timer = runpy.run_path(str(REPO / "amp_gym" / "bench" / "timing.py"))
    options = {"amp_cache": False} if no_cache else {}
    runs = []
    for task in tasks:
        _warm_up(gym.make(f"amp_gym/{task}-v1", **options), seeds[0])
        with timer["gc_paused"]():
            for seed in seeds:
                runs.append(
                    _episode(gym.make(f"amp_gym/{task}-v1", **options), task, seed, n_steps)
                )
    return {"amp_gym": amp_gym.__file__, "runs": runs}


def _warm_up(env: Any, seed: int) -> None:
    """One step of a throwaway env (first-call costs, not recorded), then closed."""
    import numpy as np

    _, info = env.reset(seed=seed)
    legal = np.flatnonzero(info["action_mask"])
    env.step(int(legal[0]) if legal.size else 0)
    env.close()


def _episode(env: Any, task: str, seed: int, n_steps: int) -> dict[str, Any]:
    """One recorded episode of random masked actions (then the env is closed)."""
    import numpy as np

    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    steps = []
    for _ in range(n_steps):
        legal = np.flatnonzero(info["action_mask"])
        action = int(rng.choice(legal)) if legal.size else 0
        obs, reward, terminated, truncated, info = env.step(action)
        world = env.unwrapped.world
        position, quaternion = world.object_pose()
        steps.append(
            {
                "a": action,
                "obs": _plain(obs),
                "r": float(reward),
                "term": bool(terminated),
                "trunc": bool(truncated),
                "pos": _plain(position),
                "q": _plain(quaternion),
                "t": float(world.time),
                "info": _plain(info),
                "timing": _plain(env.unwrapped.timing_ms),
            }
        )
        if terminated or truncated:
            break
    env.close()
    return {"task": task, "seed": seed, "steps": steps}


def compare(
    new: dict[str, Any], old: dict[str, Any], rtol: float = 1e-9
) -> tuple[list[str], float]:
    """Differences between two records of :func:`record` (timings ignored).

    Args:
        new: This checkout's record.
        old: The baseline's record.
        rtol: Floats ``x, y`` agree when ``|x - y| <= rtol * max(1, |y|)`` (equal infs and
            NaNs agree).

    Returns:
        ``(differences, worst)``: one line per difference (``task/seed/step.field: new
        vs old``) and the largest absolute difference of agreeing floats.
    """
    problems: list[str] = []
    worst = [0.0]

    def walk(x: Any, y: Any, where: str) -> None:
        if isinstance(x, dict) and isinstance(y, dict):
            if set(x) != set(y):
                problems.append(f"{where}: keys differ: {sorted(set(x) ^ set(y))}")
                return
            for key in x:
                walk(x[key], y[key], f"{where}.{key}")
        elif isinstance(x, list) and isinstance(y, list):
            if len(x) != len(y):
                problems.append(f"{where}: {len(x)} vs {len(y)} entries")
                return
            for i, (u, v) in enumerate(zip(x, y, strict=True)):
                walk(u, v, f"{where}[{i}]")
        elif isinstance(x, float) and isinstance(y, float):
            if x == y or (math.isnan(x) and math.isnan(y)):
                return
            gap = abs(x - y)
            if not gap <= rtol * max(1.0, abs(y)):
                problems.append(f"{where}: {x!r} vs {y!r}")
            else:
                worst[0] = max(worst[0], gap)
        elif type(x) is not type(y) or x != y:
            problems.append(f"{where}: {x!r} vs {y!r}")

    pairs = zip(new["runs"], old["runs"], strict=False)
    if len(new["runs"]) != len(old["runs"]):
        problems.append(f"runs: {len(new['runs'])} vs {len(old['runs'])}")
    for run_new, run_old in pairs:
        where = f"{run_new['task']}/{run_new['seed']}"
        strip = [
            [{k: v for k, v in s.items() if k != "timing"} for s in r["steps"]]
            for r in (run_new, run_old)
        ]
        walk(strip[0], strip[1], where)
    return problems, worst[0]


def stage_medians(rec: dict[str, Any], task: str) -> dict[str, float]:
    """Median ms per step of each of :data:`STAGES` over a task's steps (0 when absent)."""
    import numpy as np

    steps = [s for r in rec["runs"] if r["task"] == task for s in r["steps"]]
    return {
        stage: float(np.median([s["timing"].get(stage, 0.0) for s in steps])) if steps else 0.0
        for stage in STAGES
    }


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments, record both checkouts alternately, compare, print; exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", help="path of the baseline checkout (its repo root)")
    parser.add_argument("--tasks", default=",".join(TASKS), help="comma-separated task names")
    parser.add_argument("--seeds", default="0,1", help="comma-separated seeds")
    parser.add_argument("--steps", type=int, default=12, help="env steps per episode at most")
    parser.add_argument("--rounds", type=int, default=1, help="alternating runs per checkout")
    parser.add_argument("--rtol", type=float, default=1e-9, help="relative float tolerance")
    parser.add_argument("--cpu", action="store_true", help="stage times in CPU time, not wall")
    parser.add_argument("--no-cache", action="store_true", help="AMP afresh on every step")
    parser.add_argument("--record", help=argparse.SUPPRESS)  # internal: write a record here
    args = parser.parse_args(argv)
    try:
        tasks = [t for t in args.tasks.split(",") if t]
        seeds = [int(s) for s in args.seeds.split(",") if s]
    except ValueError:
        print(f"--seeds: expected comma-separated integers, got {args.seeds!r}", file=sys.stderr)
        return 2
    if unknown := [t for t in tasks if t not in TASKS]:
        print(
            f"--tasks: expected names from {', '.join(TASKS)}, got {unknown[0]!r}", file=sys.stderr
        )
        return 2
    if args.steps < 1 or args.rounds < 1 or not seeds:
        print("--steps, --rounds, --seeds: expected at least 1 each", file=sys.stderr)
        return 2
    if args.record:
        Path(args.record).write_text(
            json.dumps(record(tasks, seeds, args.steps, args.cpu, args.no_cache))
        )
        return 0
    if not args.baseline or not (Path(args.baseline) / "amp_gym" / "__init__.py").is_file():
        print(
            f"--baseline: expected a checkout with amp_gym/, got {args.baseline!r}", file=sys.stderr
        )
        return 2
    checkouts = {"new": REPO, "old": Path(args.baseline).resolve()}
    records: dict[str, list[dict[str, Any]]] = {"new": [], "old": []}
    with tempfile.TemporaryDirectory() as tmp:
        for task in tasks:  # alternate per task, so both see the same machine load
            for round_ in range(args.rounds):
                for name, root in (("old", checkouts["old"]), ("new", checkouts["new"])):
                    out = Path(tmp) / f"{name}_{task}_{round_}.json"
                    command = [
                        sys.executable,
                        str(Path(__file__).resolve()),
                        "--record",
                        str(out),
                        "--tasks",
                        task,
                        "--seeds",
                        args.seeds,
                        "--steps",
                        str(args.steps),
                        *(["--cpu"] if args.cpu else []),
                        *(["--no-cache"] if args.no_cache else []),
                    ]
                    env = {**os.environ, "PYTHONPATH": str(root)}
                    subprocess.run(command, check=True, cwd=root, env=env)
                    records[name].append(json.loads(out.read_text()))
    merged = {
        n: {
            "amp_gym": r[0]["amp_gym"],
            "runs": [run for x in r[:: args.rounds] for run in x["runs"]],
        }
        for n, r in records.items()
    }
    problems, worst = compare(merged["new"], merged["old"], args.rtol)
    n_steps = sum(len(r["steps"]) for r in merged["new"]["runs"])
    print(f"new: {merged['new']['amp_gym']}\nold: {merged['old']['amp_gym']}")
    print(
        f"{n_steps} steps compared; {len(problems)} differences; largest float round-off {worst:.3g}"
    )
    for line in problems[:20]:
        print("  " + line)
    every = {n: {"runs": [run for x in r for run in x["runs"]]} for n, r in records.items()}
    print("\n| task | stage | old ms | new ms | new/old |\n|---|---|---|---|---|")
    for task in tasks:
        old_ms, new_ms = stage_medians(every["old"], task), stage_medians(every["new"], task)
        for stage in STAGES:
            ratio = new_ms[stage] / old_ms[stage] if old_ms[stage] else float("nan")
            print(f"| {task} | {stage} | {old_ms[stage]:.1f} | {new_ms[stage]:.1f} | {ratio:.2f} |")
    return 1 if problems else 0


def _plain(value: Any) -> Any:
    """NumPy values and containers as JSON values (floats stay floats, arrays lists)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


if __name__ == "__main__":
    sys.exit(main())
