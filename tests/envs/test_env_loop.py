"""The env loop on a fake world (no PyBullet): reset, step, masks, reward, frames, snapshots.

:class:`~tests.envs.fakes.FakeWorld` has the read-outs and actions :class:`~amp_gym.envs.base.PrimitiveEnv`
uses, for a box resting on a table with no physics: the table's four corner contacts in
the object frame, whatever the pose. AMP runs for real on that scene; the executor is
replaced by :func:`_push`, which moves the box by the slot's motion exactly. What is
checked is the loop's bookkeeping: masks, observation rows, rewards, termination, the
holding fingers and the release action, frames, snapshots.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import amp_gym.envs.base as base
from amp_gym.envs import REWARD, PushBoxEnv
from amp_gym.envs.executor import ExecutionResult
from amp_gym.errors import SimulationError
from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion
from tests.envs.fakes import FakeWorld


def _push(released: bool = True, substeps: int = 12):
    """A fake executor: the box moves by the motion exactly, in ``substeps`` physics steps."""
    calls: list[dict[str, Any]] = []

    def execute(world, primitive, scene, placement, displacement, settings, **kwargs):
        calls.append({"primitive": primitive, "placement": placement, **kwargs})
        R = rotation_matrix(world.quaternion)
        for _ in range(substeps):
            world.step(1)
            if kwargs["on_substep"] is not None:
                kwargs["on_substep"]()
        world.position = world.position + R @ np.asarray(displacement[:3])
        yaw = np.arctan2(R[1, 0], R[0, 0]) + float(displacement[5])
        world.quaternion = yaw_quaternion(yaw)
        return ExecutionResult(
            twist=np.asarray(displacement) / settings.horizon,
            plan=None,  # type: ignore[arg-type]
            n_knots_feasible=3,
            planned_pose=np.eye(4),
            achieved_pose=np.eye(4),
            n_substeps=substeps,
            released=released,
            executed=True,
            fingers=tuple(kwargs["fingers"]),
        )

    return execute, calls


def _env(monkeypatch, released=True, **options):
    execute, calls = _push(released)
    monkeypatch.setattr(base, "execute_primitive", execute)
    env = PushBoxEnv(world_factory=FakeWorld, randomize=False, **options)
    return env, calls


def _slot_bits(env, obs):
    layout = env.observation_layout
    return np.array([obs[layout.slot_offset(i)] for i in range(env.n_slots)], dtype=bool)


def test_reset_builds_a_fresh_world_and_an_observation_that_matches_the_masks(monkeypatch):
    env, _ = _env(monkeypatch)
    obs, info = env.reset(seed=0)
    world = env.world
    assert isinstance(world, FakeWorld) and world.n_loads == 2  # made, then loaded at reset
    assert obs.shape == env.observation_space.shape == (env.observation_layout.size,)
    assert env.observation_space.contains(obs)
    mask = env.action_masks()
    np.testing.assert_array_equal(info["action_mask"], mask)
    np.testing.assert_array_equal(_slot_bits(env, obs), mask)
    assert not mask[-1] and info["slot_progress"][-1] == -np.inf  # nothing held
    filled = {f.slot.name for f in env.fills if f.filled}
    # the free placements are the face centres: side pushes and the top press-pull only
    assert filled and all(n.split("/")[0] in ("side", "top") for n in filled)
    assert info["n_env_contacts"] == 4 and obs[10] == 4.0  # the table's corners
    np.testing.assert_array_equal(obs[11:17], [0, 0, 0, 0, 0, 1])  # on the -z face
    env.reset(seed=1)
    assert env.world is world and world.n_loads == 3


def test_a_masked_action_is_a_no_op_with_the_invalid_penalty(monkeypatch):
    env, calls = _env(monkeypatch)
    obs, info = env.reset(seed=0)
    masked = int(np.flatnonzero(~info["action_mask"])[0])
    t = env.world.time
    for action in (masked, env.n_slots, -1, "a"):
        obs2, reward, terminated, truncated, info2 = env.step(action)
        assert reward == pytest.approx(-REWARD.step - REWARD.invalid)
        assert info2["invalid_action"] and not terminated and not truncated
        np.testing.assert_array_equal(obs2, obs)
    assert calls == [] and env.world.time == t


def test_a_step_executes_the_slot_and_scores_the_goal_distance_change(monkeypatch):
    env, calls = _env(monkeypatch)
    _, info = env.reset(seed=0)
    action = int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))
    fill = env.fills[action]
    before = info["goal_distance"]
    obs, reward, terminated, _, info = env.step(action)
    (call,) = calls
    assert call["primitive"] is fill.primitive and call["placement"] is fill.placement
    assert call["fingers"] == list(range(fill.placement.n_fingers)) and not call["in_contact"]
    assert info["primitive"] == fill.primitive.mode and info["placement"] == fill.placement.name
    assert info["plan_knots"] == 3 and not info["invalid_action"]
    assert info["goal_distance"] < before  # the best-ranked slot moves towards the goal
    expected = -REWARD.step + REWARD.progress * (before - info["goal_distance"])
    assert reward == pytest.approx(expected + (REWARD.success if info["is_success"] else 0.0))
    assert terminated == (info["is_success"] or info["failure"])
    np.testing.assert_array_equal(_slot_bits(env, obs), env.action_masks())


def test_reaching_the_goal_terminates_with_the_success_bonus(monkeypatch):
    env, _ = _env(monkeypatch)
    _, info = env.reset(seed=0)
    before = info["goal_distance"]  # to the sampled goal
    action = int(np.flatnonzero(info["action_mask"])[0])
    displacement = env.fills[action].slot.motion.displacement(env.world.quaternion)
    R = rotation_matrix(env.world.quaternion)
    goal = env.world.position + R @ displacement[:3]  # where the fake push leaves the box
    yaw = float(np.arctan2(R[1, 0], R[0, 0]) + displacement[5])
    env.task.goal = {"position": goal, "quaternion": yaw_quaternion(yaw), "yaw": np.array(yaw)}
    _, reward, terminated, _, info = env.step(action)
    assert info["is_success"] and terminated and info["goal_distance"] == pytest.approx(0.0)
    after = info["goal_distance"]
    assert reward == -REWARD.step + REWARD.progress * (before - after) + REWARD.success


def test_held_fingers_unmask_the_release_action_which_lets_go(monkeypatch):
    env, calls = _env(monkeypatch, released=False)
    released = []
    monkeypatch.setattr(
        base, "release_fingertips", lambda world, tips, *args: released.append(tuple(tips))
    )
    _, info = env.reset(seed=0)
    assert not info["action_mask"][env.release_action]
    assert env.step(env.release_action)[4]["invalid_action"]  # nothing held
    action = int(np.flatnonzero(info["action_mask"][:-1])[0])
    placement = env.fills[action].placement
    obs, _, _, _, info = env.step(action)
    release_bit = env.observation_layout.slot_offset(env.release_action)
    assert info["action_mask"][-1] and obs[release_bit] == 1.0
    assert info["slot_progress"][-1] == 0.0
    # the same placement again continues in contact with the holding fingers
    same = [i for i, f in enumerate(env.fills) if f.filled and f.placement.name == placement.name]
    assert same  # the box moved along the table: the same face centre is still free
    env.step(same[0])
    assert calls[-1]["in_contact"] and calls[-1]["fingers"] == calls[0]["fingers"]
    obs, reward, _, _, info = env.step(env.release_action)
    assert released == [tuple(calls[0]["fingers"])]
    assert info["primitive"] == "release" and info["placement"] == placement.name
    assert not info["action_mask"][-1] and not env.action_masks()[-1] and obs[release_bit] == 0
    assert reward == -REWARD.step  # nothing moved: no progress
    assert env.step(env.release_action)[4]["invalid_action"]


def test_a_blow_up_ends_the_episode_with_the_penalty(monkeypatch):
    env, _ = _env(monkeypatch)

    def blow_up(*args, **kwargs):
        raise SimulationError("object position is not finite\nmore")

    _, info = env.reset(seed=0)
    monkeypatch.setattr(base, "execute_primitive", blow_up)
    action = int(np.flatnonzero(info["action_mask"])[0])
    _, reward, terminated, truncated, info = env.step(action)
    assert terminated and not truncated and info["diverged"] and not info["is_success"]
    assert info["execution_error"] == "object position is not finite"
    assert reward == -REWARD.step - REWARD.diverged


def test_snapshots_restore_the_loop_state(monkeypatch):
    env, _ = _env(monkeypatch)
    _, info = env.reset(seed=0)
    start = env.world.position.copy()
    token = env.save_state()
    action = int(np.flatnonzero(info["action_mask"])[0])
    obs1, r1, *_ = env.step(action)
    env.restore_state(token)
    np.testing.assert_array_equal(env.world.position, start)
    np.testing.assert_array_equal(env.action_masks(), info["action_mask"])
    obs2, r2, *_ = env.step(action)
    np.testing.assert_array_equal(obs2, obs1)
    assert r2 == r1
    env.remove_state(token)
    assert env.world.states == {}
    with pytest.raises(Exception, match="token"):
        env.restore_state(token)


@pytest.mark.parametrize(("every", "n_frames"), [(0, 1), (5, 3), (20, 1)])
def test_frames_reset_one_then_every_few_substeps_then_the_final_state(
    monkeypatch, every, n_frames
):
    _env(monkeypatch)  # the fake executor
    env = PushBoxEnv(
        world_factory=FakeWorld,
        randomize=False,
        render_mode="rgb_array",
        render_width=8,
        render_height=6,
        render_substeps=every,
    )
    _, info = env.reset(seed=0)
    (frame,) = env.take_frames()
    assert frame.shape == (6, 8, 3) and frame.dtype == np.uint8
    assert env.take_frames() == []  # taken
    env.step(int(np.flatnonzero(info["action_mask"])[0]))
    frames = env.take_frames()
    # 12 fake substeps: a frame once `every` have passed (at 5 and 10), then the final state
    assert len(frames) == n_frames
    assert frames[-1][0, 0, 0] == env.world.n_renders % 256  # the last render
    env.step(env.n_slots)  # invalid: only the final state
    assert len(env.take_frames()) == 1
