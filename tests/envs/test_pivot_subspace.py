"""PivotBlock: greedy continues a pivot from a tilted block (an all-sticking edge mode)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.greedy import greedy_action
from amp_gym.envs.observation import SLOT_ROWS
from amp_gym.sim.transforms import rotation_matrix


def _tilt(env):
    """Angle (rad) between the block's z axis and the world's."""
    R = rotation_matrix(env.unwrapped.world.object_pose()[1])
    return math.acos(float(np.clip(R[2, 2], -1.0, 1.0)))


@pytest.mark.sim
@pytest.mark.parametrize("side", [1, -1])
def test_greedy_continues_the_pivot_of_a_tilted_block(side):
    import gymnasium as gym

    import amp_gym  # noqa: F401  (registers the ids)

    env = gym.make("amp_gym/PivotBlock-v1", randomize=False, goal_side=side)
    _, info = env.reset(seed=0)
    u = env.unwrapped
    obs, _, terminated, _, info = env.step(greedy_action(info, u.n_slots))  # tilt it
    assert not terminated
    tilt = _tilt(env)
    assert 0.1 < tilt < 1.2 and info["n_env_contacts"] == 2  # on its bottom edge
    # the edge mode (every contact sticking: V = rotation about the edge) fills slots
    action = greedy_action(info, u.n_slots)
    fill = u._fills[action]
    assert fill.primitive.mode == "00|0000"
    np.testing.assert_allclose(fill.primitive.certificate, 0.0, atol=1e-12)
    assert fill.primitive.subspace.shape == (6, 1)
    # the observation shows the twist it was ranked by, not the zero certificate
    per_slot = obs[-len(SLOT_ROWS) * u.n_slots :].reshape(u.n_slots, len(SLOT_ROWS))
    np.testing.assert_allclose(per_slot[action, 1:7], fill.unit_twist, atol=1e-6)
    assert np.linalg.norm(fill.unit_twist) == pytest.approx(1.0)
    _, _, terminated, _, info = env.step(action)
    assert info["primitive"] == "00|0000" and info["plan_knots"] > 1
    assert _tilt(env) > tilt + 0.1  # the pivot went on
    steps = 2
    while not terminated and steps < 6:
        _, _, terminated, _, info = env.step(greedy_action(info, u.n_slots))
        steps += 1
    assert info["is_success"]
    env.close()
