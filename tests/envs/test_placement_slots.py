"""Slots on generated placements: fixed meaning across sizes, low-friction turns on PushBox."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.envs import ENV_IDS
from amp_gym.envs.amp_runner import AmpRunner
from amp_gym.envs.slots import Slot, fill_slots
from amp_gym.envs.task import Motion
from amp_gym.sim import PlacementGroup
from amp_gym.sim.placements import KINDS
from tests.envs.helpers import reset_env

pytestmark = pytest.mark.sim

ANY = PlacementGroup("any", KINDS)
#: PushBox's placements before they were generated: side centres, top, top near ±x.
_OLD_PUSH_BOX = ("face+x", "face-x", "face+y", "face-y", "face+z", "face+z@+x", "face+z@-x")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_slot_meanings_stay_fixed_across_resets_of_different_sizes(env_id):
    env = gym.make(env_id)  # the default variation draws the size per reset
    try:
        u = env.unwrapped
        names = u.slot_names
        groups = [slot.group for slot in u.slots]
        sizes = set()
        for seed in range(3):
            _, info = env.reset(seed=seed)
            sizes.add(tuple(np.round(u.world.object_geometry.extents, 6)))
            assert info["slot_names"] == names
            assert [slot.group for slot in u.slots] == groups
            for fill in u.fills:
                if fill.filled:  # the concrete placement is a member of the slot's group
                    assert fill.slot.group.contains(fill.placement), fill.slot.name
        assert len(sizes) == 3  # the sizes did differ
    finally:
        env.close()


def test_a_step_reports_the_concrete_placement_it_used():
    with reset_env("amp_gym/PushBox-v1") as (env, _, info):
        action = int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))
        expected = env.unwrapped.fills[action].placement.name
        _, _, _, _, info = env.step(action)
        assert info["placement"] == expected
        assert env.unwrapped.slots[action].group.contains(
            {p.name: p for p in env.unwrapped.world.candidate_placements()}[expected]
        )


def _yaw_fill(env, names):
    world = env.unwrapped.world
    free = {p.name: p for p in world.free_placements() if p.name in names}
    _, _, libraries = AmpRunner().run(world, list(free.values()))
    yaw = Motion("yaw+", angular=(0.0, 0.0, np.radians(15.0)))
    twists = {yaw.name: yaw.displacement(world.object_pose()[1])}
    return fill_slots([Slot(0, ANY, yaw)], libraries, free, twists, np.zeros(6), 0.3)[0]


def test_low_fingertip_friction_push_box_can_turn_with_off_centre_pushes():
    """Fingertip friction 0.3 < the table's 0.4: the old placements cannot turn the box."""
    env = gym.make("amp_gym/PushBox-v1", fingertip_friction=0.3, randomize=False)
    try:
        _, info = env.reset(seed=0)
        assert not _yaw_fill(env, _OLD_PUSH_BOX).filled
        off_centre = {p.name for p in env.unwrapped.world.candidate_placements()}
        off_centre = {n for n in off_centre if n.startswith("face") and "@" in n}
        fill = _yaw_fill(env, off_centre)
        assert fill.filled and fill.placement.kind == "face-edge"
        assert fill.placement.face in ("+x", "-x", "+y", "-y")  # a push on a side
        mask = dict(zip(info["slot_names"], info["action_mask"], strict=True))
        assert mask["side_off/yaw+"] and mask["side_off/yaw-"]
    finally:
        env.close()
