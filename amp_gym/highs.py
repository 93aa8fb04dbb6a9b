"""HiGHS construction shared by the math packages: quiet, single-threaded, simplex.

HiGHS prints its banner to the C-level stdout the first time a ``Highs`` object is made;
the command line prints JSON on stdout, so the first construction runs silenced
(:mod:`amp_gym.quiet`).
"""

from __future__ import annotations

import highspy
import numpy as np

from amp_gym.errors import SolverError
from amp_gym.quiet import c_output_silenced
from amp_gym.types import FloatArray

__all__ = ["new_highs", "INF", "check_status", "dense_lp", "solve_dense"]

INF = highspy.kHighsInf
_banner_done = False


def new_highs(*, simplex: bool = True) -> highspy.Highs:
    """Return a silent ``Highs`` instance set up for tiny repeated LPs.

    Args:
        simplex: Use the simplex solver with presolve off (the only hot-startable set-up);
            otherwise leave HiGHS' defaults.

    Returns:
        A fresh ``highspy.Highs`` with ``output_flag=False`` and ``threads=1``.
    """
    global _banner_done
    if not _banner_done:
        with c_output_silenced():
            h = highspy.Highs()
        _banner_done = True
    else:
        h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("threads", 1)
    if simplex:
        h.setOptionValue("solver", "simplex")
        h.setOptionValue("presolve", "off")
    return h


def check_status(h: highspy.Highs, what: str) -> bool:
    """Map a solved model's status to feasible (True) / infeasible (False).

    Args:
        h: A ``Highs`` instance after ``run()``.
        what: What was solved, for the error message.

    Returns:
        True when optimal (or unbounded: the constraints are satisfiable), False when
        HiGHS proved the problem infeasible.

    Raises:
        SolverError: For any other model status, named in the message.
    """
    status = h.getModelStatus()
    if status == highspy.HighsModelStatus.kOptimal:
        return True
    if status == highspy.HighsModelStatus.kInfeasible:
        return False
    if status == highspy.HighsModelStatus.kUnbounded:
        return True
    raise SolverError(f"{what}: HiGHS returned model status {h.modelStatusToString(status)!r}")


def dense_lp(
    cost: FloatArray,
    col_lower: FloatArray,
    col_upper: FloatArray,
    A: FloatArray,
    row_lower: FloatArray,
    row_upper: FloatArray,
) -> highspy.HighsLp:
    """A ``HighsLp`` for ``min cost · x`` s.t. ``row_lower <= A x <= row_upper`` and bounds.

    Args:
        cost: Shape (n_col,).
        col_lower: Shape (n_col,); ``-INF`` for none.
        col_upper: Shape (n_col,); ``INF`` for none.
        A: Dense constraint matrix, shape (n_row, n_col) (stored row-wise).
        row_lower: Shape (n_row,).
        row_upper: Shape (n_row,).

    Returns:
        The model, ready for ``passModel``.
    """
    A = np.asarray(A, dtype=np.float64)
    n_row, n_col = A.shape
    lp = highspy.HighsLp()
    lp.num_col_ = n_col
    lp.num_row_ = n_row
    lp.col_cost_ = np.asarray(cost, dtype=np.float64)
    lp.col_lower_ = np.asarray(col_lower, dtype=np.float64)
    lp.col_upper_ = np.asarray(col_upper, dtype=np.float64)
    lp.row_lower_ = np.asarray(row_lower, dtype=np.float64)
    lp.row_upper_ = np.asarray(row_upper, dtype=np.float64)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kRowwise
    lp.a_matrix_.num_col_ = n_col
    lp.a_matrix_.num_row_ = n_row
    lp.a_matrix_.start_ = np.arange(0, n_row * n_col + 1, max(n_col, 1), dtype=np.int32)[
        : n_row + 1
    ]
    lp.a_matrix_.index_ = np.tile(np.arange(n_col, dtype=np.int32), n_row)
    lp.a_matrix_.value_ = A.reshape(-1)
    return lp


def solve_dense(
    lp: highspy.HighsLp, what: str, hessian_diag: FloatArray | None = None
) -> FloatArray | None:
    """Solve a model from :func:`dense_lp` (a QP when ``hessian_diag`` is given).

    Args:
        lp: The model.
        what: What is solved, for error messages.
        hessian_diag: Diagonal of Q in ``min ½ xᵀQx + cost · x``, shape (n_col,), or None.

    Returns:
        The optimal x, shape (n_col,), or None when infeasible.

    Raises:
        SolverError: Any status other than optimal, unbounded or infeasible.
    """
    try:
        return _solve_once(lp, what, hessian_diag, simplex=hessian_diag is None)
    except SolverError:
        # A non-conclusive status (e.g. 'Unknown' on a nearly degenerate LP): once more
        # with HiGHS' defaults (presolve on, its own choice of solver) before giving up.
        return _solve_once(lp, what, hessian_diag, simplex=False)


def _solve_once(
    lp: highspy.HighsLp, what: str, hessian_diag: FloatArray | None, simplex: bool
) -> FloatArray | None:
    h = new_highs(simplex=simplex)
    h.passModel(lp)
    if hessian_diag is not None:
        n = int(lp.num_col_)
        hess = highspy.HighsHessian()
        hess.dim_ = n
        hess.format_ = highspy.HessianFormat.kTriangular
        hess.start_ = np.arange(n + 1, dtype=np.int32)
        hess.index_ = np.arange(n, dtype=np.int32)
        hess.value_ = np.asarray(hessian_diag, dtype=np.float64)
        h.passHessian(hess)
    h.run()
    if not check_status(h, what):
        return None
    return np.asarray(h.getSolution().col_value, dtype=np.float64)
