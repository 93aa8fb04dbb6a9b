"""Scene file format: loading, validation messages, round trip (DESIGN.md)."""

from __future__ import annotations

import copy
import json
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from amp_gym.errors import SceneError
from amp_gym.scene import (
    DEFAULT_MU,
    default_tangent,
    dump_scene,
    load_scene,
    scene_from_dict,
    scene_to_dict,
)

BOX = {
    "name": "box-on-table",
    "dim": 3,
    "k": 2,
    "contacts": [{"point": [0.5, 0.5, -0.5], "normal": [0, 0, 1], "tangent": [1, 0, 0], "mu": 0.5}],
    "hand_contacts": [
        {"point": [0, 0, 0.5], "normal": [0, 0, -1], "mu": 0.8, "max_normal_force": 50.0}
    ],
    "mass": 1.0,
    "com": [0, 0, 0],
    "gravity": [0, 0, -9.81],
}


def with_change(path: list, value) -> dict:
    data = copy.deepcopy(BOX)
    target = data
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return data


def assert_same_scene(a: dict, b: dict) -> None:
    """Equal up to re-normalization round-off (1 ulp per normalize)."""
    assert a.keys() == b.keys()
    for key in a:
        if key in ("contacts", "hand_contacts"):
            assert len(a[key]) == len(b[key])
            for ca, cb in zip(a[key], b[key], strict=True):
                assert ca.keys() == cb.keys()
                for f in ca:
                    np.testing.assert_allclose(ca[f], cb[f], rtol=1e-14, atol=1e-14)
        else:
            assert (
                a[key] == pytest.approx(b[key], rel=1e-14, abs=1e-14)
                if key != "name"
                else a[key] == b[key]
            )


def test_design_example_loads_with_its_values():
    s = scene_from_dict(BOX)
    assert s.dim == 3 and s.k == 2 and s.d == 6 and s.n_contacts == 1
    np.testing.assert_allclose(s.contacts[0].normal, [0, 0, 1])
    np.testing.assert_allclose(s.contacts[0].tangent_y, [0, 1, 0])  # t_y = n × t_x
    assert s.hand_contacts[0].max_normal_force == 50.0
    assert s.mass == 1.0


def test_defaults():
    s = scene_from_dict({"dim": 3, "contacts": [{"point": [0, 0, 0], "normal": [0, 0, 2]}]})
    assert s.k == 2 and s.mass == 1.0 and s.contacts[0].mu == DEFAULT_MU
    np.testing.assert_allclose(s.gravity, [0, 0, -9.81])
    np.testing.assert_allclose(s.contacts[0].normal, [0, 0, 1])  # normalized
    s2 = scene_from_dict({"dim": 2, "contacts": [{"point": [0, 0], "normal": [0, 3]}]})
    assert s2.k == 1 and s2.d == 3
    np.testing.assert_allclose(s2.gravity, [0, -9.81])
    np.testing.assert_allclose(s2.contacts[0].tangent, [-1, 0])  # [-ny, nx]


def test_default_tangent_uses_least_aligned_axis_lowest_index_on_ties():
    # n = z: least aligned axes x and y tie -> x; t = n × x = y
    np.testing.assert_allclose(default_tangent(np.array([0.0, 0.0, 1.0])), [0, 1, 0])
    n = np.array([1.0, 1.0, 1.0]) / math.sqrt(3)  # all tie -> x
    t = default_tangent(n)
    np.testing.assert_allclose(t, np.cross(n, [1, 0, 0]) / np.linalg.norm(np.cross(n, [1, 0, 0])))


def test_tangent_is_projected_and_normalized():
    s = scene_from_dict(with_change(["contacts", 0, "tangent"], [2, 0, 5]))
    np.testing.assert_allclose(s.contacts[0].tangent, [1, 0, 0])


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (
            ["contacts", 0, "normal"],
            [0, 0, 0],
            "contacts[0].normal: expected a non-zero 3-vector, got [0, 0, 0]",
        ),
        (
            ["contacts", 0, "nromal"],
            [0, 0, 1],
            'contacts[0]: unknown key "nromal"; did you mean "normal"?',
        ),
        (
            ["contacts", 0, "point"],
            [0, 0],
            "contacts[0].point: expected a list of 3 numbers, got length 2",
        ),
        (
            ["contacts", 0, "point"],
            [0, float("nan"), 0],
            "contacts[0].point[1]: expected a finite number, got nan",
        ),
        (
            ["contacts", 0, "mu"],
            -0.1,
            "contacts[0].mu: expected a friction coefficient >= 0, got -0.1",
        ),
        (
            ["contacts", 0, "tangent"],
            [0, 0, 3],
            "contacts[0].tangent: expected a vector not parallel to the normal",
        ),
        (["contacts", 0, "point"], KeyError, 'contacts[0]: missing key "point"'),
        (["mass"], 0, "mass: expected a positive number (kg), got 0.0"),
        (["mass"], "heavy", "mass: expected a number, got str 'heavy'"),
        (["dim"], 4, "dim: expected 2 or 3, got 4"),
        (["k"], 0, "k: expected a positive integer, got 0"),
        (["gravity"], [0, 0, float("inf")], "gravity[2]: expected a finite number, got inf"),
        (
            ["hand_contacts", 0, "max_normal_force"],
            -1,
            "hand_contacts[0].max_normal_force: expected a positive force",
        ),
        (
            ["hand_contacts", 0, "torsional_friction"],
            -0.01,
            "hand_contacts[0].torsional_friction: expected a length >= 0 (m), got -0.01",
        ),
        (
            ["hand_contacts", 0, "torsional_friction"],
            float("nan"),
            "hand_contacts[0].torsional_friction: expected a finite number, got nan",
        ),
        (
            ["hand_contacts", 0, "torsional_friction"],
            "soft",
            "hand_contacts[0].torsional_friction: expected a number, got str 'soft'",
        ),
        (
            ["contacts", 0, "torsional_friction"],
            0.01,
            'contacts[0]: unknown key "torsional_friction"',
        ),
        (["contacts"], KeyError, 'scene: missing key "contacts"'),
        (["colour"], "red", 'scene: unknown key "colour"'),
    ],
)
def test_invalid_scenes_name_the_field(path, value, message):
    with pytest.raises(SceneError, match=re.escape(message)):
        scene_from_dict(with_change(path, value))


def test_torsional_friction_defaults_to_zero_and_round_trips(tmp_path):
    assert scene_from_dict(BOX).hand_contacts[0].torsional_friction == 0.0
    assert "torsional_friction" not in scene_to_dict(scene_from_dict(BOX))["hand_contacts"][0]
    soft = scene_from_dict(with_change(["hand_contacts", 0, "torsional_friction"], 0.004))
    assert soft.hand_contacts[0].torsional_friction == 0.004
    path = tmp_path / "soft.json"
    dump_scene(soft, path)
    assert load_scene(path).hand_contacts[0].torsional_friction == 0.004


def test_planar_hand_contacts_have_no_torsional_friction():
    hand = {"point": [0, 1], "normal": [0, -1], "torsional_friction": 0.01}
    with pytest.raises(SceneError, match=re.escape("hand_contacts[0].torsional_friction: a planar")):
        scene_from_dict({"dim": 2, "contacts": [], "hand_contacts": [hand]})
    planar = scene_from_dict({"dim": 2, "contacts": [], "hand_contacts": [dict(hand, torsional_friction=0)]})
    assert planar.hand_contacts[0].torsional_friction == 0.0


def test_planar_k_must_be_one():
    with pytest.raises(SceneError, match=re.escape("k: a planar scene has one tangent row")):
        scene_from_dict({"dim": 2, "k": 2, "contacts": []})


def test_not_an_object():
    with pytest.raises(SceneError, match="scene: expected a JSON object"):
        scene_from_dict([1, 2])


def test_load_errors_are_scene_errors(tmp_path):
    with pytest.raises(SceneError, match="cannot read scene file"):
        load_scene(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(SceneError, match="not valid JSON"):
        load_scene(bad)


def test_dump_load_round_trip(tmp_path):
    s = scene_from_dict(BOX)
    path = tmp_path / "s.json"
    dump_scene(s, path)
    again = load_scene(path)
    assert_same_scene(scene_to_dict(again), scene_to_dict(s))
    assert not (tmp_path / "s.json.tmp").exists()


finite = st.floats(-10, 10, allow_nan=False)


@st.composite
def scene_dicts(draw):
    dim = draw(st.sampled_from([2, 3]))
    n = draw(st.integers(0, 5))
    contacts = []
    for _ in range(n):
        normal = draw(
            st.lists(finite, min_size=dim, max_size=dim).filter(lambda v: np.linalg.norm(v) > 1e-3)
        )
        contacts.append(
            {
                "point": draw(st.lists(finite, min_size=dim, max_size=dim)),
                "normal": normal,
                "mu": draw(st.floats(0, 2)),
            }
        )
    return {"dim": dim, "contacts": contacts, "mass": draw(st.floats(0.01, 10))}


@settings(max_examples=100, deadline=None, derandomize=True)
@given(scene_dicts())
def test_valid_scenes_round_trip_and_frames_are_orthonormal(data):
    s = scene_from_dict(data)
    again = scene_from_dict(json.loads(json.dumps(scene_to_dict(s))))
    assert_same_scene(scene_to_dict(again), scene_to_dict(s))
    for c in s.contacts:
        assert abs(np.linalg.norm(c.normal) - 1) < 1e-12
        assert abs(np.linalg.norm(c.tangent) - 1) < 1e-12
        assert abs(c.normal @ c.tangent) < 1e-12


_BAD_VALUES = st.sampled_from([None, "x", float("nan"), float("inf"), [], [1], {"a": 1}, True])


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    st.sampled_from(
        [
            ["mass"],
            ["com"],
            ["gravity"],
            ["dim"],
            ["k"],
            ["contacts", 0, "point"],
            ["contacts", 0, "normal"],
            ["contacts", 0, "mu"],
            ["contacts", 0, "tangent"],
            ["hand_contacts", 0, "max_normal_force"],
            ["hand_contacts", 0, "torsional_friction"],
            ["contacts"],
            ["hand_contacts"],
        ]
    ),
    _BAD_VALUES,
)
def test_corrupted_fields_raise_scene_error_naming_the_field(path, value):
    data = with_change(path, value)
    try:
        scene_from_dict(data)
    except SceneError as exc:
        assert str(path[0]) in str(exc) or "scene" in str(exc) or "dim" in str(exc)
    else:  # the few valid replacements: empty contact lists, no force bound (null)
        assert (value == [] and path in (["contacts"], ["hand_contacts"])) or (
            value is None and path[-1] == "max_normal_force"
        )
