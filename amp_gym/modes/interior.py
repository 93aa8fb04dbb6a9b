"""Interior points of polyhedral cones by linear programming (HiGHS).

Two LPs serve the enumerators: the relative-interior point of ``{v : A v >= 0}`` that
Alg. 1 starts from (which rows can be strictly positive at all), and the largest-margin
point of one candidate face, which is how the brute-force oracle decides whether a sign
vector is a face. ``linprog``-style conventions are avoided: rows are passed to HiGHS as
``lower <= a · x <= upper`` directly.
"""

from __future__ import annotations

import numpy as np

from amp_gym.highs import INF, dense_lp, solve_dense
from amp_gym.tolerances import INTERIOR_MARGIN
from amp_gym.types import FloatArray

__all__ = ["relative_interior_point", "max_margin"]


def _solve(
    cost: FloatArray,
    col_lower: FloatArray,
    col_upper: FloatArray,
    rows: FloatArray,
    row_lower: FloatArray,
    row_upper: FloatArray,
    what: str,
) -> FloatArray | None:
    """Maximize ``cost · x`` s.t. bounds; return x, or None when infeasible."""
    lp = dense_lp(
        -np.asarray(cost), col_lower, col_upper, rows, row_lower, row_upper
    )  # HiGHS minimizes
    return solve_dense(lp, what)


def relative_interior_point(
    A: FloatArray, margin: float = INTERIOR_MARGIN
) -> tuple[FloatArray, np.ndarray]:
    """A point in the relative interior of the cone ``{v : A v >= 0}``.

    Solves ``max Σ_{i∈R} s_i`` s.t. ``A_i v >= s_i ‖A_i‖``, ``0 <= s <= 1``,
    ``‖v‖_∞ <= 1`` over the rows R not yet seen positive, and repeats on the rest until
    the optimum is 0: the rows never positive are the cone's implicit equalities (the
    contacts that must stay in contact). The returned point is the sum of the solutions,
    strictly positive on every other row.

    Args:
        A: Rows, shape (m, d).
        margin: ``s_i > margin`` counts as strictly positive (absolute; ``s`` is already
            relative to row norms).

    Returns:
        ``(v, positive)``: v of shape (d,), and the boolean mask, shape (m,), of rows
        with ``A_i v > 0``.
    """
    A = np.asarray(A, dtype=np.float64)
    m, d = A.shape
    norms = np.linalg.norm(A, axis=1)
    positive = np.zeros(m, dtype=bool)
    v_sum = np.zeros(d)
    remaining = norms > 0
    while np.any(remaining):
        idx = np.flatnonzero(remaining)
        n_s = idx.shape[0]
        # Variables [v (d), s (n_s)]; rows: A v - ‖A_i‖ s_i >= 0 for i in R, A v >= 0 else.
        rows = np.zeros((m, d + n_s))
        rows[:, :d] = A
        rows[idx, d + np.arange(n_s)] = -norms[idx]
        cost = np.concatenate([np.zeros(d), np.ones(n_s)])
        x = _solve(
            cost,
            np.concatenate([-np.ones(d), np.zeros(n_s)]),
            np.ones(d + n_s),
            rows,
            np.zeros(m),
            np.full(m, INF),
            "relative interior point",
        )
        if x is None:  # cannot happen: v = 0, s = 0 is feasible
            break
        s = x[d:]
        new = idx[s > margin]
        if new.size == 0:
            break
        v_sum += x[:d]
        positive[new] = True
        remaining[new] = False
    # Report positivity of the summed point itself (it is positive wherever a part was).
    return v_sum, positive


def max_margin(
    A_eq: FloatArray, A_pos: FloatArray, A_ge: FloatArray | None = None
) -> tuple[float, FloatArray]:
    """Largest margin point of a candidate face.

    Solves ``max t`` s.t. ``A_eq v = 0``, ``A_pos_i · v >= t ‖A_pos_i‖``,
    ``A_ge v >= 0``, ``‖v‖_∞ <= 1``, ``t <= 1``.

    Args:
        A_eq: Rows that must vanish, shape (m_eq, d).
        A_pos: Rows that must be strictly positive, shape (m_pos, d). With none, the
            margin is reported as 1 when the remaining system is feasible (v = 0 is).
        A_ge: Rows that must be non-negative, shape (m_ge, d), or None.

    Returns:
        ``(t, v)``: the optimal margin (``-inf`` when infeasible) and the point, shape (d,).
    """
    A_eq = np.asarray(A_eq, dtype=np.float64)
    A_pos = np.asarray(A_pos, dtype=np.float64)
    d = A_eq.shape[1] if A_eq.size else A_pos.shape[1]
    if A_ge is None:
        A_ge = np.zeros((0, d))
    if A_pos.shape[0] == 0:
        return 1.0, np.zeros(d)
    m_eq, m_pos, m_ge = A_eq.shape[0], A_pos.shape[0], A_ge.shape[0]
    rows = np.zeros((m_eq + m_pos + m_ge, d + 1))
    rows[:m_eq, :d] = A_eq
    rows[m_eq : m_eq + m_pos, :d] = A_pos
    rows[m_eq : m_eq + m_pos, d] = -np.linalg.norm(A_pos, axis=1)
    rows[m_eq + m_pos :, :d] = A_ge
    lower = np.zeros(rows.shape[0])
    upper = np.concatenate([np.zeros(m_eq), np.full(m_pos + m_ge, INF)])
    cost = np.zeros(d + 1)
    cost[d] = 1.0
    x = _solve(
        cost,
        np.concatenate([-np.ones(d), [-INF]]),
        np.ones(d + 1),
        rows,
        lower,
        upper,
        "face margin",
    )
    if x is None:
        return -np.inf, np.zeros(d)
    return float(x[d]), x[:d]
