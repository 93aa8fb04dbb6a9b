"""Rendering: frames, the visual-only goal marker, frames recorded while a primitive executes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.errors import InvalidOption
from amp_gym.sim import Layout, ObjectSpec, World

pytestmark = pytest.mark.sim

W, H = 64, 48  # pixels: small frames keep the tests fast


def _greedy(info):
    return int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))


def _make(render_mode="rgb_array", **options):
    return gym.make(
        "amp_gym/PushBox-v1",
        render_mode=render_mode,
        render_width=W,
        render_height=H,
        **options,
    )


@pytest.fixture
def world():
    with World(Layout(object=ObjectSpec("box"))) as w:
        w.step(60)
        yield w


def test_render_gives_uint8_frames_after_reset_and_step():
    env = _make()
    try:
        _, info = env.reset(seed=0)
        frame = env.render()
        assert frame.shape == (H, W, 3) and frame.dtype == np.uint8
        env.step(_greedy(info))
        frame = env.render()
        assert frame.shape == (H, W, 3) and frame.dtype == np.uint8
        assert frame.std() > 0  # not a blank image
    finally:
        env.close()


def test_frames_are_recorded_during_a_step_when_rendering():
    env = _make()
    try:
        _, info = env.reset(seed=0)
        assert len(env.unwrapped.take_frames()) == 1  # the reset frame
        assert env.unwrapped.take_frames() == []  # taken
        env.step(_greedy(info))
        frames = env.unwrapped.take_frames()
        assert len(frames) > 3  # approach, tracking, settling and the final state
        assert all(f.shape == (H, W, 3) and f.dtype == np.uint8 for f in frames)
        assert any(not np.array_equal(frames[0], f) for f in frames[1:])  # something moves
        np.testing.assert_array_equal(frames[-1], env.render())  # ends at the final state
        env.step(env.action_space.n + 5)  # an invalid action: a no-op, one frame
        assert len(env.unwrapped.take_frames()) == 1
    finally:
        env.close()


def test_no_frames_and_no_marker_without_render_mode():
    env = _make(render_mode=None)
    try:
        _, info = env.reset(seed=0)
        env.step(_greedy(info))
        assert env.unwrapped.take_frames() == []
        assert env.unwrapped.world.camera.goal_marker is None
    finally:
        env.close()


def test_render_substeps_zero_records_only_the_final_frame():
    env = _make(render_substeps=0)
    try:
        _, info = env.reset(seed=0)
        env.step(_greedy(info))
        assert len(env.unwrapped.take_frames()) == 1
    finally:
        env.close()


def test_rendering_does_not_change_the_episode():
    runs = []
    for mode in (None, "rgb_array"):
        env = _make(render_mode=mode)
        try:
            obs, info = env.reset(seed=0)
            trace = [obs]
            for _ in range(2):
                obs, reward, *_, info = env.step(_greedy(info))
                trace += [obs, np.array([reward])]
            runs.append(np.concatenate(trace))
        finally:
            env.close()
    np.testing.assert_array_equal(runs[0], runs[1])


def test_the_env_sets_the_goal_marker_at_the_task_goal():
    env = _make()
    try:
        env.reset(seed=0)
        u = env.unwrapped
        position, quaternion = u.world.camera.goal_marker
        goal_position, goal_quaternion = u.task.goal_pose(u.world)
        np.testing.assert_allclose(position, goal_position)
        np.testing.assert_allclose(quaternion, goal_quaternion)
    finally:
        env.close()


def test_goal_marker_does_not_change_contact_reading(world):
    names = world.body_names
    before = world.scene()
    env_before = world.environment_contacts()
    # the worst case: a ghost of the object exactly where the object is
    world.camera.set_goal_marker(*world.object_pose())
    world.render(W, H)
    after = world.scene()
    assert after.n_contacts == before.n_contacts
    assert len(world.environment_contacts()) == len(env_before)
    assert world.body_names == names  # not a body of the layout
    world.step(10)
    assert world.scene().n_contacts == before.n_contacts


def test_goal_marker_leaves_the_physics_bit_identical():
    def trajectory(marker: bool) -> np.ndarray:
        with World(Layout(object=ObjectSpec("box"))) as w:
            if marker:
                w.camera.set_goal_marker(*w.object_pose())  # overlapping the object
                w.render(W, H)
            w.teleport_fingertip(0, [-0.065, 0.0, 0.03])
            poses = []
            for k in range(120):
                w.move_fingertip(0, [-0.065 + 0.0005 * k, 0.0, 0.03])
                w.step(1)
                poses.append(np.concatenate(w.object_pose()))
            return np.array(poses)

    np.testing.assert_array_equal(trajectory(False), trajectory(True))


def test_goal_marker_is_drawn_and_can_be_cleared(world):
    plain = world.render(W, H, distance=0.5, target=(0.1, 0.0, 0.05))
    world.camera.set_goal_marker([0.1, 0.0, 0.05], [0.0, 0.0, 0.0, 1.0])
    marked = world.render(W, H, distance=0.5, target=(0.1, 0.0, 0.05))
    changed = np.any(marked != plain, axis=2)
    assert changed.sum() > 50
    before, after = plain[changed].astype(int), marked[changed].astype(int)
    greener = (after[:, 1] - after[:, 0]) > (before[:, 1] - before[:, 0])  # G - R grew
    assert np.mean(greener) > 0.9
    world.camera.clear_goal_marker()
    assert world.camera.goal_marker is None
    np.testing.assert_array_equal(world.render(W, H, distance=0.5, target=(0.1, 0, 0.05)), plain)


def test_states_saved_before_the_marker_still_restore(world):
    state = world.save_state()
    position = world.object_pose()[0]
    world.camera.set_goal_marker([0.1, 0.0, 0.05], size=[0.1, 0.1, 0.002])  # a flat pad
    world.render(W, H)
    world.set_object_pose(position + [0.05, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    world.restore_state(state)
    np.testing.assert_allclose(world.object_pose()[0], position)
    with world.reset_context():
        pass


@pytest.mark.parametrize("shape", ["cylinder", "rhomboid"])
def test_goal_marker_copies_other_shapes(shape):
    with World(Layout(object=ObjectSpec(shape))) as w:
        plain = w.render(W, H, distance=0.5, target=(0.12, 0.0, 0.05))
        w.camera.set_goal_marker([0.12, 0.0, 0.06])
        assert np.any(w.render(W, H, distance=0.5, target=(0.12, 0.0, 0.05)) != plain)


@pytest.mark.parametrize(
    "args",
    [
        ([0.0, 0.0], None, None),
        ([0.0, 0.0, np.nan], None, None),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], None),
        ([0.0, 0.0, 0.0], None, [0.1, 0.1, 0.0]),
    ],
)
def test_goal_marker_rejects_bad_values(world, args):
    with pytest.raises(InvalidOption):
        world.camera.set_goal_marker(*args)


def test_render_substeps_option_is_validated():
    with pytest.raises(InvalidOption, match="render_substeps"):
        gym.make("amp_gym/PushBox-v1", render_substeps=-1)


def test_render_gifs_command_writes_the_chosen_env_and_refuses_unknown_ids(tmp_path, capsys):
    from agents.gifs import main

    main(["--envs", "amp_gym/PushBox-v1", "--out", str(tmp_path), "--max-steps", "1",
          "--width", "64", "--height", "48"])  # fmt: skip
    assert [p.name for p in tmp_path.iterdir()] == ["PushBox.gif"]
    assert "PushBox (seed 0)" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        main(["--envs", "amp_gym/PushBx-v1", "--out", str(tmp_path)])
    assert exit_info.value.code == 2 and "--envs: unknown" in capsys.readouterr().err


def test_render_gifs_replays_the_actions_of_a_rollout_json(tmp_path, capsys):
    import json

    from agents.gifs import main, render_gif

    greedy = render_gif("amp_gym/PushBox-v1", tmp_path / "g.gif", seed=0, max_steps=2,
                        width=64, height=48)  # fmt: skip
    rollout = {
        "env_id": "amp_gym/PushBox-v1",
        "agent": "search",
        "episodes": [{"seed": 0, "actions": [0]}],
    }
    (tmp_path / "r.json").write_text(json.dumps(rollout))
    main(["--envs", "amp_gym/PushBox-v1", "--actions-from", str(tmp_path / "r.json"),
          "--out", str(tmp_path), "--width", "64", "--height", "48"])  # fmt: skip
    assert "PushBox (seed 0): not solved in 1 steps" in capsys.readouterr().out  # replayed
    assert greedy.n_steps == 2
    with pytest.raises(SystemExit):
        main(["--envs", "amp_gym/PivotBlock-v1", "--actions-from", str(tmp_path / "r.json")])
    assert "the rollout's env" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(SystemExit):
        main(["--envs", "amp_gym/PushBox-v1", "--actions-from", str(tmp_path / "bad.json")])
    assert "not a rollout JSON" in capsys.readouterr().err
