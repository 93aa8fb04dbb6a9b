"""Interior points of polyhedral cones by linear programming (HiGHS), and the existence rule.

Two LPs serve the enumerators: the relative-interior point of ``{v : A v >= 0}`` and the
largest-margin point of one candidate face (:func:`max_margin`, zero rows eliminated exactly
in their numerical null space). The existence rule, one for every enumerator: a sign vector
is a face when its largest margin exceeds ``INTERIOR_MARGIN`` and its largest-margin twist
reads exactly that sign vector; :func:`certify_faces` and :func:`realizing_point` apply it
(docs/algorithms.md#modes-interior).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, cast, overload

import numpy as np

from amp_gym.errors import SolverError
from amp_gym.highs import INF, check_status, dense_lp, new_highs, solve_dense
from amp_gym.modes.preprocess import null_space, restrict_rows, unit_rows
from amp_gym.modes.signs import row_norms, sign_array, sign_matrix
from amp_gym.tolerances import INTERIOR_MARGIN, RANK_TOL
from amp_gym.types import FloatArray

__all__ = [
    "relative_interior_point",
    "positive_alone",
    "max_margin",
    "realizing_point",
    "certify_faces",
    "certify_faces_many",
]


def _solve(
    cost: FloatArray,
    col_lower: FloatArray,
    col_upper: FloatArray,
    rows: FloatArray,
    row_lower: FloatArray,
    row_upper: FloatArray,
    what: str,
) -> FloatArray | None:
    """Maximize ``cost · x`` s.t. bounds; return x, or None when infeasible.

    HiGHS' dual simplex without presolve (the set-up of :func:`~amp_gym.highs.solve_dense`)
    can stop with status "unknown" on a degenerate margin LP of a near-degenerate scene;
    the same LP is then solved once more with presolve on before the error stands.
    """
    lp = dense_lp(
        -np.asarray(cost), col_lower, col_upper, rows, row_lower, row_upper
    )  # HiGHS minimizes
    try:
        return solve_dense(lp, what)
    except SolverError:
        h = new_highs(simplex=True)
        h.setOptionValue("presolve", "on")
        h.passModel(lp)
        h.run()
        if not check_status(h, what):
            return None
        return np.asarray(h.getSolution().col_value, dtype=np.float64)


@overload
def relative_interior_point(
    A: FloatArray, margin: float = ..., *, return_bound: Literal[False] = ...
) -> tuple[FloatArray, np.ndarray]: ...


@overload
def relative_interior_point(
    A: FloatArray, margin: float = ..., *, return_bound: Literal[True]
) -> tuple[FloatArray, np.ndarray, float]: ...


def relative_interior_point(
    A: FloatArray, margin: float = INTERIOR_MARGIN, *, return_bound: bool = False
) -> tuple[FloatArray, np.ndarray] | tuple[FloatArray, np.ndarray, float]:
    """A point in the relative interior of the cone ``{v : A v >= 0}``.

    Solves ``max Σ_{i∈R} s_i`` s.t. ``A_i v >= s_i ‖A_i‖``, ``0 <= s <= 1``,
    ``‖v‖_∞ <= 1`` over the rows R not yet seen positive, and repeats on the rest until
    the optimum is 0: the rows never positive are the cone's implicit equalities (the
    contacts that must stay in contact). The returned point is the sum of the solutions,
    strictly positive on every other row. On a sliver cone (rows that are negatives of
    each other up to a few ``INTERIOR_MARGIN``) HiGHS can end the joint LP with a
    non-conclusive status under every set-up; then each remaining row gets its own LP
    ``max s_i``, which decides the same question one row at a time. No LP is needed when
    the least-squares solution of ``Â v = 1`` (Â the unit rows) already has every non-zero
    row positive with a margin above ``margin`` (the cone is full-dimensional, the common
    case): it is returned.

    Args:
        A: Rows, shape (m, d).
        margin: ``s_i > margin`` counts as strictly positive (absolute; ``s`` is already
            relative to row norms).
        return_bound: Also return a bound on the margin that any row reported not
            positive can reach on its own (the last joint LP's optimum, which bounds each
            of its rows' ``s``; 0 when every row is positive). At most ``margin`` means
            the joint LPs decided each of those rows as its own LP would
            (:func:`positive_alone`).

    Returns:
        ``(v, positive)``: v of shape (d,), and the boolean mask, shape (m,), of rows
        with ``A_i v > 0``.
    """
    A = np.asarray(A, dtype=np.float64)
    m, d = A.shape
    norms = row_norms(A)
    remaining = norms > 0
    if np.any(remaining):  # the cheap certificate of a full-dimensional cone
        U = A[remaining] / norms[remaining, None]
        v0 = cast(FloatArray, np.linalg.lstsq(U, np.ones(U.shape[0]), rcond=None)[0])
        size = float(np.max(np.abs(v0)))
        if size > 0.0 and np.all(U @ v0 > margin * size):
            return (
                (v0 / size, remaining.copy(), 0.0)
                if return_bound
                else (v0 / size, remaining.copy())
            )
    positive = np.zeros(m, dtype=bool)
    v_sum = np.zeros(d)
    bound = 0.0
    while np.any(remaining):
        idx = np.flatnonzero(remaining)
        n_s = idx.shape[0]
        # Variables [v (d), s (n_s)]; rows: A v - ‖A_i‖ s_i >= 0 for i in R, A v >= 0 else.
        rows = np.zeros((m, d + n_s))
        rows[:, :d] = A
        rows[idx, d + np.arange(n_s)] = -norms[idx]
        bounds = (np.concatenate([-np.ones(d), np.zeros(n_s)]), np.ones(d + n_s))
        row_bounds = (np.zeros(m), np.full(m, INF))
        try:
            cost = np.concatenate([np.zeros(d), np.ones(n_s)])
            points = [_solve(cost, *bounds, rows, *row_bounds, "relative interior point")]
        except SolverError:  # one LP per row (see above)
            points = [
                _solve(
                    np.eye(d + n_s)[d + j], *bounds, rows, *row_bounds, "relative interior point"
                )
                for j in range(n_s)
            ]
        new = np.zeros(0, dtype=np.int64)
        # joint: s_j <= the sum for every row; one LP per row: each row's own optimum
        bound = max((float(np.sum(x[d:])) for x in points if x is not None), default=0.0)
        if len(points) > 1:
            bound = max((float(np.max(x[d:])) for x in points if x is not None), default=0.0)
        for x in points:
            if x is None:  # cannot happen: v = 0, s = 0 is feasible
                continue
            gained = idx[(x[d:] > margin) & remaining[idx]]
            if gained.size:
                v_sum += x[:d]
                positive[gained] = True
                remaining[gained] = False
                new = np.concatenate([new, gained])
        if new.size == 0:
            break
    # Report positivity of the summed point itself (it is positive wherever a part was).
    if not np.any(remaining):
        bound = 0.0
    return (v_sum, positive, bound) if return_bound else (v_sum, positive)


def positive_alone(
    A: FloatArray, rows: Sequence[int] | np.ndarray, margin: float = INTERIOR_MARGIN
) -> np.ndarray:
    """Which of the given rows can be positive on ``{v : A v >= 0}`` by more than ``margin``.

    Each row on its own: ``max s_i`` s.t. ``A_i v >= s_i ‖A_i‖``, ``A v >= 0``,
    ``‖v‖_∞ <= 1``, ``0 <= s_i <= 1``. One LP maximizing the *sum* of the rows' ``s``
    comes first: every row's own optimum is at most that sum's, so an optimum at most
    ``margin`` decides every row at once (the common case, exact input); only otherwise
    does each row get its own LP. A row whose LP HiGHS cannot decide (a sliver cone)
    counts as not positive.

    Args:
        A: Rows, shape (m, d).
        rows: Indices of the rows to decide.
        margin: The margin (relative to row norms, as in :func:`relative_interior_point`).

    Returns:
        Boolean mask, shape (len(rows),).
    """
    A = np.asarray(A, dtype=np.float64)
    idx = np.asarray(rows, dtype=np.int64).reshape(-1)
    m, d = A.shape
    norms = row_norms(A)
    out = np.zeros(idx.shape[0], dtype=bool)
    idx_ok = np.flatnonzero(norms[idx] > 0)
    if idx_ok.size == 0:
        return out

    def best(which: np.ndarray) -> float | None:
        rows_lp = np.zeros((m, d + which.size))
        rows_lp[:, :d] = A
        rows_lp[idx[which], d + np.arange(which.size)] = -norms[idx[which]]
        cost = np.concatenate([np.zeros(d), np.ones(which.size)])
        try:
            x = _solve(
                cost,
                np.concatenate([-np.ones(d), np.zeros(which.size)]),
                np.ones(d + which.size),
                rows_lp,
                np.zeros(m),
                np.full(m, INF),
                "row margin",
            )
        except SolverError:
            return None
        return None if x is None else float(np.sum(x[d:]))

    total = best(idx_ok) if idx_ok.size > 1 else None
    if total is not None and total <= margin:
        return out
    for j in idx_ok:
        t = best(np.array([j]))
        out[j] = t is not None and t > margin
    return out


def max_margin(
    A_eq: FloatArray,
    A_pos: FloatArray,
    A_ge: FloatArray | None = None,
    space: FloatArray | None = None,
    ge_slack: float = 0.0,
) -> tuple[float, FloatArray]:
    """Largest margin point of a candidate face.

    Solves ``max t`` s.t. ``A_eq v = 0``, ``A_pos_i · v >= t ‖A_pos_i‖``,
    ``A_ge v >= 0``, ``‖v‖_∞ <= 1``, ``t <= 1`` (and ``v ∈ space``). The equalities are
    eliminated exactly: ``v = W x`` with W an orthonormal basis of the numerical null
    space (:func:`~amp_gym.modes.preprocess.null_space`, singular values ``<= RANK_TOL``)
    of the rows of ``A_eq`` restricted to ``space`` and scaled to unit length, so that
    this null space has the dimension :func:`~amp_gym.modes.preprocess.face_dims` gives
    the face. A row that vanishes on a subspace (its restriction
    ``<= RANK_TOL`` times its own norm, :func:`~amp_gym.modes.preprocess.restrict_rows`)
    is zero there: an equality is then void, a strict row caps the margin at 0, a
    non-negative row is void.

    Args:
        A_eq: Rows that must vanish, shape (m_eq, d).
        A_pos: Rows that must be strictly positive, shape (m_pos, d). With none, the
            margin is reported as 1 when the remaining system is feasible (v = 0 is).
        A_ge: Rows that must be non-negative, shape (m_ge, d), or None.
        space: Orthonormal basis, shape (d, d0), of a subspace v is confined to: the
            first stage of the elimination, rows that vanish on every face of a lattice
            (``Null(N_c)`` for an ss lattice). None for ``R^d``.
        ge_slack: The non-negative rows may be negative by this times their norm
            (``A_ge_i · v >= -ge_slack ‖A_ge_i‖``; absolute, v is bounded by 1).

    Returns:
        ``(t, v)``: the optimal margin (``-inf`` when infeasible) and the point, shape (d,).
    """
    A_eq = np.asarray(A_eq, dtype=np.float64)
    A_pos = np.asarray(A_pos, dtype=np.float64)
    d = A_pos.shape[1] if A_pos.ndim == 2 else A_eq.shape[1]
    A_eq = A_eq.reshape(-1, d)
    A_pos = A_pos.reshape(-1, d)
    A_ge = np.zeros((0, d)) if A_ge is None else np.asarray(A_ge, dtype=np.float64)
    if A_pos.shape[0] == 0:
        return 1.0, np.zeros(d)
    norms = np.linalg.norm(A_pos, axis=1)
    ge_norms = np.linalg.norm(A_ge, axis=1)
    E = unit_rows(restrict_rows(A_eq, space))
    if space is None and not np.any(E):
        return _margin_lp(A_pos, norms, A_ge, np.eye(d), False, ge_slack * ge_norms)
    W = np.eye(d) if space is None else space
    if np.any(E):
        W = W @ null_space(E, absolute=True)  # (d, d0); unit rows, as face_dims
    P = A_pos @ W
    if W.shape[1] == 0 or np.any(np.linalg.norm(P, axis=1) <= RANK_TOL * norms):
        return 0.0, np.zeros(d)  # a strict row vanishes on the face's span
    G = A_ge @ W
    ge = np.linalg.norm(G, axis=1) > RANK_TOL * ge_norms
    return _margin_lp(P, norms, G[ge], W, True, ge_slack * ge_norms[ge])


def _margin_lp(
    P: FloatArray,
    norms: FloatArray,
    G: FloatArray,
    W: FloatArray,
    box_rows: bool,
    ge_lower: FloatArray,
) -> tuple[float, FloatArray]:
    """``max t`` s.t. ``P x >= t norms``, ``G x >= -ge_lower``, ``‖W x‖_∞ <= 1``, ``t <= 1``.

    Args:
        P: Strict rows in x-coordinates, shape (m_pos, d0).
        norms: Norms of the strict rows in v-coordinates, shape (m_pos,).
        G: Non-negative rows in x-coordinates, shape (m_ge, d0).
        W: Map x -> v, shape (d, d0).
        box_rows: Whether ``‖W x‖_∞ <= 1`` needs rows (False when W is the identity:
            column bounds then).
        ge_lower: Slack of the non-negative rows, shape (m_ge,).

    Returns:
        ``(t, v)`` with ``v = W x``; ``-inf`` and 0 when infeasible.
    """
    d, d0 = W.shape
    m_pos, m_ge = P.shape[0], G.shape[0]
    n_box = d if box_rows else 0
    rows = np.zeros((n_box + m_pos + m_ge, d0 + 1))
    if box_rows:
        rows[:n_box, :d0] = W
    rows[n_box : n_box + m_pos, :d0] = P
    rows[n_box : n_box + m_pos, d0] = -norms
    rows[n_box + m_pos :, :d0] = G
    lower = np.concatenate([-np.ones(n_box), np.zeros(m_pos), -ge_lower])
    upper = np.concatenate([np.ones(n_box), np.full(m_pos + m_ge, INF)])
    cost = np.zeros(d0 + 1)
    cost[d0] = 1.0
    bound = INF if box_rows else 1.0  # ‖v‖_∞ <= 1 as column bounds when v = x
    x = _solve(
        cost,
        np.concatenate([np.full(d0, -bound), [-INF]]),
        np.concatenate([np.full(d0, bound), [1.0]]),
        rows,
        lower,
        upper,
        "face margin",
    )
    if x is None:
        return -np.inf, np.zeros(d)
    return float(x[d0]), W @ x[:d0]


def realizing_point(
    A_eq: FloatArray,
    A_pos: FloatArray,
    margin: float = INTERIOR_MARGIN,
    space: FloatArray | None = None,
    A_fixed: FloatArray | None = None,
) -> FloatArray | None:
    """The existence rule by LP: the largest-margin twist of a face, or None if there is none.

    Args:
        A_eq: The face's zero rows, shape (m_eq, d).
        A_pos: Its non-zero rows, each multiplied by its sign, shape (m_pos, d).
        margin: The threshold (default :data:`~amp_gym.tolerances.INTERIOR_MARGIN`).
        space: Basis of the subspace the faces live in, as for :func:`max_margin`.
        A_fixed: Rows that vanish on ``space`` (whose null space it is), shape (m0, d),
            or None; the twist must read 0 on them too.

    Returns:
        The twist of :func:`max_margin`, shape (d,), when its margin exceeds ``margin``
        and it reads 0 on ``A_eq`` (and ``A_fixed``) and ``+`` on ``A_pos`` (the sign
        function); else None.
    """
    t, v = max_margin(A_eq, A_pos, space=space)
    if t <= margin:
        return None
    if np.any(sign_array(A_eq, v) != 0) or np.any(sign_array(A_pos, v) != 1):
        return None
    if A_fixed is not None and np.any(sign_array(A_fixed, v) != 0):
        return None
    return v


def certify_faces(
    A: FloatArray,
    signs: np.ndarray,
    points: FloatArray,
    A_zero: FloatArray | None = None,
    margin: float = INTERIOR_MARGIN,
    space: FloatArray | None = None,
) -> tuple[np.ndarray, FloatArray]:
    """The existence rule for an algorithm's candidate faces (module docstring).

    The faces live in ``S = Null(A_zero)`` (``R^d`` without ``A_zero``), the first stage
    of the elimination, as for the brute force. Cheap check first: a candidate's own
    point (in S) certifies it when it reads exactly its signs on A and 0 on ``A_zero``
    (:func:`~amp_gym.modes.signs.sign_matrix`, the one sign test) and its margin exceeds
    ``margin`` even after it is moved into the numerical null space W of its zero rows
    (restricted to S, unit rows), where the LP of :func:`max_margin` works. So the cheap
    check never accepts a face the LP would reject: with ``Z`` those unit zero rows, the
    distance from v to W is at most ``‖Z v‖ / σ_min`` (``σ_min`` the smallest singular
    value of Z above ``RANK_TOL``), which lowers each row's margin by at most that and
    raises ``‖v‖_∞`` by at most that. ``σ_min`` is first bounded below for free by
    ``RANK_TOL``; only faces that this bound does not certify get the singular values
    (one batched eigenvalue call). Every other candidate gets the LP of
    :func:`realizing_point` and exists exactly when that finds a twist; its point is
    then that twist. The minimal face (no non-zero row) always exists (v = 0).

    Args:
        A: Rows classified by the sign vectors, shape (m, d).
        signs: Candidate sign vectors over A, -1/0/+1, shape (n_faces, m).
        points: Each candidate's own interior point, shape (n_faces, d).
        A_zero: Rows that vanish on every candidate (e.g. ``N_c``), shape (m0, d), or None.
        margin: The threshold (default :data:`~amp_gym.tolerances.INTERIOR_MARGIN`).
        space: ``null_space(A_zero)``, shape (d, d0), when the caller has it; the points
            must then lie in it. Otherwise it is computed and the points are projected
            onto it.

    Returns:
        ``(exists, points)``: boolean mask, shape (n_faces,), and the points, shape
        (n_faces, d) (a copy; LP twists where the cheap check failed).
    """
    A = np.asarray(A, dtype=np.float64)
    m, d = A.shape
    points = np.array(points, dtype=np.float64).reshape(-1, d)
    n_faces = points.shape[0]
    signs = np.asarray(signs, dtype=np.int8).reshape(n_faces, m)
    A_zero = np.zeros((0, d)) if A_zero is None else np.asarray(A_zero, dtype=np.float64)
    if space is None and np.any(A_zero):
        space = null_space(A_zero)
        points = (points @ space) @ space.T
    ok, out = _certify_stack(
        A[None],
        signs[None],
        points[None],
        A_zero[None],
        None if space is None else space[None],
        margin,
    )
    return ok[0], out[0]


def certify_faces_many(
    problems: Sequence[tuple[FloatArray, np.ndarray, FloatArray, FloatArray, FloatArray | None]],
    margin: float = INTERIOR_MARGIN,
) -> list[tuple[np.ndarray, FloatArray]]:
    """:func:`certify_faces` of many face sets (e.g. the cs-modes of a scene) at once.

    Problems of the same shapes are stacked and checked by one set of array operations
    (the cheap check); the faces it does not certify get the LP one by one, as in
    :func:`certify_faces`, whose results these are (up to round-off of the stacked
    products).

    Args:
        problems: Per face set ``(A, signs, points, A_zero, space)`` as the arguments of
            :func:`certify_faces`, with ``A_zero`` of shape (m0, d) (m0 may be 0) and
            ``space`` its null space, shape (d, d0), with the points in it, or None
            when ``A_zero`` has no non-zero row.
        margin: The threshold.

    Returns:
        Per face set ``(exists, points)``, as :func:`certify_faces` returns.
    """
    out: list[tuple[np.ndarray, FloatArray] | None] = [None] * len(problems)
    groups: dict[tuple, list[int]] = {}
    for i, (A, signs, _points, A_zero, space) in enumerate(problems):
        key = (A.shape, signs.shape, A_zero.shape, None if space is None else space.shape)
        groups.setdefault(key, []).append(i)
    for key, members in groups.items():
        A, signs, points, A_zero = (
            np.stack([cast(np.ndarray, problems[i][j]) for i in members]) for j in range(4)
        )
        # the group shares its key: every member's space is None or none is
        space = (
            None
            if key[3] is None
            else np.stack([cast(FloatArray, problems[i][4]) for i in members])
        )
        ok, pts = _certify_stack(
            A.astype(np.float64),
            signs.astype(np.int8),
            points.astype(np.float64),
            A_zero.astype(np.float64),
            space,
            margin,
        )
        for j, i in enumerate(members):
            out[i] = (ok[j], pts[j])
    return out  # type: ignore[return-value]


def _certify_stack(
    A: FloatArray,
    signs: np.ndarray,
    points: FloatArray,
    A_zero: FloatArray,
    space: FloatArray | None,
    margin: float,
) -> tuple[np.ndarray, FloatArray]:
    """The rule of :func:`certify_faces` on a stack of G face sets of equal shapes.

    Args:
        A: Shape (G, m, d).
        signs: Shape (G, n_faces, m), int8.
        points: Shape (G, n_faces, d), in ``space`` (modified and returned).
        A_zero: Shape (G, m0, d).
        space: Shape (G, d, d0), or None (``R^d``: no non-zero ``A_zero`` row).
        margin: The threshold.

    Returns:
        ``(exists, points)``, shapes (G, n_faces) and (G, n_faces, d).
    """
    norms = row_norms(A)  # (G, m)
    if space is None:
        AS, s_norms = A, norms
    else:
        AS = restrict_rows(A, space)  # (G, m, d0): rows on S, zero where they vanish on S
        s_norms = row_norms(AS)
    vanish = s_norms == 0.0  # rows that are 0 on all of S
    zero = signs == 0
    strict = ~zero
    own = zero & ~vanish[:, None, :]  # the face's own equalities, on S
    values = points @ np.swapaxes(A, -1, -2)  # (G, n_faces, m); = x · AS_i for v = space x
    with np.errstate(divide="ignore", invalid="ignore"):
        unit_values = np.where(own, values / s_norms[:, None, :], 0.0)  # unit zero rows at v
        scaled = np.where(strict, signs * values / norms[:, None, :], np.inf)  # s_i a_i·v/‖a_i‖
        residual = np.sqrt(np.einsum("...ij,...ij->...i", unit_values, unit_values))  # ‖Z v‖
        lowest = np.min(scaled, axis=-1, initial=np.inf)  # inf: no non-zero row
        size = np.max(np.abs(points), axis=-1, initial=0.0)
        p_norms = row_norms(points)
        reads = np.all(
            sign_matrix(points, A, values=values, norms=(p_norms, norms)) == signs, axis=-1
        )
        if A_zero.shape[1]:
            zero_signs = sign_matrix(points, A_zero, norms=(p_norms, row_norms(A_zero)))
            reads &= ~np.any(zero_signs, axis=-1)
        possible = ~np.any(strict & vanish[:, None, :], axis=-1)  # no strict row vanishes on S
        nothing = ~np.any(strict, axis=-1)  # the minimal face: v = 0 realizes it
        candidate = reads & possible & ~nothing & (size > 0.0)
        # σ_min > RANK_TOL: the distance to W is at most residual / RANK_TOL.
        dist = residual / RANK_TOL
        ok = candidate & (lowest - dist > margin * (size + dist))
        retry = candidate & ~ok & (lowest > margin * size)
        for g in np.flatnonzero(np.any(retry, axis=-1)):
            idx = np.flatnonzero(retry[g])
            dist = residual[g, idx] / _sigma_min(unit_rows(AS[g]), own[g, idx])
            ok[g, idx] = lowest[g, idx] - dist > margin * (size[g, idx] + dist)
    points[nothing & ~reads] = 0.0
    ok |= nothing
    for g, i in np.argwhere(~ok & possible):
        s = signs[g, i]
        v = realizing_point(
            A[g][zero[g, i]],
            s[strict[g, i], None] * A[g][strict[g, i]],
            margin,
            None if space is None else space[g],
            A_zero[g],
        )
        if v is not None:
            points[g, i] = v
            ok[g, i] = True
    return ok, points


def _sigma_min(rows: FloatArray, zero: np.ndarray) -> FloatArray:
    """Per face, the smallest singular value of its zero rows above ``RANK_TOL``.

    Args:
        rows: Unit rows (or zero), shape (m, d0).
        zero: Shape (n_faces, m), bool.

    Returns:
        Shape (n_faces,) (``inf`` for a face whose zero rows are all zero).
    """
    Z = zero[:, :, None] * rows[None, :, :]
    lam = np.linalg.eigvalsh(np.swapaxes(Z, 1, 2) @ Z)  # ascending, (n_faces, d0)
    kept = np.where(lam > RANK_TOL**2, lam, np.inf)
    return np.sqrt(np.min(kept, axis=1, initial=np.inf))
