"""Velocity-constraint rows: normal rows ``N`` and tangent rows ``T`` (AMP §3.1, §3.4).

Non-penetration is ``N v >= 0``; the ss-mode signs are the signs of ``T v``. Rows are
built from contact points and frames (rigid object against a fixed world) or, for
multi-body systems, from Jacobians (``N_i = n_i^T J_i``).
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from amp_gym.contact.frames import dividing_directions
from amp_gym.errors import DegenerateGeometryError
from amp_gym.scene import Contact, Scene
from amp_gym.types import FloatArray

__all__ = [
    "ContactRows",
    "normal_rows",
    "tangent_rows",
    "wrench_rows",
    "jacobian_rows",
    "scene_rows",
]


def wrench_rows(points: FloatArray, directions: FloatArray) -> FloatArray:
    """Rows ``[u, p × u]`` of unit directions ``u`` applied at points ``p``.

    ``[u, p × u] · v`` is the velocity along ``u`` of the object point at ``p`` for the
    twist ``v``; the same row is the wrench of a unit force ``u`` at ``p``.

    Args:
        points: Shape (n, dim), scene frame (m).
        directions: Shape (n, dim), scene frame.

    Returns:
        Shape (n, d) with d = 3 (planar: ``[ux, uy, px*uy - py*ux]``) or 6.
    """
    points = np.asarray(points, dtype=np.float64)
    directions = np.asarray(directions, dtype=np.float64)
    if points.shape != directions.shape or points.ndim != 2 or points.shape[1] not in (2, 3):
        raise DegenerateGeometryError(
            f"points, directions: expected equal shapes (n, 2) or (n, 3), "
            f"got {points.shape} and {directions.shape}"
        )
    if points.shape[1] == 2:
        moment = points[:, 0] * directions[:, 1] - points[:, 1] * directions[:, 0]
        return np.column_stack([directions, moment])
    return np.hstack([directions, np.cross(points, directions)])


def normal_rows(contacts: Sequence[Contact]) -> FloatArray:
    """Normal rows ``N_i = [n_i, p_i × n_i]`` (planar ``[nx, ny, px*ny - py*nx]``).

    Args:
        contacts: Contacts of one scene (all of one dimension).

    Returns:
        Shape (n_contacts, d), scene frame; ``N v >= 0`` is non-penetration.
    """
    if not contacts:
        return np.zeros((0, 0))
    return wrench_rows(
        np.array([c.point for c in contacts]), np.array([c.normal for c in contacts])
    )


def tangent_rows(contacts: Sequence[Contact], k: int) -> FloatArray:
    """Tangent rows ``T_ij = [u_j, p_i × u_j]`` (DESIGN.md), contact-major.

    Args:
        contacts: Contacts of one scene.
        k: Number of dividing planes (planar: 1).

    Returns:
        Shape (n_contacts * k, d); row ``i * k + j`` is contact i's direction ``u_j``.
    """
    if not contacts:
        return np.zeros((0, 0))
    return _tangent_rows(
        np.array([c.point for c in contacts]),
        np.array([c.normal for c in contacts]),
        np.array([c.tangent for c in contacts]),
        k,
    )


def jacobian_rows(directions: FloatArray, jacobians: FloatArray) -> FloatArray:
    """Rows ``u_i^T J_i`` for general systems (``N = n^T J``, ``T = D^T J``).

    Args:
        directions: Shape (n, m): one direction per row in the contact's twist space
            (e.g. m = 6 and ``[0, 0, 1, 0, 0, 0]`` for a normal in contact-frame twists).
        jacobians: Shape (n, m, d): the Jacobian of each row's contact, from generalized
            velocities (d) to contact twists (m).

    Returns:
        Shape (n, d).
    """
    directions = np.asarray(directions, dtype=np.float64)
    jacobians = np.asarray(jacobians, dtype=np.float64)
    if directions.ndim != 2 or jacobians.ndim != 3 or jacobians.shape[:2] != directions.shape:
        raise DegenerateGeometryError(
            f"jacobians: shape {jacobians.shape}, expected (n, m, d) with (n, m) = "
            f"directions.shape {directions.shape}"
        )
    return np.einsum("nm,nmd->nd", directions, jacobians)


@dataclass(frozen=True, eq=False)
class ContactRows:
    """The velocity constraints of a scene in length-scaled coordinates.

    Positions are divided by the scene's length scale ``L`` before the rows are formed,
    so ``[n, (p/L) × n]`` is unitless; a scaled twist ``v' = [v, L w]`` gives the same
    row values as the physical twist ``v = [v, w]`` does on the unscaled rows.

    Attributes:
        N: Normal rows, shape (n_contacts, d), scaled.
        T: Tangent rows, shape (n_contacts * k, d), scaled, contact-major.
        k: Tangent rows per contact.
        length_scale: ``L`` (m).
        dim: 2 or 3.
    """

    N: FloatArray
    T: FloatArray
    k: int
    length_scale: float
    dim: int

    @property
    def d(self) -> int:
        """Twist dimension (3 or 6)."""
        return 3 if self.dim == 2 else 6

    def to_physical(self, v_scaled: FloatArray) -> FloatArray:
        """Convert scaled twists ``[v, L w]`` to physical ones ``[v, w]`` (m/s, rad/s).

        Args:
            v_scaled: Shape (..., d).

        Returns:
            Shape (..., d).
        """
        v = np.array(v_scaled, dtype=np.float64, copy=True)
        v[..., self.dim :] /= self.length_scale
        return v


def scene_rows(scene: Scene) -> ContactRows:
    """Build the length-scaled ``N`` and ``T`` of a scene's environment contacts.

    Args:
        scene: The scene.

    Returns:
        Its :class:`ContactRows`; with no contacts, ``N`` and ``T`` have shape (0, d).
    """
    cached = _SCENE_ROWS.get(scene)
    if cached is not None:
        return cached
    L = scene.length_scale
    d = scene.d
    if not scene.contacts:
        rows = ContactRows(np.zeros((0, d)), np.zeros((0, d)), scene.k, L, scene.dim)
    else:
        points = np.array([c.point for c in scene.contacts]) / L
        normals = np.array([c.normal for c in scene.contacts])
        tangents = np.array([c.tangent for c in scene.contacts])
        rows = ContactRows(
            wrench_rows(points, normals),
            _tangent_rows(points, normals, tangents, scene.k),
            scene.k,
            L,
            scene.dim,
        )
    for array in (rows.N, rows.T):
        array.setflags(write=False)
    _SCENE_ROWS[scene] = rows
    return rows


#: scene_rows per scene (a scene is not changed after creation; the rows are read-only).
_SCENE_ROWS: weakref.WeakKeyDictionary[Scene, ContactRows] = weakref.WeakKeyDictionary()


def _tangent_rows(
    points: FloatArray, normals: FloatArray, tangents: FloatArray, k: int
) -> FloatArray:
    """:func:`tangent_rows` of contacts given as arrays of shape (n, dim), all at once."""
    dirs = dividing_directions(normals, tangents, k)  # (n, k, dim)
    return wrench_rows(np.repeat(points, k, axis=0), dirs.reshape(-1, points.shape[1]))
