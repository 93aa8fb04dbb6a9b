"""Perturbed env states and what the scene and slot stages make of them (regression fixture).

:func:`stage_outputs` puts each task's object at random poses near its start pose, steps the
physics, and records the scene read for AMP, the world's scene, the free placements and
their hand contacts, and (for the first states) the slots the env fills. The fixture
``tests/data/stage_states_9f5e831.json`` holds its output at commit 9f5e831 (before the
fast paths of the scene and slot stages); run this module to record it again. Changed
since, by issue 11's task changes: PivotBlock's entry was re-recorded when PivotBlock-v1 got
its goal position (start poses and slots changed), PickUpBook's when its start drew `end`
and the yaw (the world's scene and gravity in the object frame changed), and RetrieveBottle's ``fills``
``progress`` when its goal became a region clear of the corner, and PushBox's ``fills``
when ties between equally aligned primitives went to the first by order instead of to
round-off (``envs/slots.py``, ``_TIE_TOL``); every other value is still 9f5e831's.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

TASKS = ("PushBox", "PivotBlock", "PickUpBook", "RetrieveBottle")
N_STATES = 8  # perturbed states per task
N_FILLED = 2  # of which the first ones also run AMP and fill the slots
FIXTURE = Path(__file__).resolve().parent.parent / "data" / "stage_states_9f5e831.json"


def _contacts(contacts: Any) -> list[Any]:
    return [
        [
            c.point.tolist(),
            c.normal.tolist(),
            c.tangent.tolist(),
            c.mu,
            getattr(c, "max_normal_force", None),
        ]
        for c in contacts
    ]


def _scene(scene: Any) -> dict[str, Any]:
    return {
        "contacts": _contacts(scene.contacts),
        "hands": _contacts(scene.hand_contacts),
        "mass": scene.mass,
        "com": scene.com.tolist(),
        "gravity": scene.gravity.tolist(),
        "k": scene.k,
    }


def stage_outputs(task: str, seed: int = 0) -> list[dict[str, Any]]:
    """The recorded outputs of ``N_STATES`` perturbed states of one task (module docstring)."""
    import gymnasium as gym

    import amp_gym  # noqa: F401
    from amp_gym.sim.transforms import quaternion_multiply

    env = gym.make(f"amp_gym/{task}-v1")
    try:
        env.reset(seed=seed)
        u = env.unwrapped
        world = u.world
        rng = np.random.default_rng(seed)
        position, quaternion = world.object_pose()
        start = world.save_state()
        out = []
        for i in range(N_STATES):
            world.restore_state(start)
            offset = rng.normal(size=3) * [0.01, 0.01, 0.002] * rng.random()
            angles = rng.normal(size=3) * [0.05, 0.05, 0.5] * rng.random() * (i % 3 != 0)
            angle = float(np.linalg.norm(angles))
            axis = angles / angle if angle > 0.0 else np.array([0.0, 0.0, 1.0])
            turn = np.array([*(np.sin(angle / 2) * axis), np.cos(angle / 2)])
            world.set_object_pose(position + offset, quaternion_multiply(turn, quaternion))
            world.step(int(rng.integers(1, 30)))
            free = world.free_placements()
            row: dict[str, Any] = {
                "read_scene": _scene(u.runner.read_scene(world)),
                "world_scene": _scene(world.scene()),
                "free": [p.name for p in free],
                "free_subset": [
                    p.name for p in world.free_placements(world.candidate_placements()[::3], 0.0)
                ],
                "hands": [_contacts(world.placement_hand_contacts(p)) for p in free],
            }
            if i < N_FILLED:
                u._refresh()
                row["mask"] = u.action_masks().tolist()
                row["fills"] = [
                    [
                        f.placement.name if f.filled else None,
                        f.primitive.cs_mode + "|" + f.primitive.ss_mode if f.filled else None,
                        f.score,
                        f.progress,
                        f.unit_twist.tolist(),
                    ]
                    for f in u._fills
                ]
            out.append(row)
        return out
    finally:
        env.close()


if __name__ == "__main__":
    data = {task: stage_outputs(task) for task in TASKS}
    Path(sys.argv[1] if len(sys.argv) > 1 else FIXTURE).write_text(json.dumps(data) + "\n")
