"""The two baselines of every task: hand-written primitives and low-level fingertip control."""

from __future__ import annotations

import math
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest

import amp_gym
from amp_gym import BASELINE_IDS, ENV_IDS, LOW_LEVEL_EPISODE_STEPS
from amp_gym.envs.handwritten import (
    HAND_WRITTEN,
    HandWrittenEnv,
    push_score,
    rests_on_support,
    task_class,
)
from amp_gym.envs.low_level import MAX_SPEED, SUBSTEPS_PER_ACTION, LowLevelEnv
from amp_gym.errors import InvalidOption
from amp_gym.scene import make_contacts, make_scene
from amp_gym.sim.transforms import rotation_matrix

pytestmark = pytest.mark.sim

HAND_IDS = tuple(i for i in BASELINE_IDS if "HandWritten" in i)
LOW_IDS = tuple(i for i in BASELINE_IDS if "LowLevel" in i)
_INFO_KEYS = (
    "action_mask",
    "slot_progress",
    "slot_names",
    "goal_distance",
    "is_success",
    "failure",
    "library_size",
    "n_env_contacts",
    "primitive",
    "placement",
    "certificate",
    "primitive_feasible",
    "invalid_action",
    "diverged",
    "plan_knots",
    "execution_error",
)


def _greedy(info):
    return int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))


def _slot(env, name):
    return env.unwrapped.slot_names.index(name)


# --------------------------------------------------------------------------- registration


def test_every_task_has_both_baselines_registered_with_its_task_and_limits():
    assert len(BASELINE_IDS) == 2 * len(ENV_IDS) == 2 * len(amp_gym._TASKS)
    for env_id in ENV_IDS:
        name = env_id.removeprefix("amp_gym/").removesuffix("-v1")
        hand, low = (
            gym.spec(f"amp_gym/{name}HandWritten-v1"),
            gym.spec(f"amp_gym/{name}LowLevel-v1"),
        )
        assert hand.kwargs["task"] == low.kwargs["task"]
        env = gym.make(env_id)
        try:
            assert task_class(hand.kwargs["task"]) is type(env.unwrapped.task)
        finally:
            env.close()
        assert hand.max_episode_steps == gym.spec(env_id).max_episode_steps
        assert low.max_episode_steps == LOW_LEVEL_EPISODE_STEPS


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [
        ("push_box", "expected 'module:TaskClass'"),
        ("amp_gym.envs.nope:PushBoxTask", "cannot import"),
        ("amp_gym.envs.push_box:PushBoxTsk", "cannot import"),
        ("amp_gym.envs.push_box:PushBoxEnv", "expected a Task subclass"),
    ],
)
def test_a_bad_task_is_an_invalid_option_naming_it(spec, fragment):
    with pytest.raises(InvalidOption, match=re.escape(fragment)):
        HandWrittenEnv(spec)


# --------------------------------------------------------------------------- env contract


@pytest.mark.parametrize("env_id", BASELINE_IDS)
def test_gymnasium_check_env(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ["amp_gym/PushBoxHandWritten-v1", "amp_gym/PushBoxLowLevel-v1"])
def test_sb3_check_env(env_id):
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(env_id)
    try:
        sb3.check_env(env.unwrapped, warn=True, skip_render_check=True)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", BASELINE_IDS)
def test_spaces_and_info_keys_are_the_amp_envs(env_id):
    amp_id = re.sub(r"(HandWritten|LowLevel)-v1$", "-v1", env_id)
    amp, env = gym.make(amp_id), gym.make(env_id)
    try:
        obs, info = env.reset(seed=0)
        n_amp = amp.observation_space.shape[0]
        if "HandWritten" in env_id:
            assert env.observation_space == amp.observation_space
            assert env.action_space == amp.action_space
            assert info["action_mask"].all() and env.unwrapped.action_masks().all()
        else:
            n_tips = env.unwrapped.world.n_fingertips
            assert env.observation_space.shape == (n_amp + 3 * n_tips,)
            np.testing.assert_array_equal(
                env.observation_space.low[:n_amp], amp.observation_space.low
            )
            assert env.action_space == gym.spaces.Box(-1.0, 1.0, (3 * n_tips,), np.float32)
        assert info["slot_names"] == amp.unwrapped.slot_names
        action = _greedy(info) if "HandWritten" in env_id else env.action_space.sample()
        obs, _, _, _, info = env.step(action)
        assert env.observation_space.contains(obs)
        for key in _INFO_KEYS:
            assert key in info, key
        assert info["library_size"] == 0 and info["certificate"].shape == (6,)
        assert info["primitive"] in (HAND_WRITTEN, "low-level")
    finally:
        amp.close()
        env.close()


def _trajectory(env_id, seed, n_steps=3):
    env = gym.make(env_id)
    try:
        obs, info = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(n_steps):
            action = _greedy(info) if "HandWritten" in env_id else env.action_space.sample()
            obs, reward, terminated, _, info = env.step(action)
            out += [obs, np.array([reward])]
            if terminated:
                break
        return out
    finally:
        env.close()


@pytest.mark.parametrize("env_id", BASELINE_IDS)
def test_the_same_seed_gives_the_same_trajectory(env_id):
    a, b = _trajectory(env_id, 3), _trajectory(env_id, 3)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    c = _trajectory(env_id, 4, n_steps=0)
    assert not np.array_equal(a[0], c[0])  # another seed, another start


@pytest.mark.parametrize("env_id", ["amp_gym/PushBoxHandWritten-v1", "amp_gym/PushBoxLowLevel-v1"])
def test_a_restored_snapshot_replays_the_same_step(env_id):
    env = gym.make(env_id)
    try:
        obs, info = env.reset(seed=2)
        u = env.unwrapped
        action = _greedy(info) if "HandWritten" in env_id else np.full(6, 0.5, np.float32)
        token = u.save_state()
        first = env.step(action)
        u.restore_state(token)
        again = env.step(action)
        np.testing.assert_allclose(first[0], again[0], atol=1e-6)
        assert first[1] == pytest.approx(again[1], abs=1e-6)
    finally:
        env.close()


# --------------------------------------------------------------------------- hand-written


def test_a_hand_written_face_push_moves_the_box_by_the_slots_motion():
    env = gym.make("amp_gym/PushBoxHandWritten-v1", randomize=False)
    try:
        env.reset(seed=0)
        u = env.unwrapped
        step = float(u.options.translation_step)
        for name, axis, sign in (("side/+x", 0, 1.0), ("side/-y", 1, -1.0)):
            p0, q0 = u.world.object_pose()
            _, _, _, _, info = env.step(_slot(env, name))
            p1 = u.world.object_pose()[0]
            moved = rotation_matrix(q0).T @ (p1 - p0)  # object frame at the start
            face = ("-" if sign > 0 else "+") + "xy"[axis]
            assert info["placement"] == f"face{face}" and info["primitive"] == HAND_WRITTEN
            assert 0.5 * step < sign * moved[axis] < 1.5 * step, moved
            assert abs(moved[1 - axis]) < 0.3 * step, moved
    finally:
        env.close()


def test_hand_written_slots_push_from_the_face_their_motion_points_into():
    env = gym.make("amp_gym/PushBoxHandWritten-v1")
    try:
        env.reset(seed=1)
        for fill in env.unwrapped.fills:
            if fill.slot.group.name == "side" and fill.slot.motion.name[1] in "xy":
                motion = np.asarray(fill.slot.motion.linear)
                # the inward normal points along the motion: the fingertip pushes
                assert float(fill.placement.normals[0] @ motion) > 0.0, fill.slot.name
                assert fill.score == pytest.approx(float(np.linalg.norm(motion)))
    finally:
        env.close()


def test_push_score_is_the_inward_speed_of_the_contact_points():
    class P:
        points = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
        normals = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])

    assert push_score(P, [0.01, 0, 0, 0, 0, 0]) == pytest.approx(0.0)  # a grasp carries
    one = type("One", (), {"points": P.points[:1], "normals": P.normals[:1]})
    assert push_score(one, [-0.01, 0, 0, 0, 0, 0]) == pytest.approx(0.01)
    assert push_score(one, [0.01, 0, 0, 0, 0, 0]) == pytest.approx(-0.01)
    assert push_score(one, [0, 0, 0, 0, 0, 0.2]) == pytest.approx(0.0)  # tangential
    # a turn about the z axis at an off-centre point pushes with w × p
    off = type("Off", (), {"points": np.array([[0.05, 0.03, 0.0]]), "normals": P.normals[:1]})
    assert push_score(off, [0, 0, 0, 0, 0, 0.5]) == pytest.approx(0.5 * 0.03)


def _box_scene(com, points, normals=None, gravity=(0.0, 0.0, -9.81)):
    points = np.asarray(points, dtype=np.float64)
    if normals is None:
        normals = np.tile([0.0, 0.0, 1.0], (len(points), 1))
    contacts = make_contacts(points, np.asarray(normals, dtype=np.float64), [0.5] * len(points))
    return make_scene(contacts, mass=1.0, com=np.asarray(com, dtype=np.float64), gravity=gravity)


_SQUARE = [[0.05, 0.05, -0.03], [-0.05, 0.05, -0.03], [-0.05, -0.05, -0.03], [0.05, -0.05, -0.03]]


def test_rests_on_support_is_the_support_polygon_rule():
    assert rests_on_support(_box_scene([0, 0, 0], _SQUARE))
    assert rests_on_support(_box_scene([0.049, -0.049, 0.2], _SQUARE))  # height does not matter
    assert not rests_on_support(_box_scene([0.051, 0.0, 0.0], _SQUARE))  # over the edge
    assert not rests_on_support(_box_scene([0.0, 0.0, 0.0], _SQUARE[:2]))  # an edge
    assert not rests_on_support(_box_scene([0.05, 0.05, 0.0], _SQUARE[:1]))  # a corner
    # contacts pushing down (a ceiling) carry no weight
    assert not rests_on_support(_box_scene([0, 0, 0], _SQUARE, np.tile([0, 0, -1.0], (4, 1))))


def test_rests_on_support_turns_with_the_scene():
    rng = np.random.default_rng(0)
    for _ in range(10):
        axis = rng.normal(size=3)
        angle = rng.uniform(-math.pi, math.pi)
        K = np.cross(np.eye(3), axis / np.linalg.norm(axis))
        R = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
        for com, expected in (([0.01, -0.02, 0.0], True), ([0.07, 0.0, 0.0], False)):
            scene = _box_scene(
                R @ np.array(com),
                np.array(_SQUARE) @ R.T,
                np.tile(R @ [0, 0, 1.0], (4, 1)),
                gravity=R @ [0.0, 0.0, -9.81],
            )
            assert rests_on_support(scene) is expected


@pytest.mark.parametrize("env_id", [*HAND_IDS, *LOW_IDS])
def test_baselines_never_run_amp(env_id, monkeypatch):
    from amp_gym.envs import amp_runner, executor

    def forbidden(*args, **kwargs):
        raise AssertionError("AMP was called")

    for name in ("run", "stands_alone", "read_scene"):
        monkeypatch.setattr(amp_runner.AmpRunner, name, forbidden)
    monkeypatch.setattr(amp_runner, "generate_libraries", forbidden)
    monkeypatch.setattr(amp_runner, "solve_feasibility", forbidden)
    monkeypatch.setattr(executor, "plan_primitive", forbidden)
    env = gym.make(env_id)
    try:
        obs, info = env.reset(seed=0)
        for _ in range(4):
            action = _greedy(info) if "HandWritten" in env_id else env.action_space.sample()
            obs, _, terminated, _, info = env.step(action)
            if info["diverged"]:  # the object may fall off the table (BookFromShelf's
                # shelf stands at its edge); the world reports that as a divergence
                assert "fell off the table" in info["execution_error"] and terminated
            else:
                assert info["execution_error"] == ""
            if terminated:
                break
    finally:
        env.close()


def test_release_while_nothing_is_held_is_the_amp_envs_no_op():
    env = gym.make("amp_gym/PushBoxHandWritten-v1")
    try:
        obs, _ = env.reset(seed=0)
        u = env.unwrapped
        t = u.world.time
        obs2, reward, terminated, _, info = env.step(u.release_action)
        assert info["invalid_action"] and not terminated and u.world.time == t
        np.testing.assert_array_equal(obs, obs2)
    finally:
        env.close()


# --------------------------------------------------------------------------- low-level


def test_a_constant_velocity_moves_the_fingertips_by_v_dt():
    env = gym.make("amp_gym/PushBoxLowLevel-v1")
    try:
        env.reset(seed=0)
        u = env.unwrapped
        world = u.world
        assert u.control_hz == pytest.approx(10.0)
        action = np.array([0.0, 0.0, 0.5, -0.25, 0.0, 0.5], dtype=np.float32)  # up, clear
        v = MAX_SPEED * action.reshape(2, 3).astype(np.float64)
        n_steps = 3
        dt = SUBSTEPS_PER_ACTION * world.timestep * n_steps
        targets = [world.fingertip_target(j) for j in range(2)]
        starts = [world.fingertip_position(j) for j in range(2)]
        for _ in range(n_steps):
            env.step(action)
        for j in range(2):
            np.testing.assert_allclose(world.fingertip_target(j) - targets[j], v[j] * dt, atol=1e-9)
            np.testing.assert_allclose(
                world.fingertip_position(j) - starts[j], v[j] * dt, atol=3e-3
            )
        # out-of-range actions are clipped to the speed limit
        target = world.fingertip_target(0)
        env.step(np.array([0, 0, 5.0, 0, 0, 0], dtype=np.float32))
        rise = world.fingertip_target(0)[2] - target[2]
        assert rise == pytest.approx(MAX_SPEED * SUBSTEPS_PER_ACTION * world.timestep, abs=1e-9)
    finally:
        env.close()


def test_fingertips_pushing_the_box_move_it_and_the_reward_is_the_distance_change():
    env = gym.make("amp_gym/PushBoxLowLevel-v1", randomize=False)
    try:
        _, info = env.reset(seed=0)
        u = env.unwrapped
        p0 = u.world.object_pose()[0]
        # the fingertips start out of the grasp across x: drive finger 0 in along +x
        side = np.sign(p0[0] - u.world.fingertip_position(0)[0])
        action = np.array([side, 0, 0, 0, 0, 0], dtype=np.float32)
        d = info["goal_distance"]
        for _ in range(5):
            _, reward, _, _, info = env.step(action)
            assert reward == pytest.approx(10.0 * (d - info["goal_distance"]) - 0.01, abs=1e-6)
            d = info["goal_distance"]
        assert side * (u.world.object_pose()[0][0] - p0[0]) > 0.01
    finally:
        env.close()


@pytest.mark.parametrize(
    ("action", "fragment"),
    [
        (np.zeros(5, dtype=np.float32), "expected shape (6,), got (5,)"),
        (np.zeros((2, 3), dtype=np.float32), "expected shape (6,), got (2, 3)"),
        (np.array([0, np.nan, 0, 0, 0, 0], dtype=np.float32), "non-finite values at indices [1]"),
        (np.array([0, 0, 0, 0, 0, np.inf]), "non-finite values at indices [5]"),
        ("fast", "expected a float array of shape (6,)"),
        (3, "expected shape (6,), got ()"),
    ],
)
def test_an_invalid_low_level_action_raises_before_any_physics(action, fragment):
    env = gym.make("amp_gym/PushBoxLowLevel-v1")
    try:
        env.reset(seed=0)
        world = env.unwrapped.world
        t = world.time
        with pytest.raises(gym.error.InvalidAction, match=re.escape(fragment)):
            env.unwrapped.step(action)
        assert world.time == t
    finally:
        env.close()


def test_low_level_step_before_reset_needs_a_reset():
    env = LowLevelEnv("amp_gym.envs.push_box:PushBoxTask")
    try:
        with pytest.raises(gym.error.ResetNeeded):
            env.step(np.zeros(6, dtype=np.float32))
    finally:
        env.close()


# --------------------------------------------------------------------------- agents


@pytest.mark.parametrize("env_id", HAND_IDS)
@pytest.mark.parametrize("name", ["greedy", "search"])
def test_greedy_and_search_run_on_the_hand_written_envs(env_id, name):
    from agents import make_agent

    env = gym.make(env_id, max_episode_steps=3)
    agent = make_agent(
        name, env, seed=0, **({"max_nodes": 3, "branching": 2} if name == "search" else {})
    )
    try:
        obs, info = env.reset(seed=0)
        agent.reset(0)
        done, steps = False, 0
        while not done:
            a = agent.act(obs, info)
            assert 0 <= a < env.action_space.n
            obs, _, terminated, truncated, info = env.step(a)
            done, steps = terminated or truncated, steps + 1
        assert 1 <= steps <= 3
    finally:
        agent.close()
        env.close()


@pytest.mark.rl
def test_ppo_accepts_the_low_level_env():
    ppo = pytest.importorskip("stable_baselines3").PPO
    env = gym.make("amp_gym/PushBoxLowLevel-v1")
    try:
        model = ppo("MlpPolicy", env, seed=0, device="cpu", n_steps=32, batch_size=32, n_epochs=1)
        model.learn(total_timesteps=64)
        action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
        assert env.action_space.contains(action)
    finally:
        env.close()


@pytest.mark.rl
@pytest.mark.parametrize("algo", ["ppo", "maskable_ppo"])
def test_ppo_and_maskable_ppo_accept_the_hand_written_env(algo):
    from agents import algo_class

    env = gym.make("amp_gym/PushBoxHandWritten-v1", max_episode_steps=4)
    try:
        model = algo_class(algo)(
            "MlpPolicy", env, seed=0, device="cpu", n_steps=16, batch_size=16, n_epochs=1
        )
        model.learn(total_timesteps=16)
    finally:
        env.close()


def test_the_nominal_plan_carries_the_placement_rigidly_with_the_motion():
    from amp_gym.envs.executor import ExecutionSettings, nominal_plan, pose_matrix

    env = gym.make("amp_gym/PushBoxHandWritten-v1")
    try:
        env.reset(seed=5)
        world = env.unwrapped.world
        placement = {p.name: p for p in world.candidate_placements()}["face-x"]
        settings = ExecutionSettings(horizon=0.5, n_knots=4)
        turn = [0.02, 0.0, 0.0, 0.0, 0.0, 0.3]  # 2 cm along x while turning 0.3 rad
        plan = nominal_plan(world, placement, turn, settings)
        assert plan.n_feasible == 5 and not plan.cut
        np.testing.assert_allclose(plan.twist, np.array(turn) / 0.5)
        np.testing.assert_allclose(plan.poses[0], pose_matrix(*world.object_pose()))
        for pose, points in zip(plan.poses, plan.finger_points, strict=True):
            np.testing.assert_allclose(points[0], pose[:3, :3] @ placement.points[0] + pose[:3, 3])
        dyaw = math.atan2(plan.poses[-1][1, 0], plan.poses[-1][0, 0]) - math.atan2(
            plan.poses[0][1, 0], plan.poses[0][0, 0]
        )
        assert math.remainder(dyaw, 2 * math.pi) == pytest.approx(0.3)
    finally:
        env.close()


def test_low_level_fingertips_start_out_of_a_two_finger_placement():
    env = gym.make("amp_gym/PushBoxLowLevel-v1")
    try:
        env.reset(seed=0)
        world = env.unwrapped.world
        grasp = {p.name: p for p in world.candidate_placements()}["grasp+x"]
        np.testing.assert_allclose(
            [world.fingertip_position(j) for j in range(2)],
            world.placement_targets(grasp, 0.02),
            atol=1e-4,
        )
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ["amp_gym/PushBoxHandWritten-v1", "amp_gym/PushBoxLowLevel-v1"])
def test_baselines_record_frames_like_the_amp_env(env_id):
    env = gym.make(env_id, render_mode="rgb_array", render_width=32, render_height=24)
    try:
        env.reset(seed=0)
        assert len(env.unwrapped.take_frames()) == 1
        env.step(0 if "HandWritten" in env_id else np.ones(6, dtype=np.float32))
        frames = env.unwrapped.take_frames()
        assert len(frames) >= 2 and frames[-1].shape == (24, 32, 3)
        np.testing.assert_array_equal(frames[-1], env.render())
    finally:
        env.close()
