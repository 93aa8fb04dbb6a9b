"""Rigid transforms in numpy: quaternions (xyzw, PyBullet's order), rotations, frame changes.

These stay pure numpy (no PyBullet call), so the geometry in :mod:`amp_gym.sim.contacts`
and :mod:`amp_gym.sim.placements` can be used and tested without a physics client.
"""

from __future__ import annotations

import math

import numpy as np

from amp_gym.errors import InvalidOption
from amp_gym.types import FloatArray

__all__ = [
    "rotation_matrix",
    "yaw_quaternion",
    "quaternion_multiply",
    "quaternion_conjugate",
    "transform_points",
    "inverse_transform_points",
]


def rotation_matrix(quaternion: FloatArray) -> FloatArray:
    """Rotation matrix of a quaternion.

    Args:
        quaternion: Shape (4,), ``[x, y, z, w]`` (PyBullet's order); normalized here.

    Returns:
        Shape (3, 3); ``R @ p_local`` is ``p_local`` rotated into the parent frame.

    Raises:
        InvalidOption: The quaternion is zero.
    """
    x, y, z, w = (float(c) for c in quaternion)  # plain floats: this runs every physics step
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if norm == 0.0:
        raise InvalidOption("quaternion: expected a non-zero quaternion, got [0, 0, 0, 0]")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def yaw_quaternion(yaw: float) -> FloatArray:
    """Quaternion of a rotation by ``yaw`` (rad) about the world z axis.

    Returns:
        Shape (4,), ``[x, y, z, w]``.
    """
    return np.array([0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)])


def quaternion_multiply(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product ``a ⊗ b`` (rotation ``b`` first, then ``a``).

    Args:
        a: Shape (4,), xyzw.
        b: Shape (4,), xyzw.

    Returns:
        Shape (4,), xyzw.
    """
    ax, ay, az, aw = (float(c) for c in a)  # plain floats: cheaper than NumPy scalars
    bx, by, bz, bw = (float(c) for c in b)
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def quaternion_conjugate(q: FloatArray) -> FloatArray:
    """Conjugate (the inverse rotation of a unit quaternion), shape (4,), xyzw."""
    return np.array([-q[0], -q[1], -q[2], q[3]], dtype=np.float64)


def transform_points(
    points: FloatArray, position: FloatArray, quaternion: FloatArray
) -> FloatArray:
    """Map points from a body frame to its parent frame: ``R p + t``.

    Args:
        points: Shape (n, 3) or (3,), body frame (m).
        position: Body origin ``t``, shape (3,), parent frame (m).
        quaternion: Body orientation, shape (4,), xyzw.

    Returns:
        The points in the parent frame, same shape as ``points``.
    """
    R = rotation_matrix(quaternion)
    return np.asarray(points, dtype=np.float64) @ R.T + np.asarray(position, dtype=np.float64)


def inverse_transform_points(
    points: FloatArray, position: FloatArray, quaternion: FloatArray
) -> FloatArray:
    """Map points from the parent frame into a body frame: ``R^T (p - t)``.

    The inverse of :func:`transform_points`, with the same arguments, except that
    ``points`` are given in the parent frame and returned in the body frame.
    """
    R = rotation_matrix(quaternion)
    return (np.asarray(points, dtype=np.float64) - np.asarray(position, dtype=np.float64)) @ R
