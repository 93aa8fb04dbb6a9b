"""FlipBlock-v1: two rolls about successive edges turn the block upside down; one gives 90°."""

from __future__ import annotations

import math
import re

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.envs.flip_block import DIRECTIONS, FlipBlockEnv, FlipBlockTask, roll_axis
from amp_gym.envs.options import resolve_options
from amp_gym.envs.slots import scaled_twist
from amp_gym.envs.variation import draw_parameters, resolve_randomize
from amp_gym.errors import InvalidOption
from amp_gym.sim.transforms import quaternion_multiply, rotation_matrix, yaw_quaternion

ENV_ID = "amp_gym/FlipBlock-v1"
FIXED = {"goal_offset": (0.0, 0.0), "goal_lateral": (0.0, 0.0)}  # the rest as drawn


def _axis_rotation(axis, angle):
    axis = np.asarray(axis, dtype=float)
    return np.array([*(math.sin(angle / 2) * axis), math.cos(angle / 2)])


def _y_rotation(angle):
    return _axis_rotation([0.0, 1.0, 0.0], angle)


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


def _episode(seed, randomize=True, **options):
    """The task after initialize_episode on a fake world, with the seed's draw."""
    task = FlipBlockTask(resolve_options(FlipBlockTask, {"randomize": randomize, **options}))
    rng = np.random.default_rng(seed)
    obj = task.begin_episode(draw_parameters(task.variation, task.options.randomize, rng))
    world = _PoseWorld(obj.geometry())
    task.initialize_episode(world, rng)
    return task, world


def _all_but_offsets():
    return {key: True for key in FlipBlockTask.variation} | FIXED


def _motion(task, name):
    (motion,) = [m for m in task.motions if m.name == name]
    return motion


def _roll(world, motion, angle):
    """Turn the fake world's block by ``angle`` about the motion's pivot and axis (exact)."""
    position, q = world.object_pose()
    R = rotation_matrix(q)
    axis = np.asarray(motion.angular) / np.linalg.norm(motion.angular)
    q1 = quaternion_multiply(q, _axis_rotation(axis, angle))
    pivot = np.asarray(motion.pivot)
    world.set_object_pose(position + R @ pivot - rotation_matrix(q1) @ pivot, q1)


def _lowest(world):
    position, q = world.object_pose()
    corners = world.object_geometry.vertices @ rotation_matrix(q).T + position
    return np.sort(corners[:, 2])


# ----------------------------------------------------------------- the flip direction


def test_the_direction_is_drawn_per_seed_over_all_four_side_faces():
    drawn = [_episode(seed)[0].direction for seed in range(80)]
    counts = {d: drawn.count(d) for d in DIRECTIONS}
    assert all(n >= 10 for n in counts.values()), counts  # ~uniform: 20 each expected
    assert [_episode(seed)[0].direction for seed in range(80)] == drawn  # a seed's draw
    # drawn after the variation: the world of a seed is the same whatever the direction
    task, world = _episode(3, flip_direction="-y")
    assert task.direction == "-y"
    other, other_world = _episode(3)
    assert other.parameters == task.parameters
    np.testing.assert_array_equal(other_world.object_pose()[0], world.object_pose()[0])


def test_randomize_false_still_draws_the_direction():
    drawn = {_episode(seed, randomize=False)[0].direction for seed in range(40)}
    assert drawn == set(DIRECTIONS)


def test_the_roll_axis_turns_the_top_towards_its_side_face():
    for d in DIRECTIONS:
        axis = roll_axis(d)
        R = rotation_matrix(_axis_rotation(axis, math.pi / 2))
        normal = np.zeros(3)
        normal["xy".index(d[1])] = 1.0 if d[0] == "+" else -1.0
        assert R[:, 2] == pytest.approx(normal, abs=1e-12)  # the top where the face was
        assert R @ normal == pytest.approx([0.0, 0.0, -1.0], abs=1e-12)  # that face down


# ----------------------------------------------------------------- goal and success


@pytest.mark.parametrize("direction", DIRECTIONS)
@pytest.mark.parametrize("seed", range(3))
def test_the_two_rolls_lay_the_block_exactly_on_the_goal(seed, direction):
    """Rolling 90° about the bottom front edge towards the direction, then 90° about the
    new one, ends at the goal pose (zero offsets), resting on the top face; the goal
    distance halves after the first; the other directions' rolls do not flip it there."""
    task, world = _episode(seed, randomize=_all_but_offsets(), flip_direction=direction)
    roll1, roll2 = _motion(task, f"roll{direction}@-z"), _motion(task, f"roll{direction}@+z")
    d0 = task.goal_distance(world)
    extents = world.object_geometry.extents
    e = extents["xy".index(direction[1])]
    assert d0 == pytest.approx(2 * (e + extents[2]))
    assert task.roll_angle(world) == pytest.approx(0.0, abs=1e-12)
    _roll(world, roll1, math.pi / 2)
    assert _lowest(world)[:4] == pytest.approx(np.zeros(4), abs=1e-9)  # on that side face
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
    # towards another side face, two rolls flip the block too, but elsewhere
    for other in DIRECTIONS:
        if other != direction:
            task2, world2 = _episode(seed, randomize=_all_but_offsets(), flip_direction=direction)
            _roll(world2, _motion(task2, f"roll{other}@-z"), math.pi / 2)
            _roll(world2, _motion(task2, f"roll{other}@+z"), math.pi / 2)
            assert task2._flip_error(world2) == pytest.approx(0.0, abs=1e-9)
            assert not task2.is_success(world2)


@pytest.mark.parametrize("direction", DIRECTIONS)
@pytest.mark.parametrize("seed", range(4))
def test_only_a_roll_towards_the_drawn_face_reduces_the_goal_distance(seed, direction):
    """Rolling the standing block 15°, 30°, ... 90° about a bottom edge: towards the drawn
    face the goal distance falls every step (to half at 90°, zero offsets); towards any
    other face (across the roll or back) it rises every step, the angle term by ``ℓ θ``
    (the drawn goal offsets included: the position term cannot make up for it)."""
    task, world = _episode(seed, randomize=_all_but_offsets(), flip_direction=direction)
    d0 = task.goal_distance(world)
    angles = np.radians(np.arange(15.0, 91.0, 15.0))
    for other in DIRECTIONS:
        for randomize in (_all_but_offsets(), True):
            task2, world2 = _episode(seed, randomize=randomize, flip_direction=direction)
            start = task2.goal_distance(world2)
            distances = []
            for step in np.diff(angles, prepend=0.0):
                _roll(world2, _motion(task2, f"roll{other}@-z"), step)
                distances.append(task2.goal_distance(world2))
            gains = np.diff([start, *distances])
            if other == direction:
                if randomize is not True:
                    assert np.all(gains < 0), gains
                    assert distances[-1] == pytest.approx(d0 / 2)
            else:
                assert np.all(gains > 0), (other, randomize, gains)
                position = np.linalg.norm(task2._position_error(world2))
                angle_term = distances[-1] - position
                assert angle_term == pytest.approx(task2.length_scale * 1.5 * math.pi)


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_the_angle_term_ignores_yaw_and_is_zero_upside_down_at_any_yaw(direction):
    task, world = _episode(5, flip_direction=direction)
    position, q0 = world.object_pose()
    axis = roll_axis(direction)
    for angle in (0.0, 0.4, math.pi / 2, 2.8, math.pi):
        for tilt in (axis, np.cross(axis, [0.0, 0.0, 1.0])):  # along or across the roll
            q = quaternion_multiply(q0, _axis_rotation(tilt, angle))
            world.set_object_pose(position, q)
            expected = task.goal_distance(world)
            for yaw in (0.5, -2.0, math.pi):
                world.set_object_pose(position, quaternion_multiply(yaw_quaternion(yaw), q))
                assert task.goal_distance(world) == pytest.approx(expected, abs=1e-9)
    for yaw in (0.0, 1.3, -2.9):
        q = quaternion_multiply(yaw_quaternion(yaw), task.goal["quaternion"])
        world.set_object_pose(task.goal["position"], q)
        assert task.goal_distance(world) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("seed", range(8))
def test_the_goal_is_the_rolls_landing_moved_by_the_drawn_offsets(seed):
    task, world = _episode(seed)
    start, q0 = world.object_pose()
    R0 = rotation_matrix(q0)
    axis = roll_axis(task.direction)
    heading, aside = R0 @ np.cross(axis, [0.0, 0.0, 1.0]), R0 @ axis
    extents = world.object_geometry.extents
    travel = extents["xy".index(task.direction[1])] + extents[2]
    p = task.parameters
    offset = task.goal["position"] - start
    assert offset[:2] == pytest.approx(
        ((travel + p["goal_offset"]) * heading + p["goal_lateral"] * aside)[:2]
    )
    assert task.goal["position"][2] == pytest.approx(extents[2] / 2)
    assert np.linalg.norm(offset[:2]) < 0.22  # near its start
    assert max(abs(task.goal["position"][:2])) < 0.3  # well inside the 0.8 m table


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_success_needs_the_top_face_down_near_the_goal_at_rest(direction):
    task, world = _episode(3, flip_direction=direction)
    goal, q = task.goal["position"], task.goal["quaternion"]
    axis = roll_axis(direction)
    world.set_object_pose(goal, q)
    assert task.is_success(world)
    # within the tolerances: 8° off, 1.5 cm away
    tilted = quaternion_multiply(q, _axis_rotation(axis, math.radians(8.0)))
    world.set_object_pose(goal + [0.015, 0.0, 0.0], tilted)
    assert task.is_success(world)
    for position, quaternion in [
        (goal, quaternion_multiply(q, _axis_rotation(axis, math.radians(12.0)))),  # 12° off
        (goal, quaternion_multiply(q, _axis_rotation(axis, -math.pi / 2))),  # on a side
        (goal + [0.0, 0.025, 0.0], q),  # 2.5 cm from the goal
        (goal, yaw_quaternion(1.0)),  # upright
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


@pytest.mark.parametrize("direction", DIRECTIONS)
@pytest.mark.parametrize("angle", [0.0, 0.3, math.pi / 2, 2.5, math.pi, math.pi + 0.2, -0.2])
def test_the_roll_angle_and_the_desired_twist_follow_the_forward_roll(angle, direction):
    task, world = _episode(2, flip_direction=direction)
    _, q0 = world.object_pose()
    axis = roll_axis(direction)
    world.set_object_pose([0.0, 0.0, 0.1], quaternion_multiply(q0, _axis_rotation(axis, angle)))
    assert task.roll_angle(world) == pytest.approx(angle, abs=1e-9)
    twist = task.desired_twist(world)
    assert twist.shape == (6,)
    assert twist[3:] == pytest.approx((math.pi - angle) * axis, abs=1e-9)
    x, y = task.extra_observation(world)[1:]
    assert roll_axis(direction) == pytest.approx([-y, x, 0.0])


@pytest.mark.parametrize(("fx", "fz"), [(0.93, 0.93), (0.93, 1.07), (1.07, 0.93), (1.07, 1.07)])
@pytest.mark.parametrize("fy", [0.93, 1.07])
def test_the_two_rolls_are_apart_for_the_slots_at_every_drawn_size(fx, fy, fz):
    """Towards each side face, the two motions' cosine in the ranking's ``[v, L w]`` (L:
    the lying block's contact distance, half its diagonal) is above the common 0.3 and
    below this task's ``min_alignment``: at 0.3 one roll's primitives would fill the
    other's slots. Every other motion is below ``min_alignment`` too."""
    task = FlipBlockTask(
        resolve_options(
            FlipBlockTask,
            {"randomize": {"size_x": (fx, fx), "size_y": (fy, fy), "size_z": (fz, fz)}},
        )
    )
    rng = np.random.default_rng(0)
    obj = task.begin_episode(draw_parameters(task.variation, task.options.randomize, rng))
    L = float(np.linalg.norm(obj.size)) / 2
    for d in DIRECTIONS:
        q = _axis_rotation(roll_axis(d), math.pi / 2)  # lying on d
        twists = {m.name: scaled_twist(m.displacement(q), L) for m in task.motions}
        units = {n: t / np.linalg.norm(t) for n, t in twists.items()}
        assert 0.3 < units[f"roll{d}@-z"] @ units[f"roll{d}@+z"] < task.options.min_alignment
        names = list(units)
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                assert units[a] @ units[b] < task.options.min_alignment, (a, b)


def test_the_motions_pivot_about_the_episodes_bottom_front_edges():
    task, world = _episode(4)
    half = np.asarray(world.object_geometry.extents) / 2
    a = task.options.rotation_step
    names = [m.name for m in task.motions]
    assert names[8:] == ["+x", "-x", "+y", "-y"]
    for d in DIRECTIONS:
        front = np.zeros(3)
        k = "xy".index(d[1])
        front[k] = half[k] if d[0] == "+" else -half[k]
        for edge in (-1.0, 1.0):
            motion = _motion(task, f"roll{d}@{'+' if edge > 0 else '-'}z")
            assert motion.pivot == pytest.approx(front + [0.0, 0.0, edge * half[2]])
            assert motion.angular == pytest.approx(a * roll_axis(d))
    slides = np.eye(3)[[0, 0, 1, 1]] * [[1], [-1], [1], [-1]]
    for name, linear in zip(names[8:], slides, strict=True):
        assert _motion(task, name).linear == pytest.approx(task.options.translation_step * linear)


# ----------------------------------------------------------------- options and variation


def test_the_task_defaults_differ_where_documented():
    s = resolve_options(FlipBlockTask, {})
    assert (s.fingertip_friction, s.min_alignment, s.table_friction) == (0.8, 0.8, 1.0)
    assert s.rotation_step == pytest.approx(math.radians(15.0))
    assert (s.translation_step, s.flip_direction) == (0.025, None)
    assert resolve_options(FlipBlockTask, {"flip_direction": "-y"}).flip_direction == "-y"


@pytest.mark.parametrize(
    ("given", "message"),
    [
        ({"rotation_step": 0.0}, "rotation_step: expected a positive number, got 0.0"),
        ({"rotation_step": float("nan")}, "rotation_step: expected a positive number"),
        ({"translation_step": -0.01}, "translation_step: expected a positive number"),
        ({"flip_direction": "+z"}, "flip_direction: expected one of +x, -x, +y, -y or None"),
        ({"flip_direction": 1}, "flip_direction: expected one of +x, -x, +y, -y or None"),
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
    # every rolling plane's aspect stays within the documented 0.87-1.15 (both rolls tip)
    for side in ("size_x", "size_y"):
        aspect = v[side].high / v["size_z"].low
        assert aspect <= 1.151 and v[side].low / v["size_z"].high >= 0.869


@pytest.mark.sim
def test_randomize_false_is_the_nominal_block_at_the_centre():
    env = gym.make(ENV_ID, randomize=False, flip_direction="+x")
    try:
        env.reset(seed=5)
        world = env.unwrapped.world
        assert world.object_geometry.extents == pytest.approx([0.06, 0.06, 0.06])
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
@pytest.mark.parametrize("direction", ["+x", "-y"])
def test_each_roll_fills_its_own_slots_and_one_roll_alone_stops_at_90_degrees(direction):
    """Standing, no ``@+z`` roll slot is filled; taking the direction's ``@-z`` slots
    until none is left lays the block on its side (not a success); then its ``@+z``
    slots are filled and its ``@-z`` slots are not."""
    env = gym.make(ENV_ID, randomize=False, flip_direction=direction)
    try:
        _, info = env.reset(seed=0)
        u = env.unwrapped
        names = info["slot_names"]
        first, second = f"roll{direction}@-z", f"roll{direction}@+z"

        def filled(info, motion):
            return [i for i, n in enumerate(names) if n.endswith(motion) and info["action_mask"][i]]

        assert filled(info, first) and not filled(info, "@+z")
        for _ in range(10):
            if not filled(info, first):
                break
            _, _, terminated, _, info = env.step(filled(info, first)[0])
            assert not terminated
        assert not filled(info, first) and filled(info, second)
        assert u.task.roll_angle(u.world) == pytest.approx(math.pi / 2, abs=math.radians(5))
        assert not info["is_success"]
        assert info["goal_distance"] < 0.6 * 2 * 0.12  # about half way
    finally:
        env.close()


@pytest.mark.sim
@pytest.mark.parametrize("direction", DIRECTIONS)
def test_greedy_flips_the_nominal_block_with_both_rolls_towards_its_direction(direction):
    env = gym.make(ENV_ID, randomize=False, flip_direction=direction)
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
        first = motions.index(f"roll{direction}@+z")
        assert set(motions[:first]) == {f"roll{direction}@-z"}
        assert set(motions[first:]) == {f"roll{direction}@+z"}
    finally:
        env.close()


@pytest.mark.sim
def test_greedy_slides_the_flipped_block_to_an_offset_goal():
    """With the goal 5 cm past where the rolls lay the block, greedy rolls and then
    slides it on along the heading to within 2 cm: along its ``+y``, since the half
    turn about the x axis has turned the block's y axis around."""
    env = gym.make(
        ENV_ID,
        randomize={"goal_offset": (0.05, 0.05)},
        flip_direction="-y",
    )
    try:
        _, info = env.reset(seed=0)
        motions = []
        for _ in range(30):
            action = _greedy(info)
            motions.append(info["slot_names"][action].split("/")[1])
            _, _, terminated, _, info = env.step(action)
            if terminated:
                break
        assert info["is_success"]
        after = motions[len(motions) - motions[::-1].index("roll-y@+z") :]
        assert after and set(after) <= {"+y", "+x", "-x"} and "+y" in after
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
        for i, name in enumerate(u.slot_names[:-1]):  # every slot's group and motion
            group, motion = name.split("/")
            assert f"``{group}``" in doc and f"``{motion}``" in doc
            if i >= 16:
                assert f"``{name}``" in doc
        for k, d in enumerate(DIRECTIONS):  # slot 4 k + j, as documented
            assert list(u.slot_names[4 * k : 4 * k + 4]) == [
                f"high_{d[1]}/roll{d}@-z",
                f"high_{d[1]}/roll{d}@+z",
                f"centre/roll{d}@-z",
                f"centre/roll{d}@+z",
            ]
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
