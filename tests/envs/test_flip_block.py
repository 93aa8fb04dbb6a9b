"""FlipBlock-v1: two rolls about successive edges turn the block upside down; one gives 90°."""

from __future__ import annotations

import math
import re

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.envs.flip_block import FlipBlockEnv, FlipBlockTask
from amp_gym.envs.options import resolve_options
from amp_gym.envs.slots import scaled_twist
from amp_gym.envs.variation import draw_parameters, resolve_randomize
from amp_gym.errors import InvalidOption
from amp_gym.sim.transforms import quaternion_multiply, rotation_matrix, yaw_quaternion

ENV_ID = "amp_gym/FlipBlock-v1"


def _y_rotation(angle):
    return np.array([0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)])


class _PoseWorld:
    """What the goal methods read of a World: geometry, object pose and velocity."""

    def __init__(self, geometry):
        self.object_geometry = geometry
        self.position = np.zeros(3)
        self.quaternion = np.array([0.0, 0.0, 0.0, 1.0])
        self.speed = 0.0

    def set_object_pose(self, position, quaternion):
        self.position = np.asarray(position, dtype=float)
        self.quaternion = np.asarray(quaternion, dtype=float)

    def object_pose(self):
        return self.position.copy(), self.quaternion.copy()

    def object_velocity(self):
        return np.array([self.speed, 0.0, 0.0]), np.zeros(3)


def _episode(seed, randomize=True):
    """The task after initialize_episode on a fake world, with the seed's draw."""
    task = FlipBlockTask(resolve_options(FlipBlockTask, {"randomize": randomize}))
    rng = np.random.default_rng(seed)
    obj = task.begin_episode(draw_parameters(task.variation, task.options.randomize, rng))
    world = _PoseWorld(obj.geometry())
    task.initialize_episode(world, rng)
    return task, world


def _roll(world, motion, angle):
    """Turn the fake world's block by ``angle`` about the motion's pivot and axis (exact)."""
    position, q = world.object_pose()
    R = rotation_matrix(q)
    axis = np.asarray(motion.angular) / np.linalg.norm(motion.angular)
    assert axis == pytest.approx([0.0, 1.0, 0.0])
    q1 = quaternion_multiply(q, _y_rotation(angle))
    pivot = np.asarray(motion.pivot)
    world.set_object_pose(position + R @ pivot - rotation_matrix(q1) @ pivot, q1)


def _lowest(world):
    position, q = world.object_pose()
    corners = world.object_geometry.vertices @ rotation_matrix(q).T + position
    return np.sort(corners[:, 2])


# ----------------------------------------------------------------- goal and success


@pytest.mark.parametrize("seed", range(6))
def test_the_two_rolls_lay_the_block_exactly_on_the_goal(seed):
    """Rolling 90° about the bottom front edge, then 90° about the new one, ends at the
    goal pose, resting on the top face; the goal distance halves after the first."""
    task, world = _episode(seed)
    roll1, roll2 = task.motions
    d0 = task.goal_distance(world)
    sx, _, sz = world.object_geometry.extents
    assert d0 == pytest.approx(2 * (sx + sz))
    assert task.roll_angle(world) == pytest.approx(0.0, abs=1e-12)
    _roll(world, roll1, math.pi / 2)
    assert _lowest(world)[:4] == pytest.approx(np.zeros(4), abs=1e-9)  # on its +x face
    assert task.roll_angle(world) == pytest.approx(math.pi / 2)
    assert task.goal_distance(world) == pytest.approx(d0 / 2)
    assert not task.is_success(world)  # one pivot gives only 90°
    _roll(world, roll2, math.pi / 2)
    position, q = world.object_pose()
    assert position == pytest.approx(task.goal["position"], abs=1e-9)
    assert rotation_matrix(q) == pytest.approx(rotation_matrix(task.goal["quaternion"]), abs=1e-9)
    assert rotation_matrix(q)[:, 2] == pytest.approx([0.0, 0.0, -1.0], abs=1e-9)  # top down
    assert _lowest(world)[:4] == pytest.approx(np.zeros(4), abs=1e-9)
    assert task.goal_distance(world) == pytest.approx(0.0, abs=1e-9)
    assert task.roll_angle(world) == pytest.approx(math.pi)
    assert task.is_success(world)


def test_success_needs_the_top_face_down_near_the_goal_at_rest():
    task, world = _episode(3)
    goal, q = task.goal["position"], task.goal["quaternion"]
    world.set_object_pose(goal, q)
    assert task.is_success(world)
    # within the tolerances: 8° off, 3 cm away
    tilted = quaternion_multiply(q, _y_rotation(math.radians(8.0)))
    world.set_object_pose(goal + [0.03, 0.0, 0.0], tilted)
    assert task.is_success(world)
    for position, quaternion in [
        (goal, quaternion_multiply(q, _y_rotation(math.radians(12.0)))),  # 12° off
        (goal, quaternion_multiply(q, _y_rotation(-math.pi / 2))),  # 90°: on a side
        (goal + [0.0, 0.05, 0.0], q),  # 5 cm from the goal
        (goal, quaternion_multiply(yaw_quaternion(1.0), _y_rotation(0.0))),  # upright
    ]:
        world.set_object_pose(position, quaternion)
        assert not task.is_success(world)
    world.set_object_pose(goal, q)
    world.speed = 0.05  # still moving
    assert not task.is_success(world)


def test_upside_down_at_any_yaw_counts():
    """The top face on the table is what counts, not the yaw it ends at."""
    task, world = _episode(1)
    q = quaternion_multiply(yaw_quaternion(0.7), task.goal["quaternion"])
    world.set_object_pose(task.goal["position"], q)
    assert task.is_success(world)


def test_the_goal_is_near_the_start_along_the_heading():
    for seed in range(10):
        task, world = _episode(seed)
        start, q0 = world.object_pose()
        sx, _, sz = world.object_geometry.extents
        offset = task.goal["position"] - start
        heading = rotation_matrix(q0)[:, 0]
        assert offset[:2] == pytest.approx((sx + sz) * heading[:2])
        assert np.linalg.norm(offset[:2]) < 0.14  # near its start
        assert max(abs(task.goal["position"][:2])) < 0.25  # well inside the 0.8 m table


@pytest.mark.parametrize("angle", [0.0, 0.3, math.pi / 2, 2.5, math.pi, math.pi + 0.2, -0.2])
def test_the_roll_angle_and_the_desired_twist_follow_the_forward_roll(angle):
    task, world = _episode(2)
    _, q0 = world.object_pose()
    world.set_object_pose([0.0, 0.0, 0.1], quaternion_multiply(q0, _y_rotation(angle)))
    roll = task.roll_angle(world)
    assert roll == pytest.approx(angle, abs=1e-9)
    twist = task.desired_twist(world)
    assert twist.shape == (6,)
    assert twist[3:] == pytest.approx([0.0, math.pi - angle, 0.0], abs=1e-9)


@pytest.mark.parametrize(("fx", "fz"), [(0.93, 0.93), (0.93, 1.07), (1.07, 0.93), (1.07, 1.07)])
@pytest.mark.parametrize("fy", [0.9, 1.1])
def test_the_two_rolls_are_apart_for_the_slots_at_every_drawn_size(fx, fy, fz):
    """The two motions' cosine in the ranking's ``[v, L w]`` (L: the lying block's
    contact distance, half its diagonal) is above the common 0.3 and below this task's
    ``min_alignment``: at 0.3 one roll's primitives would fill the other's slots."""
    task = FlipBlockTask(
        resolve_options(
            FlipBlockTask,
            {"randomize": {"size_x": (fx, fx), "size_y": (fy, fy), "size_z": (fz, fz)}},
        )
    )
    v = task.variation
    rng = np.random.default_rng(0)
    obj = task.begin_episode(draw_parameters(v, task.options.randomize, rng))
    L = float(np.linalg.norm(obj.size)) / 2
    q = _y_rotation(math.pi / 2)  # lying on +x
    a, b = (scaled_twist(m.displacement(q), L) for m in task.motions)
    cosine = float(a @ b / np.linalg.norm(a) / np.linalg.norm(b))
    assert 0.3 < cosine < task.options.min_alignment


def test_the_motions_pivot_about_the_episodes_bottom_front_edges():
    task, world = _episode(4)
    sx, _, sz = world.object_geometry.extents
    roll1, roll2 = task.motions
    assert (roll1.name, roll2.name) == ("roll@-z", "roll@+z")
    assert roll1.pivot == pytest.approx((sx / 2, 0.0, -sz / 2))
    assert roll2.pivot == pytest.approx((sx / 2, 0.0, sz / 2))
    assert roll1.angular == roll2.angular == (0.0, task.options.rotation_step, 0.0)


# ----------------------------------------------------------------- options and variation


def test_the_task_defaults_differ_where_documented():
    s = resolve_options(FlipBlockTask, {})
    assert (s.fingertip_friction, s.min_alignment, s.table_friction) == (0.8, 0.8, 1.0)
    assert s.rotation_step == pytest.approx(math.radians(15.0))


@pytest.mark.parametrize(
    ("given", "message"),
    [
        ({"rotation_step": 0.0}, "rotation_step: expected a positive number, got 0.0"),
        ({"rotation_step": float("nan")}, "rotation_step: expected a positive number"),
        ({"fingertip_friction": -0.1}, "fingertip_friction"),
        ({"min_alignment": 1.0}, "min_alignment: expected a cosine in [0, 1), got 1.0"),
        ({"object_shape": "box"}, "object_shape: expected one of block for FlipBlock"),
        ({"rotaton_step": 0.1}, "unknown option 'rotaton_step'; did you mean"),
        ({"randomize": {"size_x": (-1.0, 1.0)}}, "randomize['size_x']"),
        ({"randomize": {"x": (-0.5, 0.0)}}, "randomize['x']"),
        ({"randomize": {"edge_distance": (0.2, 0.3)}}, "randomize: unknown key 'edge_distance'"),
    ],
)
def test_bad_options_raise_one_line_naming_the_option(given, message):
    with pytest.raises(InvalidOption, match=re.escape(message)) as error:
        FlipBlockTask(resolve_options(FlipBlockTask, given)).nominal_object()
    assert "\n" not in str(error.value)


def test_the_variation_is_documented_and_drawn_within_its_ranges():
    doc = FlipBlockEnv.__doc__
    section = doc[doc.index("## Starting State") : doc.index("## Episode End")]
    v = FlipBlockTask.variation
    active = resolve_randomize(True, v)
    draws = np.array(
        [list(draw_parameters(v, active, np.random.default_rng(s)).values()) for s in range(200)]
    )
    for j, (key, r) in enumerate(v.items()):
        assert f"``{key}``" in section, key
        if r.unit != "rad":
            assert f"{r.low:g}" in section and f"{r.high:g}" in section, key
        assert np.all(draws[:, j] >= r.low) and np.all(draws[:, j] <= r.high), key
        assert len(set(draws[:, j])) == 200, key  # every quantity varies
    # the rolling-plane aspect stays within the documented 0.87-1.15 (both rolls tip)
    aspect = v["size_x"].high / v["size_z"].low
    assert aspect <= 1.151 and 1 / aspect >= 0.869


@pytest.mark.sim
def test_randomize_false_is_the_nominal_block_at_the_centre():
    env = gym.make(ENV_ID, randomize=False)
    try:
        env.reset(seed=5)
        world = env.unwrapped.world
        assert world.object_geometry.extents == pytest.approx([0.06, 0.08, 0.06])
        position, _ = world.object_pose()
        assert position[:2] == pytest.approx([0.0, 0.0], abs=2e-3)
        goal = env.unwrapped.task.goal["position"]
        assert goal == pytest.approx([0.12, 0.0, 0.03])
    finally:
        env.close()


# ----------------------------------------------------------------- in the simulation


def _greedy(info):
    return int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))


@pytest.mark.sim
def test_each_roll_fills_its_own_slots_and_one_roll_alone_stops_at_90_degrees():
    """Standing, only ``roll@-z`` slots are filled; taking them until none is left lays
    the block on its side (not a success); then only ``roll@+z`` slots are."""
    env = gym.make(ENV_ID, randomize=False)
    try:
        _, info = env.reset(seed=0)
        u = env.unwrapped
        names = info["slot_names"]

        def filled(info, motion):
            return [i for i, n in enumerate(names) if n.endswith(motion) and info["action_mask"][i]]

        assert filled(info, "roll@-z") and not filled(info, "roll@+z")
        for _ in range(10):
            if not filled(info, "roll@-z"):
                break
            _, _, terminated, _, info = env.step(filled(info, "roll@-z")[0])
            assert not terminated
        assert not filled(info, "roll@-z") and filled(info, "roll@+z")
        assert u.task.roll_angle(u.world) == pytest.approx(math.pi / 2, abs=math.radians(5))
        assert not info["is_success"]
        assert info["goal_distance"] < 0.6 * 2 * 0.12  # about half way
    finally:
        env.close()


@pytest.mark.sim
def test_greedy_flips_the_nominal_block_with_both_rolls():
    env = gym.make(ENV_ID, randomize=False)
    try:
        _, info = env.reset(seed=0)
        slots, terminated = [], False
        for _ in range(30):
            action = _greedy(info)
            slots.append(info["slot_names"][action])
            _, _, terminated, _, info = env.step(action)
            if terminated:
                break
        assert info["is_success"] and terminated
        motions = [s.split("/")[1] for s in slots]
        first = motions.index("roll@+z")
        assert set(motions[:first]) == {"roll@-z"} and len(motions) > first
    finally:
        env.close()


@pytest.mark.sim
def test_a_seed_gives_the_same_rollout():
    def rollout():
        env = gym.make(ENV_ID)
        try:
            obs, info = env.reset(seed=7)
            out = [obs]
            for _ in range(4):
                obs, reward, *_, info = env.step(_greedy(info))
                out += [obs, np.array([reward])]
            return out
        finally:
            env.close()

    for a, b in zip(rollout(), rollout(), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.sim
def test_the_spaces_and_the_docstring_tables_follow_the_layout():
    env = gym.make(ENV_ID)
    try:
        u = env.unwrapped
        layout = u.observation_layout
        assert env.observation_space.shape == (layout.size,) and layout.n_slots == u.n_slots
        doc = FlipBlockEnv.__doc__ or ""
        assert f"``Box(float32, ({layout.size},))``" in doc
        assert f"``Discrete({u.n_slots})``" in doc
        (first,) = re.findall(r"\| (\d+) \+ 8i \| slot i: mask bit", doc)
        assert int(first) == layout.slot_offset(0)
        for name in u.slot_names[:-1]:  # every slot's group and motion is documented
            group, motion = name.split("/")
            assert f"``{group}``" in doc and f"``{motion}``" in doc
    finally:
        env.close()


@pytest.mark.sim
def test_a_snapshot_restores_the_half_flipped_block_and_replays_the_same_step():
    env = gym.make(ENV_ID)
    try:
        _, info = env.reset(seed=11)
        u = env.unwrapped
        for _ in range(3):  # the first roll: the block lies on its +x face
            _, _, _, _, info = env.step(_greedy(info))
        assert u.task.roll_angle(u.world) == pytest.approx(math.pi / 2, abs=math.radians(5))
        token = u.save_state()
        action = _greedy(info)
        first = env.step(action)
        u.restore_state(token)
        assert u.task.roll_angle(u.world) == pytest.approx(math.pi / 2, abs=math.radians(5))
        second = env.step(action)
        np.testing.assert_array_equal(first[0], second[0])
        assert first[1] == second[1] and first[4]["primitive"] == second[4]["primitive"]
        u.remove_state(token)
    finally:
        env.close()
