"""Every registered env: Gymnasium's and SB3's checkers, determinism, invalid actions, blow-ups."""

from __future__ import annotations

import re
import warnings

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.envs import ENV_IDS
from amp_gym.errors import InvalidOption, SimulationError

pytestmark = pytest.mark.sim


def _make_push_box():
    return gym.make("amp_gym/PushBox-v1")


def _greedy(info):
    return int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ENV_IDS[:1])
def test_sb3_check_env(env_id):
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(env_id)
    try:
        sb3.check_env(env.unwrapped, warn=True, skip_render_check=True)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_contract_info_keys_and_spaces(env_id):
    env = gym.make(env_id)
    try:
        obs, info = env.reset(seed=0)
        u = env.unwrapped
        assert env.observation_space.contains(obs) and obs.dtype == np.float32
        n = u.n_slots
        assert info["action_mask"].shape == (n,) and info["action_mask"].dtype == bool
        np.testing.assert_array_equal(info["action_mask"], u.action_masks())
        assert info["slot_progress"].dtype == np.float32 and info["slot_progress"].shape == (n,)
        assert np.all(np.isneginf(info["slot_progress"][~info["action_mask"]]))
        assert len(info["slot_names"]) == n and all("/" in s for s in info["slot_names"])
        assert info["library_size"] > 0 and info["action_mask"].any()
        obs, reward, terminated, truncated, info = env.step(_greedy(info))
        for key in (
            "primitive",
            "placement",
            "certificate",
            "primitive_feasible",
            "invalid_action",
            "goal_distance",
            "is_success",
        ):
            assert key in info
        assert (
            info["primitive_feasible"] and not info["invalid_action"] and "|" in info["primitive"]
        )
        assert info["certificate"].shape == (6,)
    finally:
        env.close()


def test_same_seed_same_episode_and_snapshots_replay():
    def rollout(env, seed, n=3):
        obs, info = env.reset(seed=seed)
        out = [obs]
        for _ in range(n):
            obs, *_, info = env.step(_greedy(info))
            out.append(obs)
        return np.array(out)

    a, b = gym.make("amp_gym/PushBox-v1"), gym.make("amp_gym/PushBox-v1")
    try:
        first = rollout(a, 7)
        np.testing.assert_array_equal(first, rollout(b, 7))
        np.testing.assert_array_equal(first, rollout(a, 7))  # after an episode: the same again
        assert not np.array_equal(first[0], rollout(a, 8)[0])  # another goal
        u = a.unwrapped
        obs, info = a.reset(seed=3)
        token = u.save_state()
        action = _greedy(info)
        after = a.step(action)[0]
        a.step(_greedy(a.step(action)[-1]))
        u.restore_state(token)
        np.testing.assert_array_equal(a.step(action)[0], after)
        u.remove_state(token)
        with pytest.raises(InvalidOption, match="token"):
            u.restore_state(token)
    finally:
        a.close()
        b.close()


def test_masked_and_out_of_range_actions_are_penalised_no_ops():
    # with fingertips slicker than the table no press-pull (top slots) is feasible
    env = gym.make("amp_gym/PushBox-v1", fingertip_friction=0.3)
    try:
        obs, info = env.reset(seed=0)
        masked = int(np.flatnonzero(~info["action_mask"])[0])
        pose = env.unwrapped.world.object_pose()[0]
        for action in (masked, -1, env.unwrapped.n_slots, 3.5):
            obs2, reward, terminated, truncated, info2 = env.step(action)
            assert info2["invalid_action"] and info2["primitive"] == ""
            assert reward == pytest.approx(-0.11) and not terminated
            np.testing.assert_array_equal(obs2, obs)
        np.testing.assert_array_equal(env.unwrapped.world.object_pose()[0], pose)
    finally:
        env.close()


def test_a_physics_blow_up_ends_the_episode_without_raising(monkeypatch):
    env = gym.make("amp_gym/PushBox-v1")
    try:
        obs, info = env.reset(seed=0)
        world = env.unwrapped.world

        def boom(n=1):
            raise SimulationError("physics diverged at t = 0 s: injected")

        monkeypatch.setattr(world, "step", boom)
        obs2, reward, terminated, truncated, info2 = env.step(_greedy(info))
        assert terminated and info2["diverged"] and not info2["is_success"]
        assert env.observation_space.contains(obs2) and reward < -1.0
        monkeypatch.undo()
        env.reset(seed=1)  # and the env recovers
    finally:
        env.close()


def test_unknown_option_raises_through_make():
    with pytest.raises(InvalidOption, match=re.escape('did you mean "object_mass"')):
        gym.make("amp_gym/PushBox-v1", object_mas=2.0)
    with pytest.raises(InvalidOption, match="object_shape"):
        gym.make("amp_gym/PushBox-v1", object_shape="cylinder")


def test_close_is_idempotent_and_render_gives_frames():
    env = gym.make(
        "amp_gym/PivotBlock-v1", render_mode="rgb_array", render_width=64, render_height=48
    )
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 0
    env.close()
    env.close()
    assert env.unwrapped.world.closed


def test_options_reach_the_world():
    env = gym.make(
        "amp_gym/PushBox-v1",
        object_mass=1.5,
        table_friction=0.2,
        fingertip_friction=0.5,
        object_shape="rhomboid",
        randomize={"mass": 0.2, "table_friction": 0.2},
        cs_method="brute",
        ss_method="brute",
    )
    try:
        env.reset(seed=0)
        w = env.unwrapped.world
        assert 1.2 <= w.object_mass() <= 1.8 and 0.16 <= w.lateral_friction("table") <= 0.24
        assert w.lateral_friction("fingertip0") == pytest.approx(0.5)
        assert w.layout.object.shape == "rhomboid"
    finally:
        env.close()


@pytest.mark.slow
def test_subproc_vec_env_with_two_envs():
    vec = pytest.importorskip("stable_baselines3.common.vec_env")
    # "module:id" imports amp_gym (which registers the ids) in each worker process
    venv = vec.SubprocVecEnv([_make_push_box] * 2)
    try:
        venv.seed(0)
        obs = venv.reset()
        shape = gym.make("amp_gym/PushBox-v1").observation_space.shape
        assert obs.shape == (2, *shape)
        obs, rewards, dones, infos = venv.step(np.array([0, 1]))
        assert obs.shape == (2, *shape) and len(infos) == 2
    finally:
        venv.close()


def test_bench_env_times_the_configurations_side_by_side_on_one_trajectory():
    from amp_gym.bench.env import DEFAULT_CONFIGS, STAGES, bench_env, format_table

    result = bench_env(n_steps=3)
    assert set(result["configs"]) == set(DEFAULT_CONFIGS)
    assert result["same_trajectory"]  # the memo is exact: same actions, same episode ends
    for c in result["configs"].values():
        assert c["steps_per_s"] > 0 and c["cpu_steps_per_s"] > 0
        assert set(c["median_ms"]) == set(STAGES)
    assert result["configs"]["AMP every step"]["median_ms"]["amp"] > 0
    table = format_table(result)
    assert "physics" in table and "ratio" in table and "exact memo" in table


def test_bench_env_command_line(capsys):
    from amp_gym.cli import main

    assert main(["bench-env", "--steps", "2", "--no-cache"]) == 0
    out = capsys.readouterr().out
    assert "AMP every step" in out and "exact memo" not in out
    assert main(["bench-env", "--steps", "0"]) == 2
    assert "--steps" in capsys.readouterr().err


@pytest.mark.parametrize("env_id", ["amp_gym/PushBox-v1", "amp_gym/PivotBlock-v1"])
def test_randomization_scales_the_shapes_default_mass_and_size_too(env_id):
    """Without object_mass / object_size the factors apply to the task's or shape's
    defaults (they used to be silently skipped)."""
    env = gym.make(env_id, randomize={"mass": 0.3, "size_z": 0.3})
    try:
        masses, heights = set(), set()
        for seed in range(3):
            env.reset(seed=seed)
            w = env.unwrapped.world
            masses.add(round(w.object_mass(), 9))
            heights.add(round(float(w.object_geometry.extents[2]), 9))
        assert len(masses) == 3 and len(heights) == 3
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_v0_ids_are_gone_and_name_v1(env_id):
    old = env_id.replace("-v1", "-v0")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        with pytest.raises(gym.error.DeprecatedEnv, match=re.escape(f"Please use `{env_id}`")):
            gym.make(old)
