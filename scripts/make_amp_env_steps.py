"""Write tests/data/amp_env_steps.json: env scenes of the four v1 tasks and AMP's answers.

Run it from a checkout of the commit whose answers are the reference (the committed file
was made at main 9f5e831, before the AMP step shared its per-scene set-up)::

    python scripts/make_amp_env_steps.py --steps 12 --seed 1 --out tests/data/amp_env_steps.json

Each task is stepped with random masked actions (AMP every step, no memo); every step's
scene and hand-contact sets are recorded as the env hands them to
:func:`~amp_gym.amp.generate_libraries`; per task the two steps with the most environment
contacts are kept with, per placement, the feasible modes and the modes decided by a solve
(in order). Bad arguments: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

TASKS = ("PushBox", "PivotBlock", "PickUpBook", "RetrieveBottle")


def capture(task: str, n_steps: int, seed: int) -> list[dict[str, Any]]:
    """The (scene, hand sets, answers) of ``n_steps`` random masked steps of one task."""
    import gymnasium as gym

    import amp_gym  # noqa: F401 -- registers the ids
    from amp_gym.envs import slots
    from amp_gym.scene import scene_to_dict

    steps: list[dict[str, Any]] = []
    real = slots.generate_libraries

    def recording(scene, hand_sets, **kwargs):  # noqa: ANN001, ANN202 -- a spy
        libs = real(scene, hand_sets, **kwargs)
        steps.append(
            {
                "scene": scene_to_dict(scene),
                "hand_sets": [
                    scene_to_dict(scene.with_hand_contacts(list(h)))["hand_contacts"]
                    for h in hand_sets
                ],
                "n_cs": len(kwargs["modes"].cs),
                "n_modes": kwargs["modes"].n_ss_total,
                "expected": [
                    {"feasible": lib.feasible_modes(), "solved": list(lib.feasibility.solved)}
                    for lib in libs
                ],
            }
        )
        return libs

    slots.generate_libraries = recording
    try:
        env = gym.make(f"amp_gym/{task}-v1", amp_cache=False)
        rng = np.random.default_rng(seed)
        _, info = env.reset(seed=seed)
        for i in range(n_steps):
            legal = np.flatnonzero(info["action_mask"])
            action = int(rng.choice(legal)) if legal.size else 0
            _, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                _, info = env.reset(seed=seed + i + 1)
        env.close()
    finally:
        slots.generate_libraries = real
    return steps


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments, capture, write the file; 0 on success, 2 on bad input."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=12, help="random steps per task")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path("tests/data/amp_env_steps.json"))
    args = parser.parse_args(argv)
    if args.steps < 1:
        sys.stderr.write(f"--steps: expected a positive integer, got {args.steps}\n")
        return 2
    cases = []
    for task in TASKS:
        steps = capture(task, args.steps, args.seed)
        order = sorted(range(len(steps)), key=lambda i: -len(steps[i]["scene"]["contacts"]))
        for i in sorted(order[:2]):
            cases.append({"task": task, "step": i, **steps[i]})
    about = (
        "Env scenes (object frame, snapped as AmpRunner.read_scene does) at random masked "
        "steps of the four v1 tasks, one hand-contact set per free placement; expected: "
        "each placement's feasible modes and LP-solved modes in order, by AMP with "
        "lp_backend='daqp' (scripts/make_amp_env_steps.py)."
    )
    args.out.write_text(json.dumps({"about": about, "cases": cases}, separators=(",", ":")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
