"""Friction-cone generators and the active set an ss-mode fixes (AMP §6.2–6.3).

A contact's polyhedral friction cone is spanned by ``f_m = n + μ d_m``, ``d_m`` the 2k
sector bisectors (:func:`~amp_gym.contact.frames.generator_directions`), applied at the
contact point as wrenches ``[f, p × f]``. Every generator has unit normal component, so
the normal force of a contact is the sum of its generator weights. A soft-finger hand
contact (``torsional_friction`` γ > 0, a departure from the paper's point fingers,
docs/algorithms.md#amp-soft-finger) has 4k generators ``[f_m, p × f_m ± γ n]``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from amp_gym.contact.frames import dividing_directions, generator_directions
from amp_gym.contact.rows import wrench_rows
from amp_gym.scene import Contact, HandContact
from amp_gym.types import FloatArray

__all__ = [
    "friction_generators",
    "stacked_friction_generators",
    "hand_generator_count",
    "stacked_hand_generators",
    "active_generators",
    "generator_sign_table",
]


def friction_generators(contact: Contact, k: int, length_scale: float = 1.0) -> FloatArray:
    """Wrenches of the 2k friction generators of one contact.

    Args:
        contact: The contact (normal into the object).
        k: Number of dividing planes (planar: 1, giving ``n - μ t`` and ``n + μ t``).
        length_scale: Positions are divided by it, so the moment rows match
            :func:`~amp_gym.contact.rows.scene_rows` (1 gives physical N·m moments).

    Returns:
        Shape (2k, d): row m is ``[f_m, (p/L) × f_m]``, ``f_m = n + μ d_m``.
    """
    return stacked_friction_generators([contact], k, length_scale)


def stacked_friction_generators(
    contacts: Sequence[Contact], k: int, length_scale: float = 1.0
) -> FloatArray:
    """:func:`friction_generators` of several contacts, stacked contact-major (vectorized).

    Args:
        contacts: The contacts, all of one dimension.
        k: Number of dividing planes.
        length_scale: As in :func:`friction_generators`.

    Returns:
        Shape (n_contacts · 2k, d); rows ``2k i … 2k i + 2k - 1`` are contact i's.
    """
    if not contacts:
        return np.zeros((0, 0))
    normals = np.array([c.normal for c in contacts], dtype=np.float64)  # (n, dim)
    tangents = np.array([c.tangent for c in contacts], dtype=np.float64)
    points = np.array([c.point for c in contacts], dtype=np.float64) / length_scale
    mu = np.array([c.mu for c in contacts], dtype=np.float64)
    n, dim = normals.shape
    dirs = generator_directions(normals, tangents, k)  # (n, 2k, dim)
    forces = normals[:, None, :] + mu[:, None, None] * dirs
    forces = forces.reshape(n * 2 * k, dim)
    return wrench_rows(np.repeat(points, 2 * k, axis=0), forces)


def hand_generator_count(hand: HandContact, k: int) -> int:
    """Generators of one hand contact: 2k for a point finger, 4k for a soft finger (γ > 0)."""
    return 4 * k if hand.torsional_friction > 0.0 else 2 * k


def stacked_hand_generators(
    hands: Sequence[HandContact], k: int, length_scale: float = 1.0
) -> FloatArray:
    """Generator wrenches of hand contacts, stacked hand-major, soft fingers included.

    A point finger (``torsional_friction`` γ = 0) has its 2k friction generators
    (:func:`stacked_friction_generators`; with no soft finger the result is that array).
    A soft finger has, for each of those ``f_m`` in order, the two rows
    ``[f_m, (p/L) × f_m + (γ/L) n]`` and ``[f_m, (p/L) × f_m - (γ/L) n]``: the force of
    ``f_m`` with a torque ``±γ`` (N·m per N of normal force) about the contact normal,
    moment rows divided by ``L`` as the others are. Their cone is exactly the linearised
    soft-finger cone ``{(f, τ n) : f ∈ cone(f_m), |τ| <= γ f_n}`` (``f_n = n · f``): a
    combination ``Σ a_m (f_m, +γ) + b_m (f_m, -γ)`` has ``f_n = Σ (a_m + b_m)`` (every
    ``f_m`` has unit normal component) and ``|τ| = γ |Σ (a_m - b_m)| <= γ f_n``;
    conversely ``f = Σ c_m f_m`` with ``|τ| <= γ f_n`` is reached by
    ``a_m = c_m (1 + s) / 2``, ``b_m = c_m (1 - s) / 2``, ``s = τ / (γ f_n) ∈ [-1, 1]``.
    The normal force is still the sum of the contact's weights.

    Args:
        hands: The hand contacts, all 3D if any is a soft finger.
        k: Number of dividing planes.
        length_scale: As in :func:`friction_generators`.

    Returns:
        Shape (Σ_h :func:`hand_generator_count`, d), hand h's rows after hand h-1's.
    """
    rows = stacked_friction_generators(hands, k, length_scale)
    if not any(h.torsional_friction > 0.0 for h in hands):
        return rows
    g = 2 * k
    blocks = []
    for i, h in enumerate(hands):
        block = rows[g * i : g * (i + 1)]
        if h.torsional_friction > 0.0:
            torque = (h.torsional_friction / length_scale) * np.asarray(h.normal, np.float64)
            block = np.repeat(block, 2, axis=0)  # rows 2m and 2m + 1 are f_m
            block[0::2, 3:] += torque
            block[1::2, 3:] -= torque
        blocks.append(block)
    return np.vstack(blocks)


def generator_sign_table(k: int) -> FloatArray:
    """Signs of ``u_j · d_m`` for every generator m and dividing direction j.

    They do not depend on the contact's frame: both ``u_j`` and ``d_m`` are fixed angles
    from ``t_x``.

    Args:
        k: Number of dividing planes.

    Returns:
        Shape (2k, k), entries ±1 (never 0: bisectors avoid the dividing lines).
    """
    dim = 2 if k == 1 else 3
    n = np.eye(dim)[-1]
    t = np.eye(dim)[0]
    u = dividing_directions(n, t, k)
    dvec = generator_directions(n, t, k)
    return np.sign(dvec @ u.T)


def active_generators(ss: str, k: int) -> FloatArray:
    """Which of one contact's 2k generators an ss-mode leaves active (AMP §6.3).

    Friction opposes sliding: generator m is active iff its direction lies in the closed
    sector opposite the sliding velocity, i.e. ``sign(u_j · d_m) = -s_j`` for every row j
    whose sign ``s_j`` is not 0. Hence sticking (all ``'0'``) keeps all 2k; sliding in an
    open sector keeps the one generator of the opposite sector; sliding along a dividing
    line keeps the two generators beside the opposite ray.

    Args:
        ss: The contact's k ss-mode characters (``'0'``, ``'+'``, ``'-'``).
        k: Number of dividing planes.

    Returns:
        Boolean mask, shape (2k,).
    """
    if len(ss) != k or any(ch not in "0+-" for ch in ss):
        raise ValueError(f"ss: expected {k} characters from '0+-', got {ss!r}")
    s = np.array([{"0": 0, "+": 1, "-": -1}[ch] for ch in ss])
    table = generator_sign_table(k)
    nonzero = s != 0
    return np.all(table[:, nonzero] == -s[None, nonzero], axis=1)
