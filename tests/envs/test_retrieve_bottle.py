"""RetrieveBottle-v1: the corner blocks every grasp and every press-up until a pivot (Fig. 17)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.errors import InvalidOption

pytestmark = pytest.mark.sim

ENV_ID = "amp_gym/RetrieveBottle-v1"
GRASPS = ("grasp+x", "grasp+y")


@pytest.fixture
def env():
    env = gym.make(ENV_ID, randomize=False)
    try:
        yield env
    finally:
        env.close()


def _free(env) -> set[str]:
    return {p.name for p in env.unwrapped.world.free_placements()}


def _filled(info) -> list[str]:
    return [n for n, ok in zip(info["slot_names"], info["action_mask"], strict=True) if ok]


def test_the_start_is_flush_against_the_wall_and_the_obstacle(env):
    env.reset(seed=0)
    world = env.unwrapped.world
    touching = {c.body for c in world.environment_contacts()}
    assert touching == {"table", "wall", "obstacle"}
    assert env.unwrapped.runner.n_fallbacks == 0  # the flush scene needs no fallback


def test_no_grasp_and_no_press_up_the_wall_at_the_start(env):
    _, info = env.reset(seed=0)
    assert not _free(env) & set(GRASPS)
    filled = _filled(info)
    assert filled, "the start must offer some primitive (a pivot)"
    assert not [n for n in filled if n.startswith("grasp")]
    # a fingertip pressing the carton into the wall (face-x) or into the obstacle
    # (face-y) cannot slide it up: both have the fingertips' friction
    assert "side/lift" not in filled


def test_a_pivot_makes_room_for_a_grasp(env):
    """Breadth-first over two steps of filled slots: some sequence frees a grasp."""
    _, info = env.reset(seed=0)
    u = env.unwrapped
    root = u.save_state()
    frontier = [(root, info)]
    found = None
    for _ in range(2):
        nxt = []
        for token, node_info in frontier:
            for action in np.flatnonzero(node_info["action_mask"]):
                u.restore_state(token)
                obs, _, terminated, _, child_info = env.step(int(action))
                if _free(env) & set(GRASPS):
                    found = (obs, child_info)
                    break
                if not terminated:
                    nxt.append((u.save_state(), child_info))
            if found:
                break
        if found:
            break
        frontier = nxt
    assert found is not None, "no pivot within two steps freed a grasp"
    obs, child_info = found
    assert obs[18] > np.radians(5.0)  # observation row 18: the carton's tilt (rad)
    assert child_info["goal_distance"] > 0.0  # room for a grasp, not lifted yet


def test_lift_height_sets_the_goal_and_is_checked():
    env = gym.make(ENV_ID, randomize=False, lift_height=0.03)
    try:
        _, info = env.reset(seed=0)
        assert info["goal_distance"] == pytest.approx(0.03, abs=1e-3)
    finally:
        env.close()
    with pytest.raises(InvalidOption, match="lift_height: expected a positive number"):
        gym.make(ENV_ID, lift_height=0.0)


def test_the_mass_is_drawn_per_episode_from_the_seed():
    env = gym.make(ENV_ID)
    try:
        masses = []
        for seed in (0, 1, 0):
            env.reset(seed=seed)
            masses.append(env.unwrapped.world.object_mass())
    finally:
        env.close()
    assert masses[0] == masses[2] != masses[1]
    assert all(0.3 * 0.75 <= m <= 0.3 * 1.25 for m in masses)
