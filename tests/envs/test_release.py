"""Letting go is physics: the release action, the quasi-static holding rule, no goal read."""

from __future__ import annotations

import math
import re

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
import amp_gym.envs.base as base
from amp_gym.envs import ENV_IDS
from amp_gym.envs.base import RELEASE_SLOT
from amp_gym.sim.transforms import rotation_matrix
from tests.envs.helpers import reset_env

pytestmark = pytest.mark.sim


def _tilt(env) -> float:
    """Angle (rad) between the object's z axis and the world's."""
    R = rotation_matrix(env.unwrapped.world.object_pose()[1])
    return float(math.acos(np.clip(R[2, 2], -1.0, 1.0)))


def _pivot(env, info) -> int:
    """A filled pivot slot that keeps an edge on the table (cs-mode has contacting '0')."""
    u = env.unwrapped
    for i, (name, ok) in enumerate(zip(info["slot_names"], info["action_mask"], strict=True)):
        if ok and "/pivot" in name and "0" in u.fills[i].primitive.cs_mode:
            return i
    raise AssertionError(f"no pivot slot filled: {info['slot_names']}")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_last_slot_is_the_release_action_and_the_docstring_counts_it(env_id):
    with reset_env(env_id) as (env, _, info):
        u = env.unwrapped
        assert u.n_slots == len(u.slots) + 1 == env.action_space.n
        assert info["slot_names"][-1] == RELEASE_SLOT and u.release_action == u.n_slots - 1
        assert not info["action_mask"][-1] and np.isneginf(info["slot_progress"][-1])
        doc = type(u).__doc__
        assert f"``Discrete({u.n_slots})``" in doc
        assert f"``Box(float32, ({env.observation_space.shape[0]},))``" in doc
        assert re.search(rf"``{u.n_slots - 1}`` \(``{RELEASE_SLOT}``\)", doc)
        # not holding: the release action is a penalised no-op
        obs, reward, *_, info2 = env.step(u.release_action)
        assert info2["invalid_action"] and info2["primitive"] == ""


def test_a_partial_pivot_holds_then_the_release_action_lets_the_block_fall_back():
    with reset_env("amp_gym/PivotBlock-v1") as (env, obs, info):
        u = env.unwrapped
        assert u.stands_alone()  # upright on its bottom face
        obs, _, _, _, info = env.step(_pivot(env, info))
        tilt = _tilt(env)
        assert math.radians(5.0) < tilt < math.radians(26.0)  # short of the balance angle
        # the tilted block cannot rest on its edge alone: the finger keeps holding
        assert not u.stands_alone() and u._holding is not None
        assert info["action_mask"][-1] and info["slot_progress"][-1] == 0.0
        assert obs[u.observation_space.shape[0] - 8] == 1.0  # the release slot's mask row
        token = u.save_state()
        obs, _, _, _, info = env.step(u.release_action)
        assert info["primitive"] == "release" and not info["invalid_action"]
        assert _tilt(env) < math.radians(2.0)  # it fell back upright: physics, no rewind
        assert not info["action_mask"][-1] and u._holding is None
        for j in range(u.world.n_fingertips):  # every fingertip parked, 1 m up
            assert u.world.fingertip_position(j)[2] > 0.5
        # snapshots and determinism hold across a release
        u.restore_state(token)
        np.testing.assert_array_equal(env.step(u.release_action)[0], obs)
        u.remove_state(token)


def test_a_push_that_leaves_the_box_resting_lets_go():
    with reset_env("amp_gym/PushBox-v1") as (env, _, info):
        u = env.unwrapped
        side = [
            i
            for i, (n, ok) in enumerate(zip(info["slot_names"], info["action_mask"], strict=True))
            if ok and n.startswith("side")
        ]
        _, _, _, _, info = env.step(side[0])
        assert u.stands_alone() and u._holding is None and not info["action_mask"][-1]


class _Poisoned(dict):
    """A goal that fails any test that reads it."""

    def __getitem__(self, key):
        raise AssertionError(f"the goal ({key!r}) was read during the step's physics")

    get = __getitem__


@pytest.mark.parametrize(
    "env_id", ["amp_gym/PivotBlock-v1", "amp_gym/PushBox-v1", "amp_gym/RetrieveBottle-v1"]
)
def test_the_goal_is_never_read_while_the_physics_runs(env_id, monkeypatch):
    """Every executor call runs with a poisoned goal and goal methods that raise."""
    env = gym.make(env_id)
    try:
        u = env.unwrapped
        task = u.task

        def poisoned(function):
            def run(*args, **kwargs):
                goal = task.goal
                task.goal = _Poisoned()
                with monkeypatch.context() as m:
                    for name in ("goal_pose", "goal_distance", "desired_twist", "is_success"):
                        m.setattr(task, name, _Poisoned().__getitem__)
                    try:
                        return function(*args, **kwargs)
                    finally:
                        task.goal = goal

            return run

        monkeypatch.setattr(base, "execute_primitive", poisoned(base.execute_primitive))
        monkeypatch.setattr(base, "release_fingertips", poisoned(base.release_fingertips))
        _, info = env.reset(seed=1)
        steps = 0
        for _ in range(4):
            mask = info["action_mask"]
            action = u.release_action if mask[-1] else int(np.argmax(mask))
            _, _, terminated, _, info = env.step(action)
            assert not info["execution_error"], info["execution_error"]
            steps += 1
            if terminated:
                break
        assert steps >= 1
    finally:
        env.close()


def test_two_goals_same_actions_same_physics():
    """The goal changes the observation and the reward, never what the physics does."""
    a, b = gym.make("amp_gym/PivotBlock-v1"), gym.make("amp_gym/PivotBlock-v1")
    try:
        _, info = a.reset(seed=0)
        b.reset(seed=0)
        goal = b.unwrapped.task.goal
        goal["position"] = goal["position"] + np.array([0.3, -0.2, 0.1])
        goal["quaternion"] = np.array([0.0, 0.0, math.sin(0.6), math.cos(0.6)])
        b.unwrapped._refresh()
        used_release = False
        action = _pivot(a, info)  # holds (a partial pivot), so the release comes next
        for _ in range(5):
            _, _, _, _, info = a.step(action)
            info_b = b.step(action)[-1]
            poses = zip(
                a.unwrapped.world.object_pose(), b.unwrapped.world.object_pose(), strict=True
            )
            for pa, pb in poses:
                np.testing.assert_array_equal(pa, pb)  # bit for bit
            np.testing.assert_array_equal(info["action_mask"], info_b["action_mask"])
            mask = info["action_mask"]
            action = a.unwrapped.release_action if mask[-1] else int(np.flatnonzero(mask)[0])
            used_release |= bool(mask[-1])
        assert used_release
    finally:
        a.close()
        b.close()
