"""Placements generated from the geometry: on the surface, inward normals, symmetric, free."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest

from amp_gym.errors import InvalidOption
from amp_gym.sim import (
    SHAPES,
    BoxSpec,
    Layout,
    ObjectSpec,
    PlacementGroup,
    World,
    candidate_placements,
)
from amp_gym.sim.geometry import CylinderGeometry, axis_labels
from amp_gym.sim.placements import KINDS, NEAR_EDGE, SIDE_FACES, join_labels

_TOL = 1e-12


def _random_specs(seed: int = 0, n: int = 3):
    """Every shape at its default size and at ``n`` random sizes (and leans)."""
    rng = np.random.default_rng(seed)
    specs = []
    for shape in SHAPES:
        specs.append(ObjectSpec(shape))
        for _ in range(n):
            size = tuple(rng.uniform(0.02, 0.3, size=3))
            if shape == "cylinder":
                size = (size[0], size[0], size[2])
            if shape == "rhomboid":
                specs.append(ObjectSpec(shape, size=size, lean=float(rng.uniform(-0.6, 0.6))))
            else:
                specs.append(ObjectSpec(shape, size=size))
    return specs


def _on_surface(geometry, point, outward):
    """The point is extreme along ``outward`` (a supporting plane touches it there)."""
    extreme = geometry.support(outward, 1e-12).points[0] @ outward
    return abs(point @ outward - extreme) < 1e-9


@pytest.mark.parametrize("spec", _random_specs(), ids=lambda s: f"{s.shape}-{s.size}")
def test_placements_lie_on_the_surface_with_inward_unit_normals(spec):
    geometry = spec.geometry()
    placements = candidate_placements(spec)
    assert len({p.name for p in placements}) == len(placements)
    assert {p.kind for p in placements} <= set(KINDS)
    for p in placements:
        assert p.points.shape == p.normals.shape == (p.n_fingers, 3)
        assert p.n_fingers == (2 if p.kind in ("grasp", "pinch") else 1)
        np.testing.assert_allclose(np.linalg.norm(p.normals, axis=1), 1.0, atol=_TOL)
        for point, normal in zip(p.points, p.normals, strict=True):
            assert _on_surface(geometry, point, -normal), p.name
            if isinstance(geometry, CylinderGeometry):
                assert abs(point[2]) <= geometry.half_height + 1e-12
                assert np.hypot(point[0], point[1]) <= geometry.radius + 1e-12
            elif p.kind != "edge":  # a face point: the face's normal, inside its polygon
                face = max(geometry.faces, key=lambda f: float(f.normal @ -normal))
                np.testing.assert_allclose(face.normal, -normal, atol=1e-12)
                assert np.all(geometry.vertices @ -normal <= point @ -normal + 1e-12)
        if p.kind == "edge" and not isinstance(geometry, CylinderGeometry):
            # on an edge: two faces touch the point, and the normal bisects theirs
            touching = [
                f for f in geometry.faces if abs(f.normal @ (p.points[0] - f.centre)) < 1e-12
            ]
            assert len(touching) == 2, p.name
            bisector = -(touching[0].normal + touching[1].normal)
            np.testing.assert_allclose(p.normals[0], bisector / np.linalg.norm(bisector))


@pytest.mark.parametrize("spec", _random_specs(1), ids=lambda s: f"{s.shape}-{s.size}")
def test_opposing_pairs_are_antipodal_along_the_normal(spec):
    pairs = [p for p in candidate_placements(spec) if p.n_fingers == 2]
    assert pairs
    for p in pairs:
        n0, n1 = p.normals
        np.testing.assert_allclose(n0, -n1, atol=_TOL)
        gap = p.points[1] - p.points[0]
        assert float(gap @ n0) > 0.0  # finger 1 lies across the object along finger 0's push
        np.testing.assert_allclose(np.cross(gap, n0), 0.0, atol=1e-12)
        assert p.face.startswith("+") or p.face == "-x+y"  # one per opposite pair


@pytest.mark.parametrize("shape", list(SHAPES))
def test_names_and_order_do_not_depend_on_the_size(shape):
    names = [p.name for p in candidate_placements(ObjectSpec(shape))]
    rng = np.random.default_rng(2)
    for _ in range(3):
        size = tuple(rng.uniform(0.02, 0.3, size=3))
        if shape == "cylinder":
            size = (size[0], size[0], size[2])
        again = [p.name for p in candidate_placements(ObjectSpec(shape, size=size))]
        if shape == "rhomboid":  # an antipode may miss the leaning opposite face
            assert [n for n in again if not n.startswith(("grasp", "pinch"))] == [
                n for n in names if not n.startswith(("grasp", "pinch"))
            ]
        else:
            assert again == names


def test_a_box_has_every_kind_on_every_face():
    placements = candidate_placements(ObjectSpec("box"))
    by_kind = {k: [p for p in placements if p.kind == k] for k in KINDS}
    assert {len(v) for v in (by_kind["face-centre"],)} == {6}
    assert len(by_kind["face-edge"]) == 6 * 4 and len(by_kind["face-corner"]) == 6 * 4
    assert len(by_kind["edge"]) == 12
    assert {p.name for p in by_kind["grasp"]} == {"grasp+x", "grasp+y", "grasp+z"}
    assert len(by_kind["pinch"]) == 3 * 8
    one = {p.name: p for p in placements}
    hx, hy, hz = np.asarray(ObjectSpec("box").size) / 2
    np.testing.assert_allclose(one["face+x@+y"].points[0], [hx, NEAR_EDGE * hy, 0.0])
    np.testing.assert_allclose(one["face+z@-x+y"].points[0], [-NEAR_EDGE * hx, NEAR_EDGE * hy, hz])
    np.testing.assert_allclose(one["edge+x+z"].points[0], [hx, 0.0, hz])
    np.testing.assert_allclose(
        one["pinch+z@+x"].points, [[NEAR_EDGE * hx, 0, hz], [NEAR_EDGE * hx, 0, -hz]]
    )


def _signed_permutations():
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            M = np.zeros((3, 3))
            for i, j in enumerate(perm):
                M[j, i] = signs[i]  # e_i -> signs[i] e_perm[i]
            yield M


def _map_name(name: str, M: np.ndarray) -> str:
    """A single placement's name under the axis map M (labels mapped, re-joined)."""

    def label(token: str) -> str:
        axis = "xyz".index(token[1])
        image = M[:, axis] * (1.0 if token[0] == "+" else -1.0)
        k = int(np.argmax(np.abs(image)))
        return f"{'+' if image[k] > 0 else '-'}{'xyz'[k]}"

    head, tail = re.match(r"([a-z]+)(.*)", name).groups()
    parts = tail.split("@")
    mapped = [join_labels([label(t) for t in re.findall(r"[+-][xyz]", part)]) for part in parts]
    return head + "@".join(mapped)


def _fingers(p, M=None):
    M = np.eye(3) if M is None else M
    rows = np.hstack([p.points @ M.T, p.normals @ M.T])
    return np.round(rows[np.lexsort(np.round(rows, 9).T[::-1])], 9) + 0.0  # no -0.0


@pytest.mark.parametrize(("size", "n_symmetries"), [((0.1, 0.1, 0.1), 48), ((0.08, 0.12, 0.05), 8)])
def test_a_boxs_placements_map_to_each_other_under_its_symmetry_group(size, n_symmetries):
    spec = ObjectSpec("box", size=size)
    geometry = spec.geometry()
    placements = candidate_placements(spec)
    index = {(p.kind, _fingers(p).tobytes()): p for p in placements}
    corners = np.round(geometry.vertices, 12)
    count = 0
    for M in _signed_permutations():
        if not np.allclose(np.sort(np.round(corners @ M.T, 12), axis=0), np.sort(corners, axis=0)):
            continue  # not a symmetry of this box
        count += 1
        for p in placements:
            image = index.get((p.kind, _fingers(p, M).tobytes()))
            assert image is not None, (p.name, M)
            if p.n_fingers == 1:
                assert image.name == _map_name(p.name, M)
    assert count == n_symmetries


def test_the_cylinders_placements_turn_with_it_by_45_degrees():
    spec = ObjectSpec("cylinder")
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    placements = candidate_placements(spec)
    images = {(p.kind, _fingers(p).tobytes()) for p in placements}
    singles = [p for p in placements if p.n_fingers == 1]
    for p in singles:
        assert (p.kind, _fingers(p, R).tobytes()) in images, p.name


def test_axis_labels_are_one_to_one_even_for_a_strong_lean():
    spec = ObjectSpec("rhomboid", lean=1.1)
    labels = spec.geometry().face_labels
    assert sorted(labels) == sorted(("+x", "-x", "+y", "-y", "+z", "-z"))
    assert axis_labels(np.eye(3).repeat(3, axis=0)) == tuple(f"f{k}" for k in range(9))


def test_groups_select_by_kind_face_and_direction_and_check_their_fields():
    placements = candidate_placements(ObjectSpec("box"))
    turn = PlacementGroup("side_off", ("face-edge",), faces=SIDE_FACES, toward=SIDE_FACES)
    names = {p.name for p in turn.select(placements)}
    assert names == {f"face{f}@{t}" for f in SIDE_FACES for t in SIDE_FACES if t[1] != f[1]}
    top = PlacementGroup("top", ("face-centre", "face-edge"), faces=("+z",))
    assert [p.name for p in top.select(placements)] == [
        "face+z",
        "face+z@+x",
        "face+z@-x",
        "face+z@+y",
        "face+z@-y",
    ]
    with pytest.raises(InvalidOption, match="kinds"):
        PlacementGroup("bad", ("corner",))
    with pytest.raises(InvalidOption, match="name"):
        PlacementGroup("a/b", ("edge",))


def test_candidate_placements_are_memoized_and_read_only():
    spec = ObjectSpec("book")
    first = candidate_placements(spec)
    assert candidate_placements(ObjectSpec("book")) is first
    with pytest.raises(ValueError):
        first[0].points[0, 0] = 1.0


@pytest.mark.sim
@pytest.mark.parametrize("shape", list(SHAPES))
def test_free_placements_do_not_start_inside_the_table(shape):
    with World(Layout(object=ObjectSpec(shape))) as world:
        world.step(10)
        free = world.free_placements()
        assert free
        assert not any(p.face.endswith("-z") and p.kind != "edge" for p in free)
        assert not any(p.name.startswith("pinch+z") or p.name == "grasp+z" for p in free)
        boxes = world.environment_boxes()
        for placement in free:
            for j, centre in enumerate(world.placement_targets(placement)):
                for box in boxes:
                    assert box.signed_distance(centre[None])[0] >= world.fingertip_radius(j)
        dropped = set(world.candidate_placements()) - set(free)
        for placement in dropped:  # each dropped one has a fingertip too close to the table
            gaps = [
                boxes[0].signed_distance(c[None])[0] - world.fingertip_radius(j)
                for j, c in enumerate(world.placement_targets(placement))
            ]
            assert min(gaps) < 1e-3 + 1e-9, placement.name


@pytest.mark.sim
def test_bottom_placements_open_up_when_the_book_overhangs():
    with World(Layout(object=ObjectSpec("book"))) as world:
        names = {p.name for p in world.free_placements()}
        assert "face-z@+x" not in names and "pinch+z@+x" not in names
    with World(Layout(object=ObjectSpec("book"), object_xy=(0.35, 0.0))) as world:
        names = {p.name for p in world.free_placements()}
        assert {"face-z@+x", "pinch+z@+x"} <= names
        assert "face-z@-x" not in names  # that edge is still over the table


@pytest.mark.sim
def test_a_wall_blocks_the_side_against_it():
    wall = BoxSpec("wall", size=(0.02, 0.6, 0.3), position=(0.06, 0.0, 0.15))
    with World(Layout(boxes=(wall,))) as world:
        names = {p.name for p in world.free_placements()}
        assert not {"face+x", "face+x@+y", "grasp+x", "edge+x+y"} & names
        assert {"face-x", "face+z", "grasp+y", "face+z@+x"} <= names


@pytest.mark.sim
def test_placement_hand_contacts_carry_the_fingertips_friction_and_force_limit():
    with World() as world:
        grasp = {p.name: p for p in world.candidate_placements()}["grasp+x"]
        contacts = world.placement_hand_contacts(grasp)
        assert len(contacts) == 2
        np.testing.assert_allclose(contacts[0].normal, [-1.0, 0.0, 0.0])
        np.testing.assert_allclose(contacts[1].normal, [1.0, 0.0, 0.0])
        assert contacts[0].mu == pytest.approx(0.8) and contacts[0].max_normal_force == 20.0
        scene = world.scene(hand_contacts=contacts)
        assert len(scene.hand_contacts) == 2
        targets = world.placement_targets(grasp, standoff=0.01)
        np.testing.assert_allclose(targets[0], world.to_world([0.05 + 0.02, 0.0, 0.0]), atol=1e-12)


def test_placement_arguments_are_checked():
    placement = candidate_placements(ObjectSpec())[0]
    with pytest.raises(InvalidOption, match="radii"):
        placement.fingertip_centres([0.01, float("nan")])
    with pytest.raises(InvalidOption, match="mu"):
        placement.hand_contacts([])


@pytest.mark.sim
def test_one_fingertip_worlds_offer_only_single_finger_placements():
    from amp_gym.sim import FingertipSpec

    with World(Layout(fingertips=(FingertipSpec(),))) as world:
        free = world.free_placements()
        assert free and all(p.n_fingers == 1 for p in free)
        grasp = {p.name: p for p in world.candidate_placements()}["grasp+x"]
        with pytest.raises(InvalidOption, match=re.escape("grasp+x")):
            world.free_placements([grasp])


@pytest.mark.sim
def test_free_placements_kept_layouts_answer_as_fresh_ones():
    """The stacked centres kept per (placements, radii) change no answer; radii count."""
    import amp_gym.sim.placements as placements

    wall = BoxSpec("wall", size=(0.02, 0.6, 0.3), position=(0.09, 0.0, 0.15))
    with World(Layout(boxes=(wall,))) as world:
        candidates = [p for p in world.candidate_placements() if p.n_fingers <= 2]
        position, quaternion = world.object_pose()
        boxes = world.environment_boxes()
        for radius in (0.005, 0.01, 0.02, 0.005):
            kept = placements.free_placements(candidates, position, quaternion, boxes, radius)
            placements._STACKED.clear()
            fresh = placements.free_placements(candidates, position, quaternion, boxes, radius)
            assert [p.name for p in kept] == [p.name for p in fresh]
        # a 3 cm gap to the wall: a 5 mm fingertip fits on the +x face, a 2 cm one does not
        names = {
            r: {
                p.name
                for p in placements.free_placements(candidates, position, quaternion, boxes, r)
            }
            for r in (0.005, 0.02)
        }
        assert "face+x" in names[0.005] and "face+x" not in names[0.02]
        with pytest.raises(InvalidOption, match=r"^radii: expected one finite number"):
            placements.free_placements(candidates, position, quaternion, boxes, [0.01, np.nan])
