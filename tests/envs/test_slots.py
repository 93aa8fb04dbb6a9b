"""Env logic without a simulator: slot filling, motions, options, action parsing (fakes)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from amp_gym.envs.base import _as_index, _resolve_options
from amp_gym.envs.push_box import PushBoxTask
from amp_gym.envs.slots import Slot, fill_slots, make_slots, scaled_twist
from amp_gym.envs.task import Motion, face_contact_flags, rotation_vector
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


def test_unknown_option_names_it_with_a_suggestion():
    with pytest.raises(
        InvalidOption,
        match=re.escape("unknown option 'table_fricton'; did you mean \"table_friction\"?"),
    ):
        _resolve_options(PushBoxTask, {"table_fricton": 0.3})


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"table_friction": -1.0}, "table_friction"),
        ({"cs_method": "hul"}, 'did you mean "hull"'),
        ({"randomize": {"mas": 0.1}}, 'did you mean "mass"'),
        ({"randomize": {"mass": 1.5}}, "randomize['mass']"),
        ({"render_width": 0}, "render_width"),
        ({"goal_position_range": 0.01}, "goal_position_range"),
        ({"object_mass": 0.0}, "object_mass"),
    ],
)
def test_bad_option_values_raise_naming_the_option(options, field):
    with pytest.raises(InvalidOption, match=re.escape(field)):
        _resolve_options(PushBoxTask, options)


def test_options_resolve_with_task_defaults():
    s = _resolve_options(PushBoxTask, {"object_mass": 2})
    assert s["table_friction"] == PushBoxTask.table_friction and s["object_mass"] == 2.0
    assert s["translation_step"] == 0.025 and s["cs_method"] == "hull"


def test_a_crash_of_the_fast_method_warns_counts_and_falls_back_to_the_oracle(monkeypatch):
    import amp_gym.envs.slots as slots
    from amp_gym.envs.slots import AmpRunner
    from amp_gym.scene import scene_from_dict

    scene = scene_from_dict(
        {"dim": 3, "contacts": [{"point": [0.05, 0.05, -0.03], "normal": [0, 0, 1]}]}
    )
    real = slots.enumerate_modes

    def flaky(scene, cs_method="hull", ss_method="arrangement"):
        if cs_method == "hull":
            raise IndexError("a bug in the hull")
        return real(scene, cs_method=cs_method, ss_method=ss_method)

    monkeypatch.setattr(slots, "enumerate_modes", flaky)
    runner = AmpRunner()
    with pytest.warns(RuntimeWarning, match="IndexError: a bug in the hull.*brute-force"):
        modes = runner._enumerate(scene)
    assert runner.n_fallbacks == 1
    assert modes.n_cs == 2 and modes.n_ss_total == 10  # the single-contact counts


def test_amp_runner_with_and_without_memo_gives_the_same_libraries():
    from amp_gym.envs.slots import AmpRunner
    from amp_gym.scene import HandContact, scene_from_dict

    corners = [(x, y) for x in (0.05, -0.05) for y in (0.05, -0.05)]
    env = scene_from_dict(
        {
            "dim": 3,
            "contacts": [
                {"point": [x, y, -0.03], "normal": [0, 0, 1], "mu": 0.4} for x, y in corners
            ],
            "mass": 0.5,
        }
    )
    fingertips = {  # point, normal (into the object), tangent
        "face-x": ([-0.05, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        "face+x": ([0.05, 0.0, 0.01], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        "face+z": ([0.0, 0.0, 0.03], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
    }

    class World:  # the two read-outs AmpRunner.run uses
        def scene(self, hand_contacts=()):
            return env

        def placement_hand_contacts(self, placement):
            point, normal, tangent = (np.array(v) for v in fingertips[placement.name])
            return (HandContact(point, normal, tangent, 0.8, 20.0),)

    placements = [_placement(name) for name in fingertips]
    plain, memo = AmpRunner(cache=False), AmpRunner(cache=True)
    world = World()
    for _ in range(2):
        _, _, fresh = plain.run(world, placements)
        _, _, cached = memo.run(world, placements)
        assert list(fresh) == list(cached) == list(fingertips)
        for name in fingertips:
            assert fresh[name].feasible_modes() == cached[name].feasible_modes()
    assert plain.n_cache_hits == 0 and memo.n_cache_hits == len(placements)
    assert any(len(lib) for lib in fresh.values())
