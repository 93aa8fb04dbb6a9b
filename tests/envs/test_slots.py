"""Env logic without a simulator: slot filling, motions, action parsing (fakes)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from amp_gym.envs.base import _as_index
from amp_gym.envs.observation import face_contact_flags
from amp_gym.envs.slots import Slot, fill_slots, make_slots, scaled_twist
from amp_gym.envs.task import Motion, rotation_vector
from amp_gym.errors import InvalidOption
from amp_gym.sim import ObjectSpec, Placement, PlacementGroup, candidate_placements
from tests.envs.fakes import FakeLibrary, FakePrimitive

PLUS_X = Motion("+x", linear=(0.025, 0, 0))
YAW = Motion("yaw+", angular=(0, 0, 0.26))
SIDE = PlacementGroup("side", ("face-centre",), faces=("+x", "-x"))
TOP = PlacementGroup("top", ("face-centre",), faces=("+z",))


def _placement(name="face-x", face="-x", kind="face-centre"):
    return Placement(name, np.zeros((1, 3)), np.array([[1.0, 0, 0]]), kind, face)


def test_slot_takes_the_best_aligned_primitive_and_scores_progress_against_the_goal():
    lib = FakeLibrary(
        [
            FakePrimitive("0000|a", [1, 0, 0, 0, 0, 0]),  # pure +x
            FakePrimitive("0000|b", [1, 1, 0, 0, 0, 0]),  # +x and +y
            FakePrimitive("0000|c", [0, 0, 0, 0, 0, 1]),  # turn
        ]
    )
    slots = [Slot(0, SIDE, PLUS_X), Slot(1, SIDE, YAW), Slot(2, TOP, PLUS_X)]
    twists = {
        "+x": PLUS_X.displacement(np.array([0, 0, 0, 1.0])),
        "yaw+": YAW.displacement(np.array([0, 0, 0, 1.0])),
    }
    goal = np.array([0.0, 0.1, 0, 0, 0, 0])
    free = {"face-x": _placement()}
    fills = fill_slots(slots, {"face-x": lib}, free, twists, goal)
    assert fills[0].primitive.mode == "0000|a" and fills[0].progress == pytest.approx(0.0)
    assert fills[1].primitive.mode == "0000|c"
    np.testing.assert_allclose(fills[1].unit_twist, [0, 0, 0, 0, 0, 1])
    assert fills[0].placement is free["face-x"]
    assert not fills[2].filled and fills[2].progress == -math.inf  # no top placement free
    # only the +x/+y primitive makes progress towards a +y goal
    only_b = fill_slots(slots[:1], {"face-x": FakeLibrary([lib.primitives[1]])}, free, twists, goal)
    assert only_b[0].progress == pytest.approx(0.1 / math.sqrt(2))


def test_a_primitive_pointing_away_from_the_motion_leaves_the_slot_empty():
    lib = FakeLibrary(
        [FakePrimitive("0000|a", [-1, 0, 0, 0, 0, 0]), FakePrimitive("0000|z", [0, 0, 0, 0, 0, 0])]
    )
    twists = {"+x": PLUS_X.displacement(np.array([0, 0, 0, 1.0]))}
    free = {"face-x": _placement()}
    (fill,) = fill_slots([Slot(0, SIDE, PLUS_X)], {"face-x": lib}, free, twists, np.zeros(6))
    assert not fill.filled and fill.library is None and fill.placement is None


def test_min_alignment_drops_weakly_aligned_primitives():
    lib = FakeLibrary([FakePrimitive("0000|a", [0.2, 1.0, 0, 0, 0, 0])])
    twists = {"+x": PLUS_X.displacement(np.array([0, 0, 0, 1.0]))}
    free = {"face-x": _placement()}
    args = ([Slot(0, SIDE, PLUS_X)], {"face-x": lib}, free, twists, np.zeros(6))
    assert fill_slots(*args)[0].filled
    assert not fill_slots(*args, min_alignment=0.3)[0].filled


def test_a_group_slot_takes_the_best_primitive_over_all_its_free_placements():
    # two placements of the group, each with a partly aligned primitive; a third,
    # better aligned one sits on a placement outside the group and must not be used
    libs = {
        "face-x": FakeLibrary([FakePrimitive("0000|a", [1, 0.5, 0, 0, 0, 0])]),
        "face+x": FakeLibrary([FakePrimitive("0000|b", [1, 0.2, 0, 0, 0, 0])]),
        "face+z": FakeLibrary([FakePrimitive("0000|c", [1, 0, 0, 0, 0, 0])]),
    }
    free = {
        "face-x": _placement("face-x", "-x"),
        "face+x": _placement("face+x", "+x"),
        "face+z": _placement("face+z", "+z"),
    }
    twists = {"+x": PLUS_X.displacement(np.array([0, 0, 0, 1.0]))}
    (fill,) = fill_slots([Slot(0, SIDE, PLUS_X)], libs, free, twists, np.zeros(6))
    assert fill.primitive.mode == "0000|b" and fill.placement is free["face+x"]
    assert fill.library is libs["face+x"]
    assert fill.score == pytest.approx(0.025 / math.hypot(1, 0.2))
    # the winner is the best over the group whatever the order of the placements
    rev = dict(reversed(list(free.items())))
    (again,) = fill_slots([Slot(0, SIDE, PLUS_X)], libs, rev, twists, np.zeros(6))
    assert again.primitive is fill.primitive


def test_ties_within_round_off_go_to_the_first_by_order_never_to_the_last_bits():
    # cosines equal but for ~1e-16 (as two CPUs' BLAS round them): the earlier primitive
    # of a library, and the earlier placement, win whichever of the two rounds higher
    twists = {"+x": PLUS_X.displacement(np.array([0, 0, 0, 1.0]))}
    slot = [Slot(0, SIDE, PLUS_X)]
    for eps in (3e-16, -3e-16, 0.0):
        lib = FakeLibrary([FakePrimitive("0000|a", [1, 0.5, 0, 0, 0, 0]),
                           FakePrimitive("0000|b", [1, 0.5 - eps, 0, 0, 0, 0])])  # fmt: skip
        (fill,) = fill_slots(slot, {"face-x": lib}, {"face-x": _placement()}, twists, np.zeros(6))
        assert fill.primitive.mode == "0000|a"
        libs = {"face-x": FakeLibrary([FakePrimitive("0000|a", [1, 0.5, 0, 0, 0, 0])]),
                "face+x": FakeLibrary([FakePrimitive("0000|b", [1, 0.5 - eps, 0, 0, 0, 0])])}  # fmt: skip
        free = {"face-x": _placement("face-x", "-x"), "face+x": _placement("face+x", "+x")}
        for order in (free, dict(reversed(list(free.items())))):
            (fill,) = fill_slots(slot, libs, order, twists, np.zeros(6))
            assert fill.placement is next(iter(order.values()))
    # a real difference (1e-6) is no tie: the better primitive wins from either position
    lib = FakeLibrary([FakePrimitive("0000|a", [1, 0.5, 0, 0, 0, 0]),
                       FakePrimitive("0000|b", [1, 0.499, 0, 0, 0, 0])])  # fmt: skip
    (fill,) = fill_slots(slot, {"face-x": lib}, {"face-x": _placement()}, twists, np.zeros(6))
    assert fill.primitive.mode == "0000|b"


def test_a_subspace_mode_is_ranked_per_motion_by_its_projection_not_its_zero_certificate():
    # V = span{+x, +w_z} (scaled): aligned with both motions, each through its own projection
    basis = np.array([[1.0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1.0]]).T
    edge = FakePrimitive("00|0000", np.zeros(6), subspace=basis)
    slide_y = Motion("+y", linear=(0, 0.025, 0))
    slots = [Slot(0, SIDE, PLUS_X), Slot(1, SIDE, YAW), Slot(2, SIDE, slide_y)]
    twists = {m.name: m.displacement(np.array([0, 0, 0, 1.0])) for m in (PLUS_X, YAW, slide_y)}
    goal = np.array([0.1, 0.1, 0, 0, 0, 0])
    free = {"face-x": _placement()}
    fills = fill_slots(slots, {"face-x": FakeLibrary([edge])}, free, twists, goal)
    assert fills[0].primitive is edge and fills[1].primitive is edge
    np.testing.assert_allclose(fills[0].unit_twist, [1, 0, 0, 0, 0, 0])  # P_V(+x) = +x
    np.testing.assert_allclose(fills[1].unit_twist, [0, 0, 0, 0, 0, 1])  # P_V(yaw) = yaw
    assert fills[0].score == pytest.approx(0.025)  # ‖P_V d‖: cosine 1
    assert fills[0].progress == pytest.approx(0.1)  # the ranked twist · the goal twist
    assert fills[1].progress == pytest.approx(0.0)
    assert not fills[2].filled  # +y is orthogonal to V: no aligned twist
    # a partly aligned motion: cosine ‖P_V d‖ / ‖d‖ (here 1/√2), gated by min_alignment
    diagonal = Motion("diag", linear=(0.02, 0.02, 0))
    args = (
        [Slot(0, SIDE, diagonal)],
        {"face-x": FakeLibrary([edge])},
        free,
        {"diag": diagonal.displacement(np.array([0, 0, 0, 1.0]))},
        goal,
    )
    assert fill_slots(*args, min_alignment=0.7)[0].score == pytest.approx(0.02)
    assert not fill_slots(*args, min_alignment=0.71)[0].filled
    # a stuck mode (V = {0}) fills nothing
    stuck = FakePrimitive("000|000000", np.zeros(6), subspace=np.zeros((6, 0)))
    fills = fill_slots(slots, {"face-x": FakeLibrary([stuck])}, free, twists, goal)
    assert not any(f.filled for f in fills)


def test_make_slots_rejects_a_group_the_shape_lacks_and_duplicate_slots():
    candidates = candidate_placements(ObjectSpec("cylinder"))
    corners = PlacementGroup("corner", ("face-corner",))
    with pytest.raises(InvalidOption, match="'corner' selects no placement of a cylinder"):
        make_slots([(corners, PLUS_X)], candidates, "cylinder")
    with pytest.raises(InvalidOption, match="more than once"):
        make_slots([(SIDE, PLUS_X), (SIDE, PLUS_X)], candidates, "cylinder")
    slots = make_slots([(SIDE, PLUS_X), (SIDE, YAW)], candidates, "cylinder")
    assert [s.name for s in slots] == ["side/+x", "side/yaw+"]
    assert [s.index for s in slots] == [0, 1]


def test_motion_about_a_pivot_keeps_the_pivot_still_and_world_motions_turn_with_the_object():
    pivot = (0.025, 0.0, -0.05)
    xi = Motion("pivot", angular=(0, 0.3, 0), pivot=pivot).displacement(np.array([0, 0, 0, 1.0]))
    v, w = xi[:3], xi[3:]
    np.testing.assert_allclose(v + np.cross(w, pivot), 0.0, atol=1e-15)
    q = np.array([math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)])  # 90° about x
    lift = Motion("lift", linear=(0, 0, 0.03), frame="world").displacement(q)
    np.testing.assert_allclose(lift[:3], [0, 0.03, 0], atol=1e-12)  # world up = object +y


def test_helpers():
    np.testing.assert_allclose(scaled_twist([1, 2, 3, 4, 5, 6], 0.1), [1, 2, 3, 0.4, 0.5, 0.6])
    flags = face_contact_flags(np.array([[0, 0, 1.0], [-1.0, 0, 0]]))
    np.testing.assert_array_equal(flags, [1, 0, 0, 0, 0, 1])  # +x face (wall) and -z (table)
    q = np.array([0, 0, math.sin(0.2), math.cos(0.2)])
    np.testing.assert_allclose(
        rotation_vector(np.array([0, 0, 0, 1.0]), q), [0, 0, 0.4], atol=1e-12
    )


@pytest.mark.parametrize(
    ("action", "expected"),
    [
        (3, 3),
        (np.int64(2), 2),
        (np.array([1]), 1),
        (4.0, None),
        (-1, None),
        (42, None),
        ("a", None),
        (None, None),
        (2.5, None),
    ],
)
def test_actions_outside_the_space_are_not_indices(action, expected):
    assert _as_index(action, 4) == expected
