"""PickUpBook: the separating lift slot, the goal distance, and slide-pinch-lift in PyBullet."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 (registers the env ids)
from amp_gym.envs.options import resolve_options
from amp_gym.envs.pick_up_book import PickUpBookTask
from amp_gym.envs.slots import Slot, fill_slots
from amp_gym.envs.task import Motion
from amp_gym.sim import ObjectSpec, candidate_placements
from tests.envs.fakes import FakeLibrary, FakePrimitive

IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
LIFT = Motion("lift", linear=(0.0, 0.0, 0.03), frame="world", separating=True)


class FakeWorld:
    def __init__(self, position, quaternion):
        self.pose = (np.asarray(position, dtype=float), np.asarray(quaternion, dtype=float))

    def object_pose(self):
        return self.pose


def _lift_fill(primitives, motion=LIFT):
    lib = FakeLibrary(primitives)
    twists = {motion.name: motion.displacement(IDENTITY)}
    pinch = {p.name: p for p in candidate_placements(ObjectSpec("book"))}["pinch+z@+x"]
    group = {g.name: g for g in PickUpBookTask.placements}["pinch"]
    (fill,) = fill_slots(
        [Slot(0, group, motion)], {pinch.name: lib}, {pinch.name: pinch}, twists, np.zeros(6)
    )
    return fill


LEVER = FakePrimitive("00++|0000", [-0.09, 0.0, 0.62, 0.0, -7.8, 0.0])  # about the -x edge
PURE = FakePrimitive("++++|", [0.6, 0.0, 0.4, 0.0, 3.0, 0.0])  # clears the table, less aligned


def test_a_separating_lift_never_takes_a_lever_that_keeps_an_edge_down():
    assert not _lift_fill([LEVER]).filled
    fill = _lift_fill([LEVER, PURE])
    assert fill.primitive.mode == "++++|"
    # without the flag the better-aligned lever wins, as the paper's ranking says
    plain = Motion("lift", linear=(0.0, 0.0, 0.03), frame="world")
    assert _lift_fill([LEVER, PURE], plain).primitive.mode == "00++|0000"


def test_the_task_lift_is_separating_and_the_slides_are_not():
    task = PickUpBookTask(resolve_options(PickUpBookTask, {}))
    flags = {m.name: m.separating for m in task.motions}
    assert flags == {"+x": False, "-x": False, "lift": True}
    assert task.options.fingertip_max_force == pytest.approx(25.0)


def test_goal_distance_counts_the_angle_to_the_flat_goal():
    task = PickUpBookTask(resolve_options(PickUpBookTask, {}))
    goal = np.array([0.365, 0.0, 0.045])
    task.goal = {"position": goal, "quaternion": IDENTITY.copy()}
    assert task.goal_distance(FakeWorld(goal, IDENTITY)) == pytest.approx(0.0)
    angle = math.radians(14.0)  # levered up, an edge still on the table
    q = np.array([0.0, -math.sin(angle / 2), 0.0, math.cos(angle / 2)])
    assert task.goal_distance(FakeWorld(goal, q)) == pytest.approx(task.length_scale * angle)
    twist = task.desired_twist(FakeWorld(goal, q))
    np.testing.assert_allclose(twist[:3], 0.0, atol=1e-12)
    assert twist[4] > 0.0  # turn back down about +y


@pytest.mark.sim
def test_slide_to_the_edge_then_a_pinch_lift_picks_the_book_up():
    env = gym.make("amp_gym/PickUpBook-v1", randomize=False)  # the nominal book
    try:
        _, info = env.reset(seed=1)
        names = env.unwrapped.slot_names
        lift = names.index("pinch/lift")
        assert not info["action_mask"][lift]  # no finger fits under the book yet
        pushes = 0
        while not info["action_mask"][lift] and pushes < 6:
            # a push is cut where the book's front corners reach the table edge, the next
            # one slides it on over the edge
            _, _, terminated, _, info = env.step(names.index("side/+x"))
            assert not terminated
            pushes += 1
        assert info["action_mask"][lift] and pushes >= 4
        fill = env.unwrapped.fills[lift]
        assert set(fill.primitive.cs_mode) == {"+"}  # AMP: a pure lift off the table
        _, reward, terminated, _, info = env.step(lift)
        assert terminated and info["is_success"] and reward > 10.0
    finally:
        env.close()


@pytest.mark.sim
def test_a_book_turned_by_pi_is_slid_and_pinched_at_its_minus_x_end():
    """``end`` >= 0.5: the -x end faces the edge; the mirror slots solve the problem."""
    env = gym.make("amp_gym/PickUpBook-v1", randomize={"end": (1.0, 1.0)})
    try:
        obs, info = env.reset(seed=1)
        names = env.unwrapped.slot_names
        lift = names.index("pinch/lift")
        assert obs[17] < -0.02  # the near end starts on the table
        pushes = 0
        while not info["action_mask"][lift] and pushes < 6:
            obs, _, terminated, _, info = env.step(names.index("side/-x"))  # world +x
            assert not terminated
            pushes += 1
        assert info["action_mask"][lift] and obs[17] > 0.0  # the -x end overhangs
        _, reward, terminated, _, info = env.step(lift)
        assert info["placement"] == "pinch+z@-x"
        assert terminated and info["is_success"] and reward > 10.0
    finally:
        env.close()


@pytest.mark.sim
def test_press_pulls_carry_the_book_to_the_table_edge_and_past_it():
    """A press-pull is cut where the book's front corners reach the table edge; the
    fingers' tracking lag leaves them about a mm short, and the next press-pulls must
    still carry the book on over the edge (they once crept 0.04 mm a step)."""
    env = gym.make("amp_gym/PickUpBook-v1", randomize=False)  # the nominal book
    try:
        _, info = env.reset(seed=1)
        u = env.unwrapped
        pull = u.slot_names.index("top/+x")
        n_knots = u.execution.n_knots
        overhangs, knots = [float(u.task.extra_observation(u.world)[0])], []
        assert overhangs[0] < -0.05  # 7 cm of the book's +x end on the table
        for _ in range(6):
            assert info["action_mask"][pull]
            _, _, terminated, _, info = env.step(pull)
            assert not terminated
            overhangs.append(float(u.task.extra_observation(u.world)[0]))
            knots.append(info["plan_knots"])
        cut = [i for i, k in enumerate(knots) if k < n_knots + 1]
        assert cut, knots  # some press-pull stopped at the edge ...
        at_edge = cut[0] + 1
        assert abs(overhangs[at_edge]) < 3e-3, overhangs  # ... within a few mm of it
        # and the press-pulls after it pass the edge, a slide step (2.5 cm) at a time
        assert overhangs[-1] - overhangs[at_edge] > 0.02, overhangs
        steps = np.diff(overhangs[at_edge:])
        assert np.all(steps > 0.02), overhangs
    finally:
        env.close()
