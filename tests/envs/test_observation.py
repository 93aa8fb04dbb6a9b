"""The observation layout (offsets, bounds) and observe() on hand-made states (no PyBullet)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from amp_gym.envs import (
    FlipBlockEnv,
    PickUpBookEnv,
    PivotBlockEnv,
    PushBoxEnv,
    RetrieveBottleEnv,
)
from amp_gym.envs.observation import (
    COMMON_ROWS,
    SLOT_ROWS,
    ObservationLayout,
    ObservationRow,
    face_contact_flags,
    observe,
)
from amp_gym.envs.slots import Slot, SlotFill, scaled_twist
from amp_gym.envs.task import Motion
from amp_gym.sim import PlacementGroup
from amp_gym.sim.transforms import yaw_quaternion
from tests.envs.fakes import FakePrimitive, FakeWorld

ENVS = (PushBoxEnv, PivotBlockEnv, PickUpBookEnv, RetrieveBottleEnv, FlipBlockEnv)
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
EXTRA = (ObservationRow("extra", -1.0, 1.0, "m"),)
SLOT = Slot(0, PlacementGroup("side", ("face-centre",), faces=("+x",)), Motion("+x"))


def _fill(unit_twist, progress):
    primitive = FakePrimitive("0000|0000", np.ones(6))
    return SlotFill(SLOT, primitive=primitive, progress=progress, unit_twist=np.asarray(unit_twist))


def _observe(layout, fills=(), holding=False, **state):
    inputs = {
        "position": np.zeros(3),
        "quaternion": IDENTITY,
        "goal_position": np.zeros(3),
        "goal_quaternion": IDENTITY,
        "goal_distance": 0.0,
        "normals": np.zeros((0, 3)),
        "extra": np.zeros(len(layout.rows) - len(COMMON_ROWS)),
        "goal_twist": np.zeros(6),
        "length_scale": 0.1,
    }
    inputs.update(state)
    return observe(layout, fills=fills, holding=holding, **inputs)


@pytest.mark.parametrize("n_slots", [1, 4])
def test_layout_offsets_and_bounds_are_the_rows_then_each_slot(n_slots):
    layout = ObservationLayout((*COMMON_ROWS, *EXTRA), n_slots)
    n = len(COMMON_ROWS) + 1
    assert layout.size == n + 8 * n_slots == layout.low.size == layout.high.size
    assert layout.low.dtype == layout.high.dtype == np.float32
    for i in range(n_slots):
        start = layout.slot_offset(i)
        assert start == n + 8 * i
        np.testing.assert_array_equal(layout.low[start : start + 8], [r.low for r in SLOT_ROWS])
        np.testing.assert_array_equal(layout.high[start : start + 8], [r.high for r in SLOT_ROWS])
    assert layout.high[n - 1] == 1.0 and layout.low[6] == np.float32(-math.pi)


@pytest.mark.parametrize("env_cls", ENVS)
def test_the_env_spaces_and_docstring_tables_follow_the_layout(env_cls):
    env = env_cls(world_factory=FakeWorld, randomize=False)
    layout = env.observation_layout
    assert env.observation_space.shape == (layout.size,)
    np.testing.assert_array_equal(env.observation_space.low, layout.low)
    np.testing.assert_array_equal(env.observation_space.high, layout.high)
    assert layout.n_slots == env.n_slots and layout.rows == env.observation_rows
    doc = env_cls.__doc__ or ""
    assert f"Box(float32, ({layout.size},))" in doc
    # "| 18 + 8i | slot i: mask bit" (PushBox), "| 19 + 8i |" (the others)
    (first,) = re.findall(r"\| (\d+) \+ 8i \| slot i: mask bit", doc)
    assert int(first) == layout.slot_offset(0)


def test_observe_fills_the_common_rows_in_both_frames():
    layout = ObservationLayout((*COMMON_ROWS, *EXTRA), 1)
    quaternion = yaw_quaternion(math.pi / 2)  # object x = world y
    obs = _observe(
        layout,
        position=np.array([0.1, 0.0, 0.05]),
        quaternion=quaternion,
        goal_position=np.array([0.3, 0.0, 0.05]),
        goal_quaternion=yaw_quaternion(math.pi / 2 + 0.5),
        goal_distance=0.25,
        normals=np.array([[0.0, 0.0, 1.0]] * 4 + [[-1.0, 0.0, 0.0]]),  # table, wall at +x
        extra=np.array([0.7]),
    )
    assert obs.dtype == np.float32 and obs.shape == (layout.size,)
    np.testing.assert_allclose(obs[0:3], [0.2, 0.0, 0.0], atol=1e-7)  # world
    np.testing.assert_allclose(obs[3:6], [0.0, -0.2, 0.0], atol=1e-7)  # object frame
    np.testing.assert_allclose(obs[6:9], [0.0, 0.0, 0.5], atol=1e-6)  # rotation vector
    assert obs[9] == np.float32(0.25) and obs[10] == 5.0
    np.testing.assert_array_equal(obs[11:17], [1, 0, 0, 0, 0, 1])  # faces +x and -z
    assert obs[17] == np.float32(0.7)


def test_observe_per_slot_rows_mask_twist_cosine_and_the_release_bit():
    layout = ObservationLayout(COMMON_ROWS, 3)
    goal_twist = np.array([0.02, 0.0, 0.0, 0.0, 0.0, 0.5])
    goal_size = float(np.linalg.norm(scaled_twist(goal_twist, 0.1)))
    unit = np.array([0.6, 0.0, 0.0, 0.0, 0.0, 0.8])
    fills = [_fill(unit, progress=0.03), SlotFill(SLOT)]  # a filled slot, an empty one
    obs = _observe(layout, fills, holding=True, goal_twist=goal_twist)
    rows = obs[len(COMMON_ROWS) :].reshape(3, len(SLOT_ROWS))
    np.testing.assert_allclose(rows[0], [1, *unit, 0.03 / goal_size], rtol=1e-6)
    np.testing.assert_array_equal(rows[1], np.zeros(8))  # empty: mask 0, twist 0, cosine 0
    np.testing.assert_array_equal(rows[2], [1, 0, 0, 0, 0, 0, 0, 0])  # release: held
    released = _observe(layout, fills, holding=False, goal_twist=goal_twist)
    assert released[layout.slot_offset(2)] == 0.0
    at_goal = _observe(layout, fills, goal_twist=np.zeros(6))  # no goal twist: cosine 0
    assert at_goal[layout.slot_offset(0) + 7] == 0.0


def test_observe_clips_to_the_bounds_and_zeroes_non_finite_values():
    layout = ObservationLayout((*COMMON_ROWS, *EXTRA), 1)
    obs = _observe(
        layout,
        goal_position=np.array([5.0, -5.0, np.nan]),
        goal_distance=np.inf,
        extra=np.array([-3.0]),
    )
    np.testing.assert_array_equal(obs[0:3], [1.0, -1.0, 0.0])
    assert obs[9] == 0.0 and obs[17] == -1.0
    assert np.all(obs >= layout.low) and np.all(obs <= layout.high)


@pytest.mark.parametrize("face", range(6))
def test_face_contact_flags_pick_the_face_a_contact_pushes_on(face):
    outward = np.eye(3)[face // 2] * (1 if face % 2 == 0 else -1)
    flags = face_contact_flags(-outward[None, :])  # normals point into the object
    np.testing.assert_array_equal(flags, np.eye(6)[face])
    assert not face_contact_flags(np.zeros((0, 3))).any()
