"""Contacts snapped to the exact configuration they come from (points, relative poses)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from amp_gym.sim.contacts import contact_patch, snap_points, snap_pose
from amp_gym.sim.geometry import box_geometry
from amp_gym.tolerances import CONTACT_SNAP_TOL

pytestmark = pytest.mark.sim

CARTON = box_geometry([0.06, 0.06, 0.15])  # the RetrieveBottle carton, object frame
RADIUS = CONTACT_SNAP_TOL * 0.15  # snapping distance for the carton (m)


def _rotation(axis, angle):
    axis = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def test_snap_points_moves_near_points_onto_vertices_then_edges_and_keeps_the_rest():
    rng = np.random.default_rng(0)
    corner = np.array([0.03, 0.03, -0.075])
    near_corner = corner + 0.5 * RADIUS * rng.normal(size=3) / math.sqrt(3)
    near_edge = np.array([0.03 + 0.6 * RADIUS, 0.03, 0.01])  # vertical edge x = y = 0.03
    far = np.array([0.03 - 3 * RADIUS, 0.0, -0.075])  # on the bottom face, off every edge
    out = snap_points(np.array([near_corner, near_edge, far]), CARTON)
    np.testing.assert_array_equal(out[0], corner)
    np.testing.assert_allclose(out[1], [0.03, 0.03, 0.01], atol=1e-15)
    np.testing.assert_array_equal(out[2], far)


def test_snap_points_lands_every_perturbed_edge_point_on_its_edge():
    """Property: points on random edges, moved by < the radius, end on the edge exactly."""
    rng = np.random.default_rng(1)
    face = CARTON.faces[0]
    for _ in range(50):
        i = rng.integers(len(face.vertices))
        a, b = face.vertices[i], face.vertices[(i + 1) % len(face.vertices)]
        s = rng.uniform(0.1, 0.9)
        exact = a + s * (b - a)
        noise = rng.normal(size=3)
        noise -= (noise @ (b - a)) / ((b - a) @ (b - a)) * (b - a)  # off the edge only
        moved = exact + 0.9 * RADIUS * noise / np.linalg.norm(noise)
        snapped = snap_points(moved[None], CARTON)[0]
        np.testing.assert_allclose(snapped, exact, atol=1e-15)


def _corner_scene():
    """Carton on a table, flush against a wall (+x) and an obstacle (+y): exact poses."""
    table = box_geometry([1.0, 1.0, 0.05])
    wall = box_geometry([0.02, 0.5, 0.3])
    obstacle = box_geometry([0.2, 0.02, 0.12])
    geometries = [table, wall, obstacle]
    positions = [
        np.array([0.0, 0.0, -0.075 - 0.025]),
        np.array([0.03 + 0.01, 0.0, -0.075 + 0.15]),
        np.array([0.03 - 0.1, 0.03 + 0.01, -0.075 + 0.06]),
    ]
    rotations = [np.eye(3)] * 3
    normals = [np.array([[0.0, 0.0, 1.0]]), np.array([[-1.0, 0, 0]]), np.array([[0, -1.0, 0]])]
    return geometries, rotations, positions, normals


@pytest.mark.parametrize(
    ("angle", "shift"), [(1e-4, [1e-5, -2e-5, 1.5e-5]), (4e-3, [3e-4, -2e-4, 1e-3])]
)
def test_snap_pose_undoes_a_small_pose_error_exactly(angle, shift):
    """Sinking (1e-5 m, 1e-4 rad) and rocking (1 mm, 4e-3 rad) after a push."""
    geometries, rotations, positions, normals = _corner_scene()
    # The object's pose error seen from the object: every body moved by one rigid motion.
    Q = _rotation([0.3, -0.5, 0.8], angle)
    c = np.array(shift)
    noisy_R = [Q @ R for R in rotations]
    noisy_t = [Q @ t + c for t in positions]
    noisy_n = [n @ Q.T for n in normals]
    R_out, t_out, n_out = snap_pose(CARTON, geometries, noisy_R, noisy_t, noisy_n)
    for R, t, n, R0, t0, n0 in zip(R_out, t_out, n_out, rotations, positions, normals, strict=True):
        np.testing.assert_allclose(R, R0, atol=1e-14)
        np.testing.assert_allclose(t, t0, atol=1e-14)
        np.testing.assert_allclose(n, n0, atol=1e-14)  # the normals turn with the bodies
    # The patches are then the exact ones: the wall's bottom edge is the carton's.
    patch, _ = contact_patch(CARTON, geometries[1], R_out[1], t_out[1], np.zeros((1, 3)), n_out[1])
    assert {tuple(p) for p in patch} == {
        (0.03, y, z) for y in (-0.03, 0.03) for z in (-0.075, 0.075)
    }


def test_snap_pose_with_one_face_pair_is_the_smallest_rotation():
    geometries, rotations, positions, normals = _corner_scene()
    Q = _rotation([1.0, 0.0, 0.0], 2e-4)  # tilt about x only
    R_out, t_out, _ = snap_pose(
        CARTON, geometries[:1], [Q @ rotations[0]], [Q @ positions[0]], [normals[0] @ Q.T]
    )
    np.testing.assert_allclose(R_out[0], rotations[0], atol=1e-14)
    np.testing.assert_allclose(t_out[0], positions[0], atol=1e-14)


def test_snap_pose_leaves_a_large_error_alone():
    geometries, rotations, positions, normals = _corner_scene()
    Q = _rotation([0.0, 1.0, 0.0], 0.05)  # 3 mm over the 6 cm face: beyond SUPPORT_TOL
    noisy_R = [Q @ R for R in rotations]
    noisy_t = [Q @ t for t in positions]
    R_out, t_out, _ = snap_pose(CARTON, geometries, noisy_R, noisy_t, normals)
    for R, t, R0, t0 in zip(R_out, t_out, noisy_R, noisy_t, strict=True):
        np.testing.assert_array_equal(R, R0)
        np.testing.assert_array_equal(t, t0)
    # A gap beyond SUPPORT_TOL + TOUCH_DISTANCE (the carton 3 mm off the wall) neither.
    far = [positions[0], positions[1] + [3e-3, 0, 0], positions[2]]
    R_out, t_out, _ = snap_pose(CARTON, geometries, rotations, far, normals)
    np.testing.assert_array_equal(t_out[1], far[1])


def test_retrieve_bottle_start_scene_is_the_exact_flush_corner():
    """The env's start scene: 136 cs-modes / 168 modes (the exact corner), not 183 / 417."""
    import gymnasium as gym

    import amp_gym  # noqa: F401
    from amp_gym.modes import enumerate_modes

    env = gym.make("amp_gym/RetrieveBottle-v1", randomize=False)
    try:
        env.reset(seed=0)
        scene = env.unwrapped.world.scene(hand_contacts=())
    finally:
        env.close()
    points = np.array([c.point for c in scene.contacts])
    assert scene.n_contacts == 12
    # Every coordinate is one of the carton's or the obstacle's exact values.
    assert set(np.round(points, 12).ravel().tolist()) <= {-0.075, -0.03, 0.03, 0.045, 0.075}
    modes = enumerate_modes(scene)
    assert (modes.n_cs, modes.n_ss_total) == (136, 168)
