"""HiGHS construction shared by the math packages: quiet, single-threaded, simplex.

HiGHS prints its banner to the C-level stdout the first time a ``Highs`` object is made;
the command line prints JSON on stdout, so the first construction runs with file
descriptor 1 pointed at ``/dev/null``.
"""

from __future__ import annotations

import os
import sys

import highspy

from amp_gym.errors import SolverError

__all__ = ["new_highs", "INF", "check_status"]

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
        sys.stdout.flush()
        saved = os.dup(1)
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 1)
            h = highspy.Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(devnull)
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
