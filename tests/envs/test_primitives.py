"""AMP primitives executed in PyBullet: modes read from contacts, push, Figs. 18 and 20."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.envs.amp_runner import AmpRunner
from amp_gym.envs.executor import execute_primitive
from amp_gym.envs.slots import Slot, fill_slots
from amp_gym.envs.task import Motion
from amp_gym.sim import FingertipSpec, Layout, ObjectSpec, PlacementGroup, TableSpec, World
from amp_gym.sim.placements import KINDS

pytestmark = pytest.mark.sim

IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
PUSH_X = Motion("+x", linear=(0.025, 0.0, 0.0))
LIFT = Motion("lift", linear=(0.0, 0.0, 0.03), frame="world")
ANY = PlacementGroup("any", KINDS)


def _world(mass=0.5, table=0.4, finger=0.8, size=(0.10, 0.10, 0.06)):
    tips = (FingertipSpec(lateral_friction=finger),) * 2
    layout = Layout(
        object=ObjectSpec(size=size, mass=mass),
        table=TableSpec(lateral_friction=table),
        fingertips=tips,
    )
    world = World(layout)
    world.step(60)
    return world


def _fill(world, runner, placement, motion):
    """The slot filled from one free placement only."""
    free = {p.name: p for p in world.free_placements() if p.name == placement}
    _, _, libraries = runner.run(world, list(free.values()))
    twists = {motion.name: motion.displacement(world.object_pose()[1])}
    return fill_slots([Slot(0, ANY, motion)], libraries, free, twists, np.zeros(6))[0]


def _run(world, fill, motion, release=True):
    start = world.object_pose()[0]
    result = execute_primitive(
        world,
        fill.primitive,
        fill.library.scene,
        fill.placement,
        motion.displacement(world.object_pose()[1]),
        release=release,
    )
    return world.object_pose()[0] - start, result.planned_pose[:3, 3] - start


def test_contacts_of_a_box_resting_on_the_table_give_the_box_on_table_modes():
    with World() as world:
        world.step(120)
        runner = AmpRunner()
        scene = runner.read_scene(world)
        modes = runner._enumerate(scene)
        assert scene.n_contacts == 4
        assert modes.n_cs == 10 and modes.n_ss_total == 196


def test_top_ranked_push_plus_x_moves_the_box_plus_x():
    world = _world()
    try:
        fill = _fill(world, AmpRunner(), "face-x", PUSH_X)
        assert fill.filled and set(fill.primitive.cs_mode) == {"0"}  # sliding on the table
        moved, planned = _run(world, fill, PUSH_X)
        assert planned[0] == pytest.approx(0.025, rel=0.2)
        assert moved[0] > 0.018 and abs(moved[1]) < 0.005 and abs(moved[2]) < 0.002
    finally:
        world.close()


def test_fig20_press_pull_with_a_low_friction_fingertip_fails_while_a_push_succeeds():
    """The model believes a grippy fingertip (0.8); the real one is slippery (0.1)."""
    world = _world(finger=0.1)
    try:
        runner = AmpRunner(model_fingertip_friction=0.8)
        press = _fill(world, runner, "face+z", PUSH_X)
        assert press.filled  # the model thinks press-pulling works
        state = world.save_state()
        moved, planned = _run(world, press, PUSH_X)
        assert planned[0] > 0.02 and moved[0] < 0.3 * planned[0]  # the finger slips
        world.restore_state(state)
        push = _fill(world, runner, "face-x", PUSH_X)
        moved, planned = _run(world, push, PUSH_X)
        assert moved[0] > 0.7 * planned[0]
        # with the true friction AMP does not offer the press-pull at all
        assert not _fill(world, AmpRunner(), "face+z", PUSH_X).filled
    finally:
        world.close()


def test_fig18_grasp_lift_of_a_heavy_box_fails_while_press_pull_moves_it():
    """The model believes an empty box (0.5 kg); the real one is full (5 kg)."""
    world = _world(mass=5.0, table=0.1)
    try:
        true = _fill(world, AmpRunner(), "grasp+y", LIFT)  # with the true mass: no lift
        assert not (true.filled and set(true.primitive.cs_mode) == {"+"})
        runner = AmpRunner(model_mass=0.5)
        grasp = _fill(world, runner, "grasp+y", LIFT)
        assert grasp.filled and set(grasp.primitive.cs_mode) == {"+"}  # lifting off
        state = world.save_state()
        moved, planned = _run(world, grasp, LIFT, release=False)
        assert planned[2] > 0.025 and moved[2] < 0.3 * planned[2]  # it slips out
        world.restore_state(state)
        world.park_fingertips()
        press = _fill(world, runner, "face+z", PUSH_X)
        moved, planned = _run(world, press, PUSH_X)
        assert moved[0] > 0.6 * planned[0]
    finally:
        world.close()
