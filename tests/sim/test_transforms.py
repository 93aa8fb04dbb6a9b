"""Rigid transforms: rotation matrices and quaternion products against independent formulas."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.errors import InvalidOption
from amp_gym.sim.transforms import (
    inverse_transform_points,
    quaternion_conjugate,
    quaternion_multiply,
    rotation_matrix,
    transform_points,
)


def _axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula (independent of the quaternion code)."""
    k = axis / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def test_rotation_matrix_is_the_axis_angle_rotation_and_normalizes():
    rng = np.random.default_rng(0)
    for _ in range(200):
        axis, angle = rng.normal(size=3), rng.uniform(-np.pi, np.pi)
        q = np.concatenate([np.sin(angle / 2) * axis / np.linalg.norm(axis), [np.cos(angle / 2)]])
        scale = rng.uniform(0.5, 2.0)  # not unit: normalized inside
        R = rotation_matrix(scale * q)
        assert R == pytest.approx(_axis_angle_matrix(axis, angle), abs=1e-12)
        assert R.T @ R == pytest.approx(np.eye(3), abs=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        assert rotation_matrix(list(q)) == pytest.approx(R, abs=1e-15)  # any sequence


def test_a_zero_quaternion_is_refused_naming_it():
    with pytest.raises(InvalidOption, match="quaternion: expected a non-zero quaternion"):
        rotation_matrix([0.0, 0.0, 0.0, 0.0])


def test_quaternion_product_composes_rotations_and_the_conjugate_inverts():
    rng = np.random.default_rng(1)
    for _ in range(100):
        a, b = rng.normal(size=4), rng.normal(size=4)
        a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
        ab = quaternion_multiply(a, b)
        assert rotation_matrix(ab) == pytest.approx(
            rotation_matrix(a) @ rotation_matrix(b), abs=1e-12
        )
        assert quaternion_multiply(tuple(a), tuple(b)) == pytest.approx(ab, abs=0.0)
        identity = quaternion_multiply(a, quaternion_conjugate(a))
        assert identity == pytest.approx([0.0, 0.0, 0.0, 1.0], abs=1e-12)


def test_point_transforms_are_inverse():
    rng = np.random.default_rng(2)
    q, t = rng.normal(size=4), rng.normal(size=3)
    points = rng.normal(size=(5, 3))
    world = transform_points(points, t, q)
    assert world == pytest.approx(points @ rotation_matrix(q).T + t)
    assert inverse_transform_points(world, t, q) == pytest.approx(points, abs=1e-12)
