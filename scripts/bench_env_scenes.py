"""Contact-mode enumeration on the scenes the envs produce: collect them, then time them.

Two sub-commands::

    # step each task with the greedy and the random agent (default variation), record the
    # scene every step enumerates, one JSON line per step
    python scripts/bench_env_scenes.py collect --steps 1000 --out /tmp/env_scenes.jsonl
    # time cs (Alg. 1) and all modes (enumerate_modes) on every recorded scene: p50/p99/max
    # of the process's CPU time (median over repeats, amp_gym/bench/timing.py)
    python scripts/bench_env_scenes.py time /tmp/env_scenes.jsonl
    # the same with another checkout's amp_gym (e.g. the code before a change), for a
    # side-by-side ratio under the same machine load
    python scripts/bench_env_scenes.py time /tmp/env_scenes.jsonl --root /work/base

``time`` also counts the scenes that took a non-exact path (Alg. 1's completion search).
Bad arguments: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import json
import runpy
import sys
import warnings
from functools import partial
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

TASKS = ("PushBox", "PivotBlock", "PickUpBook", "RetrieveBottle")
AGENTS = ("greedy", "random")


def collect(steps: int, out: Path, tasks: list[str], agents: list[str], seed: int) -> None:
    """Step every (task, agent) pair ``steps`` times and write each step's scene."""
    sys.path.insert(0, str(REPO))
    import gymnasium as gym

    import amp_gym  # noqa: F401 -- registers the ids
    from agents.greedy import GreedyAgent
    from agents.random_agent import RandomAgent
    from amp_gym.envs.amp_runner import AmpRunner
    from amp_gym.scene import scene_to_dict

    recorded: list[dict] = []
    original = AmpRunner._enumerate

    def spy(self: AmpRunner, scene):  # noqa: ANN001, ANN202
        recorded.append(scene_to_dict(scene))
        return original(self, scene)

    AmpRunner._enumerate = spy  # type: ignore[method-assign]
    with out.open("w") as fh:
        for task in tasks:
            for agent_name in agents:
                env = gym.make(f"amp_gym/{task}-v1", amp_cache=False)
                agent = (GreedyAgent if agent_name == "greedy" else RandomAgent)(env, seed=seed)
                episode = seed
                _, info = env.reset(seed=episode)
                agent.reset(seed=episode)
                for step in range(steps):
                    recorded.clear()
                    _, _, terminated, truncated, info = env.step(agent.act(None, info))
                    for scene in recorded:
                        fh.write(json.dumps({"task": task, "agent": agent_name,
                                             "episode": episode, "step": step,
                                             "scene": scene}) + "\n")
                    if terminated or truncated:
                        episode += 1
                        _, info = env.reset(seed=episode)
                        agent.reset(seed=episode)
                env.close()
                print(f"{task} {agent_name}: {steps} steps", file=sys.stderr, flush=True)


def time_scenes(path: Path, root: Path | None, repeats: int) -> None:
    """Time cs and all-mode enumeration on every recorded scene; print p50/p99/max per task.

    Each scene is timed by ``amp_gym/bench/timing.py`` (a warm-up call, the garbage
    collector off, the two interleaved over ``repeats`` rounds); a scene's time is the
    median CPU time of the process.
    """
    # this checkout's timer, loaded by path: amp_gym may be another checkout's (--root)
    timer = runpy.run_path(str(REPO / "amp_gym" / "bench" / "timing.py"))
    sys.path.insert(0, str(REPO if root is None else root))
    import numpy as np

    import amp_gym
    from amp_gym.contact import scene_rows
    from amp_gym.modes import enumerate_cs_modes, enumerate_modes
    from amp_gym.modes.cs_hull import COMPLETION_STATS
    from amp_gym.scene import scene_from_dict

    print(f"amp_gym from {Path(amp_gym.__file__).parent}")
    by_task: dict[str, dict[str, list[float]]] = {}
    non_exact: dict[str, int] = {}
    warnings.simplefilter("ignore")
    for line in path.read_text().splitlines():
        record = json.loads(line)
        scene = scene_from_dict(record["scene"])
        rows = scene_rows(scene)
        before = COMPLETION_STATS.n_completions
        samples = timer["interleaved_samples"](
            {"cs": partial(enumerate_cs_modes, rows.N), "modes": partial(enumerate_modes, scene)},
            repeats,
        )
        after = COMPLETION_STATS.n_completions
        task = record["task"]
        times = by_task.setdefault(task, {"cs": [], "modes": []})
        for key in ("cs", "modes"):  # CPU time: robust to a loaded machine
            times[key].append(timer["median_of"](samples[key], "cpu"))
        non_exact[task] = non_exact.get(task, 0) + (after > before)
    print(f"{'task':<16}{'scenes':>7}{'cs p50':>9}{'cs p99':>9}{'cs max':>9}"
          f"{'all p50':>9}{'all p99':>9}{'all max':>9}{'non-exact':>10}   (ms)")
    for task, times in by_task.items():
        cs = np.asarray(times["cs"])
        full = np.asarray(times["modes"])
        print(f"{task:<16}{cs.size:>7}"
              + "".join(f"{np.percentile(a, q):>9.2f}" for a in (cs,) for q in (50, 99, 100))
              + "".join(f"{np.percentile(a, q):>9.2f}" for a in (full,) for q in (50, 99, 100))
              + f"{non_exact[task]:>10}")


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments and run a sub-command; 0 on success, 2 on bad input."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("collect", help="step the envs and record their scenes")
    c.add_argument("--steps", type=int, default=1000, help="env steps per task and agent")
    c.add_argument("--out", type=Path, required=True, help="JSON-lines file to write")
    c.add_argument("--task", action="append", choices=TASKS, help="task (repeatable)")
    c.add_argument("--agent", action="append", choices=AGENTS, help="agent (repeatable)")
    c.add_argument("--seed", type=int, default=0, help="first episode seed")
    t = sub.add_parser("time", help="time the enumeration on recorded scenes")
    t.add_argument("scenes", type=Path, help="file written by collect")
    t.add_argument("--root", type=Path, default=None, help="checkout whose amp_gym to time")
    t.add_argument("--repeats", type=int, default=3, help="timed runs per scene (median)")
    args = parser.parse_args(argv)
    if args.command == "collect":
        if args.steps < 1:
            print("--steps: must be >= 1", file=sys.stderr)
            return 2
        collect(args.steps, args.out, args.task or list(TASKS), args.agent or list(AGENTS),
                args.seed)
    else:
        if not args.scenes.is_file():
            print(f"scenes: no such file {args.scenes}", file=sys.stderr)
            return 2
        time_scenes(args.scenes, args.root, args.repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
