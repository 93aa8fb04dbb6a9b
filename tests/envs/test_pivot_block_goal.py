"""PivotBlock's goal lays the chosen side face flat, for the block and the rhomboid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from amp_gym.envs.options import resolve_options
from amp_gym.envs.pivot_block import PivotBlockTask
from amp_gym.sim.transforms import rotation_matrix

_LEAN = 0.3  # rad: the rhomboid's default lean (amp_gym/sim/specs.py)


def _task(shape):
    return PivotBlockTask(resolve_options(PivotBlockTask, {"object_shape": shape}))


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


class _PoseWorld:
    """What the goal methods read of a World: geometry, object pose and velocity."""

    def __init__(self, geometry, position=None, quaternion=None, speed=0.0):
        self.object_geometry = geometry
        self.position = None if position is None else np.asarray(position, dtype=float)
        self.quaternion = None if quaternion is None else np.asarray(quaternion, dtype=float)
        self.speed = speed

    def set_object_pose(self, position, quaternion):
        self.position = np.asarray(position, dtype=float)
        self.quaternion = np.asarray(quaternion, dtype=float)

    def object_pose(self):
        return self.position.copy(), self.quaternion.copy()

    def object_velocity(self):
        return np.array([self.speed, 0.0, 0.0]), np.zeros(3)


def _episode(seed, active):
    """A block task after initialize_episode with only the ``active`` ranges drawn."""
    from amp_gym.envs.variation import draw_parameters

    task = _task("block")
    rng = np.random.default_rng(seed)
    obj = task.begin_episode(draw_parameters(task.variation, active, rng))
    world = _PoseWorld(obj.geometry())
    task.initialize_episode(world, rng)
    return task, world


def test_goal_offset_ranges_are_declared_last():
    spec = PivotBlockTask.variation["goal_offset"]
    assert (spec.low, spec.high, spec.unit, spec.nominal) == (-0.12, 0.12, "m", 0.0)
    spec = PivotBlockTask.variation["goal_lateral"]
    assert (spec.low, spec.high, spec.unit, spec.nominal) == (-0.08, 0.08, "m", 0.0)
    # drawn last, so the other quantities of a seed are what they were without them
    assert list(PivotBlockTask.variation)[-2:] == ["goal_offset", "goal_lateral"]


@pytest.mark.parametrize(
    ("offset", "lateral"), [(-0.12, 0.0), (-0.05, 0.08), (0.07, -0.03), (0.12, -0.08)]
)
def test_goal_offsets_move_the_goal_along_the_heading_and_the_pivot_axis(offset, lateral):
    """Same seed, same yaw and side: the goal (relative to the start) moves by exactly
    ``offset`` along the direction the block falls and ``lateral`` along its y axis."""
    for seed in range(5):
        yaw = {"yaw": (-math.pi, math.pi)}
        task0, world0 = _episode(seed, {**yaw, "goal_offset": (0.0, 0.0)})
        task1, world1 = _episode(
            seed, {**yaw, "goal_offset": (offset, offset), "goal_lateral": (lateral, lateral)}
        )
        side = float(task1.goal["side"])
        assert float(task0.goal["side"]) == side
        R0 = rotation_matrix(world1.quaternion)
        assert R0 == pytest.approx(rotation_matrix(world0.quaternion))
        heading = side * R0[:, 0]
        shift = (task1.goal["position"] - world1.position) - (
            task0.goal["position"] - world0.position
        )
        assert shift == pytest.approx(offset * heading + lateral * R0[:, 1], abs=1e-9)
        assert task1.goal["quaternion"] == pytest.approx(task0.goal["quaternion"], abs=1e-12)


_GOALS = {"yaw": (-math.pi, math.pi), "goal_offset": (-0.12, 0.12), "goal_lateral": (-0.08, 0.08)}


def _lying(seed=3):
    """A task and a world with the block exactly at its goal pose (drawn offset)."""
    task, world = _episode(seed, _GOALS)
    world.set_object_pose(task.goal["position"], task.goal["quaternion"])
    return task, world


def test_success_needs_the_goal_position_orientation_and_rest():
    task, world = _lying()
    goal = task.goal["position"].copy()
    assert task.is_success(world)
    for dxy, expected in [(0.015, True), (0.019, True), (0.021, False), (0.05, False)]:
        for direction in ([1.0, 0.0, 0.0], [0.6, -0.8, 0.0]):
            world.set_object_pose(goal + dxy * np.array(direction), task.goal["quaternion"])
            assert task.is_success(world) is expected, (dxy, direction)
    # a block 15° short of lying, at the goal position: not lying
    q = task.goal["quaternion"]
    turn = np.array([0.0, math.sin(math.radians(7.5)), 0.0, math.cos(math.radians(7.5))])
    from amp_gym.sim.transforms import quaternion_multiply

    world.set_object_pose(goal, quaternion_multiply(q, turn))
    assert not task.is_success(world)
    world.set_object_pose(goal, q)
    world.speed = 0.05  # m/s: still moving
    assert not task.is_success(world)


def test_goal_distance_adds_the_position_error():
    task, world = _lying()
    assert task.goal_distance(world) == pytest.approx(0.0, abs=1e-7)
    goal = task.goal["position"]
    world.set_object_pose(goal + np.array([0.03, -0.04, 0.0]), task.goal["quaternion"])
    assert task.goal_distance(world) == pytest.approx(0.05, abs=1e-7)


def test_desired_twist_of_a_lying_block_is_the_slide_to_the_goal():
    """At the goal orientation the rotation part vanishes and the linear part is the
    horizontal goal error in the object frame (random errors)."""
    task, world = _lying()
    rng = np.random.default_rng(0)
    q = task.goal["quaternion"]
    R = rotation_matrix(q)
    for _ in range(20):
        error = np.array([*rng.uniform(-0.1, 0.1, 2), 0.0])
        world.set_object_pose(task.goal["position"] - error, q)
        twist = task.desired_twist(world)
        assert twist[3:] == pytest.approx(np.zeros(3), abs=1e-9)
        assert twist[:3] == pytest.approx(R.T @ error, abs=1e-9)


def test_desired_twist_of_a_standing_block_pivots_then_slides():
    """Upright at the start: the rotation about the goal-side bottom edge (the v0 twist)
    plus the goal offsets along the heading and the pivot axis, in the object frame."""
    for seed in range(6):
        task, world = _episode(seed, _GOALS)
        side = float(task.goal["side"])
        twist = task.desired_twist(world)
        R0 = rotation_matrix(world.quaternion)
        angle = task._lying_angle(int(side), world.object_geometry)
        assert twist[3:] == pytest.approx([0.0, angle, 0.0], abs=1e-9)
        edge = np.array(task._edges(world.object_geometry)[0 if side > 0 else 1])
        offset = np.array(
            [task.parameters["goal_offset"] * side, task.parameters["goal_lateral"], 0.0]
        )
        expected = -np.cross(twist[3:], edge) + offset
        expected_world = R0 @ expected
        assert (R0 @ twist[:3])[:2] == pytest.approx(expected_world[:2], abs=1e-9)
