"""Per-episode variation: the randomize option, the draws, the documented ranges, the world."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from amp_gym.envs import ENV_IDS
from amp_gym.envs.flip_block import FlipBlockEnv, FlipBlockTask
from amp_gym.envs.options import resolve_options
from amp_gym.envs.pick_up_book import PickUpBookEnv, PickUpBookTask
from amp_gym.envs.pivot_block import PivotBlockEnv, PivotBlockTask
from amp_gym.envs.push_box import PushBoxEnv, PushBoxTask
from amp_gym.envs.retrieve_bottle import RetrieveBottleEnv, RetrieveBottleTask
from amp_gym.envs.variation import (
    OBJECT_KEYS,
    Range,
    draw_parameters,
    nominal_parameters,
    resolve_randomize,
    scaled_object,
)
from amp_gym.errors import InvalidOption
from amp_gym.sim import ObjectSpec

TASKS = (PushBoxTask, PivotBlockTask, PickUpBookTask, RetrieveBottleTask, FlipBlockTask)
ENVS = (PushBoxEnv, PivotBlockEnv, PickUpBookEnv, RetrieveBottleEnv, FlipBlockEnv)


# ----------------------------------------------------------------- declarations


@pytest.mark.parametrize("task", TASKS, ids=lambda t: t.name)
def test_every_task_draws_the_object_factors_first_then_its_pose(task):
    keys = list(task.variation)
    assert keys[: len(OBJECT_KEYS)] == list(OBJECT_KEYS)
    assert "yaw" in keys
    assert {"x", "y"} <= set(keys) or "edge_distance" in keys  # a start position
    for key, r in task.variation.items():
        assert r.relative == (key in OBJECT_KEYS)
        assert r.limits[0] <= r.low <= r.high <= r.limits[1]


@pytest.mark.parametrize(
    ("task", "env"), list(zip(TASKS, ENVS, strict=True)), ids=lambda x: x.__name__
)
def test_the_docstring_documents_every_drawn_quantity_with_its_range(task, env):
    start = env.__doc__.index("## Starting State")
    section = env.__doc__[start : env.__doc__.index("## Episode End")]
    for key, r in task.variation.items():
        assert f"``{key}``" in section, key
        if r.unit != "rad":  # angles are written with π
            assert f"{r.low:g}" in section and f"{r.high:g}" in section, key


@pytest.mark.parametrize("task", TASKS, ids=lambda t: t.name)
def test_the_ranges_really_vary_each_task(task):
    """Sizes, mass and frictions vary by >= 10 % somewhere, the start pose by >= 5 cm."""
    v = task.variation
    for key in ("mass", "size_y", "size_z", "table_friction", "fingertip_friction"):
        assert v[key].high - v[key].low >= 0.1, key
    spans = [v[k].high - v[k].low for k in ("x", "y", "edge_distance") if k in v]
    assert max(spans) >= 0.05


def test_pick_up_book_draws_keep_the_pinch_within_its_force_limit():
    """The pinch's force grows with mass x lever and falls with friction x thickness:
    no drawn book needs more than the nominal book's 21 N x 1.13 (22 cm lever) x 0.9."""
    v = PickUpBookTask.variation
    assert v["mass"].high * v["size_x"].high <= 1.0
    assert v["fingertip_friction"].low >= 1.0 and v["size_z"].low >= 1.0
    assert v["object_friction"].low >= 1.0
    assert v["size_x"].low >= 1.0  # a shorter book tips when a slide overshoots


# ----------------------------------------------------------------- the option


def test_randomize_true_false_and_a_dict():
    v = PushBoxTask.variation
    assert resolve_randomize(True, v) == {k: (r.low, r.high) for k, r in v.items()}
    assert resolve_randomize(False, v) == {}
    got = resolve_randomize({"yaw": (0.0, 1.0), "mass": 0.2, "x": True}, v)
    assert list(got) == ["mass", "x", "yaw"]  # declaration order
    assert got["mass"] == pytest.approx((0.8, 1.2)) and got["x"] == (v["x"].low, v["x"].high)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("yes", "randomize: expected True, False or a dict"),
        (None, "randomize: expected True, False or a dict"),
        ({"mas": 0.1}, "unknown key 'mas'; did you mean \"mass\""),
        ({"mass": -0.1}, "randomize['mass']: expected a spread in [0, 1)"),
        ({"mass": 1.0}, "randomize['mass']: expected a spread in [0, 1)"),
        ({"mass": (1.2, 0.8)}, "randomize['mass']: expected 0.001 <= low <= high <= 3"),
        ({"mass": (float("nan"), 1.0)}, "randomize['mass']"),
        ({"mass": (0.0, 1.0)}, "randomize['mass']"),
        ({"table_friction": (-0.1, 1.0)}, "randomize['table_friction']"),
        ({"fingertip_friction": (0.5, math.inf)}, "randomize['fingertip_friction']"),
        ({"x": 0.1}, "randomize['x']: expected (low, high) in m"),
        ({"x": (-0.5, 0.0)}, "randomize['x']"),
        ({"yaw": "wide"}, "randomize['yaw']: expected (low, high) in rad"),
        ({"size_x": (0.9, 1.0, 1.1)}, "randomize['size_x']"),
        ({"size_x": (True, 1.0)}, "randomize['size_x']"),
    ],
)
def test_bad_randomize_values_raise_one_line_naming_the_option(value, message):
    with pytest.raises(InvalidOption, match=re.escape(message)) as error:
        resolve_options(PushBoxTask, {"randomize": value})
    assert "\n" not in str(error.value)


def test_task_specific_keys_are_checked_against_the_tasks_own_limits():
    with pytest.raises(InvalidOption, match=re.escape("randomize['obstacle_gap']")):
        resolve_options(RetrieveBottleTask, {"randomize": {"obstacle_gap": (-0.01, 0.02)}})
    with pytest.raises(InvalidOption, match="unknown key 'obstacle_gap'"):
        resolve_options(PushBoxTask, {"randomize": {"obstacle_gap": (0.0, 0.02)}})
    s = resolve_options(RetrieveBottleTask, {"randomize": {"obstacle_gap": (0.0, 0.05)}})
    assert s.randomize == {"obstacle_gap": (0.0, 0.05)}


# ----------------------------------------------------------------- the draws


@pytest.mark.parametrize("task", TASKS, ids=lambda t: t.name)
def test_draws_stay_in_their_ranges_and_cover_them(task):
    active = resolve_randomize(True, task.variation)
    draws = np.array(
        [
            list(draw_parameters(task.variation, active, np.random.default_rng(s)).values())
            for s in range(300)
        ]
    )
    for j, (key, r) in enumerate(task.variation.items()):
        assert np.all(draws[:, j] >= r.low) and np.all(draws[:, j] <= r.high), key
        if r.high > r.low:  # uniform: 300 draws come within 2 % of both ends
            span = r.high - r.low
            assert draws[:, j].min() < r.low + 0.02 * span, key
            assert draws[:, j].max() > r.high - 0.02 * span, key


def test_draws_are_a_function_of_the_seed_not_of_the_dicts_order():
    v = PushBoxTask.variation
    a = resolve_randomize({"yaw": True, "mass": True}, v)
    b = resolve_randomize({"mass": True, "yaw": True}, v)
    da = draw_parameters(v, a, np.random.default_rng(7))
    db = draw_parameters(v, b, np.random.default_rng(7))
    assert da == db
    assert da["size_x"] == 1.0 and da["x"] == 0.0  # inactive: nominal
    assert da != draw_parameters(v, a, np.random.default_rng(8))


def test_nothing_is_drawn_when_randomize_is_false():
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    assert draw_parameters(PushBoxTask.variation, {}, rng) == nominal_parameters(
        PushBoxTask.variation
    )
    assert rng.bit_generator.state == state


def test_scaled_object_applies_each_factor_and_keeps_a_cylinder_round():
    p = {**nominal_parameters(PushBoxTask.variation), "size_x": 1.2, "size_y": 0.8}
    p.update(size_z=1.1, mass=0.5, object_friction=0.9)
    box = scaled_object(ObjectSpec("box", (0.1, 0.2, 0.3), 2.0, 0.8), p)
    assert box.size == pytest.approx((0.12, 0.16, 0.33))
    assert box.mass == pytest.approx(1.0) and box.lateral_friction == pytest.approx(0.72)
    bottle = scaled_object(ObjectSpec("cylinder", (0.07, 0.07, 0.15)), p)
    assert bottle.size[0] == bottle.size[1] == pytest.approx(0.084)


def test_a_range_below_its_limits_is_a_programming_error():
    with pytest.raises(ValueError, match="limits"):
        Range(-1.0, 1.0, "m", "x", 0.0, (-0.5, 0.5))


# ----------------------------------------------------------------- the world


@pytest.mark.sim
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_world_is_built_from_the_drawn_quantities(env_id):
    import gymnasium as gym

    env = gym.make(env_id)
    u = env.unwrapped
    nominal = u.task.nominal_object()
    try:
        for seed in (0, 1):
            env.reset(seed=seed)
            p, w = u.parameters, u.world
            for key, r in u.task.variation.items():
                assert r.low <= p[key] <= r.high, key
            assert w.object_mass() == pytest.approx(nominal.mass * p["mass"])
            extents = np.asarray(w.object_geometry.extents)
            assert extents[2] == pytest.approx(nominal.size[2] * p["size_z"])
            assert w.lateral_friction("object") == pytest.approx(
                nominal.lateral_friction * p["object_friction"]
            )
            assert w.lateral_friction("table") == pytest.approx(
                u.options.table_friction * p["table_friction"]
            )
            for i in range(w.n_fingertips):
                assert w.lateral_friction(f"fingertip{i}") == pytest.approx(
                    u.options.fingertip_friction * p["fingertip_friction"]
                )
            if "yaw" in p and u.task.variation["yaw"].high > 0:
                from amp_gym.envs.task import wrap_angle, yaw_of

                yaw = yaw_of(w.object_pose()[1])
                turn = np.pi if p.get("end", 0.0) >= 0.5 else 0.0  # PickUpBook's -x end
                assert abs(wrap_angle(yaw - p["yaw"] - turn)) < 0.02
    finally:
        env.close()


@pytest.mark.sim
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_is_deterministic_per_seed_under_variation(env_id):
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_reset_seed_determinism

    env = gym.make(env_id)
    try:
        check_reset_seed_determinism(env.unwrapped)
        obs0, _ = env.reset(seed=3)
        p0 = env.unwrapped.parameters
        env.reset(seed=4)
        assert env.unwrapped.parameters != p0
        obs1, _ = env.reset(seed=3)
        assert env.unwrapped.parameters == p0
        np.testing.assert_array_equal(obs0, obs1)
    finally:
        env.close()


@pytest.mark.sim
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_randomize_false_gives_the_nominal_world(env_id):
    import gymnasium as gym

    env = gym.make(env_id, randomize=False)
    u = env.unwrapped
    try:
        starts = []
        for seed in (0, 1):
            env.reset(seed=seed)
            assert u.parameters == nominal_parameters(u.task.variation)
            nominal = u.task.nominal_object()
            assert u.world.object_mass() == pytest.approx(nominal.mass)
            assert tuple(u.world.object_geometry.extents) == pytest.approx(nominal.size)
            assert u.world.lateral_friction("table") == pytest.approx(u.task.table_friction)
            starts.append(u.world.object_pose()[0])
        np.testing.assert_allclose(starts[0], starts[1], atol=1e-4)
    finally:
        env.close()


@pytest.mark.sim
def test_a_snapshot_restores_the_varied_episode():
    import gymnasium as gym

    env = gym.make("amp_gym/PushBox-v1")
    u = env.unwrapped
    try:
        _, info = env.reset(seed=5)
        token = u.save_state()
        action = int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))
        first = env.step(action)[0]
        u.restore_state(token)
        again = env.step(action)[0]
        np.testing.assert_allclose(first, again, atol=1e-5)
        assert u.parameters == u.task.parameters
    finally:
        env.close()


@pytest.mark.sim
def test_retrieve_bottle_gap_opens_room_behind_the_carton():
    """A wide gap to the obstacle frees a grasp across y at once; a flush start does not."""
    import gymnasium as gym

    free = {}
    for gap in (0.0, 0.04):
        env = gym.make("amp_gym/RetrieveBottle-v1", randomize={"obstacle_gap": (gap, gap)})
        try:
            env.reset(seed=0)
            free[gap] = {f.placement.name for f in env.unwrapped.fills if f.placement is not None}
            obstacle = next(b for b in env.unwrapped.world.layout.boxes if b.name == "obstacle")
            hy = env.unwrapped.world.object_geometry.extents[1] / 2
            assert obstacle.position[1] - 0.03 - hy == pytest.approx(gap)
        finally:
            env.close()
    assert "grasp+y" not in free[0.0] and "grasp+y" in free[0.04]


# ----------------------------------------------------------------- the drawn problems


class _PoseWorld:
    """What initialize_episode uses of a World: the geometry and the object pose."""

    def __init__(self, geometry):
        self.object_geometry = geometry
        self.pose = None

    def set_object_pose(self, position, quaternion):
        self.pose = (np.asarray(position, dtype=float), np.asarray(quaternion, dtype=float))


def _episodes(task_cls, n=150):
    """(task, world) after initialize_episode for n seeds of the default variation."""
    from amp_gym.sim import FingertipSpec

    settings = resolve_options(task_cls, {})
    task = task_cls(settings)
    for seed in range(n):
        rng = np.random.default_rng(seed)
        obj = task.begin_episode(draw_parameters(task.variation, settings.randomize, rng))
        layout = task.layout(obj, settings.table_friction, (FingertipSpec(),) * 2)
        world = _PoseWorld(obj.geometry())
        task.initialize_episode(world, rng)
        yield task, world, layout


def _corners(world, position, quaternion):
    from amp_gym.sim.transforms import rotation_matrix

    return world.object_geometry.vertices @ rotation_matrix(quaternion).T + position


_INSIDE = 0.4 - 1e-9  # m: the table's half size


@pytest.mark.parametrize("task_cls", [PushBoxTask, PivotBlockTask], ids=lambda t: t.name)
def test_start_and_goal_stay_on_the_table(task_cls):
    for task, world, _ in _episodes(task_cls):
        start = _corners(world, *world.pose)
        goal = _corners(world, task.goal["position"], task.goal["quaternion"])
        assert np.abs(start[:, :2]).max() < _INSIDE
        assert np.abs(goal[:, :2]).max() < 0.39 + 1e-6  # 1 cm inside the edges
        assert goal[:, 2].min() == pytest.approx(0.0, abs=1e-9)  # resting on the table


def test_pick_up_book_goal_overhangs_the_edge_and_the_start_does_not():
    for task, world, _ in _episodes(PickUpBookTask):
        start = _corners(world, *world.pose)
        assert start[:, 0].max() < 0.4 - 0.015  # every corner starts on the table
        x_end = task.goal["position"][0] + world.object_geometry.extents[0] / 2
        assert x_end - 0.4 == pytest.approx(0.065)  # 6.5 cm of overhang at the goal


def test_pick_up_book_turns_half_of_the_books_to_face_the_edge_with_their_minus_x_end():
    from amp_gym.sim.transforms import rotation_matrix

    ends = []
    for task, world, _ in _episodes(PickUpBookTask):
        axis = rotation_matrix(world.pose[1])[:, 0]  # the book's x axis, world
        flipped = task.parameters["end"] >= 0.5
        ends.append(flipped)
        yaw = task.parameters["yaw"]
        sign = -1.0 if flipped else 1.0
        np.testing.assert_allclose(axis, [sign * np.cos(yaw), sign * np.sin(yaw), 0.0], atol=1e-9)
        np.testing.assert_allclose(task.goal["quaternion"], world.pose[1])  # same yaw
        slide = task.goal["position"][:2] - world.pose[0][:2]  # along the book's x axis
        assert slide[0] * axis[1] - slide[1] * axis[0] == pytest.approx(0.0, abs=1e-9)
    assert 0.3 < np.mean(ends) < 0.7  # both problems occur


def test_pick_up_book_yaws_the_book_both_ways_within_its_range():
    """The default yaw spans ±0.15 rad (docstring); the draws use both signs and most of it."""
    r = PickUpBookTask.variation["yaw"]
    assert (r.low, r.high) == (-0.15, 0.15)
    yaws = np.array([task.parameters["yaw"] for task, _, _ in _episodes(PickUpBookTask)])
    assert np.all(np.abs(yaws) <= 0.15)
    assert yaws.min() < -0.12 and yaws.max() > 0.12


def test_retrieve_bottle_carton_is_flush_against_the_wall_and_the_corner_on_the_table():
    from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion

    gaps = []
    for task, world, layout in _episodes(RetrieveBottleTask):
        position, quaternion = world.pose
        R = rotation_matrix(quaternion)
        hx, hy, _ = np.asarray(world.object_geometry.extents) / 2
        boxes = {b.name: b for b in layout.boxes}
        for box in boxes.values():  # box corners inside the table
            Rb = rotation_matrix(yaw_quaternion(box.yaw))
            half = np.asarray(box.size) / 2
            signs = np.array([[sx, sy, 0.0] for sx in (-1, 1) for sy in (-1, 1)])
            assert np.abs((signs * half) @ Rb.T + box.position)[:, :2].max() < _INSIDE
        wall = R.T @ (np.asarray(boxes["wall"].position) - position)
        assert wall[0] - boxes["wall"].size[0] / 2 == pytest.approx(hx)  # flush
        obstacle = R.T @ (np.asarray(boxes["obstacle"].position) - position)
        gaps.append(obstacle[1] - boxes["obstacle"].size[1] / 2 - hy)
        assert gaps[-1] == pytest.approx(task.parameters["obstacle_gap"])
    assert min(gaps) < 0.005 and max(gaps) > 0.025  # flush and roomy problems both occur
