"""PivotBlock's goal lays the chosen side face flat, for the block and the rhomboid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from amp_gym.envs.pivot_block import PivotBlockTask
from amp_gym.sim.transforms import rotation_matrix

_LEAN = 0.3  # rad: the rhomboid's default lean (amp_gym/sim/specs.py)


def _task(shape):
    settings = {**PivotBlockTask.options, "object_shape": shape, "object_size": None}
    return PivotBlockTask(settings)


@pytest.mark.parametrize(
    ("shape", "side", "angle"),
    [
        ("block", 1, math.pi / 2),
        ("block", -1, -math.pi / 2),
        ("rhomboid", 1, math.pi / 2 - _LEAN),  # tipped with its lean
        ("rhomboid", -1, -(math.pi / 2 + _LEAN)),  # against it
    ],
)
def test_lying_angle_turns_the_side_face_down(shape, side, angle):
    task = _task(shape)
    assert task._lying_angle(side) == pytest.approx(angle, abs=1e-9)
    q = np.array([0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)])
    face = max(task._spec().geometry().faces, key=lambda f: side * float(f.normal[0]))
    assert rotation_matrix(q) @ face.normal == pytest.approx([0.0, 0.0, -1.0], abs=1e-9)


@pytest.mark.sim
@pytest.mark.parametrize("side", [1, -1])
def test_rhomboid_goal_rests_on_its_side_face(side):
    import gymnasium as gym

    import amp_gym  # noqa: F401  (registers the ids)

    env = gym.make("amp_gym/PivotBlock-v1", object_shape="rhomboid", goal_side=side)
    env.reset(seed=0)
    task = env.unwrapped.task
    R = rotation_matrix(task.goal["quaternion"])
    geometry = env.unwrapped.world.object_geometry
    corners = geometry.vertices @ R.T + task.goal["position"]
    lowest = np.sort(corners[:, 2])[:4]  # the four corners of the face on the table
    assert lowest == pytest.approx(np.zeros(4), abs=1e-6)
    env.close()


@pytest.mark.sim
def test_goal_follows_the_size_drawn_for_the_episode():
    """With size randomization the goal rests on the drawn block's side face, and the
    desired twist turns about the drawn block's bottom edge."""
    import gymnasium as gym

    import amp_gym  # noqa: F401  (registers the ids)

    env = gym.make(
        "amp_gym/PivotBlock-v1",
        goal_side=1,
        randomize={"size_x": 0.3, "size_y": 0.3, "size_z": 0.3},
    )
    task, world = env.unwrapped.task, env.unwrapped.world
    heights = set()
    for seed in range(3):
        env.reset(seed=seed)
        geometry = world.object_geometry
        heights.add(round(float(geometry.extents[2]), 6))
        R = rotation_matrix(task.goal["quaternion"])
        corners = geometry.vertices @ R.T + task.goal["position"]
        assert np.sort(corners[:, 2])[:4] == pytest.approx(np.zeros(4), abs=1e-6)
        x_edge = float(geometry.vertices[:, 0].max())
        assert task._edges(geometry)[0][0] == pytest.approx(x_edge)
    assert len(heights) == 3  # the size really changed between the episodes
    env.close()
