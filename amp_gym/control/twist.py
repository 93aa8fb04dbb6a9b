"""The object twist inside a contact mode closest to a desired one (a small HiGHS QP).

A contact mode ``"<cs>|<ss>"`` is the convex cone of twists ``{N_c v = 0, N_s v >= 0,
T_0 v = 0, T_+ v >= 0, T_- v <= 0}`` (AMP §6.4, Eqs. 46–49). The controller asks for the
twist in the closed cone nearest to the desired one, then moves it into the cone's
relative interior along the mode's certificate, so that executing it keeps the mode. A
mode with no strict row is the linear subspace ``V`` (its certificate is zero): the twist
is the projection ``P_V v_des``, the very twist the mode is ranked by
(:mod:`amp_gym.amp.subspace`).
"""

from __future__ import annotations

import numpy as np

from amp_gym.amp.subspace import is_subspace_mode, ranking_twists, velocity_subspace
from amp_gym.contact.rows import ContactRows
from amp_gym.errors import DegenerateGeometryError
from amp_gym.highs import INF, dense_lp, solve_dense
from amp_gym.types import FloatArray, ModeString, Twist

__all__ = ["mode_cone", "closest_twist_in_mode"]

#: Fraction of the QP twist's size by which the certificate pushes it into the open mode.
_INTERIOR_BLEND = 0.1


def mode_cone(rows: ContactRows, cs: ModeString, ss: ModeString) -> tuple[FloatArray, FloatArray]:
    """Rows of the closed velocity cone of a contact mode.

    Args:
        rows: The scene's (length-scaled) constraint rows.
        cs: cs-mode, one character per contact.
        ss: ss-mode, k characters per contacting contact.

    Returns:
        ``(A_eq, A_ge)``: shapes (m_eq, d) and (m_ge, d); the cone is
        ``{v : A_eq v = 0, A_ge v >= 0}`` in the scaled twist coordinates of ``rows``.

    Raises:
        DegenerateGeometryError: The mode strings do not fit the rows.
    """
    n, k = rows.N.shape[0], rows.k
    contacting = [i for i, c in enumerate(cs) if c == "0"]
    if len(cs) != n or any(c not in "0+" for c in cs) or len(ss) != k * len(contacting):
        raise DegenerateGeometryError(
            f"mode {cs}|{ss}: expected {n} cs characters and k={k} ss characters per contacting contact"
        )
    eq = [rows.N[i] for i in contacting]
    ge = [rows.N[i] for i, c in enumerate(cs) if c == "+"]
    for slot, (i, j) in enumerate((i, j) for i in contacting for j in range(k)):
        row, c = rows.T[i * k + j], ss[slot]
        if c == "0":
            eq.append(row)
        else:
            ge.append(row if c == "+" else -row)
    d = rows.N.shape[1]
    return np.array(eq).reshape(-1, d), np.array(ge).reshape(-1, d)


def closest_twist_in_mode(
    rows: ContactRows,
    cs: ModeString,
    ss: ModeString,
    desired: Twist,
    certificate: Twist,
) -> Twist:
    """The twist of the mode nearest to ``desired``, inside the open mode.

    Solves ``min ‖v - v_des‖²`` over the closed mode cone (point-velocity metric: angular
    parts weighted by ``L²``, so both parts are metres per second), then adds a positive
    multiple of the certificate (which lies in the open cone) so that every strict sign of
    the mode holds. For a mode without strict rows (every contact contacting and
    sticking) the cone is the subspace ``V`` and the answer is the exact projection
    ``P_V v_des`` (no QP, no certificate: it is zero), or zero when ``V`` holds no twist
    aligned with it (:func:`~amp_gym.amp.ranking_twists`).

    Args:
        rows: The scene's constraint rows (length-scaled).
        cs: cs-mode.
        ss: ss-mode.
        desired: Desired object twist, shape (d,), scene frame, physical (m/s, rad/s).
        certificate: The mode's interior point, shape (d,), physical.

    Returns:
        Twist, shape (d,), physical, realizing exactly the mode. When the desired twist
        points away from the whole cone, the scaled certificate (for a subspace mode
        whose ``V`` is orthogonal to it, zero).
    """
    desired = np.asarray(desired, dtype=np.float64)
    certificate = np.asarray(certificate, dtype=np.float64)
    L, dim = rows.length_scale, rows.dim
    to_scaled = np.ones(rows.d)
    to_scaled[dim:] = L
    v_des = desired * to_scaled  # scaled coordinates: the metric is the identity
    d = rows.d
    A_eq, A_ge = mode_cone(rows, cs, ss)
    if is_subspace_mode(cs, ss):
        # P_V v_des through the ranking's own rule: zero when V holds no aligned twist
        unit = ranking_twists(np.zeros((1, d)), [velocity_subspace(rows, cs, ss)], v_des)[0, 0]
        return rows.to_physical(unit * float(unit @ v_des))
    A = np.vstack([A_eq, A_ge])
    lower = np.zeros(A.shape[0])
    upper = np.concatenate([np.zeros(A_eq.shape[0]), np.full(A_ge.shape[0], INF)])
    lp = dense_lp(-2.0 * v_des, np.full(d, -INF), np.full(d, INF), A, lower, upper)
    v = solve_dense(lp, f"closest twist in mode {cs}|{ss}", hessian_diag=np.full(d, 2.0))
    c = certificate * to_scaled
    c_norm = float(np.linalg.norm(c))
    if v is None or c_norm == 0.0:
        return certificate.copy()
    size = float(np.linalg.norm(v))
    if size <= _INTERIOR_BLEND * float(np.linalg.norm(v_des)):
        # the desired twist points (almost) away from the mode: follow the certificate
        v = c * (float(np.linalg.norm(v_des)) / c_norm)
    else:
        v = v + _INTERIOR_BLEND * size * c / c_norm
    return rows.to_physical(v)
