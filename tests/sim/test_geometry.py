"""Geometry, contact patches and URDF assets, without stepping physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from amp_gym.sim import (
    ASSETS_DIR,
    SHAPES,
    ObjectSpec,
    World,
    asset_path,
    build_scene,
    contact_patch,
    default_assets,
)
from amp_gym.sim.contacts import EnvironmentContact, merge_points
from amp_gym.sim.geometry import CylinderGeometry, box_geometry, rhomboid_geometry


@pytest.mark.sim
def test_box_inertia_matches_the_formula():
    inertia = box_geometry([0.1, 0.2, 0.3]).inertia(2.0)
    expected = 2.0 / 12.0 * np.diag([0.2**2 + 0.3**2, 0.1**2 + 0.3**2, 0.1**2 + 0.2**2])
    np.testing.assert_allclose(inertia, expected, atol=1e-15)


@pytest.mark.sim
def test_rhomboid_inertia_matches_monte_carlo():
    geometry = rhomboid_geometry([0.05, 0.08, 0.10], 0.3)
    rng = np.random.default_rng(0)
    lo, hi = geometry.vertices.min(axis=0), geometry.vertices.max(axis=0)
    samples = rng.uniform(lo, hi, size=(400_000, 3))
    inside = np.all(
        [samples @ f.normal <= f.vertices[0] @ f.normal for f in geometry.faces], axis=0
    )
    x = samples[inside]
    covariance = x.T @ x / len(x)
    expected = np.trace(covariance) * np.eye(3) - covariance
    np.testing.assert_allclose(geometry.inertia(1.0), expected, atol=1e-2 * expected.max())
    assert abs(geometry.inertia(1.0)[0, 2]) > 1e-5  # the shear couples x and z


@pytest.mark.sim
def test_support_features():
    box = box_geometry([0.1, 0.1, 0.1])
    assert box.support([0, 0, -1], 1e-3).kind == "face"
    assert box.support([1, 0, -1], 1e-3).kind == "segment"
    assert box.support([1, 1, -1], 1e-3).kind == "point"
    cylinder = CylinderGeometry(0.03, 0.05)
    cap = cylinder.support([0, 0, -1], 1e-3)
    assert cap.kind == "face" and len(cap.points) == 6
    side = cylinder.support([1, 0, 0], 1e-3)
    assert side.kind == "segment"
    np.testing.assert_allclose(side.points[:, 0], 0.03)
    rim = cylinder.support([1, 0, -1], 1e-3)
    assert rim.kind == "point"
    np.testing.assert_allclose(rim.points[0], [0.03, 0.0, -0.05])


@pytest.mark.sim
def test_contact_patch_clips_a_face_to_the_supporting_face():
    """A 0.2 x 0.1 face half over a 0.1-wide table: the patch is the overlap rectangle."""
    book = box_geometry([0.2, 0.1, 0.02])
    table = box_geometry([0.1, 1.0, 0.05])
    # Table top at object z = -0.01; its +x edge at object x = 0.0.
    R = np.eye(3)
    t = np.array([-0.05, 0.0, -0.01 - 0.025])
    points, normal = contact_patch(book, table, R, t, np.zeros((1, 3)), np.array([[0, 0, 1.0]]))
    np.testing.assert_allclose(normal, [0.0, 0.0, 1.0])
    expected = {(-0.1, -0.05), (-0.1, 0.05), (0.0, -0.05), (0.0, 0.05)}
    assert {(round(x, 9), round(y, 9)) for x, y, _ in points} == expected
    np.testing.assert_allclose(points[:, 2], -0.01)


@pytest.mark.sim
def test_contact_patch_of_a_face_on_a_table_edge_is_the_edge_segment():
    """A tilted book lying across the table's edge: the edge clipped by the book's face."""
    book = box_geometry([0.2, 0.1, 0.02])
    table = box_geometry([0.4, 0.06, 0.05])  # narrower than the book along y
    theta = 0.2  # book tilted about y; the table edge (along y) touches its bottom face
    R_obj = np.array(
        [[math.cos(theta), 0, math.sin(theta)], [0, 1, 0], [-math.sin(theta), 0, math.cos(theta)]]
    )
    edge_world = np.array([0.2, 0.0, 0.0])  # the table's top +x edge, world
    table_centre_world = np.array([0.0, 0.0, -0.025])
    # Object placed so that its bottom face passes through the edge.
    obj_origin = edge_world - R_obj @ np.array([-0.03, 0.0, -0.01])
    R = R_obj.T
    t = R_obj.T @ (table_centre_world - obj_origin)
    n_world = R_obj @ np.array([0.0, 0.0, 1.0])
    points, normal = contact_patch(book, table, R, t, np.zeros((1, 3)), (R_obj.T @ n_world)[None])
    np.testing.assert_allclose(normal, [0.0, 0.0, 1.0], atol=1e-12)
    assert len(points) == 2
    np.testing.assert_allclose(sorted(points[:, 1]), [-0.03, 0.03], atol=1e-9)
    np.testing.assert_allclose(points[:, [0, 2]], [[-0.03, -0.01]] * 2, atol=1e-9)


@pytest.mark.sim
def test_merge_points_and_scene_building():
    merged = merge_points(np.array([[0, 0, 0], [0.0002, 0, 0], [0.01, 0, 0]], dtype=float))
    assert len(merged) == 2
    contact = EnvironmentContact("table", np.array([0.0, 0.0, -0.05]), np.array([0, 0, 1.0]), 0.3)
    scene = build_scene([contact], [], mass=1.5, com=np.zeros(3), gravity=np.array([0, 0, -9.81]))
    assert scene.n_contacts == 1 and scene.contacts[0].mu == 0.3 and scene.mass == 1.5


@pytest.mark.sim
def test_shipped_urdf_assets_match_the_generator_and_load(tmp_path):
    generated = default_assets()
    for shape in SHAPES:
        assert f"{shape}.urdf" in generated
    for name, text in generated.items():
        assert asset_path(f"urdf/{name}").read_text() == text, f"regenerate assets/urdf/{name}"
    with World() as world:  # the shipped files are loadable URDFs
        import pybullet as p

        for name in generated:
            if name.endswith(".urdf"):
                body = p.loadURDF(
                    str(ASSETS_DIR / "urdf" / name), [0, 0, 2.0], physicsClientId=world._cid
                )
                assert body >= 0


@pytest.mark.sim
def test_asset_path_names_a_missing_file():
    with pytest.raises(FileNotFoundError, match=r"File .*nothing\.urdf does not exist"):
        asset_path("urdf/nothing.urdf")


@pytest.mark.sim
def test_object_spec_defaults_resolve_per_shape():
    book = ObjectSpec("book")
    assert book.size == (0.2, 0.15, 0.03) and book.mass == 0.4
    block = ObjectSpec("block")
    assert block.size[2] == 2 * block.size[0]  # tall block: height = 2 x width


@pytest.mark.sim
def test_edge_on_edge_falls_back_to_the_merged_manifold_points():
    cube = box_geometry([0.1, 0.1, 0.1])
    c, s = math.cos(math.pi / 4), math.sin(math.pi / 4)
    R_obj = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])  # lowest feature: an edge along x
    R_env_world = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])  # top feature: edge along y
    h = 0.05 * math.sqrt(2)
    obj_origin, env_origin = np.array([0.0, 0.0, h]), np.array([0.0, 0.0, -h])
    R = R_obj.T @ R_env_world
    t = R_obj.T @ (env_origin - obj_origin)
    touch = R_obj.T @ np.zeros(3) - R_obj.T @ obj_origin  # the crossing point, object frame
    manifold = np.array([touch, touch + [2e-4, 0.0, 0.0]])
    normals = np.tile(R_obj.T @ [0.0, 0.0, 1.0], (2, 1))
    points, normal = contact_patch(cube, cube, R, t, manifold, normals)
    assert len(points) == 1
    np.testing.assert_allclose(points[0], touch, atol=2e-4)
    np.testing.assert_allclose(normal, R_obj.T @ [0.0, 0.0, 1.0], atol=1e-12)


def test_support_answers_kept_equal_fresh_ones_and_stay_bounded():
    from amp_gym.sim import geometry as g

    rng = np.random.default_rng(5)
    shapes = [g.box_geometry([0.1, 0.06, 0.04]), g.CylinderGeometry(0.03, 0.05)]
    for shape in shapes:
        directions = [rng.normal(size=3) for _ in range(3 * g._SUPPORTS_KEPT)]
        directions += [np.array([0.0, 0.0, -1.0]), np.array([-0.0, 0.0, -1.0])]
        for d in directions + directions[::-1]:
            for tol in (0.0, 1e-3):
                kept, fresh = shape.support(d, tol), shape._support(d, tol)
                assert kept.kind == fresh.kind
                assert kept.points.tobytes() == fresh.points.tobytes()
                assert (kept.normal is None) == (fresh.normal is None)
                assert shape.support(d.copy(), tol) is kept  # the same bytes: kept
            assert len(shape.__dict__["_supports"]) <= g._SUPPORTS_KEPT


def test_environment_box_rotation_is_its_quaternion_and_signed_distance_uses_it():
    from amp_gym.sim.geometry import EnvironmentBox
    from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion

    box = EnvironmentBox(
        "wall", np.array([0.01, 0.2, 0.1]), np.array([0.3, 0.0, 0.1]), yaw_quaternion(0.4)
    )
    np.testing.assert_array_equal(box.rotation, rotation_matrix(box.quaternion))
    assert box.rotation is box.rotation and not box.rotation.flags.writeable
    axes = box.rotation.T  # rows: the box's axes in the world
    centre, x_face = box.position, box.position + 0.01 * axes[0]
    outside = box.position + 0.05 * axes[0]  # 4 cm beyond the +x face
    np.testing.assert_allclose(
        box.signed_distance(np.array([centre, x_face, outside])), [-0.01, 0.0, 0.04], atol=1e-15
    )
