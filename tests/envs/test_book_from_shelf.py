"""BookFromShelf: the corner-case start, the shelf volume, success, options, tilt-pinch-pull."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 (registers the env ids)
from amp_gym.bench.suite import SUITE
from amp_gym.contact import scene_rows
from amp_gym.envs.book_from_shelf import BookFromShelfEnv, Shelf, shelf_of
from amp_gym.errors import InvalidOption
from amp_gym.modes import enumerate_cs_modes
from amp_gym.sim.geometry import EnvironmentBox

ENV_ID = "amp_gym/BookFromShelf-v1"
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


def _cs_count(scene) -> tuple[int, int]:
    """Number of cs-modes of a scene's environment contacts: Alg. 1 and the brute oracle."""
    N = scene_rows(scene).N
    hull, brute = enumerate_cs_modes(N, "hull"), enumerate_cs_modes(N, "brute")
    assert dict(zip(hull.signs, hull.ranks, strict=True)) == dict(
        zip(brute.signs, brute.ranks, strict=True)
    )
    return len(hull.signs), len(brute.signs)


# ----------------------------------------------------------------------- the shelf volume


def test_shelf_clearance_is_positive_exactly_when_the_points_clear_a_face():
    shelf = Shelf(low=np.array([-0.1, 0.0, 0.0]), high=np.array([0.1, 0.2, 0.3]))
    box = EnvironmentBox("shelf", np.array([0.1, 0.1, 0.15]), np.array([0.0, 0.1, 0.15]), IDENTITY)
    rng = np.random.default_rng(0)
    for _ in range(300):
        centre = rng.uniform([-0.3, -0.2, -0.1], [0.3, 0.4, 0.5])
        points = centre + rng.uniform(-0.03, 0.03, size=(8, 3))
        c = shelf.clearance(points)
        if c > 0.0:  # outside across one face: every point at least c from the box
            assert np.all(box.signed_distance(points) >= c - 1e-12)
        beyond = [
            np.all(points[:, k] < shelf.low[k]) or np.all(points[:, k] > shelf.high[k])
            for k in range(3)
        ]
        assert (c > 0.0) == any(beyond)
    # in front of the front face by 5 cm, and one point inside: not out
    front = np.array([[0.0, -0.05, 0.1], [0.05, -0.08, 0.2]])
    assert shelf.clearance(front) == pytest.approx(0.05)
    assert shelf.clearance(np.vstack([front, [[0.0, 0.1, 0.1]]])) < 0.0


# ----------------------------------------------------------------------- the start


@pytest.mark.sim
def test_the_start_scene_is_the_corner_case_of_the_bench_suite():
    """Four corners each on the floor, the back and the side board: Alg. 1 counts the
    same cs-modes as the brute-force oracle, and as many as on the bench's corner scene."""
    bench = next(s for s in SUITE if s.name == "book_shelf_corner").build()
    expected = _cs_count(bench)[0]
    env = gym.make(ENV_ID)
    try:
        for seed in (100000, 100001, 100002):
            env.reset(seed=seed)
            u = env.unwrapped
            scene = u.runner.read_scene(u.world)
            bodies = [c.body for c in u.world.environment_contacts()]
            assert bodies == ["table"] * 4 + ["shelf_back"] * 4 + ["shelf_left"] * 4
            normals = np.unique(np.round([c.normal for c in scene.contacts], 6), axis=0)
            assert len(normals) == 3  # three planes, pairwise orthogonal
            assert np.allclose(normals @ normals.T, np.eye(3), atol=1e-6)
            hull, brute = _cs_count(scene)
            assert hull == brute == expected
    finally:
        env.close()


@pytest.mark.sim
def test_no_pinch_reaches_the_book_and_no_press_pull_slides_it_out():
    """The one-primitive strategies fail: every pinch is blocked, and with fingertips
    slicker than the floor no primitive slides the book flat off the back board (floor
    contacts kept, back contacts separating); with grippier ones it exists."""

    def flat_slides(env) -> int:
        u = env.unwrapped
        n = 0
        for fill in u.fills:
            if fill.library is None:
                continue
            for primitive in fill.library.primitives:
                cs = primitive.cs_mode
                n += cs[:4] == "0000" and cs[4:8] == "++++"
        return n

    env = gym.make(ENV_ID, randomize=False)
    grippy = gym.make(ENV_ID, randomize=False, fingertip_friction=1.6)
    try:
        _, info = env.reset(seed=0)
        names = env.unwrapped.slot_names
        pinches = [i for i, name in enumerate(names) if name.startswith("pinch/")]
        assert not info["action_mask"][pinches].any()
        assert info["action_mask"][names.index("top_edge/tilt")]
        assert flat_slides(env) == 0
        grippy.reset(seed=0)
        assert flat_slides(grippy) > 0
    finally:
        env.close()
        grippy.close()


# ----------------------------------------------------------------------- success


def _pinched_at(env, position, quaternion=IDENTITY, fingers=True):
    """Put the book at a pose, pinched across its covers at their centres (or not), and
    step the physics once so that the contacts are read."""
    u = env.unwrapped
    world = u.world
    world.set_object_pose(position, quaternion)
    if fingers:
        grasp = {p.name: p for p in world.candidate_placements()}["grasp+x"]
        for j, target in enumerate(world.placement_targets(grasp, standoff=-0.001)):
            world.teleport_fingertip(j, target)
    else:
        world.park_fingertips()
    world.step(1)
    return u.task.is_success(world)


@pytest.mark.sim
def test_success_is_held_out_of_the_shelf_touching_nothing():
    env = gym.make(ENV_ID, randomize=False)
    try:
        env.reset(seed=0)
        u = env.unwrapped
        start = u.world.object_pose()[0]
        assert not u.task.is_success(u.world)
        shelf = shelf_of(u.world)
        depth = float(u.world.object_geometry.extents[1])
        out_y = shelf.low[1] - depth / 2.0 - 0.03  # 3 cm in front of the shelf
        held = np.array([start[0], out_y, start[2] + 0.05])
        assert _pinched_at(env, held)
        assert not _pinched_at(env, held, fingers=False)  # not held
        half_in = held + np.array([0.0, 0.05, 0.0])  # its back 2 cm inside the shelf
        assert not _pinched_at(env, half_in)
        # out (2 cm left of the shelf) and held, but resting on the table: touching it
        half = float(u.world.object_geometry.extents[0]) / 2.0
        beside = np.array([shelf.low[0] - 0.02 - half, start[1], start[2]])
        assert shelf.clearance(beside[None, :] + [[half, 0.0, 0.0]]) > 0.01
        assert not _pinched_at(env, beside)
        assert _pinched_at(env, beside + [0.0, 0.0, 0.05])  # lifted off the table
        # above the shelf's top board, clear of it, held: out of the volume
        above = np.array([start[0], start[1], shelf.high[2] + 0.02 + start[2]])
        assert _pinched_at(env, above)
        tilted = np.array([math.sin(0.2), 0.0, 0.0, math.cos(0.2)])
        assert _pinched_at(env, held - np.array([0.0, 0.03, 0.0]), tilted)
    finally:
        env.close()


# ----------------------------------------------------------------------- options


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"rotation_step": 0}, "rotation_step: expected a positive number, got 0"),
        ({"pull_step": -0.05}, "pull_step: expected a positive number, got -0.05"),
        ({"lift_step": float("nan")}, "lift_step: expected a positive number, got nan"),
        ({"randomize": {"gap": (-0.01, 0.0)}}, "randomize['gap']: expected 0 <= low"),
        ({"randomize": {"recess": (0.0, 0.5)}}, "randomize['recess']: expected 0 <= low"),
        ({"randomize": {"gapp": (0.0, 0.01)}}, "unknown key 'gapp'; did you mean \"gap\"?"),
        ({"pul_step": 0.05}, "unknown option 'pul_step'"),
    ],
)
def test_bad_options_raise_one_line_invalid_option(options, message):
    with pytest.raises(InvalidOption) as err:
        BookFromShelfEnv(**options)
    assert message in str(err.value) and "\n" not in str(err.value)


@pytest.mark.sim
def test_the_draws_vary_the_world_and_randomize_false_is_nominal():
    env = gym.make(ENV_ID)
    try:
        worlds = set()
        for seed in range(4):
            env.reset(seed=seed)
            u = env.unwrapped
            gap = u.parameters["gap"]
            neighbours = next(b for b in u.world.environment_boxes() if b.name == "neighbours")
            book_x = u.world.object_pose()[0][0]
            half = float(u.world.object_geometry.extents[0]) / 2.0
            inner = neighbours.position[0] - neighbours.half_extents[0]
            assert inner - (book_x + half) == pytest.approx(gap, abs=1e-4)  # settled
            worlds.add(tuple(round(v, 9) for v in u.parameters.values()))
        assert len(worlds) == 4
        nominal = gym.make(ENV_ID, randomize=False)
        try:
            nominal.reset(seed=5)
            p = nominal.unwrapped.parameters
            assert p["gap"] == 0.006 and p["recess"] == 0.006 and p["mass"] == 1.0
        finally:
            nominal.close()
    finally:
        env.close()


@pytest.mark.sim
def test_same_seed_same_episode_and_a_snapshot_replays():
    def rollout(env, seed, actions):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for a in actions:
            out.append(env.step(a)[0])
        return np.array(out)

    a, b = gym.make(ENV_ID), gym.make(ENV_ID)
    try:
        names = a.unwrapped.slot_names
        tilt = names.index("top_edge/tilt")
        first = rollout(a, 100003, [tilt, tilt])
        np.testing.assert_array_equal(first, rollout(b, 100003, [tilt, tilt]))
        u = a.unwrapped
        a.reset(seed=100004)
        token = u.save_state()
        after = a.step(tilt)[0]
        a.step(tilt)
        u.restore_state(token)
        np.testing.assert_array_equal(a.step(tilt)[0], after)
    finally:
        a.close()
        b.close()


# ----------------------------------------------------------------------- the strategy


@pytest.mark.sim
def test_only_soft_fingers_lift_the_tilted_book_in_a_pinch(monkeypatch):
    """Tilted about 20°, the pinches of the protruding front are free; AMP lifts the book
    clear of every contact in them with the task's soft fingers, never with point ones
    (the same scene, the hand contacts' γ set to 0)."""
    env = gym.make(ENV_ID, randomize=False)
    try:
        env.reset(seed=0)
        u = env.unwrapped
        for _ in range(3):
            env.step(u.slot_names.index("top_edge/tilt"))
        assert 0.2 < u.task.extra_observation(u.world)[0] < 0.5  # rad
        free = [p for p in u.world.free_placements() if p.kind == "pinch" and p.face == "+x"]
        assert free
        monkeypatch.setattr(u.runner, "cache", False)

        def separating_lifts() -> int:
            libraries = u.runner.run(u.world, free)[2]
            return sum(
                "0" not in primitive.cs_mode
                for lib in libraries.values()
                for primitive in lib.primitives
            )

        assert u.options.fingertip_torsional_friction == pytest.approx(0.015)
        assert separating_lifts() > 0
        point = u.runner.hand_contacts
        monkeypatch.setattr(
            u.runner,
            "hand_contacts",
            lambda world, p: tuple(
                dataclasses.replace(h, torsional_friction=0.0) for h in point(world, p)
            ),
        )
        assert separating_lifts() == 0
    finally:
        env.close()


def _greedy(info) -> int:
    return int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))


@pytest.mark.sim
@pytest.mark.slow
def test_greedy_tilts_before_any_pinch_and_takes_the_book_out():
    """The pinches open only after tilts, and the greedy policy then takes the book out:
    held by the fingertips, clear of the shelf, touching nothing (checked on the settled
    state by the env)."""
    env = gym.make(ENV_ID)
    try:
        _, info = env.reset(seed=100000)
        names = env.unwrapped.slot_names
        pinches = [i for i, name in enumerate(names) if name.startswith("pinch/")]
        tilts_before_pinch = 0
        for _ in range(30):
            if not info["action_mask"][pinches].any():
                tilts_before_pinch += 1
            action = _greedy(info)
            _, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        assert tilts_before_pinch >= 3 and info["is_success"]
        world = env.unwrapped.world
        assert not world.environment_contacts() and world.hand_contacts()
        _, clearance, height = env.unwrapped.task.extra_observation(world)
        assert clearance >= 0.01 and height > 0.0
    finally:
        env.close()
