"""Tangent frames and dividing directions of a contact (DESIGN.md, "Frames and velocities")."""

from __future__ import annotations

import numpy as np

from amp_gym.types import FloatArray

__all__ = ["dividing_directions", "generator_directions"]


def dividing_directions(normal: FloatArray, tangent: FloatArray, k: int) -> FloatArray:
    """Directions ``u_j`` whose velocity components define the ss-mode signs.

    ``u_j = cos(jπ/k) t_x + sin(jπ/k) t_y`` with ``t_y = n × t_x``, ``j = 0 … k-1``; the
    ss-mode character of row j is the sign of ``u_j · (contact velocity)``.

    Args:
        normal: Unit normal, shape (dim,) or (n, dim) for n contacts, into the object.
        tangent: Unit tangent ``t_x``, the shape of ``normal``, orthogonal to it.
        k: Number of dividing planes (planar: must be 1).

    Returns:
        Shape (k, dim), or (n, k, dim) for stacked input: unit rows, scene frame (each
        contact's rows the same, bit for bit, stacked or alone).
    """
    normal = np.asarray(normal, dtype=np.float64)
    tangent = np.asarray(tangent, dtype=np.float64)
    if normal.shape[-1] == 2:
        if k != 1:
            raise ValueError(f"k: a planar contact has one tangent row (k = 1), got {k}")
        return tangent[..., None, :].copy()
    t_y = np.cross(normal, tangent)[..., None, :]  # row by row equal to np.cross of each
    angles = np.arange(k) * np.pi / k
    return np.cos(angles)[:, None] * tangent[..., None, :] + np.sin(angles)[:, None] * t_y


def generator_directions(normal: FloatArray, tangent: FloatArray, k: int) -> FloatArray:
    """Tangent directions ``d_m`` of the 2k friction generators: the sector bisectors.

    The k dividing lines (``u_j · x = 0``) cut the tangent plane into 2k sectors of angle
    ``π/k``. The line of ``u_j`` is at angle ``jπ/k + π/2`` from ``t_x``, so the bisectors
    are at ``θ_m = π/2 + π/(2k) + mπ/k``, ``m = 0 … 2k-1`` (increasing angle). No bisector
    lies on a dividing line, so ``sign(u_j · d_m)`` is never 0.

    Args:
        normal: Unit normal, shape (dim,) or (n, dim) for n contacts, into the object.
        tangent: Unit tangent ``t_x``, the shape of ``normal``.
        k: Number of dividing planes (planar: must be 1, giving ``d = -t, +t``).

    Returns:
        Shape (2k, dim), or (n, 2k, dim) for stacked input: unit rows, scene frame.
    """
    theta = np.pi / 2 + np.pi / (2 * k) + np.arange(2 * k) * np.pi / k
    normal = np.asarray(normal, dtype=np.float64)
    tangent = np.asarray(tangent, dtype=np.float64)
    t_x = tangent[..., None, :]  # (..., 1, dim)
    if normal.shape[-1] == 2:
        if k != 1:
            raise ValueError(f"k: a planar contact has one tangent row (k = 1), got {k}")
        return np.round(np.cos(theta))[:, None] * t_x
    t_y = np.cross(normal, tangent)[..., None, :]
    return np.cos(theta)[:, None] * t_x + np.sin(theta)[:, None] * t_y
