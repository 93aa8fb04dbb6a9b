"""Contact modes whose velocity set is a linear subspace, and the twist they are ranked by.

A contact mode with no strict row (every environment contact contacting and sticking) is
the linear subspace ``V = Null([N; T])``; its certificate is the zero twist even when ``V``
holds motions, so it is ranked, for each desired twist ``d``, by ``P_V d`` in the scaled
coordinates ``[v, L w]`` (0 when ``V = {0}``) (docs/algorithms.md#amp-subspace).

- Departure: a subspace mode is ranked by the projection ``P_V d``, not by its zero certificate (docs/algorithms.md#amp-subspace).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from amp_gym.contact.rows import ContactRows
from amp_gym.errors import DegenerateGeometryError
from amp_gym.modes import null_space
from amp_gym.tolerances import RANK_TOL, SUBSPACE_ALIGN_TOL, ZERO_ROW_TOL
from amp_gym.types import FloatArray, ModeString

__all__ = ["is_subspace_mode", "velocity_subspace", "ranking_twists"]


def is_subspace_mode(cs: ModeString, ss: ModeString) -> bool:
    """Whether a mode has no strict velocity row: every contact contacting and sticking.

    Args:
        cs: cs-mode, one ``'0'``/``'+'`` per environment contact.
        ss: ss-mode, k characters per contacting contact.
    """
    return "+" not in cs and set(ss) <= {"0"}


def velocity_subspace(rows: ContactRows, cs: ModeString, ss: ModeString) -> FloatArray:
    """Orthonormal basis of the velocity set of a mode without strict rows.

    The set is ``V = Null([N; T])`` over every environment contact. Rows are scaled to unit
    length first and singular values ``<= RANK_TOL`` count as zero: the rule by which the
    lattices decide a face's rank (:mod:`amp_gym.tolerances`).

    Args:
        rows: The scene's length-scaled constraint rows.
        cs: cs-mode (all ``'0'``).
        ss: ss-mode (all ``'0'``).

    Returns:
        Shape (d, r), orthonormal columns, scaled coordinates ``[v, L w]``; r = 0 when the
        mode is stuck (``V = {0}``).

    Raises:
        DegenerateGeometryError: The mode has a strict row, or its strings do not fit the
            rows.
    """
    n, k = rows.N.shape[0], rows.k
    if not is_subspace_mode(cs, ss) or len(cs) != n or len(ss) != k * n:
        raise DegenerateGeometryError(
            f"mode {cs}|{ss}: not a mode of {n} contacts (k={k}) with every contact "
            "contacting and sticking"
        )
    A = np.vstack([rows.N, rows.T])
    norms = np.linalg.norm(A, axis=1)
    keep = norms > ZERO_ROW_TOL * max(float(norms.max(initial=0.0)), 1.0)
    return null_space(A[keep] / norms[keep, None], RANK_TOL, absolute=True)


def ranking_twists(
    certificates: FloatArray,
    subspaces: Sequence[FloatArray | None],
    desired: FloatArray,
) -> FloatArray:
    """The unit twist each primitive is ranked by, for each desired twist.

    A mode with strict rows is ranked by its unit certificate (AMP §7), whatever the
    desired twist; a subspace mode by ``P_V d / ‖P_V d‖``, the twist of its velocity set
    best aligned with ``d`` (zero when ``‖P_V d‖ <= SUBSPACE_ALIGN_TOL ‖d‖``).

    Args:
        certificates: Certificates, shape (n, d), scaled coordinates ``[v, L w]``.
        subspaces: Per primitive, the basis of :func:`velocity_subspace` (shape (d, r),
            scaled) for a subspace mode, None for a mode with strict rows.
        desired: Desired twists, shape (m, d), scaled coordinates.

    Returns:
        Shape (n, m, d): unit twists (rows of zeros where a primitive has none), scaled;
        a read-only view of the unit certificates when no primitive is a subspace mode.
    """
    D = np.atleast_2d(np.asarray(desired, dtype=np.float64))
    C = np.asarray(certificates, dtype=np.float64).reshape(len(subspaces), D.shape[1])
    norms = np.sqrt(np.einsum("ij,ij->i", C, C))[:, None]
    unit = np.divide(C, norms, out=np.zeros_like(C), where=norms > 0.0)
    out = np.broadcast_to(unit[:, None, :], (C.shape[0], D.shape[0], C.shape[1]))
    if all(basis is None for basis in subspaces):
        return out
    out = out.copy()
    sizes = np.linalg.norm(D, axis=1, keepdims=True)  # (m, 1)
    for i, basis in enumerate(subspaces):
        if basis is None:
            continue
        P = (D @ basis) @ basis.T  # (m, d): projections onto V
        p_norms = np.linalg.norm(P, axis=1, keepdims=True)
        aligned = (p_norms > SUBSPACE_ALIGN_TOL * sizes) & (p_norms > 0.0)
        out[i] = np.divide(P, p_norms, out=np.zeros_like(P), where=aligned)
    return out
