"""Candidate fingertip placements: on the surface, inward normals, free of the environment."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.errors import InvalidOption
from amp_gym.sim import SHAPES, BoxSpec, Layout, ObjectSpec, World, candidate_placements
from amp_gym.sim.geometry import CylinderGeometry


@pytest.mark.sim
@pytest.mark.parametrize("shape", list(SHAPES))
def test_placements_lie_on_the_surface_with_inward_normals(shape):
    spec = ObjectSpec(shape)
    geometry = spec.geometry()
    placements = candidate_placements(spec)
    assert 6 <= len(placements) <= 12
    assert len({p.name for p in placements}) == len(placements)
    for placement in placements:
        assert placement.points.shape == placement.normals.shape == (placement.n_fingers, 3)
        assert placement.n_fingers in (1, 2)
        np.testing.assert_allclose(np.linalg.norm(placement.normals, axis=1), 1.0)
        for point, normal in zip(placement.points, placement.normals, strict=True):
            # On the surface: the point is extreme along the outward normal -normal.
            extreme = geometry.support(-normal, 0.0).points[0] @ -normal
            assert point @ -normal == pytest.approx(extreme, abs=1e-12), placement.name
            if isinstance(geometry, CylinderGeometry):
                assert abs(point[2]) <= geometry.half_height + 1e-12
                assert np.hypot(point[0], point[1]) <= geometry.radius + 1e-12
            else:  # strictly inside one face's polygon: all vertices on the outer side
                assert np.all(geometry.vertices @ -normal <= point @ -normal + 1e-12)
        if placement.n_fingers == 2 and placement.name.startswith("grasp"):
            np.testing.assert_allclose(placement.normals[0], -placement.normals[1], atol=1e-12)


@pytest.mark.sim
@pytest.mark.parametrize("shape", list(SHAPES))
def test_free_placements_do_not_start_inside_the_table(shape):
    with World(Layout(object=ObjectSpec(shape))) as world:
        world.step(10)
        free = world.free_placements()
        assert free
        assert not any("bottom" in p.name or p.name.startswith("pinch") for p in free)
        table = world.environment_boxes()[0]
        for placement in free:
            for j, centre in enumerate(world.placement_targets(placement)):
                assert table.signed_distance(centre[None])[0] >= world.fingertip_radius(j)


@pytest.mark.sim
def test_bottom_placements_open_up_when_the_book_overhangs():
    with World(Layout(object=ObjectSpec("book"))) as world:
        names = {p.name for p in world.free_placements()}
        assert "bottom_edge+x" not in names and "pinch+x" not in names
    with World(Layout(object=ObjectSpec("book"), object_xy=(0.35, 0.0))) as world:
        names = {p.name for p in world.free_placements()}
        assert {"bottom_edge+x", "pinch+x"} <= names
        assert "bottom_edge-x" not in names  # that edge is still over the table


@pytest.mark.sim
def test_a_wall_blocks_the_side_against_it():
    wall = BoxSpec("wall", size=(0.02, 0.6, 0.3), position=(0.06, 0.0, 0.15))
    with World(Layout(boxes=(wall,))) as world:
        names = {p.name for p in world.free_placements()}
        assert "side+x" not in names and "grasp_x" not in names
        assert {"side-x", "top", "grasp_y"} <= names


@pytest.mark.sim
def test_placement_hand_contacts_carry_the_fingertips_friction_and_force_limit():
    with World() as world:
        grasp = {p.name: p for p in world.candidate_placements()}["grasp_x"]
        contacts = world.placement_hand_contacts(grasp)
        assert len(contacts) == 2
        np.testing.assert_allclose(contacts[0].normal, [-1.0, 0.0, 0.0])
        np.testing.assert_allclose(contacts[1].normal, [1.0, 0.0, 0.0])
        assert contacts[0].mu == pytest.approx(0.8) and contacts[0].max_normal_force == 20.0
        scene = world.scene(hand_contacts=contacts)
        assert len(scene.hand_contacts) == 2
        targets = world.placement_targets(grasp, standoff=0.01)
        np.testing.assert_allclose(targets[0], world.to_world([0.05 + 0.02, 0.0, 0.0]), atol=1e-12)


@pytest.mark.sim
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
        grasp = {p.name: p for p in world.candidate_placements()}["grasp_x"]
        with pytest.raises(InvalidOption, match="grasp_x"):
            world.free_placements([grasp])
