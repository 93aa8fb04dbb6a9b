"""RetrieveBottle-v1: the corner blocks every grasp and every press-up until a pivot (Fig. 17)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.envs.pick_up_book import lowest_height
from amp_gym.envs.retrieve_bottle import separation
from amp_gym.errors import InvalidOption
from amp_gym.sim.geometry import EnvironmentBox, box_geometry
from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion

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
        c = env.unwrapped.parameters["clearance"]
        assert c == pytest.approx(0.015)  # nominal
        # at the start: the lift to do, flush with the wall, flush with the obstacle
        # (nominal gap 0), so both clearances are short by all of c
        assert info["goal_distance"] == pytest.approx(math.sqrt(0.03**2 + 2 * c**2), abs=1e-3)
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


# ------------------------------------------------------------------ the goal region


def _boxes(world) -> dict[str, object]:
    return {b.name: b for b in world.environment_boxes()}


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4, 5])
def test_the_goal_pose_is_lifted_and_clear_of_the_wall_and_the_obstacle(seed):
    env = gym.make(ENV_ID)
    try:
        _, info = env.reset(seed=seed)
        u = env.unwrapped
        world, task = u.world, u.task
        p = u.parameters
        c, lift = p["clearance"], task.options.lift_height
        assert 0.005 <= c <= 0.03
        boxes = _boxes(world)
        # at the start, flush with the wall (settled: within 0.1 mm of its face), so its
        # clearance is short by all of c
        assert separation(world, boxes["wall"])[0] == pytest.approx(0.0, abs=1e-4)
        assert info["goal_distance"] >= math.hypot(lift, c) - 1e-4
        world.set_object_pose(task.goal["position"], task.goal["quaternion"])
        wall, n_wall = separation(world, boxes["wall"])
        obstacle, _ = separation(world, boxes["obstacle"])
        assert wall == pytest.approx(c, abs=1e-9)  # exactly the clearance from the wall
        assert obstacle >= c - 1e-9 and obstacle == pytest.approx(max(c, p["obstacle_gap"]))
        assert lowest_height(world) == pytest.approx(lift, abs=1e-9)
        assert task.goal_distance(world) == pytest.approx(0.0, abs=1e-9)
        x_corner = rotation_matrix(yaw_quaternion(p["yaw"]))[:, 0]
        np.testing.assert_allclose(n_wall, -x_corner, atol=1e-12)  # measured off its face
        # the goal is upright at the start's yaw
        np.testing.assert_allclose(task.goal["quaternion"], yaw_quaternion(p["yaw"]))
    finally:
        env.close()


def test_a_goal_distance_of_zero_is_a_success_and_touching_the_wall_is_not():
    """Greedy episodes: every state at distance 0 is a success; touching a box costs c.

    Seed 100000 (gap 3 cm) is the case that used to fail: the grasp lifts the carton
    along the wall to ``lift_height``; it touches the wall, so it is short of the goal by
    the whole clearance; a tilt frees it and ends the episode at distance 0.
    """
    from agents.greedy import greedy_action

    env = gym.make(ENV_ID)
    zeros = touching_lifted = 0
    try:
        for seed in (100000, 100001, 100003, 100005):
            _, info = env.reset(seed=seed)
            u = env.unwrapped
            c = u.parameters["clearance"]
            lift = u.task.options.lift_height
            for _ in range(12):
                _, _, terminated, truncated, info = env.step(greedy_action(info, 16))
                world = u.world
                touching = {e.body for e in world.environment_contacts()} & {"wall", "obstacle"}
                if info["goal_distance"] == 0.0:
                    zeros += 1
                    assert info["is_success"], seed
                if touching:
                    # a reported contact is within Bullet's contact margin of the box
                    assert info["goal_distance"] >= c - 2e-3, seed
                    assert not info["is_success"], seed
                    touching_lifted += lowest_height(world) >= lift
                if terminated or truncated:
                    break
            assert info["is_success"], seed
    finally:
        env.close()
    assert zeros >= 1  # not vacuous
    assert touching_lifted >= 1  # the old defect's state occurs (distance 0 before)


# ------------------------------------------------------------------ separation


class _PoseWorld:
    """What :func:`separation` reads: the object's pose and geometry."""

    def __init__(self, geometry, position, quaternion):
        self.object_geometry = geometry
        self._pose = (np.asarray(position, dtype=float), np.asarray(quaternion, dtype=float))

    def object_pose(self):
        return self._pose


_CARTON = box_geometry(np.array([0.06, 0.07, 0.15]))
_BOX = EnvironmentBox(
    "obstacle",
    np.array([0.05, 0.03, 0.06]),
    np.array([0.01, -0.02, 0.06]),
    yaw_quaternion(0.4),
)


def _random_quaternion(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def test_separation_is_exact_off_a_face():
    R = rotation_matrix(_BOX.quaternion)
    for k, sign in [(0, 1), (0, -1), (1, 1), (1, -1), (2, 1)]:
        for gap in (0.0, 0.004, 0.03):
            n = sign * R[:, k]
            # the carton upright at the box's yaw, its nearest face ``gap`` off the box's
            reach = _BOX.half_extents[k] + _CARTON.extents[k] / 2 + gap
            world = _PoseWorld(_CARTON, _BOX.position + reach * n, _BOX.quaternion)
            value, normal = separation(world, _BOX)
            assert value == pytest.approx(gap, abs=1e-12)
            np.testing.assert_allclose(normal, n, atol=1e-12)


def test_separation_bounds_the_distance_from_below_and_is_negative_on_overlap():
    """Random poses: every point of the carton is at least ``separation`` from the box.

    The carton's surface is sampled densely (its faces on a grid); a sample inside the
    box makes the separation negative.
    """
    rng = np.random.default_rng(7)
    half = _CARTON.extents / 2
    grid = np.linspace(-1.0, 1.0, 7)
    samples = np.array(
        [[a, b, c] for a in grid for b in grid for c in grid if max(abs(a), abs(b), abs(c)) == 1]
    ) * half
    n_clear = n_overlap = 0
    for _ in range(300):
        q = _random_quaternion(rng)
        position = _BOX.position + rng.uniform(-0.15, 0.15, size=3)
        world = _PoseWorld(_CARTON, position, q)
        value, normal = separation(world, _BOX)
        assert np.linalg.norm(normal) == pytest.approx(1.0)
        distances = _BOX.signed_distance(samples @ rotation_matrix(q).T + position)
        assert distances.min() >= value - 1e-12
        if value > 0.0:
            n_clear += 1
        if distances.min() < 0.0:
            n_overlap += 1
            assert value < 0.0
    assert n_clear > 30 and n_overlap > 30  # both cases are exercised


def test_the_desired_twist_makes_up_the_shortfalls_and_is_at_least_1_cm(env):
    env.reset(seed=0)
    u = env.unwrapped
    world, task = u.world, u.task
    p = u.parameters
    c, lift = p["clearance"], task.options.lift_height

    def world_twist():
        twist = task.desired_twist(world)
        np.testing.assert_array_equal(twist[3:], 0.0)  # a translation
        return rotation_matrix(world.object_pose()[1]) @ twist[:3]

    # nominal world: yaw 0, flush with the wall (+x) and the obstacle (+y, gap 0)
    np.testing.assert_allclose(world_twist(), [-c, -c, lift], atol=2e-4)
    world.set_object_pose(task.goal["position"], task.goal["quaternion"])
    np.testing.assert_allclose(world_twist(), [0.0, 0.0, 0.01], atol=1e-12)  # at the goal
    world.set_object_pose(task.goal["position"] - [0.0, 0.0, 0.004], task.goal["quaternion"])
    np.testing.assert_allclose(world_twist(), [0.0, 0.0, 0.01], atol=1e-12)  # lengthened
